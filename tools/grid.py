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
    "polygon file 'u v [edge]' per line), else the built-in SNHM domain (said on stderr). "
    "Boundary nodes are tagged bottom/top/left/right (corners both), the others interior.",
)
cli.add_group_version(app)

DomainArg = Annotated[
    str | None,
    typer.Argument(
        metavar="[DOMAIN]",
        help="Surface model with a 'domain' table, or a polygon file; none: the SNHM domain.",
    ),
]
Results = Annotated[
    str | None,
    typer.Option("--from-results", metavar="PATH", help="Results model for a node field."),
]
Rule = Annotated[
    str | None,
    typer.Option(
        "--rule",
        metavar="F:x:d,...",
        help="Field to distance: 'vm:100:8,400:4' = 8 m at 100 MPa to 4 m at 400 MPa, "
        "linear between, clamped.",
    ),
]
ResultsOn = Annotated[
    str | None,
    typer.Option(
        "--results-on", metavar="MODEL", help="Domain-space model with the results' node ids."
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
OldSizeU = Annotated[float | None, typer.Option("--size-u", hidden=True)]
OldSizeV = Annotated[float | None, typer.Option("--size-v", hidden=True)]


def _domain(input, from_):
    from cellwall.tools.patterns.model_io import load_input

    return load_input(input, lambda p: cli.read_input(p, from_))


def _finish(model, output, to, summary: str, input: str | None) -> None:
    cli.info(summary + ("" if input is not None else " (no input: the built-in SNHM domain)"))
    cli.write_output(model, output, to)


@cli.command(
    app, "Structured triangular grid (6.2.1), edge solution (6.2.3), randomness RSc (6.2.4)."
)
def tri(
    input: DomainArg = None,
    size: opt.Size = 11.0,
    rsc: Annotated[
        float,
        typer.Option(
            "--rsc",
            metavar="R",
            callback=opt._check(lambda v: 0 <= v < 0.5, "must be in [0, 0.5)"),
            help="Randomness: each interior point moves by [0, RSc*L].",
        ),
    ] = 0.0,
    lean: Annotated[
        float,
        typer.Option("--lean", metavar="1/M", help="Height increment of the row divisions (1/m)."),
    ] = 0.0,
    fit_height: Annotated[
        bool, typer.Option("--fit-height", help="Also divide the height into whole rows.")
    ] = False,
    no_edge: Annotated[
        bool, typer.Option("--no-edge-solution", help="Trim at the top edge instead.")
    ] = False,
    seed: opt.Seed = 0,
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
) -> None:
    from cellwall.tools.patterns.model_io import pattern_model
    from cellwall.tools.patterns.structured import tri_grid

    src, dom = _domain(input, from_)
    g = tri_grid(dom, size, rsc, seed, lean, fit_height, not no_edge)
    m = pattern_model(dom, g.xy, g.lines, g.offsets, g.cells, src, meta={"pattern": "tri"})
    cli.record(m, "tri", size=float(g.size), rsc=rsc, seed=seed, lean=lean or None)
    _finish(
        m,
        output,
        to,
        f"tri grid L = {g.size:.6g} m (rounded from {size:g}), {len(g.xy)} points, "
        f"{g.info['projected']} projected to / {g.info['moved_down']} moved down from the top edge",
        input,
    )


@cli.command(app, "Rectangular 'beam-column' grid (7.7): columns and rows at whole divisions.")
def rect(
    input: DomainArg = None,
    size: Annotated[
        float,
        typer.Option(
            "--size", "-L", metavar="M", callback=opt.positive, help="Column spacing (m)."
        ),
    ] = 5.0,
    height: Height = None,
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
    size_u: OldSizeU = None,
    size_v: OldSizeV = None,
) -> None:
    u = size_u or size
    _rectangular("rect", input, from_, u, size_v or height or u, output, to)


@cli.command(app, "Brick-like grid (7.7): continuous rows, verticals offset by half a brick.")
def brick(
    input: DomainArg = None,
    size: Annotated[
        float,
        typer.Option("--size", "-L", metavar="M", callback=opt.positive, help="Brick length (m)."),
    ] = 5.0,
    height: Height = None,
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
    size_u: OldSizeU = None,
    size_v: OldSizeV = None,
) -> None:
    u = size_u or size
    _rectangular("brick", input, from_, u, size_v or height or u / 2, output, to)


def _rectangular(pattern: str, input, from_, size_u: float, size_v: float, output, to) -> None:
    """The rect and brick grids: build, wrap as a pattern model, write."""
    from cellwall.formats.errors import InputError
    from cellwall.tools.patterns import structured
    from cellwall.tools.patterns.model_io import pattern_model

    for name, v in (("--size", size_u), ("--height", size_v)):
        if not v > 0:
            raise InputError(f"{name} must be a number > 0, got {v:g}")
    src, dom = _domain(input, from_)
    g = getattr(structured, f"{pattern}_grid")(dom, size_u, size_v)
    m = pattern_model(dom, g.xy, g.lines, g.offsets, g.cells, src, meta={"pattern": pattern})
    cli.record(m, pattern, size=float(g.info["size_u"]), height=float(g.info["size_v"]))
    _finish(
        m,
        output,
        to,
        f"{pattern} grid {g.info['size_u']:.6g} x {g.info['size_v']:.6g} m, {len(g.xy)} points",
        input,
    )


def _field(dom, kw):
    from cellwall.tools.patterns.model_io import size_field

    return size_field(dom, **kw, read_model=cli.read_input)


@cli.command(app, "Attract-and-repel points (6.4.1) following a size field; count estimated.")
def springs(
    input: DomainArg = None,
    size: opt.LocalSize = None,
    size_u: opt.SizeU = None,
    size_v: opt.SizeV = None,
    region: opt.Regions = None,
    image: opt.Image = None,
    image_range: opt.ImageRange = None,
    from_results: Results = None,
    rule: Rule = None,
    results_on: ResultsOn = None,
    grade: opt.Grade = 0.2,
    iterations: Annotated[
        int,
        typer.Option(
            "--iterations",
            metavar="N",
            callback=opt.at_least_one,
            help="Most spring steps (each moves every interior point once).",
        ),
    ] = 20,
    count: Annotated[
        int | None,
        typer.Option(
            "--count",
            metavar="N",
            callback=opt.at_least_one,
            help="Interior points (default: estimated).",
        ),
    ] = None,
    pressure: Annotated[
        float,
        typer.Option(
            "--pressure",
            metavar="P",
            callback=opt.non_negative,
            help="0: the thesis's attract and repel springs. P > 0: repelling springs "
            "whose rest lengths fill the area with P extra (DistMesh), better shapes.",
        ),
    ] = 0.0,
    seed: opt.Seed = 0,
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
) -> None:
    from cellwall.tools.patterns.model_io import pattern_model
    from cellwall.tools.patterns.unstructured import springs as run

    src, dom = _domain(input, from_)
    field = _field(
        dom,
        dict(
            size=size,
            size_u=size_u,
            size_v=size_v,
            regions=region,
            image=image,
            image_range=image_range,
            results=from_results,
            rule=rule,
            results_on=results_on,
            grade=grade,
        ),
    )
    bar = cli.progress("springs", iterations)
    xy, fixed, info = run(
        dom, field, seed=seed, iterations=iterations, count=count, pressure=pressure, progress=bar
    )
    bar.done()
    m = pattern_model(
        dom, xy, source_model=src, node_cols={"h": field(xy)}, meta={"pattern": "springs"}
    )
    cli.record(m, "springs", size=size, seed=seed, pressure=pressure or None)
    _finish(
        m,
        output,
        to,
        f"springs: {info['boundary']} boundary + {info['interior']} interior points "
        f"(estimate {info['estimate']:.0f}), {info['iterations']} steps, "
        f"{info['reinserted']} re-inserted",
        input,
    )


@cli.command(app, "Circle packing 2 (Appendix A): selection and removal from a dense grid.")
def packing(
    input: DomainArg = None,
    size: opt.LocalSize = None,
    size_u: opt.SizeU = None,
    size_v: opt.SizeV = None,
    region: opt.Regions = None,
    image: opt.Image = None,
    image_range: opt.ImageRange = None,
    from_results: Results = None,
    rule: Rule = None,
    results_on: ResultsOn = None,
    grade: opt.Grade = 0.2,
    ratio: Annotated[
        float,
        typer.Option(
            "--ratio", metavar="R", callback=opt.positive, help="Circle diameter / local distance."
        ),
    ] = 0.69,
    seed: opt.Seed = 0,
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
) -> None:
    import numpy as np

    from cellwall.tools.patterns.model_io import pattern_model
    from cellwall.tools.patterns.unstructured import boundary_points
    from cellwall.tools.patterns.unstructured import packing as run

    src, dom = _domain(input, from_)
    field = _field(
        dom,
        dict(
            size=size,
            size_u=size_u,
            size_v=size_v,
            regions=region,
            image=image,
            image_range=image_range,
            results=from_results,
            rule=rule,
            results_on=results_on,
            grade=grade,
        ),
    )
    b = boundary_points(dom, field)
    inner = run(dom, field, seed=seed, ratio=ratio, fixed=b)
    xy = np.vstack([b, inner])
    m = pattern_model(
        dom, xy, source_model=src, node_cols={"h": field(xy)}, meta={"pattern": "packing"}
    )
    cli.record(m, "packing", size=size, ratio=ratio, seed=seed)
    _finish(
        m,
        output,
        to,
        f"packing: {len(b)} boundary + {len(inner)} interior points "
        f"(estimate {field.count_estimate(dom):.0f})",
        input,
    )


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
