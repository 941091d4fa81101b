"""The adaptive pattern loop on the built-in wall: its table and its claim."""

from __future__ import annotations

import csv
import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_adaptive_loop_beats_the_structured_hex_wall(tmp_path):
    out = tmp_path / "adaptive"
    env = dict(os.environ, ITER="1")
    r = subprocess.run(
        ["bash", str(ROOT / "pipelines" / "adaptive.sh"), str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader((out / "convergence.csv").open()))
    assert rows[0]["model"].startswith("structured hex")
    assert [x["model"] for x in rows[1:]] == ["iteration 0", "iteration 1"]
    for x in rows:
        # every wall of the table meets the same criteria
        assert float(x["max_vm_MPa"]) <= 400.0
        assert float(x["buckling"]) >= 6.0
    ref = float(rows[0]["steel_t"])
    best = min(float(x["steel_t"]) for x in rows[1:])
    assert best < ref
    assert "structured hex wall" in r.stderr and "%" in r.stderr
    assert (out / "convergence.png").read_bytes()[:4] == b"\x89PNG"
    for k in (0, 1):
        assert (out / f"it{k}_designed.txt").exists()
