"""The adaptive-pattern study (pipelines/adaptive_study.py) on a reduced wall: its table
is the same for the same seed, and its rows say what they compare."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "pipelines" / "adaptive_study.py"
# a coarse start (about 40 % of the default's cells) and one iteration of one rule
ARGS = ["--size", "10", "--iter", "1", "--rules", "util-resize", "--seed", "3"]


def run_study(out: Path) -> list[dict]:
    r = subprocess.run(
        [sys.executable, str(STUDY), str(out), *ARGS], capture_output=True, text=True, timeout=900
    )
    assert r.returncode == 0, r.stderr
    assert "s CPU" in r.stderr and "s wall" in r.stderr  # the iteration benchmark
    return list(csv.DictReader((out / "study.csv").open()))


@pytest.mark.slow
def test_study_table_is_reproducible_with_its_seed(tmp_path):
    a = run_study(tmp_path / "a")
    b = run_study(tmp_path / "b")
    assert a == b
    its = list(csv.DictReader((tmp_path / "a" / "iterations.csv").open()))
    assert [r["rule"] for r in a] == ["util-resize"]
    for r in a:
        start, adaptive = float(r["start_t"]), float(r["adaptive_t"])
        # the best wall kept is never the heavier one (the start counts as iteration 0)
        assert 0 < adaptive <= start
        assert float(its[0]["steel_t"]) == pytest.approx(start, abs=0.01)
        assert float(r["change_pct"]) == pytest.approx(100 * (adaptive - start) / start, abs=0.01)
        assert r["iterations"] == "1" and r["criteria_met"] in ("yes", "no")
    assert [x["rule"] for x in its] == ["start", "util-resize"]
    # the adaptive wall keeps the start's number of interior points (the same mean size)
    from cellwall.formats.io import read_model

    def interior(name):
        return int(read_model(str(tmp_path / "a" / name)).has_tag("interior").sum())

    assert interior("util-resize_it1_grid.txt") == interior("start_grid.txt")
    assert (tmp_path / "a" / "study.md").read_text().startswith("| rule |")
