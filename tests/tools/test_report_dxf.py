"""The stress and member-group drawings (cw-solve --dxf, cw-members --dxf) read by ezdxf:
every line once, at its model coordinates, on the layer of its stress band or wall
thickness, with the colour ramp of its stress (blue at 0, green at half the allowable,
red at the allowable and above), audited clean."""

from __future__ import annotations

import subprocess

import ezdxf
import numpy as np
import pytest

from cellwall.formats.native import loads

from .walls import solved_flat_wall


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    return solved_flat_wall(tmp_path_factory.mktemp("drawings"))


def lines_of(path):
    doc = ezdxf.readfile(path)
    assert not doc.audit().has_errors
    return doc, list(doc.modelspace().query("LINE"))


def ends_of(model):
    ends = model.line_nodes()
    return model.xyz[ends[:, 0]], model.xyz[ends[:, 1]]


def test_stress_drawing_layers_and_colours(solved, tmp_path):
    out = tmp_path / "s.dxf"
    allowable = 2.0 * 8  # bands of 2 MPa: the flat wall's stresses spread over several
    r = subprocess.run(
        ["cw-solve", str(solved), "-o", str(tmp_path / "x.txt"), "--dxf", str(out),
         "--allowable", str(allowable)],
        capture_output=True, text=True,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    m = loads((tmp_path / "x.txt").read_text())
    st = m.tables["stresses"]
    uls = st["case"] == "ULS"
    vm = dict(zip(st["line"][uls].tolist(), st["von_mises"][uls].tolist(), strict=True))
    doc, lines = lines_of(out)
    assert len(lines) == len(m.lines)
    a, b = ends_of(m)
    for k, e in enumerate(lines):
        assert tuple(e.dxf.start) == tuple(a[k]) and tuple(e.dxf.end) == tuple(b[k])
        v = vm[int(m.lines["id"][k])]
        band = min(int(v // 2.0), 8)
        want = f"VM_{2 * band:03.0f}-{2 * band + 2:03.0f}" if band < 8 else "VM_016+"
        assert e.dxf.layer == want
        s = min(v / allowable, 1.0)
        ramp = (min(2 * s, 1) * 255, (1 - abs(2 * s - 1)) * 255, max(1 - 2 * s, 0) * 255)
        assert e.rgb == tuple(int(c) for c in ramp)
    assert len({e.dxf.layer for e in lines}) >= 2
    assert doc.header["$INSUNITS"] == 6


def test_group_drawing_layers(solved, tmp_path):
    out = tmp_path / "g.dxf"
    r = subprocess.run(
        ["cw-members", str(solved), "-o", str(tmp_path / "d.txt"), "--dxf", str(out)],
        capture_output=True, text=True,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    m = loads((tmp_path / "d.txt").read_text())
    t = m.tables["sections"]
    thick = dict(zip(t["name"].tolist(), t["t"].tolist(), strict=True))
    doc, lines = lines_of(out)
    assert len(lines) == len(m.lines)
    a, b = ends_of(m)
    for k, e in enumerate(lines):
        assert tuple(e.dxf.start) == tuple(a[k]) and tuple(e.dxf.end) == tuple(b[k])
        assert e.dxf.layer == f"T{thick[m.lines['section'][k]] * 1000:g}MM"
    assert {ly.dxf.name for ly in doc.layers} >= {e.dxf.layer for e in lines}


def test_stress_drawing_of_a_model_without_ULS_names_the_case_it_drew(solved, tmp_path):
    # combinations named otherwise (ULS1, SLS1): the drawing is of the first case of the
    # stresses table, which cw-solve says on stderr and the sheet's title names
    from cellwall.formats.native import dumps

    m = loads(solved.read_text())
    comb = m.tables["combinations"]
    comb["name"] = np.char.add(np.asarray(comb["name"], dtype=str), "1")
    src, out = tmp_path / "renamed.txt", tmp_path / "s.dxf"
    src.write_text(dumps(m))
    r = subprocess.run(
        ["cw-solve", str(src), "-o", str(tmp_path / "x.txt"), "--dxf", str(out)],
        capture_output=True, text=True,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    first = loads((tmp_path / "x.txt").read_text()).tables["stresses"]["case"][0]
    assert first != "ULS"
    said = f"{out}: the model has no ULS stresses; drawn for {first}, its first case"
    assert said in r.stderr
    texts = [e.dxf.text for e in ezdxf.readfile(out).query("TEXT")]
    texts += [e.text for e in ezdxf.readfile(out).query("MTEXT")]
    assert any(f"lines coloured by von Mises, {first}" in t for t in texts), texts
