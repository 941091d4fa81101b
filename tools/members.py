"""cw-members: member design (thesis 7.6) and the design-case principle (7.7)."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli

app = cli.make_app("cw-members")

HELP = """Size the RHS wall thicknesses of a loaded wall model (thesis 7.6), or find the
smallest uniform section that still passes (the design principle of thesis 7.7).

\b
--method stress  each line takes the thinnest candidate whose von Mises stress stays
                 within the allowable (groups by stress range), iterated with re-analysis
--method region  the wall is cut into --regions bands along --region-axis; each band
                 takes the thinnest candidate sufficient for all its lines
--method line    as stress, from a 1 mm ladder between the thinnest and thickest candidate
--uniform        scale the uniform section (D/t fixed) down until a criterion fails

Candidates keep the outer size D x B; the start thickness is a candidate too, so a
passing uniform start never gets heavier. Criteria: von Mises <= --allowable and the
first buckling factor >= --buckling-min, under --case (ULS). Writes the sized and
re-analysed model; --report writes an xlsx with groups, weights, utilisation histogram
and iterations; --dxf a drawing with a layer and colour per thickness group."""


@app.command(help=HELP)
@cli.guarded
def members(
    input: cli.InputArg = "-",
    output: cli.OutputOpt = None,
    from_: cli.FromOpt = None,
    to: cli.ToOpt = None,
    method: Annotated[str, typer.Option(help="stress, region or line.")] = "stress",
    thicknesses: Annotated[
        str, typer.Option(help="Candidate wall thicknesses in mm, comma separated.")
    ] = "24,18,14,8",
    uniform: Annotated[
        bool, typer.Option(help="Design principle of 7.7: reduce a uniform section (D/t fixed).")
    ] = False,
    D: Annotated[float, typer.Option("--D", help="Start RHS depth D (m) for '-' lines.")] = 0.6,
    t: Annotated[
        float, typer.Option("--t", help="Start RHS thickness t (m) for '-' lines.")
    ] = 0.02,
    allowable: Annotated[float, typer.Option(help="Allowable von Mises stress (MPa).")] = 400.0,
    buckling_min: Annotated[float, typer.Option(help="Minimum buckling factor.")] = 6.0,
    case: Annotated[str, typer.Option(help="Design case or combination.")] = "ULS",
    max_iter: Annotated[int, typer.Option(help="Iteration cap.")] = 10,
    regions: Annotated[int, typer.Option(help="Number of regions for --method region.")] = 3,
    region_axis: Annotated[str, typer.Option(help="Region bands along z, u, x or y.")] = "z",
    stress: Annotated[str, typer.Option(help="Stress convention: thin-walled or gsa.")] = (
        "thin-walled"
    ),
    match_weight: Annotated[
        str | None,
        typer.Option(
            metavar="MODEL",
            help="Uniform section of the same D whose steel weight equals that of a solved "
            "MODEL (thesis 7.5: comparisons at equal self-weight); then re-analyse.",
        ),
    ] = None,
    report: Annotated[
        str | None, typer.Option(help="Write the design report (.xlsx: several sheets).")
    ] = None,
    dxf: Annotated[
        str | None, typer.Option(help="Write a DXF with a layer per thickness group.")
    ] = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import numpy as np

    from cellwall.formats.errors import InputError

    from .design import analysis as A
    from .design import members as M
    from .design.report import criteria_text, summary_text
    from cellwall.formats.sections import SectionSpec, rhs_name
    from .design.validity import check_model
    from .solve import prepare_supports

    try:
        cands = tuple(float(x) / 1000 for x in thicknesses.split(",") if x.strip())
    except ValueError:
        raise InputError(f"--thicknesses must be numbers in mm, got {thicknesses!r}") from None
    if not cands or min(cands) <= 0:
        raise InputError("--thicknesses must be > 0")
    if method == "line":
        lo, hi = min(cands), max(cands)
        cands = tuple(np.arange(round(lo * 1000), round(hi * 1000) + 1) / 1000)
    if region_axis not in ("z", "u", "x", "y"):
        raise InputError(f"--region-axis must be z, u, x or y, got {region_axis!r}")
    if regions < 1 or max_iter < 1:
        raise InputError("--regions and --max-iter must be >= 1")
    if report:
        from cellwall.formats.workbook import require_extension

        require_extension(report, 3, "the design report (--report)")
    settings = M.SizingSettings(
        method=method,
        candidates=cands,
        allowable=allowable,
        buckling_min=buckling_min,
        case=case,
        max_iter=max_iter,
        regions=regions,
        region_axis=region_axis,
        convention="gsa" if stress == "gsa" else "thin_walled",
    )
    model = cli.read_input(input, from_)
    prepare_supports(model, None)
    for w in check_model(model):
        cli.warn(w)
    default = SectionSpec(name=rhs_name(D, t), D=D, B=D, t=t)
    if match_weight:
        from cellwall.formats.io import read_model

        ref = read_model(match_weight)
        if "summary" not in ref.tables or len(ref.tables["summary"]) == 0:
            raise InputError("not a solved model (no summary table)", match_weight)
        target = float(ref.tables["summary"]["steel_t"][0])
        start = _uniform_start(model, default)
        tt = M.thickness_for_weight(model, target, start.D, start.B)
        sp = SectionSpec(name=rhs_name(start.D, tt, start.B), D=start.D, B=start.B, t=tt)
        m2 = model.copy()
        m2.lines["section"] = np.full(len(m2.lines), "-")
        m2.tables.pop("sections", None)
        an = M._analyse(m2, [sp], np.zeros(len(m2.lines), np.int64), settings)
        cli.info(
            f"equal weight: {sp.name} (t {tt * 1000:.2f} mm) gives {A.steel_weight(an):.1f} t, "
            f"the weight of {match_weight}"
        )
        iterations, thickness = [], np.full(len(model.lines), tt)
    elif uniform:
        red = M.uniform_reduction(
            model,
            _uniform_start(model, default),
            settings,
            log=lambda r: cli.detail(
                f"scale {r[0]:.4f}: max vM {r[1]:.1f} MPa, buckling {r[2]:.2f} "
                f"{'pass' if r[3] else 'fail'}"
            ),
        )
        an = red.analysis
        sp = red.section
        cli.info(
            f"design principle (7.7): last passing uniform section {sp.name} "
            f"(D {sp.D * 1000:.1f} mm, t {sp.t * 1000:.2f} mm, scale {red.scale:.3f}); "
            f"just below it fails: {red.governing}; {len(red.trials)} analyses"
        )
        iterations, thickness = [], np.full(len(model.lines), sp.t)
    else:
        res = M.size_members(
            model,
            default,
            settings,
            log=lambda it: cli.detail(
                f"iteration {it.number}: {it.weight:.1f} t, max vM {it.max_von_mises:.1f} MPa, "
                f"buckling {it.buckling:.2f}, {it.changed} lines changed"
            ),
        )
        an, iterations, thickness = res.analysis, res.iterations, res.thickness
        state = "converged" if res.converged else "stopped at the iteration cap"
        if res.oscillation:
            state += " (oscillation: thicker choice kept)"
        cli.info(
            f"member design ({method}): {state} after {len(iterations) - 1} iterations; "
            f"steel {A.steel_weight(an):.1f} t (uniform start {res.start_weight:.1f} t)"
            + (f"; {res.note}" if res.note else "")
        )
    crit = A.check_criteria(
        an,
        A.Criteria(
            allowable=allowable, buckling_min=buckling_min, stress_case=case, buckling_case=case
        ),
    )
    out = A.write_results(an, crit)
    groups = group_table(an, thickness)
    out.tables["member_groups"] = groups
    cli.info("groups:\n" + groups_text(groups))
    cli.info("summary:\n" + summary_text(out.tables["summary"]))
    cli.info("criteria:\n" + criteria_text(crit))
    if report:
        write_report(report, groups, iterations, an, case, allowable)
    if dxf:
        write_group_dxf(out, thickness, dxf)
    cli.write_output(out, output, to)


def _uniform_start(model, default):
    from cellwall.formats.sections import resolve

    specs, _ = resolve(model, default)
    return specs[0] if len(specs) == 1 else default


def group_table(an, thickness):
    import numpy as np

    from cellwall.formats.model import Table

    x = an.frame.nodes
    e = an.frame.elements
    length = np.linalg.norm(x[e[:, 1]] - x[e[:, 0]], axis=1)
    A_ = an.frame.section_properties()["A"]
    mass = A_ * length * an.frame.material.density / 1000
    vm = an.stresses[next(iter(an.stresses))].max
    uniq = np.unique(thickness)[::-1]
    rows = {"t_mm": [], "lines": [], "length_m": [], "steel_t": [], "max_von_mises": []}
    for t in uniq:
        sel = thickness == t
        rows["t_mm"].append(t * 1000)
        rows["lines"].append(int(sel.sum()))
        rows["length_m"].append(float(length[sel].sum()))
        rows["steel_t"].append(float(mass[sel].sum()))
        rows["max_von_mises"].append(float(np.nanmax(vm[sel])))
    t = Table({k: np.asarray(v) for k, v in rows.items()})
    t["lines"] = t["lines"].astype(np.int64)
    return t


def groups_text(t) -> str:
    rows = [f"  {'t [mm]':>7} {'lines':>6} {'length [m]':>11} {'steel [t]':>10}"]
    for k in range(len(t)):
        rows.append(
            f"  {t['t_mm'][k]:7.1f} {t['lines'][k]:6d} {t['length_m'][k]:11.1f} "
            f"{t['steel_t'][k]:10.2f}"
        )
    rows.append(
        f"  {'total':>7} {int(t['lines'].sum()):6d} {t['length_m'].sum():11.1f} "
        f"{t['steel_t'].sum():10.2f}"
    )
    return "\n".join(rows)


def write_report(path, groups, iterations, an, case, allowable) -> None:
    import numpy as np

    from cellwall.formats.workbook import Column, Sheet

    def total(c, v):
        return [*np.asarray(groups[c]).tolist(), v]

    u = an.stresses[case].max / allowable
    edges = np.append(np.arange(0, 1.01, 0.1), np.inf)
    hist, _ = np.histogram(np.nan_to_num(u), bins=edges)
    sheets = [
        Sheet(
            "groups",
            [
                Column("t", total("t_mm", "total"), "mm"),
                Column("lines", total("lines", int(groups["lines"].sum()))),
                Column("length", total("length_m", float(groups["length_m"].sum())), "m"),
                Column("steel", total("steel_t", float(groups["steel_t"].sum())), "t"),
                Column("max_von_mises", total("max_von_mises", None), "MPa"),
            ],
        ),
        Sheet(
            "iterations",
            [
                Column("iteration", np.array([it.number for it in iterations], np.int64)),
                Column("steel", np.array([it.weight for it in iterations], float), "t"),
                Column("max_von_mises", np.array([it.max_von_mises for it in iterations]), "MPa"),
                Column("buckling_factor", np.array([it.buckling for it in iterations], float)),
                Column("changed", np.array([it.changed for it in iterations], np.int64)),
            ],
        ),
        Sheet(
            "utilisation",
            [
                Column("from", edges[:-1], format="0.0"),
                Column("to", [float(h) if np.isfinite(h) else "above" for h in edges[1:]]),
                Column("lines", hist.astype(np.int64)),
            ],
        ),
    ]
    cli.save_tables(sheets, path, "the design report (--report)")


def write_group_dxf(model, thickness, path) -> None:
    import ezdxf
    import numpy as np

    from cellwall.formats.io import atomic_path

    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    ends = model.line_nodes()
    xyz = model.xyz
    uniq = np.unique(thickness)[::-1]
    for k, t in enumerate(uniq):
        layer = doc.layers.add(f"T{t * 1000:g}MM")
        layer.color = [1, 2, 3, 4, 5, 6, 30, 140, 200][k % 9]
    for k in range(len(ends)):
        msp.add_line(
            tuple(xyz[ends[k, 0]]),
            tuple(xyz[ends[k, 1]]),
            dxfattribs={"layer": f"T{thickness[k] * 1000:g}MM"},
        )
    with atomic_path(path) as tmp:
        doc.saveas(tmp)
    cli.info(f"wrote {path}")


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
