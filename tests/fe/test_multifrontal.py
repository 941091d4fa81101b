"""The multifrontal Cholesky (cellwall.fe.multifrontal) and its use as a backend.

References: solutions built from a chosen x (b = K x), numpy's dense LAPACK
Cholesky for the pivots, Euler's critical load for buckling (Timoshenko & Gere,
Theory of Elastic Stability, ch. 2) and the buckling factor of a cantilever
column for the second-order analysis past it.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from cellwall.fe import Frame, LoadCase, SecondOrderError, linear_buckling, rhs, second_order
from cellwall.fe.multifrontal import (
    Cholesky,
    NotPositiveDefiniteError,
    analyse,
    block_starts,
)
from cellwall.fe.solvers import available_backends, factorize

from .test_second_order import SEC, L, column


def grid_laplacian(nx: int, ny: int, shift: float = 0.1) -> sp.csc_matrix:
    """5-point Laplacian of an nx x ny grid plus shift * I (positive definite)."""
    lap1 = lambda n: sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))  # noqa: E731
    K = sp.kron(sp.eye(ny), lap1(nx)) + sp.kron(lap1(ny), sp.eye(nx))
    K = (K + shift * sp.eye(nx * ny)).tocsc()
    K.sort_indices()
    return K


PARTITIONS = {
    "one block": lambda n: [0, n],
    "single DOFs": lambda n: np.arange(n + 1),
    "uneven": lambda n: [0, 3, 4, 17, 18, 40, n - 5, n],
    "blocks of 7": lambda n: np.arange(0, n, 7),
}


@pytest.mark.parametrize("partition", list(PARTITIONS))
def test_solves_a_chosen_solution_for_any_partition(partition):
    K = grid_laplacian(9, 7)
    n = K.shape[0]
    x = np.random.default_rng(1).standard_normal((n, 3))
    starts = block_starts(n, PARTITIONS[partition](n))
    ch = Cholesky(K, analyse(K, starts))
    got = ch.solve(K @ x)
    assert np.abs(got - x).max() < 1e-11 * np.abs(x).max()
    assert ch.solve(K @ x[:, 0]).shape == (n,)


@pytest.mark.parametrize("partition", list(PARTITIONS))
def test_repeated_solves_by_level_sweeps_and_the_half_solves(partition, monkeypatch):
    # the first solves run block by block, the later ones by the sparse level sweeps;
    # L^-1 and L^-T against numpy's dense Cholesky factor of the same matrix
    import cellwall.fe.multifrontal as mf

    K = grid_laplacian(9, 7)
    K = sp.csc_matrix(K + sp.diags(np.linspace(0.5, 3.0, K.shape[0])))
    K.sort_indices()
    n = K.shape[0]
    rng = np.random.default_rng(2)
    x = rng.standard_normal((n, 2))
    ch = Cholesky(K, analyse(K, block_starts(n, PARTITIONS[partition](n))))
    first = ch.solve(K @ x)
    for _ in range(mf.SWEEP_AFTER - 1):
        assert np.abs(ch.solve(K @ x) - x).max() < 1e-11 * np.abs(x).max()
    assert not ch._levels
    for _ in range(2):
        assert np.abs(ch.solve(K @ x) - x).max() < 1e-11 * np.abs(x).max()
    assert ch._levels
    Ld = np.linalg.cholesky(K.toarray())
    b = rng.standard_normal(n)
    assert np.abs(ch.solve_lower(b) - np.linalg.solve(Ld, b)).max() < 1e-12 * n
    assert np.abs(ch.solve_upper(b) - np.linalg.solve(Ld.T, b)).max() < 1e-12 * n
    assert np.abs(first - x).max() < 1e-11 * np.abs(x).max()
    # beyond the size limit the block sweeps stay
    monkeypatch.setattr(mf, "SWEEP_MAX_ENTRIES", 0)
    ch.refactor(K)
    for _ in range(mf.SWEEP_AFTER + 2):
        assert np.abs(ch.solve(K @ x) - x).max() < 1e-11 * np.abs(x).max()
    assert ch._levels == []


@pytest.mark.parametrize("pack_min", [1, 10, 10**9])
def test_packed_triangles_solve_and_take_half_the_memory(pack_min, monkeypatch):
    # L11 of blocks of >= PACK_MIN DOFs in rectangular full packed form: chosen
    # solutions by the block sweeps and the level sweeps, and the stored size
    import cellwall.fe.multifrontal as mf

    monkeypatch.setattr(mf, "PACK_MIN", pack_min)
    K = grid_laplacian(9, 7)
    n = K.shape[0]
    starts = block_starts(n, [0, 3, 4, 17, 18, 40, n - 5, n])
    sy = analyse(K, starts)
    p = np.diff(sy.starts)
    q = np.array([len(s) for s in sy.struct])
    tri = np.where(p >= pack_min, p * (p + 1) // 2, p * p)
    assert sy.factor_size == int((p * q + tri).sum())
    ch = Cholesky(K, sy)
    # a 1 x 1 triangle is the same either way and stays a square
    assert sum(d.ndim == 1 for d in ch.diag) == int(((p >= pack_min) & (p > 1)).sum())
    x = np.random.default_rng(4).standard_normal((n, 2))
    for _ in range(mf.SWEEP_AFTER + 2):  # block sweeps, then level sweeps
        assert np.abs(ch.solve(K @ x) - x).max() < 1e-11 * np.abs(x).max()
    assert ch._levels
    ref = np.diag(np.linalg.cholesky(K.toarray())) ** 2
    assert np.abs(ch.pivots - ref).max() < 1e-12 * ref.max()


def test_pivots_are_the_dense_cholesky_diagonal_squared():
    K = grid_laplacian(6, 5, shift=0.3)
    K = K + sp.diags(np.linspace(1.0, 4.0, K.shape[0]))  # unequal diagonal
    K = sp.csc_matrix(K)
    K.sort_indices()
    ch = Cholesky(K, analyse(K, block_starts(K.shape[0], [0, 5, 11, 20])))
    ref = np.diag(np.linalg.cholesky(K.toarray())) ** 2
    assert np.abs(ch.pivots - ref).max() < 1e-12 * ref.max()


def test_block_starts_split_long_blocks():
    s = block_starts(100, [0, 10, 90], max_block=25)
    assert s[0] == 0 and s[-1] == 100 and np.all(np.diff(s) <= 25)
    assert {10, 90} <= set(s.tolist())


def test_refactor_reuses_the_structure_and_checks_the_pattern():
    K = grid_laplacian(8, 8)
    n = K.shape[0]
    sym = analyse(K, block_starts(n, np.arange(0, n, 8)))
    ch = Cholesky(K, sym)
    K2 = K.copy()
    K2.data = K2.data * 3.0  # same pattern, new values
    ch.refactor(K2)
    x = np.arange(n, dtype=float)
    assert np.abs(ch.solve(K2 @ x) - x).max() < 1e-10 * n
    with pytest.raises(ValueError, match="pattern"):
        ch.refactor(grid_laplacian(8, 8) + sp.eye(n, k=9, format="csc") * 0.01)


def test_indefinite_matrix_raises_and_the_backend_falls_back_to_superlu():
    K = grid_laplacian(5, 5, shift=-1.0)  # eigenvalues 3 - 2 cos(i pi/6) - 2 cos(j pi/6)
    n = K.shape[0]
    assert np.linalg.eigvalsh(K.toarray()).min() < 0
    with pytest.raises(NotPositiveDefiniteError):
        Cholesky(K, analyse(K, block_starts(n, [0, 10, n])))
    fac = factorize(K, backend="multifrontal", blocks=block_starts(n, [0, 10, n]))
    assert fac.backend == "superlu" and "not positive definite" in fac.fallback
    x = np.linspace(-1.0, 2.0, n)
    assert np.abs(fac.solve(K @ x) - x).max() < 1e-10


def test_multifrontal_is_the_default_and_listed():
    assert "multifrontal" in available_backends()
    assert "superlu" in available_backends()
    with pytest.raises(ValueError, match="blocks"):
        factorize(grid_laplacian(3, 3), backend="multifrontal")


def cantilever(n: int, P: float) -> Frame:
    """Fixed-base column of length L under axial P and a 1 kN tip load."""
    return column(n, P, H=1.0)


@pytest.mark.parametrize("backend", ["multifrontal", "superlu"])
def test_buckling_runs_on_the_multifrontal_factor(backend):
    """Cantilever: P_cr = pi^2 E I / (2 L)^2; with the axial geometric stiffness only,
    (2 k - 1)^2 pi^2 E I / (2 L)^2 about either axis, the lowest three. The Cholesky
    turns the problem into a standard one (L^-1 Kg L^-T); SuperLU keeps the
    generalised one."""
    from cellwall.fe import LinearStatic

    fr = cantilever(16, 1.0)
    st = LinearStatic(fr, backend=backend)
    res = linear_buckling(fr, "P", n_modes=3, static=st)
    assert res.backend == backend
    assert (st.fac.cholesky is not None) == (backend == "multifrontal")
    ref = np.pi**2 * 210e6 * SEC.Iz / (2 * L) ** 2
    assert abs(res.factors[0] - ref) / ref < 1e-4
    euler = sorted(
        (2 * k - 1) ** 2 * np.pi**2 * 210e6 * i / (2 * L) ** 2
        for k in (1, 2)
        for i in (SEC.Iy, SEC.Iz)
    )[:3]
    axial = linear_buckling(fr, "P", n_modes=3, static=st, geometric="axial")
    np.testing.assert_allclose(axial.factors, euler, rtol=2e-3)
    # the mode: the cantilever's 1 - cos(pi x / 2L) in its buckling plane
    z = res.modes[0, :, :3]
    k = np.argmax(np.abs(z).max(axis=0))
    x = fr.nodes[:, 0] if np.ptp(fr.nodes[:, 0]) > 0 else fr.nodes[:, 2]
    shape = 1 - np.cos(np.pi * (x - x.min()) / (2 * L))
    assert np.abs(z[:, k] / z[np.argmax(np.abs(z[:, k])), k] - shape / shape.max()).max() < 1e-3


def test_second_order_past_the_critical_load_is_refused_by_the_cholesky():
    """With a (wrong) critical factor given, K + Kg at 1.5 P_cr is indefinite: the
    Cholesky fails and the analysis says so instead of iterating on."""
    Pcr = np.pi**2 * 210e6 * SEC.Iz / (2 * L) ** 2
    with pytest.raises(SecondOrderError, match="not positive definite"):
        second_order(cantilever(8, 1.5 * Pcr), "P", critical_factor=10.0, backend="multifrontal")


def test_reanalysis_with_new_sections_reuses_the_numbering_and_structure():
    """Cantilever of 16 elements along X, tip load: P L^3 / (3 E I) (Roark T8.1 case 1a)
    for the first section and for a thicker one analysed with ``reuse``."""
    from cellwall.fe import LinearStatic

    n, P = 16, 10.0
    x = np.linspace(0.0, L, n + 1)
    fixed = np.zeros((n + 1, 6), bool)
    fixed[0] = True
    F = np.zeros((n + 1, 6))
    F[-1, 2] = -P
    loads = {"tip": LoadCase(nodal=F)}
    els = np.c_[np.arange(n), np.arange(1, n + 1)]
    nodes = np.c_[x, 0 * x, 0 * x]
    thin, thick = rhs(0.3, 0.008, 0.2), rhs(0.3, 0.016, 0.2)
    first = LinearStatic(Frame(nodes, els, thin, fixed=fixed, load_cases=loads))
    again = LinearStatic(Frame(nodes, els, thick, fixed=fixed, load_cases=loads), reuse=first)
    assert again.fac.symbolic is first.fac.symbolic and again.dm is first.dm
    for st, sec in ((first, thin), (again, thick)):
        w = st.run()["tip"].displacements[-1, 2]
        ref = -P * L**3 / (3 * 210e6 * sec.Iy)
        assert abs(w - ref) < 2e-3 * abs(ref)
    shorter = Frame(nodes[:-1], els[:-1], thick, fixed=fixed[:-1], load_cases={})
    assert LinearStatic(shorter, reuse=first).fac.symbolic is not first.fac.symbolic


def test_element_stiffness_dropped_during_the_factorisation_is_rebuilt(monkeypatch):
    """Large models do not keep ElementSet.k beside the factor: the end forces compute it
    in chunks and stay right (cantilever under a 1 kN tip load: root moment 1 kN x L,
    shear 1 kN at every element)."""
    import cellwall.fe.static as static

    monkeypatch.setattr(static, "ELEMENT_STIFFNESS_KEEP", 0)
    monkeypatch.setattr(static, "FORCE_CHUNK", 3)  # 8 elements: chunks of 3, 3 and 2
    st = static.LinearStatic(cantilever(8, 0.0))
    assert st.es.k is None
    f = st.run()["P"].end_forces
    assert np.abs(np.abs(f[:, 1]) - 1.0).max() < 1e-9
    assert abs(abs(f[0, 3:6]).max() - L) < 1e-9 * L
    assert st.es.k is None
