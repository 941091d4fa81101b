"""Shared fixtures: small models built from first principles."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

from cellwall.formats.model import Model

# Property tests: a bounded profile under CI (CI set), hypothesis' default otherwise.
settings.register_profile(
    "ci", max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture
def square_model() -> Model:
    """A 4 x 3 m rectangle: 4 nodes, 4 lines, one cell, tags on the boundary."""
    return Model.from_arrays(
        [1, 2, 3, 4],
        [[0, 0, 0], [4, 0, 0], [4, 0, 3], [0, 0, 3]],
        lines=[[1, 2], [2, 3], [3, 4], [4, 1]],
        cells=[[1, 2, 3, 4]],
        tags=["bottom,left", "bottom,right", "top,right", "top,left"],
        section=["RHS600x20", "RHS600x20", "RHS600x20", "RHS600x20"],
    )


def lattice(nx: int, ny: int, seed: int = 0) -> Model:
    """A perturbed nx x ny node lattice on a cylinder, with lines and quad cells."""
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    theta = i.ravel() / max(nx - 1, 1) * np.pi
    z = j.ravel() * 2.0 + rng.uniform(-0.1, 0.1, nx * ny)
    xyz = np.column_stack([30 * np.cos(theta), 30 * np.sin(theta), z])
    ids = np.arange(1, nx * ny + 1) * 3  # non-contiguous ids
    idx = np.arange(nx * ny).reshape(nx, ny)
    h = np.column_stack([idx[:-1, :].ravel(), idx[1:, :].ravel()])
    v = np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()])
    lines = ids[np.vstack([h, v])]
    quads = np.column_stack(
        [idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()]
    )
    tags = np.where(j.ravel() == 0, "bottom", np.where(j.ravel() == ny - 1, "top", ""))
    return Model.from_arrays(ids, xyz, lines, cells=ids[quads], tags=tags)


@pytest.fixture
def lattice_model() -> Model:
    return lattice(20, 10)
