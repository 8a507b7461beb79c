"""NEM on the cloud: natural-neighbour shape functions, every integration and pressure option.

The seed's discretisation (Cueto et al. 2008, §Discrete model) as a
``nem.solver.discretisation.Discretisation``: ``prepare`` builds the integration rule of the
α-shape (``nem.solver.problem.integration_rule``; with Gauss integration and an evolving
orientation also an SCNI rule, whose smoothed gradients are the nodal ones: the seed's eq. 30 is
undefined at the nodes), ``solve`` assembles and solves the mixed problem
(``nem.solver.stokes``), with the capillary load of ``nem.physics.capillarity`` on the nodal
velocity dofs of the free surface, and the nodal velocity gradient is the SCNI-smoothed one.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from nem.errors import BlowUp, InputError
from nem.physics import capillarity, kinematics, wetting
from nem.solver import inertia
from nem.solver.discretisation import CloudProblem
from nem.solver.gradient_recovery import recovered_gradients
from nem.solver.integration import IntegrationRule, node_gradients, scni_rule
from nem.solver.problem import (
    SHAPE_FUNCTIONS,
    NemMethod,
    integration_rule,
    orientation_at_points,
)
from nem.solver.stokes import StokesSolution, solve_stokes, traction_vector


class NemDiscretisation:
    """A NEM variant (``NemMethod``) as a discretisation of the cloud."""

    # the α-NEM shape functions are linear along boundary edges (nem.solver.stokes)
    linear_boundary = True

    def __init__(self, method: NemMethod, nodal_gradient: str = "scni"):
        self.method = method
        self.shape = SHAPE_FUNCTIONS[method.interpolant]
        self.nodal_gradient = nodal_gradient  # nem.choices.NODAL_GRADIENTS

    @classmethod
    def from_scene(cls, scene) -> NemDiscretisation:
        """The variant of the scene's ``[nem]`` section."""
        o = scene.nem
        return cls(
            NemMethod(
                o.interpolant,
                o.integration,
                o.pressure,
                o.gauss_order,
                o.alpha,
                o.pressure_jump,
                o.jump_scaling,
            ),
            o.nodal_gradient,
        )

    def header(self) -> dict:
        return {"nem": {**dataclasses.asdict(self.method), "nodal_gradient": self.nodal_gradient}}

    def prepare(self, domain, *, gradients: bool) -> NemOnCloud:
        """The integration rule (and the gradient rule) of ``domain``; BlowUp if the cloud is
        too degenerate for the shape functions."""
        try:
            rule = integration_rule(domain, self.method)
            gradient_rule = rule
            if rule.cell_map is None and gradients and self.nodal_gradient == "scni":
                gradient_rule = scni_rule(domain, self.shape)  # Gauss: nodal gradients
        except InputError as exc:
            raise BlowUp(f"shape functions failed: {exc}") from exc
        return NemOnCloud(self, domain, rule, gradient_rule)


@dataclasses.dataclass(frozen=True)
class NemOnCloud:
    """NEM built on one α-shape: its rule and the rule of its nodal gradients."""

    scheme: NemDiscretisation
    domain: object
    rule: IntegrationRule
    gradient_rule: IntegrationRule

    def solve(self, problem: CloudProblem) -> StokesSolution:
        """The mixed Stokes solve of ``problem`` (``nem.solver.stokes.solve_stokes``)."""
        rule, nodes, method = self.rule, problem.nodes, self.scheme.method
        n = len(nodes)
        a_points = orientation_at_points(rule, problem.a) if problem.Np > 0.0 else None
        force = problem.body_force(rule.source_points[:, 0], rule.source_points[:, 1])
        mass, inertia_load = self._inertia_terms(problem)
        plate = np.flatnonzero(problem.on_plate)
        if problem.slip_length is None:
            dofs = [plate, n + plate, np.flatnonzero(problem.on_axis & ~problem.on_plate)]
        else:  # Navier slip: the plate holds v_z only, the axis v_r (its corner included)
            dofs = [n + plate, np.flatnonzero(problem.on_axis)]
        values = [np.zeros(len(d)) for d in dofs]
        load = None
        if problem.film is not None:
            if problem.lateral == "exact_velocity":
                idx = np.flatnonzero(problem.on_lateral & ~problem.on_plate)
                if problem.slip_length is not None:  # the slipping corner takes the film's v_r
                    idx = np.flatnonzero(problem.on_lateral)
                vr, vz = problem.film.velocity(*nodes[idx].T)
                free_z = ~problem.on_plate[idx]  # the plate holds v_z = 0 already
                dofs += [idx, n + idx[free_z]]
                values += [vr, vz[free_z]]
            else:
                edges = problem.domain.boundary_edges
                edges = edges[problem.on_lateral[edges].all(axis=1)]
                load = traction_vector(nodes, edges, problem.film.traction)
        if inertia_load is not None:
            load = inertia_load if load is None else load + inertia_load
        if problem.surface_tension > 0.0:  # γ = 0: no term at all, bit-identical to before
            edges = problem.free_surface_edges()
            tension = capillarity.surface_tension_load(
                nodes, edges, problem.surface_tension, problem.capillary_force
            )
            if problem.contact_angle is not None:
                contact = wetting.contact_nodes(edges, problem.on_plate)
                tension += wetting.contact_line_load(
                    nodes, contact, problem.surface_tension, problem.contact_angle
                )
            load = tension if load is None else load + tension
            if problem.capillary_dt is not None:
                stiff = capillarity.surface_stiffness(
                    nodes,
                    edges,
                    problem.surface_tension,
                    problem.capillary_dt,
                    problem.capillary_force,
                )
                mass = stiff if mass is None else mass + stiff
        if problem.slip_length is not None:
            plate_edges = wetting.plate_edges(problem.domain.boundary_edges, problem.on_plate)
            friction = wetting.navier_friction(nodes, plate_edges, problem.eta, problem.slip_length)
            mass = friction if mass is None else mass + friction
        return solve_stokes(
            problem.domain,
            rule,
            self.scheme.shape,
            eta=problem.eta,
            body_force=force,
            fixed=(np.concatenate(dofs), np.concatenate(values)),
            pressure=method.pressure,
            Np=problem.Np,
            a_points=a_points,
            closure=problem.closure,
            load=load,
            stabilisation=method.stabilisation,
            jump_inertia=self._jump_inertia(problem),
            mass=mass,
            linear=problem.linear,
        )

    def _inertia_terms(self, problem: CloudProblem):
        """(mass block, load) of ρ Dv/Dt (``inertia.inertia_terms``); (None, None) without."""
        step = problem.inertia
        if step is None:
            return None, None
        return inertia.inertia_terms(
            self.rule, step.history, step.dt, density=step.density, scheme=step.scheme,
            mass=step.mass,
        )  # fmt: skip

    def _jump_inertia(self, problem: CloudProblem) -> float:
        """ρ c₀/Δt of the step for the pressure jump's transient weight; 0 without inertia or
        with ``jump_scaling = "stokes"``."""
        step = problem.inertia
        if step is None or self.scheme.method.jump_scaling == "stokes":
            return 0.0
        c0 = inertia.bdf_coefficients(step.scheme, step.dt, step.history.dt_previous)[0]
        return step.density * c0 / step.dt

    def initial_state(self, velocity: NDArray, info: dict) -> StokesSolution:
        """A given nodal velocity (no solve, pressure 0)."""
        zero = np.zeros(len(velocity))
        return StokesSolution(velocity, zero, zero, info)

    def velocity_gradient(self, solution: StokesSolution) -> NDArray:
        """Nodal L (n, 3, 3) from the SCNI-smoothed gradients of the solution's velocity, or
        with ``nodal_gradient = "ppr"`` from the recovered ones (``_recovered_gradient``)."""
        v = solution.velocity
        if self.scheme.nodal_gradient == "ppr":
            return self._recovered_gradient(v)
        grad_r, grad_z, hoop = node_gradients(self.gradient_rule)
        # hoop term: the smoothed (v_r / r)~ of SCNI, finite on the axis, passed as v_r with r = 1
        return kinematics.velocity_gradient(
            np.ones(len(v)),
            hoop @ v[:, 0],
            grad_r @ v[:, 0],
            grad_z @ v[:, 0],
            grad_r @ v[:, 1],
            grad_z @ v[:, 1],
        )

    def _recovered_gradient(self, v: NDArray) -> NDArray:
        """L from ``gradient_recovery.recovered_gradients`` of v on the α-shape's triangles (the
        hoop rate v_r / r, its limit ∂v_r/∂r on the axis: ``kinematics.velocity_gradient``)."""
        nodes = self.domain.nodes
        g = recovered_gradients(nodes, self.domain.triangles, v)
        return kinematics.velocity_gradient(
            nodes[:, 0], v[:, 0], g[:, 0, 0], g[:, 0, 1], g[:, 1, 0], g[:, 1, 1]
        )

    def kinetic_energy(self, solution: StokesSolution, density: float, mass: str) -> float:
        """½ ρ ∫ |v|² dV on the rule's mass matrix (``inertia.kinetic_energy``)."""
        return inertia.kinetic_energy(self.rule, solution.velocity, density=density, mass=mass)

    def record(self) -> dict:
        """Nothing NEM-specific in the step record."""
        return {}
