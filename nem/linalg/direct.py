"""The direct path: SuperLU with the orderings measured for these saddle-point systems."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from nem.linalg.system import SingularSystem, relative_residual

# A factorisation whose relative residual exceeds this is not trusted and the next ordering is
# tried: a regular system solved by SuperLU in double precision leaves ~1e-12.
DIRECT_RESIDUAL_TOL = 1e-9


def direct_solve(matrix: sp.spmatrix, rhs: NDArray, *, pivot_free: bool):
    """SuperLU solve; returns (x, ordering, relative residual).

    With every pressure diagonal non-zero (``pivot_free``) a minimum-degree ordering of A + Aᵀ
    without pivoting (SuperLU's symmetric mode) has less fill than COLAMD and factorises faster
    on the NEM system. Supernode relaxation is off (``relax=1``; SuperLU's default 10): faster
    on the paper drop's small systems at the same fill, no different on larger ones
    (``verification.bench_nem``). It is checked by
    its residual and, like a zero pressure diagonal, falls back to COLAMD with partial
    pivoting. When no ordering meets ``DIRECT_RESIDUAL_TOL`` the finite solution with the
    smallest residual is returned (a singular P1–P0 system that SuperLU gets through still has
    a usable velocity).

    Raises
    ------
    SingularSystem
        if every ordering met an exactly zero pivot.
    """
    attempts = [("COLAMD", {})]
    if pivot_free:
        attempts.insert(
            0,
            (
                "MMD_AT_PLUS_A",
                {"diag_pivot_thresh": 0.0, "relax": 1, "options": {"SymmetricMode": True}},
            ),
        )
    csc = sp.csc_matrix(matrix)
    best = None
    for ordering, options in attempts:
        try:
            x = spla.splu(csc, permc_spec=ordering, **options).solve(rhs)
        except RuntimeError:  # SuperLU: "Factor is exactly singular"
            continue
        residual = relative_residual(csc, x, rhs) if np.all(np.isfinite(x)) else np.inf
        if residual <= DIRECT_RESIDUAL_TOL:
            return x, ordering, float(residual)
        if best is None or residual < best[2]:
            best = (x, ordering, float(residual))
    if best is None:
        raise SingularSystem("every SuperLU ordering met an exactly zero pivot")
    return best
