"""cw-loads: the load cases L1..L5 and combinations of thesis 7.4."""

from __future__ import annotations

from . import cli
from . import options as opt

app = cli.make_app("cw-loads")

HELP = """Write the load cases and combinations of thesis 7.4 into a mapped wall model.

\b
L1 self-weight   gravity on every line (from its section; the solver integrates it)
L2 roof dead     V = share x Qd x span x tributary length at the top-edge nodes
L3 roof live     V = share x Ql x span x tributary length
L4 glass weight  thickness = edge length L / 150 (L: --edge-length, else the mean line
                 length), x density x facade area per node (cells, or 1.3 L^2)
L5 wind          pressure x facade area per node, horizontal, one direction (default:
                 into the opening of the wall's plan), on the faces it meets, no suction
SLS = L1+L2+L3+L4+L5     ULS = 1.2 L1 + 1.2 L2 + 1.35 L3 + 1.2 L4 + 1.35 L5

The roof span law (span against length along the top edge) comes from --span-law, else
the model's roof_span table (written by cw-loft), else the built-in SNHM law. Prints the
total force of every case (kN), the glass rule and the wind's direction and loaded share
of the facade on stderr. Units: m, kN, kN/m2."""


SpanLaw = opt.path("--span-law", "Roof span law file: 'length span' per line (m).")
SpanFit = opt.flag("--span-fit", "Stretch the span law's lengths to the top edge length.")
RoofDead = opt.option(
    "--roof-dead", "KN/M2", "Roof dead load Qd (kN/m2): 15 concrete + 1 light + 8 soil.", float
)
RoofLive = opt.option("--roof-live", "KN/M2", "Roof live load Ql (kN/m2).", float)
RoofShare = opt.option("--roof-share", "F", "Share of the roof span carried by this wall.", float)
GlassDensity = opt.option("--glass-density", "KN/M3", "Glass unit weight (kN/m3).", float)
GlassRatio = opt.option("--glass-ratio", "N", "Largest unsupported glass span / thickness.", float)
GlassSpan = opt.choose(
    "--glass-span",
    "nominal|edge|diameter",
    "Span of the glass rule: 'nominal' (the edge length L), 'edge' (longest cell edge of "
    "the wall) or 'diameter' (largest cell diameter).",
)
EdgeLength = opt.option(
    "--edge-length",
    "M",
    "Nominal element/edge length L of the wall (m), for the glass and the 1.3 L^2 rule; "
    "default: the mean line length.",
    float | None,
    opt.positive,
)
GlassArea = opt.choose(
    "--glass-area",
    "cells|hex|hex-local",
    "Facade area per node: 'cells' (actual cells), 'hex' (thesis 7.4: 3 sqrt(3)/4 L^2 = "
    "1.3 L^2, L nominal) or 'hex-local' (L = mean length of the node's lines).",
)
GlassThickness = opt.option(
    "--glass-thickness", "M", "Impose the glass thickness (m).", float | None
)
WindPressure = opt.option("--wind-pressure", "KN/M2", "Wind pressure (kN/m2).", float)
WindDirection = opt.option(
    "--wind-direction",
    "DEG",
    "Direction the wind blows towards, in plan, degrees from +x; default: into the "
    "opening (from the midpoint between the wall's ends to the facade centroid).",
    float | None,
)
WindFaces = opt.choose(
    "--wind-faces",
    "exposed|normal",
    "Nodes the wind loads: 'exposed' (its upwind ray leaves the wall unobstructed: the "
    "faces it meets) or 'normal' (outward normal against the wind).",
)
WindAll = opt.flag("--wind-all", "Load every node, whatever --wind-faces.")
Combination = opt.option(
    "--combination -c",
    "NAME=EXPR",
    "Extra combination NAME=1.2*L1+1.35*L3 (repeatable); SLS and ULS are built in.",
    list[str] | None,
)


@cli.command(app, HELP)
def loads(
    input: opt.Input = "-",
    io: dict = opt.IO,
    span_law: SpanLaw = None,
    span_fit: SpanFit = False,
    roof_dead: RoofDead = 24.0,
    roof_live: RoofLive = 3.0,
    roof_share: RoofShare = 0.5,
    glass_density: GlassDensity = 25.0,
    glass_ratio: GlassRatio = 150.0,
    glass_span: GlassSpan = "nominal",
    edge_length: EdgeLength = None,
    glass_area: GlassArea = "cells",
    glass_thickness: GlassThickness = None,
    wind_pressure: WindPressure = 1.0,
    wind_direction: WindDirection = None,
    wind_faces: WindFaces = "exposed",
    wind_all: WindAll = (False),
    combination: Combination = None,
    report: opt.Report = None,
) -> None:
    output, from_, to = io["output"], io["from_"], io["to"]
    from .design import loads as L

    settings = L.LoadSettings(
        roof_dead=roof_dead,
        roof_live=roof_live,
        roof_share=roof_share,
        glass_density=glass_density,
        glass_ratio=glass_ratio,
        glass_span=glass_span,
        edge_length=edge_length,
        glass_area=glass_area,
        glass_thickness=glass_thickness,
        wind_pressure=wind_pressure,
        wind_direction=wind_direction,
        wind_faces=wind_faces,
        wind_all=wind_all,
        span_fit=span_fit,
    )
    if report:
        from cellwall.formats.workbook import require_extension

        require_extension(report, 1, "the load totals (--report)")
    extra = dict(L.parse_combination(c) for c in (combination or []))
    settings.combinations.update(extra)
    cli.check_outputs(cli.resolve_output(output), report)
    model = cli.read_input(input, from_)
    law, law_source = _span_law(model, span_law)
    rep = L.generate(model, law, settings, law_source)
    sw = model.steel_mass() * L.G  # t x m/s2 = kN
    totals = L.case_totals(model, sw)
    cli.info(
        f"top edge {rep.top_length:.2f} m, {rep.top_nodes} nodes, loaded roof area "
        f"{rep.roof_area:.1f} m2; glass {rep.glass_thickness * 1000:.1f} mm "
        + (
            "(given)"
            if glass_thickness is not None
            else f"(span {rep.largest_span:.2f} m / {glass_ratio:g}, rule {glass_span})"
        )
        + f"; facade {rep.facade_area:.1f} m2 ({glass_area})"
    )
    cli.info(
        f"wind {wind_pressure:g} kN/m2 towards {rep.wind_direction:.1f} deg "
        f"({rep.wind_direction_rule}), on {rep.wind_nodes} of {len(model.nodes)} nodes: "
        f"{100 * rep.wind_share:.1f} % of the facade loaded"
    )
    table = _totals_rows(model, totals)
    cli.info("load totals (kN):\n" + _format(table))
    if report:
        _write_report(report, table)
    cli.write_output(model, output, to)


def _span_law(model, path):
    from .design.loads import read_span_law, span_law_from_table

    if path:
        return read_span_law(path), path
    if "roof_span" in model.tables and len(model.tables["roof_span"]):
        return span_law_from_table(model.tables["roof_span"], "roof_span table"), "roof_span table"
    from .surface import load_surface

    surf = load_surface(None)
    t = surf.roof_span_table()
    return span_law_from_table(t, "built-in SNHM span law"), "built-in SNHM span law"


def _totals_rows(model, totals):
    titles = dict(
        zip(
            model.tables["cases"]["name"].tolist(),
            model.tables["cases"]["title"].tolist(),
            strict=True,
        )
    )
    rows = []
    for name, f in totals.items():
        rows.append((name, titles.get(name, "combination"), *(float(v) for v in f)))
    return rows


def _format(rows) -> str:
    head = f"  {'case':<6} {'title':<16} {'Fx':>12} {'Fy':>12} {'Fz':>12}"
    body = [f"  {r[0]:<6} {r[1]:<16} {r[2]:12.2f} {r[3]:12.2f} {r[4]:12.2f}" for r in rows]
    return "\n".join([head, *body])


def _write_report(path: str, rows) -> None:
    import numpy as np

    from cellwall.formats.workbook import Column, Sheet

    cols = list(zip(*rows, strict=True)) if rows else [()] * 5
    names, units = ("case", "title", "Fx", "Fy", "Fz"), ("-", "-", "kN", "kN", "kN")
    sheet = Sheet(
        "load totals",
        [
            Column(n, np.array(c, dtype=str if k < 2 else float), u)
            for k, (n, u, c) in enumerate(zip(names, units, cols, strict=True))
        ],
    )
    cli.save_tables([sheet], path, "the load totals (--report)")


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
