"""cw-convert through a subprocess, as a user runs it."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

from cellwall.formats.native import dumps, loads

from .cli_runner import modules_loaded


def run(*args, stdin: str | None = None):
    return subprocess.run(
        ["cw-convert", *args], input=stdin, capture_output=True, text=True, timeout=120
    )


def test_help_and_version():
    r = run("--help")
    assert r.returncode == 0 and "--output" in r.stdout and "--from" in r.stdout
    r = run("--version")
    assert r.returncode == 0 and "cellwall" in r.stdout


def test_pipe_through_stdin_and_stdout(square_model):
    r = run("-", stdin=dumps(square_model))
    assert r.returncode == 0, r.stderr
    m = loads(r.stdout)
    assert m.nodes["id"].tolist() == [1, 2, 3, 4]
    assert m.provenance[-1].startswith("cw-convert")
    assert r.stderr == ""  # nothing on stderr unless asked


def test_quiet_and_verbose(tmp_path, square_model):
    src = tmp_path / "m.txt"
    src.write_text(dumps(square_model))
    r = run(str(src), "-o", str(tmp_path / "o.txt"), "-v")
    assert "read" in r.stderr and "wrote" in r.stderr
    r = run(str(src), "-o", str(tmp_path / "o.txt"), "-q")
    assert r.returncode == 0 and r.stderr == ""


def test_bad_input_keeps_existing_output(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("cellwall-model 1\n[nodes] 1\nid x y z tags\n1 0 0 zero -\n[end]\n")
    out = tmp_path / "out.txt"
    out.write_text("precious")
    r = run(str(bad), "-o", str(out))
    assert r.returncode == 2
    assert (
        r.stderr.strip()
        == f"cw-convert: error: {bad}:4: [nodes] column 'z' must be a number, got 'zero'"
    )
    assert "Traceback" not in r.stderr
    assert out.read_text() == "precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.txt", "out.txt"]


def test_missing_path_and_unknown_extension(tmp_path):
    r = run(str(tmp_path / "nope.txt"), "-o", str(tmp_path / "o.txt"))
    assert r.returncode == 2 and "no such file" in r.stderr and len(r.stderr.splitlines()) == 1
    (tmp_path / "m.abc").write_text("x")
    r = run(str(tmp_path / "m.abc"), "-o", str(tmp_path / "o.txt"))
    assert r.returncode == 2 and "--from" in r.stderr


def test_merge_option(tmp_path):
    text = (
        "cellwall-model 1\n[nodes] 3\nid x y z tags\n1 0 0 0 -\n2 1 0 0 -\n3 1 0 1e-9 -\n"
        "[lines] 2\nid i j section\n1 1 2 a\n2 1 3 a\n[end]\n"
    )
    r = run("-", "--merge", "1e-6", stdin=text)
    assert r.returncode == 0, r.stderr
    m = loads(r.stdout)
    assert len(m.nodes) == 2 and len(m.lines) == 1
    assert "merged 1 coincident nodes" in r.stderr


@pytest.mark.skipif(sys.platform == "win32", reason="posix start-up timing")
def test_help_starts_without_heavy_imports():
    heavy = ("numpy", "scipy", "ezdxf", "openpyxl", "meshio")
    assert modules_loaded("from cellwall.tools import convert", heavy) == []
    t = time.perf_counter()
    run("--help")
    assert time.perf_counter() - t < 5  # sanity only; the benchmark measures start-up
