"""Exceptions raised by the frame solver."""

from __future__ import annotations

__all__ = ["UnstableModelError", "SolverMemoryError", "BucklingError"]

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")


class UnstableModelError(RuntimeError):
    """The stiffness matrix is singular: a mechanism or an unsupported part.

    Attributes: ``nodes`` (0-based node indices) and ``dofs`` (list of
    (node, dof) with dof 0..5 = ux, uy, uz, rx, ry, rz) that were identified.
    """

    def __init__(self, message: str, nodes=(), dofs=()):
        super().__init__(message)
        self.nodes = list(nodes)
        self.dofs = list(dofs)


class BucklingError(ValueError):
    """A buckling analysis that cannot be done: no compression and no bending
    in the chosen case, no positive factor, or an eigensolver that failed
    after its retries."""


class SolverMemoryError(MemoryError):
    """The model is too large for the available memory with this backend."""


def describe_dofs(dofs, limit: int = 20) -> str:
    """'node 3 rx, node 7 uz, ...' for (node, dof) pairs (0-based)."""
    items = [f"node {int(n)} {DOF_NAMES[int(d)]}" for n, d in list(dofs)[:limit]]
    more = len(dofs) - limit
    return ", ".join(items) + (f" (+{more} more)" if more > 0 else "")
