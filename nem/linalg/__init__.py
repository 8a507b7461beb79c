"""The linear-solver layer shared by NEM and every FEM pair: symmetric saddle-point systems.

``solver`` (``LinearSolver``: the direct and Krylov paths, the tolerance rule), ``system``
(``SaddlePoint``), ``direct`` (SuperLU) and ``amg`` (the velocity-block preconditioner).
"""

from nem.linalg.direct import DIRECT_RESIDUAL_TOL, direct_solve
from nem.linalg.solver import (
    AUTO_KRYLOV_UNKNOWNS,
    LINEAR_METHODS,
    LINEAR_RECORD,
    NO_SOLVE_RECORD,
    LinearSolver,
    krylov_tolerance,
)
from nem.linalg.system import SCHUR_SCALE, SaddlePoint, SingularSystem

__all__ = [
    "AUTO_KRYLOV_UNKNOWNS",
    "DIRECT_RESIDUAL_TOL",
    "LINEAR_METHODS",
    "LINEAR_RECORD",
    "NO_SOLVE_RECORD",
    "SCHUR_SCALE",
    "LinearSolver",
    "SaddlePoint",
    "SingularSystem",
    "direct_solve",
    "krylov_tolerance",
]
