"""Axisymmetric kinematics: velocity gradient, strain rate and spin in (r, θ, z).

The flow is axisymmetric and swirl-free, v = (v_r, 0, v_z)(r, z). With the convention
L_ij = ∂v_i/∂x_j (physical components in the cylindrical basis, order r, θ, z),

    L = [[∂v_r/∂r, 0,       ∂v_r/∂z],
         [0,       v_r / r, 0      ],
         [∂v_z/∂r, 0,       ∂v_z/∂z]],

D = sym L (the seed's eq. 13) and Ω = skw L (the seed's eq. 14). Tensors live on the trailing
axes (..., 3, 3); every leading axis is a point.

References
----------
Cueto E., Ma A. W. K., Chinesta F., Mackley M. R. (2008). Numerical simulation of spin coating
processes involving functionalised carbon nanotube suspensions. Int. J. Mater. Form. 1, 89–99.
https://doi.org/10.1007/s12289-008-0377-5
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["AXIS_TOL", "velocity_gradient", "strain_rate", "spin"]

# A point with |r| <= AXIS_TOL is on the axis and gets the limit v_r/r -> ∂v_r/∂r (v_r = 0
# there, so v_r ≈ r ∂v_r/∂r). 1e-14 (in the caller's length unit, metres in SI) is far below
# any node spacing (≥ 1e-7 m for films of micrometres, ≥ 1e-4 in dimensionless units) yet well
# above the round-off that a node placed on the axis can pick up while moving (~eps·R, about
# 1e-19 m for R ~ 1 mm and 2e-16 for R ~ 1): axis nodes are caught, interior ones never are.
AXIS_TOL = 1e-14


def velocity_gradient(
    r: ArrayLike,
    v_r: ArrayLike,
    dvr_dr: ArrayLike,
    dvr_dz: ArrayLike,
    dvz_dr: ArrayLike,
    dvz_dz: ArrayLike,
) -> NDArray[np.float64]:
    """Velocity gradient L_ij = ∂v_i/∂x_j of an axisymmetric swirl-free flow.

    Parameters
    ----------
    r : array_like, shape (...)
        Radial coordinate of each point (r >= 0).
    v_r : array_like, shape (...)
        Radial velocity at the points (enters the hoop term v_r / r).
    dvr_dr, dvr_dz, dvz_dr, dvz_dz : array_like, shape (...)
        Derivatives ∂v_r/∂r, ∂v_r/∂z, ∂v_z/∂r, ∂v_z/∂z at the points.
        All six inputs broadcast against each other.

    Returns
    -------
    L : ndarray, shape (..., 3, 3)
        Components in the order (r, θ, z). ``L[..., 1, 1] = v_r / r`` away from the axis and
        ``∂v_r/∂r`` where ``|r| <= AXIS_TOL`` (the limit for a field with v_r = 0 on the axis).

    References
    ----------
    Cueto et al. (2008), eqs. 12–14, https://doi.org/10.1007/s12289-008-0377-5
    """
    r, v_r, drr, drz, dzr, dzz = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (r, v_r, dvr_dr, dvr_dz, dvz_dr, dvz_dz))
    )
    on_axis = np.abs(r) <= AXIS_TOL
    # Divide only off the axis (no 0/0 warnings); on the axis take the limit.
    safe_r = np.where(on_axis, 1.0, r)
    hoop = np.where(on_axis, drr, v_r / safe_r)

    L = np.zeros(r.shape + (3, 3))
    L[..., 0, 0] = drr
    L[..., 0, 2] = drz
    L[..., 1, 1] = hoop
    L[..., 2, 0] = dzr
    L[..., 2, 2] = dzz
    return L


def strain_rate(L: ArrayLike) -> NDArray[np.float64]:
    """Strain-rate tensor D = (L + Lᵀ)/2 (seed eq. 13), shape (..., 3, 3) like L_ij = ∂v_i/∂x_j.

    References: Cueto et al. (2008), https://doi.org/10.1007/s12289-008-0377-5
    """
    L = np.asarray(L, dtype=float)
    return 0.5 * (L + np.swapaxes(L, -1, -2))


def spin(L: ArrayLike) -> NDArray[np.float64]:
    """Spin tensor Ω = (L − Lᵀ)/2 (seed eq. 14), so Ω_rz = ½(∂v_r/∂z − ∂v_z/∂r); shape of L.

    References: Cueto et al. (2008), https://doi.org/10.1007/s12289-008-0377-5
    """
    L = np.asarray(L, dtype=float)
    return 0.5 * (L - np.swapaxes(L, -1, -2))
