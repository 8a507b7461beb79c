"""Scene files: TOML → validated, frozen dataclasses in SI units.

A scene is refused before anything runs if any field is missing, unknown, of the wrong type or
out of range; the one :class:`SceneError` lists every such field, a line each naming the field,
the value and what is allowed::

    scene paper_drop.toml: fluid.viscosity = -1.0 is not allowed: must be > 0 [Pa s]
    scene paper_drop.toml: time.dt = 0 is not allowed: must be > 0 [s]

(a section's cross-field checks run once its fields are valid: the first one refused is listed).

Sections and fields (``*`` = required; defaults otherwise)

``name`` (default: the file stem), ``description`` (default ``""``), ``scheme`` ``"film"``
(default: every field below at its default, the cloud that follows the thinning film) |
``"seed"`` (Cueto et al. 2008's scheme for the fields the scene leaves out: ``nem.spacing =
"initial"``, ``nem.remove_length = 0``, ``nem.carried_region = false``, ``nem.metric =
"euclidean"``, ``time.position_update = "euler"``, ``time.volume_correction = false``;
``nem.scene.schema.SCHEMES``)

``[fluid]`` *
    ``viscosity`` * [Pa s] > 0; ``density`` * [kg/m3] > 0; exactly one of ``omega`` [rad/s] >= 0
    or ``omega_rpm`` [rpm] >= 0 (stored as ``omega`` in rad/s); ``gravity`` [m/s2] >= 0, acting
    in −z (default 0); ``surface_tension`` γ [N/m] >= 0 (default 0; > 0 only with ``--solver
    nem`` or ``--solver lubrication``, ``nem.registry``).
``[suspension]`` *
    ``Np`` * >= 0; ``Dr`` * [1/s] >= 0; at most one of ``k`` in [-1, 1] or ``aspect_ratio`` >= 1
    (k = (r² − 1)/(r² + 1)), default k = 1 (the seed's k ≈ 1); ``closure`` in
    ``nem.physics.closures.CLOSURES`` (quadratic, linear, hybrid, ibof, orw3), default
    ``"quadratic"``.
``[geometry]`` *
    ``shape`` * in ``"gaussian_drop" | "flat_film" | "sphere" | "hemisphere"``; ``height`` [m]
    > 0 (H of the drop, h0 of the film; required for both, refused for the round shapes);
    ``width`` [m] > 0 (w of the drop, required for it, refused otherwise); ``radius`` * [m] > 0
    (outer radius R of the initial domain, at most 3 w for the drop; R₀ of the sphere and of
    the hemisphere, whose quarter disc r, z >= 0, r² + z² <= R₀² sits on the plate);
    ``gap`` [m] >= 0 (height of the sphere's lowest point above the plate: its section is
    r >= 0, r² + (z − gap − R₀)² <= R₀²;
    required for the sphere, refused otherwise; > 0 only with inertia); ``nodes`` * integer
    >= 20 (target node count); ``p2_amplitude`` in [-0.5, 0.5], default 0 (sphere only: the
    initial surface R₀(1 + ε P₂(cos θ)) / c of the same volume, θ from the +z axis, for the
    oscillating drop); ``lateral`` in ``"free" | "exact_traction" | "exact_velocity"``,
    default ``"free"`` (the exact ones only for the film).
``[nem]``
    ``interpolant`` ``"sibson"`` | ``"laplace"`` (default ``"sibson"``); ``integration``
    ``"sscni"`` (SCNI on sub-cells, default) | ``"scni"`` (one cell per node) | ``"gauss"``
    (``nem.choices.INTEGRATIONS``); ``gauss_order`` one of the degrees of
    ``nem.choices.TRIANGLE_DEGREES`` (1, 2, 4, 5; default 2); ``nodal_gradient`` ``"scni"``
    (the smoothed cell average, default) | ``"ppr"`` (a quadratic fitted to the node's patch,
    exact at the wall: ``nem.solver.gradient_recovery``), the L the orientation takes; ``pressure``
    ``"node"`` | ``"triangle"`` (default ``"node"``); ``pressure_jump`` >= 0, δ of the
    pressure-jump stabilisation (default 0.01, node pressure only); ``jump_scaling``
    ``"transient"`` | ``"stokes"`` (``nem.choices.JUMP_SCALINGS``): with inertia the jump's
    weight δ|e|²/(η + ρc₀|e|²/Δt) fades as Δt shrinks (default), or stays δ|e|²/η (evidence:
    ``capillarity.oscillating.nem_stokes_jump``); ``alpha`` > 0, α-shape
    circumradius limit as a multiple of the nodal spacing (default 1.5);
    ``split_length`` >= 0: a material edge stretched beyond this multiple of the spacing gets a
    new node at its midpoint (default 1.6; 0 never inserts); ``remove_length`` in [0, 0.8]: of
    two nodes closer than this multiple of the spacing one is removed (default 0.5; 0: never;
    must be < split_length / 2); ``spacing`` ``"local"`` | ``"initial"``
    (``nem.choices.SPACINGS``): what α, split_length and remove_length are measured
    against, each node's local target spacing (s_r, s_z) that follows a thinning film (default)
    or the initial spacing; ``metric`` ``"euclidean"`` | ``"spacing"``
    (``nem.choices.METRICS``): the lengths the cloud is triangulated and its natural
    neighbours taken in (NEM and PFEM alike): the cloud's median target spacing (default;
    docs/decisions/0019-metric-default-restored.md), so that a film's cloud stretched in r is
    the isotropic cloud it is in those units (``verification.stretched_film --metric``), or
    Euclidean, the seed's plain Delaunay;
    ``radial_grading`` g in [0, 10] (default 0: none; needs ``spacing = "local"``): the radial
    target spacing is at most g max(r, h), h the film's thickness above the node, so the cloud
    near the axis is graded towards it (``nem.solver.cloud.SpacingRule``);
    ``carried_region`` bool (default
    true; needs ``spacing = "local"``): a triangle with a vertex on the last domain's free
    surface is kept iff its centroid lies inside that domain's boundary carried by the moved
    nodes, and a step whose carried boundary crosses itself is retried smaller
    (``nem.geometry.alpha_shape(region=...)``).
``[fem]``
    ``mesh`` ``"structured"`` | ``"criss-cross"`` (default ``"structured"``); ``smoothing``
    ``"laplacian"`` | ``"harmonic"`` | ``"lagrangian"`` (interior vertices move with the fluid;
    default ``"laplacian"``); ``penalty`` >= 0, dimensionless
    pressure-jump stabilisation factor of ``fem-p1p0-stab`` (default 0.05); ``remesh``
    true | false (default false): ALE with remeshing by gmsh when the smallest angle falls below
    ``remesh_min_angle`` in (0, 60] [deg] (default 15) or a move would invert a triangle.
``[time]`` *
    ``dt`` [s] > 0 (the step, required for a fixed-step run; with ``adaptive`` the largest
    step, default end / 60); exactly one of ``steps``
    integer >= 1 or ``end`` [s] > 0 (a fixed-Δt run to ``end`` shortens its last step to land
    on it); ``adaptive`` bool (default false; needs ``end``): each step the largest the
    criteria of ``nem.solver.timestep`` allow, within ``shear_per_step`` (max |∇v| Δt, in
    (0, 10], default 0.5), ``spacings_per_step`` (node displacement in local spacings, in
    (0, 5], default 1) and ``orientation_per_step`` (max ‖Δa‖, in (0, 1], default 0.4);
    ``dt_min`` [s] > 0, < dt, only with ``adaptive``: below it the run stops (default 1e-6 dt);
    ``orientation_method`` ``"euler"`` (the seed's) | ``"rk4"`` | ``"exact"``, one of
    ``nem.physics.orientation.allowed_methods(closure)`` (default
    ``default_method(closure)``: ``"exact"`` for the quadratic closure, ``"rk4"`` for the
    others, which ``"exact"`` does not integrate); ``position_update`` ``"euler"`` |
    ``"midpoint"`` | ``"ab2"`` (Adams–Bashforth 2 from the last two solves: one solve a step,
    the first step midpoint; default ``"ab2"``); ``volume_correction`` bool (NEM: after each
    move the free surface is put back to the step's starting volume; default on wherever the
    volume is conserved, ``geometry.lateral = "free"``, and refused elsewhere); ``capillary``
    ``"explicit"`` | ``"semi-implicit"`` (with surface tension: the load on the surface as it
    is, within the explicit step limit, or with the surface moved by Δt v, which frees the step;
    default the solver's own: semi-implicit for ``--solver nem``, ``nem.registry.SEMI_IMPLICIT``,
    explicit elsewhere, where semi-implicit is refused).
``[inertia]``
    ``enabled`` bool, ρ Dv/Dt in the momentum equation (default false: Stokes flow; refused with
    ``fluid.omega`` > 0, whose rotating frame would need Coriolis and v_θ); ``scheme``
    ``"bdf2"`` | ``"euler"`` (backward Euler), default ``"bdf2"``; ``mass`` ``"consistent"`` |
    ``"lumped"``, default ``"consistent"`` (``nem.choices.INERTIA_SCHEMES``, ``MASSES``).
``[contact]``
    the plate: no slip (default), or ``slip_length`` λ [m] > 0, Navier slip (tangential
    traction −(η/λ) v_r, v_z = 0); ``angle`` θ_s [degrees] in (0, 180), the static contact
    angle through the fluid (needs ``slip_length`` and ``fluid.surface_tension`` > 0; the
    contact line is pulled outwards by γ cos θ_s). ``--solver nem`` only (``nem.registry``).
``[initial]``
    ``velocity_z`` [m/s], the uniform initial velocity v = (0, velocity_z) of an inertial run
    (default 0; must be 0 without inertia).
``[solver]``
    ``linear`` in ``nem.choices.LINEAR_METHODS``: ``"auto"`` (default: SuperLU below
    ``nem.linalg.AUTO_KRYLOV_UNKNOWNS`` unknowns, block-preconditioned GMRES from there on),
    ``"direct"`` or ``"krylov"``; NEM and every FEM pair solve through it.
``[evaporation]``
    ``rate`` E [m/s] >= 0, solvent thickness evaporated per second while solvent remains
    (default 0); ``solids_fraction`` c₀ in [0, 1) (default 0); ``viscosity_law``
    ``"constant"`` | ``"exponential"`` (η₀ exp(β (c − c₀)), default ``"constant"``);
    ``viscosity_exponent`` β in [0, 100] (default 0, only with ``"exponential"``). Only
    ``--solver lubrication`` takes a scene that sets any of them (``nem.thin_film``).
``[lubrication]``
    ``cells`` integer >= 20, uniform cells in r (default 1000); ``precursor`` in (0, 0.1], the
    precursor film beyond a drop's edge as a fraction of H (default 1e-3); ``rtol`` in (0,
    0.01], the Rosenbrock integrator's relative tolerance (default 1e-4).
``[output]``
    ``vtk`` bool (default true); ``every`` integer >= 1, VTU every that many steps (default 1);
    ``interval`` [s] > 0: instead, write at every multiple of this time (adaptive steps land on
    them; ``every`` must then be left out); ``orientation`` bool, evolve and write a even when
    Np = 0 (default false; with Np > 0 a is always evolved).

Booleans are never accepted where numbers are expected, integers are accepted for real numbers,
NaN and infinities are refused everywhere. Every set of choices is the implementing module's own
list (``nem.scene.schema.choice_fields()`` lists them all).

The package: ``rules`` (the validator kit), ``schema`` (the sections), ``scene`` (the
:class:`Scene`, its cross-section checks, TOML and mappings → Scene, overrides).
"""

from nem.scene.geometry_section import RING_SHAPES
from nem.scene.rules import SceneError
from nem.scene.scene import Scene, allowed_keys, apply_overrides, load_scene, parse_scene
from nem.scene.schema import (
    RPM,
    SECTIONS,
    ContactOptions,
    Evaporation,
    FemOptions,
    Fluid,
    Geometry,
    InertiaOptions,
    InitialState,
    LubricationOptions,
    NemOptions,
    OutputOptions,
    SolverOptions,
    Suspension,
    TimeOptions,
    choice_fields,
)

__all__ = [
    "RING_SHAPES",
    "RPM",
    "SECTIONS",
    "ContactOptions",
    "Evaporation",
    "FemOptions",
    "Fluid",
    "Geometry",
    "InertiaOptions",
    "InitialState",
    "LubricationOptions",
    "NemOptions",
    "OutputOptions",
    "Scene",
    "SceneError",
    "SolverOptions",
    "Suspension",
    "TimeOptions",
    "allowed_keys",
    "apply_overrides",
    "choice_fields",
    "load_scene",
    "parse_scene",
]
