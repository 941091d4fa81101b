"""API behaviour: backends agree, light import, combinations, result algebra."""

import subprocess
import sys

import numpy as np
import pytest

from cellwall.fe import (
    CaseResult,
    Frame,
    LinearStatic,
    LoadCase,
    available_backends,
    rhs,
    solve_static,
)


def small_frame() -> Frame:
    """Two-bay space frame: 3 columns and 2 inclined beams, mixed loads."""
    nodes = np.array([[0, 0, 0], [0, 0, 4], [5, 1, 5], [10, 0, 4], [10, 0, 0], [5, 1, 0]], float)
    el = [[0, 1], [1, 2], [2, 3], [4, 3], [5, 2]]
    fixed = np.zeros((6, 6), bool)
    fixed[[0, 4, 5]] = True
    P = np.zeros((6, 6))
    P[2] = [3.0, -2.0, -10.0, 0.5, 0.0, 1.0]
    w = np.zeros((5, 3))
    w[1:3, 2] = -4.0
    return Frame(
        nodes,
        el,
        rhs(0.3, 0.01, 0.2),
        fixed=fixed,
        load_cases={"G": LoadCase(gravity=(0, 0, -1)), "Q": LoadCase(nodal=P, member_uniform=w)},
        combinations={"C": {"G": 1.2, "Q": 1.35}},
    )


@pytest.mark.parametrize("ordering", ["auto", "nd", "backend"])
@pytest.mark.parametrize("backend", available_backends())
def test_backends_and_orderings_agree(backend, ordering):
    fr = small_frame()
    ref = solve_static(fr, backend="superlu", ordering="backend")
    got = solve_static(fr, backend=backend, ordering=ordering)
    assert got.backend == backend
    for name in ref.names():
        a, b = got[name].displacements, ref[name].displacements
        assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max()


def test_combination_is_factored_sum_and_equilibrium():
    r = solve_static(small_frame())
    c = r["C"]
    for field in ("displacements", "reactions", "end_forces"):
        expect = 1.2 * getattr(r["G"], field) + 1.35 * getattr(r["Q"], field)
        assert np.allclose(getattr(c, field), expect, rtol=0, atol=1e-12)
    for name in r.names():
        assert r[name].equilibrium()["relative_error"] < 1e-10


def test_combination_of_three_terms_leaves_its_terms_alone():
    r = solve_static(small_frame())
    g, q = r["G"], r["Q"]
    before = {f: getattr(g, f).copy() for f in CaseResult._LINEAR}
    c = CaseResult.combination("X", [(g, 1.0), (q, -2.0), (g, 0.5)])
    for f in CaseResult._LINEAR:
        expect = 1.5 * before[f] - 2.0 * getattr(q, f)
        assert np.allclose(getattr(c, f), expect, rtol=1e-14, atol=1e-14)
        assert np.array_equal(getattr(g, f), before[f])  # the terms are not summed into
    assert c.name == "X" and c.lengths is g.lengths
    # the operators of the same algebra
    d = 1.0 * g + q * -2.0 + 0.5 * g
    for f in CaseResult._LINEAR:
        assert np.allclose(getattr(d, f), getattr(c, f), rtol=1e-14, atol=1e-14)
    with pytest.raises(ValueError, match="empty"):
        CaseResult.combination("E", [])


def test_unknown_case_in_combination():
    fr = small_frame()
    fr.combinations = {"bad": {"G": 1.0, "X": 2.0}}
    with pytest.raises(KeyError, match="X"):
        solve_static(fr)


def test_linear_static_reuses_factorisation():
    fr = small_frame()
    st = LinearStatic(fr)
    a = st.solve_case(fr.load_cases["Q"])
    b = st.solve_case(
        LoadCase(
            nodal=2 * fr.load_cases["Q"].nodal, member_uniform=2 * fr.load_cases["Q"].member_uniform
        )
    )
    assert np.allclose(b.displacements, 2 * a.displacements, rtol=1e-12, atol=0)


def test_import_is_light():
    code = "import sys, cellwall.fe; print('scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_out_of_memory_is_a_clear_error(monkeypatch):
    """A failed SuperLU allocation (SystemError from gstrf) or a MemoryError
    becomes SolverMemoryError (a MemoryError) naming the model size."""
    import scipy.sparse.linalg as spla

    from cellwall.fe import SolverMemoryError

    def fail(*a, **k):
        raise SystemError("gstrf was called with invalid arguments")

    monkeypatch.setattr(spla, "splu", fail)
    with pytest.raises(SolverMemoryError, match="out of memory factorising a 18-DOF"):
        solve_static(small_frame(), backend="superlu")
    assert issubclass(SolverMemoryError, MemoryError)


def test_nested_dissection_is_a_permutation():
    from cellwall.fe.ordering import nested_dissection

    rng = np.random.default_rng(5)
    x = rng.random((500, 3))
    e = rng.integers(0, 500, (1500, 2))
    order = nested_dissection(x, e, leaf=8)
    assert sorted(order.tolist()) == list(range(500))


def test_block_assembly_equals_coo_reference():
    """Block-wise CSC assembly equals the plain COO sum, incl. springs, releases
    and two parallel elements between the same nodes, in both numberings."""
    from cellwall.fe.assembly import assemble, assemble_coo, dof_map, element_set
    from cellwall.fe.ordering import nested_dissection

    fr = small_frame()
    fr.elements = np.vstack([fr.elements, [[2, 1]]])  # parallel to element 1
    fr.element_section = np.zeros(6, dtype=int)
    fr.releases = np.zeros((6, 12), bool)
    fr.releases[5, [10, 11]] = True
    fr.springs = np.zeros((6, 6))
    fr.springs[2, 1] = 700.0
    fr.fixed[5, 3:] = False  # a partly free support
    es = element_set(fr)
    for order in (None, nested_dissection(fr.nodes, fr.elements, leaf=2)):
        dm = dof_map(fr, order)
        K = assemble(es, dm, springs=fr.springs)
        ref = assemble_coo(es, dm, springs=fr.springs).toarray()
        assert K.has_canonical_format
        assert np.abs(K.toarray() - ref).max() <= 1e-12 * np.abs(ref).max()
