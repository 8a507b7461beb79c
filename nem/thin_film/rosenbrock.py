"""An L-stable Rosenbrock integrator of order 3 with an embedded order-2 estimate, on numpy alone.

For y' = F(y) (autonomous) and step H, with J = ∂F/∂y at the step's start and G = I/(γH) − J,

    G K_i = F(y₀ + Σ_{j<i} a_ij K_j) + Σ_{j<i} (c_ij / H) K_j,   i = 1, 2, 3,
    y₁ = y₀ + Σ m_i K_i,   error estimate Σ e_i K_i,

with the coefficients of Hairer & Wanner's ROS3 (γ ≈ 0.4359, the L-stable choice; stages 2
and 3 share one evaluation of F), in the notation of Sandu et al. (1997). One Jacobian and one
factor per step, three solves. The step is controlled on the weighted RMS of the estimate,
H_new = H min(6, max(0.2, 0.9 err^{-1/3})), no growth right after a rejection; a step whose
result is not finite, or whose ``admissible`` test fails (a film thinner than zero), is
rejected and shortened. ``tests/test_thin_film_integrator.py`` fits the order on exact
solutions.

References
----------
Hairer E., Wanner G. (1996). Solving Ordinary Differential Equations II, 2nd ed., §IV.7.
Sandu A., Verwer J. G., Blom J. G., Spee E. J., Carmichael G. R., Potra F. A. (1997).
Atmos. Environ. 31, 3459–3472. https://doi.org/10.1016/S1352-2310(97)83212-8
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from nem.thin_film.banded import BlockTridiagonal, difference_jacobian

GAMMA = 0.43586652150845899941601945119356
A21 = 1.0  # a31 = a21 and a32 = 0: stage 3 evaluates F where stage 2 did, so it reuses it
C21 = -1.0156171083877702091975600115545
C31, C32 = 4.0759956452537699824805835358067, 9.2076794298330791242156818474003
M = (1.0, 6.1697947043828245592553615689730, -0.42772256543218573326238373806514)
E = (0.5, -2.9079558716805469821718236208017, 0.22354069897811569627360909276199)
ORDER = 3.0  # the local order the estimate measures (the embedded method's plus one)
GROW, SHRINK, SAFETY = 6.0, 0.2, 0.9
MAX_REJECTIONS = 60  # in a row: then the step is hopeless and the run stops


class Rosenbrock:
    """Integrates y' = fun(y) from y0, on a block-tridiagonal Jacobian of ``block``-sized blocks.

    Parameters
    ----------
    fun : the right-hand side F(y)
    y0 : the initial state
    block : the Jacobian's block size (see ``nem.thin_film.banded``)
    rtol, atol : the error weights atol + rtol max(|y₀|, |y₁|) of each component
    admissible : whether a step's result may be accepted (beyond being finite)
    """

    def __init__(
        self,
        fun: Callable[[NDArray], NDArray],
        y0: NDArray,
        *,
        block: int,
        rtol: float,
        atol: float,
        admissible: Callable[[NDArray], bool] = lambda y: True,
    ):
        self.fun, self.block, self.rtol, self.atol = fun, block, rtol, atol
        self.admissible = admissible
        self.y = np.array(y0, dtype=float)
        self.t = 0.0
        self.steps = self.rejected = 0
        self._f = fun(self.y)
        scale = atol + rtol * np.abs(self.y)
        rate = _rms(self._f / scale)
        self.h = 0.01 / rate if rate > 0.0 else math.inf  # Hairer & Wanner's first guess

    def advance_to(self, target: float, until: Callable[[NDArray], bool] | None = None) -> NDArray:
        """Step until t = target (the last step shortened to land on it), or until ``until``
        holds for a step's result (``self.t`` is then that step's time); the state there."""
        while self.t < target:
            self._step(target)
            if until is not None and until(self.y):
                break
        return self.y

    def _step(self, target: float) -> None:
        jacobian = difference_jacobian(self.fun, self.y, self._f, self.block)
        last_rejected = False
        for _ in range(MAX_REJECTIONS):
            h = min(self.h, target - self.t)
            landing = h == target - self.t
            result = self._attempt(jacobian, h)
            if result is not None:
                y1, err = result
                if err <= 1.0:
                    factor = min(GROW, max(SHRINK, SAFETY * max(err, 1e-10) ** (-1.0 / ORDER)))
                    proposal = h * (min(factor, 1.0) if last_rejected else factor)
                    if landing and factor >= 1.0:  # a step cut short to land keeps its size
                        proposal = max(proposal, self.h)
                    self.h = proposal
                    self.t = target if landing else self.t + h
                    self.y, self._f = y1, self.fun(y1)
                    self.steps += 1
                    return
                factor = max(SHRINK, SAFETY * err ** (-1.0 / ORDER))
            else:
                factor = SHRINK
            self.h = h * min(factor, 0.9)
            self.rejected += 1
            last_rejected = True
        raise FloatingPointError(
            f"the Rosenbrock step was rejected {MAX_REJECTIONS} times in a row at t = "
            f"{self.t:.6g} (last step {self.h:.3g})"
        )

    def _attempt(self, jacobian: BlockTridiagonal, h: float) -> tuple[NDArray, float] | None:
        """One step of length h: (y₁, weighted error), or None if it cannot be taken."""
        y0, f0 = self.y, self._f
        with np.errstate(all="ignore"):
            try:
                factor = jacobian.shifted_factor(1.0 / (GAMMA * h))
                k1 = factor.solve(f0)
                f2 = self.fun(y0 + A21 * k1)
                k2 = factor.solve(f2 + (C21 / h) * k1)
                k3 = factor.solve(f2 + (C31 / h) * k1 + (C32 / h) * k2)
            except FloatingPointError:
                return None
            y1 = y0 + M[0] * k1 + M[1] * k2 + M[2] * k3
            if not (np.all(np.isfinite(y1)) and self.admissible(y1)):
                return None
            estimate = E[0] * k1 + E[1] * k2 + E[2] * k3
            scale = self.atol + self.rtol * np.maximum(np.abs(y0), np.abs(y1))
            err = _rms(estimate / scale)
        return (y1, err) if math.isfinite(err) else None


def _rms(x: NDArray) -> float:
    return float(np.sqrt(np.mean(x * x)))
