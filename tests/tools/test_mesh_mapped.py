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
