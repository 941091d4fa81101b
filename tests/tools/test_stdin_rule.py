"""Data on stdin is always read; a built-in SNHM default is used only without input and
without data on stdin, and said on stderr (README, 'Command conventions')."""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import pytest

from cellwall.formats.io import read_model
from cellwall.tools import grid, loft, uvmap

from .cli_runner import executable as _exe
from .cli_runner import invoke, run_installed

BUILTIN = "(no input: the built-in SNHM domain)"


@pytest.fixture(scope="module")
def surface(tmp_path_factory) -> Path:
    """A cw-loft surface file: its grids carry a roof_span table, which a grid of the
    built-in domain does not, so the tests can tell which domain was used."""
    d = tmp_path_factory.mktemp("stdin")
    p = d / "s.txt"
    r = invoke(loft.app, "-o", p, "-q")
    assert r.returncode == 0, r.stderr
    return p


def test_a_model_piped_on_stdin_is_read(surface, tmp_path):
    out = tmp_path / "g.txt"
    from typer.testing import CliRunner

    r = CliRunner().invoke(
        grid.app, ["rect", "-L", "30", "-o", str(out)], input=surface.read_bytes()
    )
    assert r.exit_code == 0, r.stderr
    assert BUILTIN not in r.stderr
    # the surface file carries its roof span law; the built-in domain alone does not
    assert "roof_span" in read_model(str(out)).tables


def test_an_empty_stdin_takes_the_built_in_domain_and_says_so(tmp_path):
    out = tmp_path / "g.txt"
    r = invoke(grid.app, "rect", "-L", "30", "-o", out)  # the runner's stdin is empty
    assert r.returncode == 0, r.stderr
    assert BUILTIN in r.stderr
    assert "roof_span" not in read_model(str(out)).tables


def test_dev_null_is_no_input(tmp_path):
    r = run_installed(
        "cw-grid", "rect", "-L", "30", "-o", str(tmp_path / "g.txt"), stdin=subprocess.DEVNULL
    )
    assert r.returncode == 0 and BUILTIN in r.stderr, r.stderr


def test_a_regular_file_on_stdin_is_read(surface, tmp_path):
    with open(surface, "rb") as f:
        r = run_installed("cw-grid", "rect", "-L", "30", "-o", str(tmp_path / "g.txt"), stdin=f)
    assert r.returncode == 0 and BUILTIN not in r.stderr, r.stderr
    assert "roof_span" in read_model(str(tmp_path / "g.txt")).tables


@pytest.mark.slow
def test_a_slow_pipe_is_waited_for_with_a_note(surface, tmp_path):
    """Data that arrives after the note is still read: the rule never depends on timing."""
    p = subprocess.Popen(
        [_exe("cw-grid"), "rect", "-L", "30", "-o", str(tmp_path / "g.txt")],
        stdin=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=False,
    )
    time.sleep(3.0)
    _, err = p.communicate(surface.read_bytes(), timeout=120)
    err = err.decode()
    assert p.returncode == 0, err
    assert "waiting for the input on stdin" in err and BUILTIN not in err
    assert "roof_span" in read_model(str(tmp_path / "g.txt")).tables


def test_uvmap_says_when_it_maps_onto_the_built_in_surface(tmp_path):
    g = tmp_path / "g.txt"
    assert invoke(grid.app, "rect", "-L", "30", "-o", g).returncode == 0
    r = invoke(uvmap.app, g, "-o", tmp_path / "w.txt")
    assert r.returncode == 0, r.stderr
    assert "no --surface: mapped onto the built-in SNHM surface" in r.stderr


def test_loft_says_when_it_uses_the_built_in_reconstruction(tmp_path):
    r = invoke(loft.app, "-o", tmp_path / "s.txt")
    assert r.returncode == 0 and "no curves given: the built-in SNHM" in r.stderr
