"""Two exact checks of the inertial stepper: free fall before contact, and the Stokes limit.

- Free fall: a drop off the plate under gravity, no contact during the run. Every node must
  have v = U − g t (v_r = 0) and the cloud must translate rigidly, both to round-off: K and G
  vanish on a uniform velocity (SCNI is exact on constants) and M·1 is the gravity load divided
  by ρg (``nem.solver.inertia.mass_matrix``), so backward differences are exact on a velocity
  linear in t. With the midpoint node update the positions are exact too (z = z₀ + Ut − gt²/2).
- Stokes limit: ρ → ε ρ at fixed body force ρg (gravity g/ε), on a drop resting on the plate
  (the Gaussian drop of the spin-coating scenes at ω = 0, spreading under gravity). The inertial
  run starts from rest and reaches the Stokes velocity within its first step (a time boundary
  layer ~ ερℓ²/η), so its step k + 1 is the Stokes run's step k; the largest relative velocity
  difference over the steps must fall like ε.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nem.registry import make_stepper
from nem.scene import Scene
from nem.solver.stepper import NemStepper
from verification.fits import loglog_slope


@dataclass(frozen=True)
class FreeFall:
    """Largest deviations from free fall over the run (relative to |U| and R₀)."""

    position_update: str
    steps: int
    velocity_error: float  # max |v_z − (U − g t)| / |U|
    radial_velocity: float  # max |v_r| / |U|
    shape_change: float  # max |Δx − Δx₀| / R₀, Δx the displacement of each node
    position_error: float  # max |Δz − (U t − g t²/2)| / R₀ of the mean displacement


def free_fall(
    scene: Scene, nodes: int, steps: int, position_update: str, solver: str = "nem"
) -> FreeFall:
    """Run ``steps`` steps of ``scene`` with the drop a radius above the plate (no contact),
    with a cloud ``solver`` (``nem.registry``: NEM or PFEM)."""
    scene = scene.with_overrides(
        {
            "geometry.nodes": nodes,
            "geometry.gap": scene.geometry.radius,
            "time.steps": steps,
            "time.position_update": position_update,
        }
    )
    g, u, dt, big = scene.fluid.gravity, scene.initial.velocity_z, scene.time.dt, scene.geometry
    if abs(u) * steps * dt + 0.5 * g * (steps * dt) ** 2 >= big.gap:
        raise ValueError("the free-fall run would reach the plate: fewer steps")
    stepper = make_stepper(scene, solver)
    stepper.solve()
    start = stepper.nodes.copy()
    worst = np.zeros(4)
    for k in range(1, steps + 1):
        stepper.advance(dt)
        t, v = k * dt, stepper.solution.velocity
        shift = stepper.nodes - start
        fall = u * t - 0.5 * g * t * t
        worst = np.maximum(
            worst,
            [
                np.abs(v[:, 1] - (u - g * t)).max() / abs(u),
                np.abs(v[:, 0]).max() / abs(u),
                np.abs(shift - shift[0]).max() / big.radius,
                abs(shift[:, 1].mean() - fall) / big.radius,
            ],
        )
    return FreeFall(position_update, steps, *map(float, worst))


@dataclass(frozen=True)
class StokesLimit:
    """Relative velocity difference to the Stokes run for each density factor ε."""

    factors: tuple[float, ...]
    differences: tuple[float, ...]

    @property
    def order(self) -> float:
        """Fitted slope of the difference against ε (1: linear)."""
        return loglog_slope(self.factors, self.differences)


def stokes_limit(drop: Scene, nodes: int, steps: int, factors: tuple[float, ...]) -> StokesLimit:
    """The Gaussian ``drop`` at ω = 0 under gravity: inertial runs at ε ρ against Stokes."""
    base = drop.with_overrides(
        {"geometry.nodes": nodes, "fluid.omega_rpm": 0.0, "fluid.gravity": 9.81}
    )
    stokes = _velocities(base, steps)
    rho, g = base.fluid.density, base.fluid.gravity
    out = []
    for eps in factors:
        scene = base.with_overrides(
            {"inertia.enabled": True, "fluid.density": rho * eps, "fluid.gravity": g / eps}
        )
        lagged = _velocities(scene, steps + 1)[1:]
        out.append(
            max(
                float(np.abs(a - b).max() / np.abs(b).max())
                for a, b in zip(lagged, stokes, strict=True)
            )
        )
    return StokesLimit(tuple(factors), tuple(out))


def _velocities(scene: Scene, steps: int) -> list[np.ndarray]:
    stepper = NemStepper(scene)
    stepper.solve()
    out = [stepper.solution.velocity.copy()]
    for _ in range(steps):
        stepper.advance(scene.time.dt)
        out.append(stepper.solution.velocity.copy())
    return out
