"""Time-step criteria of an adaptive run: the largest Δt the current flow allows, and which bound.

Each criterion bounds one thing a step does to the cloud (DESIGN §3, adaptive time steps):

- ``shear``: the deformation a node's cell takes in one step, max_i |L_i| Δt <= shear_per_step,
  |L| the Frobenius norm of the 3×3 velocity gradient (simple shear γ̇ gives |L| = γ̇). The
  stability study's thin films hold it (``stability.thin_film.h_over_R_*``).
- ``displacement``: max_i |S_i⁻¹ v_i| Δt <= spacings_per_step, S_i = diag(s_r, s_z) the local
  target spacing of node i (a scalar for an isotropic spacing): the step moves no node further
  than that many of its own cells, measured in the direction it moves.
- ``orientation``: max_i ‖da/dt‖_F Δt <= orientation_per_step, da/dt the Folgar–Tucker rate
  (seed eq. 6, ``nem.physics.orientation.rate``): the orientation tensor changes by at most that
  much per step (its entries are in [0, 1]).
- ``capillary`` (surface tension γ > 0, when the stepper passes it): Δt <= CAPILLARY_PER_STEP
  η ℓ_min / γ, ℓ_min the shortest free-surface segment: the explicit limit of a surface moved
  with the velocity of the last solve, without inertia (``docs/capillarity.md``); with the
  semi-implicit form, Δt <= CAPILLARY_GROWTH × the Δt that solve's surface was moved by.

Pure numpy on nodal (or vertex) arrays, so the NEM and the FEM steppers share it
(:func:`proposed_step`), and the undoing of a failed step (:func:`step_or_restore`). The
defaults below are the scene's defaults (``nem.scene``); ``docs/decisions/0006-step-criteria.md``
says why each.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nem.errors import BlowUp, StepRejected
from nem.physics import orientation

#: Default max |L| Δt: half a unit of shear per step (the thin-film runs of the stability study).
SHEAR_PER_STEP = 0.5
#: Default largest node displacement per step, in local spacings.
SPACINGS_PER_STEP = 1.0
#: Default largest change of a per step (Frobenius norm): the second-order position updates keep
#: the eigenvalue range of a near its smallest-Δt value up to the largest step of the stability
#: study's Δt sweep (``stability.dt_sweep.*.min_eig_a`` / ``max_eig_a``; decision 0006).
ORIENTATION_PER_STEP = 0.4
#: Δt γ / (η ℓ_min) of the capillary criterion: about half the explicit limit measured on a drop
#: at rest (docs/capillarity.md, "Time step").
CAPILLARY_PER_STEP = 0.5
#: Semi-implicit surface tension (``time.capillary``): a step at most this many times the Δt of
#: the surface x + Δt v its velocity was solved on. Up to 2 the step is a θ-scheme with θ >= 1/2
#: in the surface's stiffness, stable at any Δt (Bänsch 2001); the sessile drop of the wetting
#: study measures its error against the explicit form.
CAPILLARY_GROWTH = 2.0
#: A move longer than this many local spacings tangles the cloud: the step is refused (a fixed
#: run stops, an adaptive one retries smaller). Also the upper bound of ``spacings_per_step``.
MAX_STEP_SPACINGS = 5.0
#: Default smallest step of an adaptive run, as a fraction of its largest: twenty halvings.
DT_MIN_FRACTION = 1e-6
#: A rejected step is retried with at most this fraction of its Δt.
RETRY_FACTOR = 0.5


@dataclass(frozen=True)
class TimeStep:
    """A step size [s] and the name of the criterion (or bound) that set it."""

    dt: float
    criterion: str


def largest_step(bounds: dict[str, float]) -> TimeStep:
    """The smallest of named upper bounds on Δt (non-finite or non-positive ones are ignored).

    No usable bound (a fluid at rest) gives ``TimeStep(inf, "none")``: the caller's largest step
    applies.
    """
    usable = {k: float(v) for k, v in bounds.items() if math.isfinite(v) and v > 0.0}
    if not usable:
        return TimeStep(math.inf, "none")
    name = min(usable, key=usable.get)
    return TimeStep(usable[name], name)


def _bound(limit: float, rate: NDArray) -> float:
    """limit / max(rate), +inf where nothing moves (rate is a per-node rate, >= 0)."""
    peak = float(np.max(rate)) if rate.size else 0.0
    if not math.isfinite(peak):
        return 0.0  # a non-finite rate: no step is safe (the driver stops below dt_min)
    return limit / peak if peak > 0.0 else math.inf


def shear_bound(L: ArrayLike, limit: float) -> float:
    """Largest Δt with max_i |L_i|_F Δt <= limit; ``L`` (n, 3, 3) nodal velocity gradients."""
    return _bound(limit, np.linalg.norm(np.asarray(L, dtype=float), axis=(1, 2)))


def travel(velocity: ArrayLike, spacing: ArrayLike) -> NDArray:
    """|S⁻¹ v| per node: the speed in local spacings per second, shape (n,).

    ``velocity`` (n, 2); ``spacing`` a scalar, (n,) isotropic or (n, 2) (s_r, s_z) per node.
    """
    v = np.asarray(velocity, dtype=float)
    s = np.asarray(spacing, dtype=float)
    if s.ndim == 1:
        s = s[:, None]
    return np.linalg.norm(v / s, axis=1)


# A solve whose fastest node moves this many times the fastest of the step before is refused:
# Stokes flow changes smoothly with the geometry, and such a jump is a node held by a sliver.
SPEED_JUMP = 100.0


def check_speed_jump(nodes: NDArray, velocity: NDArray, before: float) -> None:
    """Refuse (BlowUp) a solve whose fastest node is SPEED_JUMP × ``before`` or more."""
    speed = np.linalg.norm(velocity, axis=1)
    i = int(np.argmax(speed))
    if before > 0.0 and not speed[i] < SPEED_JUMP * before:  # also catches NaN
        raise BlowUp(
            f"node {i} at {nodes[i].tolist()} moves at {speed[i]:.3g} m/s, "
            f"{speed[i] / before:.3g}× the fastest node of the step before (limit "
            f"{SPEED_JUMP:g}×): the cloud holds it by a sliver"
        )


def check_displacement(dt: float, velocity: NDArray, spacing: NDArray) -> None:
    """Refuse (StepRejected) a move of ``dt`` beyond MAX_STEP_SPACINGS local spacings."""
    jump = dt * float(np.max(travel(velocity, spacing)))
    if not jump <= MAX_STEP_SPACINGS:  # also catches NaN
        retry = 0.9 * dt * MAX_STEP_SPACINGS / jump if np.isfinite(jump) else 0.0
        raise StepRejected(
            f"nodes would move {jump:.3g} spacings in one move of {dt:g} s "
            f"(limit {MAX_STEP_SPACINGS}): the time step is too large for this flow",
            retry,
        )


def displacement_bound(velocity: ArrayLike, spacing: ArrayLike, limit: float) -> float:
    """Largest Δt with max_i |S_i⁻¹ v_i| Δt <= limit (see :func:`travel`)."""
    return _bound(limit, travel(velocity, spacing))


def orientation_bound(rate: ArrayLike, limit: float) -> float:
    """Largest Δt with max_i ‖da/dt‖_F Δt <= limit; ``rate`` (n, 3, 3) from seed eq. 6."""
    return _bound(limit, np.linalg.norm(np.asarray(rate, dtype=float), axis=(1, 2)))


def capillary_bound(
    lengths: ArrayLike, *, eta: float, gamma: float, limit: float = CAPILLARY_PER_STEP
) -> float:
    """Largest Δt with Δt γ / (η ℓ_min) <= limit, ``lengths`` the free-surface segment lengths;
    +inf without surface tension or segments."""
    lengths = np.asarray(lengths, dtype=float)
    if gamma <= 0.0 or lengths.size == 0:
        return math.inf
    return limit * eta * float(lengths.min()) / gamma


def proposed_step(
    time,
    L: ArrayLike,
    velocity: ArrayLike,
    spacing: ArrayLike,
    *,
    a=None,
    suspension=None,
    capillary: float = math.inf,
) -> TimeStep:
    """The largest Δt the criteria allow: shear, displacement, and orientation when a evolves.

    Parameters
    ----------
    time : nem.scene time options
        ``shear_per_step``, ``spacings_per_step``, ``orientation_per_step``.
    L : array_like, shape (n, 3, 3)
        Velocity gradient at the nodes (vertices).
    velocity, spacing : array_like
        As :func:`displacement_bound`.
    a : array_like, shape (n, 3, 3), optional
        Orientation tensor, when it evolves (then ``suspension`` gives k, D_r and the closure).
    capillary : float
        The ``capillary_bound`` of the free surface [s] (inf: none).
    """
    bounds = {
        "shear": shear_bound(L, time.shear_per_step),
        "displacement": displacement_bound(velocity, spacing, time.spacings_per_step),
        "capillary": capillary,
    }
    if a is not None:
        s = suspension
        rate = orientation.rate(a, L, k=s.k, Dr=s.Dr, closure=s.closure)
        bounds["orientation"] = orientation_bound(rate, time.orientation_per_step)
    return largest_step(bounds)


def step_or_restore(
    stepper: object, state: Iterable[str], step: Callable[[float], None], dt: float
) -> None:
    """``step(dt)``; if it fails (BlowUp), rebind the attributes named in ``state`` of ``stepper``
    to what they were before and raise ``StepRejected`` (a StepRejected keeps its own retry
    Δt, any other BlowUp retries at RETRY_FACTOR Δt). Every update of a stepper rebinds its
    state attributes, none mutates them, so the saved references are the state the step began
    from (``tests/test_adaptive.py``: a refused step leaves the stepper as it was).
    """
    saved = {name: getattr(stepper, name) for name in state}
    try:
        step(dt)
    except BlowUp as exc:
        for name, value in saved.items():
            setattr(stepper, name, value)
        if isinstance(exc, StepRejected):
            raise
        raise StepRejected(exc.reason, RETRY_FACTOR * dt) from exc
