"""PFEM: finite-element pairs on the Lagrangian cloud's α-shape triangles, rebuilt every step.

The particle finite element method (Idelsohn, Oñate & Del Pin 2004): the particles are the
vertices, and each step the cloud layer (``nem.solver.cloud_stepper``) re-triangulates them
(Delaunay + α-shape, insertion and removal, contact, volume correction: the NEM's own cloud);
here the kept triangles become a scikit-fem ``MeshTri`` and the axisymmetric Stokes problem is
solved on it with a mixed pair (``fem_baseline.stokes.solve_stokes``, the ALE baseline's forms
and linear-solver layer): ``pfem-p2p1`` (Taylor–Hood) or ``pfem-mini`` (P1 + bubble / P1).

- Boundary facets are tagged from the cloud's node flags: ``plate`` (both ends on the plate:
  no slip), ``axis`` (both on the axis: u_r = 0), ``lateral`` (both on the lateral side: the
  film's exact velocity or traction), ``free`` the rest (traction free, or with
  ``fluid.surface_tension`` γ > 0 the capillary load of ``nem.physics.capillarity`` through
  ``solve_stokes``: these are the cloud's ``free_surface_edges``, on which NEM puts it). Plate
  vertices without a plate facet (a node that has just landed) are no-slip too.
- The particles carry a (coupled through N_p as P1 at the vertices, as the ALE FEM does) and,
  with inertia, their velocities: the carried field of a step is the P1 interpolant of the
  vertex velocities (midside values the mean of the edge's ends, bubbles zero), and since the
  mesh moves with the fluid the Lagrangian ρ Dv/Dt has no convective term. The midside (and
  bubble) values of a solve are not carried: the next mesh has other edges.
- Volume: the P2 velocity is quadratic along the boundary edges; its flux through them is what
  its incompressibility sets to zero, and the vertices' straight move misses the midside part of
  it, so with P2–P1 the cloud layer restores the volume after every move
  (``time.volume_correction``, on whatever the scene says). MINI's bubbles vanish on the edges:
  its move carries the discrete flux, as NEM's does.
- Linear solves: ``solver.linear = "auto"`` takes the direct path up to
  ``PFEM_KRYLOV_UNKNOWNS`` unknowns, not the shared layer's ``AUTO_KRYLOV_UNKNOWNS``: the
  α-shape triangles of a spun film are slivers on which the AMG-preconditioned GMRES needs
  hundreds of iterations (or falls back to direct), so SuperLU stays the faster path far
  beyond the crossover measured on quality meshes (docs/pfem-speed.md).
- Nodal velocity gradient: the consistent L² projection of the element gradients onto P1
  (``StokesSolution.velocity_gradient_at_vertices``), exact for a linear gradient (a quadratic
  velocity) at every vertex, the plate's and the free surface's too, where a lumped projection
  or an area-weighted mean of element gradients is not (``tests/test_fem_gradient.py``).

References
----------
Idelsohn S. R., Oñate E., Del Pin F. (2004). The particle finite element method: a powerful tool
to solve incompressible flows with free-surfaces and breaking waves. Int. J. Numer. Meth. Engng
61, 964–989. https://doi.org/10.1002/nme.1096
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from skfem import Basis, CellBasis, ElementTriP2, MeshTri, asm

from fem_baseline.inertia import mass
from fem_baseline.pairs import Pair, get_pair
from fem_baseline.quality import mesh_quality
from fem_baseline.stokes import StokesSolution, solve_stokes
from nem.errors import BlowUp
from nem.linalg import LINEAR_RECORD, LinearSolver
from nem.scene import Scene
from nem.solver.cloud_stepper import CloudStepper
from nem.solver.discretisation import CloudProblem, InertiaStep
from nem.solver.inertia import bdf_coefficients

__all__ = ["PFEM_KRYLOV_UNKNOWNS", "PFEM_PAIRS", "PfemDiscretisation", "PfemStepper", "cloud_mesh"]

#: PFEM solver name -> element pair (``fem_baseline.pairs``).
PFEM_PAIRS: dict[str, str] = {"pfem-p2p1": "fem-p2p1", "pfem-mini": "fem-mini"}
#: ``auto`` takes the Krylov path from this many unknowns on, on the cloud's triangles (module
#: doc; the direct and Krylov times of the 60 s spin's systems: docs/pfem-speed.md).
PFEM_KRYLOV_UNKNOWNS = 64_000


def cloud_mesh(
    nodes: NDArray, triangles: NDArray, on_plate: NDArray, on_axis: NDArray, on_lateral: NDArray
) -> MeshTri:
    """``MeshTri`` of counter-clockwise ``triangles`` (m, 3) on ``nodes`` (n, 2), its boundary
    facets tagged from the node flags (module doc)."""
    mesh = _mesh(nodes, triangles)
    facets = mesh.boundary_facets()
    i, j = mesh.facets[:, facets]
    plate = on_plate[i] & on_plate[j]
    axis = on_axis[i] & on_axis[j] & ~plate
    lateral = on_lateral[i] & on_lateral[j] & ~plate & ~axis
    tags = {"plate": plate, "axis": axis, "lateral": lateral, "free": ~(plate | axis | lateral)}
    return mesh.with_boundaries({name: facets[mask] for name, mask in tags.items()})


def _mesh(nodes: NDArray, triangles: NDArray) -> MeshTri:
    """``MeshTri`` of (n, 2) nodes and (m, 3) triangles, their order kept."""
    p = np.ascontiguousarray(np.asarray(nodes, dtype=float).T)
    return MeshTri(p, np.ascontiguousarray(np.asarray(triangles).T), sort_t=False)


def vertex_interpolant(basis: CellBasis, velocity: NDArray) -> NDArray:
    """DOFs of the P1 interpolant of vertex ``velocity`` (n, 2) in a P2 or MINI vector basis:
    vertex values, edge midpoints the mean of the ends, bubble coefficients zero."""
    u = np.zeros(basis.N)
    u[basis.nodal_dofs[0]], u[basis.nodal_dofs[1]] = velocity.T
    if basis.facet_dofs.size:
        i, j = basis.mesh.facets
        u[basis.facet_dofs[0]], u[basis.facet_dofs[1]] = (0.5 * (velocity[i] + velocity[j])).T
    return u


@dataclass(frozen=True)
class PfemSolution:
    """A PFEM state as the cloud layer reads it, and the finite-element solution behind it."""

    fem: StokesSolution
    info: dict

    @property
    def velocity(self) -> NDArray:
        return self.fem.velocity_at_vertices()

    @property
    def pressure_nodes(self) -> NDArray:
        return self.fem.pressure_at_vertices()


class PfemDiscretisation:
    """A mixed pair on the cloud's triangles (``nem.solver.discretisation.Discretisation``)."""

    def __init__(self, pair: str | Pair, penalty: float = 0.05):
        self.pair = get_pair(pair)
        self.penalty = penalty
        # P1 and MINI (its bubbles vanish on the edges) are linear along the boundary edges;
        # P2 is not: the vertices' move misses the midside part of the boundary flux
        self.linear_boundary = not isinstance(self.pair.velocity, ElementTriP2)

    def header(self) -> dict:
        volume = "the scene's" if self.linear_boundary else "every step"
        return {"pfem": {"pair": self.pair.name, "volume_correction": volume}}

    def prepare(self, domain, *, gradients: bool) -> PfemOnCloud:
        """The α-shape's triangles (counter-clockwise) as the step's mesh (tagged at solve)."""
        return PfemOnCloud(self.pair, self.penalty, domain.nodes, domain.triangles)


@dataclass(frozen=True)
class PfemOnCloud:
    """The pair on one α-shape of the cloud."""

    pair: Pair
    penalty: float
    nodes: NDArray
    triangles: NDArray

    def solve(self, problem: CloudProblem) -> PfemSolution:
        """The Stokes problem of the cloud on its triangles (``fem_baseline.stokes``)."""
        mesh = cloud_mesh(
            self.nodes, self.triangles, problem.on_plate, problem.on_axis, problem.on_lateral
        )
        dirichlet, traction = {}, {}
        if mesh.boundaries["plate"].size:
            dirichlet["plate"] = "noslip"
        if problem.film is not None and mesh.boundaries["lateral"].size:
            if problem.lateral == "exact_velocity":
                dirichlet["lateral"] = problem.film.velocity
            else:
                traction["lateral"] = problem.film.traction
        sol = solve_stokes(
            mesh,
            self.pair,
            eta=problem.eta,
            Np=problem.Np,
            a=problem.a if problem.Np else None,
            closure=problem.closure,
            body_force=problem.body_force,
            dirichlet=dirichlet,
            traction=traction,
            penalty=self.penalty,
            inertia=None if problem.inertia is None else _inertia(problem.inertia),
            noslip_vertices=np.flatnonzero(problem.on_plate),
            linear=problem.linear,
            surface_tension=_capillary(problem),
        )
        if not np.all(np.isfinite(sol.u)):
            raise BlowUp(f"{sol.status} {self.pair.name} system on the cloud: velocity not finite")
        d = sol.diagnostics
        info = {
            "status": sol.status,
            "assembly_s": d["assembly_time"],
            "solve_s": d["solve_time"],
            **{k: d[k] for k in LINEAR_RECORD},
        }
        return PfemSolution(sol, info)

    def initial_state(self, velocity: NDArray, info: dict) -> PfemSolution:
        """The P1 interpolant of a given vertex velocity (no solve, pressure 0)."""
        vb = Basis(
            _mesh(self.nodes, self.triangles),
            self.pair.velocity_element,
            intorder=self.pair.intorder,
        )
        pb = vb.with_element(self.pair.pressure)
        u = vertex_interpolant(vb, velocity)
        return PfemSolution(StokesSolution(self.pair, vb, pb, u, np.zeros(pb.N), "ok", {}), info)

    def velocity_gradient(self, solution: PfemSolution) -> NDArray:
        """L (n, 3, 3) at the vertices from the projected element gradients (module doc)."""
        return solution.fem.velocity_gradient_tensor()

    def kinetic_energy(self, solution: PfemSolution, density: float, mass_kind: str) -> float:
        """E = ½ ρ ∫ |v|² dV = π ρ uᵀ M u of the element field (consistent mass)."""
        u, vb = solution.fem.u, solution.fem.velocity_basis
        return float(np.pi * density * u @ (asm(mass, vb) @ u))

    def record(self) -> dict:
        """The smallest angle of the step's triangles [deg]."""
        return {"min_angle_deg": mesh_quality(self.nodes.T, self.triangles.T).min_angle_deg}


def _capillary(problem: CloudProblem) -> tuple[str, float, str] | None:
    """The ``solve_stokes`` capillary load on the ``free`` facets (``cloud_mesh``'s tags are the
    cloud's ``free_surface_edges``, NEM's), or None with γ = 0: no term at all."""
    if problem.surface_tension <= 0.0:
        return None
    return ("free", problem.surface_tension, problem.capillary_force)


def _inertia(step: InertiaStep):
    """The ``solve_stokes`` inertia hook: (ρ c₀/Δt) M and (ρ/Δt) M (c₁ vⁿ − c₂ vⁿ⁻¹), the
    carried vertex velocities interpolated into the velocity basis (module doc)."""
    c0, c1, c2 = bdf_coefficients(step.scheme, step.dt, step.history.dt_previous)

    def system(vb: CellBasis):
        past = c1 * step.history.current
        if c2:
            past = past - c2 * step.history.previous
        m = asm(mass, vb)
        load = (step.density / step.dt) * (m @ vertex_interpolant(vb, past))
        return ((step.density * c0 / step.dt) * m).tocsr(), load

    return system


class PfemStepper(CloudStepper):
    """The cloud of a scene with a PFEM pair on it (``PFEM_PAIRS``; driver protocol)."""

    def __init__(self, scene: Scene, *, solver: str = "pfem-p2p1", nodes: NDArray | None = None):
        if solver not in PFEM_PAIRS:
            raise ValueError(f"PFEM solver {solver!r} is not known: choose one of {PFEM_PAIRS}")
        scheme = PfemDiscretisation(PFEM_PAIRS[solver], scene.fem.penalty)
        super().__init__(scene, scheme, solver=solver, nodes=nodes)
        self.linear = LinearSolver(scene.solver.linear, krylov_from=PFEM_KRYLOV_UNKNOWNS)
