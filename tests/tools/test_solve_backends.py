"""cw-solve --backend: every listed factorisation gives the closed-form cantilever."""

from __future__ import annotations

import pytest

from cellwall.formats.native import dumps, loads

from .test_solve import cantilever, run


@pytest.mark.parametrize("backend", ["multifrontal", "superlu"])
def test_backend_option_solves_the_cantilever(backend):
    # Timoshenko & Gere, Mechanics of Materials: cantilever tip load, delta = P L^3 / (3 E I)
    P, H, D, t = 10.0, 5.0, 0.3, 0.01
    args = ["-", "-v", "--D", str(D), "--t", str(t), "--buckling", "none", "--backend", backend]
    r = run(args, dumps(cantilever(P=P, H=H)))
    assert r.returncode == 0, r.stderr
    assert f"factorisation {backend}" in r.stderr
    d = loads(r.stdout).tables["displacements"]
    tip = d["ux"][(d["case"] == "P") & (d["node"] == 9)][0]
    I = (D**4 - (D - 2 * t) ** 4) / 12  # noqa: E741
    assert tip == pytest.approx(P * H**3 / (3 * 210e6 * I), rel=1e-9)


def test_unknown_backend_is_refused():
    r = run(["-", "--backend", "umfpack"], dumps(cantilever()))
    assert r.returncode == 2
    assert "error" in r.stderr and "Traceback" not in r.stderr
