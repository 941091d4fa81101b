"""cw-members: member design (thesis 7.6) and the design-case principle (7.7)."""

from __future__ import annotations

from . import cli
from . import options as opt

app = cli.make_app("cw-members")

HELP = """Size the RHS wall thicknesses of a loaded wall model (thesis 7.6), or find the
smallest uniform section that still passes (the design principle of thesis 7.7).

\b
--method stress  each line takes the thinnest candidate whose von Mises stress stays
                 within the allowable (groups by stress range), iterated with re-analysis
--method region  the wall is cut into --regions bands along --region-axis; each band
                 takes the thinnest candidate sufficient for all its lines
--method zone    as stress, then every line takes the thickest need of the lines sharing
                 a node with it: regions of one profile around the demanding lines
--method line    as stress, from a 1 mm ladder between the thinnest and thickest candidate
--uniform        scale the uniform section (D/t fixed) down until a criterion fails

Candidates keep the outer size D x B; the start thickness is a candidate too, so a
passing uniform start never gets heavier. Criteria (--criteria): von Mises <= --allowable
(a line criterion: each line sized) and the first buckling factor >= --buckling-min (a
global one: the thinnest candidate is raised until it passes), under --case (ULS); add
'deflection' for span / --deflection-ratio under SLS. Writes the sized and re-analysed
model; --report writes a workbook with groups, weights, utilisation histogram and
iterations; --dxf a drawing with a layer and colour per thickness group. --lower-bound
also sizes every line on its own, continuously between the thinnest and thickest
candidate (a fully stressed design with buckling and deflection), and the 3, 4 and
6-group designs over that range: the report says how much heavier each is."""


Method = opt.choose("--method", "stress|region|zone|line", "How lines are grouped (see above).")
Thicknesses = opt.option(
    "--thicknesses", "MM,...", "Candidate wall thicknesses in mm, comma separated.", str
)
Uniform = opt.flag("--uniform", "Design principle of 7.7: reduce a uniform section (D/t fixed).")
Criteria = opt.option(
    "--criteria", "KEY,...", "Criteria sized against: stress, buckling, deflection, ...", str
)
MaxIter = opt.count(
    "--max-iter", "Most sizing rounds (each re-analyses the wall) before a criterion is raised."
)
Regions = opt.count("--regions", "Number of regions for --method region.")
RegionAxis = opt.choose("--region-axis", "z|u|x|y", "Region bands along this axis.")
StartCandidate = opt.flag(
    "--start-candidate/--no-start-candidate",
    "Keep the start thickness (--t or the model's) as a candidate, so a passing uniform start "
    "never gets heavier; --no-start-candidate: only --thicknesses (the thesis's groups).",
)
MatchWeight = opt.path(
    "--match-weight",
    "Uniform section of the same D whose steel weight equals that of a solved MODEL (thesis "
    "7.5: comparisons at equal self-weight); then re-analyse.",
    "MODEL",
)
LowerBound = opt.flag(
    "--lower-bound",
    "Also the fully stressed continuous sizing (a lower bound) and the 3, 4, 6-group "
    "designs, and how much heavier each is than the bound.",
)
GroupDxf = opt.path("--dxf", "Also write a DXF with a layer per thickness group.")


Case = opt.option("--case", "CASE", "Design case or combination.", str)


@cli.command(app, HELP)
def members(
    input: opt.Input = "-",
    io: dict = opt.IO,
    method: Method = "stress",
    thicknesses: Thicknesses = "24,18,14,8",
    uniform: Uniform = False,
    section: dict = opt.SECTION,
    limits: dict = opt.CRITERIA,
    criteria: Criteria = "stress,buckling",
    case: Case = "ULS",
    max_iter: MaxIter = 10,
    regions: Regions = 3,
    region_axis: RegionAxis = "z",
    convention: opt.Stress = "thin-walled",
    start_candidate: StartCandidate = True,
    match_weight: MatchWeight = None,
    lower_bound: LowerBound = False,
    report: opt.Report = None,
    dxf: GroupDxf = None,
) -> None:
    output, from_, to = io["output"], io["from_"], io["to"]
    import numpy as np

    from cellwall.formats.errors import InputError
    from cellwall.formats.sections import rhs

    from .design import analysis as A
    from .design import criteria as C
    from .design import members as M
    from .design import report as R
    from .design.validity import check_model

    if report:
        from cellwall.formats.workbook import require_extension

        require_extension(report, 3, "the design report (--report)")
    cands = _thicknesses(thicknesses)
    if method == "line":
        lo, hi = min(cands), max(cands)
        cands = tuple(np.arange(round(lo * 1000), round(hi * 1000) + 1) / 1000)
    keys = tuple(k.strip() for k in criteria.split(",") if k.strip())
    chosen = C.thesis_criteria(**limits, stress_case=case, buckling_case=case, keys=keys)
    allowable = limits["allowable"]
    settings = M.SizingSettings(
        method=method,
        candidates=cands,
        allowable=allowable,
        buckling_min=limits["buckling_min"],
        case=case,
        max_iter=max_iter,
        regions=regions,
        region_axis=region_axis,
        convention=convention,
        criteria=chosen,
        start_candidate=start_candidate,
    )
    cli.check_outputs(cli.resolve_output(output), report, dxf)
    model = cli.read_input(input, from_)
    A.prepare_supports(model, None)
    for w in check_model(model):
        cli.warn(w)
    default = rhs(section["D"], section["t"], section["B"])
    if match_weight:
        ref = cli.read_input(match_weight)
        try:
            sp, an = M.equal_weight(model, default, ref, settings)
        except InputError as e:
            raise e.located(match_weight) from None
        cli.info(
            f"equal weight: {sp.name} (t {sp.t * 1000:.2f} mm) gives {A.steel_weight(an):.1f} t, "
            f"the weight of {match_weight}"
        )
        iterations, thickness = [], np.full(len(model.lines), sp.t)
    elif uniform:
        red = M.uniform_reduction(
            model,
            M.uniform_start(model, default),
            settings,
            log=lambda r: cli.detail(
                f"scale {r[0]:.4f}: max vM {r[1]:.1f} MPa, buckling {r[2]:.2f} "
                f"{'pass' if r[3] else 'fail'}"
            ),
        )
        an, sp = red.analysis, red.section
        cli.info(
            f"design principle (7.7): last passing uniform section {sp.name} "
            f"(D {sp.D * 1000:.1f} mm, t {sp.t * 1000:.2f} mm, scale {red.scale:.3f}); "
            f"just below it fails: {red.governing}; {len(red.trials)} analyses"
        )
        iterations, thickness = [], np.full(len(model.lines), sp.t)
    else:
        bar = cli.progress("sizing", max_iter)
        res = M.size_members(model, default, settings, log=lambda it: _log(it, bar))
        bar.done()
        an, iterations, thickness = res.analysis, res.iterations, res.thickness
        state = "converged" if res.converged else "stopped at the iteration cap"
        if res.oscillation:
            state += " (oscillation: thicker choice kept)"
        cli.info(
            f"member design ({method}): {state} after {len(iterations) - 1} iterations; "
            f"steel {A.steel_weight(an):.1f} t (uniform start {res.start_weight:.1f} t)"
            + (f"; {res.note}" if res.note else "")
        )
    crit = C.check(an, chosen)
    out = A.write_results(an, crit)
    groups = M.group_table(an, thickness, case)
    out.tables["member_groups"] = groups
    out.meta["sections"] = " ".join(sorted(set(out.lines["section"].astype(str).tolist())))
    cli.info("groups:\n" + R.groups_text(groups))
    cli.info("summary:\n" + R.summary_text(out.tables["summary"]))
    cli.info("criteria:\n" + R.criteria_text(crit))
    lower = (
        _lower_bound(model, default, settings, cands, A.steel_weight(an)) if lower_bound else None
    )
    if report:
        sheets = R.members_tables(groups, iterations, an, case, allowable, lower)
        cli.save_tables(sheets, report, "the design report (--report)")
    if dxf:
        R.write_group_dxf(out, thickness, dxf)
        cli.info(f"wrote {dxf}")
    cli.write_output(out, output, to)


def _log(it, bar) -> None:
    bar(it.number)
    cli.detail(
        f"iteration {it.number}: {it.weight:.1f} t, max vM {it.max_von_mises:.1f} MPa, "
        f"buckling {it.buckling:.2f}, {it.changed} lines changed"
    )


def _lower_bound(model, default, settings, cands, weight: float):
    from .design import fsd
    from .design import report as R

    res, table = fsd.lower_bound(
        model, default, settings, (min(cands), max(cands)), {"this design": weight}
    )
    if res.converged and not res.note:
        state = "converged: every criterion within 0.1 % of its limit"
    else:
        state = "converged" if res.converged else "stopped at the iteration cap"
    cli.info(
        f"lower bound (fully stressed, {len(res.iterations)} analyses, {state}"
        + (f"; {res.note}" if res.note else "")
        + "):\n"
        + R.lower_bound_text(table)
    )
    return table


def _thicknesses(text: str) -> tuple[float, ...]:
    """Candidate thicknesses (m) from 'mm,mm,...'."""
    from cellwall.formats.errors import InputError

    try:
        cands = tuple(float(x) / 1000 for x in text.split(",") if x.strip())
    except ValueError:
        raise InputError(f"--thicknesses must be numbers in mm, got {text!r}") from None
    if not cands or min(cands) <= 0:
        raise InputError("--thicknesses must be > 0")
    return cands


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
