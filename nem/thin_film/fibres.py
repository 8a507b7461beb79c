"""Fibres in the thin film, reduced: the steady-shear apparent viscosity at the wall shear stress.

A quasi-steady model: the orientation is taken as the steady simple-shear orientation of the
closure (``nem.physics.rheology``) at the local wall shear rate γ̇_w, at every instant (fibres
that relax at once), and the film's viscosity across its whole depth is η_a(γ̇_w), the
apparent shear viscosity there. The wall shear stress is known from the driving force alone,
τ_w = |G| h (G = ρω² r − ∂p/∂r), so γ̇_w solves η_a(γ̇_w) γ̇_w = τ_w: :class:`FlowCurve`
tabulates φ = η_a/η against ψ = φ γ̇ = τ_w/η once per run and interpolates it in log–log.
The depth-uniform wall value is the model's approximation (the shear rate falls to zero at
the free surface); ``verification/study_regime_map.py`` measures what it gives against NEM.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nem.errors import InputError

#: Tabulated Péclet numbers γ̇/D_r: from where the suspension is still isotropic to nearly full
#: alignment (φ within 1e-5 of 1 at both ends for the quadratic closure and k ≈ 1; beyond
#: 1e6 the Newton solve of the fitted closures stalls).
PECLET = np.logspace(-4.0, 6.0, 101)


class FlowCurve:
    """φ(τ/η) = η_a/η of the steady shear of the suspension, and a's extreme eigenvalues.

    Parameters
    ----------
    Np, Dr, k, closure
        The ``[suspension]`` of the scene (Dr > 0).
    """

    def __init__(self, *, Np: float, Dr: float, k: float, closure: str):
        if not Dr > 0:
            raise InputError(
                f"suspension.Dr = {Dr!r} is not allowed with suspension.Np > 0 and --solver "
                "lubrication: the steady-shear viscosity needs Dr > 0 [1/s]"
            )
        from nem.physics.constitutive import stress
        from nem.physics.rheology import shear_velocity_gradient, steady_shear_orientation

        rate = PECLET * Dr
        try:
            a = steady_shear_orientation(rate, Dr=Dr, k=k, closure=closure)
        except RuntimeError as exc:  # a fitted closure's Newton solve that finds no state
            raise InputError(
                f"suspension.closure = {closure!r} is not allowed with --solver lubrication "
                f"here: its steady shear has no solution on the table ({exc}); use the "
                '"quadratic" closure or --solver nem'
            ) from None
        # η_a/η = σ_12 per unit shear rate at the steady a (as rheology.apparent_shear_viscosity)
        unit = shear_velocity_gradient(np.ones_like(rate))
        phi = stress(unit, 0.0, a, eta=1.0, Np=Np, closure=closure)[..., 0, 1]
        psi = phi * rate
        if np.any(np.diff(psi) <= 0):
            raise InputError(
                f"suspension (Np = {Np!r}, closure = {closure!r}): the steady shear stress is "
                "not increasing in the shear rate, so the wall shear rate of the thin-film model "
                "is not unique; use --solver nem or fem-*"
            )
        eig = np.linalg.eigvalsh(a)
        self._log_psi = np.log(psi)
        self._log_phi = np.log(phi)
        self._eig_min, self._eig_max = eig[:, 0], eig[:, -1]

    def factor(self, stress_per_eta: NDArray) -> NDArray:
        """φ = η_a/η at the wall stress τ_w/η [1/s]; beyond the table its end values."""
        x = np.log(np.maximum(stress_per_eta, 1e-300))  # τ = 0 (the axis): the isotropic end
        return np.exp(np.interp(x, self._log_psi, self._log_phi))

    def eigenvalues(self, stress_per_eta: NDArray) -> tuple[NDArray, NDArray]:
        """The smallest and largest eigenvalue of the steady a at the wall stress τ_w/η."""
        x = np.log(np.maximum(stress_per_eta, 1e-300))
        return (
            np.interp(x, self._log_psi, self._eig_min),
            np.interp(x, self._log_psi, self._eig_max),
        )
