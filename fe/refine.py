"""Subdivision of every element (line) into k equal elements.

Used for member buckling: a line split into several elements captures the
buckling of the member itself.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .model import Frame, LoadCase

__all__ = ["RefinedFrame", "subdivide"]


@dataclass
class RefinedFrame:
    """frame: the refined Frame (original nodes first, new nodes appended);
    element_line (m*k,): original element (line) index of each new element;
    line_nodes (m, k+1): node chain of each original line, i to j."""

    frame: Frame
    element_line: np.ndarray
    line_nodes: np.ndarray


def subdivide(frame: Frame, k: int) -> RefinedFrame:
    """Split each element into ``k`` elements; loads, supports, sections,
    orientation and end releases are carried over (i-end releases on the
    first piece, j-end releases on the last). With ``node_ids`` the new
    nodes are numbered on from the largest id."""
    if k < 1:
        raise ValueError("k must be >= 1")
    n, m = frame.n_nodes, frame.n_elements
    x = frame.nodes
    e = frame.elements
    t = np.arange(1, k) / k
    inner = x[e[:, 0], None, :] * (1 - t)[None, :, None] + x[e[:, 1], None, :] * t[None, :, None]
    new_ids = n + np.arange(m * (k - 1)).reshape(m, k - 1)
    chain = np.concatenate([e[:, :1], new_ids, e[:, 1:]], axis=1)
    elems = np.stack([chain[:, :-1], chain[:, 1:]], axis=2).reshape(m * k, 2)
    nodes = np.concatenate([x, inner.reshape(-1, 3)])
    nn = len(nodes)
    line = np.repeat(np.arange(m), k)

    def rep(a):
        return None if a is None else np.repeat(a, k, axis=0)

    def pad(a, fill):
        if a is None:
            return None
        extra = np.full((nn - n,) + a.shape[1:], fill, dtype=a.dtype)
        return np.concatenate([a, extra])

    releases = None
    if frame.releases is not None:
        releases = np.zeros((m, k, 12), dtype=bool)
        releases[:, 0, :6] = frame.releases[:, :6]
        releases[:, -1, 6:] = frame.releases[:, 6:]
        releases = releases.reshape(m * k, 12)
    cases = {
        name: LoadCase(
            nodal=pad(None if c.nodal is None else np.asarray(c.nodal, float).reshape(n, 6), 0.0),
            member_uniform=rep(
                None
                if c.member_uniform is None
                else np.asarray(c.member_uniform, float).reshape(m, 3)
            ),
            member_local=c.member_local,
            gravity=c.gravity,
        )
        for name, c in frame.load_cases.items()
    }
    refined = replace(
        frame,
        nodes=nodes,
        elements=elems,
        element_section=rep(frame.element_section),
        orientation=rep(frame.orientation),
        angle_deg=rep(frame.angle_deg),
        releases=releases,
        fixed=pad(frame.fixed, False),
        springs=pad(frame.springs, 0.0),
        load_cases=cases,
        combinations=dict(frame.combinations),
        node_ids=None
        if frame.node_ids is None
        else np.concatenate([frame.node_ids, frame.node_ids.max() + 1 + np.arange(nn - n)]),
    )
    return RefinedFrame(frame=refined, element_line=line, line_nodes=chain)
