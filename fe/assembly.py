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

__all__ = [
    "ElementSet",
    "element_set",
    "DofMap",
    "dof_map",
    "assemble",
    "to_global",
    "release_freed_memory",
]


def release_freed_memory() -> None:
    """Hand memory freed by the assembly's temporaries back to the system (glibc keeps
    freed blocks below its mmap threshold in the heap: ~250 MB at 1M DOF); a no-op
    where there is no glibc."""
    import ctypes
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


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
    k, C, rel_idx = _condensed_stiffness(frame, L, p)
    e = frame.elements
    edof = np.concatenate([6 * e[:, :1] + np.arange(6), 6 * e[:, 1:] + np.arange(6)], axis=1)
    return ElementSet(L=L, R=R, props=p, k=k, C=C, released_idx=rel_idx, edof=edof)


_STIFFNESS_PROPS = ("E", "G", "A", "Iy", "Iz", "J", "Asy", "Asz")


def _local(frame: Frame, L: np.ndarray, p: dict, a: int = 0, b: int | None = None):
    """Local elastic stiffness (b-a, 12, 12) of elements a:b, before condensation."""
    props = (np.asarray(p[c])[a:b] for c in _STIFFNESS_PROPS)
    return local_stiffness(L[a:b], *props, timoshenko=frame.timoshenko)


def _condensed_stiffness(frame: Frame, L: np.ndarray, p: dict):
    """Local stiffness (m,12,12) after end-release condensation, the condensation maps
    and the released element indices."""
    k = _local(frame, L, p)
    C = None
    rel_idx = np.zeros(0, dtype=np.int64)
    if frame.releases is not None and frame.releases.any():
        rel_idx = np.flatnonzero(frame.releases.any(axis=1))
        C = condensation_matrices(k[rel_idx], frame.releases[rel_idx])
        k[rel_idx] = apply_condensation(C, k[rel_idx])
    return k, C, rel_idx


def rebuild_stiffness(frame: Frame, es: ElementSet) -> np.ndarray:
    """Recompute ``es.k`` if it was dropped (to save its memory); return it."""
    if es.k is None:
        es.k = _condensed_stiffness(frame, es.L, es.props)[0]
    return es.k


def element_stiffness(frame: Frame, es: ElementSet, a: int, b: int) -> np.ndarray:
    """Condensed local stiffness (b-a, 12, 12) of elements a:b, from ``es.k`` if it is
    kept, else computed afresh (the same arithmetic as the whole set's)."""
    if es.k is not None:
        return es.k[a:b]
    k = _local(frame, es.L, es.props, a, b)
    if es.C is not None:
        sel = (es.released_idx >= a) & (es.released_idx < b)
        if sel.any():
            r = es.released_idx[sel] - a
            k[r] = apply_condensation(es.C[sel], k[r])
    return k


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

    k_local (m,12,12) defaults to the elastic stiffness ``es.k`` (rebuilt if it
    was dropped); springs
    (n,6) are added on the diagonal of free DOFs. Works on 6x6 node blocks
    in the numbering order of ``dm``: diagonal blocks are summed per node with
    one bincount, the two off-diagonal blocks of each element are grouped by
    block row, scipy's BSR -> CSR conversion expands them, and fixed DOFs and
    exact zeros are dropped. K is symmetric, so the CSR arrays are also its
    CSC arrays. Returns shape (n_free, n_free).
    """
    import scipy.sparse as sp

    k = es.k if k_local is None else k_local
    if k is None:
        raise ValueError("the element stiffness was dropped: rebuild_stiffness() first")
    m = len(es.L)
    n = len(dm.node_rank)
    nf = dm.n_free
    rank = dm.node_rank
    ri = rank[es.edof[:, 0] // 6]  # element end nodes in numbering order
    rj = rank[es.edof[:, 6] // 6]
    diag = np.zeros(36 * n)
    off = np.empty((m, 6, 6))  # block (row i, col j); block (j, i) is its transpose
    q36 = np.arange(36)
    chunk = 50_000  # bounds the temporary memory of the rotation
    for s in range(0, m, chunk):
        sl = slice(s, min(m, s + chunk))
        kg = to_global(es.R[sl], k[sl])
        idx = np.concatenate([(36 * ri[sl])[:, None] + q36, (36 * rj[sl])[:, None] + q36])
        w = np.concatenate([kg[:, :6, :6].reshape(-1, 36), kg[:, 6:, 6:].reshape(-1, 36)])
        diag += np.bincount(idx.ravel(), weights=w.ravel(), minlength=36 * n)
        off[sl] = kg[:, :6, 6:]
        del kg, idx, w
    diag = diag.reshape(n, 6, 6)
    free = dm.free.reshape(n, 6)[np.argsort(rank)]  # free mask in numbering order
    if springs is not None:
        sv = np.asarray(springs, dtype=float)[np.argsort(rank)]
        diag[:, np.arange(6), np.arange(6)] += np.where(free, sv, 0.0)
    # block rows/cols of all blocks: n diagonal, m (i, j), m (j, i)
    brow = np.concatenate([np.arange(n), ri, rj])
    bcol = np.concatenate([np.arange(n), rj, ri])
    key = brow * n + bcol
    order = np.argsort(key, kind="stable")
    ks = key[order]
    dup = ks[1:] == ks[:-1]
    src = np.concatenate([diag, off, off.transpose(0, 2, 1)])
    del off, diag
    if dup.any():  # repeated node pairs (parallel elements): sum them
        starts = np.flatnonzero(np.r_[True, ~dup])
        blocks = np.add.reduceat(src[order], starts, axis=0)
        order = order[starts]
    else:
        blocks = src[order]
    del src
    brow, bcol = brow[order], bcol[order]
    part = ~free.all(axis=1)  # nodes with a fixed DOF
    sel = np.flatnonzero(part[brow] | part[bcol])
    fm = free.astype(float)
    blocks[sel] *= fm[brow[sel]][:, :, None] * fm[bcol[sel]][:, None, :]
    itype = np.int32 if 36 * len(brow) < 2**31 else np.int64
    indptr = np.zeros(n + 1, dtype=itype)
    np.cumsum(np.bincount(brow, minlength=n), out=indptr[1:])
    full = sp.bsr_matrix((blocks, bcol.astype(itype), indptr), shape=(6 * n, 6 * n)).tocsr()
    del blocks
    full.eliminate_zeros()
    # drop the (now empty) fixed rows and renumber the columns
    fflat = free.ravel()
    rows_free = np.flatnonzero(fflat)
    new_index = (np.cumsum(fflat) - 1).astype(full.indices.dtype)
    ip = np.empty(nf + 1, dtype=full.indptr.dtype)
    ip[0] = 0
    ip[1:] = full.indptr[rows_free + 1]
    K = sp.csc_matrix((full.data, new_index[full.indices], ip), shape=(nf, nf))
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
