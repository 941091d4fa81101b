"""The sizing loop's re-analyses keep the DOF numbering and symbolic factorisation."""

from __future__ import annotations

import numpy as np

from cellwall.formats.sections import SectionSpec
from cellwall.tools.design import loads as L
from cellwall.tools.design import members as M
from cellwall.tools.design.analysis import prepare_supports

from .walls import flat_wall

LAW = (np.array([0.0, 10.0]), np.array([20.0, 20.0]))
START = SectionSpec(name="RHS600x20", D=0.6, B=0.6, t=0.02)


def test_reanalysis_reuses_the_factorisation_structure():
    m = flat_wall(10, 4, 5, 2)
    L.generate(m, LAW, L.LoadSettings(), "law")
    prepare_supports(m, None)
    s = M.SizingSettings(n_modes=1)
    an0 = M.analyse(m, [START], np.zeros(len(m.lines), np.int64), s)
    t = np.array([an0.specs[k].t for k in an0.section_index]) * 1.5
    specs, index = M.specs_for(an0, t)
    again = M.analyse(m, specs, index, s, previous=an0)
    fresh = M.analyse(m, specs, index, s)
    assert again.static.dm is an0.static.dm
    assert again.static.fac.symbolic is an0.static.fac.symbolic
    assert fresh.static.fac.symbolic is not an0.static.fac.symbolic
    # thicker walls: the same displacements as a fresh analysis, smaller than before
    u0, u1, uf = (a.results["ULS"].displacements for a in (an0, again, fresh))
    assert np.abs(u1 - uf).max() <= 1e-9 * np.abs(uf).max()
    assert np.abs(u1).max() < np.abs(u0).max()
