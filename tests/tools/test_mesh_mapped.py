"""Hexagons built on mapped triangles keep the surface data the later steps need."""

from __future__ import annotations

import subprocess

import numpy as np

from cellwall.formats.io import read_model
from cellwall.tools.surface import load_surface


def test_hex_on_mapped_triangles_carries_domain_coordinates_and_normals(tmp_path):
    def run(*args):
        r = subprocess.run(list(args), capture_output=True, text=True, cwd=tmp_path)
        assert r.returncode == 0, r.stderr

    run("cw-grid", "tri", "-L", "11", "--rsc", "0", "-o", "g.txt")
    run("cw-uvmap", "g.txt", "-o", "t.txt")
    run("cw-mesh", "hex", "t.txt", "-o", "h.txt")
    m = read_model(str(tmp_path / "h.txt"))
    for c in ("u", "v", "nx", "ny", "nz"):
        assert c in m.nodes, c
    n = np.column_stack([m.nodes["nx"], m.nodes["ny"], m.nodes["nz"]])
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, rtol=1e-12)
    # the carried normals agree with the surface's own normals at the carried u v
    surf = load_surface(None)
    uv = np.column_stack([m.nodes["u"], m.nodes["v"]])
    ref = surf.normals(uv)
    assert np.min(np.abs(np.sum(ref * n, axis=1))) > 0.99
    # the carried u v are the hexagon pattern made directly in the domain (both are thirds
    # of the same triangle edges there)
    run("cw-mesh", "hex", "g.txt", "-o", "h2.txt")
    flat = read_model(str(tmp_path / "h2.txt"))
    a = np.round(uv, 9)
    b = np.round(flat.xyz[:, :2], 9)
    np.testing.assert_allclose(a[np.lexsort(a.T)], b[np.lexsort(b.T)], atol=1e-8)


def _planar(m, tol=1e-6):
    rag = m.cells["nodes"]
    dev = []
    for k in range(len(rag)):
        p = m.xyz[m.node_index(rag[k])]
        c = p - p.mean(axis=0)
        dev.append(np.abs(c @ np.linalg.svd(c)[2][-1]).max())
    return np.array(dev) < tol


def _length(m):
    ij = m.line_nodes()
    return float(np.linalg.norm(m.xyz[ij[:, 1]] - m.xyz[ij[:, 0]], axis=1).sum())


def test_modifications_on_the_mapped_wall_keep_the_glass_panels_planar(tmp_path):
    def run(*args):
        r = subprocess.run(list(args), capture_output=True, text=True, cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        return r

    run("cw-grid", "tri", "-L", "11", "--rsc", "0.2", "--seed", "1", "-o", "g.txt")
    run("cw-uvmap", "g.txt", "-o", "t.txt")
    run("cw-mesh", "hex", "t.txt", "-o", "h.txt")
    run("cw-loads", "h.txt", "-o", "l.txt", "-q")
    run("cw-solve", "l.txt", "--buckling", "none", "-o", "s.txt", "-q")
    base = read_model(str(tmp_path / "h.txt"))
    n_planar = int(_planar(base).sum())
    assert n_planar >= int((base.cells["kind"] == "tri").sum())
    # inserted triangles at the most stressed nodes, adding ~8 % member length (18.5 mm
    # at the weight of 20 mm, thesis 7.5.2): every planar panel stays planar
    r = run(
        "cw-mesh",
        "insert-triangles",
        "h.txt",
        "--select-top",
        "vm:0.078",
        "--results",
        "s.txt",
        "-o",
        "i.txt",
    )
    m = read_model(str(tmp_path / "i.txt"))
    assert m.meta["space"] != "domain" and {"u", "v"} <= set(m.nodes.names)
    tri = int((m.cells["nodes"].counts == 3).sum()) - int((base.cells["nodes"].counts == 3).sum())
    assert tri > 10 and int(_planar(m).sum()) == n_planar + tri
    # the boundaries keep their nodes (the top edge its roof load and support)
    for t in ("top", "bottom", "left", "right"):
        assert int(m.has_tag(t).sum()) == int(base.has_tag(t).sum()), t
    added = _length(m) / _length(base) - 1
    assert abs(added - 0.078) < 0.01
    assert f"adding {100 * added:.1f} % member length" in r.stderr
    # doubled-up hexagons: the new member length as budgeted
    run(
        "cw-mesh",
        "double-up",
        "h.txt",
        "--select-top",
        "vm:0.24",
        "--results",
        "s.txt",
        "-o",
        "d.txt",
    )
    d = read_model(str(tmp_path / "d.txt"))
    assert abs(_length(d) / _length(base) - 1.24) < 0.05
    assert int(_planar(d).sum()) > n_planar
    for t in ("top", "bottom", "left", "right"):
        assert int(d.has_tag(t).sum()) >= int(base.has_tag(t).sum()), t
