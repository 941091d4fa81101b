"""Lattice-wall benchmark models: a triangulated lattice on a doubly curved
wall surface with the thesis' support conditions and two load cases."""

from __future__ import annotations

import numpy as np

from cellwall.fe import Frame, LoadCase, rhs


def lattice_wall(n_nodes: int, seed: int = 0) -> Frame:
    """About ``n_nodes`` nodes and 3 n_nodes members (triangulated grid).

    Surface: a 160 m long curved wall, 33 m high (thesis 7.5), bulging with
    height; bottom row fixed (foundation), side edges and top row restrained
    in X and Y (underground sides, roof). Load cases: L1 self-weight; L2 wind
    (1 kN per node, radial) plus 2 kN/m vertical on every member.
    Combination ULS = 1.2 L1 + 1.35 L2.
    """
    rng = np.random.default_rng(seed)
    aspect = 160.0 / 33.0
    nv = max(3, int(round(np.sqrt(n_nodes / aspect))))
    nu = max(3, int(round(n_nodes / nv)))
    radius = 160.0 / 2.0
    th = np.linspace(0.0, 2.0, nu)  # 2 rad of arc = 160 m
    v = np.linspace(0.0, 1.0, nv)
    T, V = np.meshgrid(th, v, indexing="ij")
    du = (th[1] - th[0]) * radius
    r = radius * (1.0 + 0.05 * np.sin(np.pi * V))
    x = np.c_[(r * np.cos(T)).ravel(), (r * np.sin(T)).ravel(), (33.0 * V).ravel()]
    x += rng.uniform(-0.15, 0.15, x.shape) * du
    idx = np.arange(nu * nv).reshape(nu, nv)
    a, b = idx[:-1, :-1].ravel(), idx[1:, 1:].ravel()
    elements = np.vstack(
        [
            np.c_[idx[:-1, :].ravel(), idx[1:, :].ravel()],
            np.c_[idx[:, :-1].ravel(), idx[:, 1:].ravel()],
            np.c_[a, b],
        ]
    )
    n = len(x)
    fixed = np.zeros((n, 6), bool)
    fixed[idx[:, 0]] = True
    for edge in (idx[0, 1:], idx[-1, 1:], idx[1:-1, -1]):
        fixed[edge, 0] = fixed[edge, 1] = True
    radial = np.zeros((n, 6))
    radial[:, :2] = np.c_[np.cos(T).ravel(), np.sin(T).ravel()] * -1.0
    w = np.zeros((len(elements), 3))
    w[:, 2] = -2.0
    cases = {
        "L1": LoadCase(gravity=(0.0, 0.0, -1.0)),
        "L2": LoadCase(nodal=radial, member_uniform=w),
    }
    return Frame(
        x,
        elements,
        rhs(0.6, 0.02),
        fixed=fixed,
        load_cases=cases,
        combinations={"ULS": {"L1": 1.2, "L2": 1.35}},
    )
