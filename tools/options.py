"""The options the commands share: one definition each, the same name meaning the same
thing in every command, its value checked where it is parsed.

Use them as parameter annotations (``output: opt.Output = None``) or, for a group of
options several commands take together, as the default of one parameter, which then
receives a dict (``field: dict = opt.SIZE_FIELD``). Conventions:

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

from cellwall.formats.dxf_units import UNIT_NAMES

from .cli import Group, click

UsageError = click.exceptions.UsageError


# -- value checks (callbacks) ----------------------------------------------------------------
def check(test, what: str):
    """A callback refusing values for which ``test`` is false: '--name <what>, got <value>'
    (one line, exit status 2)."""

    def cb(ctx: typer.Context, param: typer.CallbackParam, value):
        if value is None:
            return value
        values = value if isinstance(value, list | tuple) else [value]
        for v in values:
            if not test(v):
                from cellwall.formats.errors import shown

                name = max(param.opts, key=len) if param.opts else param.name
                got = shown(v) if isinstance(v, str) else repr(v)
                raise UsageError(f"{name} {what}, got {got}", ctx=ctx)
        return value

    return cb


def choice(*allowed: str):
    """A callback accepting one of ``allowed``."""
    return check(lambda v: v in allowed, f"must be one of {', '.join(allowed)}")


positive = check(lambda v: math.isfinite(v) and v > 0, "must be a number > 0")
non_negative = check(lambda v: math.isfinite(v) and v >= 0, "must be a number >= 0")
at_least_one = check(lambda v: v >= 1, "must be >= 1")
finite = check(math.isfinite, "must be a finite number")
fraction = check(lambda v: math.isfinite(v) and 0 <= v <= 1, "must be a number in [0, 1]")
non_negative_count = check(lambda v: v >= 0, "must be >= 0")
wall_thickness = check(
    lambda v: math.isfinite(v) and v > 0, "must be > 0 (an RHS needs 0 < t < min(D, B)/2)"
)


def option(names: str, metavar: str, help: str, kind=float, callback=None, **kw):
    """``Annotated[kind, typer.Option(...)]`` for the space-separated option ``names``."""
    return Annotated[
        kind, typer.Option(*names.split(), metavar=metavar, help=help, callback=callback, **kw)
    ]


def choose(names: str, values: str, help: str, **kw):
    """A text option taking one of the ``|``-separated ``values`` (its placeholder too)."""
    return option(names, values, help, str, choice(*values.split("|")), **kw)


def count(names: str, help: str, minimum: int = 1, metavar: str = "N"):
    """A whole-number option of at least ``minimum``."""
    test = check(lambda v: v >= minimum, f"must be >= {minimum}")
    return option(names, metavar, help, int, test)


def flag(names: str, help: str):
    """An on/off option (``--x`` or ``--x/--no-x``)."""
    return option(names, None, help, bool)


def path(names: str, help: str, metavar: str = "PATH"):
    """An optional file path."""
    return option(names, metavar, help, str | None)


def carriers_help(role: str) -> str:
    """'native, pair, dxf, ...' from the carrier registry."""
    from cellwall.formats.registry import names

    return ", ".join(names(role))


Str = str | None
Num = float | None

# -- input and output ------------------------------------------------------------------------
Input = Annotated[str, typer.Argument(metavar="INPUT", help="Input model: a path, or - for stdin.")]
Output = option(
    "-o --output",
    "PATH",
    "Output path, or - for stdout (the default when stdout is a pipe). "
    "The format follows the extension unless --to is given.",
    Str,
    show_default=False,
)
From = option(
    "--from", "FORMAT", f"Input format: {carriers_help('read')} (default: by extension).", Str
)
To = option(
    "--to", "FORMAT", f"Output format: {carriers_help('write')} (default: by extension).", Str
)
IO = Group(("output", Output, None), ("from_", From, None), ("to", To, None))
Report = option("--report", "PATH", "Also write this command's report workbook (.xlsx).", Str)
Dxf = option("--dxf", "PATH", "Also write a DXF drawing of the result.", Str)
Vtu = option("--vtu", "PATH", "Also write a ParaView file (.vtu).", Str)
Units = option(
    "--units",
    "|".join(UNIT_NAMES),
    "Unit of the input DXF's coordinates; overrides its $INSUNITS header (a drawing without "
    "one is taken as metres, and the command says so).",
    Str,
    choice(*UNIT_NAMES),
)
Chord = option(
    "--chord",
    "M",
    "Chord tolerance (m) for reading DXF curves (ARC, CIRCLE, ELLIPSE, SPLINE, polyline "
    "bulges) as straight pieces: no chord lies farther than this from its curve "
    "[default: 0.001].",
    Num,
    positive,
)
Seed = option(
    "--seed",
    "N",
    "Seed of the random generator (>= 0): same seed, same bytes.",
    int,
    non_negative_count,
)

# -- pictures -------------------------------------------------------------------------------
StressScaleTop = option(
    "--allowable", "MPA", "Top of the stress colour scale (MPa).", float, positive
)
Title = option("--name", "NAME", "Model name for the title.", Str)

# -- grid and size fields --------------------------------------------------------------------
Size = option("--size -L", "M", "Grid size L (m).", float, positive)
LocalSize = option("--size -L", "M", "Constant local point distance (m).", Num, positive)
SizeU = option("--size-u", "U:D,...", "Distance by length u: '0:6,165:2' (m).", Str)
SizeV = option("--size-v", "V:D,...", "Distance by height v: '0:6,33:2' (m).", Str)
Regions = option(
    "--region", "FILE:D", "Polygon file and its distance (m); repeat.", list[str] | None
)
Image = option("--image", "PATH", "Grayscale image over the domain (black = small).", Str)
ImageRange = option("--image-range", "DMIN:DMAX", "Distances (m) for black:white.", Str)
Grade = option(
    "--grade",
    "G",
    "Gradient limit of the size field |grad h| (neighbours differ <= 1+g).",
    float,
    non_negative,
)
SIZE_FIELD = Group(
    ("size", LocalSize, None),
    ("size_u", SizeU, None),
    ("size_v", SizeV, None),
    ("regions", Regions, None),
    ("image", Image, None),
    ("image_range", ImageRange, None),
    ("grade", Grade, 0.2),
)
RESULTS_FIELD = Group(
    ("results", option("--from-results", "PATH", "Results model for a node field.", Str), None),
    (
        "rule",
        option(
            "--rule",
            "F:x:d,...",
            "Field to distance: 'vm:100:8,400:4' = 8 m at 100 MPa to 4 m at 400 MPa, "
            "linear between, clamped.",
            Str,
        ),
        None,
    ),
    (
        "results_on",
        option("--results-on", "MODEL", "Domain-space model with the results' node ids.", Str),
        None,
    ),
)
# a size field given by the options above or drawn from a results model (cw-grid)
SIZE_OR_RESULTS_FIELD = Group(*SIZE_FIELD.params, *RESULTS_FIELD.params)

# -- selections (cw-mesh modifications) ------------------------------------------------------
SELECTION = Group(
    ("region", option("--select-region", "PATH", "Select inside this polygon.", Str), None),
    (
        "ids",
        option("--select-ids", "IDS", "Select ids: '3,7,12' or @file (one a line).", Str),
        None,
    ),
    (
        "field",
        option("--select-field", "EXPR", "Select by a results field: 'vm>300' (MPa).", Str),
        None,
    ),
    (
        "top",
        option(
            "--select-top",
            "FIELD:FRACTION",
            "Select by a results field, highest first, until the modification adds FRACTION "
            "of the model's member length: 'vm:0.08' (thesis 7.5.2: the equal-weight wall "
            "thickness is then about t / (1 + FRACTION)).",
            Str,
        ),
        None,
    ),
    (
        "results",
        option("--results", "PATH", "Results model (same node ids) for --select-field/-top.", Str),
        None,
    ),
)

# -- cases, sections, criteria ---------------------------------------------------------------
Case = option("--case", "CASE", "Load case or combination.", str)
SECTION = Group(
    ("D", option("--D", "M", "RHS depth D (m) of lines with section '-'.", float, positive), 0.6),
    (
        "B",
        option("--B", "M", "RHS width B (m) of lines with section '-'; default D.", Num, positive),
        None,
    ),
    (
        "t",
        option(
            "--t", "M", "RHS wall thickness t (m) of lines with section '-'.", float, wall_thickness
        ),
        0.02,
    ),
)
CRITERIA = Group(
    (
        "allowable",
        option(
            "--allowable", "MPA", "Allowable von Mises stress under ULS (MPa).", float, positive
        ),
        400.0,
    ),
    (
        "deflection_ratio",
        option("--deflection-ratio", "N", "Deformation limit span / N under SLS.", float, positive),
        200.0,
    ),
    (
        "span",
        option(
            "--span",
            "M",
            "Span for the deformation limit (m); default the wall height.",
            Num,
            positive,
        ),
        None,
    ),
    (
        "buckling_min",
        option("--buckling-min", "F", "Minimum buckling factor.", float, positive),
        6.0,
    ),
)
_stress_choice = choice("thin-walled", "gsa")


def _convention(ctx, param, value):
    """The stress convention as the library names it ('thin_walled' or 'gsa')."""
    return _stress_choice(ctx, param, value).replace("-", "_")


Stress = option(  # the command receives the library's name: thin_walled or gsa
    "--stress",
    "thin-walled|gsa",
    "Stress convention: 'thin-walled' (shear flow + Bredt torsion) or 'gsa' "
    "(V/As, torsion ignored, as GSA's simplified von Mises).",
    str,
    _convention,
)
Backend = option(
    "--backend",
    "auto|multifrontal|superlu|cholmod|pardiso",
    "Sparse factorisation (auto: CHOLMOD if installed, else multifrontal; docs/solvers.md).",
    str,
    choice("auto", "multifrontal", "superlu", "cholmod", "pardiso"),
)

# -- planar glass (cw-mesh planarize) --------------------------------------------------------
PLANAR_TOLERANCES = Group(
    (
        "tolerance",
        option("--tolerance", "M", "Cell flatness to reach (m).", float, positive),
        0.002,
    ),
    (
        "surface_tolerance",
        option(
            "--surface-tolerance",
            "M",
            "Largest node distance from the surface (m).",
            float,
            positive,
        ),
        0.05,
    ),
    (
        "length_tolerance",
        option(
            "--length-tolerance", "F", "Largest relative member length change.", float, positive
        ),
        0.05,
    ),
)
