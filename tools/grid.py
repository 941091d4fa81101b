"""cw-grid: grid points (and structured connectivity) in the unfolded wall domain."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli

app = cli.make_app("cw-grid")
cli.add_group_version(app)
app.info.help = (
    "Grid points in the unfolded 2-D domain (x = u, y = v, metres), thesis 6.2, 6.4.1, 7.7. "
    "The domain comes from INPUT (a cw-loft surface file with a 'domain' table, or a "
    "polygon file 'u v [edge]' per line), else the built-in SNHM domain. Boundary nodes "
    "are tagged bottom/top/left/right (corners both), the others interior."
)

DomainArg = Annotated[
    str | None,
    typer.Argument(help="Surface model with a 'domain' table, or a polygon file; none: SNHM."),
]
SizeOpt = Annotated[float, typer.Option("--size", "-L", help="Grid size L (m).")]
SeedOpt = Annotated[int, typer.Option("--seed", help="Random seed: same seed, same bytes.")]
LocalSize = Annotated[
    float | None, typer.Option("--size", "-L", help="Constant local point distance (m).")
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
    str | None, typer.Option("--image", help="Grayscale image over the domain (black = small).")
]
ImageRange = Annotated[
    str | None,
    typer.Option("--image-range", metavar="DMIN:DMAX", help="Distances (m) for black:white."),
]
Results = Annotated[
    str | None,
    typer.Option("--from-results", metavar="FILE", help="Results model for a node field."),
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
Grade = Annotated[
    float,
    typer.Option(
        "--grade", help="Gradient limit of the size field |grad h| (neighbours differ <= 1+g)."
    ),
]


def progress(what: str, total: int):
    """A step counter on stderr when it is a terminal (and not -q); the -v detail else."""
    import sys

    live = sys.stderr.isatty() and not cli.verbose() and cli._level >= 1

    def report(step: int, move: float) -> None:
        if live:
            end = "\n" if step >= total else ""
            print(
                f"\r{cli._prog}: {what} step {step}/{total}, largest move {move:.1e} h",
                end=end,
                file=sys.stderr,
                flush=True,
            )
        else:
            cli.detail(f"{what} step {step}: largest move {move:.2e} h")

    return report


def _finish(model, output, to, summary: str) -> None:
    cli.info(summary)
    cli.write_output(model, output, to)


def _domain(input):
    from cellwall.tools.patterns.model_io import load_input

    return load_input(input, cli.read_input)


def _check_positive(name: str, value: float) -> None:
    import math

    if not (math.isfinite(value) and value > 0):
        from cellwall.formats.errors import InputError

        raise InputError(f"{name} must be a number > 0, got {value:g}")


@app.command(
    help="Structured triangular grid (6.2.1), edge solution (6.2.3), randomness RSc (6.2.4)."
)
@cli.guarded
def tri(
    input: DomainArg = None,
    size: SizeOpt = 11.0,
    rsc: Annotated[
        float, typer.Option("--rsc", help="Randomness: each interior point moves by [0, RSc*L].")
    ] = 0.0,
    lean: Annotated[
        float, typer.Option("--lean", help="Height increment of the row divisions (1/m).")
    ] = 0.0,
    rows: Annotated[
        str,
        typer.Option(
            "--rows",
            help="Row spacing: 'L' (thesis 6.2.1: the cutting curves L apart, rounded to "
            "whole divisions of the height) or 'equilateral' (L*sqrt(3)/2). Default L.",
        ),
    ] = "L",
    fit_height: Annotated[
        bool,
        typer.Option(
            "--fit-height", help="With --rows equilateral: divide the height into whole rows."
        ),
    ] = False,
    no_edge: Annotated[
        bool, typer.Option("--no-edge-solution", help="Trim at the top edge instead.")
    ] = False,
    seed: SeedOpt = 0,
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    _check_positive("--size", size)
    if not 0 <= rsc < 0.5:
        from cellwall.formats.errors import InputError

        raise InputError(f"--rsc must be in [0, 0.5), got {rsc:g}")
    from cellwall.tools.patterns.model_io import pattern_model
    from cellwall.tools.patterns.structured import tri_grid

    src, dom = _domain(input)
    if rows not in ("L", "equilateral"):
        from cellwall.formats.errors import InputError

        raise InputError(f"--rows must be L or equilateral, got {rows!r}")
    g = tri_grid(dom, size, rsc, seed, lean, fit_height, not no_edge, rows=rows)
    m = pattern_model(
        dom,
        g.xy,
        g.lines,
        g.offsets,
        g.cells,
        src,
        meta={
            "pattern": "tri",
            "grid_size": repr(g.size),
            "row_height": repr(g.info["row_height"]),
        },
    )
    _finish(
        m,
        output,
        to,
        f"tri grid L = {g.size:.6g} m (rounded from {size:g}), rows {g.info['row_height']:.6g} m "
        f"apart ({rows}), mean line {g.info['mean_line']:.4g} m, {len(g.xy)} points, "
        f"{g.info['projected']} projected to / {g.info['moved_down']} moved down from the top edge",
    )


@app.command(help="Rectangular 'beam-column' grid (7.7): columns and rows at whole divisions.")
@cli.guarded
def rect(
    input: DomainArg = None,
    size_u: Annotated[float, typer.Option("--size-u", help="Column spacing (m).")] = 5.0,
    size_v: Annotated[float, typer.Option("--size-v", help="Row spacing (m).")] = 5.0,
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    _rectangular("rect", input, size_u, size_v, output, to)


@app.command(help="Brick-like grid (7.7): continuous rows, verticals offset by half a brick.")
@cli.guarded
def brick(
    input: DomainArg = None,
    size_u: Annotated[float, typer.Option("--size-u", help="Brick length (m).")] = 5.0,
    size_v: Annotated[
        float, typer.Option("--size-v", help="Beam spacing in a bay, or course height (m).")
    ] = 2.5,
    continuous: Annotated[
        str,
        typer.Option(
            "--continuous",
            help="'columns' (thesis 7.7: the beam-column grid with the beams of "
            "neighbouring bays offset by half --size-v) or 'rows' (continuous rows, "
            "verticals offset by half --size-u). Default columns.",
        ),
    ] = "columns",
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    if continuous not in ("columns", "rows"):
        from cellwall.formats.errors import InputError

        raise InputError(f"--continuous must be columns or rows, got {continuous!r}")
    _rectangular("brick", input, size_u, size_v, output, to, continuous=continuous)


def _rectangular(pattern: str, input, size_u: float, size_v: float, output, to, **kw) -> None:
    """The rect and brick grids: build, wrap as a pattern model, write."""
    _check_positive("--size-u", size_u)
    _check_positive("--size-v", size_v)
    from cellwall.tools.patterns import structured
    from cellwall.tools.patterns.model_io import pattern_model

    src, dom = _domain(input)
    g = getattr(structured, f"{pattern}_grid")(dom, size_u, size_v, **kw)
    m = pattern_model(dom, g.xy, g.lines, g.offsets, g.cells, src, meta={"pattern": pattern})
    _finish(
        m,
        output,
        to,
        f"{pattern} grid {g.info['size_u']:.6g} x {g.info['size_v']:.6g} m"
        + (f" (continuous {kw['continuous']})" if "continuous" in kw else "")
        + f", {len(g.xy)} points",
    )


def _field(dom, size, size_u, size_v, region, image, image_range, results, rule, results_on, grade):
    from cellwall.tools.patterns.model_io import size_field

    return size_field(
        dom,
        size,
        size_u,
        size_v,
        region,
        image,
        image_range,
        results,
        rule,
        results_on,
        grade,
        cli.read_input,
    )


@app.command(help="Attract-and-repel points (6.4.1) following a size field; count estimated.")
@cli.guarded
def springs(
    input: DomainArg = None,
    size: LocalSize = None,
    size_u: SizeU = None,
    size_v: SizeV = None,
    region: Regions = None,
    image: Image = None,
    image_range: ImageRange = None,
    from_results: Results = None,
    rule: Rule = None,
    results_on: ResultsOn = None,
    grade: Grade = 0.2,
    iterations: Annotated[int, typer.Option("--iterations", help="Most spring steps.")] = 20,
    count: Annotated[
        int | None, typer.Option("--count", help="Interior points (default: estimated).")
    ] = None,
    pressure: Annotated[
        float,
        typer.Option(
            "--pressure",
            help="0: the thesis's attract and repel springs. P > 0: repelling springs "
            "whose rest lengths fill the area with P extra (DistMesh), better shapes.",
        ),
    ] = 0.0,
    seed: SeedOpt = 0,
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    from cellwall.tools.patterns.model_io import pattern_model
    from cellwall.tools.patterns.unstructured import springs as run

    src, dom = _domain(input)
    field = _field(
        dom, size, size_u, size_v, region, image, image_range, from_results, rule, results_on, grade
    )
    xy, fixed, info = run(
        dom,
        field,
        seed=seed,
        iterations=iterations,
        count=count,
        pressure=pressure,
        progress=progress("springs", iterations),
    )
    m = pattern_model(
        dom, xy, source_model=src, node_cols={"h": field(xy)}, meta={"pattern": "springs"}
    )
    _finish(
        m,
        output,
        to,
        f"springs: {info['boundary']} boundary + {info['interior']} interior points "
        f"(estimate {info['estimate']:.0f}), {info['iterations']} steps, "
        f"{info['reinserted']} re-inserted",
    )


@app.command(help="Circle packing 2 (Appendix A): selection and removal from a dense grid.")
@cli.guarded
def packing(
    input: DomainArg = None,
    size: LocalSize = None,
    size_u: SizeU = None,
    size_v: SizeV = None,
    region: Regions = None,
    image: Image = None,
    image_range: ImageRange = None,
    from_results: Results = None,
    rule: Rule = None,
    results_on: ResultsOn = None,
    grade: Grade = 0.2,
    ratio: Annotated[
        float, typer.Option("--ratio", help="Circle diameter / local distance.")
    ] = 0.69,
    seed: SeedOpt = 0,
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    _check_positive("--ratio", ratio)
    import numpy as np

    from cellwall.tools.patterns.model_io import pattern_model
    from cellwall.tools.patterns.unstructured import boundary_points
    from cellwall.tools.patterns.unstructured import packing as run

    src, dom = _domain(input)
    field = _field(
        dom, size, size_u, size_v, region, image, image_range, from_results, rule, results_on, grade
    )
    b = boundary_points(dom, field)
    inner = run(dom, field, seed=seed, ratio=ratio, fixed=b)
    xy = np.vstack([b, inner])
    m = pattern_model(
        dom, xy, source_model=src, node_cols={"h": field(xy)}, meta={"pattern": "packing"}
    )
    _finish(
        m,
        output,
        to,
        f"packing: {len(b)} boundary + {len(inner)} interior points "
        f"(estimate {field.count_estimate(dom):.0f})",
    )


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
