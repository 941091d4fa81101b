"""The options the commands share: one definition each, the same name meaning the same
thing in every command, its value checked where it is parsed.

Use them as parameter annotations: ``output: opt.Output = None``. Conventions:

- Units in help texts are written ``(m)``, ``(MPa)``, ``(kN/m2)``; placeholders name the
  kind of value: ``PATH``, ``FORMAT``, ``M``, ``MPA``, ``N``, ``CASE``.
- Table columns carry their unit in the schema and show it as ``name [unit]`` in headers.
- Old spellings kept for one release are hidden aliases (not shown in ``--help``); they
  are listed in docs/architecture.md.
"""

from __future__ import annotations

import math
from typing import Annotated

import typer


# -- value checks (callbacks) ----------------------------------------------------------------
def _check(test, what: str):
    def cb(ctx: typer.Context, param: typer.CallbackParam, value):
        if value is None:
            return value
        values = value if isinstance(value, list | tuple) else [value]
        for v in values:
            if not test(v):
                raise typer.BadParameter(f"{v!r} {what}", ctx=ctx, param=param)
        return value

    return cb


def choice(*allowed: str):
    """A callback accepting one of ``allowed``."""
    return _check(lambda v: v in allowed, f"is not one of {', '.join(allowed)}")


positive = _check(lambda v: math.isfinite(v) and v > 0, "must be a number > 0")
non_negative = _check(lambda v: math.isfinite(v) and v >= 0, "must be a number >= 0")
at_least_one = _check(lambda v: v >= 1, "must be >= 1")
wall_thickness = _check(
    lambda v: math.isfinite(v) and v > 0, "must be > 0 (an RHS needs 0 < t < min(D, B)/2)"
)


def carriers_help(role: str) -> str:
    """'native (.txt .cw .cwm), dxf (.dxf), ...' from the carrier registry."""
    from cellwall.formats.registry import names

    return ", ".join(names(role))


# -- input and output ------------------------------------------------------------------------
Input = Annotated[
    str,
    typer.Argument(metavar="INPUT", help="Input model: a path, or - for stdin."),
]
Output = Annotated[
    str | None,
    typer.Option(
        "-o",
        "--output",
        metavar="PATH",
        help="Output path, or - for stdout (the default when stdout is a pipe). "
        "The format follows the extension unless --to is given.",
        show_default=False,
    ),
]
From = Annotated[
    str | None,
    typer.Option(
        "--from",
        metavar="FORMAT",
        help=f"Input format: {carriers_help('read')} (default: by extension).",
    ),
]
To = Annotated[
    str | None,
    typer.Option(
        "--to",
        metavar="FORMAT",
        help=f"Output format: {carriers_help('write')} (default: by extension).",
    ),
]
Report = Annotated[
    str | None,
    typer.Option(
        "--report",
        metavar="PATH",
        help="Also write this command's report workbook (.xlsx).",
    ),
]
Dxf = Annotated[
    str | None,
    typer.Option("--dxf", metavar="PATH", help="Also write a DXF drawing of the result."),
]
Vtu = Annotated[
    str | None,
    typer.Option("--vtu", metavar="PATH", help="Also write a ParaView file (.vtu)."),
]
Seed = Annotated[
    int,
    typer.Option(
        "--seed", metavar="N", help="Seed of the random generator: same seed, same bytes."
    ),
]

# -- grid and size fields --------------------------------------------------------------------
Size = Annotated[
    float, typer.Option("--size", "-L", metavar="M", callback=positive, help="Grid size L (m).")
]
LocalSize = Annotated[
    float | None,
    typer.Option(
        "--size", "-L", metavar="M", callback=positive, help="Constant local point distance (m)."
    ),
]
SizeU = Annotated[
    str | None,
    typer.Option("--size-u", metavar="U:D,...", help="Distance by length u: '0:6,165:2' (m)."),
]
SizeV = Annotated[
    str | None,
    typer.Option("--size-v", metavar="V:D,...", help="Distance by height v: '0:6,33:2' (m)."),
]
Regions = Annotated[
    list[str] | None,
    typer.Option("--region", metavar="FILE:D", help="Polygon file and its distance (m); repeat."),
]
Image = Annotated[
    str | None,
    typer.Option(
        "--image", metavar="PATH", help="Grayscale image over the domain (black = small)."
    ),
]
ImageRange = Annotated[
    str | None,
    typer.Option("--image-range", metavar="DMIN:DMAX", help="Distances (m) for black:white."),
]
Grade = Annotated[
    float,
    typer.Option(
        "--grade",
        metavar="G",
        callback=non_negative,
        help="Gradient limit of the size field |grad h| (neighbours differ <= 1+g).",
    ),
]

# -- selections (cw-mesh modifications) ------------------------------------------------------
SelRegion = Annotated[
    str | None, typer.Option("--select-region", metavar="PATH", help="Select inside this polygon.")
]
SelIds = Annotated[
    str | None,
    typer.Option("--select-ids", metavar="IDS", help="Select ids: '3,7,12' or @file (one a line)."),
]
SelField = Annotated[
    str | None,
    typer.Option(
        "--select-field", metavar="EXPR", help="Select by a results field: 'vm>300' (MPa)."
    ),
]
SelResults = Annotated[
    str | None,
    typer.Option(
        "--results", metavar="PATH", help="Results model (same node ids) for --select-field."
    ),
]

# -- loads, cases, sections, criteria --------------------------------------------------------
Case = Annotated[str, typer.Option("--case", metavar="CASE", help="Load case or combination.")]
SectionD = Annotated[
    float,
    typer.Option(
        "--D", metavar="M", callback=positive, help="RHS depth D (m) of lines with section '-'."
    ),
]
SectionB = Annotated[
    float | None,
    typer.Option(
        "--B",
        metavar="M",
        callback=positive,
        help="RHS width B (m) of lines with section '-'; default D.",
    ),
]
SectionT = Annotated[
    float,
    typer.Option(
        "--t",
        metavar="M",
        callback=wall_thickness,
        help="RHS wall thickness t (m) of lines with section '-'.",
    ),
]
Allowable = Annotated[
    float,
    typer.Option(
        "--allowable",
        metavar="MPA",
        callback=positive,
        help="Allowable von Mises stress under ULS (MPa).",
    ),
]
BucklingMin = Annotated[
    float,
    typer.Option("--buckling-min", metavar="F", callback=positive, help="Minimum buckling factor."),
]
DeflectionRatio = Annotated[
    float,
    typer.Option(
        "--deflection-ratio",
        metavar="N",
        callback=positive,
        help="Deformation limit span / N under SLS.",
    ),
]
Span = Annotated[
    float | None,
    typer.Option(
        "--span",
        metavar="M",
        callback=positive,
        help="Span for the deformation limit (m); default the wall height.",
    ),
]
Stress = Annotated[
    str,
    typer.Option(
        "--stress",
        metavar="thin-walled|gsa",
        callback=choice("thin-walled", "gsa"),
        help="Stress convention: 'thin-walled' (shear flow + Bredt torsion) or 'gsa' "
        "(V/As, torsion ignored, as GSA's simplified von Mises).",
    ),
]
Backend = Annotated[
    str,
    typer.Option(
        "--backend",
        metavar="auto|superlu|cholmod|pardiso",
        callback=choice("auto", "superlu", "cholmod", "pardiso"),
        help="Sparse factorisation.",
    ),
]
