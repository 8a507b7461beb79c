"""The Krylov path's preconditioner: AMG V-cycles on the velocity block, a diagonal Schur block."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray


def v_cycle(hierarchy, b: NDArray, level: int = 0) -> NDArray:
    """One multigrid V-cycle from a zero guess on ``hierarchy`` (a pyamg MultilevelSolver).

    pyamg's own ``solve(maxiter=1)`` also forms two residual norms per call (two extra products
    with the finest matrix); this walks the same levels without them.
    """
    lvl = hierarchy.levels[level]
    if len(hierarchy.levels) == 1:  # a block small enough for the coarse solver alone
        return hierarchy.coarse_solver(lvl.A, b)
    x = np.zeros_like(b)
    lvl.presmoother(lvl.A, x, b)
    coarse_b = lvl.R @ (b - lvl.A @ x)
    if level == len(hierarchy.levels) - 2:
        coarse_x = hierarchy.coarse_solver(hierarchy.levels[-1].A, coarse_b)
    else:
        coarse_x = v_cycle(hierarchy, coarse_b, level + 1)
    x += lvl.P @ coarse_x
    lvl.postsmoother(lvl.A, x, b)
    return x


# Smoothed aggregation for the viscous block (pyamg): symmetric strength θ = 0.1 (the NEM
# stencils are wide: θ = 0 aggregates whole 2-rings and coarsens too fast, θ ≥ 0.15 stalls),
# energy-minimising prolongation smoothing of degree 1 (sparser coarse levels than Jacobi
# smoothing at equal iterations), one forward Gauss–Seidel sweep before and one backward
# after the coarse correction (a self-adjoint pair: the V-cycle is SPD).
AMG_OPTIONS = {
    "strength": ("symmetric", {"theta": 0.1}),
    "smooth": ("energy", {"degree": 1, "maxiter": 2}),
    "presmoother": ("gauss_seidel", {"sweep": "forward"}),
    "postsmoother": ("gauss_seidel", {"sweep": "backward"}),
    "improve_candidates": None,
    "max_coarse": 500,
}


class VelocityAMG:
    """Â⁻¹: one smoothed-aggregation V-cycle per velocity component (pyamg), SPD.

    Each component's block A_cc gets its own hierarchy with the constant as near-null space; the
    coupling between the components is left to the Krylov method. Against one vector hierarchy
    (2×2 aggregates) it takes more GMRES iterations but a cheaper setup and cycle, and is faster
    overall (``verification.bench_nem`` / ``bench_fem``; decision 0007).
    """

    def __init__(self, A: sp.csr_matrix, component: NDArray):
        self.n = A.shape[0]
        self.parts = [np.flatnonzero(component == c) for c in np.unique(component)]
        self.hierarchies = [_hierarchy(A[idx][:, idx].tocsr()) for idx in self.parts]

    def update(self, A: sp.csr_matrix) -> None:
        """Keep the coarse levels, smooth on the new finest matrices (same dof count).

        A block small enough for the coarse solver alone (one level, at most ``max_coarse``
        unknowns) has nothing to keep: it is rebuilt, at the cost of one small factorisation.
        """
        for k, (idx, h) in enumerate(zip(self.parts, self.hierarchies, strict=True)):
            block = A[idx][:, idx].tocsr()
            if len(h.levels) == 1:
                self.hierarchies[k] = _hierarchy(block)
            else:
                h.change_solve_matrix(block)

    def __call__(self, b: NDArray) -> NDArray:
        x = np.empty_like(b)
        for idx, h in zip(self.parts, self.hierarchies, strict=True):
            x[idx] = v_cycle(h, b[idx])
        return x


def _hierarchy(block: sp.csr_matrix):
    """Smoothed-aggregation hierarchy of one velocity component's block, all levels in CSR."""
    import pyamg  # imported where it is used: the scene module imports this one

    hierarchy = pyamg.smoothed_aggregation_solver(
        block, B=np.ones((block.shape[0], 1)), symmetry="hermitian", **AMG_OPTIONS
    )
    _to_csr(hierarchy)
    return hierarchy


def _to_csr(hierarchy) -> None:
    """Store every level in CSR: pyamg keeps the coarse levels in BSR (1×1 or 2×2 blocks here),
    whose Gauss–Seidel and products cost as much as the whole finest level."""
    from pyamg.relaxation.smoothing import change_smoothers

    for lvl in hierarchy.levels:
        lvl.A = lvl.A.tocsr()
        if hasattr(lvl, "P"):
            lvl.P, lvl.R = lvl.P.tocsr(), lvl.R.tocsr()
    change_smoothers(hierarchy, AMG_OPTIONS["presmoother"], AMG_OPTIONS["postsmoother"])


def block_triangular(amg: VelocityAMG, B: sp.spmatrix, schur: NDArray):
    """P⁻¹ of P = [Â 0; B −Ŝ]: u = Â⁻¹ r_u, p = Ŝ⁻¹ (B u − r_p) (Ŝ diagonal)."""
    n_u = amg.n
    inv_schur = 1.0 / schur

    def apply(r: NDArray) -> NDArray:
        u = amg(r[:n_u])
        return np.concatenate([u, inv_schur * (B @ u - r[n_u:])])

    size = n_u + len(schur)
    return spla.LinearOperator((size, size), apply, dtype=float)
