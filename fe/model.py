"""Plain containers for a 3D frame model, its load cases and combinations.

Units: coordinates m, forces kN, moments kNm, springs kN/m or kNm/rad,
member loads kN/m. Node and element indices are 0-based. Nodal DOF order is
(ux, uy, uz, rx, ry, rz) in global axes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .sections import STEEL, Material, Section, section_arrays

__all__ = ["LoadCase", "Frame"]


@dataclass
class LoadCase:
    """One load case.

    nodal: (n, 6) nodal forces/moments in global axes [kN, kNm] or None.
    member_uniform: (m, 3) uniform member loads [kN/m of element length] or None.
    member_local: if True ``member_uniform`` is in element local axes, else global.
    gravity: (3,) acceleration in multiples of g, e.g. (0, 0, -1) for self-weight;
        the load per length is ``gravity * A * density * g / 1000`` [kN/m].
    """

    nodal: np.ndarray | None = None
    member_uniform: np.ndarray | None = None
    member_local: bool = False
    gravity: Sequence[float] | None = None


@dataclass
class Frame:
    """A 3D beam frame.

    nodes: (n, 3) [m]; elements: (m, 2) node indices (i, j).
    sections: one Section or a table (list) of them; element_section (m,)
        indexes the table (default all 0).
    material: the Material of every section that names none (Section.material).
    orientation: (m, 3) orientation vectors (NaN rows = none); angle_deg (m,)
        orientation angles [deg]; see :func:`cellwall.fe.axes.local_axes`.
    releases: (m, 12) bool, True = released end DOF in local axes.
    fixed: (n, 6) bool, True = restrained global DOF.
    springs: (n, 6) support springs [kN/m, kNm/rad] on global DOFs.
    load_cases: name -> LoadCase; combinations: name -> {case name: factor}.
    timoshenko: include shear deformation (Timoshenko beams).
    vertical_tol_deg: GSA vertical element tolerance [deg].
    node_ids: (n,) ids naming the nodes in messages (default the 0-based indices).
    """

    nodes: np.ndarray
    elements: np.ndarray
    sections: Section | Sequence[Section]
    element_section: np.ndarray | None = None
    material: Material = STEEL
    orientation: np.ndarray | None = None
    angle_deg: np.ndarray | None = None
    releases: np.ndarray | None = None
    fixed: np.ndarray | None = None
    springs: np.ndarray | None = None
    load_cases: dict[str, LoadCase] = field(default_factory=dict)
    combinations: dict[str, dict[str, float]] = field(default_factory=dict)
    timoshenko: bool = False
    vertical_tol_deg: float = 0.01
    node_ids: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.nodes = np.asarray(self.nodes, dtype=float).reshape(-1, 3)
        self.elements = np.asarray(self.elements, dtype=np.int64).reshape(-1, 2)
        n, m = self.n_nodes, self.n_elements
        if m and (self.elements.min() < 0 or self.elements.max() >= n):
            raise ValueError("element node index out of range")
        if isinstance(self.sections, Section):
            self.sections = [self.sections]
        else:
            self.sections = list(self.sections)
        if self.element_section is None:
            self.element_section = np.zeros(m, dtype=np.int64)
        self.element_section = np.asarray(self.element_section, dtype=np.int64).reshape(m)
        if self.fixed is None:
            self.fixed = np.zeros((n, 6), dtype=bool)
        self.fixed = np.asarray(self.fixed, dtype=bool).reshape(n, 6)
        if self.springs is not None:
            self.springs = np.asarray(self.springs, dtype=float).reshape(n, 6)
        if self.releases is not None:
            self.releases = np.asarray(self.releases, dtype=bool).reshape(m, 12)
        if self.orientation is not None:
            self.orientation = np.asarray(self.orientation, dtype=float).reshape(m, 3)
        if self.angle_deg is not None:
            self.angle_deg = np.asarray(self.angle_deg, dtype=float).reshape(m)
        if self.node_ids is not None:
            self.node_ids = np.asarray(self.node_ids, dtype=np.int64).reshape(n)

    @property
    def ids(self) -> np.ndarray:
        """Node ids for messages: ``node_ids`` or the 0-based indices."""
        return np.arange(self.n_nodes) if self.node_ids is None else self.node_ids

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_elements(self) -> int:
        return len(self.elements)

    def section_properties(self) -> dict[str, np.ndarray]:
        """Per-element arrays (m,): A, Iy, Iz, J, Asy, Asz, D, B, t (NaN if not RHS),
        Iw, and the material's E, G, density, unit_weight."""
        return section_arrays(list(self.sections), self.element_section, self.material)

    def case_names(self) -> list[str]:
        return list(self.load_cases)
