"""Exceptions raised by the frame solver."""

from __future__ import annotations

__all__ = [
    "UnstableModelError",
    "SolverMemoryError",
    "BucklingError",
    "NearMechanismWarning",
    "LargeDisplacementWarning",
]

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")


class UnstableModelError(RuntimeError):
    """The stiffness matrix is singular: a mechanism or an unsupported part.

    Attributes: ``nodes`` (0-based node indices) and ``dofs`` (list of
    (node, dof) with dof 0..5 = ux, uy, uz, rx, ry, rz) that were identified;
    ``node_ids`` the same nodes by the frame's node ids. The message names
    nodes by id (``Frame.node_ids``, default the indices).
    """

    def __init__(self, message: str, nodes=(), dofs=(), node_ids=None):
        super().__init__(message)
        self.nodes = list(nodes)
        self.dofs = list(dofs)
        self.node_ids = list(self.nodes if node_ids is None else node_ids)


class NearMechanismWarning(UserWarning):
    """The stiffness is nearly singular (a pivot ratio or condition estimate above
    the warning threshold): a mechanism braced only by very weak springs or
    members. The message names the weakest nodes and DOFs by id."""


class LargeDisplacementWarning(UserWarning):
    """A displacement exceeds the sanity bound relative to the model size."""


class BucklingError(ValueError):
    """A buckling analysis that cannot be done: no compression and no bending
    in the chosen case, no positive factor, or an eigensolver that failed
    after its retries."""


class SolverMemoryError(MemoryError):
    """The model is too large for the available memory with this backend."""


def describe_dofs(dofs, limit: int = 20, ids=None) -> str:
    """'node 3 rx, node 7 uz, ...' for (node, dof) pairs (0-based node indices),
    naming the nodes by ``ids[node]`` when ids are given."""
    items = [
        f"node {int(n) if ids is None else int(ids[int(n)])} {DOF_NAMES[int(d)]}"
        for n, d in list(dofs)[:limit]
    ]
    more = len(dofs) - limit
    return ", ".join(items) + (f" (+{more} more)" if more > 0 else "")
