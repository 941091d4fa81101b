"""cw-grid: grid points (and structured connectivity) in the unfolded wall domain."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli
from . import options as opt

app = cli.make_app(
    "cw-grid",
    "Grid points in the unfolded 2-D domain (x = u, y = v, metres), thesis 6.2, 6.4.1, 7.7. "
    "The domain comes from INPUT (a cw-loft surface file with a 'domain' table, or a "
    "polygon file 'u v [edge]' per line), else stdin when it is a file or a pipe with data, "
    "else the built-in SNHM domain (said on stderr). "
    "Boundary nodes are tagged bottom/top/left/right (corners both), the others interior.",
)
cli.add_group_version(app)

DomainArg = Annotated[
    str | None,
    typer.Argument(
        metavar="DOMAIN",
        help="Surface model with a 'domain' table, or a polygon file; none: stdin when it "
        "is a file or a pipe with data, else the built-in SNHM domain.",
    ),
]
Height = Annotated[
    float | None,
    typer.Option(
        "--height",
        metavar="M",
        callback=opt.positive,
        help="Row spacing / course height (m); default: --size for rect, --size/2 for brick.",
    ),
]
Continuous = opt.option(
    "--continuous",
    "columns|rows",
    "Brick only: 'columns' (thesis 7.7: the beam-column grid with the beams of neighbouring "
    "bays offset by half --height) or 'rows' (continuous rows, verticals offset by half "
    "--size).",
    str,
    opt.choice("columns", "rows"),
)
OldSizeU = Annotated[float | None, typer.Option("--size-u", hidden=True)]
OldSizeV = Annotated[float | None, typer.Option("--size-v", hidden=True)]


BUILTIN = "the built-in SNHM domain"


def _domain(input, from_):
    """(source model or None, domain) from DOMAIN, else stdin (a file or pipe with data),
    else the built-in SNHM domain; and the input used (None: the built-in)."""
    from cellwall.tools.patterns.model_io import load_input

    input = cli.input_or_stdin(input, BUILTIN)
    return *load_input(input, lambda p: cli.read_input(p, from_)), input


def _fits(dom, **sizes: float) -> None:
    """Refuse a grid distance larger than the domain's extent (its largest side)."""
    import numpy as np

    from cellwall.formats.errors import InputError

    extent = np.ptp(dom.uv, axis=0)
    for name, v in sizes.items():
        if v is not None and v > extent.max():
            raise InputError(
                f"{name} {v:g} m is larger than the domain ({extent[0]:.6g} x {extent[1]:.6g} m)",
                None if dom.source.startswith("<") else dom.source,
            )


def _finish(model, output, to, summary: str, input: str | None) -> None:
    cli.info(summary + ("" if input is not None else f" (no input: {BUILTIN})"))
    cli.write_output(model, output, to)


Rsc = opt.option(
    "--rsc",
    "R",
    "Randomness: each interior point moves by [0, RSc*L].",
    float,
    opt.check(lambda v: 0 <= v < 0.5, "must be in [0, 0.5)"),
)
Lean = opt.option(
    "--lean", "1/M", "Height increment of the row divisions (1/m).", float, opt.finite
)
Rows = opt.choose(
    "--rows",
    "L|equilateral",
    "Row spacing: 'L' (thesis 6.2.1: the cutting curves L apart, rounded to whole "
    "divisions of the height) or 'equilateral' (L*sqrt(3)/2).",
)
FitHeight = opt.flag("--fit-height", "With --rows equilateral: divide the height into whole rows.")
NoEdge = opt.flag("--no-edge-solution", "Trim at the top edge instead.")


@cli.command(
    app, "Structured triangular grid (6.2.1), edge solution (6.2.3), randomness RSc (6.2.4)."
)
def tri(
    input: DomainArg = None,
    size: opt.Size = 11.0,
    rsc: Rsc = 0.0,
    lean: Lean = 0.0,
    rows: Rows = "L",
    fit_height: FitHeight = False,
    no_edge: NoEdge = False,
    seed: opt.Seed = 0,
    io: dict = opt.IO,
) -> None:
    output, from_, to = io["output"], io["from_"], io["to"]
    from cellwall.tools.patterns.model_io import pattern_model
    from cellwall.tools.patterns.structured import tri_grid

    src, dom, input = _domain(input, from_)
    _fits(dom, **{"--size": size})
    g = tri_grid(dom, size, rsc, seed, lean, fit_height, not no_edge, rows=rows)
    m = pattern_model(dom, g.xy, g.lines, g.offsets, g.cells, src, meta={"pattern": "tri"})
    cli.record(
        m,
        "tri",
        size=float(g.size),
        rows=rows,
        row_height=float(g.info["row_height"]),
        rsc=rsc,
        seed=seed,
        lean=lean or None,
    )
    _finish(
        m,
        output,
        to,
        f"tri grid L = {g.size:.6g} m (rounded from {size:g}), rows {g.info['row_height']:.6g} m "
        f"apart ({rows}), mean line {g.info['mean_line']:.4g} m, {len(g.xy)} points, "
        f"{g.info['projected']} projected to / {g.info['moved_down']} moved down from the top edge",
        input,
    )


def _rectangular_command(pattern: str, help: str, size_help: str, height_of) -> None:
    """Declare cw-grid rect/brick: ``height_of(size)`` is the default row spacing."""

    def command(
        input: DomainArg = None,
        size: float = 5.0,
        height: Height = None,
        continuous: Continuous = "columns",
        io: dict = opt.IO,
        size_u: OldSizeU = None,
        size_v: OldSizeV = None,
    ) -> None:
        u = size_u or size
        kw = {"continuous": continuous} if pattern == "brick" else {}
        _rectangular(pattern, input, io, u, size_v or height or height_of(u), **kw)

    # the size's help differs by pattern: an annotation object, not a string to evaluate
    command.__annotations__["size"] = opt.option("--size -L", "M", size_help, float, opt.positive)
    cli.command(app, help, name=pattern)(command)


_rectangular_command(
    "rect",
    "Rectangular 'beam-column' grid (7.7): columns and rows at whole divisions.",
    "Column spacing (m).",
    lambda u: u,
)
_rectangular_command(
    "brick",
    "Brick-like grid (7.7): continuous rows, verticals offset by half a brick.",
    "Brick length (m).",
    lambda u: u / 2,
)


def _rectangular(pattern: str, input, io, size_u: float, size_v: float, **kw) -> None:
    """The rect and brick grids: build, wrap as a pattern model, write."""
    from cellwall.formats.errors import InputError
    from cellwall.tools.patterns import structured
    from cellwall.tools.patterns.model_io import pattern_model

    for name, v in (("--size", size_u), ("--height", size_v)):
        if not v > 0:
            raise InputError(f"{name} must be a number > 0, got {v:g}")
    src, dom, input = _domain(input, io["from_"])
    _fits(dom, **{"--size": size_u, "--height": size_v})
    g = getattr(structured, f"{pattern}_grid")(dom, size_u, size_v, **kw)
    m = pattern_model(dom, g.xy, g.lines, g.offsets, g.cells, src, meta={"pattern": pattern})
    cli.record(m, pattern, size=float(g.info["size_u"]), height=float(g.info["size_v"]), **kw)
    _finish(
        m,
        io["output"],
        io["to"],
        f"{pattern} grid {g.info['size_u']:.6g} x {g.info['size_v']:.6g} m"
        + (f" (continuous {kw['continuous']})" if kw else "")
        + f", {len(g.xy)} points",
        input,
    )


def _sized_domain(input, io: dict, field: dict):
    """The input (model or None), its domain, the size field the options give and the
    input used (None: the built-in domain)."""
    from cellwall.tools.patterns.model_io import size_field

    src, dom, input = _domain(input, io["from_"])
    _fits(dom, **{"--size": field["size"]})
    return src, dom, size_field(dom, **field, read_model=cli.read_input), input


def _points_model(dom, xy, src, sizes, pattern: str):
    """A points-only pattern model with each node's target size h."""
    from cellwall.tools.patterns.model_io import pattern_model

    return pattern_model(
        dom, xy, source_model=src, node_cols={"h": sizes(xy)}, meta={"pattern": pattern}
    )


Iterations = opt.count("--iterations", "Most spring steps (each moves every interior point once).")
Count = opt.option(
    "--count", "N", "Interior points (default: estimated).", int | None, opt.at_least_one
)
Pressure = opt.option(
    "--pressure",
    "P",
    "0: the thesis's attract and repel springs. P > 0: repelling springs whose rest lengths "
    "fill the area with P extra (DistMesh), better shapes.",
    float,
    opt.non_negative,
)


@cli.command(app, "Attract-and-repel points (6.4.1) following a size field; count estimated.")
def springs(
    input: DomainArg = None,
    field: dict = opt.SIZE_OR_RESULTS_FIELD,
    iterations: Iterations = 20,
    count: Count = None,
    pressure: Pressure = 0.0,
    seed: opt.Seed = 0,
    io: dict = opt.IO,
) -> None:
    from cellwall.tools.patterns.unstructured import springs as run

    src, dom, sizes, input = _sized_domain(input, io, field)
    bar = cli.progress("springs", iterations)
    xy, fixed, info = run(
        dom, sizes, seed=seed, iterations=iterations, count=count, pressure=pressure, progress=bar
    )
    bar.done()
    m = _points_model(dom, xy, src, sizes, "springs")
    cli.record(m, "springs", size=field["size"], seed=seed, pressure=pressure or None)
    _finish(
        m,
        io["output"],
        io["to"],
        f"springs: {info['boundary']} boundary + {info['interior']} interior points "
        f"(estimate {info['estimate']:.0f}), {info['iterations']} steps, "
        f"{info['reinserted']} re-inserted",
        input,
    )


Ratio = opt.option("--ratio", "R", "Circle diameter / local distance.", float, opt.positive)


@cli.command(app, "Circle packing 2 (Appendix A): selection and removal from a dense grid.")
def packing(
    input: DomainArg = None,
    field: dict = opt.SIZE_OR_RESULTS_FIELD,
    ratio: Ratio = 0.69,
    seed: opt.Seed = 0,
    io: dict = opt.IO,
) -> None:
    import numpy as np

    from cellwall.tools.patterns.unstructured import boundary_points
    from cellwall.tools.patterns.unstructured import packing as run

    src, dom, sizes, input = _sized_domain(input, io, field)
    b = boundary_points(dom, sizes)
    inner = run(dom, sizes, seed=seed, ratio=ratio, fixed=b)
    m = _points_model(dom, np.vstack([b, inner]), src, sizes, "packing")
    cli.record(m, "packing", size=field["size"], ratio=ratio, seed=seed)
    _finish(
        m,
        io["output"],
        io["to"],
        f"packing: {len(b)} boundary + {len(inner)} interior points "
        f"(estimate {sizes.count_estimate(dom):.0f})",
        input,
    )


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
