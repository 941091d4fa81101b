"""Second-order (P-Delta, geometrically nonlinear) static analysis.

Solves (K + Kg(f)) u = F by fixed-point iteration: Kg is the consistent
geometric stiffness (:func:`cellwall.fe.buckling.element_geometric_stiffness`)
of the member forces f of the previous iterate, starting from the linear
solution, until the largest displacement change is below ``tol`` times the
largest displacement. Element end forces of the result are (k + kg) u - p, so
they include the second-order moments. Equivalent geometric imperfections
(EN 1993-1-1 5.3.2(11)) are given as node offsets, e.g. a buckling mode
scaled to an amplitude (:func:`mode_imperfection`); the frame is then
analysed in that imperfect geometry (each member keeping the section axes
of the perfect one) and its displacements are measured from it.
A load at or above the elastic critical load (linear buckling factor <= 1)
or an iteration that does not converge raises SecondOrderError.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from .assembly import assemble, rebuild_stiffness
from .axes import local_axes
from .buckling import BucklingResult, element_geometric_stiffness, linear_buckling
from .errors import BucklingError
from .model import Frame
from .solvers import factorize
from .static import CaseResult, LinearStatic

__all__ = ["SecondOrderError", "SecondOrderResult", "second_order", "mode_imperfection"]


class SecondOrderError(BucklingError):
    """The second-order analysis has no (stable) solution: the load reaches the
    elastic critical load, or the iteration diverges."""


@dataclass
class SecondOrderResult:
    """result: the second-order CaseResult (displacements from the imperfect
    geometry); linear: the first-order result of the same geometry;
    iterations; changes: relative displacement change per iteration;
    amplification: max |u| second order / max |u| linear (translations);
    critical_factor: linear buckling factor of the load (alpha_cr);
    imperfection (n, 3) node offsets [m] or None; frame: the analysed frame."""

    result: CaseResult
    linear: CaseResult
    iterations: int
    changes: list[float]
    amplification: float
    critical_factor: float
    imperfection: np.ndarray | None
    frame: Frame
    timings: dict[str, float] = field(default_factory=dict)


def mode_imperfection(buckling: BucklingResult, mode: int, amplitude: float) -> np.ndarray:
    """Node offsets (n, 3) [m]: buckling mode ``mode`` (1-based) scaled so that its
    largest node translation (vector length) is ``amplitude`` [m]."""
    if not 1 <= mode <= len(buckling.factors):
        raise ValueError(f"mode {mode} not available ({len(buckling.factors)} computed)")
    t = buckling.modes[mode - 1][:, :3]
    peak = np.linalg.norm(t, axis=1).max()
    if not peak > 0:
        raise ValueError(f"buckling mode {mode} has no translation to scale")
    return t * (float(amplitude) / peak)


def _combined_loads(st: LinearStatic, name: str):
    """(P, w, p, F, applied) of a load case or the factored sum of a combination."""
    frame = st.frame
    if name in frame.load_cases:
        return st._case_loads(frame.load_cases[name])
    if name not in frame.combinations:
        raise KeyError(f"{name!r} is neither a load case nor a combination")
    acc = None
    for c, fac in frame.combinations[name].items():
        part = [float(fac) * a for a in st._case_loads(frame.load_cases[c])]
        acc = part if acc is None else [a + b for a, b in zip(acc, part, strict=True)]
    if acc is None:
        raise ValueError(f"combination {name!r} is empty")
    return tuple(acc)


def second_order(
    frame: Frame,
    load: str,
    imperfection: np.ndarray | None = None,
    geometric: str = "full",
    tol: float = 1e-8,
    max_iter: int = 50,
    backend: str = "auto",
    critical_factor: float | None = None,
) -> SecondOrderResult:
    """Second-order static analysis of load case or combination ``load``.

    imperfection: node offsets (n, 3) [m] added to the geometry (see
    :func:`mode_imperfection`); geometric: "full" or "axial" geometric
    stiffness; critical_factor: the linear buckling factor of ``load`` if
    already known (else one buckling mode is computed to check that the load
    is below the critical one). Raises SecondOrderError.
    """
    t0 = time.perf_counter()
    fr = frame
    if imperfection is not None:
        off = np.asarray(imperfection, float).reshape(frame.n_nodes, 3)
        # keep the members' section axes: the GSA axis rules could flip them for
        # members that the offsets tilt away from the vertical
        R = local_axes(
            frame.nodes, frame.elements, frame.orientation, frame.angle_deg, frame.vertical_tol_deg
        )
        fr = replace(frame, nodes=frame.nodes + off, orientation=R[:, 1].copy(), angle_deg=None)
    st = LinearStatic(fr, backend=backend)
    P, w, p, F, applied = _combined_loads(st, load)
    dm, es = st.dm, st.es
    b = F[dm.dofs]
    u = np.zeros(6 * fr.n_nodes)
    u[dm.dofs] = np.asarray(st.fac.solve(b)).ravel()
    linear = st.case_result(load, u.copy(), P, w, p, applied)
    linear.name = load
    if critical_factor is None:
        try:
            critical_factor = float(
                linear_buckling(fr, linear, n_modes=1, static=st, geometric=geometric).factors[0]
            )
        except BucklingError:
            critical_factor = np.inf  # nothing destabilises: second order = first order
    if not critical_factor > 1.0:
        raise SecondOrderError(
            f"{load}: the load is at or above the elastic critical load (buckling factor "
            f"alpha_cr = {critical_factor:.3g} <= 1); a second-order equilibrium does not exist"
        )
    res = linear
    changes: list[float] = []
    symbolic = st.fac.symbolic
    for it in range(1, max_iter + 1):
        kg = element_geometric_stiffness(es, res, geometric)
        A = (st.K + assemble(es, dm, k_local=kg)).tocsc()
        A.sort_indices()
        fac = factorize(
            A,
            backend=st.backend,
            preordered=(st.ordering == "nd"),
            blocks=st.blocks,
            symbolic=symbolic,
        )
        symbolic = fac.symbolic  # the pattern of K + Kg stays from one iterate to the next
        # a Cholesky that fails (fallback) means K + Kg is not positive definite
        if fac.singular or fac.fallback:
            raise SecondOrderError(
                f"{load}: the second-order stiffness is singular or not positive definite at "
                f"iteration {it} (the load reaches the critical load)"
            )
        un = np.zeros_like(u)
        un[dm.dofs] = np.asarray(fac.solve(b)).ravel()
        if not np.all(np.isfinite(un)):
            raise SecondOrderError(f"{load}: the second-order solution is not finite")
        scale = np.abs(un).max()
        change = float(np.abs(un - u).max() / scale) if scale > 0 else 0.0
        changes.append(change)
        u = un
        res = st.case_result(
            load, u.copy(), P, w, p, applied, k_local=rebuild_stiffness(st.frame, es) + kg
        )
        if change < tol:
            break
        if it >= 3 and change > changes[-2] > changes[-3]:
            raise SecondOrderError(
                f"{load}: the second-order iteration diverges (changes "
                f"{', '.join(f'{c:.2g}' for c in changes[-3:])})"
            )
    else:
        raise SecondOrderError(
            f"{load}: the second-order iteration did not converge in {max_iter} iterations "
            f"(last change {changes[-1]:.2g})"
        )
    lin_max = np.abs(linear.displacements[:, :3]).max()
    amp = float(np.abs(res.displacements[:, :3]).max() / lin_max) if lin_max > 0 else 1.0
    return SecondOrderResult(
        result=res,
        linear=linear,
        iterations=len(changes),
        changes=changes,
        amplification=amp,
        critical_factor=float(critical_factor),
        imperfection=None if imperfection is None else np.asarray(imperfection, float),
        frame=fr,
        timings={"total": time.perf_counter() - t0},
    )
