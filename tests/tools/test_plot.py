"""cw-plot writes readable PNG pictures and refuses what it cannot draw."""

from __future__ import annotations

import subprocess

import pytest

from cellwall.formats.native import dumps

from .walls import flat_wall, solved_flat_wall


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    return solved_flat_wall(tmp_path_factory.mktemp("plot"))


@pytest.mark.parametrize("kind", ["pattern", "stress", "deformed", "buckling", "groups"])
def test_pictures_are_png(solved, tmp_path, kind):
    png = tmp_path / f"{kind}.png"
    r = subprocess.run(
        ["cw-plot", str(solved), "--kind", kind, "-o", str(png)], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_missing_results_and_bad_kind(solved, tmp_path):
    m = flat_wall()
    src = tmp_path / "bare.txt"
    src.write_text(dumps(m))
    r = subprocess.run(
        ["cw-plot", str(src), "--kind", "stress", "-o", str(tmp_path / "a.png")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "stresses table" in r.stderr
    r = subprocess.run(
        ["cw-plot", str(solved), "--kind", "nope", "-o", str(tmp_path / "a.png")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "--kind" in r.stderr
    r = subprocess.run(
        ["cw-plot", str(solved), "--kind", "stress", "--case", "X", "-o", str(tmp_path / "a.png")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "no results for case 'X'" in r.stderr
    assert not (tmp_path / "a.png").exists()
