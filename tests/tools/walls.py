"""Small wall models with loads that can be checked by hand."""

from __future__ import annotations

import numpy as np

from cellwall.formats.model import Model, add_tag


def _grid_wall(xyz: np.ndarray, nu: int, nz: int, height: float) -> Model:
    """The (nu + 1) x (nz + 1) nodes ``xyz`` (column-major along u) as a wall of quad
    cells: z = 0 tagged bottom, z = height top, the first column left, the last right."""
    idx = np.arange(len(xyz)).reshape(nu + 1, nz + 1)
    ids = idx.ravel() + 1
    h = np.column_stack([idx[:-1, :].ravel(), idx[1:, :].ravel()])
    v = np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()])
    lines = ids[np.vstack([h, v])]
    quads = np.column_stack(
        [idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()]
    )
    tags = np.full(len(ids), "", dtype=object).astype(str)
    col = np.repeat(np.arange(nu + 1), nz + 1)
    z = xyz[:, 2]
    for name, mask in (
        ("bottom", z == 0),
        ("top", z == height),
        ("left", col == 0),
        ("right", col == nu),
    ):
        tags = add_tag(tags, mask, name)
    m = Model.from_arrays(ids, xyz, lines, cells=ids[quads], tags=tags)
    m.meta["space"] = "3d"
    return m


def flat_wall(width: float = 10.0, height: float = 4.0, nx: int = 5, nz: int = 2) -> Model:
    """A flat wall in the x-z plane (y = 0): a grid of nx x nz rectangular cells.

    Nodes on z = 0 are tagged bottom, on z = height top, on x = 0 left, x = width right.
    Cells run counter-clockwise seen from +y, so their normals point to +y.
    """
    xs = np.linspace(0, width, nx + 1)
    zs = np.linspace(0, height, nz + 1)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    xyz = np.column_stack([X.ravel(), np.zeros(X.size), Z.ravel()])
    return _grid_wall(xyz, nx, nz, height)


def c_wall(
    radius: float = 20.0, opening: float = 45.0, height: float = 4.0, n: int = 108, nz: int = 2
) -> Model:
    """A C-shaped wall in plan: a vertical circular arc about the z axis from ``opening``
    to 360 - ``opening`` degrees (the opening, 2 x ``opening`` wide, looks to +x), of n x nz
    quadrilateral cells with the nodes on the circle. The first column is tagged left, the
    last right, z = 0 bottom and z = height top."""
    a = np.radians(np.linspace(opening, 360.0 - opening, n + 1))
    zs = np.linspace(0, height, nz + 1)
    A, Z = np.meshgrid(a, zs, indexing="ij")
    xyz = np.column_stack([radius * np.cos(A.ravel()), radius * np.sin(A.ravel()), Z.ravel()])
    return _grid_wall(xyz, n, nz, height)


def solved_flat_wall(folder, provenance: tuple[str, ...] = ()):
    """A 10 x 4 m flat wall loaded by the thesis's rules (roof span 20 m), supported at its
    base and solved by cw-solve: the path of the solved model in ``folder``."""
    import subprocess

    from cellwall.formats.native import dumps
    from cellwall.tools.design import loads as L
    from cellwall.tools.design.analysis import prepare_supports

    m = flat_wall(10, 4, 5, 2)
    m.provenance += list(provenance)
    L.generate(m, (np.array([0.0, 10.0]), np.array([20.0, 20.0])), L.LoadSettings(), "law")
    prepare_supports(m, None)
    src, out = folder / "wall.txt", folder / "solved.txt"
    src.write_text(dumps(m))
    r = subprocess.run(["cw-solve", str(src), "-o", str(out), "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return out
