"""Closures of the fourth-order orientation tensor, applied to a symmetric tensor: A:D.

The fourth-order moment A_ijkl = <p_i p_j p_k p_l> is not known from a = <p ⊗ p>; a closure
approximates it. Only its contraction with a strain rate is ever needed (in the orientation
equation and in the stress), so each closure is written as ``(A:D)_ij = A_ijkl D_kl``.
A has the minor symmetries, so only the symmetric part of D matters; ``contract`` uses sym(D).

Closures offered (``CLOSURES``):

- ``"quadratic"``: A ≈ a ⊗ a, so A:D = (a:D) a. Exact for perfectly aligned fibres a = p ⊗ p;
  gives no enhancement at isotropy (a:D = tr D / 3 = 0). The seed's choice.
- ``"linear"``: the isotropic-tensor closure of Hand (1962), exact for a = I/3 (recovers the
  exact isotropic A, hence the 2N_p/15 enhancement), poor for aligned states:
  A:D = −(1/35)(tr D I + 2 D) + (1/7)(tr D a + (a:D) I + 2 (a·D + D·a)).
- ``"hybrid"``: Advani & Tucker (1990), A = (1 − f) A_linear + f A_quadratic with
  f = 1 − 27 det a (f = 0 at isotropy, f = 1 for aligned fibres).

References
----------
Advani S. G., Tucker C. L. (1987). The use of tensors to describe and predict fiber orientation
in short fiber composites. J. Rheol. 31, 751–784. https://doi.org/10.1122/1.549945
Advani S. G., Tucker C. L. (1990). Closure approximations for three-dimensional structure
tensors. J. Rheol. 34, 367–386. https://doi.org/10.1122/1.550133
Hand G. L. (1962). A theory of anisotropic fluids. J. Fluid Mech. 13, 33–46.
https://doi.org/10.1017/S0022112062000476
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["CLOSURES", "check_closure", "double_dot", "hybrid_weight", "contract"]

CLOSURES: tuple[str, ...] = ("quadratic", "linear", "hybrid")


def check_closure(closure: str) -> str:
    """Return ``closure`` if it is one of ``CLOSURES``, else raise ``ValueError`` naming it."""
    if closure not in CLOSURES:
        raise ValueError(f"unknown closure {closure!r}; allowed: {', '.join(CLOSURES)}")
    return closure


def double_dot(A: ArrayLike, B: ArrayLike) -> NDArray[np.float64]:
    """Double contraction A:B = A_ij B_ij over the two trailing axes (leading axes broadcast).

    Parameters
    ----------
    A, B : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (...)
    """
    return np.einsum("...ij,...ij->...", np.asarray(A, dtype=float), np.asarray(B, dtype=float))


def _quadratic(a: NDArray, D: NDArray) -> NDArray:
    return double_dot(a, D)[..., None, None] * a


def _linear(a: NDArray, D: NDArray) -> NDArray:
    eye = np.eye(3)
    trD = np.trace(D, axis1=-2, axis2=-1)[..., None, None]
    aD = double_dot(a, D)[..., None, None]
    return -(trD * eye + 2.0 * D) / 35.0 + (trD * a + aD * eye + 2.0 * (a @ D + D @ a)) / 7.0


def hybrid_weight(a: ArrayLike) -> NDArray[np.float64]:
    """Weight f = 1 − 27 det a of the hybrid closure (0 at isotropy, 1 for a = p ⊗ p).

    Parameters
    ----------
    a : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (...)

    References
    ----------
    Advani & Tucker (1990), https://doi.org/10.1122/1.550133
    """
    return 1.0 - 27.0 * np.linalg.det(np.asarray(a, dtype=float))


def contract(a: ArrayLike, D: ArrayLike, closure: str = "quadratic") -> NDArray[np.float64]:
    """Fourth-order orientation tensor, closed from ``a``, contracted with D: (A:D)_ij.

    Parameters
    ----------
    a : array_like, shape (..., 3, 3)
        Second-order orientation tensor (symmetric, unit trace).
    D : array_like, shape (..., 3, 3)
        Tensor to contract with (a strain rate); only its symmetric part is used.
        Leading axes broadcast against those of ``a``.
    closure : {"quadratic", "linear", "hybrid"}
        See the module docstring.

    Returns
    -------
    AD : ndarray, shape (..., 3, 3)
        A_ijkl D_kl, symmetric.

    Raises
    ------
    ValueError
        If ``closure`` is not in ``CLOSURES``.

    References
    ----------
    Advani & Tucker (1987), https://doi.org/10.1122/1.549945 (quadratic, linear);
    Advani & Tucker (1990), https://doi.org/10.1122/1.550133 (hybrid).
    """
    check_closure(closure)
    a = np.asarray(a, dtype=float)
    D = np.asarray(D, dtype=float)
    D = 0.5 * (D + np.swapaxes(D, -1, -2))
    if closure == "quadratic":
        return _quadratic(a, D)
    if closure == "linear":
        return _linear(a, D)
    f = hybrid_weight(a)[..., None, None]
    return (1.0 - f) * _linear(a, D) + f * _quadratic(a, D)
