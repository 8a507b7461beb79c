"""Inertia of the FEM ALE baseline: ρ (∂v/∂t|_χ + ((v − w)·∇) v) on the moving mesh (DESIGN §6).

The degrees of freedom move with the mesh (velocity w), so the time derivative at fixed mesh
point χ is the backward difference of the DOF values (the same BDF coefficients as the NEM,
``nem.solver.inertia.bdf_coefficients``), and the relative velocity v − w convects. The
convection is linearised about the last velocity (Oseen): ((vⁿ − w)·∇) v^{n+1}. With
v_θ = 0 the axisymmetric convective term has no hoop part. Both are assembled on the new mesh:

    ∫ ρ [(c₀ v − c₁ vⁿ + c₂ vⁿ⁻¹)/Δt + ((vⁿ − w)·∇) v]·u r dΩ.

References
----------
Donea J., Huerta A., Ponthot J.-Ph., Rodríguez-Ferran A. (2004). Arbitrary Lagrangian–Eulerian
methods. Encyclopedia of Computational Mechanics, Wiley. https://doi.org/10.1002/0470091355.ecm009
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from skfem import (
    Basis,
    BilinearForm,
    CellBasis,
    ElementTriP1,
    ElementVector,
    LinearForm,
    MeshTri,
    asm,
)

from fem_baseline.pairs import Pair
from fem_baseline.stokes import StokesSolution
from nem.linalg import NO_SOLVE_RECORD
from nem.solver.inertia import VelocityHistory, bdf_coefficients

__all__ = ["inertia_system", "initial_state", "kinetic_energy", "mass", "uniform_velocity"]


@BilinearForm
def mass(u, v, w):
    """∫ u·v r dΩ."""
    return (u[0] * v[0] + u[1] * v[1]) * w.x[0]


@BilinearForm
def _convection(u, v, w):
    """∫ ((β·∇) u)·v r dΩ, β = ``w["beta"]`` (2, nel, nqp)."""
    beta, g = w["beta"], u.grad
    conv = [beta[0] * g[i][0] + beta[1] * g[i][1] for i in (0, 1)]
    return (conv[0] * v[0] + conv[1] * v[1]) * w.x[0]


@LinearForm
def _past(v, w):
    """∫ vₚ·v r dΩ of the combined past velocities ``w["past"]``."""
    p = w["past"]
    return (p[0] * v[0] + p[1] * v[1]) * w.x[0]


def inertia_system(
    history: VelocityHistory,
    mesh_velocity: NDArray,
    dt: float,
    *,
    density: float,
    scheme: str,
) -> Callable[[CellBasis], tuple[sp.csr_matrix, NDArray]]:
    """A function of the velocity basis giving (matrix, load) of the inertia term (module doc).

    ``history`` holds velocity DOF vectors of that basis's element; ``mesh_velocity`` (n, 2) is
    w at the vertices (linear on each triangle, as the ALE motion is).
    """
    c0, c1, c2 = bdf_coefficients(scheme, dt, history.dt_previous)

    def system(vb: CellBasis) -> tuple[sp.csr_matrix, NDArray]:
        p1 = vb.with_element(ElementVector(ElementTriP1()))
        w_dofs = np.zeros(p1.N)
        w_dofs[p1.nodal_dofs[0]], w_dofs[p1.nodal_dofs[1]] = mesh_velocity.T
        past = c1 * history.current
        if c2:
            past = past - c2 * history.previous
        beta = np.asarray(vb.interpolate(history.current)) - np.asarray(p1.interpolate(w_dofs))
        matrix = (density * c0 / dt) * asm(mass, vb) + density * asm(_convection, vb, beta=beta)
        load = (density / dt) * asm(_past, vb, past=vb.interpolate(past))
        return matrix.tocsr(), load

    return system


def uniform_velocity(vb: CellBasis, velocity_z: float) -> NDArray:
    """DOFs of v = (0, velocity_z) in the basis (L² projection: exact, constants are in it)."""
    return vb.project(lambda x: np.stack([0.0 * x[0], velocity_z + 0.0 * x[0]]))


def initial_state(
    mesh: MeshTri, pair: Pair, velocity_z: float, on_plate: NDArray[np.bool_]
) -> StokesSolution:
    """Step 0 of an inertial run: the uniform velocity (0, ``velocity_z``), zero on the plate
    vertices and the plate facets. The velocity is the initial condition, not a solve; no
    pressure is computed (0)."""
    vb = Basis(mesh, pair.velocity_element, intorder=pair.intorder)
    pb = vb.with_element(pair.pressure)
    u = uniform_velocity(vb, velocity_z)
    u[vb.nodal_dofs[:, on_plate].ravel()] = 0.0
    if "plate" in mesh.boundaries:
        u[vb.get_dofs("plate").all()] = 0.0
    info = {"pressure_null_space": 0, "residual": 0.0, "assembly_time": 0.0, "solve_time": 0.0}
    return StokesSolution(pair, vb, pb, u, np.zeros(pb.N), "ok", info | NO_SOLVE_RECORD)


def kinetic_energy(solution, density: float) -> float:
    """E = ½ ρ ∫ |v|² dV = π ρ uᵀ M u [J] of a solution's velocity DOFs (2π r dΩ)."""
    u = solution.u
    return float(np.pi * density * u @ (asm(mass, solution.velocity_basis) @ u))
