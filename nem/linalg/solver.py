"""The linear-solver layer shared by NEM and every FEM pair: symmetric saddle-point systems.

    [ A   Bᵀ ] [u]   [f]      A (n_u × n_u) SPD: the viscous block, Dirichlet dofs eliminated;
    [ B  −C  ] [p] = [g],     B (n_p × n_u) the divergence; C (n_p × n_p) PSD or absent.

Two paths behind one call, ``LinearSolver.solve``:

- ``direct``: SuperLU. With every pressure diagonal of C non-zero a minimum-degree ordering of
  A + Aᵀ without pivoting (SuperLU's symmetric mode) first, COLAMD with partial pivoting as the
  fallback; each factorisation is checked by its residual.
- ``krylov``: GMRES (scipy) with the block lower-triangular preconditioner P = [Â 0; B −Ŝ]:
  Â⁻¹ one smoothed-aggregation AMG V-cycle per velocity component (pyamg), Ŝ = ¼ diag(M_p/η)
  + diag(C), M_p the lumped r-weighted pressure mass each discretisation supplies (Silvester &
  Wathen 1994; Elman, Silvester & Wathen 2014, ch. 9); it beat MINRES with the SPD
  block-diagonal diag(Â, Ŝ) in iterations and time on NEM paper-drop systems. A solve that
  does not reach its tolerance within ``MAX_ITERATIONS`` falls back to the direct path and says
  so in its record, unless its residual is already at the round-off floor of computing it
  (``attainable_residual``): a tolerance below that floor (the (h/L)^(k+1) rule at 10⁶ nodes)
  cannot be certified.

``auto`` takes the Krylov path from ``AUTO_KRYLOV_UNKNOWNS`` unknowns on (the measured crossover
of a cold solve, ``verification.bench_nem`` / ``bench_fem``), or from the crossover a caller
gives (``krylov_from``: PFEM's sliver-laden α-shape meshes slow the AMG, ``fem_baseline.pfem``).
A ``LinearSolver`` kept across time steps starts GMRES from the last solution when the unknown
count matches (else from zero) and reuses the AMG hierarchy while the velocity count matches and
its iterations per decade of residual reduction stay within ``REUSE_FACTOR`` of those of the
fresh hierarchy.

The Krylov tolerance is tied to the discretisation error (``krylov_tolerance``).

References
----------
Saad Y., Schultz M. H. (1986). GMRES: a generalized minimal residual algorithm for solving
nonsymmetric linear systems. SIAM J. Sci. Stat. Comput. 7, 856–869.
https://doi.org/10.1137/0907058
Silvester D., Wathen A. (1994). Fast iterative solution of stabilised Stokes systems. Part II:
using general block preconditioners. SIAM J. Numer. Anal. 31, 1352–1367.
https://doi.org/10.1137/0731070
Vaněk P., Mandel J., Brezina M. (1996). Algebraic multigrid by smoothed aggregation for second
and fourth order elliptic problems. Computing 56, 179–196. https://doi.org/10.1007/BF02238511
Higham N. J. (2002). Accuracy and Stability of Numerical Algorithms, 2nd ed. SIAM, §3.1 and
§12.1. https://doi.org/10.1137/1.9780898718027
Elman H., Silvester D., Wathen A. (2014). Finite Elements and Fast Iterative Solvers, 2nd ed.
Oxford University Press.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from nem.choices import LINEAR_METHODS
from nem.linalg.amg import VelocityAMG, block_triangular
from nem.linalg.direct import DIRECT_RESIDUAL_TOL, direct_solve
from nem.linalg.system import SCHUR_SCALE, SaddlePoint, SingularSystem, relative_residual

# The keys of a solve record the steppers copy into every step of summary.json.
LINEAR_RECORD = ("linear_method", "linear_iterations", "linear_residual", "linear_fallback")
# The record of a state that took no solve (the initial velocity of an inertial run).
NO_SOLVE_RECORD = {
    "linear_method": "none",
    "linear_iterations": 0,
    "linear_residual": 0.0,
    "linear_fallback": None,
}

__all__ = [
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

# `auto` takes the Krylov path from this many unknowns on: about where a cold Krylov solve (a
# fresh AMG hierarchy, no warm start) overtakes SuperLU on NEM and P2–P1 systems
# (verification.bench_nem and bench_fem; `make bench`).
AUTO_KRYLOV_UNKNOWNS = 10_000
# GMRES iteration cap: the block preconditioner keeps the count bounded in h (tens of
# iterations); a solve that needs more is treated as not converging and goes direct.
MAX_ITERATIONS = 400
# GMRES restart length: the Krylov basis costs GMRES_RESTART vectors of the system size.
GMRES_RESTART = 80
# A reused AMG hierarchy is dropped (rebuilt for the next solve) when its GMRES iterations per
# decade of residual reduction exceed this multiple of those of the fresh hierarchy.
REUSE_FACTOR = 1.5
# Tolerance rule: GMRES stops at a relative residual of TOL_SAFETY × the caller's a-priori
# relative discretisation error (h/L)^(k+1), far enough below it that the convergence study's
# printed errors equal the direct solve's (tests/test_linalg.py::
# test_does_krylov_give_the_direct_errors_at_every_convergence_level).
TOL_SAFETY = 1e-5
TOL_FLOOR = 1e-12  # about the attainable relative residual of these systems in double precision


def krylov_tolerance(error_estimate: float) -> float:
    """GMRES relative tolerance for an a-priori relative discretisation error estimate.

    ``error_estimate`` is (h/L)^(k+1), the order of the relative velocity L² error (k the
    polynomial degree the discretisation reproduces, h the spacing, L the domain size). The
    algebraic error of the Krylov solution is then a small fraction of the discretisation
    error: errors against an exact solution keep the digits the reports print
    (``tests/test_linalg.py``). Fields a discretisation reproduces exactly (patch tests) have
    no discretisation error to hide behind: there the Krylov solution is only as exact as its
    tolerance (the direct path, which ``auto`` takes on such small problems, is exact).
    """
    return max(TOL_SAFETY * error_estimate, TOL_FLOOR)


def attainable_residual(matrix, x: NDArray, rhs: NDArray) -> float:
    """The smallest relative residual ‖b − Kx‖₂ / ‖b‖₂ that double precision can certify at x:
    ε ‖|K||x| + |b|‖₂ / ‖b‖₂, the size of the rounding of the residual's own evaluation (each
    entry a sum of products; Higham 2002, §3.1, and §12.1 on the residual in iterative
    refinement; the worst-case factor m, the entries in a row, is left out, as the rounding of
    K x stays below this floor: ``tests/test_linalg.py::
    test_is_the_round_off_floor_above_the_rounding_of_the_residual``). At 10⁶ nodes the floor
    lies above the tolerance rule's (``krylov_tolerance``), so GMRES stalls there.
    """
    size = np.linalg.norm(abs(matrix) @ np.abs(x) + np.abs(rhs))
    norm = max(np.linalg.norm(rhs), np.finfo(float).tiny)
    return float(np.finfo(float).eps * size / norm)


class LinearSolver:
    """Solves a sequence of ``SaddlePoint`` systems; keep one per time-stepper.

    Parameters
    ----------
    method : str
        ``"auto"`` (Krylov from ``krylov_from`` unknowns on), ``"direct"`` or ``"krylov"``;
        see ``LINEAR_METHODS``.
    krylov_from : int, optional
        Where ``auto`` takes the Krylov path; default ``AUTO_KRYLOV_UNKNOWNS``.

    State kept between solves: the last solution (GMRES starts from it when the unknown count
    matches, else from zero) and the AMG hierarchy of the velocity block (reused while the
    velocity count matches and the iterations per decade of residual reduction stay within
    ``REUSE_FACTOR`` of the fresh hierarchy's). The reuse saves the AMG setup; the warm start
    saves little on a moved, re-triangulated cloud, whose old solution leaves a mostly
    high-frequency residual (``tests/test_linalg.py``, ``make bench``).
    """

    def __init__(self, method: str = "auto", *, krylov_from: int | None = None):
        if method not in LINEAR_METHODS:
            raise ValueError(
                f"linear = {method!r} is not allowed: must be one of "
                + ", ".join(repr(m) for m in LINEAR_METHODS)
            )
        self.method = method
        self.krylov_from = krylov_from
        self._previous: NDArray | None = None
        self._amg: VelocityAMG | None = None
        self._fresh_rate: float | None = None

    def choose(self, size: int) -> str:
        """The path ``auto`` (or the forced method) takes for ``size`` unknowns."""
        if self.method != "auto":
            return self.method
        crossover = AUTO_KRYLOV_UNKNOWNS if self.krylov_from is None else self.krylov_from
        return "krylov" if size >= crossover else "direct"

    def solve(self, system: SaddlePoint, rhs: NDArray, *, rtol: float) -> tuple[NDArray, dict]:
        """Solve ``system.matrix @ x = rhs``; returns x and the solve record.

        The record: ``linear_method`` (the path that produced x), ``linear_iterations``
        (GMRES; 0 for direct), ``linear_residual`` ‖b − Kx‖₂ / ‖b‖₂, ``linear_fallback``
        (why a Krylov solve went direct, or that it stalled at the round-off floor and was kept;
        else None), ``ordering`` (direct), ``warm_start``,
        ``amg_reused``, ``amg_setup_s``, ``solve_s`` (wall), ``solve_cpu_s`` (process CPU).

        Raises
        ------
        SingularSystem
            from the direct path, when every SuperLU ordering met a zero pivot.
        """
        tic, cpu = time.perf_counter(), time.process_time()
        info = {
            "linear_method": self.choose(system.size),
            "linear_iterations": 0,
            "linear_fallback": None,
            "ordering": None,
            "warm_start": False,
            "amg_reused": False,
            "amg_setup_s": 0.0,
        }
        x = None
        if info["linear_method"] == "krylov":
            x, converged = self._krylov(system, rhs, rtol, info)
            if not converged:
                info["linear_fallback"] = (
                    f"GMRES did not reach rtol {rtol:.1e} in {info['linear_iterations']} iterations"
                )
                info["linear_method"] = "direct"
        if x is None:
            x, info["ordering"], _ = direct_solve(system.matrix, rhs, pivot_free=system.pivot_free)
        if "linear_residual" not in info:  # (a stalled GMRES iterate kept has it already)
            info["linear_residual"] = relative_residual(system.matrix, x, rhs)
        info["solve_s"] = time.perf_counter() - tic
        # CPU time of this process: the wall time of a quiet machine (one BLAS thread), kept
        # because benchmarks here run beside other jobs
        info["solve_cpu_s"] = time.process_time() - cpu
        self._previous = x
        return x, info

    def _krylov(self, system: SaddlePoint, rhs: NDArray, rtol: float, info: dict):
        """GMRES on the balanced system; returns (x or None, converged) (see ``_stalled``)."""
        tic = time.perf_counter()
        fresh = self._amg is None or self._amg.n != system.n_velocity
        if fresh:
            self._amg = VelocityAMG(system.A, system.component)
        else:
            self._amg.update(system.A)
        info["amg_setup_s"] = time.perf_counter() - tic
        info["amg_reused"] = not fresh
        # p = s p̃ with s² = mean diag(A) / mean Ŝ: both diagonal blocks of the preconditioner
        # then have the same size, so the 2-norm residual GMRES tests weighs momentum and mass
        # alike (the NEM system is already scaled so, s ≈ 1; the FEM pressure is not)
        schur = system.schur_diagonal
        s = np.sqrt(np.mean(system.A.diagonal()) / np.mean(schur))
        d = np.concatenate([np.ones(system.n_velocity), np.full(len(schur), s)])
        matrix = system.matrix
        op = spla.LinearOperator(matrix.shape, lambda y: d * (matrix @ (d * y)), dtype=float)
        x0 = self._previous
        if x0 is not None and len(x0) != system.size:
            x0 = None
        info["warm_start"] = x0 is not None
        residuals: list[float] = []
        y, status = spla.gmres(
            op,
            d * rhs,
            x0=None if x0 is None else x0 / d,
            rtol=rtol,
            restart=min(GMRES_RESTART, MAX_ITERATIONS),
            maxiter=-(-MAX_ITERATIONS // GMRES_RESTART),  # restart cycles, rounded up
            M=block_triangular(self._amg, s * system.B, s**2 * schur),
            callback=residuals.append,
            callback_type="pr_norm",
        )
        iterations = len(residuals)
        info["linear_iterations"] = iterations
        if status != 0 or not np.all(np.isfinite(y)):
            x, accepted = self._stalled(system, rhs, d * y, rtol, info)
            if not accepted:  # the hierarchy failed this system: the next solve builds anew
                self._amg = None
            return x, accepted
        # iterations per decade of (preconditioned) residual reduction: rebuild a reused
        # hierarchy that has become much slower than the fresh one
        gained = np.log10(residuals[0] / residuals[-1]) if iterations > 1 else 0.0
        rate = iterations / max(gained, 1.0)
        if fresh:
            self._fresh_rate = rate
        elif rate > REUSE_FACTOR * self._fresh_rate:
            self._amg = None
        return d * y, True

    @staticmethod
    def _stalled(system: SaddlePoint, rhs: NDArray, x: NDArray, rtol: float, info: dict):
        """A GMRES iterate that missed rtol: kept (converged) if its residual is at the round-off
        floor (``attainable_residual``), which no solve can certify below; else (None, False).
        A kept iterate keeps the AMG hierarchy: it did what double precision allows."""
        if not np.all(np.isfinite(x)):
            return None, False
        residual = relative_residual(system.matrix, x, rhs)
        floor = attainable_residual(system.matrix, x, rhs)
        if residual > floor:
            return None, False
        info["linear_residual"] = residual
        info["linear_fallback"] = (
            f"GMRES stalled at residual {residual:.2e} above rtol {rtol:.1e}, within the "
            f"round-off floor {floor:.1e}: accepted"
        )
        return x, True
