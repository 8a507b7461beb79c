"""The symmetric saddle-point system every discretisation hands to the solver layer."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray


class SingularSystem(RuntimeError):
    """Every SuperLU ordering met an exactly zero pivot."""


def relative_residual(matrix, x: NDArray, rhs: NDArray) -> float:
    """‖b − Kx‖₂ / ‖b‖₂ (‖b‖ floored at the smallest normal double, so b = 0 gives ‖Kx‖)."""
    norm = max(np.linalg.norm(rhs), np.finfo(float).tiny)
    return float(np.linalg.norm(matrix @ x - rhs) / norm)


# Ŝ weighs the pressure mass by this factor: spectrally equivalent for any constant; 1/4 took
# the fewest GMRES iterations of 0.1, 0.25, 0.5 and 1 on NEM, P2–P1, P1–P0-stab and MINI systems
# at 10⁴ unknowns (``verification.bench_nem`` / ``bench_fem``; decision 0007).
SCHUR_SCALE = 0.25


@dataclass(frozen=True)
class SaddlePoint:
    """The blocks of [A Bᵀ; B −C] and what the Krylov preconditioner needs.

    Attributes
    ----------
    A : sparse (n_u, n_u)
        Velocity block, SPD once the Dirichlet dofs are eliminated.
    B : sparse (n_p, n_u)
        Divergence block (its sign is the caller's).
    C : sparse (n_p, n_p) or None
        Pressure stabilisation, PSD (a pressure-jump term), or None.
    schur_mass : ndarray (n_p,)
        Lumped r-weighted pressure mass divided by η, in the system's units: Ŝ = SCHUR_SCALE
        diag(schur_mass) + diag(C) approximates the Schur complement B A⁻¹ Bᵀ + C.
    component : ndarray (n_u,) of int
        Velocity component of each velocity unknown (0 = v_r, 1 = v_z): the AMG works on each
        component's block, with the constant as its near-null space.
    """

    A: sp.csr_matrix
    B: sp.csr_matrix
    C: sp.csr_matrix | None
    schur_mass: NDArray
    component: NDArray

    @property
    def n_velocity(self) -> int:
        return self.A.shape[0]

    @property
    def size(self) -> int:
        """Number of unknowns n_u + n_p."""
        return self.A.shape[0] + self.B.shape[0]

    @cached_property
    def matrix(self) -> sp.csr_matrix:
        """The assembled symmetric saddle-point matrix."""
        lower = -self.C if self.C is not None else None
        return sp.bmat([[self.A, self.B.T], [self.B, lower]], format="csr")

    @property
    def schur_diagonal(self) -> NDArray:
        """Ŝ = SCHUR_SCALE diag(M_p/η) + diag(C), the diagonal Schur approximation (n_p,)."""
        return SCHUR_SCALE * self.schur_mass + (self.C.diagonal() if self.C is not None else 0.0)

    @property
    def pivot_free(self) -> bool:
        """Every pressure diagonal non-zero: SuperLU's symmetric mode can skip pivoting."""
        return self.C is not None and bool(np.all(self.C.diagonal() > 0.0))
