"""cw-loads: the load cases L1..L5 and combinations of thesis 7.4."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli

app = cli.make_app("cw-loads")

HELP = """Write the load cases and combinations of thesis 7.4 into a mapped wall model.

\b
L1 self-weight   gravity on every line (from its section; the solver integrates it)
L2 roof dead     V = share x Qd x span x tributary length at the top-edge nodes
L3 roof live     V = share x Ql x span x tributary length
L4 glass weight  thickness = largest cell span / 150, x density x facade area per node
L5 wind          pressure x facade area per node, horizontal, windward side only
SLS = L1+L2+L3+L4+L5     ULS = 1.2 L1 + 1.2 L2 + 1.35 L3 + 1.2 L4 + 1.35 L5

The roof span law (span against length along the top edge) comes from --span-law, else
the model's roof_span table (written by cw-loft), else the built-in SNHM law. Prints the
total force of every case (kN) on stderr. Units: m, kN, kN/m2."""


@app.command(help=HELP)
@cli.guarded
def loads(
    input: cli.InputArg = "-",
    output: cli.OutputOpt = None,
    from_: cli.FromOpt = None,
    to: cli.ToOpt = None,
    span_law: Annotated[
        str | None,
        typer.Option(help="Roof span law file: 'length span' per line (m)."),
    ] = None,
    span_fit: Annotated[
        bool, typer.Option(help="Stretch the span law's lengths to the top edge length.")
    ] = False,
    roof_dead: Annotated[
        float, typer.Option(help="Roof dead load Qd (kN/m2): 15 concrete + 1 light + 8 soil.")
    ] = 24.0,
    roof_live: Annotated[float, typer.Option(help="Roof live load Ql (kN/m2).")] = 3.0,
    roof_share: Annotated[
        float, typer.Option(help="Share of the roof span carried by this wall.")
    ] = 0.5,
    glass_density: Annotated[float, typer.Option(help="Glass unit weight (kN/m3).")] = 25.0,
    glass_ratio: Annotated[
        float, typer.Option(help="Largest unsupported glass span / thickness.")
    ] = 150.0,
    glass_span: Annotated[
        str,
        typer.Option(help="Cell span: 'edge' (longest cell edge) or 'diameter'."),
    ] = "edge",
    glass_area: Annotated[
        str,
        typer.Option(help="Facade area per node: 'cells' (actual cells) or 'hex' (1.3 L^2)."),
    ] = "cells",
    glass_thickness: Annotated[
        float | None, typer.Option(help="Impose the glass thickness (m).")
    ] = None,
    wind_pressure: Annotated[float, typer.Option(help="Wind pressure (kN/m2).")] = 1.0,
    wind_direction: Annotated[
        float,
        typer.Option(help="Direction the wind blows towards, in plan, degrees from +x."),
    ] = 90.0,
    wind_all: Annotated[
        bool, typer.Option(help="Load every node, not only those facing the wind.")
    ] = False,
    combination: Annotated[
        list[str] | None,
        typer.Option(
            "--combination",
            "-c",
            help="Extra combination NAME=1.2*L1+1.35*L3 (repeatable); SLS and ULS are built in.",
        ),
    ] = None,
    report: Annotated[
        str | None,
        typer.Option(help="Also write the totals table here (.xlsx, .csv or .tsv)."),
    ] = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    from cellwall.formats.errors import InputError

    from .design import loads as L
    from cellwall.formats.sections import SectionSpec, resolve

    for name, v in (("--glass-span", glass_span), ("--glass-area", glass_area)):
        allowed = ("edge", "diameter") if name == "--glass-span" else ("cells", "hex")
        if v not in allowed:
            raise InputError(f"{name} must be one of {', '.join(allowed)}, got {v!r}")
    settings = L.LoadSettings(
        roof_dead=roof_dead,
        roof_live=roof_live,
        roof_share=roof_share,
        glass_density=glass_density,
        glass_ratio=glass_ratio,
        glass_span=glass_span,
        glass_area=glass_area,
        glass_thickness=glass_thickness,
        wind_pressure=wind_pressure,
        wind_direction=wind_direction,
        wind_all=wind_all,
        span_fit=span_fit,
    )
    if report:
        from cellwall.formats.workbook import require_extension

        require_extension(report, 1, "the load totals (--report)")
    extra = dict(L.parse_combination(c) for c in (combination or []))
    settings.combinations.update(extra)
    model = cli.read_input(input, from_)
    law, law_source = _span_law(model, span_law)
    rep = L.generate(model, law, settings, law_source)
    specs, index = resolve(model, SectionSpec(name="RHS600x20"))
    area = _areas(specs)[index]
    sw = L.self_weight_total(model, area, 7850.0)
    totals = L.case_totals(model, sw)
    cli.info(
        f"top edge {rep.top_length:.2f} m, {rep.top_nodes} nodes, loaded roof area "
        f"{rep.roof_area:.1f} m2; glass {rep.glass_thickness * 1000:.1f} mm "
        f"(largest cell span {rep.largest_span:.2f} m)"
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


def _areas(specs):
    import numpy as np

    return np.array([s.to_fe().A for s in specs])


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
