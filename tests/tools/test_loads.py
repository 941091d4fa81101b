"""cw-loads against hand calculations (thesis 7.4)."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from cellwall.formats.errors import InputError
from cellwall.formats.model import Table
from cellwall.formats.native import dumps, loads
from cellwall.tools.design import loads as L

from .walls import c_wall, flat_wall

LAW = (np.array([0.0, 10.0]), np.array([20.0, 20.0]))  # constant span 20 m over 10 m


def totals(model):
    return L.case_totals(model, self_weight=0.0)


def test_roof_loads_of_a_straight_edge_with_constant_span():
    m = flat_wall(width=10, height=4, nx=5, nz=2)
    L.generate(m, LAW, L.LoadSettings(), "law")
    t = totals(m)
    # V = 1/2 x Q x span x tributary length summed over the edge = Q/2 x span x length
    assert t["L2"][2] == pytest.approx(-12 * 20 * 10, rel=1e-12)
    assert t["L3"][2] == pytest.approx(-1.5 * 20 * 10, rel=1e-12)
    # end nodes carry half a segment, inner nodes a whole one
    loads = m.tables["loads"]
    sel = loads["case"] == "L2"
    fz = dict(zip(loads["node"][sel].tolist(), loads["fz"][sel].tolist(), strict=True))
    top_ids = m.nodes["id"][m.has_tag("top")]
    x = m.nodes["x"][m.has_tag("top")]
    ends = top_ids[(x == 0) | (x == 10)]
    assert fz[ends[0]] == pytest.approx(-12 * 20 * 1.0)
    inner = top_ids[(x > 0) & (x < 10)]
    assert fz[inner[0]] == pytest.approx(-12 * 20 * 2.0)


def test_roof_load_follows_a_varying_span_law_exactly_at_nodes():
    m = flat_wall(width=10, height=4, nx=10, nz=1)
    law = (np.array([0.0, 10.0]), np.array([10.0, 30.0]))  # span = 10 + 2 L
    L.generate(m, law, L.LoadSettings(), "law")
    # trapezoid rule on a linear law is exact: integral of span = 10*10 + 100 = 200 m2
    assert totals(m)["L2"][2] == pytest.approx(-12 * 200, rel=1e-12)


def test_glass_thickness_and_weight():
    m = flat_wall(width=10, height=4, nx=5, nz=2)  # cells 2 x 2 m
    rep = L.generate(m, LAW, L.LoadSettings(), "law")
    assert rep.glass_thickness == pytest.approx(2 / 150, rel=1e-15)
    assert totals(m)["L4"][2] == pytest.approx(-(10 * 4) * (2 / 150) * 25, rel=1e-12)
    # the thesis's 1.3 L^2 approximation: 3 sqrt(3)/4 L^2 per node, L = mean line length
    m2 = flat_wall(width=10, height=4, nx=5, nz=2)
    L.generate(m2, LAW, L.LoadSettings(glass_area="hex"), "law")
    n = len(m2.nodes)
    assert totals(m2)["L4"][2] == pytest.approx(-n * 3 * np.sqrt(3) / 4 * 4 * (2 / 150) * 25)


def test_wind_loads_only_the_windward_face():
    # the rule by the outward normal (--wind-faces normal; the default is the faces the
    # wind meets, see the C-shaped wall below)
    # the cells' normals point to +y: a wind blowing towards -y (270 deg) hits that face
    hit = flat_wall()
    L.generate(hit, LAW, L.LoadSettings(wind_direction=270.0, wind_faces="normal"), "law")
    np.testing.assert_allclose(totals(hit)["L5"], [0, -1.0 * 40, 0], atol=1e-9)
    lee = flat_wall()
    L.generate(lee, LAW, L.LoadSettings(wind_direction=90.0, wind_faces="normal"), "law")
    np.testing.assert_allclose(totals(lee)["L5"], [0, 0, 0], atol=1e-12)
    every = flat_wall()
    L.generate(every, LAW, L.LoadSettings(wind_direction=90.0, wind_all=True), "law")
    np.testing.assert_allclose(totals(every)["L5"], [0, 40, 0], atol=1e-9)


def test_glass_is_the_nominal_edge_length_over_150():
    # thesis 7.4: "Edge length (L)" is the input, thickness = span / 150; cells 2 x 4 m:
    # 10 lines of 2 m and 6 of 4 m, mean line length 44/16 = 2.75 m, longest edge 4 m
    m = flat_wall(width=10, height=4, nx=5, nz=1)
    rep = L.generate(m, LAW, L.LoadSettings(), "law")
    assert rep.edge_length == pytest.approx(2.75, rel=1e-15)
    assert rep.glass_thickness == pytest.approx(2.75 / 150, rel=1e-15)
    assert totals(m)["L4"][2] == pytest.approx(-(10 * 4) * (2.75 / 150) * 25, rel=1e-12)
    # the longest-span rule ("estimation should be done by the largest cell span")
    rep = L.generate(flat_wall(10, 4, 5, 1), LAW, L.LoadSettings(glass_span="edge"), "law")
    assert rep.glass_thickness == pytest.approx(4 / 150, rel=1e-15)
    # the design cases of 7.7: 4.0 m elements, 26.7 mm glass
    rep = L.generate(flat_wall(10, 4, 5, 1), LAW, L.LoadSettings(edge_length=4.0), "law")
    assert round(rep.glass_thickness * 1000, 1) == 26.7


def test_facade_area_per_node_is_the_regular_hexagon_rule():
    # thesis 7.4: A = 3 sqrt(3)/4 L^2 ~ 1.3 L^2 per node, L the edge length
    m = flat_wall(width=10, height=4, nx=5, nz=1)  # 12 nodes, L = 2.75 m
    rep = L.generate(m, LAW, L.LoadSettings(glass_area="hex", wind_direction=270.0), "law")
    a = 3 * np.sqrt(3) / 4 * 2.75**2
    assert a == pytest.approx(1.3 * 2.75**2, rel=0.01)
    assert rep.facade_area == pytest.approx(12 * a, rel=1e-12)
    assert totals(m)["L4"][2] == pytest.approx(-12 * a * (2.75 / 150) * 25, rel=1e-12)
    # the wind meets the whole of a single flat wall: 1 kN/m2 x 12 A along the wind
    np.testing.assert_allclose(totals(m)["L5"], [0, -12 * a, 0], atol=1e-9)


def test_wind_into_the_opening_of_a_c_shaped_plan():
    # an arc from 45 to 315 degrees: the opening looks to +x; the wind blows into it (180
    # deg). It meets the outer faces of the arms (|phi| <= 90 deg) and, through the
    # opening, the inner faces of the back within 45 deg of 180 deg; the rest is in the
    # arms' shade. Share of the facade: (2 (90 - 45) + 2 x 45) / 270 = pi / (2 pi - 2 a) = 2/3
    m = c_wall(radius=20.0, opening=45.0, n=108)
    rep = L.generate(m, LAW, L.LoadSettings(span_fit=True), "law")
    assert rep.wind_direction == pytest.approx(180.0, abs=1e-9)
    # a node carries a column of cells (half on each side): each of the 4 edges of the
    # shade moves the share by at most half a column, 2 columns in all
    step = 270.0 / 108
    assert abs(rep.wind_share - 2 / 3) <= 2 * step / 270 + 1e-12
    f = totals(m)["L5"]
    assert f[0] < 0 and abs(f[1]) < 1e-6 * abs(f[0]) and f[2] == 0
    # the loaded nodes are the ones the rule names
    phi = np.degrees(np.arctan2(m.nodes["y"], m.nodes["x"])) % 360
    loads = m.tables["loads"]
    hit = np.isin(m.nodes["id"], loads["node"][loads["case"] == "L5"])
    clear = (phi <= 90 - step) | (phi >= 270 + step) | (np.abs(phi - 180) <= 45 - step)
    shade = ((phi >= 90 + step) & (phi <= 135 - step)) | ((phi >= 225 + step) & (phi <= 270 - step))
    assert hit[clear].all() and not hit[shade].any()
    # a wider opening (60 deg): share pi / (2 pi - 2 pi/3) = 3/4
    rep = L.generate(c_wall(opening=60.0, n=96), LAW, L.LoadSettings(span_fit=True), "law")
    assert abs(rep.wind_share - 3 / 4) <= 2 * (240.0 / 96) / 240 + 1e-12


def _shaded_by_brute_force(m, direction):
    """Each node's ray against the wind tested against every cell's fan triangle (plain
    loops; a cell holding the node does not count)."""
    x = m.xyz
    cells = m.cells["nodes"]
    rows = m.node_index(cells.values)
    w = -np.asarray(direction, float)
    out = np.ones(len(x), bool)
    for c in range(len(cells)):
        vs = rows[cells.offsets[c] : cells.offsets[c + 1]]
        for j in range(1, len(vs) - 1):
            a, b, d = x[vs[0]], x[vs[j]], x[vs[j + 1]]
            # the ray p + s w meets the triangle where p + s w = a + u (b - a) + v (d - a)
            mat = np.column_stack([b - a, d - a, -w])
            if abs(np.linalg.det(mat)) < 1e-12:
                continue
            for i in np.flatnonzero(out):
                if i in vs:
                    continue
                u, v, s = np.linalg.solve(mat, x[i] - a)
                if u >= 0 and v >= 0 and u + v <= 1 and s > 1e-9:
                    out[i] = False
    return out


@pytest.mark.parametrize("angle", [180.0, 30.0, 250.0])
@pytest.mark.parametrize("rise", [0.0, 0.4])
def test_exposed_nodes_equal_every_ray_against_every_triangle(angle, rise):
    # a C-shaped plan, leaning, its nodes moved off the rows (no ray along an edge) and
    # a wind that rises: the binned search finds the same shaded nodes as the test of
    # every ray against every triangle
    m = c_wall(radius=20.0, opening=50.0, n=40)
    rng = np.random.default_rng(3)
    m.nodes["z"] = m.nodes["z"] + rng.uniform(-0.1, 0.1, len(m.nodes))
    m.nodes["x"] = m.nodes["x"] + 0.3 * m.nodes["z"]
    d = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle)), rise])
    d /= np.linalg.norm(d)
    got = L.exposed_nodes(m, d)
    want = _shaded_by_brute_force(m, d)
    assert 0 < want.sum() < len(want)
    np.testing.assert_array_equal(got, want)


def test_combinations_are_the_factored_sums():
    m = flat_wall()
    L.generate(m, LAW, L.LoadSettings(), "law")
    t = L.case_totals(m, self_weight=123.0)
    uls = 1.2 * t["L1"] + 1.2 * t["L2"] + 1.35 * t["L3"] + 1.2 * t["L4"] + 1.35 * t["L5"]
    np.testing.assert_allclose(t["ULS"], uls, rtol=1e-12, atol=0)
    sls = t["L1"] + t["L2"] + t["L3"] + t["L4"] + t["L5"]
    np.testing.assert_allclose(t["SLS"], sls, rtol=1e-12, atol=0)
    assert t["L1"][2] == -123.0


def test_parse_combination():
    assert L.parse_combination("W=1.2*L1 + 1.5L3 - 0.5*L5") == (
        "W",
        {"L1": 1.2, "L3": 1.5, "L5": -0.5},
    )
    with pytest.raises(InputError):
        L.parse_combination("nonsense")


def test_span_law_must_cover_the_edge():
    m = flat_wall(width=10)
    short = (np.array([0.0, 8.0]), np.array([20.0, 20.0]))
    with pytest.raises(InputError, match="covers lengths 0..8"):
        L.generate(m, short, L.LoadSettings(), "law.txt")
    L.generate(m, short, L.LoadSettings(span_fit=True), "law.txt")
    assert totals(m)["L2"][2] == pytest.approx(-12 * 20 * 10)


def run(args, stdin=None, cwd=None):
    return subprocess.run(
        ["cw-loads", *args], input=stdin, capture_output=True, text=True, cwd=cwd, timeout=120
    )


def test_cli_writes_cases_and_prints_totals(tmp_path):
    law = tmp_path / "span.txt"
    law.write_text("# length span\n0 20\n10 20\n")
    m = flat_wall()
    r = run(["-", "--span-law", str(law), "--report", str(tmp_path / "t.xlsx")], dumps(m))
    assert r.returncode == 0, r.stderr
    out = loads(r.stdout)
    assert out.tables["cases"]["name"].tolist() == ["L1", "L2", "L3", "L4", "L5"]
    comb = out.tables["combinations"]
    sel = comb["name"] == "ULS"
    uls = dict(zip(comb["case"][sel], comb["factor"][sel], strict=True))
    assert uls == {"L1": 1.2, "L2": 1.2, "L3": 1.35, "L4": 1.2, "L5": 1.35}
    assert "load totals" in r.stderr and "-2400.00" in r.stderr
    assert (tmp_path / "t.xlsx").stat().st_size > 0


@pytest.mark.parametrize(
    "law_text, args, words",
    [
        ("0 20\n5 20\n", [], "covers lengths"),
        ("0 20\n10 -3\n", [], "must be >= 0"),
        ("0 20\n10 x\n", [], "not a number"),
        ("0 20\n10 20\n", ["--roof-dead", "-1"], "--roof-dead must be a number >= 0"),
        ("0 20\n10 20\n", ["--glass-thickness", "-0.01"], "--glass-thickness must be a number > 0"),
        ("0 20\n10 20\n", ["-c", "X=1.0*L9"], "names case 'L9'"),
    ],
)
def test_cli_bad_input(tmp_path, law_text, args, words):
    law = tmp_path / "span.txt"
    law.write_text(law_text)
    out = tmp_path / "out.txt"
    out.write_text("keep")
    r = run(["-", "--span-law", str(law), "-o", str(out), *args], dumps(flat_wall()))
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0] and "Traceback" not in r.stderr
    assert out.read_text() == "keep"


def test_model_without_top_edge_is_refused():
    m = flat_wall()
    m.nodes["tags"] = np.array([t.replace("top", "") for t in m.nodes["tags"]])
    with pytest.raises(InputError, match="tagged 'top'"):
        L.generate(m, LAW, L.LoadSettings(), "law")


def test_roof_span_table_in_model_is_used():
    m = flat_wall()
    m.tables["roof_span"] = Table({"length": [0.0, 10.0], "span": [20.0, 20.0]})
    r = run(["-"], dumps(m))
    assert r.returncode == 0, r.stderr
    assert "roof" in r.stderr


def test_roof_lengths_are_measured_in_plan():
    # a rising top edge (z = 4 + 0.5 x): the roof area is span x plan length, not x 3D length
    m = flat_wall(width=10, height=4, nx=5, nz=2)
    top = m.has_tag("top")
    z = m.nodes["z"].copy()
    z[top] = 4 + 0.5 * m.nodes["x"][top]
    m.nodes["z"] = z
    L.generate(m, LAW, L.LoadSettings(), "law")
    assert totals(m)["L2"][2] == pytest.approx(-12 * 20 * 10, rel=1e-12)


def test_domain_models_are_refused():
    m = flat_wall()
    m.meta["space"] = "domain"
    with pytest.raises(InputError, match="cw-uvmap"):
        L.generate(m, LAW, L.LoadSettings(), "law")


def test_cli_prints_the_glass_rule_and_the_loaded_share():
    r = run(["-", "--span-fit", "--edge-length", "4"], dumps(c_wall(opening=45.0, n=108)))
    assert r.returncode == 0, r.stderr
    assert "glass 26.7 mm (span 4.00 m / 150, rule nominal)" in r.stderr
    assert "towards 180.0 deg (into the opening" in r.stderr
    assert "% of the facade loaded" in r.stderr
    r = run(["-", "--wind-faces", "sideways"], dumps(c_wall()))
    assert r.returncode == 2 and "--wind-faces must be one of" in r.stderr
