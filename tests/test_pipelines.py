"""The main job, pipelines/snhm.sh, from the shell: outputs open, failures are loud."""

from __future__ import annotations

import os
import random
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SNHM = ROOT / "pipelines" / "snhm.sh"


@pytest.fixture(scope="module")
def snhm_out(tmp_path_factory):
    here = tmp_path_factory.mktemp("snhm")
    out = here / "out"
    # as the README runs it: a relative OUTDIR
    r = subprocess.run(
        ["bash", str(SNHM), "out"], capture_output=True, text=True, timeout=900, cwd=here
    )
    assert r.returncode == 0, r.stderr
    return out, r.stderr


def test_main_job_outputs_open(snhm_out):
    import ezdxf
    import meshio
    from openpyxl import load_workbook

    from cellwall.formats.io import read_model

    out, stderr = snhm_out
    for name in (
        "0_surface.txt",
        "1_grid.txt",
        "2_triangles.txt",
        "3_wall.txt",
        "4_loaded.txt",
        "5_solved.txt",
        "6_designed.txt",
    ):
        assert (out / name).read_text().startswith("cellwall-model 1"), name
    wb = load_workbook(out / "results.xlsx", read_only=True)
    assert {"nodes", "lines", "summary", "displacements", "stresses"} <= set(wb.sheetnames)
    for dxf in ("wall.dxf", "surface.dxf", "members.dxf", "segments.dxf"):
        assert not ezdxf.readfile(out / dxf).audit().has_errors, dxf
    mesh = meshio.read(out / "wall.vtu")
    assert len(mesh.points) > 100 and "node_id" in mesh.point_data
    for png in ("pattern", "stress", "deformed", "buckling", "groups", "segments"):
        data = (out / f"{png}.png").read_bytes()
        assert data[:4] == b"\x89PNG" and len(data) > 20_000, png
    html = (out / "wall.html").read_text()
    assert "<html>" in html and "von Mises ULS" in html and "buckling mode 1" in html
    wall = read_model(str(out / "3_wall.txt"))  # cw-mesh hex kept the member vectors
    v = np.column_stack([wall.lines[c] for c in ("vx", "vy", "vz")])
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-12)
    summary = (out / "summary.md").read_text()
    assert "| uniform |" in summary and "| designed |" in summary
    assert "done" in stderr
    assert not list(out.parent.glob(".out.partial*"))


@pytest.mark.parametrize(
    "env, grid",
    [
        ({"MODEL_EXT": "cwz"}, "1_grid.cwz"),
        # auto: a grid of more nodes than CWZ_NODES (here 59 > 50) is followed by .cwz
        ({"MODEL_EXT": "auto", "CWZ_NODES": "50"}, "1_grid.txt"),
    ],
)
def test_models_between_the_steps_as_cwz(snhm_out, tmp_path, env, grid):
    # the binary carrier between the steps, the same results (its summary equal to the
    # text run's) and models that cw-convert turns into the same text
    from cellwall.formats.io import read_model

    out = tmp_path / "out"
    r = subprocess.run(
        ["bash", str(SNHM), str(out)],
        capture_output=True,
        text=True,
        env=dict(os.environ, **env),
        timeout=900,
    )
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.glob("[1-6]_*")) == sorted([
        grid, "2_triangles.cwz", "3_wall.cwz", "4_loaded.cwz", "5_solved.cwz", "6_designed.cwz",
    ])  # fmt: skip
    said = "more than CWZ_NODES=50): the models after it as .cwz" in r.stderr
    assert said == ("CWZ_NODES" in env)
    assert (out / "summary.csv").read_text() == (snhm_out[0] / "summary.csv").read_text()
    a = read_model(str(out / "6_designed.cwz"))
    b = read_model(str(snhm_out[0] / "6_designed.txt"))
    assert a.tables.keys() == b.tables.keys()
    for name in a.tables:
        for c in a.tables[name].names:
            x, y = a.tables[name][c], b.tables[name][c]
            if isinstance(x, np.ndarray) and x.dtype.kind == "f":
                np.testing.assert_array_equal(x, y, err_msg=f"{name}.{c}")


@pytest.mark.parametrize(
    "env, said",
    [
        ({"MODEL_EXT": "vtu"}, "MODEL_EXT must be txt, cwz or auto, not 'vtu'"),
        ({"CWZ_NODES": "5k"}, "CWZ_NODES must be a whole number of nodes, not '5k'"),
    ],
)
def test_an_unknown_model_extension_is_refused(tmp_path, env, said):
    r = subprocess.run(
        ["bash", str(SNHM), str(tmp_path / "o")],
        capture_output=True,
        text=True,
        env=dict(os.environ, **env),
    )
    assert r.returncode == 2 and said in r.stderr
    assert not (tmp_path / "o").exists()


def test_a_failing_step_is_named_and_leaves_no_results(tmp_path):
    out = tmp_path / "bad"
    env = dict(os.environ, L="-5")
    r = subprocess.run(
        ["bash", str(SNHM), str(out)], capture_output=True, text=True, env=env, timeout=300
    )
    assert r.returncode != 0
    assert "step 'grid' failed" in r.stderr
    assert not out.exists()
    assert not list(tmp_path.glob(".bad.partial*"))


def test_a_failure_keeps_an_earlier_complete_result(tmp_path):
    out = tmp_path / "res"
    out.mkdir()
    (out / "summary.md").write_text("earlier run")
    env = dict(os.environ, L="-5")
    r = subprocess.run(["bash", str(SNHM), str(out)], capture_output=True, text=True, env=env)
    assert r.returncode != 0
    assert (out / "summary.md").read_text() == "earlier run"


def _cw_processes(folder: str) -> list[str]:
    """Command lines of running processes working in ``folder`` (orphans of a run)."""
    out = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            cwd = os.readlink(p / "cwd")
            cmd = (p / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if cwd.startswith(folder):
            out.append(cmd)
    return out


# SIGTERM at fixed instants (during the loft, the grid, the analysis, ...) and SIGINT, as
# Ctrl-C sends it, at instants drawn with a fixed seed from the whole run (about 15 s)
_RANDOM = random.Random(20261216)
KILLS = [("TERM", d) for d in (0.3, 1.5, 4.0, 8.0)] + [
    ("INT", round(_RANDOM.uniform(0.1, 15.0), 2)) for _ in range(2)
]


@pytest.mark.slow
@pytest.mark.parametrize("sig, delay", KILLS)
def test_a_killed_run_keeps_the_earlier_result_and_leaves_no_debris(tmp_path, sig, delay):
    """A signal at an instant of a run: the earlier complete result stays whole at its name,
    no side folder, no orphan step."""
    import signal
    import time

    out = tmp_path / "res"
    out.mkdir()
    (out / "summary.md").write_text("earlier run")
    env = dict(os.environ)
    p = subprocess.Popen(
        ["bash", str(SNHM), str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env
    )
    time.sleep(delay)
    p.send_signal(getattr(signal, f"SIG{sig}"))
    try:
        p.wait(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        raise
    done = p.returncode == 0  # finished before the signal: the new result is in place
    assert (out / "summary.md").exists()
    if not done:
        assert p.returncode == 128 + getattr(signal, f"SIG{sig}"), p.stderr.read()
        assert (out / "summary.md").read_text() == "earlier run"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["res"]
    time.sleep(0.5)
    assert _cw_processes(str(tmp_path)) == []


def test_freecad_finds_every_cell_of_the_main_wall(snhm_out, tmp_path):
    """``cw-convert 6_designed.txt -o ids.dxf`` imported by FreeCAD: every cell."""
    import sys

    from cellwall.formats.io import read_model

    from .formats.cad_readers import closed_chains, freecad_layers

    out, _ = snhm_out
    dxf = tmp_path / "ids.dxf"
    r = subprocess.run(
        [sys.executable, "-m", "cellwall.tools.convert", str(out / "6_designed.txt"), "-o", dxf],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    layers = freecad_layers(dxf, tmp_path)
    if layers is None:
        pytest.skip("FreeCAD (freecadcmd) is not installed")
    model = read_model(str(out / "6_designed.txt"))
    chains = closed_chains(layers["CELLS_OUTLINE"]["edges"], tol=1e-6)
    assert len(chains) == len(model.cells) > 100
    xyz = model.xyz
    for k, ids in enumerate(model.cells["nodes"].tolists()):
        np.testing.assert_allclose(
            chains[k] / 1000, xyz[model.node_index(np.array(ids))], atol=1e-9
        )


WORKBOOKS = {  # each workbook of the main job, with headers that must carry their unit
    "segments.xlsx": {"segments": ["x1 [m]", "bottom [m]", "area [m2]"]},
    "loads.xlsx": {"load totals": ["Fx [kN]", "Fz [kN]"]},
    "results.xlsx": {
        "nodes": ["x [m]", "y [m]", "z [m]"],
        "displacements": ["ux [m]", "rx [rad]"],
        "forces": ["N [kN]", "My [kNm]"],
        "stresses": ["von_mises [MPa]"],
        "summary": ["applied_fx [kN]", "max_u [m]", "max_von_mises [MPa]", "steel_t [t]"],
    },
    "members.xlsx": {"groups": ["t [mm]", "steel [t]", "max_von_mises [MPa]"]},
    "quality.xlsx": {"quality": ["measure", "value", "unit"], "cells": ["min_angle [deg]"]},
}
ALLOWED_TEXT = {"total", "above", "inf", "-inf"}  # text in number columns, on purpose


@pytest.mark.slow
def test_workbooks_open_in_libreoffice(snhm_out, tmp_path):
    """Every workbook of the main job, opened and re-saved by LibreOffice: fitted widths,
    numbers as numbers, units in the headers, no 'nan' text; and the re-saved results
    workbook still reads as a model."""
    import re
    import shutil

    import numpy as np
    from openpyxl import load_workbook

    from cellwall.formats.io import read_model

    soffice = shutil.which("soffice") or shutil.which("libreoffice")
    if soffice is None:
        pytest.skip("LibreOffice is not installed (apt-get install libreoffice-calc-nogui)")
    out, _ = snhm_out
    books = sorted(out.glob("*.xlsx"))
    assert {b.name for b in books} == set(WORKBOOKS)
    lo = tmp_path / "lo"
    r = subprocess.run(
        [soffice, f"-env:UserInstallation=file://{tmp_path}/profile", "--headless"]
        + ["--convert-to", "xlsx:Calc MS Excel 2007 XML", "--outdir", str(lo)]
        + [str(b) for b in books],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    head_style = re.compile(r"^[A-Za-z0-9_]+( \[[A-Za-z0-9/]+\])?$")
    for book in books:
        ours = load_workbook(book)
        wb = load_workbook(lo / book.name)  # as LibreOffice saved it
        assert wb.sheetnames == ours.sheetnames, book.name
        for name in WORKBOOKS[book.name]:
            head = [c.value for c in wb[name][1]]
            assert set(WORKBOOKS[book.name][name]) <= set(head), (book.name, name, head)
        for ws in wb:
            assert ours[ws.title].freeze_panes == "A2", (book.name, ws.title)
            assert len(ours[ws.title].tables) == 1, (book.name, ws.title)
            rows = list(ws.iter_rows())
            head = [c.value for c in rows[0]]
            widths = {}  # LibreOffice groups equal neighbours: <col min=2 max=4 ...>
            for d in ws.column_dimensions.values():
                for c in range(d.min, d.max + 1):
                    widths[c] = d.width
            for k, h in enumerate(head):
                where = (book.name, ws.title, h)
                assert isinstance(h, str) and head_style.match(h), where
                width = widths.get(k + 1, 0)
                assert width >= len(h), (*where, width)  # fitted, not the default 8.43
                cells = [row[k] for row in rows[1:] if k < len(row)]
                texts = [c.value for c in cells if isinstance(c.value, str)]
                assert not {t.strip().lower() for t in texts} & {"nan", "none", "null"}, where
                if "[" in h and h.split(" [")[0] not in ("criterion",):
                    assert set(texts) <= ALLOWED_TEXT, (*where, texts[:3])
                    numbers = [c for c in cells if isinstance(c.value, int | float)]
                    assert numbers and all(c.data_type == "n" for c in numbers), where
                    text_width = max((len(str(round(c.value, 3))) for c in numbers), default=0)
                    assert width >= min(text_width, 20), (*where, width)
    m = read_model(str(out / "5_solved.txt"))
    back = read_model(str(lo / "results.xlsx"))
    assert list(back.tables) == list(m.tables)
    np.testing.assert_allclose(back.xyz, m.xyz, rtol=1e-14, atol=1e-14)
    assert back.lines["section"].tolist() == m.lines["section"].tolist()
    assert np.array_equal(back.tables["supports"]["dofs"], m.tables["supports"]["dofs"])
