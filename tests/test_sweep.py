"""A parameter sweep on Snakemake: 24 variants on 2 cores, one failing on purpose."""

from __future__ import annotations

import csv
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(shutil.which("snakemake") is None, reason="needs snakemake")


def test_sweep_survives_a_failed_variant(tmp_path):
    params = tmp_path / "params.csv"
    rows = []
    for size in (14, 18, 22, 26):
        for rsc in (0, 0.1, 0.2):
            for seed in (1, 2):
                rows.append([f"L{size}_r{rsc}_s{seed}", "tri", "hex", size, rsc, seed, "none"])
    rows[5][3] = -3  # a grid size the grid refuses: this variant must fail alone
    with params.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(
            ["variant", "grid", "mesh", "grid.size", "grid.rsc", "grid.seed", "solve.buckling"]
        )
        w.writerows(rows)
    assert len(rows) == 24
    out = tmp_path / "sweep"
    r = subprocess.run(
        ["bash", str(ROOT / "pipelines" / "sweep.sh"), str(params), str(out), "2"],
        capture_output=True,
        text=True,
        timeout=1500,
    )
    assert r.returncode == 1, r.stderr  # one variant failed
    bad = rows[5][0]
    failures = (out / "failures.txt").read_text().splitlines()
    assert len(failures) == 1 and failures[0].startswith(f"{bad}: step grid")
    summary = list(csv.DictReader((out / "summary.csv").open()))
    assert sorted(s["model"] for s in summary) == sorted(r[0] for r in rows if r[0] != bad)
    # parameters joined and results present
    for s in summary:
        assert s["grid.size"] in ("14", "18", "22", "26")
        assert float(s["steel_t"]) > 0 and float(s["max_vm_MPa"]) > 0
    assert (out / "sweep.png").read_bytes()[:4] == b"\x89PNG"
    assert f"{bad}" in r.stderr and "23 variants finished, 1 failed" in r.stderr
    # the surface was built once, upstream of every variant
    assert (out / "surface.txt").exists()
    # a second run reuses every finished output: nothing is recomputed
    before = {p: p.stat().st_mtime_ns for p in out.glob("*/solved.txt")}
    r2 = subprocess.run(
        ["bash", str(ROOT / "pipelines" / "sweep.sh"), str(params), str(out), "2"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r2.returncode == 1
    assert {p: p.stat().st_mtime_ns for p in out.glob("*/solved.txt")} == before
