"""cw-grid from the shell: every pattern on the default domain and a user polygon,
boundary tags, byte-identical seeds, bad input (exit 2, one line, nothing written)."""

import subprocess
import sys

import numpy as np
import pytest

from cellwall.formats.native import loads

from .cli_runner import refused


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
    return refused(run(*args, "-o", out), "grid", out)


def test_bad_size(tmp_path):
    bad(tmp_path, "springs", "--size", "0")
    bad(tmp_path, "springs", "--size", "nan")
    bad(tmp_path, "tri", "--size", "-3")
    bad(tmp_path, "springs", "--size-v", "0:4,33:-1")


BAD_FILES = {
    # name: (file, its content, the command's arguments with {f} for the file, message)
    "self-intersecting region": (
        "bow.txt",
        b"10 0\n20 10\n20 0\n10 10\n",
        ["springs", "--size", "4", "--region", "{f}:2"],
        "simple polygon",
    ),
    "unreadable image": (
        "x.png",
        b"\x89PNG broken",
        ["packing", "--image", "{f}", "--image-range", "2:5"],
        "x.png",
    ),
    "zero-area domain": ("flat.txt", b"0 0\n10 0\n20 0\n", ["tri", "{f}"], "zero area"),
    "polygon with text": ("p.txt", b"0 0\n10 0\n10 x\n", ["tri", "{f}"], "p.txt:3:"),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_files_are_named(tmp_path, case):
    name, content, args, words = BAD_FILES[case]
    f = tmp_path / name
    f.write_bytes(content)
    msg = bad(tmp_path, *(a.format(f=f) for a in args))
    assert name in msg and words in msg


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
