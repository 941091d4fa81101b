"""Criteria as classes: the thesis's three by their closed forms, and a new criterion
registered from a test and sized against by cw-members."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cellwall.formats.native import dumps, loads
from cellwall.formats.sections import rhs
from cellwall.tools import members as members_cmd
from cellwall.tools.design import analysis as A
from cellwall.tools.design import criteria as C

from .cli_runner import invoke
from .test_members import wall


@dataclass
class AxialStress(C.Criterion):
    """|N| / A <= limit (MPa): a line criterion written as a user would add one."""

    key: ClassVar[str] = "axial"
    label: ClassVar[str] = "axial stress [MPa]"
    line: ClassVar[bool] = True
    default_limit: ClassVar[float] = 20.0  # MPa: between the 8 and 24 mm candidates here

    def _N(self, an) -> np.ndarray:
        from cellwall.fe import internal_forces

        return np.abs(internal_forces(an.results[self.case], np.array([0.0, 1.0]))[:, :, 0]).max(1)

    def value(self, an) -> float:
        area = an.frame.section_properties()["A"]
        return float((self._N(an) / area).max() / 1000.0)

    def line_utilisation(self, an, thickness, settings) -> np.ndarray:
        D = np.array([an.specs[k].D for k in an.section_index])
        B = np.array([an.specs[k].B for k in an.section_index])
        area = 2 * thickness * (D + B) - 4 * thickness**2
        return self._N(an) / area / 1000.0 / self.limit


def _solved():
    m = wall()
    an = A.build_frame(m, rhs(0.6, 0.02))
    return A.solve(an, ["ULS"], n_modes=1)


def test_deformation_and_buckling_read_their_closed_forms():
    an = _solved()
    u = an.results["SLS"].displacements[:, :3]
    span = float(np.ptp(an.frame.nodes[:, 2]))
    d = C.Deformation("SLS", 200.0)
    assert d.bound(an) == span / 200.0
    assert d.utilisation(an) == np.linalg.norm(u, axis=1).max() / (span / 200.0)
    b = C.Buckling("ULS", 6.0)
    assert b.utilisation(an) == 6.0 / an.buckling["ULS"].factors[0]
    t = C.check(an, C.thesis_criteria())
    assert list(t["criterion"][:3]) == [
        "von Mises stress [MPa]",
        f"deformation [m] (span {span:.2f} m / 200)",
        "buckling factor",
    ]


def test_a_registered_criterion_is_sized_against_by_cw_members(tmp_path):
    C.register(AxialStress)
    try:
        src = tmp_path / "w.txt"
        src.write_text(dumps(wall()))
        runs = {}
        for keys in ("stress,buckling", "axial,buckling"):
            out = tmp_path / f"{keys.split(',')[0]}.txt"
            r = invoke(members_cmd.app, src, "-o", out, "--criteria", keys, "-q")
            assert r.returncode == 0, r.stderr
            runs[keys] = loads(out.read_text())
        axial = runs["axial,buckling"]
        an = A.build_frame(axial, rhs(0.6, 0.02))
        A.solve(an, ["ULS"], n_modes=1)
        crit = AxialStress("ULS", AxialStress.default_limit)
        assert crit.value(an) <= AxialStress.default_limit * (1 + 1e-9)
        assert "axial stress [MPa]" in axial.tables["criteria"]["criterion"].tolist()
        # a different criterion gives a different design
        t_ax = axial.lines["section"].tolist()
        t_vm = runs["stress,buckling"].lines["section"].tolist()
        assert t_ax != t_vm
    finally:
        C.REGISTRY.pop("axial", None)
