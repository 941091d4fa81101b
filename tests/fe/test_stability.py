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


def pin_hinge_pin():
    """A two-member beam pinned at both ends (node 0 also held in torsion) with ry, rz
    released at the inner end of member 0: nodes, elements, fixed DOFs, releases."""
    nodes, el = beam()
    fixed = np.zeros((3, 6), bool)
    fixed[0, [0, 1, 2, 3]] = True
    fixed[2, [0, 1, 2]] = True
    rel = np.zeros((2, 12), bool)
    rel[0, [10, 11]] = True
    return nodes, el, fixed, rel


def test_hinge_mechanism_found_by_pivot_or_singularity():
    """Pin - hinge - pin on a straight line: a mechanism with no zero diagonal.
    Member 0 has ry, rz released at node 1, member 1 is continuous there, and
    both outer nodes are pinned: node 1 can move transversely."""
    nodes, el, fixed, rel = pin_hinge_pin()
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


# -- diagnostics by node id ------------------------------------------------------------------


def twist_bar(k_spring=None):
    """Nodes 11 and 12, pinned (ux uy uz fixed) at both ends: the bar can twist
    freely about its axis (rx) unless a rotational spring at node 12 holds it."""
    nodes = np.array([[0, 0, 0], [4.0, 0, 0]])
    fixed = np.zeros((2, 6), bool)
    fixed[:, :3] = True
    springs = None
    if k_spring is not None:
        springs = np.zeros((2, 6))
        springs[1, 3] = k_spring
    P = np.zeros((2, 6))
    P[1, 3] = 1.0  # a torque of 1 kNm
    return Frame(
        nodes,
        [[0, 1]],
        SEC,
        fixed=fixed,
        springs=springs,
        node_ids=[11, 12],
        load_cases={"t": LoadCase(nodal=P)},
    )


def hinge_braced(k_spring):
    """Pin (node 11) - hinge (node 12) - pin (node 13); the hinge held transversely
    by springs of k_spring [kN/m] in y and z."""
    nodes, el, fixed, rel = pin_hinge_pin()
    springs = np.zeros((3, 6))
    springs[1, [1, 2]] = k_spring
    P = np.zeros((3, 6))
    P[1, 2] = -1.0  # 1 kN down at the hinge
    return Frame(
        nodes,
        el,
        SEC,
        fixed=fixed,
        releases=rel,
        springs=springs,
        node_ids=[11, 12, 13],
        load_cases={"p": LoadCase(nodal=P)},
    )


def test_mechanism_named_by_node_id_and_dof():
    with pytest.raises(UnstableError, match="mechanism") as ei:
        solve_static(twist_bar())
    msg = str(ei.value)
    assert "node 11 rx" in msg and "node 12 rx" in msg, msg
    assert "node 0" not in msg and "node 1 " not in msg
    assert ei.value.node_ids == [11, 12] and ei.value.nodes == [0, 1]


def test_near_mechanism_spring_1e_6_is_an_error_naming_the_hinge():
    with pytest.raises(UnstableError, match="mechanism") as ei:
        solve_static(hinge_braced(1e-6))
    assert "node 12 uz" in str(ei.value) or "node 12 uy" in str(ei.value), str(ei.value)
    assert 12 in ei.value.node_ids


def test_near_mechanism_spring_1e_3_warns_with_ids_or_fails_strict():
    from cellwall.fe import LinearStatic
    from cellwall.fe.errors import LargeDisplacementWarning, NearMechanismWarning

    with pytest.warns(NearMechanismWarning, match="node 12 u") as rec:
        r = LinearStatic(hinge_braced(1e-3)).run()
    assert any(issubclass(w.category, LargeDisplacementWarning) for w in rec)
    big = [str(w.message) for w in rec if issubclass(w.category, LargeDisplacementWarning)]
    assert "node 12 moves" in big[0], big
    assert np.abs(r["p"].displacements[1, 2]) == pytest.approx(1e3, rel=1e-3)  # 1 kN / 1e-3 kN/m
    with pytest.raises(UnstableError, match="near-mechanism.*node 12"):
        LinearStatic(hinge_braced(1e-3), strict=True)


def test_well_braced_hinge_solves_without_warnings():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        u = solve_static(hinge_braced(1e3))["p"].displacements
    assert u[1, 2] == pytest.approx(-1.0 / 1e3, rel=1e-6)  # the spring takes the load


def test_part_held_only_by_springs_solves():
    """A bar with no fixed DOF, held by springs at both ends (all six DOFs)."""
    nodes, el = beam()
    springs = np.zeros((3, 6))
    springs[[0, 2]] = 1e6
    fr = Frame(nodes, el, SEC, springs=springs, node_ids=[5, 6, 7], load_cases=load(3))
    r = solve_static(fr)["p"]
    assert r.equilibrium()["relative_error"] < 1e-9
    assert r.reactions[[0, 2], 2].sum() == pytest.approx(1.0)
