"""Closures of the fourth-order orientation tensor, applied to a symmetric tensor: A:D.

The fourth-order moment A_ijkl = <p_i p_j p_k p_l> is not known from a = <p ⊗ p>; a closure
approximates it. Only its contraction with a strain rate is ever needed (in the orientation
equation and in the stress), so each closure is written as ``(A:D)_ij = A_ijkl D_kl``.
A has the minor symmetries, so only the symmetric part of D matters; ``contract`` uses sym(D).
Every closure here is linear in D (which is what lets ``constitutive.viscosity_matrix`` build a
matrix from basis tensors) and has A_ijkk = a_ij, so tr(A:D) = a:D and A:I = a.

Closures offered (``CLOSURES``):

- ``"quadratic"``: A ≈ a ⊗ a, so A:D = (a:D) a. Exact for perfectly aligned fibres a = p ⊗ p;
  gives no enhancement at isotropy (a:D = tr D / 3 = 0). The seed's choice.
- ``"linear"``: the isotropic-tensor closure of Hand (1962), exact for a = I/3 (recovers the
  exact isotropic A, hence the 2N_p/15 enhancement), poor for aligned states:
  A:D = −(1/35)(tr D I + 2 D) + (1/7)(tr D a + (a:D) I + 2 (a·D + D·a)).
- ``"hybrid"``: Advani & Tucker (1990), A = (1 − f) A_linear + f A_quadratic with
  f = 1 − 27 det a (f = 0 at isotropy, f = 1 for aligned fibres).
- ``"ibof"``: the invariant-based optimal fitting closure of Chung & Kwon (2002). The most
  general fully symmetric A built from I and a,

      A = β1 S(I⊗I) + β2 S(I⊗a) + β3 S(a⊗a) + β4 S(I⊗a²) + β5 S(a⊗a²) + β6 S(a²⊗a²),

  S the full symmetrisation, with β3, β4, β6 fifth-order polynomials in the invariants
  II = ½((tr a)² − a:a) and III = det a fitted by Chung & Kwon to exact A of Folgar–Tucker flows
  (``IBOF_COEFFICIENTS``), and β1, β2, β5 fixed by A_ijkk = a_ij (``_ibof_betas``). Exact at
  a = I/3 whatever the fit (normalisation forces A = S(I⊗I)/5 there); a fit for a = p ⊗ p
  (A_1111 = 1.0003 instead of 1).
- ``"orw3"``: the orthotropic fitted closure ORW3 of Wetzel (1999) and Chung & Kwon (2001). In
  the eigenframe of a (eigenvalues λ1 >= λ2 >= λ3) A is orthotropic; its three principal
  components A_1111, A_2222, A_3333 are cubic polynomials in (λ1, λ2) (``ORW3_COEFFICIENTS``),
  the other three follow from A_ijkk = a_ij, and A:D is rotated back to the laboratory frame. A
  fit at both ends (A_1111 = 1.0001 for a = p ⊗ p; at a = I/3 its three fitted diagonal
  components differ by up to 2.2e-4 from 1/5, so there A:D depends on which eigenvectors the
  degenerate eigenspace returns: a property of orthotropic closures, not of this code).

References
----------
Advani S. G., Tucker C. L. (1987). The use of tensors to describe and predict fiber orientation
in short fiber composites. J. Rheol. 31, 751–784. https://doi.org/10.1122/1.549945
Advani S. G., Tucker C. L. (1990). Closure approximations for three-dimensional structure
tensors. J. Rheol. 34, 367–386. https://doi.org/10.1122/1.550133
Hand G. L. (1962). A theory of anisotropic fluids. J. Fluid Mech. 13, 33–46.
https://doi.org/10.1017/S0022112062000476
Chung D. H., Kwon T. H. (2002). Invariant-based optimal fitting closure approximation for the
numerical prediction of flow-induced fiber orientation. J. Rheol. 46, 169–194.
https://doi.org/10.1122/1.1423312
Chung D. H., Kwon T. H. (2001). Improved model of orthotropic closure approximation for flow
induced fiber orientation. Polym. Compos. 22, 636–649. https://doi.org/10.1002/pc.10566
Wetzel E. D. (1999). Modeling flow-induced microstructure of inhomogeneous liquid-liquid
mixtures. PhD thesis, University of Illinois at Urbana-Champaign.
Cintra J. S., Tucker C. L. (1995). Orthotropic closure approximations for flow-induced fiber
orientation. J. Rheol. 39, 1095–1122. https://doi.org/10.1122/1.550630
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "CLOSURES",
    "IBOF_POWERS",
    "IBOF_COEFFICIENTS",
    "ORW3_POWERS",
    "ORW3_COEFFICIENTS",
    "check_closure",
    "double_dot",
    "hybrid_weight",
    "contract",
]

_EYE = np.eye(3)

#: Exponents (p, q) of the monomials II^p III^q of the IBOF polynomials, in Chung & Kwon's
#: (2002) order: 1, II, II², III, III², II III, II² III, II III², II³, III³, II³ III,
#: II² III², II III³, II⁴, III⁴, II⁴ III, II³ III², II² III³, II III⁴, II⁵, III⁵.
IBOF_POWERS: NDArray[np.int64] = np.array(
    [
        (0, 0), (1, 0), (2, 0), (0, 1), (0, 2), (1, 1), (2, 1), (1, 2), (3, 0), (0, 3), (3, 1),
        (2, 2), (1, 3), (4, 0), (0, 4), (4, 1), (3, 2), (2, 3), (1, 4), (5, 0), (0, 5),
    ]
)  # fmt: skip

#: Chung & Kwon (2002), their table of fitted constants: rows β3, β4, β6, columns the monomials
#: ``IBOF_POWERS``. The values of the published table, as also used by fiberoripy (Meyer et
#: al.) and by C. L. Tucker's closeA4.m; the derived β1, β2, β5 are re-derived here from the
#: normalisation A_ijkk = a_ij (``_ibof_betas``), not copied, so a misprint in the printed
#: β1/β2/β5 expressions cannot enter.
IBOF_COEFFICIENTS: NDArray[np.float64] = np.array(
    [
        [
            0.24940908165786e2, -0.435101153160329e3, 0.372389335663877e4,
            0.703443657916476e4, 0.823995187366106e6, -0.133931929894245e6,
            0.880683515327916e6, -0.991630690741981e7, -0.159392396237307e5,
            0.800970026849796e7, -0.237010458689252e7, 0.379010599355267e8,
            -0.337010820273821e8, 0.322219416256417e5, -0.257258805870567e9,
            0.214419090344474e7, -0.449275591851490e8, -0.213133920223355e8,
            0.157076702372204e10, -0.232153488525298e5, -0.395769398304473e10,
        ],
        [
            -0.497217790110754e0, 0.234980797511405e2, -0.391044251397838e3,
            0.153965820593506e3, 0.152772950743819e6, -0.213755248785646e4,
            -0.400138947092812e4, -0.185949305922308e7, 0.296004865275814e4,
            0.247717810054366e7, 0.101013983339062e6, 0.732341494213578e7,
            -0.147919027644202e8, -0.104092072189767e5, -0.635149929624336e8,
            -0.247435106210237e6, -0.902980378929272e7, 0.724969796807399e7,
            0.487093452892595e9, 0.138088690964946e5, -0.160162178614234e10,
        ],
        [
            0.234146291570999e2, -0.412048043372534e3, 0.319553200392089e4,
            0.573259594331015e4, -0.485212803064813e5, -0.605006113515592e5,
            -0.477173740017567e5, 0.599066486689836e7, -0.110656935176569e5,
            -0.460543580680696e8, 0.203042960322874e7, -0.556606156734835e8,
            0.567424911007837e9, 0.128967058686204e5, -0.152752854956514e10,
            -0.499321746092534e7, 0.132124828143333e9, -0.162359994620983e10,
            0.792526849882218e10, 0.466767581292985e4, -0.128050778279459e11,
        ],
    ]
)  # fmt: skip

#: Exponents (p, q) of the monomials λ1^p λ2^q of ORW3, in Chung & Kwon's (2001) order:
#: 1, λ1, λ1², λ2, λ2², λ1 λ2, λ1² λ2, λ1 λ2², λ1³, λ2³.
ORW3_POWERS: NDArray[np.int64] = np.array(
    [(0, 0), (1, 0), (2, 0), (0, 1), (0, 2), (1, 1), (2, 1), (1, 2), (3, 0), (0, 3)]
)

#: ORW3 fitted constants (Wetzel 1999; Chung & Kwon 2001): rows the principal
#: components A_1111, A_2222, A_3333 of the eigenframe, columns the monomials ``ORW3_POWERS``.
ORW3_COEFFICIENTS: NDArray[np.float64] = np.array(
    [
        [
            -0.1480648093, 0.8084618453, 0.3722003446, 0.7765597096, -1.3431772379,
            -1.7366749542, 0.8895946393, 1.7367571741, -0.0324756095, 0.6631716575,
        ],
        [
            -0.2106349673, 0.9092350296, -1.2840654776, 1.1104441966, 0.1260059291,
            -2.5375632310, 1.9988098293, 1.4863151577, 0.5856304774, -0.0756740034,
        ],
        [
            0.4868019601, 0.5776328438, -2.2462007509, 0.4605743789, -1.9088154281,
            -4.8900459209, 4.0544348937, 3.8542602127, 1.1817992322, 0.9512305286,
        ],
    ]
)  # fmt: skip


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


def _det3(a: NDArray) -> NDArray:
    """det of (..., 3, 3) stacks by cofactors: no LU per matrix (np.linalg.det's cost)."""
    return (
        a[..., 0, 0] * (a[..., 1, 1] * a[..., 2, 2] - a[..., 1, 2] * a[..., 2, 1])
        - a[..., 0, 1] * (a[..., 1, 0] * a[..., 2, 2] - a[..., 1, 2] * a[..., 2, 0])
        + a[..., 0, 2] * (a[..., 1, 0] * a[..., 2, 1] - a[..., 1, 1] * a[..., 2, 0])
    )


def _trace(a: NDArray) -> NDArray:
    return a[..., 0, 0] + a[..., 1, 1] + a[..., 2, 2]


def _t(x: NDArray) -> NDArray:
    return np.swapaxes(x, -1, -2)


def _s(x: NDArray) -> NDArray:
    """Scalar field (...) as (..., 1, 1), to scale (..., 3, 3) tensors."""
    return x[..., None, None]


def _quadratic(a: NDArray, D: NDArray) -> NDArray:
    return _s(double_dot(a, D)) * a


def _linear(a: NDArray, D: NDArray) -> NDArray:
    trD = _s(_trace(D))
    aD = _s(double_dot(a, D))
    return -(trD * _EYE + 2.0 * D) / 35.0 + (trD * a + aD * _EYE + 2.0 * (a @ D + D @ a)) / 7.0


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
    return 1.0 - 27.0 * _det3(np.asarray(a, dtype=float))


def _hybrid(a: NDArray, D: NDArray) -> NDArray:
    f = _s(hybrid_weight(a))
    return (1.0 - f) * _linear(a, D) + f * _quadratic(a, D)


def _powers(x: NDArray, n: int) -> NDArray:
    """x⁰ … xⁿ on a new leading axis, shape (n + 1,) + x.shape, by repeated products."""
    out = np.empty((n + 1,) + x.shape)
    out[0] = 1.0
    for p in range(1, n + 1):  # n <= 5: a loop over powers, not over points
        out[p] = out[p - 1] * x
    return out


def _polynomial(x: NDArray, y: NDArray, powers: NDArray, coefficients: NDArray) -> NDArray:
    """Σ_m c_km x^p_m y^q_m for every row k of ``coefficients``: shape (k,) + x.shape."""
    px, py = _powers(x, int(powers[:, 0].max())), _powers(y, int(powers[:, 1].max()))
    monomials = np.empty((len(powers),) + x.shape)
    for m, (p, q) in enumerate(powers):  # a loop over the 21 (10) terms, not over points
        np.multiply(px[p], py[q], out=monomials[m, ...])
    return np.tensordot(coefficients, monomials, axes=1)


def _ibof_betas(a: NDArray) -> tuple[NDArray, ...]:
    """β1 … β6 of the IBOF closure, shape (...) each.

    β3, β4, β6 are Chung & Kwon's fitted polynomials. β1, β2, β5 solve A_ijkk = a_ij: with
    S(X⊗Y):I = (tr Y X + tr X Y + 2 (XY + YX))/6 and a³ = a² − II a + III I (Cayley–Hamilton,
    tr a = 1) the condition is one equation per power I, a, a², solved for β1, β2, β5 (checked
    symbolically; the same expressions as Chung & Kwon's and fiberoripy's).
    """
    II = 0.5 * (_trace(a) ** 2 - double_dot(a, a))
    III = _det3(a)
    b3, b4, b6 = _polynomial(II, III, IBOF_POWERS, IBOF_COEFFICIENTS)
    b1 = 0.6 * (
        -1.0 / 7.0
        + 0.2 * b3 * (1.0 / 7.0 + 4.0 / 7.0 * II + 8.0 / 3.0 * III)
        - b4 * (0.2 - 8.0 / 15.0 * II - 14.0 / 15.0 * III)
        - b6
        * (1.0 / 35.0 - 24.0 / 105.0 * III - 4.0 / 35.0 * II + 16.0 / 15.0 * II * III
           + 8.0 / 35.0 * II**2)
    )  # fmt: skip
    b2 = (6.0 / 7.0) * (
        1.0
        - 0.2 * b3 * (1.0 + 4.0 * II)
        + 1.4 * b4 * (1.0 / 6.0 - II)
        - b6 * (-0.2 + 2.0 / 3.0 * III + 0.8 * II - 1.6 * II**2)
    )
    b5 = -0.8 * b3 - 1.4 * b4 - 1.2 * b6 * (1.0 - 4.0 / 3.0 * II)
    return b1, b2, b3, b4, b5, b6


def _ibof(a: NDArray, D: NDArray) -> NDArray:
    # S(X⊗Y):D = ((Y:D) X + (X:D) Y + 2 (X D Y + Y D X)) / 6 for symmetric X, Y, D. Summed
    # over the six terms and grouped by how D enters, so that what depends on a alone is
    # built once per a (``contract`` on basis strains broadcasts D against it):
    #   A:D = β1/3 (tr D I + 2D) + (a:D) X1 + tr D X2 + (a²:D) X3 + D M + M D
    #         + 2β3/3 aDa + β5/3 (aDa² + a²Da) + 2β6/3 a²Da²,
    # X1 = β2/6 I + β3/3 a + β5/6 a², X2 = β2/6 a + β4/6 a², X3 = β4/6 I + β5/6 a + β6/3 a²,
    # M = (β2 a + β4 a²)/3.
    b1, b2, b3, b4, b5, b6 = (_s(b) for b in _ibof_betas(a))
    a2 = a @ a
    X1 = b2 / 6.0 * _EYE + b3 / 3.0 * a + b5 / 6.0 * a2
    X2 = b2 / 6.0 * a + b4 / 6.0 * a2
    X3 = b4 / 6.0 * _EYE + b5 / 6.0 * a + b6 / 3.0 * a2
    M = (b2 * a + b4 * a2) / 3.0
    trD, aD, a2D = _s(_trace(D)), _s(double_dot(a, D)), _s(double_dot(a2, D))
    G = D @ np.concatenate([a, a2, M], axis=-1)  # [Da | Da² | DM], one stacked product
    Da_Da2, DM = G[..., :6], G[..., 6:]
    aDa_aDa2 = a @ Da_Da2  # [aDa | aDa²]
    aDa, aDa2 = aDa_aDa2[..., :3], aDa_aDa2[..., 3:]
    a2Da2 = a2 @ G[..., 3:6]
    return (
        b1 / 3.0 * (trD * _EYE + 2.0 * D)
        + aD * X1
        + trD * X2
        + a2D * X3
        + DM
        + _t(DM)
        + (2.0 / 3.0) * b3 * aDa
        + b5 / 3.0 * (aDa2 + _t(aDa2))
        + (2.0 / 3.0) * b6 * a2Da2
    )


def _orw3(a: NDArray, D: NDArray) -> NDArray:
    if not np.all(np.isfinite(a)):  # eigh would fail with "did not converge"
        raise ValueError("orw3 closure: non-finite entries in the orientation tensor")
    lam, R = np.linalg.eigh(a)  # ascending; ORW3 wants λ1 >= λ2 >= λ3
    lam, R = lam[..., ::-1], R[..., ::-1]
    l1, l2, l3 = lam[..., 0], lam[..., 1], lam[..., 2]
    A11, A22, A33 = _polynomial(l1, l2, ORW3_POWERS, ORW3_COEFFICIENTS)
    # A_ijkk = a_ij in the eigenframe: A_iiii + Σ_{j≠i} A_iijj = λ_i, solved for the A_iijj.
    A23 = 0.5 * (-l1 + l2 + l3 + A11 - A22 - A33)
    A13 = 0.5 * (l1 - l2 + l3 - A11 + A22 - A33)
    A12 = 0.5 * (l1 + l2 - l3 - A11 - A22 + A33)
    M = np.stack(
        [
            np.stack([A11, A12, A13], axis=-1),
            np.stack([A12, A22, A23], axis=-1),
            np.stack([A13, A23, A33], axis=-1),
        ],
        axis=-2,
    )
    Dp = _t(R) @ D @ R
    # Orthotropic A in its frame: (A:D')_ii = Σ_j A_iijj D'_jj, (A:D')_ij = 2 A_iijj D'_ij (i≠j).
    ADp = 2.0 * M * Dp
    idx = np.arange(3)
    ADp[..., idx, idx] = (M @ Dp[..., idx, idx, None])[..., 0]
    return R @ ADp @ _t(R)


_CLOSURE_FUNCTIONS: dict[str, Callable[[NDArray, NDArray], NDArray]] = {
    "quadratic": _quadratic,
    "linear": _linear,
    "hybrid": _hybrid,
    "ibof": _ibof,
    "orw3": _orw3,
}

CLOSURES: tuple[str, ...] = tuple(_CLOSURE_FUNCTIONS)


def contract(a: ArrayLike, D: ArrayLike, closure: str = "quadratic") -> NDArray[np.float64]:
    """Fourth-order orientation tensor, closed from ``a``, contracted with D: (A:D)_ij.

    Parameters
    ----------
    a : array_like, shape (..., 3, 3)
        Second-order orientation tensor (symmetric, unit trace).
    D : array_like, shape (..., 3, 3)
        Tensor to contract with (a strain rate); only its symmetric part is used.
        Leading axes broadcast against those of ``a``; whatever depends on a alone (invariants,
        eigenframe) is computed once per ``a``, so ``a`` of shape (n, 1, 3, 3) against D of
        shape (m, 3, 3) costs n closures, not n m.
    closure : {"quadratic", "linear", "hybrid", "ibof", "orw3"}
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
    Advani & Tucker (1990), https://doi.org/10.1122/1.550133 (hybrid);
    Chung & Kwon (2002), https://doi.org/10.1122/1.1423312 (ibof);
    Chung & Kwon (2001), https://doi.org/10.1002/pc.10566 (orw3).
    """
    check_closure(closure)
    a = np.asarray(a, dtype=float)
    D = np.asarray(D, dtype=float)
    D = 0.5 * (D + _t(D))
    return _CLOSURE_FUNCTIONS[closure](a, D)
