"""Materials per section: stiffness and self-weight follow each section's material.

Cantilever tip deflection P L^3 / (3 E I) (Euler-Bernoulli); self-weight
A L rho g / 1000 [kN]."""

from dataclasses import replace

import numpy as np
import pytest

from cellwall.fe import Frame, LoadCase, Material, rhs, solve_static

L = 4.0


def two_cantilevers(mat_a, mat_b):
    sa = replace(rhs(0.3, 0.01), material=mat_a, name="a")
    sb = replace(rhs(0.3, 0.01), material=mat_b, name="b")
    nodes = np.array([[0, 0, 0], [L, 0, 0], [0, 5, 0], [L, 5, 0]], float)
    fixed = np.zeros((4, 6), bool)
    fixed[[0, 2]] = True
    P = np.zeros((4, 6))
    P[[1, 3], 2] = -10.0
    cases = {"P": LoadCase(nodal=P), "G": LoadCase(gravity=(0, 0, -1))}
    return Frame(
        nodes, [[0, 1], [2, 3]], [sa, sb], element_section=[0, 1], fixed=fixed, load_cases=cases
    )


def test_each_section_uses_its_material():
    alu = Material(E=70e6, G=26e6, density=2700.0, name="alu")
    steel = Material(E=200e6, G=77e6, density=7850.0, name="steel")
    fr = two_cantilevers(alu, steel)
    r = solve_static(fr)
    sec = fr.sections[0]
    for node, m in ((1, alu), (3, steel)):
        assert r["P"].displacements[node, 2] == pytest.approx(
            -10.0 * L**3 / (3 * m.E * sec.Iy), rel=1e-9
        )
    g = r["G"].reactions[:, 2]
    assert g[0] == pytest.approx(sec.A * L * 2700 * 9.81 / 1000, rel=1e-12)
    assert g[2] == pytest.approx(sec.A * L * 7850 * 9.81 / 1000, rel=1e-12)


def test_sections_without_material_take_the_frame_material():
    fr = two_cantilevers(None, None)
    fr.material = Material(E=200e6)
    u = solve_static(fr)["P"].displacements[1, 2]
    assert u == pytest.approx(-10.0 * L**3 / (3 * 200e6 * fr.sections[0].Iy), rel=1e-9)
