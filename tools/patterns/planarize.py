"""Planar glass on unstructured walls: move the nodes of a mapped 3-D model so that every
cell (glass panel) is planar, the nodes stay near the wall surface and the members keep
their lengths (docs/patterns.md, section planarize).

One sparse nonlinear least-squares problem (``scipy.optimize.least_squares``, trust region
reflective with bounds, LSMR steps, analytic sparse Jacobian). Unknowns: the displacement
of every moving node in its frame (surface normal N, two tangents) and, for every cell of
4 or more vertices, its plane (change of the unit normal n from the initial best fit, and
the offset d from the initial centroid c). Residuals, each divided by its tolerance:

- planarity, per cell vertex: ``(n . (p - c) - d) / tolerance``, weight ``w_plane``;
- unit normals, per cell: ``|n|^2 - 1``, weight 1000;
- closeness to the surface, per node: ``(p - f) . N / surface_tolerance``, ``f`` the
  node's foot point on the surface, weight ``w_surface`` (0.1);
- member lengths, per line: ``(L - L0) / (length_tolerance L0)``, weight ``w_length``;
- fairness, per node and axis: ``(p - p0) / L_mean``, weight ``w_fair`` (0.1).

The surface and length tolerances are also bounds: the move along N is at most
``MARGIN`` x the surface tolerance, each tangential move at most ``SLIDE`` x the length
tolerance x the node's shortest line. Rounds (at most ``rounds`` of ``iterations``
evaluations, warm-started): a round that misses the length tolerance multiplies the
length weight by 4, one whose measured surface distance exceeds the tolerance shrinks the
bounds, one within both that misses the flatness multiplies the planarity weight by 4.
The result is the flattest state within the surface and length tolerances (the input
when none is, and when it is already flat).

Fixed and sliding nodes: a node tagged with two sides (a corner: bottom,left ...) is
fixed; a node tagged with one side (bottom, top, left, right: the supports) moves along
its boundary edge (the principal direction of its same-side lines) and across it and
along the normal only within the bounds; a boundary node with no such line, and a node
in no cell, is fixed. Every other node moves in 3-D.

A limit of geometry, not of the solver: the faces of a polygon mesh with three members
at every node are planar only where the mesh curves in both directions; on a
single-curved (developable) wall such as a cylinder or the SNHM wall the planar faces
must bow away from the surface, the more the larger the cells against the radius.

Units: m.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model

from .graph import cell_edges
from .quality import best_fit_planes

SIDES = ("bottom", "top", "left", "right")
W_NORM = 1000.0
SLIDE = 0.35  # tangential moves: this x the length tolerance x the shortest line
LSMR_STEPS = 60  # inner iterations of a trust-region step (an inexact step suffices)
MARGIN = 0.9  # the share of the surface tolerance the normal displacement may take
GROWTH = 4.0


@dataclass
class Reference:
    """The surface the nodes must stay near: ``frame(xyz)`` gives foot points and unit
    normals (n, 3) of node positions, ``distance(xyz)`` the distance (m) from it."""

    kind: str
    frame: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    distance: Callable[[np.ndarray], np.ndarray]


def surface_reference(surface) -> Reference:
    """A wall :class:`~cellwall.tools.surface.Surface`: the foot point is on the surface
    at the node's own height (its horizontal projection), the distance is the plan
    distance times the horizontal part of the normal (the distance along the normal)."""

    def frame(xyz):
        t = surface.ruled.project_t(xyz)
        foot = surface.ruled.point(t, xyz[:, 2])
        return foot, surface.normals_at(foot)

    def distance(xyz):
        foot, normal = frame(xyz)
        return np.abs(np.einsum("ij,ij->i", xyz - foot, normal))

    name = surface.meta.get("name", "surface")
    return Reference(f"the surface {name}", frame, distance)


def model_reference(model: Model, offsets: np.ndarray, values: np.ndarray) -> Reference:
    """The model's own initial node positions and their tangent planes: normals from the
    columns nx ny nz when present, else the mean of the adjacent cells' normals."""
    p0 = model.xyz.copy()
    if all(c in model.nodes for c in ("nx", "ny", "nz")):
        normal = np.column_stack([model.nodes[c] for c in ("nx", "ny", "nz")]).astype(float)
        kind = "the initial node positions and their normals (nx ny nz)"
    else:
        normal = cell_normals_at_nodes(p0, offsets, values)
        kind = "the initial node positions, normals estimated from the adjacent cells"
    normal = normal / np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)

    def distance(xyz):
        return np.abs(np.einsum("ij,ij->i", xyz - p0, normal))

    return Reference(kind, lambda xyz: (p0, normal), distance)


def cell_normals_at_nodes(xyz: np.ndarray, offsets: np.ndarray, values: np.ndarray):
    """Unit node normals (n, 3): the sum of the adjacent cells' Newell normals (area
    weighted, oriented by the vertex order); zero for a node in no cell."""
    ab, row = cell_edges(offsets, values)
    cross = np.cross(xyz[ab[:, 0]], xyz[ab[:, 1]])
    cell_n = np.zeros((len(offsets) - 1, 3))
    np.add.at(cell_n, row, cross)
    node_n = np.zeros_like(xyz)
    np.add.at(node_n, values, cell_n[row])
    length = np.linalg.norm(node_n, axis=1, keepdims=True)
    return np.divide(node_n, length, out=np.zeros_like(node_n), where=length > 0)


@dataclass
class Figures:
    """Flatness (largest vertex distance from the best-fit plane, m), surface distance (m)
    and relative member length change of one state of the model."""

    flat_max: float
    flat_p95: float
    surface_max: float
    surface_p95: float
    length_max: float

    def line(self) -> str:
        return (
            f"flatness max {1e3 * self.flat_max:.2f} mm, p95 {1e3 * self.flat_p95:.2f} mm; "
            f"surface distance max {1e3 * self.surface_max:.1f} mm, p95 "
            f"{1e3 * self.surface_p95:.1f} mm; length change max {100 * self.length_max:.2f} %"
        )


@dataclass
class Result:
    """What :func:`planarize` did: figures before and after, the reference surface, node
    counts (fixed, sliding, free), rounds, evaluations and the tolerances."""

    before: Figures
    after: Figures
    reference: str
    fixed: int
    sliding: int
    free: int
    rounds: int
    evaluations: int
    tolerances: tuple[float, float, float]
    weights: dict[str, float] = field(default_factory=dict)

    def shortfall(self) -> str | None:
        """One line saying which tolerances are missed and by how much, or None."""
        tol, tol_s, tol_l = self.tolerances
        a = self.after
        miss = []
        if a.flat_max > tol * (1 + 1e-9):
            miss.append(f"flatness {1e3 * a.flat_max:.2f} mm > {1e3 * tol:g} mm")
        if a.surface_max > tol_s * (1 + 1e-9):
            miss.append(f"surface distance {1e3 * a.surface_max:.1f} mm > {1e3 * tol_s:g} mm")
        if a.length_max > tol_l * (1 + 1e-9):
            miss.append(f"length change {100 * a.length_max:.2f} % > {100 * tol_l:g} %")
        return "tolerances not met: " + "; ".join(miss) if miss else None

    def lines(self) -> list[str]:
        return [
            f"reference surface: {self.reference}",
            f"nodes: {self.free} free, {self.sliding} sliding on their boundary edge, "
            f"{self.fixed} fixed",
            f"before: {self.before.line()}",
            f"after:  {self.after.line()} ({self.rounds} rounds, {self.evaluations} evaluations)",
        ]


def boundary_basis(model: Model, xyz, lines, in_cell, normal, limit: float, slide: float):
    """The displacement basis and its bounds: for every moving node three columns of
    length 1, the node normal N (displacement bounded by +-``limit``, m) and two tangent
    directions (free; for a sliding node the boundary edge, free, and across it within
    the surface, bounded by +-``limit``); none for a fixed node. Returns the sparse basis
    (3n, k), the lower and upper bounds (k,) and the counts (fixed, sliding, free)."""
    import scipy.sparse as sp

    n = len(xyz)
    side = np.column_stack([model.has_tag(s) for s in SIDES]) if n else np.zeros((0, 4), bool)
    n_sides = side.sum(axis=1)
    # the principal direction of the same-side lines at each one-side node
    scatter = np.zeros((n, 3, 3))
    hits = np.zeros(n, np.int64)
    if len(lines):
        same = (side[lines[:, 0]] & side[lines[:, 1]]).any(axis=1)
        e = xyz[lines[same, 1]] - xyz[lines[same, 0]]
        e /= np.linalg.norm(e, axis=1, keepdims=True)
        outer = e[:, :, None] * e[:, None, :]
        for end in (0, 1):
            np.add.at(scatter, lines[same, end], outer)
            np.add.at(hits, lines[same, end], 1)
    sliding = (n_sides == 1) & (hits > 0) & in_cell
    free = (n_sides == 0) & in_cell
    moving = np.flatnonzero(free | sliding)
    nn = normal[moving] / np.maximum(np.linalg.norm(normal[moving], axis=1, keepdims=True), 1e-300)
    # a first tangent: the edge of a sliding node, else any direction across N
    t1 = np.where(np.abs(nn[:, [2]]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    edge = sliding[moving]
    if edge.any():
        t1[edge] = np.linalg.eigh(scatter[moving[edge]])[1][:, :, -1]
    t1 = t1 - np.einsum("ij,ij->i", t1, nn)[:, None] * nn
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(nn, t1)
    frame = np.stack([nn, t1, t2], axis=2)  # (m, 3 axes, 3 columns)
    r = np.repeat(3 * moving[:, None] + np.arange(3), 3, axis=1).ravel()
    c = np.tile(np.arange(3), 3 * len(moving)) + 3 * np.repeat(np.arange(len(moving)), 9)
    basis = sp.csr_matrix((frame.ravel(), (r, c)), shape=(3 * n, 3 * len(moving)))
    # tangential moves: at most ``slide`` x the node's shortest line, so that no line
    # changes its length by more than about 2 sqrt(2) slide
    shortest = np.full(n, np.inf)
    if len(lines):
        L = np.linalg.norm(xyz[lines[:, 1]] - xyz[lines[:, 0]], axis=1)
        for end in (0, 1):
            np.minimum.at(shortest, lines[:, end], L)
    tangential = slide * shortest[moving]
    bound = np.column_stack([np.full(len(moving), limit), tangential, tangential])
    bound[edge, 2] = np.minimum(limit, tangential[edge])
    nf, ns = int(free.sum()), int(sliding.sum())
    return basis, bound.ravel(), (n - nf - ns, ns, nf)


class _Problem:
    """The residuals and their sparse Jacobian for one round (weights fixed)."""

    def __init__(self, p0, basis, lines, offsets, values, foot, normal, weights, tol, n0):
        import scipy.sparse as sp

        self.sp = sp
        self.p0, self.basis, self.lines = p0, basis, lines
        counts = np.diff(offsets)
        keep = counts >= 4
        row = np.repeat(np.arange(len(counts)), counts)
        take = keep[row]
        self.vert = values[take]
        self.vcell = np.cumsum(keep)[row[take]] - 1  # 0.. over the kept cells
        self.ncell = int(keep.sum())
        # planes about the cells' initial centroids: d stays small, the problem well scaled
        centre = np.zeros((len(counts), 3))
        np.add.at(centre, row, p0[values])
        self.centre = (centre / np.maximum(counts, 1)[:, None])[keep]
        self.rel = p0[self.vert] - self.centre[self.vcell]
        self.foot, self.normal = foot, normal
        self.L0 = np.linalg.norm(p0[lines[:, 1]] - p0[lines[:, 0]], axis=1)
        self.mean_length = float(self.L0.mean()) if len(lines) else 1.0
        self.w = weights
        self.tol = tol
        self.k = basis.shape[1]
        self.n = len(p0)
        self.n0 = n0  # the initial plane normals; the unknowns are the changes

    def unpack(self, q):
        p = self.p0 + (self.basis @ q[: self.k]).reshape(-1, 3)
        planes = q[self.k :].reshape(-1, 4)
        return p, self.n0 + planes[:, :3], planes[:, 3]

    def residuals(self, q):
        tol, tol_s, tol_l = self.tol
        w = self.w
        p, nrm, d = self.unpack(q)
        c = self.vcell
        rel = p[self.vert] - self.centre[c]
        plane = (np.einsum("ij,ij->i", nrm[c], rel) - d[c]) * (w["plane"] / tol)
        unit = (np.einsum("ij,ij->i", nrm, nrm) - 1.0) * W_NORM
        surf = np.einsum("ij,ij->i", p - self.foot, self.normal) * (w["surface"] / tol_s)
        e = p[self.lines[:, 1]] - p[self.lines[:, 0]]
        L = np.linalg.norm(e, axis=1)
        length = (L - self.L0) / self.L0 * (w["length"] / tol_l)
        fair = (p - self.p0).ravel() * (w["fair"] / self.mean_length)
        return np.concatenate([plane, unit, surf, length, fair])

    def jacobian(self, q):
        """d residuals / d (node coordinates, planes), as CSR, then times the basis."""
        sp = self.sp
        tol, tol_s, tol_l = self.tol
        w = self.w
        p, nrm, _ = self.unpack(q)
        n3, c, v = 3 * self.n, self.vcell, self.vert
        npl, nc, nl = len(v), self.ncell, len(self.lines)
        ax = np.arange(3)
        rows, cols, vals = [], [], []

        def put(r, col, val):
            rows.append(np.asarray(r).ravel())
            cols.append(np.asarray(col).ravel())
            vals.append(np.asarray(val).ravel())

        r0 = np.arange(npl)
        a = w["plane"] / tol
        put(np.repeat(r0, 3), 3 * v[:, None] + ax, a * nrm[c])  # d/dp
        put(np.repeat(r0, 3), n3 + 4 * c[:, None] + ax, a * (p[v] - self.centre[c]))  # d/dn
        put(r0, n3 + 4 * c + 3, np.full(npl, -a))  # d/dd
        r1 = npl + np.arange(nc)
        put(np.repeat(r1, 3), n3 + 4 * np.arange(nc)[:, None] + ax, 2 * W_NORM * nrm)
        r2 = npl + nc + np.arange(self.n)
        put(
            np.repeat(r2, 3),
            3 * np.arange(self.n)[:, None] + ax,
            w["surface"] / tol_s * self.normal,
        )
        r3 = npl + nc + self.n + np.arange(nl)
        e = p[self.lines[:, 1]] - p[self.lines[:, 0]]
        L = np.linalg.norm(e, axis=1)
        g = e / (L * self.L0)[:, None] * (w["length"] / tol_l)
        put(np.repeat(r3, 3), 3 * self.lines[:, 1:2] + ax, g)
        put(np.repeat(r3, 3), 3 * self.lines[:, 0:1] + ax, -g)
        r4 = npl + nc + self.n + nl + np.arange(n3)
        put(r4, np.arange(n3), np.full(n3, w["fair"] / self.mean_length))
        m = npl + nc + self.n + nl + n3
        J = sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(m, n3 + 4 * nc),
        )
        return sp.hstack([J[:, :n3] @ self.basis, J[:, n3:]], format="csr")


def figures(xyz, p0, lines, offsets, values, reference: Reference) -> Figures:
    """The flatness, surface distance and length change of node positions ``xyz``."""
    flat = best_fit_planes(xyz, offsets, values)[2]
    dist = reference.distance(xyz)
    L0 = np.linalg.norm(p0[lines[:, 1]] - p0[lines[:, 0]], axis=1)
    L = np.linalg.norm(xyz[lines[:, 1]] - xyz[lines[:, 0]], axis=1)
    change = np.abs(L / L0 - 1.0) if len(lines) else np.zeros(1)
    flat = flat if len(flat) else np.zeros(1)
    dist = dist if len(dist) else np.zeros(1)
    return Figures(
        float(flat.max()),
        float(np.percentile(flat, 95)),
        float(dist.max()),
        float(np.percentile(dist, 95)),
        float(change.max()),
    )


def planarize(
    model: Model,
    surface=None,
    *,
    tolerance: float = 0.002,
    surface_tolerance: float = 0.05,
    length_tolerance: float = 0.05,
    iterations: int = 100,
    rounds: int = 5,
    weights: dict[str, float] | None = None,
    jac: str = "analytic",
    step: float = 0.01,
    source: str = "<model>",
) -> tuple[Model, Result]:
    """A copy of the mapped 3-D ``model`` with planar cells (see the module docstring),
    and the :class:`Result`. ``surface``: a Surface to stay near, else the model's own
    initial node positions and normals. ``iterations``: most evaluations per round.
    ``jac``: 'analytic' (default) or '2-point' (finite differences on the same sparsity,
    ``jac_sparsity``; slower, a check)."""
    from scipy.optimize import least_squares

    for name, value in (
        ("tolerance", tolerance),
        ("surface tolerance", surface_tolerance),
        ("length tolerance", length_tolerance),
    ):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be > 0, got {value!r}")
    if model.meta.get("space") == "domain" or (
        len(model.nodes) and np.allclose(model.xyz[:, 2], 0.0)
    ):
        raise InputError("a 2-D pattern: planarize a mapped 3-D wall (cw-uvmap first)", source)
    w = {"plane": 1.0, "surface": 0.1, "length": 1.0, "fair": 0.1} | (weights or {})
    tol = (tolerance, surface_tolerance, length_tolerance)
    p0 = model.xyz.copy()
    lines = model.line_nodes() if len(model.lines) else np.zeros((0, 2), np.int64)
    rag = model.cells["nodes"] if len(model.cells) else None
    if rag is None:
        offsets, values = np.zeros(1, np.int64), np.zeros(0, np.int64)
    else:
        offsets, values = rag.offsets, model.node_index(rag.values)
    reference = (
        surface_reference(surface)
        if surface is not None
        else model_reference(model, offsets, values)
    )
    in_cell = np.zeros(len(p0), bool)
    in_cell[values] = True
    normal0 = reference.frame(p0)[1]
    limit = MARGIN * surface_tolerance
    basis, bound, (n_fixed, n_slide, n_free) = boundary_basis(
        model, p0, lines, in_cell, normal0, limit, SLIDE * length_tolerance
    )
    before = figures(p0, p0, lines, offsets, values, reference)
    normal, _, _ = best_fit_planes(p0, offsets, values)
    keep = np.diff(offsets) >= 4
    n0 = normal[keep]  # planes through the initial centroids; unknowns: changes from there
    k = basis.shape[1]
    q = np.zeros(k + 4 * len(n0))
    scale = np.concatenate([np.full(k, step), np.full(4 * len(n0), step / 10)])
    xyz, after, evaluations, done = p0, before, 0, 0
    best = (p0, before)  # the flattest state within the surface and length tolerances
    for r in range(rounds if before.flat_max > tolerance else 0):  # planar: left as it is
        done = r + 1
        hi = np.concatenate(
            [bound * (limit / (MARGIN * surface_tolerance)), np.full(4 * len(n0), np.inf)]
        )
        q = np.clip(q, -hi * (1 - 1e-9), hi * (1 - 1e-9))
        foot, nrm = reference.frame(xyz)
        prob = _Problem(p0, basis, lines, offsets, values, foot, nrm, dict(w), tol, n0)
        kw = {"jac": prob.jacobian} if jac == "analytic" else {"jac": jac}
        if jac != "analytic":
            pattern = prob.jacobian(q)
            pattern.data[:] = 1.0
            kw["jac_sparsity"] = pattern
        sol = least_squares(
            prob.residuals,
            q,
            bounds=(-hi, hi),
            method="trf",
            tr_solver="lsmr",
            tr_options={"maxiter": LSMR_STEPS},
            x_scale=scale,
            max_nfev=iterations,
            **kw,
        )
        q = sol.x
        evaluations += int(sol.nfev)
        xyz = prob.unpack(q)[0]
        after = figures(xyz, p0, lines, offsets, values, reference)
        near = after.surface_max <= surface_tolerance and after.length_max <= length_tolerance
        if near and after.flat_max < best[1].flat_max:
            best = (xyz, after)
        if near and after.flat_max <= tolerance:
            break
        if after.surface_max > surface_tolerance:  # the tangential moves left the surface
            limit *= 0.95 * surface_tolerance / after.surface_max
        if after.length_max > length_tolerance:
            w["length"] *= GROWTH
        if near:
            w["plane"] *= GROWTH
    if done:
        xyz, after = best if best[1] is not before or not near else (xyz, after)
    out = model.copy()
    out.set_xyz(xyz)
    if surface is not None and all(c in out.nodes for c in ("nx", "ny", "nz")):
        nn = reference.frame(xyz)[1]
        out.nodes["nx"], out.nodes["ny"], out.nodes["nz"] = nn[:, 0], nn[:, 1], nn[:, 2]
    _orient_lines(out, lines)
    result = Result(
        before, after, reference.kind, n_fixed, n_slide, n_free, done, evaluations, tol, w
    )
    return out, result


def _orient_lines(model: Model, lines: np.ndarray) -> None:
    """Line orientation vectors vx vy vz made perpendicular to the moved members again."""
    if not len(lines) or not all(c in model.lines for c in ("vx", "vy", "vz")):
        return
    xyz = model.xyz
    v = np.column_stack([model.lines[c] for c in ("vx", "vy", "vz")]).astype(float)
    e = xyz[lines[:, 1]] - xyz[lines[:, 0]]
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    v -= np.einsum("ij,ij->i", v, e)[:, None] * e
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    model.lines["vx"], model.lines["vy"], model.lines["vz"] = v[:, 0], v[:, 1], v[:, 2]
