"""Cross-section and material properties.

Units: lengths in m, areas in m2, second moments in m4, moduli in m3,
stiffness moduli in kN/m2, density in kg/m3, acceleration in m/s2.

Local section axes follow the element axes (see :mod:`cellwall.fe.axes`):
the section depth ``D`` is measured along local z, the width ``B`` along
local y, so ``Iy`` (bending about local y) is the major axis for ``D > B``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Material", "Section", "rhs", "generic_section", "STEEL"]


@dataclass(frozen=True)
class Material:
    """Isotropic linear-elastic material.

    E: Young's modulus [kN/m2] (default steel 210 GPa = 210e6 kN/m2).
    G: shear modulus [kN/m2]; ``None`` gives ``E / 2.6`` (nu = 0.3).
    density: mass density [kg/m3].
    g: gravitational acceleration [m/s2] used for self-weight.
    fy: yield strength [MPa] or None; name: for messages.
    """

    E: float = 210e6
    G: float | None = None
    density: float = 7850.0
    g: float = 9.81
    fy: float | None = None
    name: str = field(default="", compare=False)

    @property
    def shear_modulus(self) -> float:
        """G [kN/m2]."""
        return self.E / 2.6 if self.G is None else float(self.G)

    @property
    def unit_weight(self) -> float:
        """Weight per volume [kN/m3] = density * g / 1000."""
        return self.density * self.g / 1000.0


STEEL = Material()


@dataclass(frozen=True)
class Section:
    """Beam cross-section.

    A [m2]; Iy, Iz [m4] about local y and z; J [m4] torsion constant;
    Asy, Asz [m2] shear areas for shear along local y and z.
    For RHS sections ``D``, ``B``, ``t`` [m] are set (else NaN) and the
    stress check points and moduli are available. Iw [m6] warping constant
    (0 = no warping stiffness; see :mod:`cellwall.fe.warping`). material:
    the section's Material, None = the frame's.
    """

    A: float
    Iy: float
    Iz: float
    J: float
    Asy: float
    Asz: float
    D: float = float("nan")
    B: float = float("nan")
    t: float = float("nan")
    name: str = field(default="", compare=False)
    Iw: float = 0.0
    material: Material | None = None

    @property
    def is_rhs(self) -> bool:
        return bool(np.isfinite(self.D))

    @property
    def Wy(self) -> float:
        """Elastic modulus about local y [m3] = Iy / (D/2)."""
        return self.Iy / (self.D / 2.0)

    @property
    def Wz(self) -> float:
        """Elastic modulus about local z [m3] = Iz / (B/2)."""
        return self.Iz / (self.B / 2.0)

    @property
    def Am(self) -> float:
        """Area enclosed by the wall centreline [m2] = (D - t)(B - t)."""
        return (self.D - self.t) * (self.B - self.t)

    @property
    def check_points(self) -> np.ndarray:
        """Stress check points (8, 2) as local (y, z) [m] on the outer outline.

        Order: corner (+y,+z), mid top (0,+z), corner (-y,+z), mid side (-y,0),
        corner (-y,-z), mid bottom (0,-z), corner (+y,-z), mid side (+y,0).
        """
        return rhs_check_points(self.B, self.D)


def rhs_check_points(B: float, D: float) -> np.ndarray:
    """The 8 check points (corners and mid-sides) of a B x D outline, (8, 2) (y, z) [m]."""
    b, d = B / 2.0, D / 2.0
    return np.array([[b, d], [0.0, d], [-b, d], [-b, 0.0], [-b, -d], [0.0, -d], [b, -d], [b, 0.0]])


def rhs(D: float, t: float, B: float | None = None, name: str = "") -> Section:
    """Rectangular hollow section with sharp corners.

    D: depth along local z [m]; t: wall thickness [m]; B: width along local y
    [m], default ``D`` (square).

    Formulas:
      A  = B D - (B - 2t)(D - 2t)
      Iy = (B D^3 - (B - 2t)(D - 2t)^3) / 12,  Iz likewise with B, D swapped
      J  = 4 Am^2 t / p  (thin-walled Bredt), Am = (D - t)(B - t),
           p = 2 ((D - t) + (B - t)) the centreline perimeter
      Asz = A D / (B + D), Asy = A B / (B + D)  (EN 1993-1-1 6.2.6(3)(f),
           for a square section this is 2 t (D - t))
      Iw = 0: a closed section resists twist by St Venant shear flow; its
           warping constant is zero for a square tube and, for a deep
           narrow one, changes the lateral-torsional buckling moment by the
           factor sqrt(1 + pi^2 E Iw / (G J L^2)), under 0.2 % for
           RHS 800x150x8 at L = 8 m, so it is left out.
    """
    B = D if B is None else B
    if not (D > 0 and B > 0 and 0 < t < min(D, B) / 2):
        raise ValueError(f"invalid RHS dimensions D={D}, B={B}, t={t}")
    Di, Bi = D - 2 * t, B - 2 * t
    A = B * D - Bi * Di
    Iy = (B * D**3 - Bi * Di**3) / 12.0
    Iz = (D * B**3 - Di * Bi**3) / 12.0
    Am = (D - t) * (B - t)
    p = 2.0 * ((D - t) + (B - t))
    J = 4.0 * Am**2 * t / p
    Asz = A * D / (B + D)
    Asy = A * B / (B + D)
    return Section(A=A, Iy=Iy, Iz=Iz, J=J, Asy=Asy, Asz=Asz, D=D, B=B, t=t, name=name)


def generic_section(
    A: float,
    Iy: float,
    Iz: float,
    J: float,
    Asy: float | None = None,
    Asz: float | None = None,
    name: str = "",
    Iw: float = 0.0,
) -> Section:
    """Section from given properties [m2, m4, Iw m6]. Shear areas default to ``A``.

    Iw: warping constant, e.g. I_z h^2 / 4 for a doubly symmetric I section
    of flange-centroid distance h; 0 leaves warping out.
    """
    if not (np.isfinite(Iw) and Iw >= 0):
        raise ValueError(f"warping constant Iw must be >= 0, got {Iw}")
    return Section(
        A=A,
        Iy=Iy,
        Iz=Iz,
        J=J,
        Asy=A if Asy is None else Asy,
        Asz=A if Asz is None else Asz,
        name=name,
        Iw=float(Iw),
    )


def section_arrays(
    sections: list[Section], index: np.ndarray, material: Material = STEEL
) -> dict[str, np.ndarray]:
    """Per-element property arrays (m,) from a section table and an index (m,).

    Besides the section properties: E, G [kN/m2], density [kg/m3] and
    unit_weight [kN/m3] of each section's material (``material`` where a
    section has none).
    """
    keys = ("A", "Iy", "Iz", "J", "Asy", "Asz", "D", "B", "t", "Iw")
    table = {k: np.array([getattr(s, k) for s in sections], dtype=float) for k in keys}
    mats = [s.material or material for s in sections]
    table["E"] = np.array([m.E for m in mats], float)
    table["G"] = np.array([m.shear_modulus for m in mats], float)
    table["density"] = np.array([m.density for m in mats], float)
    table["unit_weight"] = np.array([m.unit_weight for m in mats], float)
    return {k: v[index] for k, v in table.items()}
