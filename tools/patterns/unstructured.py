"""Unstructured point sets that follow a size field h (thesis 6.4.1, Appendix A).

- :func:`boundary_points`: points along every edge run about h apart, corners included.
- :func:`packing`: circle packing 2 (selection and removal from a dense default grid),
  done in parallel rounds: a candidate is selected when it has the highest priority
  among the candidates inside its circle, which are then removed (Luby's maximal
  independent set on the circle-overlap graph, found with a k-d tree).
- :func:`springs`: the attract-and-repel agents: springs F = -k (d - d0) on the Delaunay
  neighbours, d0 = h at the spring's middle, boundary points fixed, points that leave the
  domain re-inserted at a random place inside. The number of points is estimated from
  the size field and the area (no trial runs).

Lengths in metres.
"""

from __future__ import annotations

import numpy as np

from .domain import Domain
from .graph import delaunay, kept_triangles, merge_points, triangle_edges

PACK_RATIO = 0.69  # circle diameter / h: a random packing at this ratio has about h spacing


def boundary_points(domain: Domain, size) -> np.ndarray:
    """Points along each edge run, spaced by the local size (equal steps of the integral
    of ds/h along the run, rounded to whole steps); run ends (corners) included."""
    out = []
    for _, run in domain.pieces():
        seg = np.diff(run, axis=0)
        seglen = np.hypot(seg[:, 0], seg[:, 1])
        s_cum = np.concatenate([[0.0], np.cumsum(seglen)])
        total = s_cum[-1]
        # fine sampling of the run to integrate 1/h
        hmin = float(np.min(size(run)))
        m = int(min(max(20, np.ceil(total / (hmin / 8))), 200_000))
        s = np.linspace(0.0, total, m)
        pts = np.column_stack([np.interp(s, s_cum, run[:, 0]), np.interp(s, s_cum, run[:, 1])])
        inv_h = 1.0 / size(pts)
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (inv_h[1:] + inv_h[:-1]) * np.diff(s))])
        n = max(1, int(round(cum[-1])))
        target = np.linspace(0.0, cum[-1], n + 1)
        st = np.interp(target, cum, s)
        out.append(
            np.column_stack([np.interp(st, s_cum, run[:, 0]), np.interp(st, s_cum, run[:, 1])])
        )
    allp = np.vstack(out)
    keep, _ = merge_points(allp, 1e-7 * domain.scale)
    return allp[np.sort(keep)]


def sample(domain: Domain, size, n: int, rng, hmin: float) -> np.ndarray:
    """``n`` random points in the domain with density proportional to 1/h^2."""
    u0, v0, u1, v1 = domain.bounds
    out = np.zeros((0, 2))
    while len(out) < n:
        m = max(2 * (n - len(out)), 1000)
        p = np.column_stack([rng.uniform(u0, u1, m), rng.uniform(v0, v1, m)])
        p = p[domain.contains(p)]
        acc = rng.uniform(0, 1, len(p)) < (hmin / size(p)) ** 2
        out = np.vstack([out, p[acc]])
    return out[:n]


def packing(
    domain: Domain,
    size,
    seed: int = 0,
    ratio: float = PACK_RATIO,
    candidates: float = 6.0,
    fixed: np.ndarray | None = None,
) -> np.ndarray:
    """Circle packing 2: interior points no closer than ``ratio`` times the mean local
    size of any two of them, chosen from a dense random default grid (``candidates``
    per final point) with the ``fixed`` points (default: the boundary points) taken
    first. Returns the interior points."""
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(seed)
    fixed = boundary_points(domain, size) if fixed is None else fixed
    u0, v0, u1, v1 = domain.bounds
    # default grid: Poisson counts per background cell at `candidates` x the target density
    bg = float(size.hmin) if hasattr(size, "hmin") else float(np.min(size(domain.uv)))
    cu = np.arange(u0, u1, bg)
    cv = np.arange(v0, v1, bg)
    gu, gv = np.meshgrid(cu + bg / 2, cv + bg / 2)
    centres = np.column_stack([gu.ravel(), gv.ravel()])
    lam = candidates * 2.0 / (np.sqrt(3.0) * size(centres) ** 2) * bg * bg
    k = rng.poisson(lam)
    base = np.repeat(centres - bg / 2, k, axis=0)
    cand = base + rng.uniform(0.0, bg, (len(base), 2))
    cand = cand[domain.contains(cand)]
    pts = np.vstack([fixed, cand])
    h = size(pts)
    nfix = len(fixed)
    prio = np.concatenate([np.full(nfix, 2.0), rng.uniform(0.0, 1.0, len(cand))])
    K = 32
    tree = cKDTree(pts)
    dist, nb = tree.query(pts, k=min(K, len(pts)), distance_upper_bound=ratio * float(h.max()))
    valid = nb < len(pts)
    nbs = np.where(valid, nb, 0)
    conflict = (
        valid & (dist < ratio * 0.5 * (h[:, None] + h[nbs])) & (nbs != np.arange(len(pts))[:, None])
    )
    # the conflicting pairs (i, j), grouped by i; each round keeps those of two alive points
    ii = np.repeat(np.arange(len(pts)), conflict.sum(axis=1))
    jj = nbs[conflict]
    alive = np.ones(len(pts), bool)
    chosen = np.zeros(len(pts), bool)
    while alive.any():
        keep = alive[ii] & alive[jj]
        ii, jj = ii[keep], jj[keep]
        pmax = np.full(len(pts), -1.0)  # the highest priority among i's alive rivals
        if len(ii):
            first = np.flatnonzero(np.r_[True, ii[1:] != ii[:-1]])
            pmax[ii[first]] = np.maximum.reduceat(prio[jj], first)
        sel = alive & (prio > pmax)
        chosen |= sel
        alive &= ~sel
        alive[ii[sel[jj]]] = False  # a rival was selected
    inner = chosen.copy()
    inner[:nfix] = False
    return pts[inner]


def _neighbours(x, domain, k: int, last: list | None = None) -> np.ndarray:
    """Spring pairs: the Delaunay neighbours (k = 0) or the k nearest points. ``last``
    holds the previous triangulation (repaired by edge flips when the points moved)."""
    if k <= 0:
        if last is None or len(x) < 3:
            return triangle_edges(delaunay(x, domain))
        from .flips import moved, triangulate

        tri = moved(last[0], x) if last else None
        last[:] = [tri if tri is not None else triangulate(x)]
        return triangle_edges(kept_triangles(x, last[0].simplices, domain))
    from scipy.spatial import cKDTree

    _, nb = cKDTree(x).query(x, k=k + 1)
    pairs = np.column_stack([np.repeat(np.arange(len(x)), k), nb[:, 1:].ravel()])
    from .graph import unique_edges

    return unique_edges(pairs)


def springs(
    domain: Domain,
    size,
    seed: int = 0,
    iterations: int = 20,
    count: int | None = None,
    stiffness: float = 0.2,
    tol: float = 2e-3,
    progress=None,
    neighbours: int = 0,
    pressure: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Attract-and-repel point set. Returns (points, fixed mask, info).

    The interior count is ``count`` or the estimate (integral of 2/(sqrt(3) h^2) over the
    area, minus half the boundary points, whose cells are halves). The start is a circle
    packing topped up or thinned to that count; every step moves each free point by
    ``stiffness`` times the sum of its spring forces F = -(d - d0) (d0 = h, unit k) from
    its Delaunay neighbours (or its ``neighbours`` nearest points, as the thesis's 3).
    With ``pressure`` P > 0 the springs only repel, with rest lengths scaled so that they
    would fill the area with P to spare (Persson and Strang's DistMesh rule): better
    shaped triangles than the thesis's attract-and-repel equilibrium.
    """
    rng = np.random.default_rng(seed)
    bpts = boundary_points(domain, size)
    est = size.count_estimate(domain)
    n_int = int(round(est - 0.5 * len(bpts))) if count is None else int(count)
    n_int = max(n_int, 0)
    start = packing(domain, size, seed=seed, fixed=bpts)
    if len(start) > n_int:
        start = start[np.sort(rng.choice(len(start), n_int, replace=False))]
    elif len(start) < n_int:
        start = np.vstack([start, sample(domain, size, n_int - len(start), rng, size.hmin)])
    x = np.vstack([bpts, start])
    fixed = np.zeros(len(x), bool)
    fixed[: len(bpts)] = True
    free = ~fixed
    edges = None
    last: list = []  # the last Delaunay triangulation
    ref = x.copy()
    it = 0
    reinserted = 0
    hmin = size.hmin
    for it in range(1, iterations + 1):
        if edges is None or np.hypot(*(x - ref).T).max() > 0.1 * hmin:
            edges = _neighbours(x, domain, neighbours, last)
            ref = x.copy()
        a, b = edges[:, 0], edges[:, 1]
        d = x[b] - x[a]
        length = np.hypot(d[:, 0], d[:, 1])
        d0 = size(0.5 * (x[a] + x[b]))
        if pressure > 0:  # repulsion only, rest lengths scaled to fill the area
            d0 = d0 * (1 + pressure) * np.sqrt((length**2).sum() / (d0**2).sum())
            stretch = np.maximum(d0 - length, 0.0)
        else:
            stretch = d0 - length
        f = (stretch / np.maximum(length, 1e-12))[:, None] * d  # on b, away from a
        n = len(x)
        force = np.column_stack(
            [
                np.bincount(b, f[:, 0], n) - np.bincount(a, f[:, 0], n),
                np.bincount(b, f[:, 1], n) - np.bincount(a, f[:, 1], n),
            ]
        )
        step = stiffness * force
        step[fixed] = 0.0
        new = x + step
        out = free & ~domain.contains(new)
        if out.any():
            reinserted += int(out.sum())
            new[out] = sample(domain, size, int(out.sum()), rng, hmin)
            edges = None
        move = np.hypot(*(new - x).T) / size(x)
        x = new
        if progress is not None:
            progress(it, float(move[free].max()) if free.any() else 0.0)
        if free.any() and np.percentile(move[free], 99) < tol and not out.any():
            break
    info = {
        "estimate": est,
        "boundary": len(bpts),
        "interior": int(free.sum()),
        "iterations": it,
        "reinserted": reinserted,
    }
    return x, fixed, info
