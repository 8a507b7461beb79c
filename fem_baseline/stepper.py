"""``FemStepper``: the scikit-fem ALE baseline behind the driver protocol (``nem.driver``).

Per step (DESIGN §4): velocity gradient L at the vertices from the current solution; mesh moved
with the material on its boundary and smoothed inside (``fem_baseline.ale``); orientation carried
with v − v_mesh and updated by ``nem.physics.orientation.step``; Basis rebuilt and the Stokes
problem re-solved on the moved mesh. An inverted element or a non-finite solution refuses the
step (``nem.errors.StepRejected``, the state restored), which stops a fixed-Δt run and makes an
adaptive one retry smaller until ``time.dt_min``; the mesh quality is recorded every step. With
``fem.remesh`` the domain is remeshed (``fem_baseline.remesh``, its boundary resampled to a size
that follows the film, ``fem_baseline.resample``) when the step's mesh falls below
``fem.remesh_min_angle``, and before a move that would invert a triangle is given up (a move
that inverts one on the new mesh too is taken in two halves, up to MAX_HALVINGS times); a
(``fem_baseline.recovery``) and with inertia the velocity are carried over
(``fem_baseline.transfer``); each move restores the volume it started with
(``fem_baseline.surface``; not in a window of a film, which exchanges fluid with the rest of it).
``propose_dt`` applies the NEM stepper's criteria (``nem.solver.timestep``) on the vertices.

With ``[inertia] enabled`` the solve carries ρ (∂v/∂t|_χ + ((v − w)·∇)v) (``fem_baseline.inertia``):
the velocity DOFs move with the mesh between steps, the step-0 velocity is the scene's.
Vertices reaching the plate are put on it and become no-slip (the NEM's plate contact); a sphere
off the plate is meshed from the NEM's ring layout (``mesh_sphere``).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray
from skfem import Basis, MeshTri

from fem_baseline import ale
from fem_baseline.inertia import inertia_system, initial_state, kinetic_energy
from fem_baseline.mesh import grid_for_nodes, mesh_profile, mesh_sphere
from fem_baseline.pairs import get_pair
from fem_baseline.quality import mesh_quality, signed_areas
from fem_baseline.recovery import orientation_at
from fem_baseline.remesh import boundary_loops, remesh
from fem_baseline.resample import SizeRule, mesh_polygon, resampled
from fem_baseline.stokes import StokesSolution, solve_stokes
from fem_baseline.surface import landed, mesh_volume, volume_restored
from fem_baseline.transfer import carried, transfer_changes, transfer_dofs, transferred_history
from nem import exact_solutions as exact
from nem.errors import BlowUp
from nem.geometry.boundary import edge_spacing, plate_and_axis
from nem.geometry.delaunay import triangle_volumes
from nem.io import Snapshot, header_for
from nem.linalg import LINEAR_RECORD, LinearSolver
from nem.physics import orientation
from nem.scene import RING_SHAPES, Scene
from nem.solver.inertia import VelocityHistory
from nem.solver.timestep import TimeStep, capillary_bound, proposed_step, step_or_restore

__all__ = ["BOUNDARY_FLAGS", "FemStepper"]

# Bitmask written as point_data["boundary"].
BOUNDARY_FLAGS: dict[str, int] = {"plate": 1, "axis": 2, "free": 4, "lateral": 8}
#: a mesh that its own remesh left below ``fem.remesh_min_angle`` (a boundary corner sharper than
#: the threshold allows no better) is remeshed again once its smallest angle has fallen by this
#: factor below what that remesh reached, not at every step
REPEAT_FACTOR = 0.9
#: the most times ``fem.remesh`` halves a move that inverts a triangle on a fresh mesh
MAX_HALVINGS = 6
#: the step record of ``fem.remesh``: count, overhanging noses the resampling closed, most
#: vertices a remesh gave, the volume the step's move corrections put back
#: (``fem_baseline.surface``), total wall time [s], the last transfer's relative changes of ∫a dV
#: (largest component, against ∫ tr a dV) and of the volume, and the resampling's change of
#: volume before its correction
_REMESH_FLOATS = (
    "volume_corrected remesh_s remesh_a_change remesh_volume_change remesh_resample_volume"
)
NO_REMESH = {"n_remesh": 0, "remesh_overhangs": 0, "remesh_vertices_max": 0} | dict.fromkeys(
    _REMESH_FLOATS.split(), 0.0
)

#: the stepper's state a refused step restores
_MOVED = "mesh a solution step_count on_plate history vertex_history gradient_history linear"
_STATE = (*_MOVED.split(), "remesh_record", "remesh_quality")


class _Inverted(BlowUp):
    """A move that inverts a triangle (``fem.remesh`` remeshes and tries the move again)."""


class FemStepper:
    """ALE finite-element stepper for a scene (``fem-p1p0``, ``fem-p1p0-stab``, ``fem-p2p1``, …).

    Parameters
    ----------
    scene : nem.scene.Scene
        The validated scene.
    solver : str
        Element pair name (``fem_baseline.pairs.PAIRS``).
    mesh : skfem.MeshTri, optional
        Initial mesh; default from the scene (``fem.mesh`` kind, ``geometry.nodes`` vertices).
    """

    def __init__(self, scene: Scene, solver: str = "fem-p2p1", mesh: MeshTri | None = None):
        self.scene = scene
        self.pair = get_pair(solver)
        self.name = solver
        g = scene.geometry
        if mesh is None and g.shape in RING_SHAPES:
            mesh = mesh_sphere(g)
        elif mesh is None:
            nr, nz = grid_for_nodes(g.nodes, g.radius, g.area() / g.radius, scene.fem.mesh)
            mesh = mesh_profile(g.profile, g.radius, nr, nz, scene.fem.mesh)
        self.mesh = mesh
        # vertices on the plate (no slip): the plate side, and vertices that land on it later
        self.on_plate = plate_and_axis(mesh.p.T, edge_spacing(mesh.p.T, mesh.t.T))[0]
        # velocity DOFs carried between steps (inertia only; set by the first solve)
        self.history: VelocityHistory | None = None
        # vertex velocities of the last steps (position_update = "ab2" only), and their
        # gradients L (n, 9) where a is evolved
        self.vertex_history: VelocityHistory | None = None
        self.gradient_history: VelocityHistory | None = None
        self.step_count = 0
        s = scene.suspension
        self.evolve_a = s.Np > 0 or scene.output.orientation
        self.a = np.broadcast_to(np.eye(3) / 3, (mesh.nvertices, 3, 3)).copy()
        self.solution: StokesSolution | None = None
        self.linear = LinearSolver(scene.solver.linear)  # warm start and AMG reuse across steps
        self.remesh_record = dict(NO_REMESH)
        self.remesh_quality = np.inf  # the smallest angle the last remesh reached [deg]
        self.size_rule = SizeRule.of(mesh)  # the remesh's target size (fem_baseline.resample)

    # -- driver protocol -------------------------------------------------------------------
    def header(self) -> dict:
        """Solver name, physical parameters and the resolved scene (for ``summary.json``)."""
        return {
            **header_for(self.scene, self.name),
            "fem": {
                "pair": self.pair.name,
                "mesh": self.scene.fem.mesh,
                "smoothing": self.scene.fem.smoothing,
                "penalty": self.scene.fem.penalty,
                "remesh": self.scene.fem.remesh,
                "remesh_min_angle": self.scene.fem.remesh_min_angle,
                "n_vertices": int(self.mesh.nvertices),
                "n_triangles": int(self.mesh.nelements),
            },
        }

    def solve(self) -> None:
        """Solve the Stokes problem on the current mesh; raise ``BlowUp`` if it is not finite.

        With inertia the first call sets the initial state instead (no solve).
        """
        if self.scene.inertia.enabled and self.history is None:
            self.solution = initial_state(
                self.mesh, self.pair, self.scene.initial.velocity_z, self.on_plate
            )
            self.history = VelocityHistory(self.solution.u)
        else:
            self.solution = self._solve(self.mesh, self.a)
        if self.scene.time.position_update == "ab2":
            self.vertex_history = VelocityHistory(self.solution.velocity_at_vertices())
            if self.evolve_a:
                self.gradient_history = VelocityHistory(self._flat_gradient(self.solution))

    def propose_dt(self) -> TimeStep:
        """The largest Δt the criteria of ``nem.solver.timestep`` allow on the vertices."""
        sol = self.solution
        return proposed_step(
            self.scene.time,
            sol.velocity_gradient_tensor(),
            sol.velocity_at_vertices(),
            edge_spacing(self.mesh.p.T, self.mesh.t.T),
            a=self.a if self.evolve_a else None,
            suspension=self.scene.suspension,
            capillary=self._capillary_bound(),
        )

    def _capillary_bound(self) -> float:
        """``nem.solver.timestep.capillary_bound`` of the free facets (inf without γ)."""
        f = self.scene.fluid
        if f.surface_tension <= 0.0:
            return math.inf
        ends = self.mesh.p[:, self.mesh.facets[:, self.mesh.boundaries["free"]]]
        lengths = np.linalg.norm(ends[:, 1] - ends[:, 0], axis=0)
        return capillary_bound(lengths, eta=f.viscosity, gamma=f.surface_tension)

    def advance(self, dt: float) -> None:
        """One ALE step of length ``dt`` [s] (orientation, mesh motion, rebuild, re-solve).

        A failed step (inverted element, non-finite solution) restores the state and raises
        ``StepRejected`` with a smaller Δt.
        """
        step_or_restore(self, _STATE, self._step, dt)

    def _step(self, dt: float) -> None:
        if not self.scene.fem.remesh:
            return self._ale_step(dt)
        self.remesh_record = {**self.remesh_record, "volume_corrected": 0.0}
        self._followed(dt, self.step_count, 0)

    def _followed(self, dt: float, count: int, halvings: int) -> None:
        """``fem.remesh``'s moves over ``dt``: a move; if it inverts a triangle, a remesh and the
        move again; if that inverts too, two of dt/2. x + Δt v keeps a triangle's orientation if
        ‖Δt ∇v‖₂ < 1 on it, whatever its shape: past that (a contact line) only halving helps."""
        for attempt in ("move", "remeshed"):
            on_plate, record = self.on_plate, self.remesh_record
            self.step_count = count
            try:
                self._ale_step(dt)
                break
            except _Inverted as exc:  # undo the move's changes (its correction is in the record)
                self.step_count, self.on_plate, self.remesh_record = count, on_plate, record
                if attempt == "move":
                    self._remesh()
                elif halvings == MAX_HALVINGS:
                    why = f"{exc.reason}, also on a new mesh and in moves of Δt/{2**halvings}"
                    raise _Inverted(why) from exc
                else:
                    for _ in range(2):
                        self._followed(0.5 * dt, count, halvings + 1)
                    return
        q = mesh_quality(self.mesh.p, self.mesh.t).min_angle_deg
        if q < self.scene.fem.remesh_min_angle and q < REPEAT_FACTOR * self.remesh_quality:
            self._remesh()

    def _ale_step(self, dt: float) -> None:
        self.step_count += 1
        sol = self.solution
        update, past = self.scene.time.position_update, self.vertex_history
        adams = update == "ab2" and past.previous is not None
        if update == "midpoint" or (update == "ab2" and not adams):  # AB2's first step: midpoint
            # the predictor solves at t_n + Δt/2 with a^{n+1/2}; the corrector's transport takes
            # the gradient of that solve: both halves second order in Δt
            v = sol.velocity_at_vertices()
            half, w = self._moved(self.mesh, v, 0.5 * dt)
            if self.evolve_a:
                a = self._transport(half, w, v, sol.velocity_gradient_tensor(), 0.5 * dt)
            else:
                a = self.a
            sol = self._solve(half, a, self._inertia(w, 0.5 * dt, "euler"))
        v = sol.velocity_at_vertices()
        if adams:
            # the vertices and a take their rates at t_n + Δt/2, extrapolated from the last two
            # solves (second order with one solve a step)
            v = past.extrapolated(dt)
            v[self.on_plate] = 0.0  # a vertex that landed last step has v^{n−1} ≠ 0
        new, w = self._moved(self.mesh, v, dt)
        if self.scene.fem.remesh and self.scene.geometry.lateral == "free":
            restored = volume_restored(self.mesh, new, self.on_plate)
            w = w + (restored.p - new.p).T / dt  # the mesh moves with the correction
            net = self.remesh_record["volume_corrected"] + mesh_volume(restored) - mesh_volume(new)
            self.remesh_record = {**self.remesh_record, "volume_corrected": net}  # summed by move
            new = self._checked(restored)
        if self.evolve_a:
            if adams:
                L = self.gradient_history.extrapolated(dt).reshape(-1, 3, 3)
            else:
                L = sol.velocity_gradient_tensor()
            self.a = self._transport(new, w, v, L, dt)
        self.mesh = new
        self.solution = self._solve(new, self.a, self._inertia(w, dt))
        if self.history is not None:
            self.history = self.history.advanced(self.solution.u, dt)
        if past is not None:
            self.vertex_history = past.advanced(self.solution.velocity_at_vertices(), dt)
        if self.gradient_history is not None:
            flat = self._flat_gradient(self.solution)
            self.gradient_history = self.gradient_history.advanced(flat, dt)

    def snapshot(self) -> Snapshot:
        """Vertices, triangles, fields and the step record (DESIGN §3 output, plus quality)."""
        sol, mesh = self.solution, self.mesh
        v = sol.velocity_at_vertices()
        n = mesh.nvertices
        eig = np.linalg.eigvalsh(self.a)
        flags = np.zeros(n, dtype=np.int32)
        for name, bit in BOUNDARY_FLAGS.items():
            flags[ale.boundary_vertices(mesh, name)] |= bit
        flags[self.on_plate] |= BOUNDARY_FLAGS["plate"]  # also vertices alone on the plate
        axis = ale.boundary_vertices(mesh, "axis")
        record = {
            "h_axis": float(mesh.p[1, axis].max()) if axis.size else float("nan"),
            "volume": float(2 * np.pi * triangle_volumes(mesh.p.T, mesh.t.T).sum()),
            "max_speed": float(np.max(np.linalg.norm(v, axis=1))),
            "min_eig_a": float(eig.min()),
            "max_eig_a": float(eig.max()),
            "n_nodes": int(n),
            **mesh_quality(mesh.p, mesh.t).as_record(),
            "solve_status": sol.status,
            "pressure_null_space": sol.diagnostics["pressure_null_space"],
            "r_contact": float(mesh.p[0, self.on_plate].max(initial=0.0)),
            "r_extent": float(mesh.p[0].max()),
            "assembly_s": sol.diagnostics["assembly_time"],
            "solve_s": sol.diagnostics["solve_time"],
            **{k: sol.diagnostics[k] for k in LINEAR_RECORD},
        }
        if self.scene.fem.remesh:
            record.update(self.remesh_record)
        if self.scene.inertia.enabled:
            record["kinetic_energy"] = kinetic_energy(sol, self.scene.fluid.density)
        return Snapshot(
            points=mesh.p.T,
            triangles=mesh.t.T,
            point_data={
                "velocity": np.column_stack([v[:, 0], np.zeros(n), v[:, 1]]),
                "pressure": sol.pressure_at_vertices(),
                "orientation": self.a.reshape(n, 9),
                "orientation_eigenvalues": eig,
                "boundary": flags,
            },
            record=record,
        )

    # -- internals -------------------------------------------------------------------------
    def _moved(self, mesh: MeshTri, v: NDArray, dt: float) -> tuple[MeshTri, NDArray]:
        window = self.scene.geometry.lateral != "free"  # a piece of an infinite film
        new, w = ale.move_mesh(mesh, v, dt, self.scene.fem.smoothing, window)
        new, self.on_plate = landed(new, self.on_plate, mesh.p)
        return self._checked(new), w

    def _checked(self, mesh: MeshTri) -> MeshTri:  # raise _Inverted if a triangle inverts
        bad = np.flatnonzero(signed_areas(mesh.p, mesh.t) <= 0)
        if not bad.size:
            return mesh
        r, z = mesh.p[:, mesh.t[:, bad[0]]].mean(axis=1)
        at = f"{bad.size} triangles, the first at (r, z) = ({r:.4g}, {z:.4g}) m"
        raise _Inverted(f"inverted element at step {self.step_count} ({at})")

    def _remesh(self) -> None:
        """Remesh the current domain (its boundary resampled, the volume kept), carry a, the plate
        vertices and the histories over, and re-solve (with inertia: carry v and p)."""
        tic = time.perf_counter()
        old, sol, a_old = self.mesh, self.solution, self.a
        poly = mesh_polygon(old, boundary_loops(old))
        poly, plate, resample_change, overhangs = resampled(
            old, poly, self.size_rule, self.on_plate
        )
        out = remesh(old, poly)
        new = out.mesh
        a = carried(old, out, self.a, orientation_at)
        on_plate = np.zeros(new.nvertices, dtype=bool)
        on_plate[: out.s.size] = plate
        self.mesh, self.a, self.on_plate = new, a, on_plate
        self.linear = LinearSolver(self.scene.solver.linear)  # a new system: no AMG reuse
        if self.history is not None:  # inertia: the velocity is state, carried, not solved
            vb = Basis(new, self.pair.velocity_element, intorder=self.pair.intorder)
            pb = vb.with_element(self.pair.pressure)
            self.history = transferred_history(self.history, sol.velocity_basis, vb)
            p = transfer_dofs(sol.pressure_basis, sol.p, pb)
            u = self.history.current
            self.solution = replace(sol, velocity_basis=vb, pressure_basis=pb, u=u, p=p)
        else:
            self.solution = self._solve(new, a)
        for name, values in (
            ("vertex_history", self.solution.velocity_at_vertices()),
            ("gradient_history", self._flat_gradient(self.solution)),
        ):
            if (h := getattr(self, name)) is not None:
                previous = None if h.previous is None else carried(old, out, h.previous)
                setattr(self, name, VelocityHistory(values, previous, h.dt_previous))
        self.remesh_quality = mesh_quality(new.p, new.t).min_angle_deg
        a_change, volume_change = transfer_changes(old, new, a_old, a)
        r = self.remesh_record
        self.remesh_record = {
            **r,
            "n_remesh": r["n_remesh"] + 1,
            "remesh_overhangs": r["remesh_overhangs"] + overhangs,
            "remesh_s": r["remesh_s"] + time.perf_counter() - tic,
            "remesh_a_change": a_change,
            "remesh_volume_change": volume_change,
            "remesh_resample_volume": resample_change,
            "remesh_vertices_max": max(r["remesh_vertices_max"], int(new.nvertices)),
        }

    def _inertia(self, w: NDArray, dt: float, scheme: str | None = None):
        """The inertia hook of ``solve_stokes`` for a step ``dt`` with mesh velocity ``w``."""
        if self.history is None:
            return None
        return inertia_system(
            self.history,
            w,
            dt,
            density=self.scene.fluid.density,
            scheme=scheme or self.scene.inertia.scheme,
        )

    def _solve(self, mesh: MeshTri, a: NDArray, inertia=None) -> StokesSolution:
        f, s, g = self.scene.fluid, self.scene.suspension, self.scene.geometry
        k = f.density * f.omega**2
        rho_g = f.density * f.gravity
        dirichlet, traction = {"plate": "noslip"}, {}
        if g.lateral != "free":
            lateral = ale.boundary_vertices(mesh, "lateral")
            h = float(mesh.p[1, lateral].max())  # current film height at the lateral edge
            film = exact.flat_film(h, eta=f.viscosity, density=f.density, omega=f.omega)
            if g.lateral == "exact_traction":
                traction["lateral"] = film.traction
            else:
                dirichlet["lateral"] = film.velocity
        sol = solve_stokes(
            mesh,
            self.pair,
            eta=f.viscosity,
            Np=s.Np,
            a=a,
            closure=s.closure,
            body_force=lambda r, z: (k * r, np.full_like(r, -rho_g)),
            dirichlet=dirichlet,
            traction=traction,
            penalty=self.scene.fem.penalty,
            inertia=inertia,
            noslip_vertices=np.flatnonzero(self.on_plate),
            linear=self.linear,
            surface_tension=(
                ("free", f.surface_tension, self.scene.time.capillary_force)
                if f.surface_tension > 0.0
                else None
            ),
        )
        if not np.all(np.isfinite(sol.u)):
            raise BlowUp(
                f"{sol.status} {self.pair.name} system at step {self.step_count}: velocity not "
                f"finite (pressure null space {sol.diagnostics['pressure_null_space']})"
            )
        return sol

    @staticmethod
    def _flat_gradient(sol: StokesSolution) -> NDArray:
        """L at the vertices as (n, 9), the shape the gradient history carries."""
        return sol.velocity_gradient_tensor().reshape(-1, 9)

    def _transport(self, new: MeshTri, w: NDArray, v: NDArray, L: NDArray, dt: float) -> NDArray:
        """Orientation at the new vertices: semi-Lagrangian transport with the vertex velocity
        ``v`` of the move (a at the departure points by ``recovery.orientation_at``), then
        ``orientation.step`` with the velocity gradient ``L`` (n, 3, 3) at the current mesh's
        vertices, carried with the mesh's numbering."""
        old = self.mesh
        departure = old.p.T - dt * (v - w)  # x_new − Δt v = x_old − Δt (v − v_mesh)
        a_dep = orientation_at(old, self.a, departure)
        L_dep = ale.interpolate_p1(old, L, departure)
        s = self.scene.suspension
        return orientation.step(
            a_dep,
            L_dep,
            dt,
            k=s.k,
            Dr=s.Dr,
            method=self.scene.time.orientation_method,
            closure=s.closure,
        )
