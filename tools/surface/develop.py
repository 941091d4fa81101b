"""Exact unrolling of the ruled surface: the strips between consecutive rulings are laid
flat one after the other (each strip as the two triangles either side of its diagonal,
edge lengths kept), the first ruling standing on the u = 0 axis from (0, z) upwards.

A domain point maps into its strip by inverting the bilinear map of the flat strip to
(sigma, s); the surface point is the ruled surface at t = t_i + sigma (t_i+1 - t_i) and s.
The inverse goes back through the same bilinear map, so the pair is exact to round-off;
lengths on the surface equal lengths in the plane up to the surface's departure from
developability and the strip width."""

from __future__ import annotations

import numpy as np

from .ruled import OutsideSurface


def _place(p: np.ndarray, q: np.ndarray, a: float, b: float) -> np.ndarray:
    """The point at distance a from p and b from q, right of the direction p -> q."""
    d = np.linalg.norm(q - p)
    e1 = (q - p) / d
    x = (a * a - b * b + d * d) / (2 * d)
    y = np.sqrt(max(a * a - x * x, 0.0))
    return p + x * e1 + y * np.array([e1[1], -e1[0]])


class Development:
    """The flat development of a surface's ruled strips."""

    def __init__(self, surface, n_strips: int | None = None):
        self.surface = surface
        r = surface.ruled
        self.t = r.tk if n_strips is None else np.linspace(0, 1, n_strips + 1)
        b, c = surface.bottom(self.t), surface.top(self.t)
        n = len(self.t)
        fb = np.zeros((n, 2))
        fc = np.zeros((n, 2))
        fb[0] = (0.0, b[0, 2])
        fc[0] = (0.0, b[0, 2] + np.linalg.norm(c[0] - b[0]))
        for i in range(n - 1):
            fb[i + 1] = _place(
                fb[i], fc[i], np.linalg.norm(b[i + 1] - b[i]), np.linalg.norm(b[i + 1] - c[i])
            )
            fc[i + 1] = _place(
                fb[i + 1],
                fc[i],
                np.linalg.norm(c[i + 1] - b[i + 1]),
                np.linalg.norm(c[i + 1] - c[i]),
            )
        self.fb, self.fc = fb, fc

    def domain(self, n_edge: int = 257) -> tuple[np.ndarray, list[str]]:
        """Counter-clockwise outline of the development (``n_edge`` points along the
        bottom and the top) and its edge tags."""
        k = np.unique(np.linspace(0, len(self.t) - 1, n_edge).round().astype(int))
        fb, fc = self.fb[k], self.fc[k]
        parts = [
            (fb[:-1], "bottom"),
            (fb[-1:], "right"),
            (fc[::-1][:-1], "top"),
            (fc[:1], "left"),
        ]
        uv = np.vstack([p for p, _ in parts])
        return uv, [e for p, e in parts for _ in range(len(p))]

    def _strip(self, uv: np.ndarray) -> np.ndarray:
        """Index i of the strip between rulings i and i + 1 holding each point."""
        fb, fc = self.fb, self.fc

        def right_of(i):
            d = fc[i] - fb[i]
            w = uv - fb[i]
            return d[:, 0] * w[:, 1] - d[:, 1] * w[:, 0] <= 0.0

        lo = np.zeros(len(uv), dtype=np.int64)
        hi = np.full(len(uv), len(fb) - 1, dtype=np.int64)
        while True:
            active = hi - lo > 1
            if not active.any():
                break
            mid = (lo + hi) // 2
            r = right_of(mid)
            lo = np.where(active & r, mid, lo)
            hi = np.where(active & ~r, mid, hi)
        return lo

    def _bilinear(self, i, sigma, s):
        fb, fc = self.fb, self.fc
        s_, g_ = s[:, None], sigma[:, None]
        return (
            (1 - g_) * (1 - s_) * fb[i]
            + g_ * (1 - s_) * fb[i + 1]
            + g_ * s_ * fc[i + 1]
            + (1 - g_) * s_ * fc[i]
        )

    def locate(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ruled-surface parameters (t, s) of development points."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        i = self._strip(uv)
        fb, fc = self.fb, self.fc
        sigma = np.full(len(uv), 0.5)
        s = np.full(len(uv), 0.5)
        a, b, c, d = fb[i], fb[i + 1], fc[i + 1], fc[i]
        for _ in range(30):
            r = self._bilinear(i, sigma, s) - uv
            dg = (1 - s)[:, None] * (b - a) + s[:, None] * (c - d)
            ds = (1 - sigma)[:, None] * (d - a) + sigma[:, None] * (c - b)
            det = dg[:, 0] * ds[:, 1] - dg[:, 1] * ds[:, 0]
            step_g = (r[:, 0] * ds[:, 1] - r[:, 1] * ds[:, 0]) / det
            step_s = (dg[:, 0] * r[:, 1] - dg[:, 1] * r[:, 0]) / det
            sigma, s = sigma - step_g, s - step_s
            if max(np.abs(step_g).max(initial=0), np.abs(step_s).max(initial=0)) < 1e-15:
                break
        t = self.t[i] + sigma * (self.t[i + 1] - self.t[i])
        bad = (t < -0.02) | (t > 1.02) | (s < -0.05) | (s > 1.05) | ~np.isfinite(t)
        if bad.any():
            raise OutsideSurface("outside the development", np.flatnonzero(bad))
        return t, s

    def to_3d(self, uv: np.ndarray) -> np.ndarray:
        t, s = self.locate(uv)
        b, c = self.surface.bottom(t), self.surface.top(t)
        return b + s[:, None] * (c - b)

    def to_2d(self, xyz: np.ndarray) -> np.ndarray:
        xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
        t = self.surface.ruled.project_t(xyz)
        b, c = self.surface.bottom(t), self.surface.top(t)
        s = (xyz[:, 2] - b[:, 2]) / (c[:, 2] - b[:, 2])
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2)
        sigma = (t - self.t[i]) / (self.t[i + 1] - self.t[i])
        return self._bilinear(i, sigma, s)
