"""The comparison table of solved models (cw-compare): one row per model with its
pattern, effective parameters, counts, loads, extremes, buckling and steel weight, and
its writers (CSV/TSV, markdown, workbook) and the sweep plot. Units: m, kN, MPa, t."""

from __future__ import annotations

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
    ("max_Uh_mm", "mm"),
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
    if "steps" in model.meta:
        steps = [model.meta["steps"]]
        params = model.meta.get("parameters", "").split()
    for cmd in [] if steps else model.provenance:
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
    mean = float(model.line_lengths().mean()) if len(model.lines) else 0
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
            d = model.tables.get("displacements")
            if d is not None and len(d):
                sel = d["case"] == case
                if sel.any():
                    uh = np.hypot(d["ux"][sel], d["uy"][sel])
                    r["max_Uh_mm"] = round(float(uh.max()) * 1000, 2)
            r["max_vm_MPa"] = round(float(s["max_von_mises"][k]), 1)
            b = float(s["buckling_factor"][k])
            r["buckling"] = round(b, 3) if np.isfinite(b) else ""
            r["steel_t"] = round(float(s["steel_t"][k]), 2)
    secs = sorted(set(model.lines["section"].astype(str).tolist())) if len(model.lines) else []
    r["sections"] = " ".join(secs)
    return r


def markdown(rows: list[dict[str, object]], head: list[str] | None = None) -> str:
    head = head or [c for c, _ in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append("| " + " | ".join(str(r[c]) for c in head) + " |")
    return "\n".join(lines) + "\n"


def write_table(rows: list[dict[str, object]], fields: list[str], path: str) -> None:
    """The rows as CSV/TSV (stdout for -), markdown or a workbook, by the extension."""
    import csv
    import io
    from pathlib import Path

    from cellwall.formats.io import atomic_path

    suffix = Path(path).suffix.lower() if path != "-" else ".csv"
    if suffix == ".xlsx":
        from cellwall.formats.workbook import write_tables

        with atomic_path(path) as tmp:
            write_tables(tmp, [sheet(rows, fields)], "the comparison table")
        return
    if suffix == ".md":
        text = markdown(rows, fields)
    else:
        buf = io.StringIO()
        w = csv.DictWriter(
            buf, fieldnames=fields, lineterminator="\n", delimiter="\t" if suffix == ".tsv" else ","
        )
        w.writeheader()
        w.writerows(rows)
        text = buf.getvalue()
    if path == "-":
        print(text, end="")
        return
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")


def join_params(rows: list[dict[str, object]], path: str) -> list[str]:
    """Add the parameter columns of ``path`` (CSV with a ``variant`` column) to the rows."""
    import csv

    from cellwall.formats.errors import InputError

    try:
        with open(path, newline="") as f:
            table = list(csv.DictReader(f))
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror}", path) from None
    if not table or "variant" not in table[0]:
        raise InputError("a parameter table needs a 'variant' column", path, 1)
    by_name = {r["variant"]: r for r in table}
    extra = [c for c in table[0] if c != "variant"]
    for r in rows:
        p = by_name.get(str(r["model"]), {})
        for c in extra:
            r[c] = p.get(c, "")
    return extra


def plot_sweep(rows, path: str, x: str, series: str) -> None:
    """Steel weight and max von Mises against ``x``, one line per value of ``series``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cellwall.formats.errors import InputError
    from cellwall.formats.io import atomic_path

    def num(v):
        try:
            return float(v)
        except (TypeError, ValueError):
            return None

    pts = [r for r in rows if num(r.get(x)) is not None and num(r.get("steel_t")) is not None]
    if not pts:
        raise InputError(f"no row has numbers in the columns {x!r} and steel_t to plot")
    groups: dict[str, list] = {}
    for r in pts:
        groups.setdefault(str(r.get(series, "")), []).append(r)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), dpi=110)
    for label, rs in sorted(groups.items()):
        rs = sorted(rs, key=lambda r: num(r[x]))
        xs = [num(r[x]) for r in rs]
        name = f"{series} = {label}" if label else "all"
        axes[0].plot(xs, [num(r["steel_t"]) for r in rs], "o-", label=name)
        axes[1].plot(xs, [num(r["max_vm_MPa"]) for r in rs], "o-", label=name)
    axes[0].set_ylabel("steel weight [t]")
    axes[1].set_ylabel("max von Mises, ULS [MPa]")
    for ax in axes:
        ax.set_xlabel(x)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"sweep: {len(pts)} variants")
    fig.tight_layout()
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)


def sheet(rows: list[dict[str, object]], fields: list[str]):
    """The comparison rows as a workbook sheet: units in the headers (``L1 [kN]``),
    numbers as numbers, missing values empty."""
    from cellwall.formats.workbook import Column, Sheet

    units = dict(COLUMNS)
    cols = []
    for f in fields:
        unit = units.get(f, "") or "-"
        base = f[: -len(unit) - 1] if unit != "-" and f.endswith("_" + unit) else f
        cols.append(Column(base, [_cell(r.get(f, "")) for r in rows], unit))
    return Sheet("comparison", cols)


def _cell(v):
    if v == "" or v is None:
        return None
    if isinstance(v, str):
        try:
            return int(v) if v.strip().lstrip("-").isdigit() else float(v)
        except ValueError:
            return v
    return v
