"""Strain energy of a solved frame, line by line: of a static case and of a buckling mode.

For a displacement field U (nodes x 6, global axes) the energy of line i is
1/2 u_i^T k_i u_i, with u_i its end displacements in local axes and k_i its local
stiffness after end-release condensation (what the static solution assembled). Energies
of a static case are in kNm (kJ); a mode's are relative (the mode's scale is arbitrary),
so :func:`shares` divides by their sum.
"""

from __future__ import annotations

import numpy as np


def line_energies(an, displacements: np.ndarray) -> np.ndarray:
    """Strain energy (m,) of every line for nodal ``displacements`` (n, 6), global axes
    (m, rad) of the analysis ``an`` (a solved :class:`~.analysis.Analysis`)."""
    from cellwall.fe.assembly import rebuild_stiffness, to_local

    es = an.static.es
    k = rebuild_stiffness(an.static.frame, es)
    u = np.asarray(displacements, float).reshape(-1)[es.edof]  # (m, 12), global
    loc = to_local(es.R, u)
    return 0.5 * np.einsum("ei,eij,ej->e", loc, k, loc)


def case_energies(an, case: str) -> np.ndarray:
    """Strain energy (m,) in kNm of every line under ``case``."""
    return line_energies(an, an.results[case].displacements)


def mode_energies(an, case: str, mode: int = 0) -> np.ndarray:
    """Strain energy (m,) of every line in buckling mode ``mode`` (0 = first) of
    ``case``, relative (the mode's scale is arbitrary); zeros without the mode."""
    b = an.buckling.get(case)
    m = len(an.section_index)
    if b is None or len(b.factors) <= mode:
        return np.zeros(m)
    n = an.frame.n_nodes
    return line_energies(an, np.asarray(b.modes[mode]).reshape(-1, 6)[:n])


def shares(e: np.ndarray) -> np.ndarray:
    """``e`` as fractions of its sum (zeros when the sum is not positive)."""
    e = np.clip(np.nan_to_num(np.asarray(e, float)), 0.0, None)
    total = e.sum()
    return e / total if total > 0 else np.zeros_like(e)
