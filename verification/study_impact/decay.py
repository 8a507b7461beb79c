"""The decaying axial mode of a pipe: the inertia term and its time integration on a node cloud.

v_z = A J₀(λ₁ r/R) exp(−σ t), σ = ν λ₁²/R², v_r = 0, p = 0
(``nem.exact_solutions.bessel_decay``) is an exact Navier–Stokes solution: v does not depend on
z, so v·∇v = 0. On a piece 0 <= r <= R,
0 <= z <= H of the pipe with no slip on the wall r = R, v_r = 0 on the axis and the exact traction
σ·n (a shear traction ±η ∂v_z/∂r) on the two ends, it holds exactly on the piece too. The run
steps it with the stepper's pieces (α-shape, integration rule, ``nem.solver.inertia``,
``solve_stokes``): with ``move`` the nodes are carried with the flow (x ← x + Δt vⁿ, the
stepper's Euler update), so the piece shears and the velocity lives on moving material nodes;
without it the cloud stays put (v·∇v = 0 makes the two problems the same).

The amplitude a(t) is the projection of v_z on J₀(λ₁r/R) in L²(Ω; r dr dz); the decay rate is the
least-squares slope of −ln a over the run after the first FIT_SKIP of it (the shortest modes of
the interpolated initial field die out there).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import special

from nem import exact_solutions as exact
from nem.geometry.alpha_shape import alpha_shape
from nem.geometry.boundary import nearest_distances, on_line, plate_and_axis
from nem.geometry.delaunay import nodal_spacing
from nem.layout import initial_nodes
from nem.scene import Geometry
from nem.solver import inertia
from nem.solver.problem import SHAPE_FUNCTIONS, NemMethod, integration_rule
from nem.solver.stokes import solve_stokes, traction_vector

# Water in a 1 mm pipe: ν = 1e-6 m²/s, σ = ν λ₁² / R² ≈ 5.78 1/s.
RADIUS, HEIGHT, VISCOSITY, DENSITY = 1e-3, 0.5e-3, 1e-3, 1000.0
DEFAULT_METHOD = NemMethod()  # the scene defaults
# the fit leaves out the first 10 % of the run (transient of the higher discrete modes)
FIT_SKIP = 0.1


@dataclass(frozen=True)
class DecayRun:
    """One run: times, amplitudes a(t)/a(0), fitted and exact rates, final v_z at the nodes."""

    times: NDArray
    amplitude: NDArray
    fitted_rate: float
    exact_rate: float
    n_nodes: int
    final_amplitude: float

    @property
    def rate_error(self) -> float:
        """Relative error of the fitted decay rate."""
        return abs(self.fitted_rate / self.exact_rate - 1.0)


def cloud(nodes: int) -> NDArray:
    """The layered cloud of the piece (the flat film's layout: nodes on every side)."""
    piece = Geometry(shape="flat_film", height=HEIGHT, radius=RADIUS, nodes=nodes)
    return initial_nodes(piece)


def run_decay(
    nodes: int,
    dt: float,
    t_end: float,
    *,
    scheme: str = "bdf2",
    mass: str = "consistent",
    move: bool = True,
    method: NemMethod = DEFAULT_METHOD,
    shear_spacings: float = 1.0,
) -> DecayRun:
    """Step the decaying mode from t = 0 to ``t_end`` with steps ``dt`` on a ``nodes`` cloud.

    ``shear_spacings``: the amplitude is chosen so that the axis moves this many initial
    spacings further than the wall over the run (with ``move``).
    """
    x = cloud(nodes)
    h = nodal_spacing(x)
    rate = exact.bessel_decay_rate(RADIUS, eta=VISCOSITY, density=DENSITY)
    amplitude = shear_spacings * h * rate / (1.0 - np.exp(-rate * t_end))
    mode = lambda t: exact.bessel_decay(  # noqa: E731
        t, radius=RADIUS, eta=VISCOSITY, density=DENSITY, amplitude=amplitude
    )
    spacing = nearest_distances(x)
    wall = on_line(x[:, 0], RADIUS, spacing)
    axis = plate_and_axis(x, spacing)[1] & ~wall
    n = len(x)
    v = np.column_stack(mode(0.0).velocity(*x.T))
    v[wall] = 0.0
    history = inertia.VelocityHistory(v)
    steps = round(t_end / dt)
    rule = integration_rule(alpha_shape(x, method.alpha, h=h), method)
    times, amps = [0.0], [_amplitude(rule, x, v)]
    for k in range(1, steps + 1):
        if move:
            x = x + dt * history.current
            x[axis, 0] = 0.0  # v_r = 0 on the axis is exact; remove round-off drift
        t = k * dt
        domain = alpha_shape(x, method.alpha, h=h)
        rule = integration_rule(domain, method)
        block, load = inertia.inertia_terms(
            rule, history, dt, density=DENSITY, scheme=scheme, mass=mass
        )
        ends = domain.boundary_edges[~wall[domain.boundary_edges].all(axis=1)]
        ends = ends[~axis[ends].all(axis=1)]
        load = load + traction_vector(x, ends, mode(t).traction)
        fixed = np.concatenate([np.flatnonzero(wall), n + np.flatnonzero(wall)])
        fixed = np.concatenate([fixed, np.flatnonzero(axis)])
        sol = solve_stokes(
            domain,
            rule,
            SHAPE_FUNCTIONS[method.interpolant],
            eta=VISCOSITY,
            body_force=(np.zeros(len(rule.source_points)), np.zeros(len(rule.source_points))),
            fixed=(fixed, np.zeros(len(fixed))),
            pressure=method.pressure,
            load=load,
            stabilisation=method.stabilisation,
            mass=block,
        )
        history = history.advanced(sol.velocity, dt)
        times.append(t)
        amps.append(_amplitude(rule, x, sol.velocity))
    times, amps = np.array(times), np.array(amps) / amps[0]
    use = times >= FIT_SKIP * t_end
    fitted = -np.polyfit(times[use], np.log(amps[use]), 1)[0]
    return DecayRun(times, amps, float(fitted), rate, n, float(amps[-1]))


def _amplitude(rule, x: NDArray, v: NDArray) -> float:
    """Projection ∫ v_z J₀ r dΩ / ∫ J₀² r dΩ with the consistent mass matrix of the cloud."""
    m = inertia.mass_matrix(rule, "consistent")
    j0 = special.j0(exact.BESSEL_J0_ZERO * x[:, 0] / RADIUS)
    return float(v[:, 1] @ (m @ j0) / (j0 @ (m @ j0)))
