"""cw-loft: the wall surface from its bottom and top boundary curves (thesis 6.1), its
unfolded domain (6.4.3) and the fabrication segments; the SNHM default with no input."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli
from . import options as opt

app = cli.make_app("cw-loft")

HELP = (
    "Loft the ruled wall surface between a bottom and a top curve and write the surface "
    "file that cw-grid, cw-mesh, cw-uvmap and cw-loads read.\n\n"
    "Curves: two control-point files BOTTOM TOP (one 'x y z' per line, in sequence along "
    "the curve, both in the same direction, as exported from Rhino), or one DXF holding "
    "both (SPLINE, POLYLINE, ARC or LINE chain; layers BOTTOM and TOP unless --bottom-layer/"
    "--top-layer; in the unit of its $INSUNITS, or --units). No curves: the built-in SNHM "
    "reconstruction. Curves are B-splines by poles with clamped uniform knots. Units: m."
)


Degree = opt.option(
    "--degree",
    "N",
    "Degree of the B-spline curves (1 to 5).",
    int,
    opt.check(lambda v: 1 <= v <= 5, "must be 1 to 5"),
)
TopLaw = opt.option(
    "--top-law",
    "FILE|thesis",
    "Impose the top heights by a law of plan length along the top curve: a 'length height' "
    "table file (m, piecewise linear) or 'thesis' for Z = 15 + 18 L/118 (L <= 118 m), else 33 "
    "m.",
    str | None,
)
RoofSpan = opt.option(
    "--roof-span",
    "FILE",
    "Roof span law: 'length span' table (m) against plan length along the top edge, for the "
    "roof loads (thesis 7.4).",
    str | None,
)
BottomLayer = opt.option("--bottom-layer", "LAYER", "DXF layer of the bottom curve.", str)
TopLayer = opt.option("--top-layer", "LAYER", "DXF layer of the top curve.", str)
Dxf = opt.path("--dxf", "Also write a DXF of the curves, rulings and the domain outline (in u, v).")
Segments = opt.option(
    "--segments",
    "NU NV",
    "Cut the surface into NU x NV fabrication pieces (thesis 6.1): a [segments] table in the "
    "surface file, and --report (workbook) and/or --segments-dxf.",
    tuple[int, int] | None,
)
Report = opt.path("--report", "The pieces table, one row per piece (.xlsx, .csv, .tsv).")
SegmentsDxf = opt.path("--segments-dxf", "Pieces to DXF, one layer per piece.")


@cli.command(app, HELP)
def loft(
    curves: Annotated[
        list[str] | None,
        typer.Argument(
            metavar="CURVE", help="BOTTOM TOP point files, or one DXF; none = the SNHM default."
        ),
    ] = None,
    output: opt.Output = None,
    degree: Degree = 3,
    top_law: TopLaw = None,
    roof_span: RoofSpan = None,
    bottom_layer: BottomLayer = "BOTTOM",
    top_layer: TopLayer = "TOP",
    dxf: Dxf = None,
    segments: Segments = None,
    report: Report = None,
    segments_dxf: SegmentsDxf = None,
    to: opt.To = None,
    units: opt.Units = None,
    chord: opt.Chord = None,
    segments_xlsx: Annotated[str | None, typer.Option("--segments-xlsx", hidden=True)] = None,
) -> None:
    from cellwall.formats.errors import InputError

    segments_xlsx = report or segments_xlsx  # --segments-xlsx: the old spelling
    if segments is None and (segments_xlsx or segments_dxf):
        raise InputError("--report/--segments-xlsx/--segments-dxf need --segments NU NV")
    if segments_xlsx:
        from cellwall.formats.workbook import require_extension

        require_extension(segments_xlsx, 1, "the segments table (--report)")
    if segments is not None and min(segments) < 1:
        raise InputError("--segments NU NV must be positive integers")
    target = cli.resolve_output(output)
    layers = (bottom_layer, top_layer, units, chord)
    surface = _surface(curves or [], degree, top_law, roof_span, layers)

    from cellwall.tools.surface.file import to_model

    model = to_model(surface)
    pieces = None
    if segments is not None:
        from cellwall.tools.surface.segments import segments as cut
        from cellwall.tools.surface.segments import segments_table

        pieces = cut(surface, *segments)
        model.tables["segments"] = segments_table(pieces)
    model.provenance.append(cli.command_line())
    _write_all(model, surface, target, to, dxf, pieces, segments_xlsx, segments_dxf)
    _summary(model, surface, pieces)


def _summary(model, surface, pieces) -> None:
    fig = surface.figures()
    cli.info(
        f"{model.meta.get('name', 'surface')}: wall length {fig['top_length']:.2f} m along the "
        f"top, {fig['L_inner']:.2f} m at the base; height {fig['z_bottom']:.2f} to "
        f"{fig['H_max']:.2f} m; area {fig['area']:.1f} m2"
    )
    cli.detail(f"top edge height {fig['H_min_top']:.3f} .. {fig['H_max']:.3f} m")
    cli.detail(
        f"lean from vertical (outward +) min/mean/max {fig['lean_min_deg']:.3f} / "
        f"{fig['lean_mean_deg']:.3f} / {fig['lean_max_deg']:.3f} deg"
    )
    cli.detail(
        f"developability: normal twist along a ruling up to {fig['twist_max_deg']:.4f} deg "
        "(0 = developable)"
    )
    cli.detail(
        f"mapping increment: L_inner {fig['L_inner']:.4f} m, L_outer {fig['L_outer']:.4f} m "
        f"(cut at H_max {fig['H_max']:.3f} m)"
    )
    if pieces is not None:
        cli.info(f"{len(pieces)} segments, total area {sum(p.area for p in pieces):.1f} m2")


def _write_all(model, surface, target, to, dxf, pieces, segments_xlsx, segments_dxf) -> None:
    """Write every output to a temporary file first; rename them all only if all worked."""
    from cellwall.formats.io import atomic_paths, write_model
    from cellwall.formats.registry import carrier_for

    jobs = []
    if target != "-":
        fmt = carrier_for(target, to, role="write").name  # by the extension, or --to
        jobs.append((target, lambda p: write_model(model, p, fmt)))
    if dxf:
        from cellwall.tools.surface.drawing import surface_dxf

        jobs.append((dxf, lambda p: surface_dxf(surface, p)))
    if pieces is not None:
        from cellwall.tools.surface.drawing import segments_dxf as seg_dxf
        from cellwall.tools.surface.segments import segments_xlsx as seg_xlsx

        if segments_xlsx:
            jobs.append((segments_xlsx, lambda p: seg_xlsx(pieces, p)))
        if segments_dxf:
            jobs.append((segments_dxf, lambda p: seg_dxf(pieces, p)))
    paths = [p for p, _ in jobs]
    if len(set(paths)) != len(paths):
        from cellwall.formats.errors import InputError

        raise InputError(f"the same output path is given twice: {' '.join(paths)}")
    with atomic_paths(paths) as tmps:
        for tmp, (_, job) in zip(tmps, jobs, strict=True):
            job(tmp)
    if target == "-":
        write_model(model, "-", to)
    for p in paths:
        cli.info(f"wrote {p}")


def _surface(curves, degree, top_law, roof_span, layers):
    """The lofted surface; ``layers``: the DXF's bottom and top layers, units, chord."""
    from cellwall.formats.errors import InputError
    from cellwall.tools.surface.build import loft as build
    from cellwall.tools.surface.build import read_law
    from cellwall.tools.surface.curves import read_dxf_curves, read_point_file
    from cellwall.tools.surface.snhm import THESIS_LAW_TABLE

    law = None
    if top_law == "thesis":
        law = THESIS_LAW_TABLE.copy()
    elif top_law is not None:
        law = read_law(top_law, ("length", "height"))
    span = read_law(roof_span, ("length", "span")) if roof_span else None
    if not curves:
        if law is not None or degree != 3:
            cli.warn("no curves given: --top-law and --degree ignored (the SNHM default)")
        from cellwall.tools.surface import snhm_surface

        surface = snhm_surface()
        if span is not None:  # a copy: the cached default stays as shipped
            from dataclasses import replace

            surface = replace(surface, span_law=span)
        cli.info("no curves given: the built-in SNHM reconstruction (see docs/surface.md)")
        return surface
    if len(curves) == 1 and curves[0].lower().endswith(".dxf"):
        from cellwall.tools.surface.curves import reverse, reversed_against

        bottom, top = read_dxf_curves(curves[0], *layers[:2], degree, *layers[2:])
        for c in (bottom, top):
            if c.note:
                cli.warn(c.note)
        if reversed_against(bottom, top):  # DXF curves have no reliable direction
            top = reverse(top)
            cli.detail("top curve reversed to run the same way as the bottom curve")
    elif layers[2] is not None or layers[3] is not None:
        raise InputError("--units and --chord apply to a DXF of the curves only")
    elif len(curves) == 2:
        bottom, top = read_point_file(curves[0]), read_point_file(curves[1])
    else:
        raise InputError(f"give two point files BOTTOM TOP or one DXF ({len(curves)} inputs given)")
    name = {"name": "surface", "source": " ".join(curves)}
    return build(bottom, top, degree, law, span, name)


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
