"""Batched 3D two-node beam element matrices in local axes.

DOF order per element: (ux, uy, uz, rx, ry, rz) at node i, then at node j.
Bending in the local xy plane uses (uy, rz) with rz = d(uy)/dx; bending in
the local xz plane uses (uz, ry) with ry = -d(uz)/dx. Units: kN, m, rad.
All functions work on arrays over ``m`` elements and return (m, 12, 12).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "local_stiffness",
    "geometric_stiffness",
    "geometric_stiffness_full",
    "uniform_load_vector",
    "condensation_matrices",
    "apply_condensation",
]

_XY = np.array([1, 5, 7, 11])  # uy_i, rz_i, uy_j, rz_j
_XZ = np.array([2, 4, 8, 10])  # uz_i, ry_i, uz_j, ry_j


def _bending_block(EI: np.ndarray, L: np.ndarray, phi: np.ndarray, s: float) -> np.ndarray:
    """4x4 bending block as (4, 4, m); s = +1 for the xy plane, -1 for xz."""
    L2 = L * L
    c = EI / ((1.0 + phi) * L2 * L)
    b = np.empty((4, 4, len(L)))
    b[0, 0] = b[2, 2] = 12.0 * c
    b[0, 2] = b[2, 0] = -12.0 * c
    b[0, 1] = b[1, 0] = b[0, 3] = b[3, 0] = s * 6.0 * L * c
    b[1, 2] = b[2, 1] = b[2, 3] = b[3, 2] = -s * 6.0 * L * c
    b[1, 1] = b[3, 3] = (4.0 + phi) * L2 * c
    b[1, 3] = b[3, 1] = (2.0 - phi) * L2 * c
    return b


def local_stiffness(
    L: np.ndarray,
    E: np.ndarray | float,
    G: np.ndarray | float,
    A: np.ndarray,
    Iy: np.ndarray,
    Iz: np.ndarray,
    J: np.ndarray,
    Asy: np.ndarray | None = None,
    Asz: np.ndarray | None = None,
    timoshenko: bool = False,
) -> np.ndarray:
    """Elastic stiffness (m,12,12) in local axes [kN/m, kN, kNm/rad].

    Euler-Bernoulli by default; with ``timoshenko`` the shear parameters
    phi_y = 12 E Iz / (G Asy L^2) and phi_z = 12 E Iy / (G Asz L^2) are used.
    """
    L = np.asarray(L, dtype=float)
    m = len(L)
    E = np.broadcast_to(np.asarray(E, dtype=float), (m,))
    G = np.broadcast_to(np.asarray(G, dtype=float), (m,))
    if timoshenko:
        phi_y = 12.0 * E * Iz / (G * np.asarray(Asy) * L**2)
        phi_z = 12.0 * E * Iy / (G * np.asarray(Asz) * L**2)
    else:
        phi_y = phi_z = np.zeros(m)
    kt = np.zeros((12, 12, m))  # entry-major scratch: contiguous writes
    ea = E * A / L
    gj = G * J / L
    kt[0, 0] = kt[6, 6] = ea
    kt[0, 6] = kt[6, 0] = -ea
    kt[3, 3] = kt[9, 9] = gj
    kt[3, 9] = kt[9, 3] = -gj
    kt[_XY[:, None], _XY[None, :]] = _bending_block(E * Iz, L, phi_y, 1.0)
    kt[_XZ[:, None], _XZ[None, :]] = _bending_block(E * Iy, L, phi_z, -1.0)
    return np.ascontiguousarray(kt.transpose(2, 0, 1))


def geometric_stiffness(
    L: np.ndarray, N: np.ndarray, A: np.ndarray, Iy: np.ndarray, Iz: np.ndarray
) -> np.ndarray:
    """Consistent geometric stiffness (m,12,12) for axial force N [kN], tension +.

    Standard 3D beam matrix (McGuire, Gallagher & Ziemian, Matrix Structural
    Analysis, 2nd ed., eq. 9.19 without end moments): axial term N/L, bending
    terms N/L * (6/5, L/10, 2L^2/15, -L^2/30) and the torsional term
    N Ip / (A L) with Ip = Iy + Iz.
    """
    L = np.asarray(L, dtype=float)
    m = len(L)
    c = np.asarray(N, dtype=float) / L
    g = np.zeros((12, 12, m))  # entry-major scratch
    g[0, 0] = g[6, 6] = c
    g[0, 6] = g[6, 0] = -c
    r = c * (np.asarray(Iy) + np.asarray(Iz)) / np.asarray(A)
    g[3, 3] = g[9, 9] = r
    g[3, 9] = g[9, 3] = -r
    for idx, s in ((_XY, 1.0), (_XZ, -1.0)):
        b = np.empty((4, 4, m))
        b[0, 0] = b[2, 2] = 1.2 * c
        b[0, 2] = b[2, 0] = -1.2 * c
        b[0, 1] = b[1, 0] = b[0, 3] = b[3, 0] = s * L / 10.0 * c
        b[1, 2] = b[2, 1] = b[2, 3] = b[3, 2] = -s * L / 10.0 * c
        b[1, 1] = b[3, 3] = 2.0 * L**2 / 15.0 * c
        b[1, 3] = b[3, 1] = -(L**2) / 30.0 * c
        g[idx[:, None], idx[None, :]] = b
    return np.ascontiguousarray(g.transpose(2, 0, 1))


_GAUSS3 = (
    np.array([0.5 - np.sqrt(0.15), 0.5, 0.5 + np.sqrt(0.15)]),
    np.array([5.0, 8.0, 5.0]) / 18.0,
)


def _derivative_rows(xi: float, L: np.ndarray) -> np.ndarray:
    """Rows (m, 6, 12) giving v', w', theta, theta', v'', w'' at xi = s / L.

    Cubic Hermite v (uy, rz = v') and w (uz, ry = -w'), linear twist theta (rx).
    """
    m = len(L)
    d1 = np.array([-6 * xi + 6 * xi**2, 1 - 4 * xi + 3 * xi**2, 6 * xi - 6 * xi**2])
    d1 = np.r_[d1, -2 * xi + 3 * xi**2]  # dN/dxi with the L of N2, N4 taken out
    d2 = np.array([-6 + 12 * xi, -4 + 6 * xi, 6 - 12 * xi, -2 + 6 * xi])
    S = np.zeros((m, 6, 12))
    sl = (1.0, L, 1.0, L)  # N2, N4 carry a factor L
    for k, (iv, iw, sw) in enumerate(((1, 2, 1), (5, 4, -1), (7, 8, 1), (11, 10, -1))):
        a1 = d1[k] * sl[k] / L
        a2 = d2[k] * sl[k] / L**2
        S[:, 0, iv] = a1
        S[:, 1, iw] = sw * a1
        S[:, 4, iv] = a2
        S[:, 5, iw] = sw * a2
    S[:, 2, 3], S[:, 2, 9] = 1.0 - xi, xi
    S[:, 3, 3], S[:, 3, 9] = -1.0 / L, 1.0 / L
    return S


def geometric_stiffness_full(
    L: np.ndarray,
    end_forces: np.ndarray,
    A: np.ndarray,
    Iy: np.ndarray,
    Iz: np.ndarray,
    member_loads: np.ndarray | None = None,
) -> np.ndarray:
    """Consistent geometric stiffness (m,12,12) from axial force, moments and torsion.

    end_forces (m,12): member-end forces in local axes as in
    :mod:`cellwall.fe.static` (f = k u - p); member_loads (m,3) [kN/m] the
    uniform local member load (its parabolic moment is integrated exactly).
    Second-order strain energy of a doubly symmetric Euler-Bernoulli beam with
    the shear centre at the centroid (Green strain including the second-order
    rotation of the cross-section; cf. Yang & McGuire, J. Struct. Eng. 112(4),
    1986; McGuire, Gallagher & Ziemian, Matrix Structural Analysis, 2nd ed.,
    ch. 9), N tension +, My, Mz, T the internal forces of
    :func:`cellwall.fe.static.internal_forces`, r^2 = (Iy + Iz) / A:

        1/2 N (u'^2 + v'^2 + w'^2) + 1/2 N r^2 theta'^2
        + My theta v'' + Mz theta w'' + T/2 (v'' w' - w'' v')

    (the shear forces drop out; St Venant's shear split int(y tau_xz) =
    -int(z tau_xy) = T/2). The nodal rotations are rotation-vector
    components (semitangential), which differ from the end slopes at second
    order: the end moments working on that difference add
    -1/2 [My theta v' + Mz theta w'] from end i to end j. These end terms
    cancel between collinear elements and make moments at non-collinear
    joints consistent (a curved bar of straight elements converges to the
    closed form). Integrated with 3-point Gauss, exact for the cubic/linear
    interpolation; computed as -(My theta)' v' - (Mz theta)' w' (with
    Vz = My', Vy = -Mz') plus +1/2 [My theta v' + Mz theta w'] at the ends,
    which is the same. With moments and torsion zero it equals
    :func:`geometric_stiffness`. Warping (bimoment) and monosymmetry terms
    are not included.
    """
    L = np.asarray(L, dtype=float)
    f = np.asarray(end_forces, dtype=float)
    m = len(L)
    w = np.zeros((m, 3)) if member_loads is None else np.asarray(member_loads, float)
    r2 = (np.asarray(Iy, float) + np.asarray(Iz, float)) / np.asarray(A, float)
    T = -f[:, 3]
    kg = np.zeros((m, 12, 12))
    for xi, wt in zip(*_GAUSS3, strict=True):
        s = xi * L
        N = -f[:, 0] - w[:, 0] * s
        Vy = -f[:, 1] - w[:, 1] * s
        Vz = -f[:, 2] - w[:, 2] * s
        My = -f[:, 4] - f[:, 2] * s - w[:, 2] * s * s / 2.0
        Mz = -f[:, 5] + f[:, 1] * s + w[:, 1] * s * s / 2.0
        Q = np.zeros((m, 6, 6))  # over (v', w', theta, theta', v'', w'')
        Q[:, 0, 0] = Q[:, 1, 1] = N
        Q[:, 3, 3] = N * r2
        Q[:, 0, 3] = Q[:, 3, 0] = -My
        Q[:, 0, 2] = Q[:, 2, 0] = -Vz
        Q[:, 1, 3] = Q[:, 3, 1] = -Mz
        Q[:, 1, 2] = Q[:, 2, 1] = Vy
        Q[:, 4, 1] = Q[:, 1, 4] = T / 2.0
        Q[:, 5, 0] = Q[:, 0, 5] = -T / 2.0
        S = _derivative_rows(float(xi), L)
        kg += (wt * L)[:, None, None] * np.matmul(S.transpose(0, 2, 1), np.matmul(Q, S))
        # axial string term 1/2 N u'^2 with u' = (u_j - u_i) / L
        c = wt * N / L
        kg[:, 0, 0] += c
        kg[:, 6, 6] += c
        kg[:, 0, 6] -= c
        kg[:, 6, 0] -= c
    # end terms +1/2 [My theta rz - Mz theta ry] (v' = rz, w' = -ry), end j minus end i
    My0, MyL, Mz0, MzL = -f[:, 4], f[:, 10], -f[:, 5], f[:, 11]
    for a, b, v in ((9, 11, MyL), (9, 10, -MzL), (3, 5, -My0), (3, 4, Mz0)):
        kg[:, a, b] += 0.5 * v
        kg[:, b, a] += 0.5 * v
    return kg


def uniform_load_vector(L: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Consistent nodal loads (m,12) of a uniform load w (m,3) [kN/m] in local axes.

    Fixed-end results: each end carries w L / 2; end moments from wy are
    +wy L^2/12 (rz_i) and -wy L^2/12 (rz_j); from wz -wz L^2/12 (ry_i) and
    +wz L^2/12 (ry_j). These are the loads applied to the nodes.
    """
    L = np.asarray(L, dtype=float)
    w = np.asarray(w, dtype=float)
    p = np.zeros((len(L), 12))
    h = L / 2.0
    q = L * L / 12.0
    p[:, 0] = p[:, 6] = w[:, 0] * h
    p[:, 1] = p[:, 7] = w[:, 1] * h
    p[:, 2] = p[:, 8] = w[:, 2] * h
    p[:, 5] = w[:, 1] * q
    p[:, 11] = -w[:, 1] * q
    p[:, 4] = -w[:, 2] * q
    p[:, 10] = w[:, 2] * q
    return p


def condensation_matrices(k: np.ndarray, released: np.ndarray) -> np.ndarray:
    """Static-condensation maps C (m,12,12) for end releases.

    k (m,12,12) local stiffness; released (m,12) bool. The element end
    displacements are ``C @ u`` with u the node displacements in local axes;
    released rows of C express the released DOF through the kept ones so that
    the released end force is zero. The condensed stiffness is ``C.T k C``
    (a Schur complement; rows/cols of released DOFs are zero) and the
    condensed load vector is ``C.T p``. DOFs are condensed one at a time, which
    equals block condensation; a DOF with no stiffness left is simply dropped.
    """
    m = len(k)
    C = np.broadcast_to(np.eye(12), (m, 12, 12)).copy()
    kk = k.copy()
    for d in range(12):
        sel = np.flatnonzero(released[:, d])
        if sel.size == 0:
            continue
        ks = kk[sel]
        piv = ks[:, d, d]
        scale = np.abs(np.einsum("eii->ei", ks)).max(axis=1)
        ok = piv > 1e-12 * np.maximum(scale, np.finfo(float).tiny)
        Cd = np.broadcast_to(np.eye(12), (sel.size, 12, 12)).copy()
        row = np.where(ok[:, None], -ks[:, d, :] / np.where(ok, piv, 1.0)[:, None], 0.0)
        row[:, d] = 0.0
        Cd[:, d, :] = row
        kk[sel] = np.einsum("eji,ejk,ekl->eil", Cd, ks, Cd)
        C[sel] = C[sel] @ Cd
    return C


def apply_condensation(C: np.ndarray, a: np.ndarray) -> np.ndarray:
    """C.T a C for matrices (m,12,12) or C.T a for vectors (m,12)."""
    if a.ndim == 2:
        return np.einsum("eji,ej->ei", C, a)
    return np.einsum("eji,ejk,ekl->eil", C, a, C)
