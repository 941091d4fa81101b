"""The unfolded 2-D domain a pattern lives in: a counter-clockwise polygon in (u, v) metres
whose edges carry the tags bottom/right/top/left.

Sources, in order: a model's ``domain`` table (what ``cw-loft`` writes), a plain polygon
text file (``u v [edge]`` per line), or the built-in SNHM default domain.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.textlines import data_lines, numbers

SIDES = ("bottom", "top", "left", "right")
CORNER_DEG = 5.0  # a boundary turn above this many degrees is a corner of the pattern


@dataclass
class Domain:
    """Polygon ``uv`` (k, 2) in metres, counter-clockwise; ``edges[i]`` tags the edge from
    vertex i to vertex i+1."""

    uv: np.ndarray
    edges: list[str]
    source: str = "<domain>"

    # -- construction ------------------------------------------------------------------
    @classmethod
    def make(cls, uv, edges=None, source: str = "<domain>") -> Domain:
        """Validate and normalise (closing point dropped, made counter-clockwise)."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        if edges is not None:
            edges = [str(e) for e in edges]
        if len(uv) > 1 and np.allclose(uv[0], uv[-1]):
            uv = uv[:-1]
            edges = edges[:-1] if edges is not None else None
        if len(uv) < 3:
            raise InputError("the domain polygon needs at least 3 vertices", source)
        if not np.isfinite(uv).all():
            raise InputError("the domain polygon has a non-finite coordinate", source)
        area = signed_area(uv)
        scale = float(np.ptp(uv, axis=0).max())
        c = uv - uv.mean(axis=0)
        flat = np.linalg.svd(c, compute_uv=False)[-1] <= 1e-12 * max(scale, 1e-300)
        if not flat:
            check_simple(uv, source, "domain polygon")
        if flat or abs(area) <= 1e-12 * max(scale, 1e-300) ** 2:
            raise InputError("the domain polygon has zero area", source)
        if area < 0:
            uv = uv[::-1].copy()
            if edges is not None:
                k = len(edges)
                edges = [edges[(k - 2 - j) % k] for j in range(k)]
        if edges is None or all(e in ("", "-") for e in edges):
            edges = auto_edges(uv)
        return cls(uv, edges, source)

    @classmethod
    def from_table(cls, table, source: str = "<domain>") -> Domain:
        """From a ``domain`` table (columns id u v [edge])."""
        for c in ("u", "v"):
            if c not in table:
                raise InputError(f"the domain table has no column {c!r}", source)
        order = np.argsort(table["id"], kind="stable") if "id" in table else slice(None)
        uv = np.column_stack([table["u"], table["v"]]).astype(float)[order]
        edges = np.asarray(table["edge"], str)[order].tolist() if "edge" in table else None
        return cls.make(uv, edges, source)

    def to_table(self):
        from cellwall.formats.model import Table

        return Table(
            {
                "id": np.arange(1, len(self.uv) + 1),
                "u": self.uv[:, 0].copy(),
                "v": self.uv[:, 1].copy(),
                "edge": np.asarray(self.edges, dtype=str),
            }
        )

    # -- geometry ----------------------------------------------------------------------
    @cached_property
    def polygon(self):
        import shapely

        p = shapely.Polygon(self.uv)
        shapely.prepare(p)
        return p

    @property
    def area(self) -> float:
        return signed_area(self.uv)

    @property
    def scale(self) -> float:
        """The largest extent of the domain in metres."""
        return float(np.ptp(self.uv, axis=0).max())

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        lo, hi = self.uv.min(axis=0), self.uv.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    def segments(self) -> tuple[np.ndarray, np.ndarray]:
        """Edge start and end points, each (k, 2)."""
        return self.uv, np.roll(self.uv, -1, axis=0)

    def contains(self, xy: np.ndarray, tol: float = 0.0) -> np.ndarray:
        """Mask of the points inside the domain or within ``tol`` metres of it."""
        import shapely

        xy = np.asarray(xy, float).reshape(-1, 2)
        inside = shapely.contains_xy(self.polygon, xy[:, 0], xy[:, 1])
        if tol > 0:
            near = ~inside
            if near.any():
                inside[near] = self.near_boundary(xy[near], tol)
        return inside

    def boundary_distance(self, xy: np.ndarray) -> np.ndarray:
        """Distance in metres of each point to the domain boundary."""
        import shapely

        xy = np.asarray(xy, float).reshape(-1, 2)
        return shapely.distance(self.polygon.exterior, shapely.points(xy))

    @cached_property
    def _samples(self):
        """The boundary sampled about scale/4000 apart, in a k-d tree, and that step."""
        from scipy.spatial import cKDTree

        a, b = self.segments()
        step = self.scale / 4000.0
        n = np.maximum(np.ceil(np.hypot(*(b - a).T) / step).astype(int), 1)
        t = np.concatenate([np.arange(k) / k for k in n.tolist()])
        e = np.repeat(np.arange(len(a)), n)
        pts = a[e] + t[:, None] * (b - a)[e]
        seg = np.hypot(*(b - a).T) / n
        return cKDTree(pts), float(seg.max())

    def near_boundary(self, xy: np.ndarray, dist: float) -> np.ndarray:
        """Mask of the points within ``dist`` metres of the boundary (exact distances,
        computed only for the points a sampled boundary puts near it)."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        tree, step = self._samples
        ds, _ = tree.query(xy, distance_upper_bound=dist + step)
        cand = np.flatnonzero(ds - 0.5 * step <= dist)
        out = np.zeros(len(xy), bool)
        if len(cand):
            out[cand] = self.boundary_distance(xy[cand]) <= dist
        return out

    def edge_distances(self, xy: np.ndarray) -> np.ndarray:
        """(n, k) distance of each point to each polygon edge."""
        a, b = self.segments()
        return segment_distance(np.asarray(xy, float).reshape(-1, 2), a, b)

    def tags(self, xy: np.ndarray, tol: float | None = None) -> np.ndarray:
        """Tag per point: the tags of the edges within ``tol`` (corners get both), or
        ``interior``. ``tol`` defaults to 1e-7 of the domain size."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        tol = 1e-7 * self.scale if tol is None else tol
        out = np.full(len(xy), "interior", dtype=object)
        if len(xy) == 0:
            return out.astype(str)
        near = np.flatnonzero(self.near_boundary(xy, tol))
        if len(near):
            names = _tag_order(self.edges)
            code = {n: 1 << i for i, n in enumerate(names)}
            bits = np.zeros(len(near), dtype=np.int64)
            hit = self.edge_distances(xy[near]) <= tol
            for e, name in enumerate(self.edges):
                bits[hit[:, e]] |= code[name]
            uniq, inv = np.unique(bits, return_inverse=True)
            labels = [",".join(n for n in names if u & code[n]) or "interior" for u in uniq]
            out[near] = np.asarray(labels, dtype=object)[inv.ravel()]
        return out.astype(str)

    def runs(self) -> list[tuple[str, np.ndarray]]:
        """The boundary as runs of consecutive edges with one tag: (tag, polyline (m, 2))."""
        k = len(self.edges)
        starts = [i for i in range(k) if self.edges[i] != self.edges[i - 1]]
        if not starts:  # one tag all round
            return [(self.edges[0], np.vstack([self.uv, self.uv[:1]]))]
        out = []
        for n, s in enumerate(starts):
            e = starts[(n + 1) % len(starts)]
            idx = [(s + j) % k for j in range(((e - s) % k) + 1)]
            out.append((self.edges[s], self.uv[idx]))
        return out

    def corners(self, angle: float = CORNER_DEG) -> np.ndarray:
        """Indices of the polygon vertices that are corners of the pattern: where the edge
        tag changes or the boundary turns by more than ``angle`` degrees (the vertices of
        a finely sampled curve are not corners)."""
        d_in = self.uv - np.roll(self.uv, 1, axis=0)
        d_out = np.roll(self.uv, -1, axis=0) - self.uv
        cross = d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0]
        dot = (d_in * d_out).sum(1)
        turn = np.degrees(np.abs(np.arctan2(cross, dot)))
        tags = np.asarray(self.edges)
        change = tags != np.roll(tags, 1)
        return np.flatnonzero(change | (turn > angle))

    def pieces(self, angle: float = CORNER_DEG) -> list[tuple[str, np.ndarray]]:
        """The boundary split at its corners: (tag, polyline (m, 2)) from corner to corner."""
        k = len(self.uv)
        cs = self.corners(angle).tolist()
        if not cs:
            return [(self.edges[0], np.vstack([self.uv, self.uv[:1]]))]
        out = []
        for n, s in enumerate(cs):
            e = cs[(n + 1) % len(cs)]
            span = (e - s) % k or k
            idx = [(s + j) % k for j in range(span + 1)]
            out.append((self.edges[s], self.uv[idx]))
        return out

    def top_above(self, xy: np.ndarray) -> np.ndarray:
        """Height v of the nearest ``top`` edge straight above each point (inf if none)."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        a, b = self.segments()
        best = np.full(len(xy), np.inf)
        for e in np.flatnonzero(np.asarray(self.edges) == "top"):
            (u0, v0), (u1, v1) = a[e], b[e]
            lo, hi = min(u0, u1), max(u0, u1)
            if hi - lo <= 0:
                continue
            m = (xy[:, 0] >= lo) & (xy[:, 0] <= hi)
            vt = v0 + (xy[m, 0] - u0) * (v1 - v0) / (u1 - u0)
            ok = vt >= xy[m, 1] - 1e-9 * self.scale
            idx = np.flatnonzero(m)[ok]
            best[idx] = np.minimum(best[idx], vt[ok])
        return best


# -- helpers -----------------------------------------------------------------------------
def _tag_order(edges: list[str]) -> list[str]:
    extra = sorted({e for e in edges if e not in SIDES})
    return [s for s in SIDES if s in edges] + extra


def signed_area(uv: np.ndarray) -> float:
    """Shoelace area in m2 (positive counter-clockwise)."""
    x, y = uv[:, 0], uv[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def check_simple(uv: np.ndarray, source: str, what: str) -> None:
    """Raise :class:`InputError` if the polygon crosses itself."""
    import shapely
    from shapely.validation import explain_validity

    p = shapely.Polygon(uv)
    if not p.is_valid:
        reason = explain_validity(p)
        raise InputError(f"the {what} is not a simple polygon ({reason})", source)


def auto_edges(uv: np.ndarray) -> list[str]:
    """Tags from the outward normal of each edge of a counter-clockwise polygon."""
    d = np.roll(uv, -1, axis=0) - uv
    nx, ny = d[:, 1], -d[:, 0]
    out = []
    for x, y in zip(nx.tolist(), ny.tolist(), strict=True):
        if abs(y) >= abs(x):
            out.append("top" if y > 0 else "bottom")
        else:
            out.append("right" if x > 0 else "left")
    return out


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n, k) distances of points ``p`` (n, 2) to segments ``a``-``b`` (k, 2)."""
    d = b - a
    dd = np.maximum((d * d).sum(1), 1e-300)
    t = ((p[:, None, :] - a[None]) * d[None]).sum(-1) / dd
    t = np.clip(t, 0.0, 1.0)
    q = a[None] + t[..., None] * d[None]
    return np.sqrt(((p[:, None, :] - q) ** 2).sum(-1))


def read_polygon_file(path: str) -> Domain:
    """A plain polygon text file: ``u v [edge]`` per line, ``#`` comments."""
    pts, tags = [], []
    for no, line, _ in data_lines(path, "polygon file"):
        parts = line.replace(",", " ").split()
        if len(parts) not in (2, 3):
            raise InputError(f"expected 'u v [edge]', got {len(parts)} fields", path, no)
        u, v = numbers(parts[:2], path, no, line)
        pts.append((u, v))
        tags.append(parts[2] if len(parts) == 3 else "")
    if not pts:
        raise InputError("no polygon vertices in the file", path)
    edges = tags if any(tags) else None
    if edges is not None and not all(tags):
        raise InputError("give an edge tag on every line or on none", path)
    return Domain.make(np.array(pts), edges, path)


def default_domain() -> Domain:
    """The built-in SNHM domain from :mod:`cellwall.tools.surface` (the reconstruction's
    unfolded polygon and edge tags)."""
    from cellwall.tools.surface import load_surface

    uv, edges = load_surface(None).domain()
    return Domain.make(uv, edges, "<SNHM default domain>")


def domain_of_model(model, source: str = "<input>") -> Domain | None:
    """The model's ``domain`` table as a :class:`Domain`, or None."""
    t = model.tables.get("domain")
    if t is None or len(t) == 0:
        return None
    return Domain.from_table(t, f"{source}: table 'domain'")
