"""cw-mesh: lines (beams) and cells (polygons) from grid points; modifications; clean;
the quality check."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli
from . import options as opt

app = cli.make_app(
    "cw-mesh",
    "Lines and cells from the points of cw-grid, in the unfolded domain (thesis 6.2.2, "
    "6.3, 6.4.2, 7.5, 8.1.3): delaunay, voronoi (clipped to the domain), cvt (centroidal "
    "Voronoi), hex (hexagons at the thirds of triangles); insert-triangles, double-up, "
    "combine on a selection (in the domain, or on a mapped 3-D model with its u v columns, "
    "keeping planar cells planar); clean; check (quality report).",
)
cli.add_group_version(app)

LocalSize = Annotated[
    float | None,
    typer.Option(
        "--size", "-L", metavar="M", callback=opt.positive, help="Constant target distance (m)."
    ),
]


def _read(input: str, from_: str | None):
    return cli.read_input(input, from_), "<stdin>" if input == "-" else input


def _write(model, output, to, summary: str) -> None:
    cli.info(summary)
    cli.write_output(model, output, to)


def _step_command(step: str, help: str) -> None:
    """Declare the cw-mesh step ``step`` (model -> model) of tools/patterns/steps.py."""

    @cli.command(app, help, name=step)
    def command(input: opt.Input = "-", io: dict = opt.IO) -> None:
        from cellwall.tools.patterns import steps

        m, summary = getattr(steps, f"{step}_step")(*_read(input, io["from_"]))
        cli.record(m, step)
        _write(m, io["output"], io["to"], summary)


_step_command("delaunay", "Delaunay triangulation (Qhull) of the points, clipped to the domain.")
_step_command(
    "voronoi", "Voronoi diagram of the points clipped to the domain (boundary cells closed)."
)
_step_command(
    "hex", "Hexagons at the thirds of the triangle cells (6.2.2); 2-D or mapped 3-D input."
)


Iterations = opt.count(
    "--iterations",
    "Most Lloyd steps of the main phase (each moves every site once); up to 25 more follow to "
    "clear 4- and 8-sided interior cells (the summary counts all).",
)
Relax = opt.option(
    "--relax",
    "W",
    "Over-relaxation (1 = Lloyd, < 2).",
    float,
    opt.check(lambda v: 0 < v < 2, "must be in (0, 2)"),
)
Emit = opt.choose("--emit", "voronoi|delaunay|points", "Cells, triangles or points.")


@cli.command(
    app,
    "Centroidal Voronoi (Lloyd, over-relaxed) with density 1/h^4; boundary points fixed. "
    "Target size h: the nodes' h from cw-grid, or the size options.",
)
def cvt(
    input: opt.Input = "-",
    field: dict = opt.SIZE_FIELD,
    iterations: Iterations = 30,
    relax: Relax = 1.7,
    emit: Emit = "voronoi",
    io: dict = opt.IO,
) -> None:
    output, from_, to = io["output"], io["from_"], io["to"]
    from cellwall.tools.patterns.steps import cvt_step

    bar = cli.progress("cvt", iterations)
    m, summary = cvt_step(
        *_read(input, from_),
        iterations=iterations,
        relax=relax,
        emit=emit,
        progress=bar,
        **field,
    )
    bar.done()
    cli.record(m, "cvt", size=field["size"], iterations=iterations, relax=relax)
    _write(m, output, to, summary)


def _modify(step, input, io, selection, **kw) -> None:
    from cellwall.tools.patterns import selection as S

    model, source = _read(input, io["from_"])
    results = selection["results"]
    res = cli.read_input(results) if results is not None else None
    m, summary = getattr(S, step)(model, source, selection, res, **kw)
    cli.record(m, step.removesuffix("_step").replace("_", "-"))
    _write(m, io["output"], io["to"], summary)


Cut = opt.option(
    "--cut",
    "F",
    "Fraction of each line cut off (0..0.5).",
    float,
    opt.check(lambda v: 0 < v <= 0.5, "must be in (0, 0.5]"),
)


@cli.command(
    app, "Cut out the selected nodes: each becomes a triangle (6.3.1).", name="insert-triangles"
)
def insert_triangles(
    input: opt.Input = "-",
    selection: dict = opt.SELECTION,
    cut: Cut = 1 / 3,
    io: dict = opt.IO,
) -> None:
    _modify("insert_triangles_step", input, io, selection, cut=cut)


@cli.command(
    app, "Subdivide the selected cells into hexagons a third the size (6.3.2).", name="double-up"
)
def double_up(input: opt.Input = "-", selection: dict = opt.SELECTION, io: dict = opt.IO) -> None:
    _modify("double_up_step", input, io, selection)


@cli.command(
    app, "Voronoi plus the Delaunay segments between selected cells, split at crossings (8.1.3)."
)
def combine(input: opt.Input = "-", selection: dict = opt.SELECTION, io: dict = opt.IO) -> None:
    _modify("combine_step", input, io, selection)


Merge = opt.option("--merge", "M", "Merge nodes closer than this (m).", float, opt.non_negative)
Collapse = opt.option(
    "--collapse", "F", "Collapse lines shorter than this x local size.", float, opt.non_negative
)


@cli.command(app, "Merge coincident nodes, drop repeated/zero-length lines, collapse short lines.")
def clean(
    input: opt.Input = "-",
    merge: Merge = 1e-6,
    collapse: Collapse = 0.25,
    size: LocalSize = None,
    io: dict = opt.IO,
) -> None:
    output, from_, to = io["output"], io["from_"], io["to"]
    from cellwall.tools.patterns.steps import clean_step

    model, _ = _read(input, from_)
    m, merged, summary = clean_step(model, merge, collapse, size)
    cli.info(merged)
    cli.record(m, "clean", merge=merge, collapse=collapse)
    _write(m, output, to, summary)


FailOn = opt.option("--fail-on", "RULES", "'min_angle_interior<30,hex_fraction<0.7'.", str | None)
Output = opt.path("-o --output", "The report: .xlsx, .csv, .tsv or .txt.")


@cli.command(
    app,
    "Quality report (7.5) on stderr; -o FILE.xlsx adds a sheet with every cell's sides, "
    "smallest angle and planarity (3-D); --fail-on gives exit 1.",
)
def check(
    input: opt.Input = "-",
    size: LocalSize = None,
    fail_on: FailOn = None,
    output: Output = None,
    from_: opt.From = None,
) -> None:
    import sys

    from cellwall.tools.patterns.quality import (
        failed_rules,
        model_report,
        parse_rules,
        write_report,
    )

    rules = parse_rules(fail_on) if fail_on else []
    cli.check_outputs(output)
    model, _ = _read(input, from_)
    r, per_cell = model_report(model, size)
    width = max(len(k) for k in r)
    if not cli.quiet():
        print(f"{'measure':<{width}}  value", file=sys.stderr)
        for k, v in r.items():
            print(f"{k:<{width}}  {v:.6g}", file=sys.stderr)
    if output is not None:
        write_report(r, output, per_cell)
        cli.info(f"wrote {output}")
    failed = failed_rules(r, rules)
    if failed:
        cli.fail("quality check failed: " + "; ".join(failed), 1)


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
