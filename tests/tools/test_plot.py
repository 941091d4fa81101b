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


@pytest.mark.slow
def test_a_batch_draws_the_same_pictures_as_single_runs(solved, tmp_path):
    one = tmp_path / "one.png"
    r = subprocess.run(
        ["cw-plot", str(solved), "--kind", "stress", "--name", "a b", "-o", str(one)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    lines = (
        f"# pictures\n{solved} --kind stress --name 'a b' -o {tmp_path / 's.png'}\n\n"
        f"{solved} --kind deformed --case ULS -o {tmp_path / 'd.png'}\n"
    )
    r = subprocess.run(["cw-plot", "--batch", "-"], input=lines, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "s.png").read_bytes() == one.read_bytes()
    assert (tmp_path / "d.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "line, words",
    [
        ("{m} --kind stress --case NOPE -o {d}/x.png", "<stdin>:2: no results for case 'NOPE'"),
        ("{m} --bogus -o {d}/x.png", "<stdin>:2: No such option: --bogus"),
        ("{m} -o {d}/x.png --name 'open", "<stdin>:2: No closing quotation"),
        ("- --kind pattern -o {d}/x.png", "<stdin>:2: a --batch line names its model file"),
    ],
)
def test_a_bad_batch_line_is_named(solved, tmp_path, line, words):
    text = "# line 1 is a comment\n" + line.format(m=solved, d=tmp_path)
    r = subprocess.run(["cw-plot", "--batch", "-"], input=text, capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines()[-1].startswith(f"cw-plot: error: {words}")
    assert "Traceback" not in r.stderr
