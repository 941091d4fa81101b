"""Simplified von Mises stress of RHS members (thesis 7.6.1, as GSA).

sigma_vm = sqrt(sigma_xx^2 + 3 tau_xy^2 + 3 tau_xz^2), evaluated at the
8 check points of the RHS outline (corners and mid-sides, see
:func:`cellwall.fe.sections.rhs_check_points`) at several stations along
each element. Normal stress: sigma = N/A + My z / Iy - Mz y / Iz.

Conventions for the shear stress:
* ``"thin_walled"`` (default): shear flow of the closed thin-walled section on
  the wall centreline (h = D - t, b = B - t), counter-clockwise positive
  seen from +x: from Vz, tau = Vz b h / (4 Iy) at the corners and
  Vz (b h / 4 + h^2 / 8) / Iy at mid-web, zero at mid-flange (sign of y);
  from Vy likewise with Iz and b, h swapped (sign of -z); plus Bredt torsion
  T / (2 Am t), Am = b h. The wall shear is the signed sum at the point.
* ``"gsa"``: tau_xy = Vy / Asy and tau_xz = Vz / Asz at every point,
  torsion ignored.
Stresses are returned in MPa (1 MPa = 1000 kN/m2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import Frame
from .static import CaseResult, internal_forces

__all__ = ["StressResult", "von_mises", "POINT_SIGNS"]

# sign of (y, z) of the 8 check points
POINT_SIGNS = np.array(
    [[1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], dtype=float
)


@dataclass
class StressResult:
    """values (m, s, 8) von Mises [MPa]; xi (s,) station positions (0 = node i,
    1 = node j); max (m,) [MPa]; station (m,) and point (m,) indices of the
    maximum (point numbering of ``POINT_SIGNS``). NaN for non-RHS sections."""

    values: np.ndarray
    xi: np.ndarray
    max: np.ndarray
    station: np.ndarray
    point: np.ndarray


def point_stresses(
    forces: np.ndarray, props: dict[str, np.ndarray], convention: str = "thin_walled"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(sigma, tau_xy, tau_xz) [kN/m2] of shape (m, s, 8) from internal forces (m, s, 6).

    In the thin-walled convention the whole wall shear is returned in tau_xy
    (tau_xz = 0), which gives the same von Mises value.
    """
    A, Iy, Iz = props["A"], props["Iy"], props["Iz"]
    D, B, t = props["D"], props["B"], props["t"]
    sy, sz = POINT_SIGNS[:, 0], POINT_SIGNS[:, 1]
    y = sy[None, :] * (B[:, None] / 2.0)  # (m, 8)
    z = sz[None, :] * (D[:, None] / 2.0)
    N, Vy, Vz, T, My, Mz = (forces[..., i][..., None] for i in range(6))
    sig = (
        N / A[:, None, None]
        + My * (z / Iy[:, None])[:, None, :]
        - Mz * (y / Iz[:, None])[:, None, :]
    )
    if convention == "gsa":
        txy = np.broadcast_to(Vy / props["Asy"][:, None, None], sig.shape)
        txz = np.broadcast_to(Vz / props["Asz"][:, None, None], sig.shape)
        return sig, np.array(txy), np.array(txz)
    if convention != "thin_walled":
        raise ValueError(f"unknown convention {convention!r}; use 'thin_walled' or 'gsa'")
    h = (D - t)[:, None]
    b = (B - t)[:, None]
    corner = (np.abs(sy) == 1) & (np.abs(sz) == 1)
    web = (np.abs(sy) == 1) & (sz == 0)
    flange = (sy == 0) & (np.abs(sz) == 1)
    cz = np.where(corner, b * h / 4.0, 0.0) + np.where(web, b * h / 4.0 + h * h / 8.0, 0.0)
    cy = np.where(corner, b * h / 4.0, 0.0) + np.where(flange, b * h / 4.0 + b * b / 8.0, 0.0)
    kz = (sy * cz / Iy[:, None])[:, None, :]
    ky = (-sz * cy / Iz[:, None])[:, None, :]
    Am = (b * h)[:, 0]
    tau = Vz * kz + Vy * ky + T / (2.0 * Am * t)[:, None, None]
    return sig, tau, np.zeros_like(tau)


def von_mises(
    frame: Frame,
    result: CaseResult,
    stations: int | np.ndarray = 5,
    convention: str = "thin_walled",
) -> StressResult:
    """Simplified von Mises stress [MPa] of every element at ``stations``."""
    xi = np.linspace(0.0, 1.0, stations) if np.isscalar(stations) else np.asarray(stations)
    props = frame.section_properties()
    forces = internal_forces(result, xi)
    sig, txy, txz = point_stresses(forces, props, convention)
    vm = np.sqrt(sig**2 + 3.0 * txy**2 + 3.0 * txz**2) / 1000.0
    m = vm.shape[0]
    flat = vm.reshape(m, -1)
    ok = np.all(np.isfinite(flat), axis=1)
    idx = np.zeros(m, dtype=np.int64)
    if ok.any():
        idx[ok] = np.argmax(flat[ok], axis=1)
    mx = np.where(ok, flat[np.arange(m), idx], np.nan)
    return StressResult(
        values=vm, xi=xi, max=mx, station=idx // vm.shape[2], point=idx % vm.shape[2]
    )
