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
        L, mat.E, mat.shear_modulus, p["A"], p["Iy"], p["Iz"], p["J"], p["Asy"], p["Asz"],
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

    With T = blockdiag(R, R, R, R): returns T^T a T or T^T a. Matrices must
    be symmetric (T^T a T is formed as (a T)^T T with two batched matmuls).
    """
    m = len(R)
    if a.ndim == 2:
        return np.einsum("eki,ebk->ebi", R, a.reshape(m, 4, 3)).reshape(m, 12)
    at = np.matmul(a.reshape(m, 48, 3), R).reshape(m, 12, 12)  # a T
    at = np.ascontiguousarray(at.transpose(0, 2, 1))  # T^T a (a symmetric)
    return np.matmul(at.reshape(m, 48, 3), R).reshape(m, 12, 12)


def to_local(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """T v for vectors (m,12) in global axes -> local axes."""
    m = len(R)
    return np.einsum("eik,ebk->ebi", R, v.reshape(m, 4, 3)).reshape(m, 12)


@dataclass
class DofMap:
    """Numbering of the free DOFs.

    free (6n,) bool; index (6n,) free-DOF number or -1; dofs (n_free,) the
    global DOF of each free-DOF number; node_rank (n,) position of each node
    in the numbering order (free-DOF numbers increase with it); n_free.
    """

    free: np.ndarray
    index: np.ndarray
    dofs: np.ndarray
    node_rank: np.ndarray
    n_free: int


def dof_map(frame: Frame, node_order: np.ndarray | None = None) -> DofMap:
    """Number the free DOFs node by node in ``node_order`` (default 0..n-1)."""
    free = ~frame.fixed.ravel()
    order = np.arange(frame.n_nodes) if node_order is None else np.asarray(node_order)
    d = (6 * order[:, None] + np.arange(6)).ravel()
    dofs = d[free[d]]
    index = np.full(free.size, -1, dtype=np.int64)
    index[dofs] = np.arange(dofs.size)
    rank = np.empty(frame.n_nodes, dtype=np.int64)
    rank[order] = np.arange(frame.n_nodes)
    return DofMap(free=free, index=index, dofs=dofs, node_rank=rank, n_free=int(dofs.size))


def assemble(
    es: ElementSet,
    dm: DofMap,
    k_local: np.ndarray | None = None,
    springs: np.ndarray | None = None,
):
    """Assemble sum_e T^T k T over the free DOFs as a canonical CSC matrix.

    k_local (m,12,12) defaults to the elastic stiffness ``es.k``; springs
    (n,6) are added on the diagonal of free DOFs. Works on 6x6 node blocks:
    diagonal blocks are summed per node with bincount, the off-diagonal
    blocks (two per element) are sorted by (column node, row node) in the
    numbering order, and the CSC arrays are written directly, dropping fixed
    DOFs and exact zeros. Returns shape (n_free, n_free).
    """
    import scipy.sparse as sp

    k = es.k if k_local is None else k_local
    m = len(es.L)
    n = len(dm.node_rank)
    nf = dm.n_free
    ni = es.edof[:, 0] // 6
    nj = es.edof[:, 6] // 6
    diag = np.zeros((n, 36))
    off = np.empty((m, 6, 6))  # block (row i, col j); block (j, i) is its transpose
    chunk = 50_000  # bounds the temporary memory of the rotation
    for s in range(0, m, chunk):
        sl = slice(s, min(m, s + chunk))
        kg = to_global(es.R[sl], k[sl])
        kii = kg[:, :6, :6].reshape(-1, 36)
        kjj = kg[:, 6:, 6:].reshape(-1, 36)
        for q in range(36):
            diag[:, q] += np.bincount(ni[sl], weights=kii[:, q], minlength=n)
            diag[:, q] += np.bincount(nj[sl], weights=kjj[:, q], minlength=n)
        off[sl] = kg[:, :6, 6:]
        del kg, kii, kjj
    if springs is not None:
        diag[:, ::7] += np.where(dm.free.reshape(n, 6), springs, 0.0)
    # all blocks: n diagonal + m (i, j) + m (j, i)
    brow = np.concatenate([np.arange(n), ni, nj])
    bcol = np.concatenate([np.arange(n), nj, ni])
    rank = dm.node_rank
    key = rank[bcol] * n + rank[brow]
    order = np.argsort(key, kind="stable")
    ks = key[order]
    first = np.ones(ks.size, dtype=bool)
    first[1:] = ks[1:] != ks[:-1]
    blocks = np.concatenate([diag.reshape(n, 6, 6), off, off.transpose(0, 2, 1)])[order]
    del off, diag
    if not first.all():  # repeated node pairs (parallel elements): sum them
        starts = np.flatnonzero(first)
        blocks = np.add.reduceat(blocks, starts, axis=0)
        order = order[starts]
    brow, bcol = brow[order], bcol[order]
    nb = len(brow)
    # scalar layout: block column b holds c_b blocks; scalar column (b, q)
    # lists rows (a, p) for its blocks in order, p fastest
    cstart = np.flatnonzero(np.r_[True, bcol[1:] != bcol[:-1]])
    counts = np.diff(np.r_[cstart, nb])
    cidx = np.repeat(np.arange(cstart.size), counts)  # block-column number of each block
    within = np.arange(nb) - cstart[cidx]
    p = np.arange(6)
    base = (36 * cstart[cidx] + 6 * within)[:, None, None]
    stride = (6 * counts[cidx])[:, None, None]
    pos = base + p[None, None, :] * stride + p[None, :, None]  # (nb, p, q)
    data = np.empty(36 * nb)
    data[pos.ravel()] = blocks.ravel()
    rows = np.empty(36 * nb, dtype=np.int64)
    rows[pos.ravel()] = np.broadcast_to(dm.index[6 * brow[:, None] + p][:, :, None],
                                        (nb, 6, 6)).ravel()
    cols = np.empty(36 * nb, dtype=np.int64)
    cols[pos.ravel()] = np.broadcast_to(dm.index[6 * bcol[:, None] + p][:, None, :],
                                        (nb, 6, 6)).ravel()
    del pos, blocks
    keep = (rows >= 0) & (cols >= 0) & (data != 0.0)
    indptr = np.zeros(nf + 1, dtype=np.int64)
    np.cumsum(np.bincount(cols[keep], minlength=nf), out=indptr[1:])
    K = sp.csc_matrix((data[keep], rows[keep].astype(np.int32), indptr), shape=(nf, nf))
    K.has_sorted_indices = True
    return K


def assemble_coo(
    es: ElementSet,
    dm: DofMap,
    k_local: np.ndarray | None = None,
    springs: np.ndarray | None = None,
):
    """Reference assembly through scipy COO -> CSC (slower; used in tests)."""
    import scipy.sparse as sp

    k = es.k if k_local is None else k_local
    kg = to_global(es.R, k)
    idx = dm.index[es.edof]
    r = np.broadcast_to(idx[:, :, None], kg.shape)
    c = np.broadcast_to(idx[:, None, :], kg.shape)
    keep = (r >= 0) & (c >= 0)
    rows, cols, data = r[keep], c[keep], kg[keep]
    if springs is not None:
        sv = springs.ravel()
        sel = (sv != 0.0) & dm.free
        rows = np.r_[rows, dm.index[sel]]
        cols = np.r_[cols, dm.index[sel]]
        data = np.r_[data, sv[sel]]
    K = sp.coo_matrix((data, (rows, cols)), shape=(dm.n_free, dm.n_free)).tocsc()
    K.sum_duplicates()
    return K
