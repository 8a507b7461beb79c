"""Solvent evaporation and the solids it leaves: Meyerhofer's model on the thin film.

The film carries two thicknesses per unit area: the total h and the solids s = c h (c the solids
volume fraction, uniform across the depth). The solvent L = h − s evaporates at the rate E
[m/s] while it lasts; the solids are conserved and move with the flow:

    h_t + (1/r)(r q)_r = −E χ,   s_t + (1/r)(r q c)_r = 0,   q = m(h, c) χ (ρω² r − p_r).

χ = L / (L + δ) is the drying switch: 1 while solvent remains, 0 once the solvent is gone, so a
dry film neither evaporates nor flows (it is solid). δ = ``DRY_RAMP`` (s + b) is a thickness
a million times thinner than the solids (b the precursor film), so χ differs from the sharp
switch H(L) only in the last 1e-6 of the solids thickness: that is what the uniform-film check
of ``tests/test_thin_film_evaporation.py`` holds to 1e-3 against the sharp model integrated
with an event.

The viscosity depends on the solids fraction through a named law (``VISCOSITY_LAWS``):
``"constant"`` η(c) = η₀, or ``"exponential"`` η(c) = η₀ exp(β (c − c₀)), the exponential rise
of a resist's viscosity with its solids content in the form Flack et al. fitted (β is the
user's fit of the material; η₀ is ``fluid.viscosity``, the viscosity at the initial c₀).

Meyerhofer's two-stage estimate of the dry thickness: flow alone thins the film until the
solvent's outflow 2K h³ (1 − c₀) equals E, then evaporation alone takes the solvent away:
h_f ≈ c₀ (3η E / (2 (1 − c₀) ρ ω²))^{1/3} (:func:`meyerhofer_thickness`), valid when the
initial film is much thicker than that transition thickness and c₀ is small.

References
----------
Meyerhofer D. (1978). J. Appl. Phys. 49, 3993–3997. https://doi.org/10.1063/1.325357
Flack W. W., Soong D. S., Bell A. T., Hess D. W. (1984). J. Appl. Phys. 56, 1199–1206.
https://doi.org/10.1063/1.334049
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nem.choices import VISCOSITY_LAWS

#: The drying switch's ramp as a fraction of the solids (plus precursor) thickness: the part of
#: the dry thickness the smooth switch may misplace (well below the checks' 1e-3).
DRY_RAMP = 1e-6
#: A cell is dry when its solvent is below this fraction of its solids (plus precursor)
#: thickness: ten ramps, where evaporation still runs at 10/11 of E, so the time to get there
#: is the sharp model's to within a ramp.
DRY_END = 10.0 * DRY_RAMP


def viscosity_factor(c: NDArray, *, law: str, exponent: float, c0: float) -> NDArray:
    """η(c)/η₀ of the viscosity law ``law`` (see the module docstring)."""
    if law == "constant":
        return np.ones_like(c)
    if law == "exponential":
        return np.exp(exponent * (c - c0))
    raise ValueError(f"viscosity law {law!r} is not known: choose one of {VISCOSITY_LAWS}")


def drying_switch(solvent: NDArray, solids: NDArray, precursor: float) -> NDArray:
    """χ = L / (L + δ), δ = DRY_RAMP (s + b): 1 while solvent remains, → 0 as it runs out."""
    ramp = DRY_RAMP * (solids + precursor)
    # solvent can undershoot zero by round-off of the integrator: the switch stays in [0, 1)
    return np.maximum(solvent, 0.0) / (np.maximum(solvent, 0.0) + ramp)


def is_dry(solvent: NDArray, solids: NDArray, precursor: float) -> bool:
    """Whether every cell's solvent is below DRY_END of its solids (plus precursor)."""
    return bool(np.all(solvent <= DRY_END * (solids + precursor)))


def meyerhofer_thickness(
    *, rate: float, solids_fraction: float, viscosity: float, density: float, omega: float
) -> float:
    """Meyerhofer's dry thickness h_f = c₀ (3η E / (2 (1 − c₀) ρ ω²))^{1/3} [m].

    References
    ----------
    Meyerhofer (1978), eq. 6. https://doi.org/10.1063/1.325357
    """
    c0 = solids_fraction
    return c0 * (3.0 * viscosity * rate / (2.0 * (1.0 - c0) * density * omega**2)) ** (1.0 / 3.0)


def transition_thickness(*, rate: float, viscosity: float, density: float, omega: float) -> float:
    """h* = (3η E / (2 ρ ω²))^{1/3}: where flow thinning 2K h³ equals E (Meyerhofer's h_f / c₀
    at c₀ → 0) [m]."""
    return (3.0 * viscosity * rate / (2.0 * density * omega**2)) ** (1.0 / 3.0) if rate else 0.0
