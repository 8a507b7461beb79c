"""A manufactured solution of the fibre-suspension Stokes problem (N_p ≠ 0), derived with sympy.

The strong equations of DESIGN §1 in axisymmetric coordinates (r, θ, z), no swirl:

    (div σ)_r = ∂σ_rr/∂r + ∂σ_rz/∂z + (σ_rr − σ_θθ)/r,
    (div σ)_z = ∂σ_rz/∂r + ∂σ_zz/∂z + σ_rz/r,
    div σ + f = 0,    div v = ∂v_r/∂r + v_r/r + ∂v_z/∂z = 0,
    σ = −p I + 2η (D + N_p (a:D) a)            (quadratic closure, the seed's eq. 3).

The velocity comes from a Stokes stream function ψ = r² g(r, z), v_r = −(1/r) ∂ψ/∂z,
v_z = (1/r) ∂ψ/∂r, so div v = 0 identically, v_r = 0 on the axis and (g a function of r²) the
field is smooth there:

    g = exp(−r²/2) sin(1 + z),
    v_r = −r exp(−r²/2) cos(1 + z),  v_z = (2 − r²) exp(−r²/2) sin(1 + z),  p = cos(3r²/2) sin(2z),

and the orientation is a fixed, spatially varying field, symmetric, of unit trace and positive
semi-definite (eigenvalues (1 − s)/3, (1 − s)/3, (1 + 2s)/3 with 0 ≤ s < 1), isotropic on the axis:

    a = (1 − s) I/3 + s n⊗n,  n = (cos φ, 0, sin φ),  s = 0.9 r²/(0.5 + r²),  φ = 0.5 r + 0.7 z.

The body force f = −div σ is derived symbolically; its hoop terms carry 1/r factors that cancel
(every r-odd factor is written out), so f is evaluated by plain numpy on the axis too. The traction
of the exact solution on a boundary with normal n is σ·n with σ built by
``nem.physics.constitutive.stress`` (fibre term included): the law has one home, and
``tests/test_manufactured.py`` checks div σ + f = 0 numerically with that function.

sympy is a dev dependency, imported here only.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray

from nem.exact_solutions import ExactSolution
from nem.physics import constitutive, kinematics

ETA = 1.0  # dimensionless viscosity
NP = 7.0  # the seed's particle number (DESIGN §1)
R_MAX, H_MAX = 1.0, 1.0  # the rectangle [0, 1] × [0, 1]


@dataclass(frozen=True)
class FibreExactSolution(ExactSolution):
    """An ``ExactSolution`` whose stress includes the fibre term 2η N_p A:D (fixed field a).

    ``orientation(r, z) -> a`` of shape (..., 3, 3); ``stress`` and hence ``traction`` use
    ``nem.physics.constitutive.stress``.
    """

    orientation: Callable[[NDArray, NDArray], NDArray] | None = None
    Np: float = 0.0
    closure: str = "quadratic"

    def stress(self, r: NDArray, z: NDArray) -> NDArray[np.float64]:
        """σ = −p I + 2η (D + N_p A:D), shape (..., 3, 3)."""
        r, z = np.broadcast_arrays(np.asarray(r, float), np.asarray(z, float))
        L = kinematics.velocity_gradient(r, self.velocity(r, z)[0], *self.gradient(r, z))
        a = self.orientation(r, z) if self.Np else None
        return constitutive.stress(
            L, self.pressure(r, z), a, eta=self.eta, Np=self.Np, closure=self.closure
        )


@dataclass(frozen=True)
class Manufactured:
    """The exact solution, its orientation field a(r, z) and the derived body force f(r, z)."""

    exact: FibreExactSolution
    orientation: Callable[[NDArray, NDArray], NDArray]
    body_force: Callable[[NDArray, NDArray], tuple[NDArray, NDArray]]
    Np: float
    eta: float
    formulas: dict[str, str]


def _vectorise(fn, *shape_like):
    """Broadcast a lambdified expression (which may return a scalar constant) to r's shape."""

    def wrapped(r, z):
        r, z = np.broadcast_arrays(np.asarray(r, float), np.asarray(z, float))
        return np.broadcast_to(np.asarray(fn(r, z), float), r.shape).copy()

    return wrapped


@cache
def manufactured(Np: float = NP, eta: float = ETA) -> Manufactured:
    """Derive the manufactured solution (cached: sympy runs once per (Np, eta))."""
    import sympy as sp

    r, z = sp.symbols("r z", nonnegative=True)
    E = sp.exp(-(r**2) / 2)
    # ψ = r² g, g = E sin(1 + z): v_r = −r ∂g/∂z, v_z = 2g + r ∂g/∂r, written with r factored
    # out so that every quotient by r below cancels symbolically.
    vr = -r * E * sp.cos(1 + z)
    vz = (2 - r**2) * E * sp.sin(1 + z)
    p = sp.cos(sp.Rational(3, 2) * r**2) * sp.sin(2 * z)
    s = sp.Rational(9, 10) * r**2 / (sp.Rational(1, 2) + r**2)
    phi = r / 2 + sp.Rational(7, 10) * z
    n = sp.Matrix([sp.cos(phi), 0, sp.sin(phi)])
    a = (1 - s) * sp.eye(3) / 3 + s * n * n.T

    vr_over_r = sp.cancel(vr / r)
    L = sp.Matrix(
        [
            [sp.diff(vr, r), 0, sp.diff(vr, z)],
            [0, vr_over_r, 0],
            [sp.diff(vz, r), 0, sp.diff(vz, z)],
        ]
    )
    D = (L + L.T) / 2
    a_dd_D = sum(a[i, j] * D[i, j] for i in range(3) for j in range(3))
    sigma = -p * sp.eye(3) + 2 * eta * (D + Np * a_dd_D * a)
    # Hoop quotients: (σ_rr − σ_θθ)/r and σ_rz/r. Both numerators are O(r) (D_rr − D_θθ, D_rz)
    # or O(r²) (a_rr − a_θθ, a_rz) near the axis; expanding makes each term a product in which
    # the explicit r factors meet the 1/r and cancel (checked on the axis below).
    hoop_r = sp.expand((sigma[0, 0] - sigma[1, 1]) / r)
    hoop_z = sp.expand(sigma[0, 2] / r)
    div_r = sp.diff(sigma[0, 0], r) + sp.diff(sigma[0, 2], z) + hoop_r
    div_z = sp.diff(sigma[0, 2], r) + sp.diff(sigma[2, 2], z) + hoop_z
    fr, fz = -div_r, -div_z
    for name, expr in (("hoop_r", hoop_r), ("hoop_z", hoop_z)):
        if any(term.subs(r, 0).has(sp.zoo, sp.nan, sp.oo) for term in sp.Add.make_args(expr)):
            raise ArithmeticError(f"manufactured: {name} is singular on the axis: {expr}")
    div_v = sp.expand(sp.diff(vr, r) + vr_over_r + sp.diff(vz, z))
    if div_v != 0:
        raise ArithmeticError(f"manufactured: div v = {div_v}, expected 0")

    def lam(expr):
        return _vectorise(sp.lambdify((r, z), expr, "numpy"))

    f_vr, f_vz, f_p = lam(vr), lam(vz), lam(p)
    grads = [lam(sp.diff(vr, r)), lam(sp.diff(vr, z)), lam(sp.diff(vz, r)), lam(sp.diff(vz, z))]
    f_fr, f_fz = lam(fr), lam(fz)
    comps = [[lam(a[i, j]) for j in range(3)] for i in range(3)]

    def orientation(rr, zz):
        rr, zz = np.broadcast_arrays(np.asarray(rr, float), np.asarray(zz, float))
        return np.stack([np.stack([c(rr, zz) for c in row], -1) for row in comps], -2)

    exact = FibreExactSolution(
        velocity=lambda rr, zz: (f_vr(rr, zz), f_vz(rr, zz)),
        gradient=lambda rr, zz: tuple(g(rr, zz) for g in grads),
        pressure=f_p,
        eta=float(eta),
        orientation=orientation,
        Np=float(Np),
    )
    formulas = {
        "v_r": sp.sstr(vr),
        "v_z": sp.sstr(vz),
        "p": sp.sstr(p),
        "s": sp.sstr(s),
        "phi": sp.sstr(phi),
    }
    return Manufactured(
        exact=exact,
        orientation=orientation,
        body_force=lambda rr, zz: (f_fr(rr, zz), f_fz(rr, zz)),
        Np=float(Np),
        eta=float(eta),
        formulas=formulas,
    )
