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
    "combine on a selection; clean; check (quality report).",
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


@cli.command(app, "Delaunay triangulation (Qhull) of the points, clipped to the domain.")
def delaunay(
    input: opt.Input = "-", output: opt.Output = None, from_: opt.From = None, to: opt.To = None
) -> None:
    from cellwall.tools.patterns.steps import delaunay_step

    m, summary = delaunay_step(*_read(input, from_))
    cli.record(m, "delaunay")
    _write(m, output, to, summary)


@cli.command(app, "Voronoi diagram of the points clipped to the domain (boundary cells closed).")
def voronoi(
    input: opt.Input = "-", output: opt.Output = None, from_: opt.From = None, to: opt.To = None
) -> None:
    from cellwall.tools.patterns.steps import voronoi_step

    m, summary = voronoi_step(*_read(input, from_))
    cli.record(m, "voronoi")
    _write(m, output, to, summary)


@cli.command(
    app,
    "Centroidal Voronoi (Lloyd, over-relaxed) with density 1/h^4; boundary points fixed. "
    "Target size h: the nodes' h from cw-grid, or the size options.",
)
def cvt(
    input: opt.Input = "-",
    size: LocalSize = None,
    size_u: opt.SizeU = None,
    size_v: opt.SizeV = None,
    region: opt.Regions = None,
    image: opt.Image = None,
    image_range: opt.ImageRange = None,
    grade: opt.Grade = 0.2,
    iterations: Annotated[
        int,
        typer.Option(
            "--iterations",
            metavar="N",
            callback=opt.at_least_one,
            help="Most Lloyd steps (each moves every site once).",
        ),
    ] = 30,
    relax: Annotated[
        float,
        typer.Option(
            "--relax",
            metavar="W",
            callback=opt._check(lambda v: 0 < v < 2, "must be in (0, 2)"),
            help="Over-relaxation (1 = Lloyd, < 2).",
        ),
    ] = 1.7,
    emit: Annotated[
        str,
        typer.Option(
            "--emit",
            metavar="voronoi|delaunay|points",
            callback=opt.choice("voronoi", "delaunay", "points"),
            help="Cells, triangles or points.",
        ),
    ] = "voronoi",
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
) -> None:
    from cellwall.tools.patterns.steps import cvt_step

    bar = cli.progress("cvt", iterations)
    m, summary = cvt_step(
        *_read(input, from_),
        iterations=iterations,
        relax=relax,
        emit=emit,
        progress=bar,
        grade=grade,
        size=size,
        size_u=size_u,
        size_v=size_v,
        regions=region,
        image=image,
        image_range=image_range,
    )
    bar.done()
    cli.record(m, "cvt", size=size, iterations=iterations, relax=relax)
    _write(m, output, to, summary)


@cli.command(app, "Hexagons at the thirds of the triangle cells (6.2.2); 2-D or mapped 3-D input.")
def hex(
    input: opt.Input = "-", output: opt.Output = None, from_: opt.From = None, to: opt.To = None
) -> None:
    from cellwall.tools.patterns.steps import hex_step

    m, summary = hex_step(*_read(input, from_))
    cli.record(m, "hex")
    _write(m, output, to, summary)


def _modify(step, what, input, from_, output, to, region, ids, field, results, **kw) -> None:
    from cellwall.tools.patterns import selection as S

    model, source = _read(input, from_)
    res = cli.read_input(results) if results is not None else None
    mask = S.select(model, source, what, region, ids, field, res, results)
    m, summary = getattr(S, step)(model, source, mask, **kw)
    cli.record(m, step.removesuffix("_step").replace("_", "-"))
    _write(m, output, to, summary)


@cli.command(
    app, "Cut out the selected nodes: each becomes a triangle (6.3.1).", name="insert-triangles"
)
def insert_triangles(
    input: opt.Input = "-",
    select_region: opt.SelRegion = None,
    select_ids: opt.SelIds = None,
    select_field: opt.SelField = None,
    results: opt.SelResults = None,
    cut: Annotated[
        float,
        typer.Option(
            "--cut",
            metavar="F",
            callback=opt._check(lambda v: 0 < v <= 0.5, "must be in (0, 0.5]"),
            help="Fraction of each line cut off (0..0.5).",
        ),
    ] = 1 / 3,
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
) -> None:
    _modify(
        "insert_triangles_step",
        "nodes",
        input,
        from_,
        output,
        to,
        select_region,
        select_ids,
        select_field,
        results,
        cut=cut,
    )


@cli.command(
    app, "Subdivide the selected cells into hexagons a third the size (6.3.2).", name="double-up"
)
def double_up(
    input: opt.Input = "-",
    select_region: opt.SelRegion = None,
    select_ids: opt.SelIds = None,
    select_field: opt.SelField = None,
    results: opt.SelResults = None,
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
) -> None:
    _modify(
        "double_up_step",
        "cells",
        input,
        from_,
        output,
        to,
        select_region,
        select_ids,
        select_field,
        results,
    )


@cli.command(
    app, "Voronoi plus the Delaunay segments between selected cells, split at crossings (8.1.3)."
)
def combine(
    input: opt.Input = "-",
    select_region: opt.SelRegion = None,
    select_ids: opt.SelIds = None,
    select_field: opt.SelField = None,
    results: opt.SelResults = None,
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
) -> None:
    _modify(
        "combine_step",
        "cells",
        input,
        from_,
        output,
        to,
        select_region,
        select_ids,
        select_field,
        results,
    )


@cli.command(app, "Merge coincident nodes, drop repeated/zero-length lines, collapse short lines.")
def clean(
    input: opt.Input = "-",
    merge: Annotated[
        float,
        typer.Option(
            "--merge",
            metavar="M",
            callback=opt.non_negative,
            help="Merge nodes closer than this (m).",
        ),
    ] = 1e-6,
    collapse: Annotated[
        float,
        typer.Option(
            "--collapse",
            metavar="F",
            callback=opt.non_negative,
            help="Collapse lines shorter than this x local size.",
        ),
    ] = 0.25,
    size: LocalSize = None,
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
) -> None:
    from cellwall.tools.patterns.steps import clean_step

    model, _ = _read(input, from_)
    m, merged, summary = clean_step(model, merge, collapse, size)
    cli.info(merged)
    cli.record(m, "clean", merge=merge, collapse=collapse)
    _write(m, output, to, summary)


@cli.command(
    app,
    "Quality report (7.5) on stderr; -o FILE.xlsx adds a sheet with every cell's sides, "
    "smallest angle and planarity (3-D); --fail-on gives exit 1.",
)
def check(
    input: opt.Input = "-",
    size: LocalSize = None,
    fail_on: Annotated[
        str | None,
        typer.Option(
            "--fail-on", metavar="RULES", help="'min_angle_interior<30,hex_fraction<0.7'."
        ),
    ] = None,
    output: Annotated[
        str | None,
        typer.Option(
            "-o", "--output", metavar="PATH", help="The report: .xlsx, .csv, .tsv or .txt."
        ),
    ] = None,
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
