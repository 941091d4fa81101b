"""cw-uvmap through its command line: mapping, inverse, reports and bad inputs."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model
from cellwall.formats.native import dumps
from cellwall.tools.surface import snhm_surface

from .cli_runner import invoke


def run(*args):
    """cw-uvmap in-process (stdout and stderr apart, exit code)."""
    from cellwall.tools import uvmap

    return invoke(uvmap.app, *args)


def pattern(n_u: int = 12, n_v: int = 4) -> Model:
    """A small rectangular lattice inside the SNHM domain (x = u, y = v, z = 0)."""
    s = snhm_surface()
    u, v = np.meshgrid(np.linspace(2, s.L_inner - 2, n_u), np.linspace(0.5, 14, n_v))
    ids = np.arange(1, u.size + 1) * 10
    grid = ids.reshape(n_v, n_u)
    lines = [(a, b) for r in grid for a, b in zip(r[:-1], r[1:], strict=True)]
    lines += [(a, b) for c in grid.T for a, b in zip(c[:-1], c[1:], strict=True)]
    cells = [
        [grid[j, i], grid[j, i + 1], grid[j + 1, i + 1], grid[j + 1, i]]
        for j in range(n_v - 1)
        for i in range(n_u - 1)
    ]
    m = Model.from_arrays(
        ids, np.column_stack([u.ravel(), v.ravel(), 0 * u.ravel()]), lines=lines, cells=cells
    )
    m.meta["space"] = "domain"
    return m


@pytest.fixture
def model_file(tmp_path):
    path = tmp_path / "pattern.txt"
    write_model(pattern(), str(path))
    return path


def assert_clean_failure(r, out_path, *words):
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("cw-uvmap: error: ")
    for w in words:
        assert w in lines[0], lines[0]
    assert not out_path.exists()


def test_map_and_inverse_through_files(model_file, tmp_path):
    out, back = tmp_path / "wall3d.txt", tmp_path / "back.txt"
    r = run(model_file, "-o", out)
    assert r.returncode == 0, r.stderr
    assert "length distortion 3D/2D over" in r.stderr and "mean" in r.stderr
    m0, m3 = read_model(str(model_file)), read_model(str(out))
    assert m3.meta["space"] == "3d"
    for col in ("nx", "ny", "nz", "u", "v"):
        assert col in m3.nodes
    for col in ("vx", "vy", "vz"):
        assert col in m3.lines
    assert "domain" in m3.tables and "roof_span" in m3.tables
    np.testing.assert_array_equal(m3.nodes["id"], m0.nodes["id"])
    np.testing.assert_array_equal(m3.lines["i"], m0.lines["i"])
    assert m3.cells["nodes"] == m0.cells["nodes"]
    assert np.abs(snhm_surface().to_2d(m3.xyz) - m0.xyz[:, :2]).max() < 1e-9
    assert run(out, "--inverse", "-o", back).returncode == 0
    mb = read_model(str(back))
    assert np.abs(mb.xyz - m0.xyz).max() < 1e-9
    assert mb.meta["space"] == "domain" and "nx" not in mb.nodes


def test_pipeline_through_stdin_and_stdout(model_file):
    cmd = [sys.executable, "-m", "cellwall.tools.uvmap"]
    there = subprocess.run([*cmd, str(model_file)], capture_output=True, text=True)
    assert there.returncode == 0, there.stderr
    back = subprocess.run(
        [*cmd, "--inverse", "-"], input=there.stdout, capture_output=True, text=True
    )
    assert back.returncode == 0, back.stderr
    from cellwall.formats.native import loads

    m0 = read_model(str(model_file))
    np.testing.assert_allclose(loads(back.stdout).xyz, m0.xyz, atol=1e-9)


def test_surface_option_and_exact_method(model_file, tmp_path):
    from cellwall.tools.surface import to_model

    surf = tmp_path / "snhm_copy.txt"
    surf.write_text(dumps(to_model(snhm_surface())))
    out = tmp_path / "exact.txt"
    r = run(model_file, "--surface", surf, "--method", "exact", "-o", out)
    assert r.returncode == 0, r.stderr
    m = read_model(str(out))
    assert m.meta["mapping"] == "exact"
    back = tmp_path / "exact_back.txt"
    assert run(out, "--inverse", "--method", "exact", "--surface", surf, "-o", back).returncode == 0
    np.testing.assert_allclose(
        read_model(str(back)).xyz, read_model(str(model_file)).xyz, atol=1e-9
    )


def test_node_outside_the_surface(tmp_path):
    m = pattern()
    xyz = m.xyz
    xyz[3] = (10.0, 80.0, 0.0)  # 80 m up: above any wall
    m.set_xyz(xyz)
    src, out = tmp_path / "far.txt", tmp_path / "o.txt"
    write_model(m, str(src))
    before = src.read_bytes()
    assert_clean_failure(run(src, "-o", out), out, "far.txt", "node 40", "outside the surface")
    assert src.read_bytes() == before


def test_3d_model_without_inverse_and_unknown_method(model_file, tmp_path):
    out3 = tmp_path / "w3.txt"
    assert run(model_file, "-o", out3).returncode == 0
    out = tmp_path / "o.txt"
    assert_clean_failure(run(out3, "-o", out), out, "already on the surface", "--inverse")
    assert_clean_failure(run(model_file, "--method", "best", "-o", out), out, "thesis or exact")
    m = pattern()
    xyz = m.xyz
    xyz[0, 2] = 4.0
    m.set_xyz(xyz)
    m.meta.pop("space")
    bad = tmp_path / "z.txt"
    write_model(m, str(bad))
    assert_clean_failure(run(bad, "-o", out), out, "node 10 has z = 4", "z = 0")


def test_broken_surface_files(model_file, tmp_path):
    out = tmp_path / "o.txt"
    not_surface = tmp_path / "plain.txt"
    write_model(pattern(), str(not_surface))
    assert_clean_failure(
        run(model_file, "--surface", not_surface, "-o", out),
        out,
        "plain.txt",
        "not a surface file",
        "cw-loft",
    )
    from cellwall.tools.surface import to_model

    m = to_model(snhm_surface())
    cur = m.tables["curves"]
    m.tables["curves"] = cur.take(
        np.flatnonzero(cur["curve"] == "bottom").tolist()
        + [int(np.flatnonzero(cur["curve"] == "top")[0])]
    )
    few = tmp_path / "few.txt"
    few.write_text(dumps(m))
    assert_clean_failure(
        run(model_file, "--surface", few, "-o", out), out, "few.txt", "1 top poles", "at least 4"
    )
    garbage = tmp_path / "garbage.txt"
    garbage.write_text("cellwall-model 1\n[curves] 2\ncurve k x y z\nbottom 0 1 2\n")
    r = run(model_file, "--surface", garbage, "-o", out)
    assert_clean_failure(r, out, "garbage.txt")
    m = to_model(snhm_surface())
    cur = m.tables["curves"]
    z = np.asarray(cur["z"]).copy()
    z[np.asarray(cur["curve"]) == "top"] = -1.0
    cur["z"] = z
    upside = tmp_path / "upside.txt"
    upside.write_text(dumps(m))
    assert_clean_failure(
        run(model_file, "--surface", upside, "-o", out), out, "upside.txt", "not above the bottom"
    )


def test_nodes_just_outside_the_domain_are_mapped_with_a_warning(tmp_path):
    s = snhm_surface()
    m = pattern()
    xyz = m.xyz
    xyz[0, :2] = (10.0, s.top_height(np.array([10.0]))[0] + 0.5)  # 0.5 m above the top edge
    m.set_xyz(xyz)
    src, out = tmp_path / "above.txt", tmp_path / "o.txt"
    write_model(m, str(src))
    r = run(src, "-o", out)
    assert r.returncode == 0, r.stderr
    assert "warning: 1 node lies outside the domain" in r.stderr
    m3 = read_model(str(out))
    assert m3.xyz[0, 2] == pytest.approx(xyz[0, 1])  # still at its height v
