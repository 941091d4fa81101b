"""cw-view: one self-contained HTML page of the wall, rendered by headless Chromium."""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile

import numpy as np
import pytest

from cellwall.formats._samples import results_model
from cellwall.formats.io import write_model
from cellwall.tools.view import app

from .cli_runner import invoke

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture()
def solved(tmp_path):
    m = results_model()
    m.nodes["z"] = m.nodes["x"] * 0.3 + m.nodes["y"] ** 2 * 0.1  # a curved wall, not flat
    p = tmp_path / "solved.txt"
    write_model(m, str(p))
    return m, p


def test_page_is_self_contained_with_hover_texts(solved, tmp_path):
    m, src = solved
    out = tmp_path / "wall.html"
    r = invoke(app, src, "-o", out)
    assert r.returncode == 0, r.stderr
    html = out.read_text()
    assert "wrote" in r.stderr and "MB" in r.stderr
    # no script or style is fetched: the plotly.js bundle is inside
    assert not re.search(r"<script[^>]+src=", html)
    assert "plotly.js v" in html or "Plotly" in html
    assert 3e6 < len(html) < 6e6  # the bundle (~4.6 MB) and a small model
    # hover: line id, section and the stress of the colouring case, for every line
    vm = {
        int(k): v
        for k, v in zip(
            m.tables["stresses"]["line"], m.tables["stresses"]["von_mises"], strict=True
        )
    }
    for lid, sec in zip(m.lines["id"].tolist(), m.lines["section"].tolist(), strict=True):
        assert (
            f"line {lid}\\u003cbr\\u003esection {sec}" in html
            or f"line {lid}<br>section {sec}" in html
        )
        assert f"von Mises ULS: {vm[lid]:.1f} MPa" in html
    for part in ("deformed shape magnified", "buckling mode 1", "supports"):
        assert part in html


def test_bad_options_are_one_line_errors(solved, tmp_path):
    _, src = solved
    r = invoke(app, src, "-o", tmp_path / "wall.png")
    assert r.returncode == 2 and "NAME.html" in r.stderr
    r = invoke(app, src, "-o", tmp_path / "wall.html", "--case", "nope")
    assert r.returncode == 2 and "'nope'" in r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "wall.html").exists()


def screenshot(html, png) -> None:
    profile = tempfile.mkdtemp()
    try:
        subprocess.run(
            [
                CHROMIUM,
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                f"--user-data-dir={profile}",
                f"--screenshot={png}",
                "--window-size=1200,800",
                "--virtual-time-budget=10000",
                f"file://{html}",
            ],
            capture_output=True,
            timeout=120,
            check=False,
        )
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    assert png.exists(), "Chromium wrote no screenshot"


def plot_pixels(png) -> tuple[float, int]:
    """Share of non-white pixels in the plot area and how many distinct hues it has."""
    from PIL import Image

    im = np.asarray(Image.open(png).convert("RGB"), dtype=int)
    h, w, _ = im.shape
    area = im[int(0.1 * h) : int(0.7 * h), int(0.25 * w) : int(0.85 * w)]
    ink = np.abs(area - 255).sum(axis=2) > 60
    coloured = area[ink & (area.max(axis=2) - area.min(axis=2) > 60)]
    hues = {tuple(c) for c in (coloured // 64).tolist()}
    return float(ink.mean()), len(hues)


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed")
@pytest.mark.slow
def test_chromium_renders_the_wall(solved, tmp_path):
    _, src = solved
    out = tmp_path / "wall.html"
    assert invoke(app, src, "-o", out).returncode == 0
    png = tmp_path / "shot.png"
    screenshot(out, png)
    ink, hues = plot_pixels(png)
    assert ink > 0.004, f"only {ink:.2%} of the plot area is drawn"
    assert hues >= 3, f"{hues} colours: the stress colouring is missing"


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed")
@pytest.mark.slow
def test_a_blank_page_fails_the_pixel_check(tmp_path):
    """The check above can fail: an empty page has no drawn plot area."""
    page = tmp_path / "blank.html"
    page.write_text("<html><body></body></html>")
    png = tmp_path / "blank.png"
    screenshot(page, png)
    ink, hues = plot_pixels(png)
    assert ink < 0.002 and hues == 0


@pytest.mark.parametrize("n", [2, 11, 257, 1000])
def test_stress_colours_are_matplotlibs_jet(n):
    """The view's numpy jet gives matplotlib's colours at every stop, without matplotlib
    being imported by the view."""
    import matplotlib
    from matplotlib.colors import to_hex

    from cellwall.tools.design.colours import colour_scale

    cmap = matplotlib.colormaps["jet"]
    expected = [[k / (n - 1), to_hex(cmap(k / (n - 1)))] for k in range(n)]
    assert colour_scale("jet", n) == expected
    assert colour_scale("viridis", n)[n // 2][1] == to_hex(
        matplotlib.colormaps["viridis"]((n // 2) / (n - 1))
    )
