"""Supernodal sparse Cholesky K = L L^T over blocks of consecutive DOFs.

The free DOFs are split into blocks of consecutive numbers (the leaves and
separators of a nested dissection, :func:`cellwall.fe.ordering.nested_dissection`,
in elimination order). Each block is factorised as a dense panel with LAPACK
(``potrf``, ``trsm``, ``syrk`` through scipy) in a multifrontal sweep: the
front of a block holds its own DOFs and the later DOFs its columns reach
(``struct``); its Schur complement is added into the front of its parent, the
block holding its first later DOF. The block structure is exact for dense
blocks whatever the partition; a good ordering only makes it small.

The symbolic part (:class:`Symbolic`: fronts, parents, index maps) depends on
the sparsity pattern only and is reused by :meth:`Cholesky.refactor` when
only the values change (re-analyses with new member sizes). Memory: the
factor is one array of about sum(m_b * p_b) floats (m_b front size, p_b block
size; the panels are views into it): a block's L21 (q_b x p_b) is dense, its
triangle L11 is held in LAPACK's rectangular full packed format (p_b (p_b + 1) / 2
floats, solved with ``tfsm``) from ``PACK_MIN`` columns on, where the unused upper
half would be worth keeping out of memory (0.25 GiB at 1M DOF). One workspace
holds the front being assembled, and the update matrices waiting for their
parent live on one stack, freed as soon as the parent is assembled.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["NotPositiveDefiniteError", "Symbolic", "Cholesky", "analyse", "block_starts"]


#: factor entries up to which repeated solves also keep the factor as sparse level
#: sweeps (about 1.5 times the factor's memory more: 12 bytes an entry), and the solves
#: after which they are built (a static analysis makes 3: two for its stability check,
#: one for its load cases; an eigensolver or an iteration tens)
SWEEP_MAX_ENTRIES = 60_000_000
SWEEP_AFTER = 3

#: blocks of at least this many DOFs keep their triangle L11 packed (RFP)
PACK_MIN = 32


def _l11_size(p: int) -> int:
    """Stored floats of a block's triangle L11 (p x p dense, or packed)."""
    return p * (p + 1) // 2 if p >= PACK_MIN else p * p


class NotPositiveDefiniteError(ArithmeticError):
    """A pivot was not positive: the matrix is not (numerically) positive definite.

    ``dof`` is the free DOF (row of K) at which the factorisation stopped."""

    def __init__(self, dof: int):
        super().__init__(f"matrix not positive definite at DOF {dof}")
        self.dof = dof


@dataclass
class Symbolic:
    """Block structure of the Cholesky factor of an n x n pattern.

    starts (b+1,): block b owns DOFs starts[b]:starts[b+1]; struct[b]: sorted
    later DOFs its columns reach; parent (b,): block receiving its
    update (-1 for roots); children[b]: blocks whose updates it receives;
    factor_size: stored factor entries (sum over blocks of q_b * p_b and the
    floats of L11, see :data:`PACK_MIN`).
    """

    n: int
    starts: np.ndarray
    struct: list[np.ndarray]
    parent: np.ndarray
    children: list[list[int]]
    factor_size: int
    pattern: tuple[np.ndarray, np.ndarray]  # (indptr, indices) the analysis was made for
    stack_size: int = 0  # floats of pending updates at most, if they come and go LIFO

    def matches(self, K) -> bool:
        """True if K (CSC) has the pattern this analysis was made for."""
        ip, ix = self.pattern
        if K.shape != (self.n, self.n) or len(K.indices) != len(ix):
            return False
        if K.indices is ix and K.indptr is ip:
            return True
        return np.array_equal(K.indptr, ip) and np.array_equal(K.indices, ix)


def block_starts(n: int, starts: np.ndarray, max_block: int | None = None) -> np.ndarray:
    """Sorted, unique block boundaries 0 = s_0 < ... < s_b = n from the given starts,
    blocks longer than ``max_block`` split evenly (bounds the dense panel size)."""
    s = np.unique(np.clip(np.r_[0, np.asarray(starts, dtype=np.int64), n], 0, n))
    if max_block:
        parts = [s[:1]]
        for a, b in zip(s[:-1], s[1:], strict=True):
            k = -(-(b - a) // max_block)
            parts.append(np.linspace(a, b, k + 1).round().astype(np.int64)[1:])
        s = np.unique(np.concatenate(parts))
    return s


def analyse(K, starts: np.ndarray) -> Symbolic:
    """Symbolic factorisation of the symmetric CSC matrix K (both triangles
    stored, sorted indices) for the block boundaries ``starts`` (see
    :func:`block_starts`)."""
    n = K.shape[0]
    starts = np.asarray(starts, dtype=np.int64)
    nb = len(starts) - 1
    block_of = np.repeat(np.arange(nb), np.diff(starts))
    indptr, indices = K.indptr, K.indices
    struct: list[np.ndarray] = [np.zeros(0, np.intp)] * nb
    parent = np.full(nb, -1, dtype=np.int64)
    children: list[list[int]] = [[] for _ in range(nb)]
    size = 0
    for b in range(nb):
        a, e = int(starts[b]), int(starts[b + 1])
        rows = indices[indptr[a] : indptr[e]]
        parts = [rows[rows >= e]] + [struct[c][struct[c] >= e] for c in children[b]]
        s = np.unique(np.concatenate(parts)).astype(np.intp)
        struct[b] = s
        p = e - a
        size += p * len(s) + _l11_size(p)
        if len(s):
            parent[b] = block_of[s[0]]
            children[parent[b]].append(b)
    return Symbolic(
        n=n,
        starts=starts,
        struct=struct,
        parent=parent,
        children=children,
        factor_size=size,
        pattern=(indptr, indices),  # references, not copies (memory at 1M DOF)
        stack_size=_update_stack(struct, parent, children),
    )


def _update_stack(struct, parent, children) -> int:
    """Largest total size of the update matrices waiting for their parents, if each
    block finds its children's updates on top of a stack (a postorder); else 0."""
    pending: list[int] = []
    size = peak = 0
    for b, ch in enumerate(children):
        if ch:
            if pending[-len(ch) :] != ch:
                return 0
            del pending[-len(ch) :]
            size -= sum(len(struct[c]) ** 2 for c in ch)
        if parent[b] >= 0:
            pending.append(b)
            size += len(struct[b]) ** 2
            peak = max(peak, size)
    return peak


class Cholesky:
    """K = L L^T of a symmetric positive definite CSC matrix on a :class:`Symbolic`.

    ``solve(b)`` for b (n,) or (n, k); ``pivots`` (n,) the pivots L_ii^2 (the D
    of K = L D L^T with unit L); ``refactor(K)`` factorises new values on the
    same pattern. Raises NotPositiveDefiniteError.
    """

    def __init__(self, K, symbolic: Symbolic):
        self.symbolic = symbolic
        self.diag: list[np.ndarray] = []  # L11 of each block: (p, p) lower, or RFP
        self.below: list[np.ndarray] = []  # L21 of each block (q, p)
        self.pivots = np.empty(symbolic.n)
        self._store: np.ndarray | None = None  # all panels, reused by refactor
        self._levels: list | None = None  # the sparse sweep of repeated solves
        self._solves = 0
        self._factor(K)

    def refactor(self, K) -> None:
        """New values, same pattern (checked: ValueError otherwise)."""
        if not self.symbolic.matches(K):
            raise ValueError("refactor: the matrix pattern differs from the analysed one")
        self._levels, self._solves = None, 0
        self._factor(K)

    def _factor(self, K) -> None:
        from scipy.linalg.blas import dsyrk, dtrsm
        from scipy.linalg.lapack import dpotrf, dtrttf

        sy = self.symbolic
        starts = sy.starts
        indptr, indices, data = K.indptr, K.indices, K.data
        nb = len(starts) - 1
        empty = np.zeros((0, 0))
        diag: list[np.ndarray] = [empty] * nb
        below: list[np.ndarray] = [empty] * nb
        updates: dict[int, np.ndarray] = {}
        # the updates live on one stack when they come and go in postorder (fresh
        # arrays would be mapped and page-faulted anew: system time at 1M DOF)
        stack = np.empty(sy.stack_size) if sy.stack_size else None
        top = 0
        # one workspace for every front: fresh large arrays would each be mapped and
        # page-faulted anew (system time comparable to the arithmetic at 1M DOF)
        m_max = max((starts[b + 1] - starts[b] + len(sy.struct[b]) for b in range(nb)), default=0)
        work = np.empty(int(m_max) ** 2)
        q_max = max((len(x) for x in sy.struct), default=0)
        iwork = np.empty(q_max**2, dtype=np.intp)  # extend-add positions
        # a packed block is factorised dense here, then packed into the factor
        p_pack = max((p for p in np.diff(starts).tolist() if p >= PACK_MIN), default=0)
        square = np.empty(p_pack**2)
        if self._store is None or len(self._store) != sy.factor_size:
            self._store = np.empty(sy.factor_size)
        store, off = self._store, 0
        for b in range(nb):
            a, e = int(starts[b]), int(starts[b + 1])
            p = e - a
            s = sy.struct[b]
            q = len(s)
            front = np.concatenate([np.arange(a, e, dtype=np.int64), s])
            m = p + q
            Ff = work[: m * m]  # column j of the front starts at j * m
            Ff.fill(0.0)
            F = Ff.reshape((m, m), order="F")
            i0, i1 = indptr[a], indptr[e]
            rows = indices[i0:i1]
            cols = np.repeat(np.arange(0, p * m, m), np.diff(indptr[a : e + 1]))
            keep = rows >= a
            Ff[np.searchsorted(front, rows[keep]) + cols[keep]] = data[i0:i1][keep]
            for c in sy.children[b]:
                # extend-add: np.add.at on flat positions is ~5x faster than F[ix_] +=
                loc = np.searchsorted(front, sy.struct[c])
                # U (Fortran) entry (i, j) is flat i + q j and goes to loc[i] + m loc[j]
                qc = len(loc)
                dest = iwork[: qc * qc]
                np.add((m * loc)[:, None], loc, out=dest.reshape(qc, qc))
                np.add.at(Ff, dest, updates.pop(c).ravel(order="F"))
            if stack is not None and sy.children[b]:
                top -= sum(len(sy.struct[c]) ** 2 for c in sy.children[b])

            def new_update(q: int) -> np.ndarray:
                nonlocal top
                if stack is None:
                    return np.empty((q, q), order="F")
                u = stack[top : top + q * q].reshape((q, q), order="F")
                top += q * q
                return u

            if p == 0:
                if sy.parent[b] >= 0:
                    U = new_update(q)
                    U[...] = F
                    updates[b] = U
                continue
            # the panels are views into one array: factorised there in place (a packed
            # L11 in the square scratch first)
            n11 = _l11_size(p)
            packed = n11 < p * p
            L11 = (square[: p * p] if packed else store[off : off + n11]).reshape((p, p), order="F")
            L11[...] = F[:p, :p]
            c, info = dpotrf(L11, lower=1, clean=1, overwrite_a=1)
            if info != 0:
                raise NotPositiveDefiniteError(a + (info - 1 if info > 0 else 0))
            if not np.shares_memory(c, L11):
                L11[...] = c
            self.pivots[a:e] = np.diag(L11) ** 2
            if packed:
                arf, info = dtrttf(L11, transr="N", uplo="L")
                store[off : off + n11] = arf
                diag[b] = store[off : off + n11]
            else:
                diag[b] = L11
            off += n11
            if q:
                L21 = store[off : off + q * p].reshape((q, p), order="F")
                off += q * p
                L21[...] = F[p:, :p]
                c = dtrsm(1.0, L11, L21, side=1, lower=1, trans_a=1, overwrite_b=1)
                if not np.shares_memory(c, L21):
                    L21[...] = c
                below[b] = L21
                if sy.parent[b] >= 0:
                    U = new_update(q)
                    U[...] = F[p:, p:]
                    c = dsyrk(-1.0, L21, beta=1.0, c=U, lower=1, overwrite_c=1)
                    if not np.shares_memory(c, U):
                        U[...] = c
                    updates[b] = U
        self.diag, self.below = diag, below

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solve K x = b; b (n,) or (n, k).

        The first ``SWEEP_AFTER`` solves sweep the blocks one by one. After them (an
        eigensolver or an iteration calls it tens of times) the factor is also held as
        one sparse sweep per level of the block tree (:meth:`_level_sweeps`), when it
        has at most ``SWEEP_MAX_ENTRIES`` entries: a few sparse products per level
        instead of a few LAPACK calls per block.
        """
        return self._half(self._half(b, True), False)

    def solve_lower(self, b: np.ndarray) -> np.ndarray:
        """z = L^-1 b; b (n,) or (n, k)."""
        return self._half(b, True)

    def solve_upper(self, z: np.ndarray) -> np.ndarray:
        """x = L^-T z; z (n,) or (n, k)."""
        return self._half(z, False)

    def _half(self, b: np.ndarray, forward: bool) -> np.ndarray:
        """L^-1 b (forward) or L^-T b, in a new array of b's shape."""
        sy = self.symbolic
        b = np.asarray(b, dtype=float)
        y = np.array(b.reshape(sy.n, -1), order="C")
        if forward:
            self._solves += 1
            if self._levels is None and self._solves > SWEEP_AFTER:
                self._levels = self._level_sweeps() if sy.factor_size <= SWEEP_MAX_ENTRIES else []
        if self._levels:
            (self._forward_levels if forward else self._backward_levels)(y)
        else:
            (self._forward_blocks if forward else self._backward_blocks)(y)
        return y.reshape(b.shape)

    def _triangles(self, trans: bool):
        """A function (i, yt) -> None: yt (p, k) := L11^-1 yt (trans: L11^-T yt) in place
        for block i. Rows a:e of the C-ordered y, transposed, are a Fortran block that
        trsm / tfsm overwrite in place: L11 x = z is solved as x^T L11^T = z^T."""
        from scipy.linalg.blas import dtrsm
        from scipy.linalg.lapack import dtfsm

        diag, trans_a, op = self.diag, int(not trans), "N" if trans else "T"

        def solve(i: int, yt: np.ndarray) -> None:
            D = diag[i]
            if D.ndim == 2:
                dtrsm(1.0, D, yt.T, side=1, lower=1, trans_a=trans_a, overwrite_b=1)
                return
            c = dtfsm(1.0, D, yt.T, transr="N", side="R", uplo="L", trans=op, overwrite_b=1)
            if not np.shares_memory(c, yt):
                yt[...] = c.T

        return solve

    def _forward_blocks(self, y: np.ndarray) -> None:
        sy = self.symbolic
        starts = sy.starts.tolist()
        triangle = self._triangles(trans=False)
        for i in range(len(starts) - 1):
            a, e = starts[i], starts[i + 1]
            if a == e:
                continue
            yt = y[a:e]
            triangle(i, yt)
            s = sy.struct[i]
            if len(s):
                y[s] -= self.below[i] @ yt

    def _backward_blocks(self, y: np.ndarray) -> None:
        sy = self.symbolic
        starts = sy.starts.tolist()
        triangle = self._triangles(trans=True)
        for i in range(len(starts) - 2, -1, -1):
            a, e = starts[i], starts[i + 1]
            if a == e:
                continue
            yt = y[a:e]
            s = sy.struct[i]
            if len(s):
                yt -= self.below[i].T @ y[s]
            triangle(i, yt)

    def _level_sweeps(self) -> list:
        """Per level of the block tree (leaves 0, a parent one above its highest child):
        the DOFs of its blocks, the block-diagonal inverse of their L11 (CSR) and their
        L21 stacked on the rows they reach (CSC, a column per DOF). Blocks of one level
        are independent (none is another's ancestor), so a level is solved at once. Both
        matrices are laid out directly from the dense panels, in their storage order."""
        from scipy.linalg.lapack import dtfttr, dtrtri
        from scipy.sparse import csc_matrix, csr_matrix

        sy = self.symbolic
        nb = len(sy.starts) - 1
        height = np.zeros(nb, dtype=np.int64)
        for b in range(nb):  # postorder: children come before their parents
            if sy.parent[b] >= 0:
                height[sy.parent[b]] = max(height[sy.parent[b]], height[b] + 1)
        tril: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        levels = []
        for h in range(int(height.max()) + 1 if nb else 0):
            blocks = [b for b in np.flatnonzero(height == h) if sy.starts[b + 1] > sy.starts[b]]
            if not blocks:
                continue
            dofs = np.concatenate([np.arange(sy.starts[b], sy.starts[b + 1]) for b in blocks])
            reach = np.unique(np.concatenate([sy.struct[b] for b in blocks]))
            dv, dj, rowlen, bv, bi, collen = [], [], [], [], [], []
            c0 = 0
            for b in blocks:
                p = int(sy.starts[b + 1] - sy.starts[b])
                D = self.diag[b]
                if D.ndim == 1:  # packed: the dense triangle for the inverse
                    D = dtfttr(p, D, transr="N", uplo="L")[0]
                inv, info = dtrtri(D, lower=1)
                if info != 0:
                    return []  # a singular block: keep the block-by-block sweep
                if p not in tril:
                    tril[p] = np.tril_indices(p)  # row by row: CSR order
                r, c = tril[p]
                dv.append(inv[r, c])
                dj.append(c + c0)
                rowlen.append(np.arange(1, p + 1))
                q = len(sy.struct[b])
                if q:  # L21 (q, p) in Fortran order is its columns one after another
                    bv.append(self.below[b].ravel(order="F"))
                    bi.append(np.tile(np.searchsorted(reach, sy.struct[b]), p))
                collen.append(np.full(p, q))
                c0 += p
            m = len(dofs)
            ip = np.zeros(m + 1, dtype=np.int64)
            np.cumsum(np.concatenate(rowlen), out=ip[1:])
            dinv = csr_matrix((np.concatenate(dv), np.concatenate(dj), ip), shape=(m, m))
            below = None
            if bv:
                ip = np.zeros(m + 1, dtype=np.int64)
                np.cumsum(np.concatenate(collen), out=ip[1:])
                below = csc_matrix(
                    (np.concatenate(bv), np.concatenate(bi), ip), shape=(len(reach), m)
                )
            levels.append((dofs, dinv, reach, below))
        return levels

    def _forward_levels(self, y: np.ndarray) -> None:
        """L z = y in place, level by level upwards."""
        for dofs, dinv, reach, below in self._levels:
            x = dinv @ y[dofs]
            y[dofs] = x
            if below is not None:
                y[reach] -= below @ x

    def _backward_levels(self, y: np.ndarray) -> None:
        """L^T x = y in place, level by level downwards."""
        for dofs, dinv, reach, below in reversed(self._levels):
            z = y[dofs]
            if below is not None:
                z -= below.T @ y[reach]
            y[dofs] = dinv.T @ z
