"""The Lagrangian cloud layer: a time stepper that does not know how Stokes is discretised.

Per step (Cueto et al. 2008, §Discrete model; Idelsohn, Oñate & Del Pin 2004 for PFEM):
orientation a at the nodes by ``nem.physics.orientation.step`` with the nodal velocity gradient
of the discretisation; nodes move with the fluid, x ← x + Δt v (the midpoint rule, or
Adams–Bashforth 2 from the carried velocities; the midpoint predictor solves at t_n + Δt/2 with
a^{n+1/2}, and a^{n+1} takes its gradient); Delaunay + α-shape again (with
``nem.carried_region`` the last domain's boundary, carried by the nodes, decides the triangles
at the free surface); the discretisation (``nem.solver.discretisation``: NEM, or finite
elements on the α-shape triangles) is prepared on the new triangles and solves. A node that
reaches the plate is put on it and sticks (slides, with ``contact.slip_length``). With
``[inertia] enabled`` the nodes carry their velocities between steps and the solve takes
ρ Dv/Dt from them; the step-0 velocity is the scene's initial one, not a solve.

The cloud follows the film (``nem.solver.cloud``, DESIGN §3): stretched material edges get a
node, of crowded pairs one node goes (``nem.solver.cloud_edits``), both measured in the nodes'
local target spacing, which is also what α is measured against; the stepper owns the
``CloudEdits`` that does them and hands it its ``NodeState``. ``propose_dt`` is the largest
step the criteria of ``nem.solver.timestep`` allow; a step that fails restores the state it
started from and raises ``StepRejected``.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numpy.typing import NDArray

from nem.errors import BlowUp, InputError
from nem.geometry.alpha_shape import ON_FREE
from nem.geometry.boundary import nearest_distances, on_line, plate_and_axis
from nem.geometry.delaunay import nodal_spacing
from nem.io import Snapshot, header_for
from nem.layout import initial_nodes, validate_meridian_nodes
from nem.linalg import LINEAR_RECORD, NO_SOLVE_RECORD, LinearSolver
from nem.physics import orientation
from nem.registry import capillary_scheme
from nem.scene import Scene
from nem.solver import cloud, inertia
from nem.solver.cloud_edits import HISTORIES, NODE_ARRAYS, CloudEdits, NodeState, cloud_record
from nem.solver.contact import join_axis, land
from nem.solver.discretisation import (
    CloudProblem,
    Discretisation,
    InertiaStep,
    Solution,
    free_surface_edges,
    scene_problem,
)
from nem.solver.timestep import (
    CAPILLARY_GROWTH,
    TimeStep,
    capillary_bound,
    check_displacement,
    check_speed_jump,
    proposed_step,
    step_or_restore,
)
from nem.solver.volume import polygon_volume, restore_moved_volume

# What a failed step restores (every update rebinds these attributes, none mutates them).
STATE = (
    "nodes",
    "inside",
    "a",
    "layers",
    "target",
    "on_plate",
    "on_axis",
    "on_lateral",
    "domain",
    "discrete",
    "solution",
    "timings",
    "cloud_record",
    "history",
    "gradient_history",
    "region",
    "_capillary_dt",
)


class CloudStepper:
    """The cloud of one scene with a ``discretisation`` of Stokes on it (driver protocol: see
    ``nem.driver``).

    Node insertion and removal come from its ``edits`` (``nem.solver.cloud_edits``); the
    solve, the nodal velocity gradient and the inertia terms from the discretisation's
    ``prepare``-d object ``discrete`` (``nem.solver.discretisation``).
    """

    def __init__(
        self,
        scene: Scene,
        discretisation: Discretisation,
        *,
        solver: str,
        nodes: NDArray | None = None,
    ):
        self.scene = scene
        self.name = solver
        self.discretisation = discretisation
        o = scene.nem
        self.nodes = validate_meridian_nodes(
            initial_nodes(scene.geometry) if nodes is None else nodes
        )
        n = len(self.nodes)
        spacing = nearest_distances(self.nodes)
        self.on_plate, self.on_axis = plate_and_axis(self.nodes, spacing)
        self.on_lateral = on_line(self.nodes[:, 0], scene.geometry.radius, spacing) & (
            scene.geometry.lateral != "free"
        )
        self.evolve_orientation = scene.suspension.Np > 0.0 or scene.output.orientation
        # the velocity components a plate node keeps: none (no slip), v_r with Navier slip
        self._plate_slides = np.array([1.0 if scene.contact.slip else 0.0, 0.0])
        semi = capillary_scheme(scene, solver) == "semi-implicit"
        self._semi_implicit = semi and scene.fluid.surface_tension > 0.0
        self._capillary_dt: float | None = None  # the Δt of the last solve's surface x + Δt v
        # the initial spacing Δ₀: α, insertion and removal are measured against the local
        # target spacing derived from it (nem.solver.cloud), S = (Δ₀, Δ₀) at the start
        self.spacing = nodal_spacing(self.nodes)
        self.spacing_rule = cloud.SpacingRule(
            self.spacing, n, o.spacing == "local", o.radial_grading
        )
        self.target = np.full((n, 2), self.spacing)
        self.layers: NDArray | None = None  # set by the first solve from the film's thickness
        # nodes off the free surface of the last domain: with the local spacing, triangles at
        # them are kept whatever their size (no hole opens inside a Lagrangian film)
        self.inside: NDArray | None = None
        self.edits = CloudEdits(o, local=self.spacing_rule.local, spacing=self.spacing)
        # the last domain's boundary carried by the nodes (b, 2, 2), within a step only
        self.region: NDArray | None = None
        self.a = np.broadcast_to(np.eye(3) / 3.0, (n, 3, 3)).copy()
        # the nodes' velocities of the last steps (inertia only; set by the first solve)
        self.history: inertia.VelocityHistory | None = None
        # the nodes' velocity gradients L (n, 9) of the last steps (ab2 with orientation only)
        self.gradient_history: inertia.VelocityHistory | None = None
        self.timings: dict[str, float] = {}
        self.linear = LinearSolver(scene.solver.linear)  # warm start and AMG reuse across steps
        self.cloud_record = cloud_record()
        self._gradient: tuple[Solution, NDArray] | None = None

    # -- driver protocol -------------------------------------------------------------------
    def header(self) -> dict:
        return {**header_for(self.scene, self.name), **self.discretisation.header()}

    def solve(self, dt: float | None = None, scheme: str | None = None) -> None:
        """Geometry, shape functions, assembly and solve on the current cloud.

        With inertia, ``dt`` is the step that ends here (None: the initial state, no solve) and
        ``scheme`` overrides the scene's (the midpoint predictor uses backward Euler).
        """
        tic = time.perf_counter()
        self.domain = self.edits.alpha_shape(self.nodes, self.target, self.inside, self.region)
        if self.layers is None:
            self.layers = self.spacing_rule.layers(self.domain)
        if self.spacing_rule.local:
            self.inside = (self.domain.node_flags & cloud.ON_FREE) == 0
        t_geometry = time.perf_counter() - tic
        tic = time.perf_counter()
        self.discrete = self.discretisation.prepare(self.domain, gradients=self.evolve_orientation)
        t_shape = time.perf_counter() - tic
        if self._semi_implicit:  # the step that ended here; the explicit limit at the start
            self._capillary_dt = dt if dt is not None else self._capillary_bound()
        if self.scene.inertia.enabled and dt is None:
            self.solution = self._initial_state()
        else:
            self.solution = self._solve_stokes(dt, scheme)
        if self.history is None and self.scene.time.position_update == "ab2":
            self.history = inertia.VelocityHistory(self.solution.velocity)
        if self.gradient_history is None and self._adams_orientation:
            self.gradient_history = inertia.VelocityHistory(self._flat_gradient())
        # the target spacing of the next step, from the thickness of this film
        self.target = self.spacing_rule.target(
            self.domain, self.layers, float(self.target[:, 0].max())
        )
        self.timings = {
            "geometry_s": t_geometry,
            "shape_s": t_shape,
            "assembly_s": self.solution.info["assembly_s"],
            "solve_s": self.solution.info["solve_s"],
            **{k: self.solution.info[k] for k in LINEAR_RECORD},
        }

    def propose_dt(self) -> TimeStep:
        """The largest Δt the criteria of ``nem.solver.timestep`` allow from this state."""
        return proposed_step(
            self.scene.time,
            self.velocity_gradient(),
            self.solution.velocity,
            self.target,
            a=self.a if self.evolve_orientation else None,
            suspension=self.scene.suspension,
            capillary=self._capillary_bound(),
        )

    def _capillary_bound(self) -> float:
        """``timestep.capillary_bound`` of the free surface's segments (inf without γ); with
        the semi-implicit form, CAPILLARY_GROWTH × the Δt of the last solve's surface."""
        f = self.scene.fluid
        if f.surface_tension <= 0.0:
            return math.inf
        if self._semi_implicit and self._capillary_dt is not None:
            return CAPILLARY_GROWTH * self._capillary_dt
        edges = free_surface_edges(self.domain, (self.on_plate, self.on_axis, self.on_lateral))
        lengths = np.linalg.norm(np.diff(self.nodes[edges], axis=1)[:, 0], axis=1)
        return capillary_bound(lengths, eta=f.viscosity, gamma=f.surface_tension)

    def advance(self, dt: float) -> None:
        """One step of size ``dt`` from the current (solved) state.

        A step that fails (a move too long for the cloud, a torn α-shape, shape functions or a
        solve that fail) restores the state and raises ``StepRejected`` with a smaller Δt.
        """
        step_or_restore(self, STATE, self._step, dt)

    def snapshot(self) -> Snapshot:
        n = len(self.nodes)
        v = self.solution.velocity
        eig = np.linalg.eigvalsh(self.a)
        record = {
            "h_axis": float(self.nodes[self.on_axis, 1].max()),
            "volume": float(self.domain.volume),
            "max_speed": float(np.linalg.norm(v, axis=1).max()),
            "min_eig_a": float(eig.min()),
            "max_eig_a": float(eig.max()),
            "n_nodes": n,
            "n_triangles": int(len(self.domain.triangles)),
            # the wetted radius: the outermost node on the plate (0 before contact)
            "r_contact": float(self.nodes[self.on_plate, 0].max(initial=0.0)),
            "r_extent": float(self.nodes[:, 0].max()),  # the outermost node: the top view
            **self._inertia_record(),
            **self.discrete.record(),
            "max_aspect": float(np.max(self.target[:, 0] / self.target[:, 1])),
            "solve_status": self.solution.info["status"],  # nem.solver.stokes.STATUSES
            **self.cloud_record,
            **self.timings,
        }
        point_data = {
            "velocity": np.column_stack([v[:, 0], np.zeros(n), v[:, 1]]),
            "pressure": self.solution.pressure_nodes,
            "orientation": self.a.reshape(n, 9),
            "orientation_eigenvalues": eig,
            "boundary": self.domain.node_flags.astype(np.int32),
        }
        return Snapshot(self.nodes.copy(), self.domain.triangles, point_data, record)

    # -- pieces ------------------------------------------------------------------------------
    def node_state(self) -> NodeState:
        """The per-node state the cloud's ``edits`` take (``cloud_edits.NodeState``)."""
        return NodeState(**{name: getattr(self, name) for name in (*NODE_ARRAYS, *HISTORIES)})

    def adopt(self, state: NodeState, record: dict | None = None) -> None:
        """Adopt ``state`` (an edit's, or one to solve on), adding the edit's ``record``."""
        for name in (*NODE_ARRAYS, *HISTORIES):
            setattr(self, name, getattr(state, name))
        self.cloud_record = {**self.cloud_record, **(record or {})}

    def velocity_gradient(self) -> NDArray:
        """Nodal L (n, 3, 3) of the current solution, from the discretisation."""
        if self._gradient is not None and self._gradient[0] is self.solution:
            return self._gradient[1]
        L = self.discrete.velocity_gradient(self.solution)
        self._gradient = (self.solution, L)
        return L

    @property
    def _adams_orientation(self) -> bool:
        """Adams–Bashforth 2 steps a with an extrapolated L: the nodes carry their gradients."""
        return self.scene.time.position_update == "ab2" and self.evolve_orientation

    def _flat_gradient(self) -> NDArray:
        return self.velocity_gradient().reshape(len(self.nodes), 9)

    def _orientation_step(self, a: NDArray, dt: float, L: NDArray | None = None) -> NDArray:
        """a after ``dt`` with ``L`` (default: the current solve's) held
        (``nem.physics.orientation.step``); ``a`` itself when the scene carries no orientation."""
        if not self.evolve_orientation:
            return a
        s = self.scene.suspension
        return orientation.step(
            a,
            self.velocity_gradient() if L is None else L,
            dt,
            k=s.k,
            Dr=s.Dr,
            method=self.scene.time.orientation_method,
            closure=s.closure,
        )

    def _step(self, dt: float) -> None:
        """Orientation, move, cloud, solve (``advance`` restores the state if this fails)."""
        # refuse a step that would tangle the cloud before any work is spent on it (the
        # orientation update of a huge ‖Δt L‖ is bounded, but pointless)
        check_displacement(dt, self.solution.velocity, self.target)
        start, start_domain, start_a = self.nodes.copy(), self.domain, self.a
        fastest = float(np.linalg.norm(self.solution.velocity, axis=1).max())
        update = self.scene.time.position_update
        adams = update == "ab2" and self.history.previous is not None
        if update == "midpoint" or (update == "ab2" and not adams):  # AB2's first step: midpoint
            # the predictor solves at t_n + Δt/2 with a^{n+1/2}; the corrector's orientation
            # step takes the gradient of that solve: both halves second order in Δt
            self.a = self._orientation_step(start_a, 0.5 * dt)
            self._move(start, 0.5 * dt, self.solution.velocity)
            half = start + 0.5 * dt * self.solution.velocity
            self.region = self.edits.carried_region(start_domain, self.nodes, self.target, dt, half)
            self.solve(0.5 * dt, "euler")
        # AB2: a and the nodes take their rates at t_n + Δt/2, extrapolated from the last two
        # solves (second order with one solve a step)
        L = None
        if adams and self.gradient_history is not None:
            L = self.gradient_history.extrapolated(dt).reshape(-1, 3, 3)
        self.a = self._orientation_step(start_a, dt, L)
        velocity = self.solution.velocity
        if adams:
            velocity = self.history.extrapolated(dt)
            velocity[self.on_plate] *= self._plate_slides  # a node that landed has v^{n−1} ≠ 0
        waiting = self._move(start, dt, velocity)
        # the fluid volume the move alone gives: inside the last domain's boundary, carried
        # (Green: the signed volumes of its triangles; |A| would count an inverted one twice)
        moved = polygon_volume(self.nodes, start_domain.boundary_edges)
        self.cloud_record = cloud_record()
        correct = self.scene.time.volume_correction or not self.discretisation.linear_boundary
        if correct:
            self._restore_volume(start, start_domain, moved)
        edits = self.edits
        state, retired, record, boundary = edits.advance_contact_line(
            self.node_state(), start_domain
        )
        self.adopt(state, record)
        if correct and boundary is not None:  # the air an overhang closed: the surface gives it
            self._restore_volume(
                start, start_domain, polygon_volume(self.nodes, boundary), boundary
            )
        reached = start + dt * velocity
        self.region = edits.carried_region(
            start_domain, self.nodes, self.target, dt, reached, boundary
        )
        if edits.split_length > 0.0:
            self.adopt(*edits.split_long_edges(self.node_state(), start, start_domain, self.region))
        if edits.remove_length > 0.0 or len(waiting) or len(retired):
            state = self.node_state()
            self.adopt(*edits.remove_crowded(state, start_domain, waiting, retired, self.region))
        self.solve(dt)
        self.region = None
        check_speed_jump(self.nodes, self.solution.velocity, fastest)
        if self.history is not None:
            self.history = self.history.advanced(self.solution.velocity, dt)
        if self.gradient_history is not None:
            self.gradient_history = self.gradient_history.advanced(self._flat_gradient(), dt)
        r = self.cloud_record
        self.cloud_record = {
            **r,
            "volume_moved": moved - start_domain.volume,
            "volume_remeshed": self.domain.volume
            - moved
            - r["volume_corrected"]
            - r["volume_contact"]
            - r["volume_removed"],
        }

    def _initial_state(self) -> Solution:
        """Step 0 of an inertial run: the scene's uniform velocity, zero on the plate nodes.

        The velocity is the initial condition, not a solve; no pressure is computed for it
        (written as 0).
        """
        v = np.zeros((len(self.nodes), 2))
        v[:, 1] = self.scene.initial.velocity_z
        v[self.on_plate] *= self._plate_slides
        self.history = inertia.VelocityHistory(v)
        info = {"assembly_s": 0.0, "solve_s": 0.0, "status": "ok", **NO_SOLVE_RECORD}
        return self.discrete.initial_state(v, info)

    def _inertia_step(self, dt: float | None, scheme: str | None) -> InertiaStep | None:
        """ρ Dv/Dt for a step ``dt`` ending now; None without inertia."""
        o = self.scene.inertia
        if not o.enabled:
            return None
        if dt is None or self.history is None:
            raise ValueError("an inertial solve needs the step dt and the carried velocities")
        return InertiaStep(self.history, dt, scheme or o.scheme, self.scene.fluid.density, o.mass)

    def _inertia_record(self) -> dict:
        """Kinetic energy of an inertial run, for the step record."""
        if not self.scene.inertia.enabled:
            return {}
        o = self.scene.inertia
        energy = self.discrete.kinetic_energy(self.solution, self.scene.fluid.density, o.mass)
        return {"kinetic_energy": energy}

    def _problem(self, dt: float | None = None, scheme: str | None = None) -> CloudProblem:
        """The Stokes problem on the current cloud (``nem.solver.discretisation``)."""
        return scene_problem(
            self.scene,
            self.nodes,
            self.domain,
            self.a,
            (self.on_plate, self.on_axis, self.on_lateral),
            inertia=self._inertia_step(dt, scheme),
            linear=self.linear,
            capillary_dt=self._capillary_dt,
        )

    def _solve_stokes(self, dt: float | None = None, scheme: str | None = None) -> Solution:
        return self.discrete.solve(self._problem(dt, scheme))

    def _restore_volume(
        self, start: NDArray, start_domain, moved: float, edges: NDArray | None = None
    ) -> None:
        """Move the free surface back to the volume the step started with
        (``volume.restore_moved_volume``), each free node off the plate in proportion to the square
        of its displacement this step; the change is added to ``volume_corrected``. ``edges``:
        the boundary whose volume ``moved`` is (default the start domain's; after an overhang
        touched down, the one with its air closed)."""
        free = (start_domain.node_flags & ON_FREE).astype(bool) & ~self.on_plate
        edges = start_domain.boundary_edges if edges is None else edges
        self.nodes = restore_moved_volume(
            start, self.nodes, edges, start_domain.volume, free, self.on_axis
        )
        change = polygon_volume(self.nodes, edges) - moved
        corrected = self.cloud_record["volume_corrected"] + change
        self.cloud_record = {**self.cloud_record, "volume_corrected": corrected}

    def _move(self, start: NDArray, dt: float, velocity: NDArray) -> NDArray:
        """x ← start + dt v; nodes reaching the plate are put on it and stick (``contact.land``),
        nodes reaching the axis join it (``contact.join_axis``).

        Returns the nodes left waiting beside the plate or the axis (indices).
        """
        check_displacement(dt, velocity, self.target)
        moved, self.on_plate, waiting = land(
            start, start + dt * velocity, self.on_plate, self.spacing
        )
        moved, self.on_axis, waiting_axis = join_axis(start, moved, self.on_axis, self.spacing)
        try:
            self.nodes = validate_meridian_nodes(moved)
        except InputError as exc:  # a node crossed the axis, or a position is not finite
            raise BlowUp(f"node position: {exc}") from exc
        return np.union1d(waiting, waiting_axis).astype(np.intp)
