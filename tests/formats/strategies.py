"""Hypothesis strategies shared by the carriers' round-trip properties."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from cellwall.formats.model import Model, Ragged

INT64 = st.integers(-(2**63), 2**63 - 1)


@st.composite
def frames(draw, text, tags, coord, max_nodes: int = 8) -> Model:
    """A valid model of nodes (unique 64-bit ids, ``coord`` y z, distinct x so that no
    line has zero length, ``tags``), lines (sections from a few ``text`` values, so that
    they repeat) and cells of 3 or more distinct vertices."""
    n = draw(st.integers(1, max_nodes))
    ids = draw(st.lists(INT64, min_size=n, max_size=n, unique=True))
    x = [k + draw(st.floats(0, 0.49)) for k in range(n)]  # x = k + [0, 0.5)
    xyz = [(x[k], draw(coord), draw(coord)) for k in range(n)]
    node_tags = draw(st.lists(tags, min_size=n, max_size=n))
    pairs = [(a, b) for a in range(n) for b in range(n) if a != b]
    ends = draw(st.lists(st.sampled_from(pairs), max_size=8)) if pairs else []
    lids = draw(st.lists(INT64, min_size=len(ends), max_size=len(ends), unique=True))
    pool = draw(st.lists(text, min_size=1, max_size=3))  # few values: repeats
    section = [draw(st.sampled_from(pool)) for _ in ends]
    cells = []
    if n >= 3:
        for _ in range(draw(st.integers(0, 4))):
            k = draw(st.integers(3, n))
            cells.append(draw(st.permutations(range(n)))[:k])
    cids = draw(st.lists(INT64, min_size=len(cells), max_size=len(cells), unique=True))
    node_ids = np.array(ids, dtype=np.int64)
    return Model.from_arrays(
        node_ids,
        xyz,
        lines=node_ids[np.array(ends, dtype=np.int64).reshape(-1, 2)],
        line_ids=lids,
        cells=Ragged.from_lists([node_ids[c] for c in cells]),
        cell_ids=cids,
        tags=np.array(node_tags, dtype=str),
        section=np.array(section, dtype=str),
    )
