"""exp(A) v for stacks of small matrices: scaling and squaring with a projective option.

The exact orientation integrator (``nem.physics.orientation``, DESIGN §1) needs
b(t + Δt) = exp(Δt 𝓛) b(t) for a 6×6 generator at every node, every step, for any ‖Δt 𝓛‖.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["expm_action"]


def _taylor(B: NDArray, X: NDArray) -> NDArray:
    """Σ_q B^q X / q! for stacks B (n, m, m), X (n, m, k) with ‖B‖₁ <= 1, to machine epsilon."""
    acc = X.copy()
    term = X.copy()
    eps = np.finfo(float).eps
    # ‖B‖₁ <= 1: the q-th term is at most ‖X‖/q!, so 30 terms bound the error by 1e-32.
    for q in range(1, 31):
        term = (B @ term) / q
        acc += term
        if np.all(np.abs(term).sum(axis=(-2, -1)) <= eps * np.abs(acc).sum(axis=(-2, -1))):
            break
    return acc


def expm_action(A: ArrayLike, v: ArrayLike, *, projective: bool = False) -> NDArray[np.float64]:
    """exp(A) v for a stack of small matrices and vectors, vectorised over the stack.

    With s = max(0, ⌈log₂ ‖A‖₁⌉) every scaled matrix A/2^s has ‖·‖₁ <= 1, where a truncated
    Taylor series converges like 1/q! (stopped at machine epsilon, the fixed θ = 1 of Al-Mohy &
    Higham 2011). Where s = 0 (the usual case: ‖Δt 𝓜‖ ~ 0.1) only matrix–vector products are
    used, about ten per point; elsewhere exp(A/2^s) is formed and squared s times (Higham 2005),
    so the cost grows with log ‖A‖, not with ‖A‖: ‖A‖₁ = 1e12 takes 40 squarings.

    Parameters
    ----------
    A : array_like, shape (n, m, m)
    v : array_like, shape (n, m)
    projective : bool
        Return exp(A) v only up to a positive factor per row: each squared matrix is divided by
        its largest entry, so the result stays finite where exp(A) v itself overflows (strong
        stretching, ‖A‖ ~ 1e4 and beyond). Enough wherever only the direction counts, as for
        the orientation tensor a = b / tr b.

    Returns
    -------
    ndarray, shape (n, m)

    Raises
    ------
    ValueError
        Non-finite entries in ``A``.

    References
    ----------
    Al-Mohy A. H., Higham N. J. (2011). Computing the action of the matrix exponential.
    SIAM J. Sci. Comput. 33, 488–511. https://doi.org/10.1137/100788860
    Higham N. J. (2005). The scaling and squaring method for the matrix exponential revisited.
    SIAM J. Matrix Anal. Appl. 26, 1179–1193. https://doi.org/10.1137/04061101X
    """
    A = np.asarray(A, dtype=float)
    x = np.array(v, dtype=float)
    if A.shape[0] == 0:
        return x
    norms = np.abs(A).sum(axis=-2).max(axis=-1)  # ‖A‖₁ per matrix
    if not np.all(np.isfinite(norms)):
        raise ValueError("expm_action: non-finite entries in the matrices")
    s = np.maximum(0, np.ceil(np.log2(np.maximum(norms, 1.0)))).astype(int)
    small = s == 0
    x[small] = _taylor(A[small], x[small, :, None])[..., 0]
    big = np.flatnonzero(~small)
    if len(big):
        scale = np.ldexp(1.0, -s[big])[:, None, None]  # 2^-s, exact
        E = _taylor(A[big] * scale, np.broadcast_to(np.eye(A.shape[-1]), A[big].shape))
        for j in range(int(s[big].max())):
            sel = np.flatnonzero(s[big] > j)
            E[sel] = E[sel] @ E[sel]
            if projective:
                E[sel] /= np.abs(E[sel]).max(axis=(-2, -1), keepdims=True)
        x[big] = np.einsum("nst,nt->ns", E, x[big])
    return x
