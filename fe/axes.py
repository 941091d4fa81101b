"""Element local axes by the GSA beam rules (thesis section 7.5).

* local x runs from node i to node j;
* a non-vertical element has local z in the vertical plane through the
  element, pointing to +Z; y = z cross x;
* a vertical element (within ``vertical_tol_deg`` of the Z axis) has local y
  parallel to +Y; z = x cross y;
* an orientation vector (finite row) defines the local xy plane, the vector
  having a positive local y component; it overrides both rules above;
* an orientation angle [deg] rotates y and z about local x (right-hand rule).
"""

from __future__ import annotations

import numpy as np

__all__ = ["local_axes", "element_lengths", "GeometryError"]


class GeometryError(ValueError):
    """Invalid element geometry (zero length, orientation parallel to the element)."""


def element_lengths(nodes: np.ndarray, elements: np.ndarray) -> np.ndarray:
    """Element lengths (m,) [m]."""
    d = nodes[elements[:, 1]] - nodes[elements[:, 0]]
    return np.sqrt(np.einsum("ij,ij->i", d, d))


def _unit_rows(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def local_axes(
    nodes: np.ndarray,
    elements: np.ndarray,
    orientation: np.ndarray | None = None,
    angle_deg: np.ndarray | None = None,
    vertical_tol_deg: float = 0.01,
) -> np.ndarray:
    """Rotation matrices (m, 3, 3); row 0/1/2 = local x/y/z as global unit vectors.

    nodes (n, 3) [m]; elements (m, 2) node indices; orientation (m, 3) or None
    (rows with NaN use the default rules); angle_deg (m,) or None [deg].
    Raises GeometryError naming the element for zero length or an orientation
    vector parallel to the element.
    """
    nodes = np.asarray(nodes, dtype=float)
    elements = np.asarray(elements)
    d = nodes[elements[:, 1]] - nodes[elements[:, 0]]
    L = np.linalg.norm(d, axis=1)
    bad = np.flatnonzero(~(L > 0))
    if bad.size:
        raise GeometryError(f"zero-length element(s) at index {bad[:20].tolist()}")
    x = d / L[:, None]
    m = len(x)
    ez = np.array([0.0, 0.0, 1.0])
    ey = np.array([0.0, 1.0, 0.0])

    vertical = np.abs(x[:, 2]) >= np.cos(np.radians(vertical_tol_deg))
    y = np.empty_like(x)
    z = np.empty_like(x)
    nv = ~vertical
    # non-vertical: z = component of +Z normal to x
    zc = ez[None, :] - x[nv, 2:3] * x[nv]
    z[nv] = _unit_rows(zc)
    y[nv] = np.cross(z[nv], x[nv])
    # vertical: y = component of +Y normal to x
    yc = ey[None, :] - x[vertical, 1:2] * x[vertical]
    y[vertical] = _unit_rows(yc)
    z[vertical] = np.cross(x[vertical], y[vertical])

    if orientation is not None:
        v = np.asarray(orientation, dtype=float).reshape(m, 3)
        has = np.all(np.isfinite(v), axis=1)
        if has.any():
            vv = v[has]
            xv = x[has]
            yc = vv - np.einsum("ij,ij->i", vv, xv)[:, None] * xv
            ny = np.linalg.norm(yc, axis=1)
            nvv = np.linalg.norm(vv, axis=1)
            par = ~(ny > 1e-9 * nvv)
            if par.any():
                idx = np.flatnonzero(has)[par]
                raise GeometryError(
                    "orientation vector parallel to (or zero along) element(s) at index "
                    f"{idx[:20].tolist()}"
                )
            y[has] = yc / ny[:, None]
            z[has] = np.cross(xv, y[has])

    if angle_deg is not None:
        a = np.radians(np.broadcast_to(np.asarray(angle_deg, dtype=float), (m,)))
        a = np.where(np.isfinite(a), a, 0.0)
        c, s = np.cos(a)[:, None], np.sin(a)[:, None]
        y, z = c * y + s * z, -s * y + c * z

    return np.stack([x, y, z], axis=1)
