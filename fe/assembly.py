"""Element matrices in global axes and vectorised sparse assembly.

Global DOF of node a, component d (0..5 = ux, uy, uz, rx, ry, rz) is 6 a + d.
Only free DOFs (not ``Frame.fixed``) enter the assembled matrix.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .axes import local_axes
from .elements import (
    apply_condensation,
    condensation_matrices,
    local_stiffness,
)
from .model import Frame

__all__ = ["ElementSet", "element_set", "DofMap", "dof_map", "assemble", "to_global"]


@dataclass
class ElementSet:
    """Per-element data (m elements).

    L (m,) [m]; R (m,3,3) rows = local x, y, z; props: section arrays (m,);
    k (m,12,12) local stiffness after end-release condensation;
    C (r,12,12) condensation maps of the released elements ``released_idx`` (r,).
    """

    L: np.ndarray
    R: np.ndarray
    props: dict[str, np.ndarray]
    k: np.ndarray
    C: np.ndarray | None
    released_idx: np.ndarray
    edof: np.ndarray  # (m, 12) global DOF numbers


def element_set(frame: Frame) -> ElementSet:
    """Compute lengths, axes and condensed local stiffness of all elements."""
    R = local_axes(
        frame.nodes, frame.elements, frame.orientation, frame.angle_deg, frame.vertical_tol_deg
    )
    d = frame.nodes[frame.elements[:, 1]] - frame.nodes[frame.elements[:, 0]]
    L = np.sqrt(np.einsum("ij,ij->i", d, d))
    p = frame.section_properties()
    mat = frame.material
    k = local_stiffness(
        L,
        mat.E,
        mat.shear_modulus,
        p["A"],
        p["Iy"],
        p["Iz"],
        p["J"],
        p["Asy"],
        p["Asz"],
        timoshenko=frame.timoshenko,
    )
    C = None
    rel_idx = np.zeros(0, dtype=np.int64)
    if frame.releases is not None and frame.releases.any():
        rel_idx = np.flatnonzero(frame.releases.any(axis=1))
        C = condensation_matrices(k[rel_idx], frame.releases[rel_idx])
        k[rel_idx] = apply_condensation(C, k[rel_idx])
    e = frame.elements
    edof = np.concatenate([6 * e[:, :1] + np.arange(6), 6 * e[:, 1:] + np.arange(6)], axis=1)
    return ElementSet(L=L, R=R, props=p, k=k, C=C, released_idx=rel_idx, edof=edof)


def to_global(R: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Rotate local element matrices (m,12,12) or vectors (m,12) to global axes.

    With T = blockdiag(R, R, R, R): returns T^T a T or T^T a.
    """
    m = len(R)
    if a.ndim == 2:
        return np.einsum("eki,ebk->ebi", R, a.reshape(m, 4, 3)).reshape(m, 12)
    a5 = a.reshape(m, 4, 3, 4, 3)
    tmp = np.einsum("eakbl,elj->eakbj", a5, R)
    return np.einsum("eki,eakbj->eaibj", R, tmp).reshape(m, 12, 12)


def to_local(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """T v for vectors (m,12) in global axes -> local axes."""
    m = len(R)
    return np.einsum("eik,ebk->ebi", R, v.reshape(m, 4, 3)).reshape(m, 12)


@dataclass
class DofMap:
    """free (6n,) bool; index (6n,) free-DOF number or -1; n_free."""

    free: np.ndarray
    index: np.ndarray
    n_free: int


def dof_map(frame: Frame) -> DofMap:
    free = ~frame.fixed.ravel()
    index = np.full(free.size, -1, dtype=np.int64)
    index[free] = np.arange(int(free.sum()))
    return DofMap(free=free, index=index, n_free=int(free.sum()))


def assemble(
    es: ElementSet,
    dm: DofMap,
    k_local: np.ndarray | None = None,
    springs: np.ndarray | None = None,
):
    """Assemble sum_e T^T k T over the free DOFs as a CSC matrix (n_free, n_free).

    k_local defaults to the elastic stiffness ``es.k``; springs (n,6) are added
    on the diagonal of free DOFs.
    """
    import scipy.sparse as sp

    k = es.k if k_local is None else k_local
    m = len(es.L)
    nf = dm.n_free
    rows_parts, cols_parts, data_parts = [], [], []
    chunk = 50_000  # bounds the temporary memory of the rotation
    for s in range(0, m, chunk):
        sl = slice(s, min(m, s + chunk))
        kg = to_global(es.R[sl], k[sl])
        idx = dm.index[es.edof[sl]]  # (c, 12)
        r = np.broadcast_to(idx[:, :, None], kg.shape)
        c = np.broadcast_to(idx[:, None, :], kg.shape)
        keep = (r >= 0) & (c >= 0) & (kg != 0.0)
        rows_parts.append(r[keep].astype(np.int32))
        cols_parts.append(c[keep].astype(np.int32))
        data_parts.append(kg[keep])
        del kg, r, c, keep
    if springs is not None:
        sv = springs.ravel()
        sel = (sv != 0.0) & dm.free
        rows_parts.append(dm.index[sel].astype(np.int32))
        cols_parts.append(dm.index[sel].astype(np.int32))
        data_parts.append(sv[sel])
    rows = np.concatenate(rows_parts) if rows_parts else np.zeros(0, np.int32)
    cols = np.concatenate(cols_parts) if cols_parts else np.zeros(0, np.int32)
    data = np.concatenate(data_parts) if data_parts else np.zeros(0)
    del rows_parts, cols_parts, data_parts
    K = sp.csc_matrix((data, (rows, cols)), shape=(nf, nf))
    K.sum_duplicates()
    return K
