"""The axisymmetric thin-film equation on a spinning plate, by finite volumes in r.

    h_t + (1/r)(r q)_r = −E χ,   q = h³ χ / (3 η) · G,   G = ρω² r − ∂p/∂r,
    p = ρ g h − γ κ(h),   κ = (1/r)(r h_r)_r   (small slopes),

and with solids s = c h: s_t + (1/r)(r q c)_r = 0 (``nem.thin_film.evaporation`` for χ, E and
η(c); ``nem.thin_film.fibres`` for the fibres' factor on η). Cells [r_{i−½}, r_{i+½}] of a
uniform grid hold the averages h_i, s_i; the cell's measure is A_i = (r_{i+½}² − r_{i−½}²)/2,
so a uniform film's outflow (1/r)(r ρω² r h³)_r/(3η) = 2K h³ is exact on any grid. The face
flux is G_f times the mobility of the upwind cell (the one G_f flows from): with γ = 0 the
equation is a hyperbolic conservation law whose characteristics run outward, and upwinding
keeps the drop's edge (a shock) monotone; it is first order, the rate that
``tests/test_thin_film.py`` fits. No flux crosses the axis; the outer face lets the film leave
(the window r <= R of an infinite film for ``lateral`` other than ``"free"``, the precursor
film for a drop), with ∂p/∂r = 0 there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nem.thin_film.evaporation import drying_switch, viscosity_factor
from nem.thin_film.fibres import FlowCurve


@dataclass(frozen=True)
class Grid:
    """A uniform grid of ``n`` cells on [0, radius]: faces (n + 1,), centres and measures (n,)."""

    faces: NDArray
    centres: NDArray
    measure: NDArray  # A_i = (r_{i+½}² − r_{i−½}²) / 2 = ∫ r dr over the cell

    @classmethod
    def uniform(cls, radius: float, n: int) -> Grid:
        faces = np.linspace(0.0, radius, n + 1)
        return cls(faces, 0.5 * (faces[1:] + faces[:-1]), 0.5 * np.diff(faces**2))

    @property
    def width(self) -> float:
        return float(self.faces[1] - self.faces[0])


@dataclass(frozen=True)
class Physics:
    """The coefficients of the equation (SI): fluid, evaporation, fibres, precursor."""

    viscosity: float
    density: float
    omega: float
    gravity: float = 0.0
    surface_tension: float = 0.0
    rate: float = 0.0  # E, solvent evaporation [m/s]
    solids_fraction: float = 0.0  # c₀
    viscosity_law: str = "constant"
    viscosity_exponent: float = 0.0
    precursor: float = 0.0  # b [m], the smallest thickness the switch measures against
    flow_curve: FlowCurve | None = None  # fibres (N_p > 0): η_a/η at the wall stress


class FilmEquation:
    """The right-hand side dy/dt = F(y) and its sparsity, y = h or y = (h₀, s₀, h₁, s₁, …).

    ``solids`` tracks s (evaporation or a solids-dependent viscosity); without it c = c₀.
    """

    def __init__(self, grid: Grid, physics: Physics, *, solids: bool):
        self.grid, self.physics, self.solids = grid, physics, solids
        self.fields = 2 if solids else 1
        self._inner = grid.faces[1:-1]

    # -- pieces -------------------------------------------------------------------------------
    def split(self, y: NDArray) -> tuple[NDArray, NDArray]:
        """(h, s) from the state; s = c₀ h without solids."""
        if self.solids:
            return y[0::2], y[1::2]
        return y, self.physics.solids_fraction * y

    def curvature(self, h: NDArray) -> NDArray:
        """κ_i = (1/A_i)(r_{i+½} h_r − r_{i−½} h_r) with h_r = 0 on the axis and the outer face."""
        g = self.grid
        flux = np.zeros(len(h) + 1)
        flux[1:-1] = self._inner * np.diff(h) / g.width
        return np.diff(flux) / g.measure

    def pressure(self, h: NDArray) -> NDArray:
        """p = ρ g h − γ κ(h) in each cell (the gauge: zero on a flat film without gravity)."""
        ph = self.physics
        p = ph.density * ph.gravity * h
        if ph.surface_tension > 0.0:
            p = p - ph.surface_tension * self.curvature(h)
        return p

    def driving_force(self, h: NDArray) -> NDArray:
        """G_f = ρω² r_f − ∂p/∂r on every face but the axis (n,); ∂p/∂r = 0 on the outer face."""
        ph, g = self.physics, self.grid
        force = ph.density * ph.omega**2 * g.faces[1:]
        if ph.gravity > 0.0 or ph.surface_tension > 0.0:
            force[:-1] -= np.diff(self.pressure(h)) / g.width
        return force

    def face_fluxes(self, h: NDArray, s: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """Volume and solids fluxes q_f, (q c)_f through the faces r_{1..n}, and φ of the fibres.

        The face takes the mobility h³ χ / (3 η(c) φ) and the fraction c of its upwind cell.
        """
        ph = self.physics
        force = self.driving_force(h)
        up = np.arange(len(h))  # the cell a face's flow comes from: its left one, or its right
        up[:-1] += force[:-1] < 0.0
        hu, su = h[up], s[up]
        c = su / hu
        eta = ph.viscosity * viscosity_factor(
            c, law=ph.viscosity_law, exponent=ph.viscosity_exponent, c0=ph.solids_fraction
        )
        phi = np.ones_like(hu)
        if ph.flow_curve is not None:
            phi = ph.flow_curve.factor(np.abs(force) * hu / eta)  # τ_w / η
        mobility = hu**3 / (3.0 * eta * phi)
        if self.solids:
            mobility = mobility * drying_switch(hu - su, su, ph.precursor)
        q = mobility * force
        return q, q * c, phi

    def divergence(self, flux: NDArray) -> NDArray:
        """(1/r)(r q)_r per cell from the fluxes through faces 1..n (none through the axis)."""
        g = self.grid
        rq = np.concatenate(([0.0], g.faces[1:] * flux))
        return np.diff(rq) / g.measure

    # -- the system ---------------------------------------------------------------------------
    def rhs(self, _t: float, y: NDArray) -> NDArray:
        """dy/dt."""
        h, s = self.split(y)
        q, qs, _ = self.face_fluxes(h, s)
        dh = -self.divergence(q)
        if not self.solids:
            return dh
        ph = self.physics
        if ph.rate > 0.0:
            dh -= ph.rate * drying_switch(h - s, s, ph.precursor)
        out = np.empty_like(y)
        out[0::2], out[1::2] = dh, -self.divergence(qs)
        return out

    @property
    def block(self) -> int:
        """The Jacobian's block size: dy_i/dt depends on the cells within 1 (2 with γ > 0) of
        cell i, so blocks of that many cells (all fields) couple only to their neighbours."""
        reach = 2 if self.physics.surface_tension > 0.0 else 1
        return reach * self.fields
