"""cw-compare: one row per solved model, values taken from the model's own tables."""

from __future__ import annotations

import csv
import subprocess

import numpy as np

from .walls import solved_flat_wall


def test_rows_come_from_the_summary_and_provenance(tmp_path):
    solved = solved_flat_wall(
        tmp_path, ("cw-grid rect --size-u 2 --size-v 2 -o g.txt", "cw-mesh check g.txt")
    )
    out = tmp_path / "t.csv"
    r = subprocess.run(
        ["cw-compare", str(solved), "-o", str(out), "--md", str(tmp_path / "t.md")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 1
    row = rows[0]
    assert row["pattern"] == "rect+check"
    assert "--size-u 2" in row["parameters"]
    assert float(row["L2_kN"]) == 2400.0  # 12 x 20 m x 10 m
    assert float(row["mean_line_m"]) == 2.0
    assert float(row["glass_mm"]) == round(2 / 150 * 1000, 2)
    assert row["sections"] == "RHS600x20"
    # the largest |U| is bounded by the largest horizontal and vertical parts
    u, uh, uz = (float(row[c]) for c in ("max_U_mm", "max_Uh_mm", "max_Uz_mm"))
    assert max(uh, uz) <= u + 0.01 and u <= np.hypot(uh, uz) + 0.01
    assert (tmp_path / "t.md").read_text().startswith("| model |")
