"""cw-mesh planarize: planar cells on mapped Voronoi walls, measured independently of the
optimiser (the flatness by a per-cell SVD here, the surface distance in closed form)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model
from cellwall.tools.patterns.planarize import planarize
from cellwall.tools.patterns.quality import failed_rules, model_report, parse_rules
from cellwall.tools.surface import snhm_surface, to_model
from cellwall.tools.surface.surface import Surface

from .cli_runner import invoke
from .voronoi_walls import cylinder, hex_wall, voronoi_wall

R = 40.0


def flatness(m: Model) -> np.ndarray:
    """Largest vertex distance from the least-squares plane, cell by cell (m)."""
    out = []
    for cell in m.cells["nodes"]:
        p = m.xyz[m.node_index(cell)]
        p = p - p.mean(axis=0)
        out.append(np.abs(p @ np.linalg.svd(p)[2][-1]).max())
    return np.array(out)


def length_change(a: Model, b: Model) -> np.ndarray:
    return np.abs(b.line_lengths() / a.line_lengths() - 1.0)


@pytest.fixture(scope="module")
def cyl():
    s = cylinder(R, 6.0, math.pi / 6)
    return s, voronoi_wall(s, 1.5)


@pytest.fixture(scope="module")
def cyl_done(cyl):
    s, m = cyl
    return planarize(m, s)


@pytest.mark.slow
def test_voronoi_wall_on_a_cylinder_meets_the_three_tolerances(cyl, cyl_done):
    _, m = cyl
    out, res = cyl_done
    assert flatness(m).max() > 0.005  # the mapped cells are not planar
    assert flatness(out).max() <= 0.002
    # on the cylinder the distance from the surface is |r - R|
    r = np.hypot(out.xyz[:, 0], out.xyz[:, 1])
    assert np.abs(r - R).max() <= 0.05
    assert length_change(m, out).max() <= 0.05
    assert res.shortfall() is None
    # the reported figures are these measurements
    assert res.after.flat_max == pytest.approx(flatness(out).max(), rel=1e-6)
    assert res.after.surface_max == pytest.approx(np.abs(r - R).max(), rel=1e-3, abs=1e-6)


@pytest.mark.slow
def test_corners_are_fixed_and_supports_stay_on_the_ground(cyl, cyl_done):
    _, m = cyl
    out, _ = cyl_done
    tags = np.asarray(m.nodes["tags"], str)
    corner = np.char.count(tags, ",") >= 1
    assert corner.sum() == 4
    np.testing.assert_array_equal(out.xyz[corner], m.xyz[corner])
    bottom = m.has_tag("bottom") & ~corner
    # a bottom node slides along the bottom edge, leaving it by less than the tolerance
    assert np.abs(out.xyz[bottom, 2]).max() <= 0.05
    ids = ("id", "tags")
    for c in ids:
        np.testing.assert_array_equal(out.nodes[c], m.nodes[c])
    assert out.cells["nodes"] == m.cells["nodes"]


@pytest.mark.slow
def test_voronoi_patch_on_the_snhm_surface_meets_the_three_tolerances():
    s = snhm_surface()
    m = voronoi_wall(s, 1.5, patch=(20.0, 32.0, 2.0, 8.0))
    out, res = planarize(m, s)
    assert flatness(m).max() > 0.004
    assert flatness(out).max() <= 0.002
    # distance from the SNHM surface: the plan distance to the ruling at the node's height
    # (nearest point on the bottom-top polyline of 4001 rulings, found here by brute force)
    t = np.linspace(0, 1, 4001)
    b, c = s.bottom(t), s.top(t)
    z = out.xyz[:, 2][:, None]
    f = (z - b[None, :, 2]) / (c[None, :, 2] - b[None, :, 2])
    px = b[None, :, 0] + f * (c[None, :, 0] - b[None, :, 0])
    py = b[None, :, 1] + f * (c[None, :, 1] - b[None, :, 1])
    plan = np.hypot(px - out.xyz[:, :1], py - out.xyz[:, 1:2]).min(axis=1)
    assert plan.max() <= 0.05 / math.cos(math.radians(3))  # lean < 3 deg
    assert length_change(m, out).max() <= 0.05
    assert res.shortfall() is None


def plane_surface() -> Surface:
    x = np.linspace(0.0, 30.0, 6)
    bottom = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    return Surface(bottom, bottom + [0.0, 0.0, 10.0], meta={"name": "plane"})


def test_a_planar_hex_wall_is_left_unchanged():
    s = plane_surface()
    h = hex_wall(s, 3.0)
    assert flatness(h).max() < 1e-9
    out, res = planarize(h, s)
    np.testing.assert_array_equal(out.xyz, h.xyz)
    assert res.rounds == 0 and res.shortfall() is None


def test_analytic_jacobian_agrees_with_central_differences(cyl):
    from cellwall.tools.patterns import planarize as P

    s, m = cyl
    p0 = m.xyz
    ij = m.line_nodes()
    rag = m.cells["nodes"]
    off, val = rag.offsets, m.node_index(rag.values)
    ref = P.surface_reference(s)
    inc = np.zeros(len(p0), bool)
    inc[val] = True
    basis, _, _ = P.boundary_basis(m, p0, ij, inc, ref.frame(p0)[1], 0.045, 0.0175)
    keep = np.diff(off) >= 4
    n0 = P.best_fit_planes(p0, off, val)[0][keep]
    foot, nrm = ref.frame(p0)
    w = {"plane": 2.0, "surface": 0.3, "length": 1.5, "fair": 0.1}
    prob = P._Problem(p0, basis, ij, off, val, foot, nrm, w, (0.002, 0.05, 0.05), n0)
    rng = np.random.default_rng(3)
    q = np.concatenate([rng.normal(0, 0.02, basis.shape[1]), rng.normal(0, 0.01, 4 * len(n0))])
    J = prob.jacobian(q)
    cols = rng.choice(len(q), 40, replace=False)
    h = 1e-6
    for k in cols:
        e = np.zeros_like(q)
        e[k] = h
        d = (prob.residuals(q + e) - prob.residuals(q - e)) / (2 * h)
        np.testing.assert_allclose(J[:, [k]].toarray().ravel(), d, atol=1e-4 * np.abs(d).max())


def test_quality_flatness_of_a_twisted_square():
    """A unit square with one corner lifted by h: the best-fit plane leaves +-h/4 at
    every corner (the twist mode), so the flatness is h/4 (to first order: the plane's
    tilt of about h/4 changes the distances by a relative O(h^2) = 1e-5 here)."""
    h = 0.008
    xyz = [[0, 0, 0], [1, 0, 0], [1, 1, h], [0, 1, 0]]
    m = Model.from_arrays([1, 2, 3, 4], xyz, [[1, 2], [2, 3], [3, 4], [4, 1]], cells=[[1, 2, 3, 4]])
    m.meta["space"] = "3d"
    r, _ = model_report(m)
    assert r["flatness_max_mm"] == pytest.approx(1e3 * h / 4, rel=1e-4)
    assert r["flatness_p95_mm"] == pytest.approx(1e3 * h / 4, rel=1e-4)
    assert failed_rules(r, parse_rules("flatness_max_mm>1.5")) == [
        "flatness_max_mm = 2.00003 (> 1.5)"
    ]
    assert failed_rules(r, parse_rules("flatness_max_mm>2.5")) == []


# -- the command ---------------------------------------------------------------------------
def run(*args):
    from cellwall.tools import mesh

    return invoke(mesh.app, "planarize", *args)


@pytest.fixture(scope="module")
def small():
    """A small Voronoi wall on a cylinder of radius 20 m, for the command's tests."""
    s = cylinder(20.0, 3.0, math.pi / 12)
    return s, voronoi_wall(s, 1.5)


@pytest.fixture(scope="module")
def files(tmp_path_factory, small):
    s, m = small
    d = tmp_path_factory.mktemp("planarize")
    write_model(m, str(d / "wall.txt"))
    write_model(to_model(s), str(d / "surface.txt"))
    return d


def one_line_error(r, *words):
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("cw-mesh: error: "), lines[0]
    for w in words:
        assert w in lines[0], lines[0]


def test_cli_planarizes_and_records(files):
    out = files / "planar.txt"
    r = run(files / "wall.txt", "--surface", files / "surface.txt", "-o", out)
    assert r.returncode == 0, r.stderr
    assert "warning" not in r.stderr and "flatness max" in r.stderr
    m = read_model(str(out))
    assert flatness(m).max() <= 0.002
    assert "mesh.tolerance=0.002" in m.meta["parameters"]
    assert "mesh.planarize-iterations=100" in m.meta["parameters"]
    assert m.meta["steps"].endswith("planarize")


def test_cli_without_a_surface_says_what_it_measures_against(files):
    r = run(files / "wall.txt", "--iterations", "5", "-o", files / "own.txt")
    assert r.returncode == 0, r.stderr
    assert "warning: no --surface: reference surface: the initial node positions" in r.stderr


def test_cli_missed_tolerance_warns_in_one_line_and_strict_exits_2(files):
    # 1 mm from the surface and 0.1 % on the lengths leave the 9 mm cells far from flat
    tight = ("--surface-tolerance", "0.001", "--length-tolerance", "0.001")
    args = (files / "wall.txt", "--surface", files / "surface.txt", *tight)
    r = run(*args, "--iterations", "5", "-o", files / "loose.txt")
    assert r.returncode == 0, r.stderr
    warn = [x for x in r.stderr.splitlines() if "warning" in x]
    assert len(warn) == 1 and "flatness" in warn[0] and "> 2 mm" in warn[0], r.stderr
    assert (files / "loose.txt").exists()
    r = run(*args, "--iterations", "5", "--strict", "-o", files / "strict.txt")
    # the report first, then one error line
    assert r.returncode == 2, r.stderr
    errors = [x for x in r.stderr.splitlines() if "error" in x]
    assert errors == [r.stderr.strip().splitlines()[-1]]
    assert errors[0].startswith("cw-mesh: error: tolerances not met: flatness"), errors
    assert not (files / "strict.txt").exists()


@pytest.mark.parametrize(
    "option, value",
    [
        ("--tolerance", "0"),
        ("--surface-tolerance", "-1"),
        ("--length-tolerance", "nan"),
        ("--iterations", "0"),
    ],
)
def test_cli_bad_option_values_exit_2_in_one_line(files, option, value):
    r = run(files / "wall.txt", option, value, "-o", files / "bad.txt")
    one_line_error(r, option)
    assert not (files / "bad.txt").exists()


def test_cli_refuses_a_2d_pattern_and_a_broken_file(files, tmp_path):
    flat = Model.from_arrays(
        [1, 2, 3, 4],
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
        [[1, 2], [2, 3], [3, 4], [4, 1]],
        cells=[[1, 2, 3, 4]],
    )
    write_model(flat, str(tmp_path / "flat.txt"))
    one_line_error(run(tmp_path / "flat.txt", "-o", tmp_path / "o.txt"), "cw-uvmap first")
    (tmp_path / "broken.txt").write_text("cellwall-model 1\n[nodes] 2\nid x y z tags\n1 0 0\n")
    one_line_error(run(tmp_path / "broken.txt", "-o", tmp_path / "o.txt"), "broken.txt")
    one_line_error(
        run(files / "wall.txt", "--surface", tmp_path / "none.txt", "-o", tmp_path / "o.txt")
    )


@pytest.mark.slow
def test_finite_differences_on_the_jacobian_sparsity_reach_the_same_tolerances(small):
    s, m = small
    out, res = planarize(m, s, jac="2-point")
    assert flatness(m).max() > 0.005
    assert flatness(out).max() <= 0.002
    r = np.hypot(out.xyz[:, 0], out.xyz[:, 1])
    assert np.abs(r - 20.0).max() <= 0.05
    assert length_change(m, out).max() <= 0.05
