"""Coincident nodes: the projection screen never misses a pair the k-d tree finds, and the
analysis check refuses such a model."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from cellwall.formats.errors import InputError
from cellwall.tools.design.validity import check_model, may_coincide

TOL = 1e-6


@pytest.mark.parametrize("seed", range(12))
def test_the_screen_flags_every_pair_within_tol(seed):
    rng = np.random.default_rng(seed)
    xyz = rng.uniform(-100, 100, (400, 3))
    if seed % 3:  # plant a pair closer than, at, or just beyond tol
        d = rng.normal(size=3)
        k = rng.integers(0, 400)
        xyz[(k + 1) % 400] = xyz[k] + d / np.linalg.norm(d) * TOL * (0.3, 1.0, 1.01)[seed % 3]
    found = len(cKDTree(xyz).query_pairs(TOL, output_type="ndarray")) > 0
    assert may_coincide(xyz, TOL) or not found
    if seed % 3 == 1:
        assert may_coincide(xyz, TOL)


def test_a_lattice_passes_without_a_tree():
    """Regular lattices (a planar grid, rows at equal heights) need no k-d tree."""
    u, v = np.meshgrid(np.arange(40) * 0.75, np.arange(30) * 1.5)
    for xyz in (
        np.column_stack([u.ravel(), np.zeros(u.size), v.ravel()]),
        np.column_stack([u.ravel(), v.ravel(), np.zeros(u.size)]),
    ):
        assert not may_coincide(xyz, TOL)
        xyz[7] = xyz[8] + [0.0, 0.0, 0.5 * TOL]
        assert may_coincide(xyz, TOL)


@pytest.mark.filterwarnings("ignore:the wall.s plan has no opening")
def test_coincident_nodes_are_refused():
    from cellwall.tools.design import loads as L
    from cellwall.tools.design.analysis import prepare_supports

    from .walls import flat_wall

    m = flat_wall(10, 4, 5, 2)
    L.generate(m, (np.array([0.0, 10.0]), np.array([20.0, 20.0])), L.LoadSettings(), "law")
    prepare_supports(m, None)
    check_model(m)  # sound as it is
    xyz = m.xyz.copy()
    xyz[4] = xyz[3] + [0.0, 0.4 * TOL, 0.0]
    m.nodes["x"], m.nodes["y"], m.nodes["z"] = xyz.T.copy()
    a, b = m.nodes["id"][[3, 4]].tolist()
    with pytest.raises(InputError, match=f"1 pairs of coincident nodes \\(e.g. {a} and {b} "):
        check_model(m)
