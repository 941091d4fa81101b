"""Warping stiffness of open sections along straight member chains.

The element has six DOFs per node and no warping DOF, so the warping energy
1/2 E I_w int(theta''^2) is discretised along chains of collinear elements
of one section: at every node k joining two such elements (to nodes a and
b, lengths h1, h2) the twist curvature is the three-point difference

    theta''_k = 2 (theta_a / (h1 (h1 + h2)) - theta_k / (h1 h2) + theta_b / (h2 (h1 + h2)))

weighted by E I_w (h1 + h2) / 2, with theta the rotation about the member
axis. Chain ends (member ends, joints with other members) carry no term:
warping is free there (fork supports, theta'' = 0), the usual assumption of
the closed forms. For a half-sine twist with k elements per member the
warping term is low by about (pi / k)^2 / 6 (0.6 % at 16). The torque these
terms carry is self-equilibrated within each chain; it enters the reactions
but not the element end forces (T there is St Venant's part).
"""

from __future__ import annotations

import numpy as np

__all__ = ["warping_matrix"]


def warping_matrix(nodes, elements, R, L, Iw, section, E):
    """The warping stiffness (6n x 6n, scipy CSR) or None when no section warps.

    nodes (n,3); elements (m,2); R (m,3,3) local axes (rows x, y, z); L (m,);
    Iw (m,) warping constants [m6]; section (m,) section index; E (m,) [kN/m2].
    """
    import scipy.sparse as sp

    Iw = np.asarray(Iw, float)
    sel = np.flatnonzero(np.nan_to_num(Iw) > 0)
    n = len(nodes)
    if sel.size == 0:
        return None
    inc_node = elements[sel].ravel()
    inc_elem = np.repeat(sel, 2)
    deg = np.bincount(inc_node, minlength=n)
    order = np.argsort(inc_node, kind="stable")
    inc_node, inc_elem = inc_node[order], inc_elem[order]
    start = np.r_[0, np.cumsum(deg)[:-1]]
    k = np.flatnonzero(deg == 2)
    e1, e2 = inc_elem[start[k]], inc_elem[start[k] + 1]
    x1, x2 = R[e1, 0], R[e2, 0]
    ok = (section[e1] == section[e2]) & (np.abs(np.einsum("ij,ij->i", x1, x2)) > 1 - 1e-9)
    k, e1, e2 = k[ok], e1[ok], e2[ok]
    if k.size == 0:
        return None
    a = np.where(elements[e1, 0] == k, elements[e1, 1], elements[e1, 0])
    b = np.where(elements[e2, 0] == k, elements[e2, 1], elements[e2, 0])
    h1, h2 = L[e1], L[e2]
    c = np.stack(
        [2 / (h1 * (h1 + h2)), -2 / (h1 * h2), 2 / (h2 * (h1 + h2))], axis=1
    )  # (t, 3) for nodes (a, k, b)
    wgt = np.broadcast_to(np.asarray(E, float), Iw.shape)[e1] * Iw[e1] * (h1 + h2) / 2.0
    ax = R[e1, 0]  # (t, 3) member axis, the same for the three nodes
    tri = np.stack([a, k, b], axis=1)
    vec = (c[:, :, None] * ax[:, None, :]).reshape(-1, 9)  # (t, 9) rotation components
    dof = (6 * tri[:, :, None] + 3 + np.arange(3)).reshape(-1, 9)
    data = wgt[:, None, None] * vec[:, :, None] * vec[:, None, :]
    rows = np.broadcast_to(dof[:, :, None], data.shape).ravel()
    cols = np.broadcast_to(dof[:, None, :], data.shape).ravel()
    return sp.coo_matrix((data.ravel(), (rows, cols)), shape=(6 * n, 6 * n)).tocsr()
