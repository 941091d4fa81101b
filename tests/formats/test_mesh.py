"""VTU / VTK through meshio: what ParaView sees, and what reads back."""

from __future__ import annotations

from urllib.parse import unquote

import meshio
import numpy as np
import pytest

from cellwall.formats._samples import (
    grid_model,
    model_differences,
    results_model,
    table_differences,
    tagged_model,
)
from cellwall.formats.errors import InputError
from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model, Table

from . import cli_round_trip

GEOMETRY = ("nodes", "lines", "cells")
RESULTS = ("displacements", "reactions", "modes")


def normalised_tags(tags) -> list[set[str]]:
    return [set(filter(None, t.split(","))) for t in np.asarray(tags, str).tolist()]


@pytest.mark.parametrize("ext", ["vtu", "vtk"])
@pytest.mark.parametrize(
    "make", [Model, tagged_model, results_model], ids=["empty", "tagged", "results"]
)
def test_round_trip(tmp_path, make, ext):
    m = make()
    p = str(tmp_path / f"m.{ext}")
    write_model(m, p)
    back = read_model(p)
    assert model_differences(m, back, [t for t in (*GEOMETRY, *RESULTS) if t in m.tables]) == []


def test_stresses_carry_the_largest_value_per_line(tmp_path):
    m = results_model()
    st = m.tables["stresses"].copy()
    # a second station on line 3 with a larger value, and one on line 5 with a smaller
    st2 = {k: np.concatenate([st[k], st[k][[2, 4]]]) for k in st.names}
    st2["von_mises"][-2:] = [st["von_mises"][2] + 50.0, st["von_mises"][4] - 5.0]
    m.tables["stresses"].columns = st2
    p = str(tmp_path / "m.vtu")
    write_model(m, p)
    back = read_model(p).tables["stresses"]
    expect = st["von_mises"].copy()
    expect[2] += 50.0
    assert back["line"].tolist() == st["line"].tolist()
    np.testing.assert_array_equal(back["von_mises"], expect)


def test_what_paraview_sees(tmp_path):
    m = results_model()
    m.nodes["nx"], m.nodes["ny"], m.nodes["nz"] = np.zeros(9), np.ones(9), np.zeros(9)
    p = str(tmp_path / "m.vtu")
    write_model(m, p)
    mesh = meshio.read(p)
    np.testing.assert_array_equal(mesh.points, m.xyz)
    assert [(b.type, len(b.data)) for b in mesh.cells] == [
        ("line", 8),
        ("triangle", 1),
        ("quad", 3),
        ("polygon", 1),
        ("polygon", 1),
        ("polygon", 1),
    ]
    pd = mesh.point_data
    assert pd["node_id"].tolist() == [10, 11, 12, 20, 21, 22, 31, 30, 99]
    assert pd["tag_bottom"].tolist() == [1, 1, 1, 0, 0, 0, 0, 0, 0]
    assert pd["tag_top"].tolist() == [0, 0, 0, 0, 0, 0, 1, 1, 0]
    assert pd["tag_é-ü"].tolist() == [0, 0, 0, 0, 0, 0, 0, 1, 0]
    assert pd["normal"].tolist() == [[0.0, 1.0, 0.0]] * 9
    d = m.tables["displacements"]
    uls = np.asarray(d["case"]) == "ULS"
    np.testing.assert_array_equal(
        pd["U_ULS"], np.column_stack([d["ux"][uls], d["uy"][uls], d["uz"][uls]])
    )
    assert "U_SLS%201" in pd and "R_SLS%201" in pd  # names escaped like native strings
    f = pd["F_ULS"]
    assert np.isnan(f[3:]).all() and np.isfinite(f[:3]).all()
    assert "mode1_ULS" in pd and "mode1_rot_ULS" in pd
    cd = mesh.cell_data
    assert cd["line_id"][0].tolist() == [1, 2, 3, 4, 5, 6, 7, 8]
    assert cd["cell_id"][1].tolist() == [50] and cd["cell_id"][2].tolist() == [3, 1, 2]
    np.testing.assert_array_equal(cd["von_mises_ULS"][0], m.tables["stresses"]["von_mises"])
    assert cd["line_id"][1].tolist() == [-1]
    # the legend of the section index is VTU field data
    legend = {int(v[0]): k[8:] for k, v in mesh.field_data.items() if k.startswith("section:")}
    shown = [unquote(legend[k]) for k in cd["section"][0].tolist()]
    assert shown == [s or "-" for s in m.lines["section"].tolist()]  # '' is shown as '-'
    assert "section:RHS%20200x100" in mesh.field_data
    back = read_model(p)
    assert back.nodes["ny"].tolist() == [1.0] * 9


@pytest.mark.parametrize("ext", ["vtu", "vtk"])
def test_line_orientation_vectors(tmp_path, ext):
    m = tagged_model()
    rng = np.random.default_rng(1)
    for c in ("vx", "vy", "vz"):
        m.lines[c] = rng.normal(size=len(m.lines))
    p = str(tmp_path / f"m.{ext}")
    write_model(m, p)
    mesh = meshio.read(p)
    np.testing.assert_array_equal(
        mesh.cell_data["orientation"][0],
        np.column_stack([m.lines["vx"], m.lines["vy"], m.lines["vz"]]),
    )
    assert model_differences(m, read_model(p), ["lines"]) == []


def test_round_trip_100k_nodes(tmp_path):
    m = grid_model(250, 400)
    p = str(tmp_path / "big.vtu")
    write_model(m, p)
    back = read_model(p)
    assert model_differences(m, back, ["lines", "cells"]) == []
    no_tags = [c for c in m.nodes.names if c != "tags"]

    def untagged(model):
        return Table({c: model.nodes[c] for c in no_tags})

    assert table_differences(untagged(m), untagged(back), "nodes") == []
    assert normalised_tags(back.nodes["tags"]) == normalised_tags(m.nodes["tags"])


def test_tags_come_back_in_first_appearance_order(tmp_path):
    m = Model.from_arrays([1, 2, 3], np.eye(3), tags=["top,left", "left,top", "left"])
    p = str(tmp_path / "m.vtu")
    write_model(m, p)
    assert read_model(p).nodes["tags"].tolist() == ["top,left", "top,left", "left"]


def test_mesh_from_another_program(tmp_path):
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    mesh = meshio.Mesh(pts, [("triangle", [[0, 1, 2], [0, 2, 3]]), ("line", [[0, 1]])])
    p = str(tmp_path / "other.vtu")
    mesh.write(p)
    m = read_model(p)
    assert m.nodes["id"].tolist() == [1, 2, 3, 4]
    assert m.nodes["z"].tolist() == [0.0] * 4
    assert m.cells["nodes"].tolists() == [[1, 2, 3], [1, 3, 4]]
    assert m.lines["id"].tolist() == [1] and m.lines["section"].tolist() == ["-"]


def test_volume_cells_are_refused(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    p = str(tmp_path / "tet.vtu")
    meshio.Mesh(pts, [("tetra", [[0, 1, 2, 3]])]).write(p)
    with pytest.raises(InputError, match="tetra"):
        read_model(p)


@pytest.mark.parametrize(
    "ext,data",
    [
        ("vtu", b'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid">\n<Unstr'),
        ("vtu", b"\x89PNG\r\n\x1a\n"),
        (
            "vtk",
            b"# vtk DataFile Version 4.2\nbroken\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS x\n",
        ),
        ("vtk", b"solid cube\n"),
    ],
)
def test_broken_mesh_files(tmp_path, ext, data):
    p = tmp_path / f"bad.{ext}"
    p.write_bytes(data)
    with pytest.raises(InputError) as e:
        read_model(str(p))
    assert str(e.value).startswith(str(p))
    assert "\n" not in str(e.value)


def test_cli_round_trip(tmp_path):
    m = results_model()
    back = cli_round_trip(tmp_path, m, "m.vtu")
    assert meshio.read(tmp_path / "m.vtu").points.shape == (9, 3)
    assert model_differences(m, back, [*GEOMETRY, *RESULTS]) == []
