"""Linear static analysis of a Frame for all load cases and combinations.

One factorisation of the free-DOF stiffness serves all load cases; a
combination is the factored sum of its case results (exact in linear
statics).

Sign conventions
----------------
* displacements (n, 6): global (ux, uy, uz [m], rx, ry, rz [rad]).
* reactions (n, 6): forces/moments [kN, kNm] the supports (fixed DOFs and
  springs) apply to the structure, global axes; zero at unsupported DOFs.
* end_forces (m, 12): member-end forces in local axes that the nodes apply
  to the element, (Fx, Fy, Fz, Mx, My, Mz) at i then at j (stiffness-method
  convention, f = k u - p with p the consistent member-load vector).
  Internal forces (N tension +, Vy, Vz, T, My, Mz on the face whose outward
  normal is +x) are ``-end_forces[:, :6]`` at the i-end and
  ``+end_forces[:, 6:]`` at the j-end; see :func:`internal_forces`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .assembly import (
    DofMap,
    ElementSet,
    assemble,
    dof_map,
    element_set,
    element_stiffness,
    release_freed_memory,
    to_global,
    to_local,
)
from .elements import apply_condensation, uniform_load_vector
from .errors import UnstableModelError
from .model import Frame, LoadCase
from .solvers import Factorization, factorize
from .stability import (
    DEFAULT_MAX_RATIO,
    check_before_factorization,
    check_displacements,
    check_factorization,
    weakest_dofs,
)
from .warping import warping_matrix

__all__ = ["CaseResult", "StaticResults", "LinearStatic", "solve_static", "internal_forces"]

#: leaf size (nodes) of the nested dissection for the multifrontal Cholesky; measured
#: fastest of 4, 8, 12, 16, 24 on the 117k-DOF lattice, and a smaller factor (docs/solvers.md)
MULTIFRONTAL_LEAF = 8

#: element stiffness arrays above this size [bytes] are not kept beside the factor
#: (about 230,000 elements); :func:`cellwall.fe.assembly.element_stiffness` gives them
#: in chunks of FORCE_CHUNK elements where needed
ELEMENT_STIFFNESS_KEEP = 256 * 2**20
FORCE_CHUNK = 16_384  # 19 MiB of element stiffness a chunk


@dataclass
class CaseResult:
    """Results of one load case or combination (see module docstring for signs).

    member_loads (m, 3): uniform member load in local axes [kN/m] (for
    internal forces along elements); lengths (m,) [m];
    applied_resultant / reaction_resultant (6,): total force [kN] and moment
    about the global origin [kNm] of the applied loads / of the reactions.
    """

    name: str
    displacements: np.ndarray
    reactions: np.ndarray
    end_forces: np.ndarray
    member_loads: np.ndarray
    lengths: np.ndarray
    applied_resultant: np.ndarray
    reaction_resultant: np.ndarray

    _LINEAR = (
        "displacements",
        "reactions",
        "end_forces",
        "member_loads",
        "applied_resultant",
        "reaction_resultant",
    )

    def __mul__(self, a: float) -> CaseResult:
        vals = {k: float(a) * getattr(self, k) for k in self._LINEAR}
        return CaseResult(name=self.name, lengths=self.lengths, **vals)

    __rmul__ = __mul__

    def __add__(self, other: CaseResult) -> CaseResult:
        vals = {k: getattr(self, k) + getattr(other, k) for k in self._LINEAR}
        return CaseResult(name=self.name, lengths=self.lengths, **vals)

    @classmethod
    def combination(cls, name: str, terms: list[tuple[CaseResult, float]]) -> CaseResult:
        """sum_i f_i r_i of results r_i with factors f_i, summed into one new array per
        field (one result's worth of memory, not one per term)."""
        if not terms:
            raise ValueError(f"combination {name!r} is empty")
        first, f0 = terms[0]
        vals = {}
        for k in cls._LINEAR:
            out = float(f0) * getattr(first, k)
            tmp = np.empty_like(out) if len(terms) > 1 else None
            for r, f in terms[1:]:
                out += np.multiply(getattr(r, k), float(f), out=tmp)
            vals[k] = out
        return cls(name=name, lengths=first.lengths, **vals)

    def equilibrium(self) -> dict[str, np.ndarray | float]:
        """Global equilibrium: applied + reactions should vanish.

        Returns applied (6,), reactions (6,), residual (6,) [kN, kNm about
        the origin] and relative_error = |residual| / max(|applied|, |reactions|).
        """
        res = self.applied_resultant + self.reaction_resultant
        scale = max(np.abs(self.applied_resultant).max(), np.abs(self.reaction_resultant).max())
        rel = float(np.abs(res).max() / scale) if scale > 0 else 0.0
        return dict(
            applied=self.applied_resultant,
            reactions=self.reaction_resultant,
            residual=res,
            relative_error=rel,
        )


@dataclass
class StaticResults:
    """All case and combination results; ``results[name]`` looks up either.

    backend: factorisation that ran; timings [s]; n_free: free DOFs.
    """

    cases: dict[str, CaseResult]
    combinations: dict[str, CaseResult]
    backend: str
    n_free: int
    timings: dict[str, float] = field(default_factory=dict)

    def __getitem__(self, name: str) -> CaseResult:
        if name in self.cases:
            return self.cases[name]
        return self.combinations[name]

    def names(self) -> list[str]:
        return list(self.cases) + list(self.combinations)


def _same_graph(prev: LinearStatic, frame: Frame, ordering: str) -> bool:
    """Whether ``prev`` has the numbering ``frame`` would get: same ordering, node count,
    members and supports (sections, loads and springs may differ)."""
    f = prev.frame
    return (
        prev.ordering == ordering
        and f.n_nodes == frame.n_nodes
        and np.array_equal(f.elements, frame.elements)
        and np.array_equal(f.fixed, frame.fixed)
        and np.array_equal(f.nodes, frame.nodes)
    )


def _moment_about_origin(x: np.ndarray, f6: np.ndarray) -> np.ndarray:
    return np.concatenate([f6[:, :3].sum(0), np.cross(x, f6[:, :3]).sum(0) + f6[:, 3:].sum(0)])


class LinearStatic:
    """Assembled and factorised linear static model.

    ``LinearStatic(frame, backend="auto")`` assembles K and factorises it
    (raising UnstableModelError for mechanisms; ``pivots=True`` adds the
    pivot-ratio test, ``check=False`` skips the post-factorisation test;
    near-mechanisms and implausibly large displacements warn, see
    :mod:`cellwall.fe.stability`, and are errors with ``strict=True``).
    ``ordering="nd"`` numbers the DOFs by geometric nested dissection of
    the nodes (:mod:`cellwall.fe.ordering`) and the backend keeps that order;
    ``ordering="backend"`` leaves ordering to the backend (SuperLU: MMD on
    A^T + A; CHOLMOD: its default, AMD/METIS); ``"auto"`` (default) takes
    "nd" for the multifrontal Cholesky, SuperLU and PARDISO and "backend"
    for CHOLMOD, the faster choices measured on the lattice benchmark (the
    multifrontal Cholesky orders by "nd" in either case: its blocks are the
    leaves and separators, ``blocks``); ``solve_case(case)``
    returns a CaseResult; ``run()`` solves every case and combination.
    Sections with a warping constant add the warping stiffness of
    :mod:`cellwall.fe.warping` (``Kw``, over all 6n DOFs, else None).
    ``reuse``: an earlier LinearStatic of the same geometry, members and
    supports (a re-analysis with other sections): its DOF numbering and, when
    K's pattern is the same, its symbolic factorisation are reused.
    """

    def __init__(
        self,
        frame: Frame,
        backend: str = "auto",
        max_ratio: float = DEFAULT_MAX_RATIO,
        pivots: bool = False,
        check: bool = True,
        ordering: str = "auto",
        strict: bool = False,
        reuse: LinearStatic | None = None,
    ):
        from .solvers import available_backends

        t0 = time.perf_counter()
        self.frame = frame
        if backend == "auto":
            backend = available_backends()[0]
        if ordering == "auto" or (backend == "multifrontal" and ordering == "backend"):
            # the multifrontal Cholesky's own ordering is the nested dissection
            ordering = "backend" if backend == "cholmod" else "nd"
        self.ordering = ordering
        self.es: ElementSet = element_set(frame)
        self.blocks: np.ndarray | None = None  # DOF blocks of the nested dissection
        symbolic = None
        if reuse is not None and _same_graph(reuse, frame, ordering):
            # same nodes, members and supports (e.g. new member sizes): keep the
            # numbering and the symbolic factorisation (checked against K's pattern)
            self.dm, self.blocks = reuse.dm, reuse.blocks
            symbolic = reuse.fac.symbolic
        elif ordering == "nd":
            from .ordering import dissection_blocks, dof_blocks

            leaf = MULTIFRONTAL_LEAF if backend == "multifrontal" else 48
            order, starts = dissection_blocks(frame.nodes, frame.elements, leaf)
            self.dm: DofMap = dof_map(frame, order)
            self.blocks = dof_blocks(self.dm.free, order, starts)
        elif ordering == "backend":
            self.dm = dof_map(frame)
        else:
            raise ValueError(f"unknown ordering {ordering!r}; use 'auto', 'nd' or 'backend'")
        try:
            self.K = assemble(self.es, self.dm, springs=frame.springs)
            self.Kw = warping_matrix(
                frame.nodes,
                frame.elements,
                self.es.R,
                self.es.L,
                self.es.props["Iw"],
                frame.element_section,
                self.es.props["E"],
            )
            if self.Kw is not None:
                d = self.dm.dofs
                self.K = (self.K + self.Kw[d][:, d]).tocsc()
                self.K.sort_indices()
        except MemoryError as exc:
            from .errors import SolverMemoryError

            raise SolverMemoryError(
                f"out of memory assembling {frame.n_elements} elements"
            ) from exc
        # large models: the element stiffness (1152 bytes an element) is not kept beside
        # the factor; the end forces compute it again in chunks (-559 MiB at 1M DOF)
        if self.es.k.nbytes > ELEMENT_STIFFNESS_KEEP:
            self.es.k = None
        release_freed_memory()  # before the factor, the largest allocation
        t1 = time.perf_counter()
        check_before_factorization(frame, self.dm, self.K)
        self.fac: Factorization = factorize(
            self.K,
            backend=backend,
            pivots=pivots,
            preordered=(ordering == "nd"),
            blocks=self.blocks,
            symbolic=symbolic,
        )
        self.strict = strict
        if check or self.fac.singular:
            check_factorization(
                self.fac,
                self.dm,
                max_ratio,
                ids=frame.ids,
                strict=strict,
                preordered=(ordering == "nd"),
            )
        t2 = time.perf_counter()
        self.timings = {"assemble": t1 - t0, "factorize": t2 - t1}

    @property
    def backend(self) -> str:
        return self.fac.backend

    def member_loads_local(self, case: LoadCase) -> np.ndarray:
        """Total uniform member load (m, 3) in local axes [kN/m] of a load case."""
        m = self.frame.n_elements
        w = np.zeros((m, 3))
        R = self.es.R
        if case.member_uniform is not None:
            mu = np.asarray(case.member_uniform, dtype=float).reshape(m, 3)
            w += mu if case.member_local else np.einsum("eij,ej->ei", R, mu)
        if case.gravity is not None:
            gvec = np.asarray(case.gravity, dtype=float).reshape(3)
            wg = np.outer(self.es.props["A"] * self.es.props["unit_weight"], gvec)
            w += np.einsum("eij,ej->ei", R, wg)
        return w

    def _case_loads(self, case: LoadCase):
        n, m = self.frame.n_nodes, self.frame.n_elements
        P = np.zeros((n, 6)) if case.nodal is None else np.asarray(case.nodal, float).reshape(n, 6)
        w = self.member_loads_local(case)
        p = uniform_load_vector(self.es.L, w)
        if self.es.C is not None:
            p[self.es.released_idx] = apply_condensation(self.es.C, p[self.es.released_idx])
        pg = to_global(self.es.R, p)
        F = P.ravel().copy()
        F += np.bincount(self.es.edof.ravel(), weights=pg.ravel(), minlength=6 * n)
        # resultant of applied loads about the origin
        x = self.frame.nodes
        wg = np.einsum("eji,ej->ei", self.es.R, w) * self.es.L[:, None]  # total force, global
        mid = 0.5 * (x[self.frame.elements[:, 0]] + x[self.frame.elements[:, 1]])
        applied = _moment_about_origin(x, P)
        if m:
            applied[:3] += wg.sum(0)
            applied[3:] += np.cross(mid, wg).sum(0)
        return P, w, p, F, applied

    def solve_cases(self, cases: dict[str, LoadCase]) -> dict[str, CaseResult]:
        """Solve several load cases with one multi-column back-substitution."""
        try:
            return self._solve_cases(cases)
        except MemoryError as exc:
            from .errors import SolverMemoryError

            raise SolverMemoryError(
                f"out of memory solving {len(cases)} load case(s) of a "
                f"{self.dm.n_free}-DOF model ({self.frame.n_elements} elements)"
            ) from exc

    def _solve_cases(self, cases: dict[str, LoadCase]) -> dict[str, CaseResult]:
        if not cases:
            return {}
        frame, dm = self.frame, self.dm
        n = frame.n_nodes
        loads = {name: self._case_loads(c) for name, c in cases.items()}
        B = np.stack([ld[3][dm.dofs] for ld in loads.values()], axis=1)
        U = self.fac.solve(B)
        U = np.asarray(U).reshape(dm.n_free, len(loads))
        if not np.all(np.isfinite(U)):
            raise UnstableModelError("unstable model: solution is not finite")
        resid = self.K @ U - B
        scale = np.abs(B).max(axis=0) + np.abs(self.K @ U).max(axis=0)
        bad = np.abs(resid).max(axis=0) > 1e-6 * np.maximum(scale, np.finfo(float).tiny)
        if bad.any():
            raise UnstableModelError(
                "unstable model: linear solve residual too large (near-mechanism); the "
                "weakest DOFs are " + weakest_dofs(self.fac, dm, frame.ids)
            )
        us = []
        for j, name in enumerate(loads):
            u = np.zeros(6 * n)
            u[dm.dofs] = U[:, j]
            check_displacements(frame, name, u, strict=self.strict)
            us.append(u)
        forces = self._end_forces(us, [ld[2] for ld in loads.values()])
        return {
            name: self.case_result(name, u, P, w, p, applied, end_forces=f)
            for (name, (P, w, p, _F, applied)), u, f in zip(loads.items(), us, forces, strict=True)
        }

    def _end_forces(self, us: list[np.ndarray], ps: list[np.ndarray]) -> list[np.ndarray]:
        """Element end forces k u - p (m, 12) of several displacement fields, the element
        stiffness taken (or computed, when it is not kept) once per chunk of elements."""
        es = self.es
        m = len(es.L)
        out = [np.empty((m, 12)) for _ in us]
        step = FORCE_CHUNK if es.k is None else max(m, 1)  # kept: all at once
        for a in range(0, m, step):
            b = min(a + step, m)
            k = element_stiffness(self.frame, es, a, b)
            for f, u, p in zip(out, us, ps, strict=True):
                ul = to_local(es.R[a:b], u[es.edof[a:b]])  # the chunk's end displacements
                np.einsum("eij,ej->ei", k, ul, out=f[a:b])
                f[a:b] -= p[a:b]
        return out

    def case_result(
        self,
        name: str,
        u: np.ndarray,
        P: np.ndarray,
        w: np.ndarray,
        p: np.ndarray,
        applied: np.ndarray,
        k_local: np.ndarray | None = None,
        end_forces: np.ndarray | None = None,
    ) -> CaseResult:
        """CaseResult from node displacements u (6n,) and the case loads
        (nodal P, member loads w, element load vectors p, resultant applied);
        k_local (m,12,12) replaces the element stiffness (e.g. k + kg in a
        second-order analysis); end_forces (m,12): k u - p when already formed."""
        frame, es, dm = self.frame, self.es, self.dm
        n = frame.n_nodes
        if end_forces is not None:
            f = end_forces
        elif k_local is not None:
            f = np.einsum("eij,ej->ei", k_local, to_local(es.R, u[es.edof])) - p
        else:
            f = self._end_forces([u], [p])[0]
        fg = to_global(es.R, f)
        S = np.bincount(es.edof.ravel(), weights=fg.ravel(), minlength=6 * n)
        if self.Kw is not None:
            S += self.Kw @ u
        react = np.zeros(6 * n)
        fixed = ~dm.free
        react[fixed] = S[fixed] - P.ravel()[fixed]
        if frame.springs is not None:
            sv = frame.springs.ravel()
            sel = dm.free & (sv != 0)
            react[sel] = -sv[sel] * u[sel]
        react = react.reshape(n, 6)
        return CaseResult(
            name=name,
            displacements=u.reshape(n, 6),
            reactions=react,
            end_forces=f,
            member_loads=w,
            lengths=es.L,
            applied_resultant=applied,
            reaction_resultant=_moment_about_origin(frame.nodes, react),
        )

    def solve_case(self, case: LoadCase, name: str = "case") -> CaseResult:
        return self.solve_cases({name: case})[name]

    def run(self) -> StaticResults:
        """Solve all load cases of the frame and form its combinations."""
        t0 = time.perf_counter()
        cases = self.solve_cases(self.frame.load_cases)
        combos = {}
        for cname, factors in self.frame.combinations.items():
            missing = [c for c in factors if c not in cases]
            if missing:
                raise KeyError(f"combination {cname!r} refers to unknown case(s) {missing}")
            terms = [(cases[c], float(fac)) for c, fac in factors.items()]
            combos[cname] = CaseResult.combination(cname, terms)
        t1 = time.perf_counter()
        timings = dict(self.timings, solve=t1 - t0)
        return StaticResults(cases, combos, self.backend, self.dm.n_free, timings)


def solve_static(
    frame: Frame, backend: str = "auto", pivots: bool = False, ordering: str = "auto"
) -> StaticResults:
    """Assemble, factorise once, solve every load case and combination of ``frame``.

    backend: "auto" | "multifrontal" | "superlu" | "cholmod" | "pardiso"; pivots: add the
    pivot-ratio mechanism test (slower); ordering: "auto" | "nd" | "backend"
    (see LinearStatic). Raises UnstableModelError,
    GeometryError, SolverMemoryError.
    """
    return LinearStatic(frame, backend=backend, pivots=pivots, ordering=ordering).run()


def internal_forces(result: CaseResult, stations: int | np.ndarray = 5) -> np.ndarray:
    """Internal forces along elements, (m, s, 6) = (N, Vy, Vz, T, My, Mz).

    Forces on the cut face whose outward normal is local +x, at distance
    xi * L from node i; N is tension-positive. ``stations`` is a count of
    equally spaced points including both ends, or an array of xi in [0, 1].
    Units kN, kNm. From equilibrium of the part between node i and the cut
    under the uniform member load w (local):
    N = -Fx_i - wx s, Vy = -Fy_i - wy s, Vz = -Fz_i - wz s, T = -Mx_i,
    My = -My_i - Fz_i s - wz s^2/2, Mz = -Mz_i + Fy_i s + wy s^2/2.
    """
    xi = np.linspace(0.0, 1.0, stations) if np.isscalar(stations) else np.asarray(stations)
    s = result.lengths[:, None] * xi[None, :]
    f = result.end_forces
    w = result.member_loads
    out = np.empty((len(f), len(xi), 6))
    out[..., 0] = -f[:, None, 0] - w[:, None, 0] * s
    out[..., 1] = -f[:, None, 1] - w[:, None, 1] * s
    out[..., 2] = -f[:, None, 2] - w[:, None, 2] * s
    out[..., 3] = -f[:, None, 3]
    out[..., 4] = -f[:, None, 4] - f[:, None, 2] * s - w[:, None, 2] * s * s / 2.0
    out[..., 5] = -f[:, None, 5] + f[:, None, 1] * s + w[:, None, 1] * s * s / 2.0
    return out
