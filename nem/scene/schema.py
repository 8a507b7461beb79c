"""The sections of a scene and the rules of their fields (the field reference is ``nem.scene``).

Every set of choices comes from the module that implements it (closures, orientation
integrators, interpolants, integration rules, pressure spaces, quadrature degrees, inertia
schemes and mass matrices, FEM meshes and smoothings), so a scene can only ask for what the code
can do, and a new option is added in one place.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar

from nem.choices import (
    CAPILLARY_FORMS,
    INERTIA_SCHEMES,
    INTEGRATIONS,
    INTERPOLANTS,
    JUMP_SCALINGS,
    LINEAR_METHODS,
    MASSES,
    MESH_KINDS,
    METRICS,
    NODAL_GRADIENTS,
    PRESSURES,
    REMESH_MIN_ANGLE,
    SMOOTHINGS,
    SPACINGS,
    TRIANGLE_DEGREES,
)
from nem.physics.closures import CLOSURES
from nem.physics.orientation import METHODS as ORIENTATION_METHODS
from nem.physics.orientation import k_from_aspect_ratio
from nem.scene.geometry_section import Geometry
from nem.scene.rules import (
    Choice,
    Flag,
    Integer,
    Number,
    SceneError,
    Section,
    check,
    rule_field,
)
from nem.scene.thin_film_sections import Evaporation, LubricationOptions
from nem.solver.timestep import (
    DT_MIN_FRACTION,
    MAX_STEP_SPACINGS,
    ORIENTATION_PER_STEP,
    SHEAR_PER_STEP,
    SPACINGS_PER_STEP,
)

RPM = 2.0 * math.pi / 60.0  # rad/s per revolution per minute

#: Node / vertex update over a step, implemented by both steppers' ``advance``.
POSITION_UPDATES = ("euler", "midpoint", "ab2")
#: How a step meets surface tension (``nem.physics.capillarity``): the load on the surface as it
#: is, within the explicit step limit, or on the surface moved by Δt v (``surface_stiffness``).
CAPILLARY_SCHEMES = ("explicit", "semi-implicit")
#: Named schemes (the scene's top-level ``scheme``) and the defaults each gives the fields a
#: scene leaves out. "film" (the default) is the field defaults: the cloud that follows the
#: thinning film (docs/decisions/0014-film-scheme-defaults.md); "seed" is Cueto et al. 2008's:
#: α against the initial spacing, no removal, no carried region, the plain (Euclidean) Delaunay,
#: Euler positions, no correction.
SCHEMES: dict[str, dict[str, dict[str, Any]]] = {
    "film": {},
    "seed": {
        "nem": {
            "spacing": "initial",
            "remove_length": 0.0,
            "carried_region": False,
            "metric": "euclidean",
        },
        "time": {
            "position_update": "euler",
            "volume_correction": False,
            "orientation_per_step": 0.1,
        },
    },
}
#: An adaptive run without ``time.dt`` takes at most end / this as its largest step.
DEFAULT_ADAPTIVE_STEPS = 60


def resolve_alternative(
    raw: dict[str, Any], section: str, name: str, alternative: str, rule, convert
) -> None:
    """Replace the input-only ``alternative`` key by the field ``name`` (in place).

    ``convert`` is a factor or a function from the (validated) alternative to the field:
    ``omega_rpm`` → ``omega`` is × 2π/60, ``aspect_ratio`` → ``k`` is (r² − 1)/(r² + 1). Both
    keys at once are refused.
    """
    if alternative not in raw:
        return
    if name in raw:
        raise SceneError(
            f"{section}.{name} and {section}.{alternative} are both given: give at most one",
            field=f"{section}.{alternative}",
        )
    value = check(rule, raw.pop(alternative), f"{section}.{alternative}")
    raw[name] = float(convert(value) if callable(convert) else value * convert)


@dataclass(frozen=True)
class Fluid(Section):
    """Newtonian matrix fluid, spin speed and gravity (acting in −z)."""

    SECTION: ClassVar[str] = "fluid"
    INPUT_ONLY: ClassVar[tuple[str, ...]] = ("omega_rpm",)

    viscosity: float = rule_field(Number(gt=0, unit="Pa s"))
    density: float = rule_field(Number(gt=0, unit="kg/m3"))
    omega: float = rule_field(Number(ge=0, unit="rad/s"))
    gravity: float = rule_field(Number(ge=0, unit="m/s2"), default=0.0)
    # the free surface's tension γ; the solvers that carry it: nem.registry.SURFACE_TENSION
    surface_tension: float = rule_field(Number(ge=0, unit="N/m"), default=0.0)

    @property
    def omega_rpm(self) -> float:
        """Spin speed in revolutions per minute."""
        return self.omega / RPM

    @property
    def ebp_constant(self) -> float:
        """K = ρω²/(3η) [1/(m² s)] of Emslie, Bonner & Peck: h = h0 / sqrt(1 + 4 K h0² t)."""
        return self.density * self.omega**2 / (3.0 * self.viscosity)

    @classmethod
    def _resolve(cls, raw: dict[str, Any]) -> dict[str, Any]:
        resolve_alternative(raw, "fluid", "omega", "omega_rpm", Number(ge=0, unit="rpm"), RPM)
        if "omega" not in raw:
            raise SceneError(
                "fluid.omega is missing: required, give omega [rad/s] or omega_rpm [rpm], >= 0",
                field="fluid.omega",
            )
        return raw


@dataclass(frozen=True)
class Suspension(Section):
    """Fibre (CNT) suspension: coupling Np, rotary diffusion Dr, shape factor k, closure."""

    SECTION: ClassVar[str] = "suspension"
    INPUT_ONLY: ClassVar[tuple[str, ...]] = ("aspect_ratio",)

    Np: float = rule_field(Number(ge=0))
    Dr: float = rule_field(Number(ge=0, unit="1/s"))
    k: float = rule_field(Number(ge=-1, le=1), default=1.0)
    closure: str = rule_field(Choice(CLOSURES), default="quadratic")

    @classmethod
    def _resolve(cls, raw: dict[str, Any]) -> dict[str, Any]:
        resolve_alternative(
            raw, "suspension", "k", "aspect_ratio", Number(ge=1), k_from_aspect_ratio
        )
        return raw


@dataclass(frozen=True)
class NemOptions(Section):
    """Natural-element discretisation choices."""

    SECTION: ClassVar[str] = "nem"

    interpolant: str = rule_field(Choice(INTERPOLANTS), default="sibson")
    integration: str = rule_field(Choice(INTEGRATIONS), default="sscni")
    gauss_order: int = rule_field(Choice(TRIANGLE_DEGREES), default=2)
    nodal_gradient: str = rule_field(Choice(NODAL_GRADIENTS), default="scni")
    pressure: str = rule_field(Choice(PRESSURES), default="node")
    pressure_jump: float = rule_field(Number(ge=0, le=100), default=0.01)
    jump_scaling: str = rule_field(Choice(JUMP_SCALINGS), default="transient")
    split_length: float = rule_field(Number(ge=0, le=100), default=1.6)
    remove_length: float = rule_field(Number(ge=0, le=0.8), default=0.5)
    spacing: str = rule_field(Choice(SPACINGS), default="local")
    metric: str = rule_field(Choice(METRICS), default="spacing")
    radial_grading: float = rule_field(Number(ge=0, le=10), default=0.0)
    alpha: float = rule_field(Number(gt=0, le=100), default=1.5)
    # the triangles at the surface kept iff inside the last domain's boundary, carried
    carried_region: bool = rule_field(Flag(), default=True)

    def _cross_check(self) -> None:
        if self.carried_region and self.spacing != "local":
            # it replaces α at the surface, where only the inside rule knows the surface
            self._refuse("carried_region", 'needs nem.spacing = "local"')
        if self.radial_grading > 0.0 and self.spacing != "local":
            self._refuse("radial_grading", 'needs nem.spacing = "local" (or 0: no grading)')
        if self.remove_length > 0.0 and not self.remove_length < 0.5 * self.split_length:
            # the halves of a split edge would be removed again at once
            self._refuse(
                "remove_length",
                f"must be < nem.split_length / 2 = {0.5 * self.split_length:g} (or 0: never)",
            )


@dataclass(frozen=True)
class FemOptions(Section):
    """Finite-element baseline choices.

    ``remesh`` (ALE with remeshing, ``docs/ale_remesh.md``): when the moved mesh's smallest
    angle falls below ``remesh_min_angle`` [deg], or a step's move would invert a triangle, the
    domain is remeshed by gmsh keeping its boundary vertices (``fem_baseline.remesh``).
    """

    SECTION: ClassVar[str] = "fem"

    mesh: str = rule_field(Choice(MESH_KINDS), default="structured")
    smoothing: str = rule_field(Choice(SMOOTHINGS), default="laplacian")
    penalty: float = rule_field(Number(ge=0), default=0.05)
    remesh: bool = rule_field(Flag(), default=False)
    # no triangle has a smallest angle above 60 deg (equilateral)
    remesh_min_angle: float = rule_field(Number(gt=0, le=60, unit="deg"), default=REMESH_MIN_ANGLE)


@dataclass(frozen=True)
class TimeOptions(Section):
    """How long to run and how to step: a fixed Δt, or steps chosen by the flow (adaptive).

    Exactly one of ``steps`` (fixed Δt = ``dt``) or ``end`` [s]. With ``adaptive`` (needs
    ``end``) every step is the largest the criteria of ``nem.solver.timestep`` allow, at most
    ``dt`` and at least ``dt_min``: the shear a node's cell takes (max |∇v| Δt <=
    ``shear_per_step``), the node displacement in local spacings (<= ``spacings_per_step``)
    and the change of the orientation tensor (max ‖Δa‖ <= ``orientation_per_step``).
    ``volume_correction`` (NEM) moves the free surface after each move by what restores the
    volume the step started with (``nem.solver.volume.restore_volume``).
    """

    SECTION: ClassVar[str] = "time"

    # the step; adaptive: the largest step, default end / DEFAULT_ADAPTIVE_STEPS (set below)
    dt: float | None = rule_field(Number(gt=0, unit="s", optional=True), default=None)
    steps: int | None = rule_field(Integer(1, 10_000_000, optional=True), default=None)
    end: float | None = rule_field(Number(gt=0, unit="s", optional=True), default=None)
    adaptive: bool = rule_field(Flag(), default=False)
    dt_min: float | None = rule_field(Number(gt=0, unit="s", optional=True), default=None)
    shear_per_step: float = rule_field(Number(gt=0, le=10), default=SHEAR_PER_STEP)
    spacings_per_step: float = rule_field(
        Number(gt=0, le=MAX_STEP_SPACINGS), default=SPACINGS_PER_STEP
    )
    orientation_per_step: float = rule_field(Number(gt=0, le=1), default=ORIENTATION_PER_STEP)
    # None: the closure's default (``nem.physics.orientation.default_method``), set by Scene
    orientation_method: str | None = rule_field(
        Choice(ORIENTATION_METHODS, optional=True), default=None
    )
    position_update: str = rule_field(Choice(POSITION_UPDATES), default="ab2")
    # NEM: restore the boundary polygon's volume after each move (``nem.solver.volume``);
    # None: on wherever the volume is conserved (geometry.lateral = "free"), set by Scene
    volume_correction: bool | None = rule_field(Flag(optional=True), default=None)
    # with fluid.surface_tension > 0; None: the solver's own (nem.registry.SEMI_IMPLICIT)
    capillary: str | None = rule_field(Choice(CAPILLARY_SCHEMES, optional=True), default=None)
    # with fluid.surface_tension > 0: the load's spatial form (nem.physics.capillarity)
    capillary_force: str = rule_field(Choice(CAPILLARY_FORMS), default=CAPILLARY_FORMS[0])

    def _cross_check(self) -> None:
        if (self.steps is None) == (self.end is None):
            given = "both are given" if self.steps is not None else "neither is given"
            raise SceneError(
                f"time.steps and time.end: give exactly one ({given}): steps, an integer in "
                "[1, 10000000], or end > 0 [s]",
                field="time.end" if self.steps is not None else "time.steps",
            )
        if self.adaptive and self.end is None:
            self._refuse("adaptive", "needs time.end (an adaptive run stops at a time, not a step)")
        if self.dt is None:
            if not self.adaptive:
                raise SceneError(
                    "time.dt is missing: required for a fixed-step run, > 0 [s] (an adaptive "
                    "run may leave it out)",
                    field="time.dt",
                )
            object.__setattr__(self, "dt", self.end / DEFAULT_ADAPTIVE_STEPS)
        if self.dt_min is not None:
            if not self.adaptive:
                self._refuse("dt_min", "only used with time.adaptive = true: leave it out")
            if not self.dt_min < self.dt:
                self._refuse("dt_min", f"must be < time.dt = {self.dt:g} [s]")

    @property
    def t_end(self) -> float:
        """Final time [s]."""
        return self.end if self.end is not None else self.dt * self.steps

    @property
    def smallest_step(self) -> float:
        """Δt below which an adaptive run stops [s]: ``dt_min``, default DT_MIN_FRACTION · dt."""
        return self.dt_min if self.dt_min is not None else DT_MIN_FRACTION * self.dt

    @property
    def fixed_steps(self) -> int | None:
        """Number of steps of a fixed-Δt run (the last one shortened to land on ``end``)."""
        if self.adaptive:
            return None
        if self.steps is not None:
            return self.steps
        # a whole number of steps to round-off is not rounded up to one more sliver of a step
        return max(1, math.ceil(self.end / self.dt * (1.0 - 1e-12)))


@dataclass(frozen=True)
class SolverOptions(Section):
    """Linear-solver path shared by NEM and the FEM baselines (``nem.linalg``)."""

    SECTION: ClassVar[str] = "solver"

    linear: str = rule_field(Choice(LINEAR_METHODS), default="auto")


@dataclass(frozen=True)
class InertiaOptions(Section):
    """The inertia term ρ Dv/Dt of the momentum equation (``nem.solver.inertia``)."""

    SECTION: ClassVar[str] = "inertia"

    enabled: bool = rule_field(Flag(), default=False)
    scheme: str = rule_field(Choice(INERTIA_SCHEMES), default="bdf2")
    mass: str = rule_field(Choice(MASSES), default="consistent")


@dataclass(frozen=True)
class ContactOptions(Section):
    """The plate under the fluid: no slip (the default), or Navier slip with a contact angle.

    ``slip_length`` λ: the plate's tangential traction is −(η/λ) v_r (``nem.physics.wetting``).
    ``angle`` θ_s: the static contact angle, measured through the fluid; the contact line is
    pulled outwards by γ cos θ_s per unit length. It needs slip (a no-slip contact line cannot
    move) and ``fluid.surface_tension`` > 0 (the Scene's check).
    """

    SECTION: ClassVar[str] = "contact"

    slip_length: float | None = rule_field(Number(gt=0, unit="m", optional=True), default=None)
    angle: float | None = rule_field(
        Number(gt=0, lt=180, unit="degrees", optional=True), default=None
    )

    @property
    def slip(self) -> bool:
        """True when the plate slips (``slip_length`` given)."""
        return self.slip_length is not None

    def _cross_check(self) -> None:
        if self.angle is not None and self.slip_length is None:
            self._refuse(
                "angle", "needs contact.slip_length > 0 [m]: a no-slip contact line cannot move"
            )


@dataclass(frozen=True)
class InitialState(Section):
    """The initial velocity of an inertial run: uniform, v = (0, velocity_z)."""

    SECTION: ClassVar[str] = "initial"

    velocity_z: float = rule_field(Number(unit="m/s"), default=0.0)


@dataclass(frozen=True)
class OutputOptions(Section):
    """What the run writes, and when: every ``every``-th step or every ``interval`` seconds."""

    SECTION: ClassVar[str] = "output"

    vtk: bool = rule_field(Flag(), default=True)
    every: int = rule_field(Integer(1, 10_000_000), default=1)
    interval: float | None = rule_field(Number(gt=0, unit="s", optional=True), default=None)
    orientation: bool = rule_field(Flag(), default=False)

    def _cross_check(self) -> None:
        if self.interval is not None and self.every != 1:
            self._refuse(
                "every", "must be 1 (left out) with output.interval: write by steps or by time"
            )


SECTIONS: dict[str, type[Section]] = {
    "fluid": Fluid,
    "suspension": Suspension,
    "geometry": Geometry,
    "nem": NemOptions,
    "fem": FemOptions,
    "time": TimeOptions,
    "inertia": InertiaOptions,
    "contact": ContactOptions,
    "initial": InitialState,
    "output": OutputOptions,
    "solver": SolverOptions,
    "evaporation": Evaporation,
    "lubrication": LubricationOptions,
}
REQUIRED = ("fluid", "suspension", "geometry", "time")


def choice_fields() -> dict[str, tuple]:
    """Every field of every section whose value is one of a fixed set: dotted name -> options."""
    out = {}
    for name, cls in SECTIONS.items():
        for f in dataclasses.fields(cls):
            rule = f.metadata["rule"]
            if isinstance(rule, Choice):
                out[f"{name}.{f.name}"] = rule.options
    return out
