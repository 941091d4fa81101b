"""Legacy .vtk as VTK itself reads it (the vtk wheel's vtkUnstructuredGridReader, the
reader ParaView uses): every array loads, with the model's values."""

from __future__ import annotations

import numpy as np
import pytest

from cellwall.formats._samples import results_model
from cellwall.formats.io import write_model

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def read_with_vtk(path: str):
    r = vtk.vtkUnstructuredGridReader()
    r.SetFileName(path)
    r.ReadAllScalarsOn()
    r.ReadAllVectorsOn()
    r.ReadAllFieldsOn()
    r.Update()
    return r.GetOutput()


def arrays(data) -> dict[str, np.ndarray]:
    return {
        data.GetArrayName(k): vtk_to_numpy(data.GetArray(k))
        for k in range(data.GetNumberOfArrays())
    }


def test_vtk_reads_every_array_with_the_model_values(tmp_path):
    m = results_model()
    p = str(tmp_path / "wall.vtk")
    write_model(m, p)
    grid = read_with_vtk(p)
    assert grid.GetNumberOfPoints() == len(m.nodes)
    assert grid.GetNumberOfCells() == len(m.lines) + len(m.cells)
    pd, cd = arrays(grid.GetPointData()), arrays(grid.GetCellData())
    np.testing.assert_array_equal(pd["node_id"], m.nodes["id"])
    np.testing.assert_array_equal(vtk_to_numpy(grid.GetPoints().GetData()), m.xyz)
    # one 0/1 array per boundary tag: node 10 of the sample is tagged bottom and left
    tags = [str(t).split(",") for t in m.nodes["tags"]]
    for name in ("bottom", "left"):
        want = np.array([name in t for t in tags], int)
        np.testing.assert_array_equal(pd[f"tag_{name}"], want)
    # the line cells come first, in the model's order, with their ids and stresses
    nl = len(m.lines)
    np.testing.assert_array_equal(cd["line_id"][:nl], m.lines["id"])
    st = m.tables["stresses"]
    np.testing.assert_allclose(cd["von_mises_ULS"][:nl], st["von_mises"])
    # the section legend: for each section, a 0/1 array marking its lines
    flags = {k: v for k, v in cd.items() if k.startswith("section:")}
    assert len(flags) == len(np.unique(m.lines["section"]))
    assert np.all(sum(v[:nl] for v in flags.values()) == 1)  # each line in one section
    _, counts = np.unique(m.lines["section"], return_counts=True)
    assert sorted(int(v[:nl].sum()) for v in flags.values()) == sorted(counts.tolist())
    # the displacement vectors of case ULS
    d = m.tables["displacements"]
    sel = d["case"] == "ULS"
    want = np.column_stack([d["ux"][sel], d["uy"][sel], d["uz"][sel]])
    np.testing.assert_allclose(pd["U_ULS"], want)
