"""Small wall models with loads that can be checked by hand."""

from __future__ import annotations

import numpy as np

from cellwall.formats.model import Model, add_tag


def flat_wall(width: float = 10.0, height: float = 4.0, nx: int = 5, nz: int = 2) -> Model:
    """A flat wall in the x-z plane (y = 0): a grid of nx x nz rectangular cells.

    Nodes on z = 0 are tagged bottom, on z = height top, on x = 0 left, x = width right.
    Cells run counter-clockwise seen from +y, so their normals point to +y.
    """
    xs = np.linspace(0, width, nx + 1)
    zs = np.linspace(0, height, nz + 1)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    xyz = np.column_stack([X.ravel(), np.zeros(X.size), Z.ravel()])
    idx = np.arange(X.size).reshape(nx + 1, nz + 1)
    ids = idx.ravel() + 1
    h = np.column_stack([idx[:-1, :].ravel(), idx[1:, :].ravel()])
    v = np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()])
    lines = ids[np.vstack([h, v])]
    quads = np.column_stack(
        [idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()]
    )
    tags = np.full(len(ids), "", dtype=object).astype(str)
    x, z = xyz[:, 0], xyz[:, 2]
    for name, mask in (
        ("bottom", z == 0),
        ("top", z == height),
        ("left", x == 0),
        ("right", x == width),
    ):
        tags = add_tag(tags, mask, name)
    m = Model.from_arrays(ids, xyz, lines, cells=ids[quads], tags=tags)
    m.meta["space"] = "3d"
    return m
