"""cw-grid from the shell: every pattern on the default domain and a user polygon,
boundary tags, byte-identical seeds, bad input (exit 2, one line, nothing written)."""

import subprocess
import sys

import numpy as np
import pytest

from cellwall.formats.native import loads


def run(*args, stdin=None):
    return subprocess.run(
        [sys.executable, "-m", "cellwall.tools.grid", *map(str, args)],
        capture_output=True,
        text=True,
        input=stdin,
    )


@pytest.fixture
def poly(tmp_path):
    p = tmp_path / "wall.txt"
    p.write_text("# a user wall\n0 0\n60 0\n60 20\n30 26\n0 18\n")
    return p


CASES = [
    ("tri", ["--size", "6", "--rsc", "0.1"]),
    ("rect", ["--size-u", "4", "--size-v", "3"]),
    ("brick", ["--size-u", "4", "--size-v", "2"]),
    ("springs", ["--size", "3"]),
    ("packing", ["--size", "3"]),
]


@pytest.mark.parametrize("cmd,opts", CASES)
@pytest.mark.parametrize("where", ["default", "polygon"])
def test_patterns_run_and_tag(tmp_path, poly, cmd, opts, where):
    out = tmp_path / "g.txt"
    args = [cmd, *opts, "-o", out] + ([poly] if where == "polygon" else [])
    r = run(*args)
    assert r.returncode == 0, r.stderr
    m = loads(out.read_text())
    assert m.meta["space"] == "domain" and len(m.tables["domain"]) >= 4
    tags = set(m.tag_names())
    assert {"bottom", "top", "left", "right", "interior"} <= tags
    assert np.allclose(m.nodes["z"], 0)


def test_same_seed_same_bytes(tmp_path):
    outs = []
    out = tmp_path / "s.txt"  # the same command line (it is kept in the provenance)
    for seed in [5, 5, 6]:
        assert run("springs", "--size", "4", "--seed", seed, "-o", out).returncode == 0
        outs.append(out.read_bytes())
    assert outs[0] == outs[1] and outs[0] != outs[2]


def test_surface_file_domain_is_copied(tmp_path, poly):
    first = tmp_path / "a.txt"
    assert run("rect", poly, "-o", first).returncode == 0
    second = tmp_path / "b.txt"
    r = run("tri", "--size", "5", first, "-o", second)
    assert r.returncode == 0, r.stderr
    a, b = loads(first.read_text()), loads(second.read_text())
    assert np.allclose(a.tables["domain"]["u"], b.tables["domain"]["u"])


def bad(tmp_path, *args):
    out = tmp_path / "never.txt"
    r = run(*args, "-o", out)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cw-grid: error:"), r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()
    return lines[0]


def test_bad_size(tmp_path):
    bad(tmp_path, "springs", "--size", "0")
    bad(tmp_path, "springs", "--size", "nan")
    bad(tmp_path, "tri", "--size", "-3")
    bad(tmp_path, "springs", "--size-v", "0:4,33:-1")


def test_self_intersecting_region(tmp_path):
    reg = tmp_path / "bow.txt"
    reg.write_text("10 0\n20 10\n20 0\n10 10\n")
    msg = bad(tmp_path, "springs", "--size", "4", "--region", f"{reg}:2")
    assert "bow.txt" in msg and "simple polygon" in msg


def test_unreadable_image(tmp_path):
    img = tmp_path / "x.png"
    img.write_bytes(b"\x89PNG broken")
    msg = bad(tmp_path, "packing", "--image", img, "--image-range", "2:5")
    assert "x.png" in msg


def test_zero_area_domain(tmp_path):
    p = tmp_path / "flat.txt"
    p.write_text("0 0\n10 0\n20 0\n")
    assert "zero area" in bad(tmp_path, "tri", p)


def test_polygon_file_errors_name_the_line(tmp_path):
    p = tmp_path / "p.txt"
    p.write_text("0 0\n10 0\n10 x\n")
    assert "p.txt:3:" in bad(tmp_path, "tri", p)


def test_help_is_fast():
    r = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "cellwall.tools.grid", "--help"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0
    assert "numpy" not in r.stderr and "scipy" not in r.stderr


def test_tri_reports_the_row_spacing_and_mean_line(tmp_path):
    # thesis 6.2.1: rows L apart, rounded to whole divisions of the 33 m height
    out = tmp_path / "g.txt"
    r = run("tri", "--size", "8", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert f"rows {33 / round(33 / 8):.6g} m apart (L)" in r.stderr
    assert "mean line" in r.stderr
    r = run("tri", "--size", "8", "--rows", "equilateral", "-o", str(out))
    assert r.returncode == 0 and "(equilateral)" in r.stderr
    r = run("tri", "--rows", "square", "-o", str(out))
    assert r.returncode == 2 and "--rows must be" in r.stderr
