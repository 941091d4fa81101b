"""cellwall.fe: linear 3D beam-frame analysis (statics, buckling, RHS stresses).

Units throughout: m, kN, kNm, kN/m2; stresses reported in MPa.
``import cellwall.fe`` imports numpy only; scipy is loaded when solving.
"""

from .axes import GeometryError, local_axes
from .buckling import BucklingResult, RepeatedFactorWarning, linear_buckling
from .elements import (
    geometric_stiffness,
    geometric_stiffness_full,
    local_stiffness,
    uniform_load_vector,
)
from .errors import BucklingError, SolverMemoryError, UnstableModelError
from .model import Frame, LoadCase
from .refine import RefinedFrame, subdivide
from .second_order import SecondOrderError, SecondOrderResult, mode_imperfection, second_order
from .sections import STEEL, Material, Section, generic_section, rhs
from .solvers import available_backends
from .static import CaseResult, LinearStatic, StaticResults, internal_forces, solve_static
from .stresses import POINT_SIGNS, StressResult, von_mises

__all__ = [
    "BucklingError",
    "BucklingResult",
    "CaseResult",
    "Frame",
    "GeometryError",
    "LinearStatic",
    "LoadCase",
    "Material",
    "POINT_SIGNS",
    "RefinedFrame",
    "RepeatedFactorWarning",
    "STEEL",
    "SecondOrderError",
    "SecondOrderResult",
    "Section",
    "SolverMemoryError",
    "StaticResults",
    "StressResult",
    "UnstableModelError",
    "available_backends",
    "generic_section",
    "geometric_stiffness",
    "geometric_stiffness_full",
    "internal_forces",
    "linear_buckling",
    "local_axes",
    "local_stiffness",
    "mode_imperfection",
    "rhs",
    "second_order",
    "solve_static",
    "subdivide",
    "uniform_load_vector",
    "von_mises",
]
