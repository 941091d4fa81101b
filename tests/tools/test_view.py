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


def written_page(src, tmp_path):
    """cw-view's page of the model file ``src`` (it must succeed)."""
    out = tmp_path / "wall.html"
    r = invoke(app, src, "-o", out)
    assert r.returncode == 0, r.stderr
    return out


def page_figure(html: str) -> tuple[list, dict]:
    """The traces and the layout of the plotly figure in a page."""
    import json

    dec = json.JSONDecoder()
    i = html.index("[{", html.index("Plotly.newPlot("))
    data, end = dec.raw_decode(html, i)
    layout, _ = dec.raw_decode(html, html.index("{", end))
    return data, layout


def array(spec) -> np.ndarray:
    """A plotly typed-array spec ({dtype, bdata, shape}) or a list, as numpy."""
    import base64

    if isinstance(spec, list):
        return np.asarray(spec)
    a = np.frombuffer(base64.b64decode(spec["bdata"]), dtype=np.dtype(spec["dtype"]))
    shape = spec.get("shape")
    return a.reshape([int(k) for k in str(shape).split(",")]) if shape else a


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
    # hover: line id, section and the stress of the colouring case, for every line, from
    # the numbers of the members trace (two per line, a gap after them)
    data, _ = page_figure(html)
    (members,) = [t for t in data if t["name"].startswith("members")]
    assert members["hovertemplate"].startswith("line %{customdata[0]:.0f}<br>section %{text}")
    assert "von Mises ULS: %{customdata[1]:.1f} MPa" in members["hovertemplate"]
    cd = array(members["customdata"])
    text = members["text"]
    vm = {
        int(k): v
        for k, v in zip(
            m.tables["stresses"]["line"], m.tables["stresses"]["von_mises"], strict=True
        )
    }
    for k, (lid, sec) in enumerate(
        zip(m.lines["id"].tolist(), m.lines["section"].tolist(), strict=True)
    ):
        for v in (3 * k, 3 * k + 1):
            assert int(cd[v, 0]) == lid and text[v] == sec
            assert f"{cd[v, 1]:.1f}" == f"{vm[lid]:.1f}"
        assert np.isnan(cd[3 * k + 2]).all()
    for part in ("deformed shape magnified", "buckling mode 1", "supports"):
        assert part in html


@pytest.mark.parametrize("offset", [0.0, 3.0e6])
def test_the_slider_magnifies_on_the_page(solved, tmp_path, offset):
    # the slider's steps carry no coordinates; the page's script has the undeformed
    # polyline and each case's displacements, which at the default magnification give
    # the deformed trace that is drawn. Near the origin the page holds float32; a wall on
    # a site grid (3,000 km from it) keeps float64, where float32 would be off by 0.25 m
    import json

    from cellwall.tools.design.view_html import DEFAULT_SCALE, DEFORM_SCALES

    m, _ = solved
    m.nodes["x"] = m.nodes["x"] + offset
    src = tmp_path / "far.txt"
    write_model(m, str(src))
    html = written_page(src, tmp_path).read_text()
    data, layout = page_figure(html)
    steps = layout["sliders"][0]["steps"]
    assert [s["label"] for s in steps] == [str(s) for s in DEFORM_SCALES]
    assert all(s["method"] == "skip" for s in steps)
    d = json.loads(re.search(r"var D = (\{.*?\});\n", html).group(1))
    assert {e["dtype"] for e in d["base"]} == {"f4" if offset == 0 else "f8"}
    base = [array(e) for e in d["base"]]
    assert abs(np.nanmin(base[0]) - m.nodes["x"].min()) < 1e-3  # to the millimetre
    for t, disp in zip(d["traces"], d["disp"], strict=True):
        assert data[t]["name"].startswith("deformed")
        for k, axis in enumerate("xyz"):
            drawn = array(data[t][axis])
            want = base[k] + DEFAULT_SCALE * array(disp[k])
            ok = ~np.isnan(drawn)
            assert np.array_equal(ok, ~np.isnan(want))
            assert np.allclose(drawn[ok], want[ok], rtol=0, atol=1e-4)
            assert drawn.dtype == (np.float32 if offset == 0 else np.float64)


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
    png = tmp_path / "shot.png"
    screenshot(written_page(solved[1], tmp_path), png)
    ink, hues = plot_pixels(png)
    assert ink > 0.004, f"only {ink:.2%} of the plot area is drawn"
    assert hues >= 3, f"{hues} colours: the stress colouring is missing"


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed")
@pytest.mark.slow
def test_chromium_redraws_the_deformed_shape_from_the_slider_script(solved, tmp_path):
    # the page's magnification at the default scale draws what the page opened with; at
    # 1000 the deformed shape moves on the screen
    from PIL import Image

    from cellwall.tools.design.view_html import DEFAULT_SCALE

    html = written_page(solved[1], tmp_path).read_text()
    shots = {}
    for name, call in (("opened", ""), ("same", DEFAULT_SCALE), ("x1000", 1000)):
        page = tmp_path / f"{name}.html"
        js = f"setTimeout(function () {{ window.cellwallMagnify({call}); }}, 1500);"
        page.write_text(html.replace("</body>", f"<script>{js}</script></body>") if call else html)
        screenshot(page, tmp_path / f"{name}.png")
        shots[name] = np.asarray(Image.open(tmp_path / f"{name}.png").convert("L"), dtype=int)

    def changed(a, b) -> float:
        return float((np.abs(a - b) > 40).mean())

    same, moved = changed(shots["opened"], shots["same"]), changed(shots["opened"], shots["x1000"])
    # measured: 0 and 0.46 % of the pixels
    assert same < 0.0005 and moved > 0.002, (same, moved)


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
