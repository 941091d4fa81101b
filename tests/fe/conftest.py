"""Shared model builders for the cellwall.fe tests."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from cellwall.fe import Frame, rhs

E = 210e6  # kN/m2
G = E / 2.6


def line_nodes(start, end, n):
    """n+1 equally spaced nodes from start to end and the n elements between them."""
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    nodes = np.asarray(start, float) * (1 - t) + np.asarray(end, float) * t
    elements = np.c_[np.arange(n), np.arange(1, n + 1)]
    return nodes, elements


def line_frame(start, end, n, section=None, **kw) -> Frame:
    nodes, elements = line_nodes(start, end, n)
    kw.setdefault("fixed", np.zeros((n + 1, 6), bool))
    return Frame(nodes, elements, section if section is not None else rhs(0.4, 0.012, 0.2), **kw)


def rel(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.fixture
def h():
    """Helper namespace: line_nodes, line_frame, rel, E, G (tests import nothing from here)."""
    return SimpleNamespace(line_nodes=line_nodes, line_frame=line_frame, rel=rel, E=E, G=G)


@pytest.fixture
def section():
    """Unequal RHS 400 x 200 x 12 (D along local z, B along local y)."""
    return rhs(0.4, 0.012, 0.2)
