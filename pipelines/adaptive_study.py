"""The adaptive-pattern study (docs/adaptive.md): demand rules on the SNHM wall, each
against its own start.

    python pipelines/adaptive_study.py OUTDIR [--size 6.35] [--seed 1] [--iter 4]
        [--rules NAME,...] [--tol 0.005] [--grade 0.3]

The start is the uniform centroidal Voronoi wall of mean cell size --size (the pipeline's
default 6.35 m, the structured hex wall's L = 11 m), loaded with the true cell areas and
one glass (the start's nominal glass, kept for every wall), member-designed to von Mises
<= 400 MPa (ULS), buckling factor >= 6 (ULS) and deflection <= span / 200 (SLS) with the
candidates 30/24/18/14/8 mm (and the 20 mm start), as ``cw-members`` does. Each rule then
closes the loop: demand of the designed wall -> size field (tools/design/demand.py) ->
springs + CVT with the start's number of interior points (the same mean cell size) ->
map -> load -> design, until the steel mass has not improved by --tol for two
iterations or after --iter iterations; its best wall is compared with the start.

Writes OUTDIR/study.csv and study.md (rule, start and adaptive mass, change %,
iterations, criteria met), iterations.csv (every iteration's mass, CPU and wall seconds)
and the models of every step. Same seed, same table.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

DESIGN_MM = (30, 24, 18, 14, 8)


@dataclass(frozen=True)
class Rule:
    name: str
    measure: str
    h_low: float  # m at the least demanding nodes
    h_high: float  # m at the most demanding nodes
    knee: float = 0.0  # rank below which h_low holds
    absolute: str = ""  # a cw-grid rule on the measure's own values instead of ranks
    power: float = 0.0  # > 0: h = SIZE (demand / reference)^-power in [h_high, h_low]
    resize: bool = False  # h = local h x (demand / reference)^-power (multiplicative)

    def describe(self, size: float) -> str:
        """The size field in words (the table's column)."""
        lo, hi = self.h_high, self.h_low
        if self.resize:
            return f"h x ({self.measure}/ref)^-{self.power:g}, [{lo:g}, {hi:g}] m"
        if self.power:
            return f"{size:g} x ({self.measure}/ref)^-{self.power:g}, [{lo:g}, {hi:g}] m"
        if self.absolute:
            return "vm 100 -> 350 MPa: 8 -> 4.5 m"
        knee = f" from rank {self.knee:g}" if self.knee else ""
        return f"rank 0 -> 1{knee}: {self.h_low:g} -> {self.h_high:g} m"

    def text(self, size: float) -> str:
        from cellwall.tools.design import demand

        if self.resize:
            return demand.identity_rule(self.h_high, self.h_low)
        if self.absolute:
            return self.absolute
        if self.power:
            return demand.power_rule(size, self.power, self.h_high, self.h_low)
        return demand.rule_text(self.h_low, self.h_high, self.knee)


RULES = {
    r.name: r
    for r in (
        # pipelines/adaptive.sh's rule: uniform-section von Mises, 8 m at 100 MPa, 4.5 m at 350
        Rule("vm-uniform", "vm", 8.0, 4.5, absolute="demand_value:100:8,350:4.5"),
        # the nodes' percentile rank of a demand of the designed wall, 8 m -> 4.5 m
        Rule("util", "util", 8.0, 4.5),
        Rule("treq", "treq", 8.0, 4.5),
        Rule("sed", "sed", 8.0, 4.5),
        Rule("mode", "mode", 8.0, 4.5),
        # minimum gauge: h = SIZE (t_req / 8 mm)^-p, clamped
        Rule("treq-gauge", "treq", 12.0, 4.0, power=0.5),
        Rule("treq-gauge-strong", "treq", 14.0, 3.5, power=1.0),
        # multiplicative: h = local h x demand^-p, clamped
        Rule("util-resize", "util", 12.0, 3.5, power=0.5, resize=True),
        Rule("treq-resize", "treq", 12.0, 3.5, power=0.5, resize=True),
    )
}


def run(cmd: list[str], log: Path) -> None:
    with log.open("a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=f)
    if r.returncode != 0:
        sys.exit(f"adaptive_study: {' '.join(cmd[:2])} failed, see {log}")


def settings():
    from cellwall.tools.design import criteria as C
    from cellwall.tools.design import members as M

    crit = C.thesis_criteria(400.0, 200.0, None, 6.0, keys=("stress", "buckling", "deflection"))
    return M.SizingSettings(
        candidates=tuple(t / 1000 for t in DESIGN_MM),
        allowable=400.0,
        buckling_min=6.0,
        case="ULS",
        max_iter=10,
        criteria=crit,
    )


def design(loaded: Path):
    """Member design of a loaded wall as cw-members does; (analysis, mass t, criteria met)."""
    from cellwall.formats.io import read_model
    from cellwall.formats.sections import DEFAULT
    from cellwall.tools.design import analysis as A
    from cellwall.tools.design import members as M

    model = read_model(str(loaded))
    A.prepare_supports(model, None)
    s = settings()
    res = M.size_members(model, DEFAULT, s)
    ok = all(c.passes(res.analysis) for c in s.resolved() if c.applies(res.analysis))
    return model, res.analysis, A.steel_weight(res.analysis), ok


def demand_file(model, an, rule: Rule, scale: float, path: Path) -> None:
    """The node demand of a designed wall (or, for 'vm', of its uniform-section
    analysis) written as a model with the node columns 'demand' (rank) and
    'demand_value'."""
    from cellwall.formats.io import write_model
    from cellwall.formats.sections import DEFAULT
    from cellwall.tools.design import demand as Dm
    from cellwall.tools.design import members as M

    measure = rule.measure
    if measure == "vm":
        m = model.copy()
        m.lines["section"] = np.full(len(m.lines), "-")
        m.tables.pop("sections", None)
        an = M.analyse(m, [DEFAULT], np.zeros(len(m.lines), np.int64), settings())
    resize = (rule.power, scale, rule.h_high, rule.h_low) if rule.resize else None
    write_model(Dm.demand_model(an, measure, resize=resize), str(path))


def pattern(prefix: str, grid: list[str], loads: list[str], log: Path) -> Path:
    """grid -> cvt -> clean -> map -> loads: ``prefix``_loaded.txt."""
    run(["cw-grid", "springs", *grid, "-o", f"{prefix}_grid.txt"], log)
    run(["cw-mesh", "cvt", f"{prefix}_grid.txt", "-o", f"{prefix}_pattern.txt"], log)
    run(["cw-mesh", "clean", f"{prefix}_pattern.txt", "-o", f"{prefix}_pattern.txt"], log)
    run(
        [
            "cw-uvmap",
            f"{prefix}_pattern.txt",
            "--surface",
            "0_surface.txt",
            "-o",
            f"{prefix}_wall.txt",
        ],
        log,
    )
    run(["cw-loads", f"{prefix}_wall.txt", *loads, "-o", f"{prefix}_loaded.txt"], log)
    return Path(f"{prefix}_loaded.txt")


def clock() -> tuple[float, float]:
    """(CPU seconds of this process and its finished children, wall seconds)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system, time.perf_counter()


def interior_count(path: str) -> int:
    from cellwall.formats.io import read_model

    return int(read_model(path).has_tag("interior").sum())


def seed_spread(size: float, seeds: list[int], loads: list[str], log: Path) -> list[dict]:
    """The uniform wall of the same size with other seeds, designed alike: how much the
    designed mass moves when only the random start of the pattern changes."""
    out = []
    for sd in seeds:
        grid = ["--size", f"{size:g}", "--seed", str(sd), "0_surface.txt"]
        _, _, mass, ok = design(pattern(f"uniform_seed{sd}", grid, loads, log))
        out.append({"seed": sd, "steel_t": round(mass, 2), "criteria_met": "yes" if ok else "no"})
    return out


def study(
    out: Path,
    size: float,
    seed: int,
    iters: int,
    rules: list[Rule],
    tol: float,
    grade: float,
    spread: int = 0,
) -> list[dict]:
    out.mkdir(parents=True, exist_ok=True)
    os.chdir(out)
    log = Path("steps.log")
    log.write_text("")
    run(["cw-loft", "-o", "0_surface.txt"], log)
    loads0 = ["--glass-area", "cells"]
    c0 = clock()
    start = pattern(
        "start", ["--size", f"{size:g}", "--seed", str(seed), "0_surface.txt"], loads0, log
    )
    from cellwall.formats.io import read_model

    glass = float(read_model(str(start)).meta["glass_thickness"])
    model0, an0, mass0, ok0 = design(start)
    c1 = clock()
    count = interior_count("start_grid.txt")
    scale = size / float(model0.line_lengths().mean())  # point spacing / mean line
    loads = ["--glass-area", "cells", "--glass-thickness", f"{glass:.6g}"]
    rows, its = (
        [],
        [
            {
                "rule": "start",
                "iteration": 0,
                "steel_t": mass0,
                "criteria_met": ok0,
                "cpu_s": c1[0] - c0[0],
                "wall_s": c1[1] - c0[1],
            }
        ],
    )
    for rule in rules:
        best, best_it, ref, stale = mass0, 0, mass0, 0
        best_ok = ok0
        prev = ("start", model0, an0)
        k = 0
        while k < iters:
            k += 1
            a = clock()
            tag = f"{rule.name}_it{k}"
            demand_file(prev[1], prev[2], rule, scale, Path(f"{tag}_demand.txt"))
            grid = [
                "0_surface.txt",
                "--from-results",
                f"{tag}_demand.txt",
                "--results-on",
                f"{prev[0]}_pattern.txt",
                "--rule",
                rule.text(size),
                "--grade",
                f"{grade:g}",
                "--seed",
                str(seed),
                "--count",
                str(count),
            ]
            loaded = pattern(tag, grid, loads, log)
            model, an, mass, ok = design(loaded)
            b = clock()
            its.append(
                {
                    "rule": rule.name,
                    "iteration": k,
                    "steel_t": mass,
                    "criteria_met": ok,
                    "cpu_s": b[0] - a[0],
                    "wall_s": b[1] - a[1],
                }
            )
            met = "criteria met" if ok else "criteria NOT met"
            print(
                f"adaptive_study: {rule.name} iteration {k}: {mass:.1f} t ({met}); "
                f"{b[0] - a[0]:.1f} s CPU, {b[1] - a[1]:.1f} s wall",
                file=sys.stderr,
            )
            if ok and mass < best:
                best, best_it, best_ok = mass, k, ok
            if mass < ref * (1 - tol):
                ref, stale = mass, 0
            else:
                stale += 1
            prev = (tag, model, an)
            if stale >= 2:
                break
        rows.append(
            {
                "rule": rule.name,
                "measure": rule.measure,
                "size_field": rule.describe(size),
                "start_t": round(mass0, 2),
                "adaptive_t": round(best, 2),
                "change_pct": round(100 * (best - mass0) / mass0, 2),
                "iterations": k,
                "best_iteration": best_it,
                "criteria_met": "yes" if best_ok and ok0 else "no",
            }
        )
    write_csv("study.csv", rows)
    write_csv("iterations.csv", its, digits=2)
    text = markdown(rows)
    if spread:
        sp = seed_spread(size, [seed + k for k in range(1, spread + 1)], loads, log)
        write_csv("spread.csv", sp)
        m = np.array([r["steel_t"] for r in sp])
        text += (
            f"\nThe uniform wall with {spread} other seeds (same size, loads, design): "
            f"{', '.join(f'{v:.1f}' for v in m)} t; mean {m.mean():.1f} t, "
            f"{100 * (m.min() - mass0) / mass0:+.1f} % to {100 * (m.max() - mass0) / mass0:+.1f} % "
            f"of the start.\n"
        )
    Path("study.md").write_text(text)
    return rows


def write_csv(path: str, rows: list[dict], digits: int | None = None) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            if digits is not None:
                r = {k: round(v, digits) if isinstance(v, float) else v for k, v in r.items()}
            w.writerow(r)


def markdown(rows: list[dict]) -> str:
    cols = [
        "rule",
        "size_field",
        "start_t",
        "adaptive_t",
        "change_pct",
        "iterations",
        "best_iteration",
        "criteria_met",
    ]
    head = (
        "| rule | size field | start [t] | adaptive [t] | change [%] | "
        "iterations | best at | criteria met |"
    )
    lines = [head, "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(str(r[c]) for c in cols) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("outdir")
    p.add_argument("--size", type=float, default=6.35, help="mean cell size of the start (m)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--iter", type=int, default=4, help="most adaptive iterations per rule")
    p.add_argument("--rules", default=",".join(RULES), help="comma-separated rule names")
    p.add_argument("--tol", type=float, default=0.005)
    p.add_argument("--grade", type=float, default=0.3)
    p.add_argument(
        "--spread", type=int, default=0, help="also design the uniform wall with N other seeds"
    )
    a = p.parse_args(argv)
    names = [n.strip() for n in a.rules.split(",") if n.strip()]
    bad = [n for n in names if n not in RULES]
    if bad:
        p.error(f"unknown rule {bad[0]!r} (known: {', '.join(RULES)})")
    out = Path(a.outdir).resolve()
    rules = [RULES[n] for n in names]
    study(out, a.size, a.seed, a.iter, rules, a.tol, a.grade, a.spread)
    sys.stdout.write((out / "study.md").read_text())


if __name__ == "__main__":
    main()
