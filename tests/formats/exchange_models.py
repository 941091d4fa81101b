"""Models and checks shared by the analysis-program carrier tests (GSA text, SAF, IFC)."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np

from cellwall.formats.model import Model, Table

DATA = Path(__file__).resolve().parent / "data"
SNHM = DATA / "snhm_loaded.txt"  # pipelines/snhm.sh 4_loaded.txt (L = 11 m, RSc 0.2, seed 1)


def one_row(**values) -> Table:
    """A table of one row with these column values."""
    return Table({k: np.array([v]) for k, v in values.items()})


def snhm() -> Model:
    from cellwall.formats.native import loads

    return loads(SNHM.read_text(), str(SNHM))


def portal() -> Model:
    """Two members whose GSA axes and loads can be written down by hand.

    Line 1 runs along +X with its local y wanted along +Z (GSA's default y is +Y: the
    angle is +90 deg about x); line 2 is vertical (default y = +Y) with y wanted along +X
    (-90 deg about z). Node 1 is fixed, node 2 held in x, y with a vertical spring of
    5000 kN/m. Line 2's j end releases ry and rz.
    """
    m = Model.from_arrays(
        [1, 2, 3],
        [(0, 0, 0), (4, 0, 0), (4, 0, 3)],
        lines=[(1, 2), (2, 3)],
        tags=["bottom", "bottom,right", "top"],
        section=["RHS600x400x20", "RHS600x400x20"],
    )
    m.lines["vx"] = np.array([0.0, 1.0])
    m.lines["vy"] = np.array([0.0, 0.0])
    m.lines["vz"] = np.array([1.0, 0.0])
    m.tables["sections"] = Table(
        {
            "name": np.array(["RHS600x400x20"]),
            "shape": np.array(["RHS"]),
            "D": np.array([0.6]),
            "B": np.array([0.4]),
            "t": np.array([0.02]),
            "material": np.array(["S355"]),
        }
    )
    m.tables["materials"] = Table(
        {
            "name": np.array(["S355"]),
            "E": np.array([210e6]),
            "G": np.array([81e6]),
            "density": np.array([7850.0]),
            "fy": np.array([355.0]),
        }
    )
    m.tables["supports"] = Table(
        {
            "node": np.array([1, 2]),
            "dofs": np.array(["111111", "110000"]),
            "kx": np.array([0.0, 0.0]),
            "ky": np.array([0.0, 0.0]),
            "kz": np.array([0.0, 5000.0]),
            "krx": np.array([0.0, 0.0]),
            "kry": np.array([0.0, 0.0]),
            "krz": np.array([0.0, 0.0]),
        }
    )
    m.tables["releases"] = Table(
        {"line": np.array([2]), "end": np.array(["j"]), "dofs": np.array(["000011"])}
    )
    m.tables["cases"] = Table(
        {
            "name": np.array(["L1", "L2"]),
            "kind": np.array(["dead", "live"]),
            "title": np.array(["self-weight", "roof live load"]),
        }
    )
    m.tables["loads"] = one_row(
        case="L2", node=3, fx=10.0, fy=0.0, fz=-20.0, mx=0.0, my=0.0, mz=0.0
    )
    m.tables["line_loads"] = one_row(case="L2", line=1, wx=0.0, wy=0.0, wz=-2.5, axes="global")
    m.tables["gravity"] = Table({"case": np.array(["L1"]), "gx": [0.0], "gy": [0.0], "gz": [-1.0]})
    m.tables["combinations"] = Table(
        {
            "name": np.array(["ULS", "ULS", "SLS", "SLS"]),
            "case": np.array(["L1", "L2", "L1", "L2"]),
            "factor": np.array([1.35, 1.5, 1.0, 1.0]),
        }
    )
    return m


def quietly(fn, *a, **k):
    """Call ``fn`` and return (result, the warning messages it gave)."""
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        out = fn(*a, **k)
    return out, [str(x.message) for x in w]


def assert_deflects_alike(model: Model, back: Model, cases=None) -> None:
    """``back`` (read from a carrier) deflects as ``model`` in every case and combination,
    to 1e-9 of the largest displacement of each."""
    a, b = solved(model), solved(back)
    assert set(a) == set(b)
    if cases is not None:
        assert set(a) == set(cases)
    for name in a:
        np.testing.assert_allclose(b[name], a[name], rtol=0, atol=1e-9 * np.abs(a[name]).max())


def local_y(model: Model) -> np.ndarray:
    """The local y of every line as cw-solve turns it (thesis 7.5)."""
    from cellwall.formats._exchange import line_axes

    return line_axes(model)[:, 1]


def _rows(model: Model, table: str, key: list[str], cols: list[str]) -> dict:
    t = model.tables.get(table)
    if t is None:
        return {}
    keys = list(zip(*(t[c].tolist() for c in key), strict=True))
    vals = np.column_stack([np.asarray(t[c], float) for c in cols]) if cols else None
    out: dict = {}
    for k, kk in enumerate(keys):
        v = vals[k] if vals is not None else np.zeros(0)
        out[kk] = out.get(kk, 0) + v
    return out


def assert_same_analysis(a: Model, b: Model, supports_from_tags: bool = False) -> None:
    """``b`` (read back) holds what an analysis program needs of ``a``.

    Nodes (ids, coordinates), lines (ends, section dimensions, local axes), supports and
    springs, materials, load cases, nodal and line loads, gravity and combinations.
    """
    from cellwall.formats._exchange import fixities, supports
    from cellwall.formats.sections import resolve

    assert a.nodes["id"].tolist() == b.nodes["id"].tolist()
    np.testing.assert_allclose(b.xyz, a.xyz, rtol=0, atol=1e-12)
    for c in ("id", "i", "j"):
        assert a.lines[c].tolist() == b.lines[c].tolist()
    sa, ia = resolve(a)
    sb, ib = resolve(b)
    dims_a = np.array([[s.D, s.B, s.t] for s in sa])[ia]
    dims_b = np.array([[s.D, s.B, s.t] for s in sb])[ib]
    np.testing.assert_allclose(dims_b, dims_a, rtol=1e-12)
    np.testing.assert_allclose(local_y(b), local_y(a), atol=1e-9)
    fa, ka = quietly(lambda: fixities(a, supports(a, "test")))[0]
    fb, kb = fixities(b, supports(b, "test"))
    assert np.array_equal(fa, fb)
    np.testing.assert_allclose(kb, ka, rtol=1e-12)
    ca, cb = a.tables["cases"], b.tables["cases"]
    assert ca["name"].tolist() == cb["name"].tolist()
    assert ca["kind"].tolist() == cb["kind"].tolist()
    loads = ["fx", "fy", "fz", "mx", "my", "mz"]
    la, lb = _rows(a, "loads", ["case", "node"], loads), _rows(b, "loads", ["case", "node"], loads)
    assert la.keys() == lb.keys()
    for k in la:
        np.testing.assert_allclose(lb[k], la[k], rtol=1e-12, atol=1e-12)
    w = ["wx", "wy", "wz"]
    la = _rows(a, "line_loads", ["case", "line", "axes"], w)
    lb = _rows(b, "line_loads", ["case", "line", "axes"], w)
    assert la.keys() == lb.keys()
    for k in la:
        np.testing.assert_allclose(lb[k], la[k], rtol=1e-12)
    g = ["gx", "gy", "gz"]
    assert {k: v.tolist() for k, v in _rows(a, "gravity", ["case"], g).items()} == {
        k: v.tolist() for k, v in _rows(b, "gravity", ["case"], g).items()
    }
    f = ["factor"]
    ra = _rows(a, "combinations", ["name", "case"], f)
    rb = _rows(b, "combinations", ["name", "case"], f)
    assert ra.keys() == rb.keys()
    for k in ra:
        np.testing.assert_allclose(rb[k], ra[k], rtol=1e-12)


def cw_convert(*args: str) -> subprocess.CompletedProcess:
    exe = Path(sys.executable).with_name("cw-convert")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "cellwall.tools.convert"]
    return subprocess.run([*cmd, *args], capture_output=True, text=True, timeout=120)


def assert_one_line_error(r: subprocess.CompletedProcess, *parts: str) -> str:
    lines = r.stderr.strip().split("\n")
    assert r.returncode == 2, r.stderr
    errors = [x for x in lines if ": error: " in x]
    assert len(errors) == 1 and "Traceback" not in r.stderr, r.stderr
    assert errors[0].startswith("cw-convert: error: "), r.stderr
    for p in parts:
        assert p in errors[0], errors[0]
    return errors[0]


def solved(model: Model) -> dict[str, np.ndarray]:
    """Displacements (n, 6) of every case and combination as cw-solve computes them.

    A model without a supports table gets the thesis's tag rules, as cw-solve does.
    """
    from cellwall.formats.sections import DEFAULT
    from cellwall.tools.design import analysis as A

    m = model.copy()
    if "supports" not in m.tables:
        m.tables["supports"] = A.supports_from_tags(m, A.DEFAULT_SUPPORTS)
    mat = None
    if "materials" in m.tables:
        from cellwall.fe import Material

        t = m.tables["materials"]
        mat = Material(E=float(t["E"][0]), G=float(t["G"][0]), density=float(t["density"][0]))
    an = A.solve(A.build_frame(m, DEFAULT, material=mat), buckling=[])
    return {name: an.results[name].displacements for name in an.results.names()}


def assert_wall_round_trip(tmp_path, name: str, write, read) -> None:
    """The SNHM wall written by ``write`` to ``name`` and read back deflects alike."""
    m = snhm()
    p = tmp_path / name
    quietly(write, m, str(p))
    assert_deflects_alike(m, read(str(p)))
