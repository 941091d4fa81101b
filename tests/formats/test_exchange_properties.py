"""Round-trip properties of the analysis-program carriers (GSA text, SAF, IFC): a portal
frame of random geometry, section, spring, loads and factors comes back as an analysis
program needs it (tests/formats/exchange_models.assert_same_analysis)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cellwall.formats import gwa, saf

from . import exchange_models as em

length = st.floats(0.5, 60.0, allow_nan=False)
load = st.floats(-1e4, 1e4, allow_nan=False).filter(lambda v: abs(v) > 1e-6)


@st.composite
def portals(draw):
    """The hand-checked portal with every number drawn anew."""
    m = em.portal()
    span, height = draw(length), draw(length)
    m.nodes["x"] = np.array([0.0, span, span])
    m.nodes["z"] = np.array([0.0, 0.0, height])
    D, B = draw(st.floats(0.05, 1.5)), draw(st.floats(0.05, 1.5))
    t = draw(st.floats(0.001, 0.45)) * min(D, B)
    m.lines["section"] = np.array(["P1", "P1"])
    sec = m.tables["sections"]
    sec["name"], sec["D"], sec["B"], sec["t"] = np.array(["P1"]), [D], [B], [t]
    m.tables["supports"]["kz"] = np.array([0.0, draw(st.floats(1.0, 1e7))])
    m.tables["loads"]["fx"] = np.array([draw(load)])
    m.tables["loads"]["fz"] = np.array([draw(load)])
    m.tables["line_loads"]["wz"] = np.array([draw(load)])
    f = m.tables["combinations"]["factor"].copy()
    f[:2] = [draw(st.floats(0.1, 3.0)), draw(st.floats(0.1, 3.0))]
    m.tables["combinations"]["factor"] = f
    return m


@given(portals())
def test_gsa_text_round_trip(m):
    text, _ = em.quietly(gwa.dumps_gwa, m)
    em.assert_same_analysis(m, gwa.loads_gwa(text, "p.gwa"))


@given(portals())
def test_saf_round_trip(tmp_path_factory, m):
    p = tmp_path_factory.mktemp("saf") / "p.saf.xlsx"
    em.quietly(saf.write_saf, m, str(p))
    em.assert_same_analysis(m, saf.read_saf(str(p)))


@given(portals())
def test_ifc_round_trip(tmp_path_factory, m):
    pytest.importorskip("ifcopenshell")
    from cellwall.formats import ifc

    p = tmp_path_factory.mktemp("ifc") / "p.ifc"
    em.quietly(ifc.write_ifc, m, str(p))
    em.assert_same_analysis(m, ifc.read_ifc(str(p)))
