"""The sweep on a real SLURM scheduler: a single-node cluster started for the test.

12 variants, one failing on purpose in its solve step, run once with Snakemake's local
executor and once through SLURM (pipelines/sweep.sh --executor slurm). The scheduler's
run must give the same summary rows and failures as the local one, every step must have
been a SLURM job the controller knows, and a second run must submit nothing.
"""

from __future__ import annotations

import csv
import importlib.util
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SWEEP = ROOT / "pipelines" / "sweep.sh"
CLUSTER = ROOT / "pipelines" / "sweep" / "slurm-local.sh"
PROFILE = ROOT / "pipelines" / "sweep" / "profiles" / "slurm-local"
STEPS = ["grid", "mesh", "uvmap", "loads", "solve"]


def _missing() -> str | None:
    sbin = os.environ.get("PATH", "") + ":/usr/sbin"
    for b in ("munged", "slurmctld", "slurmd", "sbatch", "squeue"):
        if shutil.which(b, path=sbin) is None:
            return f"needs SLURM and munge ({b} not found: pipelines/sweep/slurm-local.sh install)"
    if shutil.which("snakemake") is None:
        return "needs snakemake (pip install '.[slurm]')"
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        return "needs snakemake-executor-plugin-slurm (pip install '.[slurm]')"
    if os.geteuid() != 0:
        return "the local SLURM cluster needs root (slurmd starts the jobs)"
    return None


pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(_missing() is not None, reason=_missing() or ""),
]


def _pids(state: Path) -> list[int]:
    return [int(p.read_text()) for p in (state / "run").glob("*.pid") if p.read_text().strip()]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return Path(f"/proc/{pid}").exists() and "zombie" not in _proc_state(pid)


def _proc_state(pid: int) -> str:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return "zombie"
    return next((line for line in status.splitlines() if line.startswith("State:")), "").lower()


@pytest.fixture(scope="module")
def cluster():
    """Start the cluster; stop it afterwards, also when the test failed."""
    state = Path(tempfile.mkdtemp(prefix="cellwall-slurm-"))
    r = subprocess.run(
        ["bash", str(CLUSTER), "start", str(state)], capture_output=True, text=True, timeout=120
    )
    pids = _pids(state) if (state / "run").exists() else []
    try:
        assert r.returncode == 0, r.stderr
        env = dict(os.environ, SLURM_CONF=str(state / "slurm.conf"))
        assert len(pids) == 3  # munged, slurmctld, slurmd
        yield env
    finally:
        s = subprocess.run(
            ["bash", str(CLUSTER), "stop", str(state)], capture_output=True, text=True, timeout=120
        )
        assert s.returncode == 0, s.stderr
        # stopped: no daemon left, its folder gone, status says so
        assert [p for p in pids if _alive(p)] == []
        assert not state.exists()
        st = subprocess.run(["bash", str(CLUSTER), "status", str(state)], capture_output=True)
        assert st.returncode == 3


def _sweep(params: Path, out: Path, *args: str, env=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["bash", str(SWEEP), str(params), str(out), *args],
        capture_output=True,
        text=True,
        timeout=1500,
        env=env,
    )


def _rows(path: Path) -> dict[str, dict[str, str]]:
    return {r["model"]: r for r in csv.DictReader(path.open(newline=""))}


def _jobs(path: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(path.open(newline="")))


def _queue(env) -> dict[str, str]:
    """Every job the controller knows (finished ones stay for MinJobAge): id -> state."""
    cmd = ["squeue", "--states=all", "--noheader", "--format=%i|%T"]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    return dict(line.split("|") for line in r.stdout.split())


def _write_params(path: Path, rows: list[list]) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["variant", "grid", "mesh", "grid.size", "grid.rsc", "grid.seed", "solve.t"])
        w.writerows(rows)


def test_sweep_on_slurm_matches_the_local_run(cluster, tmp_path):
    env = cluster
    rows = []
    for size in (16, 20, 24, 28):
        for rsc in (0, 0.1, 0.2):
            rows.append([f"L{size}_r{rsc}", "tri", "hex", size, rsc, 1, 0.02])
    rows[7][6] = -0.01  # a wall thickness cw-solve refuses: fails in its solve step alone
    bad = rows[7][0]
    assert len(rows) == 12
    params = tmp_path / "params.csv"
    _write_params(params, rows)

    local = _sweep(params, tmp_path / "local", "2")
    assert local.returncode == 1, local.stderr
    queued_before = _queue(env)
    slurm = _sweep(
        params, tmp_path / "slurm", "--executor", "slurm", "--profile", str(PROFILE), env=env
    )
    assert slurm.returncode == 1, slurm.stderr
    out = tmp_path / "slurm"

    # the same results as the local executor, bit for bit, and the same failure
    got, want = _rows(out / "summary.csv"), _rows(tmp_path / "local" / "summary.csv")
    assert sorted(got) == sorted(r[0] for r in rows if r[0] != bad)
    assert got == want
    failures = (out / "failures.txt").read_text().splitlines()
    assert failures == (tmp_path / "local" / "failures.txt").read_text().splitlines()
    assert len(failures) == 1 and failures[0].startswith(f"{bad}: step solve: cw-solve: error:")
    assert "0 < t < min(D, B)/2" in failures[0]
    assert "11 variants finished, 1 failed" in slurm.stderr
    assert (out / "sweep.png").read_bytes()[:4] == b"\x89PNG"

    # every step ran as its own SLURM job, which the controller ran to its end
    jobs = _jobs(out / "jobs.csv")
    assert all(j["job"] == "local" for j in _jobs(tmp_path / "local" / "jobs.csv"))
    assert [j["step"] for j in jobs].count("surface") == 1  # shared, built once
    assert {(j["variant"], j["step"]) for j in jobs if j["step"] != "surface"} == {
        (r[0], s) for r in rows for s in STEPS
    }
    ids = [j["job"] for j in jobs]
    assert all(i.isdigit() for i in ids) and len(set(ids)) == len(ids) == 1 + 12 * len(STEPS)
    queue = _queue(env)
    new = {i: s for i, s in queue.items() if i not in queued_before}
    assert set(ids) == set(new)  # one job per step, nothing else submitted
    failed_job = next(j["job"] for j in jobs if (j["variant"], j["step"]) == (bad, "solve"))
    assert new.pop(failed_job) == "FAILED"
    assert set(new.values()) == {"COMPLETED"}

    # a second run resubmits only the failed step; without it nothing at all
    solved = {p: p.stat().st_mtime_ns for p in out.glob("*/solved.txt")}
    again = _sweep(params, out, "--executor", "slurm", "--profile", str(PROFILE), env=env)
    assert again.returncode == 1, again.stderr
    retried = set(_queue(env)) - set(queue)
    assert len(retried) == 1 and _queue(env)[retried.pop()] == "FAILED"
    assert {p: p.stat().st_mtime_ns for p in out.glob("*/solved.txt")} == solved
    _write_params(params, [r for r in rows if r[0] != bad])
    before = _queue(env)
    done = _sweep(params, out, "--executor", "slurm", "--profile", str(PROFILE), env=env)
    assert done.returncode == 0, done.stderr
    assert _queue(env) == before
    assert "Nothing to be done" in (out / "snakemake.log").read_text()
    assert _rows(out / "summary.csv") == want
