"""cw-compare: one comparison row per solved model (CSV and markdown)."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli

app = cli.make_app("cw-compare")

HELP = """Collect solved models into one comparison table: one row per model with its
pattern and parameters (from the model's provenance), node and line counts, mean line
length, glass thickness, load totals L1..L5, max |U| and |Uz| under ULS, max von Mises,
buckling factor and steel weight. Writes CSV (-o, stdout when piped) and optionally a
markdown table (--md). Units: m, kN, MPa, t."""

SKIP = ("-o", "--output", "-q", "--quiet", "-v", "--verbose", "-")

COLUMNS = [
    ("model", ""),
    ("pattern", ""),
    ("parameters", ""),
    ("nodes", ""),
    ("lines", ""),
    ("mean_line_m", "m"),
    ("glass_mm", "mm"),
    ("L1_kN", "kN"),
    ("L2_kN", "kN"),
    ("L3_kN", "kN"),
    ("L4_kN", "kN"),
    ("L5_kN", "kN"),
    ("max_U_mm", "mm"),
    ("max_Uz_mm", "mm"),
    ("max_vm_MPa", "MPa"),
    ("buckling", ""),
    ("steel_t", "t"),
    ("sections", ""),
]


def row(model, name: str, case: str = "ULS") -> dict[str, object]:
    """The comparison row of one solved model."""
    import shlex

    import numpy as np

    steps, params = [], []
    for cmd in model.provenance:
        words = shlex.split(cmd)
        if not words or words[0] not in ("cw-grid", "cw-mesh"):
            continue
        rest = words[1:]
        steps.append(next((w for w in rest if not w.startswith("-")), "?"))
        for k, w in enumerate(rest):
            if w.startswith("-") and w not in SKIP:
                nxt = rest[k + 1] if k + 1 < len(rest) else ""
                params.append(f"{w} {nxt}" if nxt and not nxt.startswith("-") else w)
    pattern = "+".join(steps) or "-"
    xyz = model.xyz
    ends = model.line_nodes() if len(model.lines) else np.zeros((0, 2), int)
    mean = (
        float(np.linalg.norm(xyz[ends[:, 1]] - xyz[ends[:, 0]], axis=1).mean()) if len(ends) else 0
    )
    s = model.tables.get("summary")
    r: dict[str, object] = {c: "" for c, _ in COLUMNS}
    r.update(
        model=name,
        pattern=pattern,
        parameters=" ".join(params),
        nodes=len(model.nodes),
        lines=len(model.lines),
        mean_line_m=round(mean, 3),
    )
    if "glass_thickness" in model.meta:
        r["glass_mm"] = round(float(model.meta["glass_thickness"]) * 1000, 2)
    if s is not None:
        cases = s["case"].astype(str).tolist()
        for c in ("L1", "L2", "L3", "L4", "L5"):
            if c in cases:
                k = cases.index(c)
                f = np.array([s["applied_fx"][k], s["applied_fy"][k], s["applied_fz"][k]])
                r[f"{c}_kN"] = round(float(np.linalg.norm(f)), 1)
        if case in cases:
            k = cases.index(case)
            r["max_U_mm"] = round(float(s["max_u"][k]) * 1000, 2)
            r["max_Uz_mm"] = round(float(s["max_uz"][k]) * 1000, 2)
            r["max_vm_MPa"] = round(float(s["max_von_mises"][k]), 1)
            b = float(s["buckling_factor"][k])
            r["buckling"] = round(b, 3) if np.isfinite(b) else ""
            r["steel_t"] = round(float(s["steel_t"][k]), 2)
    secs = sorted(set(model.lines["section"].astype(str).tolist())) if len(model.lines) else []
    r["sections"] = " ".join(secs)
    return r


def markdown(rows: list[dict[str, object]]) -> str:
    head = [c for c, _ in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append("| " + " | ".join(str(r[c]) for c in head) + " |")
    return "\n".join(lines) + "\n"


@app.command(help=HELP)
@cli.guarded
def compare(
    models: Annotated[list[str], typer.Argument(help="Solved model files (native text).")],
    output: cli.OutputOpt = None,
    md: Annotated[str | None, typer.Option(help="Also write a markdown table here.")] = None,
    name: Annotated[
        list[str] | None, typer.Option(help="Row names, one per model (default: file stems).")
    ] = None,
    case: Annotated[str, typer.Option(help="Combination the results columns report.")] = "ULS",
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import csv
    import io
    from pathlib import Path

    from cellwall.formats.errors import InputError
    from cellwall.formats.io import atomic_path, read_model

    if name and len(name) != len(models):
        raise InputError(f"--name given {len(name)} times for {len(models)} models")
    rows = []
    for k, path in enumerate(models):
        m = read_model(path)
        rows.append(row(m, name[k] if name else Path(path).stem, case))
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=[c for c, _ in COLUMNS], lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    target = cli.resolve_output(output)
    if target == "-":
        print(buf.getvalue(), end="")
    else:
        with atomic_path(target) as tmp:
            Path(tmp).write_text(buf.getvalue())
        cli.info(f"wrote {target} ({len(rows)} models)")
    if md:
        with atomic_path(md) as tmp:
            Path(tmp).write_text(markdown(rows))
        cli.info(f"wrote {md}")


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
