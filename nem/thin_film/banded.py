"""Block-tridiagonal matrices: the thin film's Jacobian by coloured differences, solved by cyclic
reduction, with numpy alone (no scipy import on the thin film's path).

The unknowns are grouped in blocks of ``k``; row block ``B`` couples only to blocks ``B − 1``,
``B`` and ``B + 1`` (the film's cells within ``reach`` of each other, ``k = reach × fields``).
:func:`difference_jacobian` builds such a matrix from ``3k`` evaluations of the right-hand side:
columns whose blocks differ by a multiple of 3 touch disjoint rows (Curtis, Powell & Reid 1974).
:class:`BlockTridiagonal` factors ``σI − J`` by block cyclic reduction (Heller 1976): every level
eliminates the even blocks at once (vectorised over blocks), halving the system, so a factor is
``log₂ m`` numpy passes and each solve replays them on a right-hand side. Reduction is Gaussian
elimination without pivoting on the odd–even reordered matrix, stable where ``σI − J`` is
block diagonally dominant, as for the upwinded film at any step (an M-matrix); a singular or
non-finite factor raises ``FloatingPointError``, on which the integrator shortens its step.
``tests/test_thin_film_integrator.py`` checks it against numpy's dense solve.

References
----------
Curtis A. R., Powell M. J. D., Reid J. K. (1974). IMA J. Appl. Math. 13, 117–119.
Heller D. (1976). SIAM J. Numer. Anal. 13, 484–496. https://doi.org/10.1137/0713042
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray


class BlockTridiagonal:
    """``bands`` (3, m, k, k): the blocks left of, on and right of the diagonal of row block B."""

    def __init__(self, bands: NDArray):
        self.bands = bands
        self.m, self.k = bands.shape[1], bands.shape[2]

    def matvec(self, x: NDArray) -> NDArray:
        """A x for x of size m k."""
        lower, diag, upper = self.bands
        xb = x.reshape(self.m, self.k)
        y = np.einsum("bij,bj->bi", diag, xb)
        y[1:] += np.einsum("bij,bj->bi", lower[1:], xb[:-1])
        y[:-1] += np.einsum("bij,bj->bi", upper[:-1], xb[1:])
        return y.reshape(-1)

    def shifted_factor(self, sigma: float) -> CyclicReduction:
        """The cyclic-reduction factor of σI − A."""
        lower, diag, upper = -self.bands
        diag = diag + sigma * np.eye(self.k)
        return CyclicReduction(lower, diag, upper)


class CyclicReduction:
    """A factored block-tridiagonal system; :meth:`solve` gives x of A x = b (see the module).

    Blocks of size 1 are kept as plain (m,) arrays: the reduction is then elementwise.
    """

    def __init__(self, lower: NDArray, diag: NDArray, upper: NDArray):
        m, k = diag.shape[:2]
        size = 1 << int(m).bit_length()  # blocks padded to 2^p − 1 >= m: both neighbours exist
        shape = (size - 1,) if k == 1 else (size - 1, k, k)
        one = 1.0 if k == 1 else np.eye(k)
        padded = []
        for band, fill in ((lower, 0.0), (diag, one), (upper, 0.0)):
            full = np.empty(shape)
            full[:m] = band[:, 0, 0] if k == 1 else band
            full[m:] = fill
            padded.append(full)
        lower, diag, upper = padded
        lower[0] = 0.0
        upper[m - 1 :] = 0.0
        self.m, self.k, self.size = m, k, size - 1
        self.levels = []
        while len(diag) > 1:
            inv_even = _inverse(diag[0::2])
            l_even, u_even = lower[0::2], upper[0::2]
            alpha = _times(lower[1::2], inv_even[:-1])  # L_i D_{i−1}⁻¹
            beta = _times(upper[1::2], inv_even[1:])  # U_i D_{i+1}⁻¹
            diag = diag[1::2] - _times(alpha, u_even[:-1]) - _times(beta, l_even[1:])
            lower, upper = -_times(alpha, l_even[:-1]), -_times(beta, u_even[1:])
            self.levels.append((inv_even, l_even, u_even, alpha, beta))
        self.inv_last = _inverse(diag)

    def solve(self, b: NDArray) -> NDArray:
        """x of size m k."""
        k = self.k
        tail = () if k == 1 else (k,)
        rhs = np.zeros((self.size, *tail))
        rhs[: self.m] = b.reshape(self.m, *tail)
        kept = []
        for _, _, _, alpha, beta in self.levels:
            even = rhs[0::2]
            kept.append(even)
            rhs = rhs[1::2] - _apply(alpha, even[:-1]) - _apply(beta, even[1:])
        x = _apply(self.inv_last, rhs)
        zero = np.zeros((1, *tail))
        for (inv_even, l_even, u_even, _, _), even in zip(
            reversed(self.levels), reversed(kept), strict=True
        ):
            odd = np.concatenate([zero, x, zero])
            x_even = _apply(inv_even, even - _apply(l_even, odd[:-1]) - _apply(u_even, odd[1:]))
            full = np.empty((len(x_even) + len(x), *tail))
            full[0::2], full[1::2] = x_even, x
            x = full
        return x[: self.m].reshape(-1)


def difference_jacobian(
    fun: Callable[[NDArray], NDArray], y: NDArray, f0: NDArray, block: int
) -> BlockTridiagonal:
    """∂fun/∂y as a block-tridiagonal matrix of ``block``-sized blocks, by forward differences.

    ``fun``'s component a may depend only on the unknowns of its block and the two beside it;
    ``len(y)`` is padded to whole blocks (the padding's rows and columns are zero).
    """
    n, k = len(y), block
    m = -(-n // k)
    total = m * k
    y_pad = np.zeros(total)
    y_pad[:n] = y
    delta = np.sqrt(np.finfo(float).eps) * np.maximum(np.abs(y_pad), np.max(np.abs(y)) * 1e-3)
    bands = np.zeros((3, m, k, k))
    rows = np.arange(m)
    for colour in range(3):
        # the one perturbed block beside or on each row block: B − 1, B or B + 1
        column_block = rows - 1 + (colour - (rows - 1)) % 3
        offset = column_block - rows + 1
        valid = (column_block >= 0) & (column_block < m)
        for q in range(k):
            columns = np.arange(colour, m, 3) * k + q
            step = y_pad.copy()
            step[columns] += delta[columns]
            df = np.zeros(total)
            df[:n] = fun(step[:n]) - f0
            scale = delta[column_block[valid] * k + q]
            bands[offset[valid], rows[valid], :, q] = df.reshape(m, k)[valid] / scale[:, None]
    return BlockTridiagonal(bands)


def _inverse(blocks: NDArray) -> NDArray:
    """The blocks' inverses; a singular or non-finite block raises FloatingPointError."""
    if blocks.ndim == 1:
        with np.errstate(divide="ignore", invalid="ignore"):
            inverse = 1.0 / blocks
    else:
        try:
            inverse = np.linalg.inv(blocks)
        except np.linalg.LinAlgError as error:
            raise FloatingPointError(f"a singular block in cyclic reduction: {error}") from None
    if not np.all(np.isfinite(inverse)):
        raise FloatingPointError("a singular or non-finite block in cyclic reduction")
    return inverse


def _times(a: NDArray, b: NDArray) -> NDArray:
    """Blockwise products a_i b_i."""
    return a * b if a.ndim == 1 else a @ b


def _apply(blocks: NDArray, x: NDArray) -> NDArray:
    """Each block times its vector: (m, k, k) @ (m, k) -> (m, k), or elementwise for k = 1."""
    if blocks.ndim == 1:
        return blocks * x
    return np.einsum("bij,bj->bi", blocks, x)
