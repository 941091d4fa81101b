"""The compact binary carrier (.cwz): the same model as the native text, bit for bit,
through cw-convert both ways; broken files are refused with their name."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings

from cellwall.formats.binary import read_cwz, write_cwz
from cellwall.formats.errors import InputError
from cellwall.formats.native import dumps, loads

from ..conftest import lattice
from .test_native_roundtrip import models


@settings(max_examples=25)
@given(models())
def test_any_model_round_trips_as_the_text_does(tmp_path_factory, m):
    p = tmp_path_factory.mktemp("cwz") / "m.cwz"
    write_cwz(m, str(p))
    b = read_cwz(str(p), validate=False)
    # the binary file gives back what the text gives back (and empty columns keep kinds)
    assert dumps(b) == dumps(m)
    assert b.meta == {str(k): str(v) for k, v in m.meta.items()}


def test_a_lattice_converts_to_binary_and_back_to_the_same_text(tmp_path):
    from cellwall.tools import convert

    from ..tools.cli_runner import invoke

    m = lattice(20, 10)
    m.meta["title"] = "cylinder lattice"
    m.provenance.append("cw-test --flag 'a b'")
    src = tmp_path / "m.txt"
    src.write_text(dumps(m))
    r = invoke(convert.app, src, "-o", tmp_path / "m.cwz")
    assert r.returncode == 0, r.stderr
    r = invoke(convert.app, tmp_path / "m.cwz", "-o", tmp_path / "back.txt")
    assert r.returncode == 0, r.stderr
    back = loads((tmp_path / "back.txt").read_text())
    assert back.provenance[: len(m.provenance)] == m.provenance  # cw-convert adds its line
    np.testing.assert_array_equal(back.xyz, m.xyz)
    assert back.cells["nodes"] == m.cells["nodes"]
    assert back.meta == m.meta


def _rewrite(src, dst, change):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.namelist():
            data = zin.read(item)
            data = change(item, data)
            if data is not None:
                zout.writestr(item, data)


def test_broken_files_are_refused_naming_the_file(tmp_path):
    m = lattice(3, 2)
    good = tmp_path / "good.cwz"
    write_cwz(m, str(good))
    (tmp_path / "text.cwz").write_text("cellwall-model 1\n[end]\n")
    with pytest.raises(InputError, match=r"text\.cwz: not a cellwall binary model"):
        read_cwz(str(tmp_path / "text.cwz"))
    _rewrite(good, tmp_path / "nolayout.cwz", lambda k, d: None if k == "layout.npy" else d)
    with pytest.raises(InputError, match=r"nolayout\.cwz: not a cellwall binary model"):
        read_cwz(str(tmp_path / "nolayout.cwz"))
    _rewrite(good, tmp_path / "short.cwz", lambda k, d: None if k == "t0c1.npy" else d)
    with pytest.raises(InputError, match=r"short\.cwz: table nodes column x: its array is"):
        read_cwz(str(tmp_path / "short.cwz"))
    with pytest.raises(InputError, match="no such file"):
        read_cwz(str(tmp_path / "none.cwz"))


def test_a_bad_model_inside_is_refused_with_its_table_and_row(tmp_path):
    m = lattice(3, 2)
    m.lines["j"] = m.lines["j"].copy()
    m.lines["j"][1] = 999
    p = tmp_path / "bad.cwz"
    write_cwz(m, str(p))
    with pytest.raises(InputError, match=r"bad\.cwz: table lines row 2: .*unknown node 999"):
        read_cwz(str(p))


def test_a_newer_version_is_refused(tmp_path):
    good = tmp_path / "good.cwz"
    write_cwz(lattice(2, 2), str(good))

    def newer(k, d):
        if k != "layout.npy":
            return d
        with zipfile.ZipFile(good) as z, z.open(k) as f:
            raw = np.lib.format.read_array(f)
        lay = json.loads(raw.tobytes())
        lay["version"] = 99
        import io

        buf = io.BytesIO()
        np.lib.format.write_array(buf, np.frombuffer(json.dumps(lay).encode(), np.uint8))
        return buf.getvalue()

    _rewrite(good, tmp_path / "new.cwz", newer)
    with pytest.raises(InputError, match="version 99 is newer"):
        read_cwz(str(tmp_path / "new.cwz"))
