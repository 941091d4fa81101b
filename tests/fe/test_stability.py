"""Unstable models raise UnstableModelError naming nodes and DOFs (0-based)."""

import numpy as np
import pytest

from cellwall.fe import Frame, GeometryError, LoadCase, rhs, solve_static
from cellwall.fe import UnstableModelError as UnstableError

SEC = rhs(0.3, 0.01)


def beam(n=2, start=(0, 0, 0), end=(4, 0, 0)):
    t = np.linspace(0, 1, n + 1)[:, None]
    nodes = np.asarray(start, float) * (1 - t) + np.asarray(end, float) * t
    return nodes, np.c_[np.arange(n), np.arange(1, n + 1)]


def load(nn):
    P = np.zeros((nn, 6))
    P[-1, 2] = -1.0
    return {"p": LoadCase(nodal=P)}


def test_structure_without_supports():
    nodes, el = beam()
    fr = Frame(nodes, el, SEC, load_cases=load(3))
    with pytest.raises(UnstableError) as ei:
        solve_static(fr)
    assert "no support" in str(ei.value)
    assert ei.value.nodes == [0, 1, 2]


def test_floating_part_is_named():
    n1, e1 = beam()
    n2, e2 = beam(start=(0, 5, 0), end=(4, 5, 0))
    nodes = np.vstack([n1, n2])
    el = np.vstack([e1, e2 + 3])
    fixed = np.zeros((6, 6), bool)
    fixed[0] = True
    fr = Frame(nodes, el, SEC, fixed=fixed, load_cases=load(6))
    with pytest.raises(UnstableError) as ei:
        solve_static(fr)
    assert ei.value.nodes == [3, 4, 5]
    assert "nodes [3, 4, 5]" in str(ei.value)


def test_fully_released_member_end_gives_zero_rotation_stiffness():
    """Tip node attached only through a member end with rx, ry, rz released."""
    nodes, el = beam()
    fixed = np.zeros((3, 6), bool)
    fixed[0] = True
    rel = np.zeros((2, 12), bool)
    rel[1, 9:12] = True
    fr = Frame(nodes, el, SEC, fixed=fixed, releases=rel, load_cases=load(3))
    with pytest.raises(UnstableError) as ei:
        solve_static(fr)
    assert sorted(ei.value.dofs) == [(2, 3), (2, 4), (2, 5)]
    assert "node 2 rx" in str(ei.value)


def test_hinge_mechanism_found_by_pivot_or_singularity():
    """Pin - hinge - pin on a straight line: a mechanism with no zero diagonal.
    Member 0 has ry, rz released at node 1, member 1 is continuous there, and
    both outer nodes are pinned: node 1 can move transversely."""
    nodes, el = beam()
    fixed = np.zeros((3, 6), bool)
    fixed[0, [0, 1, 2, 3]] = True
    fixed[2, [0, 1, 2]] = True
    rel = np.zeros((2, 12), bool)
    rel[0, [10, 11]] = True
    fr = Frame(nodes, el, SEC, fixed=fixed, releases=rel, load_cases=load(3))
    with pytest.raises(UnstableError) as ei:
        solve_static(fr)
    assert "mechanism" in str(ei.value)
    moving = set(ei.value.dofs)
    assert {(1, 1), (1, 2)} & moving  # the hinge node moves transversely


def test_unloaded_lonely_node():
    nodes, el = beam()
    nodes = np.vstack([nodes, [[9, 9, 9]]])
    fixed = np.zeros((4, 6), bool)
    fixed[0] = True
    fr = Frame(nodes, el, SEC, fixed=fixed, load_cases=load(4))
    with pytest.raises(UnstableError) as ei:
        solve_static(fr)
    assert ei.value.nodes == [3]


def test_orientation_parallel_to_element():
    nodes, el = beam()
    ori = np.array([[np.nan] * 3, [2.0, 0.0, 0.0]])
    fixed = np.zeros((3, 6), bool)
    fixed[0] = True
    fr = Frame(nodes, el, SEC, fixed=fixed, orientation=ori, load_cases=load(3))
    with pytest.raises(GeometryError, match=r"index \[1\]"):
        solve_static(fr)


def test_stable_model_passes_checks():
    nodes, el = beam()
    fixed = np.zeros((3, 6), bool)
    fixed[0] = True
    r = solve_static(Frame(nodes, el, SEC, fixed=fixed, load_cases=load(3)))
    assert np.isfinite(r["p"].displacements).all()


@pytest.mark.parametrize("pivots", [False, True])
def test_hinged_post_mechanism_with_roundoff_pivots(pivots):
    """An inclined two-member post hinged (ry, rz released) at a fixed base:
    the factorisation does not report singularity (round-off pivots), the
    scaled-condition estimate (and optionally the pivot ratio) catches it."""
    nodes = np.array([[0, 0, 0], [1, 2, 3.0], [2, 1, 6.0]])
    fixed = np.zeros((3, 6), bool)
    fixed[0] = True
    rel = np.zeros((2, 12), bool)
    rel[0, [4, 5]] = True
    fr = Frame(
        nodes, [[0, 1], [1, 2]], rhs(0.3, 0.01, 0.2), fixed=fixed, releases=rel, load_cases=load(3)
    )
    with pytest.raises(UnstableError, match="mechanism") as ei:
        solve_static(fr, backend="superlu", pivots=pivots)
    assert {a for a, _ in ei.value.dofs} == {1, 2}
