"""Assemble and solve one axisymmetric mixed Stokes problem (DESIGN §1 weak form, §4).

    [ A   Bᵀ ] [u]   [f]      A = viscous term, B = −∫ q div(u) r dΩ,
    [ B  −C  ] [p] = [0],     C = pressure-jump penalty (``fem-p1p0-stab`` only).

Boundary conditions: named Dirichlet boundaries (no slip or a given velocity), only u_r = 0 on
the axis, a given traction on named boundaries, traction free elsewhere. The saddle-point system
is solved by ``nem.linalg``, the layer the NEM solver uses too (SuperLU, or GMRES with a block
preconditioner from ``AUTO_KRYLOV_UNKNOWNS`` unknowns on). A singular system (plain P1–P0:
spurious pressure modes; it always takes the direct path) is reported in
``StokesSolution.status`` and ``diagnostics``, not hidden.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse.linalg import splu
from skfem import (
    Basis,
    BilinearForm,
    CellBasis,
    ElementTriP1,
    ElementTriP2,
    ElementVector,
    FacetBasis,
    InteriorFacetBasis,
    MeshTri,
    asm,
)

from fem_baseline import forms
from fem_baseline.pairs import Pair, get_pair
from nem.geometry.delaunay import area_average_to_nodes
from nem.linalg import LinearSolver, SaddlePoint, SingularSystem, krylov_tolerance
from nem.physics import capillarity, constitutive, kinematics

__all__ = ["StokesSolution", "solve_stokes", "pressure_nullity"]

VelocityBC = str | Callable[[NDArray, NDArray], tuple[NDArray, NDArray]]
TractionBC = Callable[[NDArray, NDArray, NDArray], tuple[NDArray, NDArray]]

# Relative residual above which a solve is flagged: a regular system solved by SuperLU in double
# precision leaves ~1e-12; a singular one that SuperLU still gets through leaves far more.
_RESIDUAL_TOL = 1e-8
# Polynomial degree k each pair's velocity reproduces (the bubble of MINI adds none): the velocity
# L² error is O(h^(k+1)), the scale the Krylov tolerance is tied to.
_VELOCITY_DEGREE = {"fem-p1p0": 1, "fem-p1p0-stab": 1, "fem-p2p1": 2, "fem-mini": 1}


@BilinearForm
def _p1_mass(u, v, w):
    """∫ u v dΩ (unweighted: the projection of ``velocity_gradient_at_vertices``)."""
    return u * v


@dataclass(frozen=True)
class StokesSolution:
    """Result of ``solve_stokes``.

    Attributes
    ----------
    pair : Pair
        The element pair used.
    velocity_basis, pressure_basis : skfem.CellBasis
        Bases on the mesh the problem was solved on.
    u : ndarray, shape (velocity_basis.N,)
        Velocity DOFs (interleaved u_r, u_z as scikit-fem orders them).
    p : ndarray, shape (pressure_basis.N,)
        Pressure DOFs.
    status : str
        ``"ok"``; ``"singular"``: spurious pressure modes in an unstabilised pair (the pressure
        is not unique; u and p are NaN when SuperLU met an exactly zero pivot, else the
        velocity may still be usable); ``"nan"``; or ``"inaccurate"`` (a direct solve left a
        residual above 1e-8; a Krylov solve meets its tolerance or falls back to direct).
    diagnostics : dict
        ``n_velocity_free``, ``n_pressure``, ``n_unknowns``, ``pressure_null_space`` (P0
        pressures: dimension of ker Bᵀ, see ``pressure_nullity``), ``residual``,
        ``assembly_time``, ``solve_time`` [s], and the ``nem.linalg`` solve record
        (``linear_method``, ``linear_iterations``, ``linear_residual``, …).
    """

    pair: Pair
    velocity_basis: CellBasis
    pressure_basis: CellBasis
    u: NDArray[np.float64]
    p: NDArray[np.float64]
    status: str
    diagnostics: dict = field(default_factory=dict)

    @property
    def mesh(self) -> MeshTri:
        """The mesh the problem was solved on."""
        return self.velocity_basis.mesh

    @property
    def ok(self) -> bool:
        """True when the solve is regular and finite."""
        return self.status == "ok"

    @property
    def u_r(self) -> NDArray[np.float64]:
        """u_r at the mesh vertices, shape (n,)."""
        return self.velocity_at_vertices()[:, 0]

    @property
    def u_z(self) -> NDArray[np.float64]:
        """u_z at the mesh vertices, shape (n,)."""
        return self.velocity_at_vertices()[:, 1]

    def velocity_at_vertices(self) -> NDArray[np.float64]:
        """(u_r, u_z) at the vertices, shape (n, 2) (Lagrange vertex DOFs)."""
        nodal = self.velocity_basis.nodal_dofs
        return np.column_stack([self.u[nodal[0]], self.u[nodal[1]]])

    def pressure_at_vertices(self) -> NDArray[np.float64]:
        """Pressure at the vertices, shape (n,); P0 pressures are area-averaged to the vertices."""
        if not self.pair.discontinuous_pressure:
            return self.p[self.pressure_basis.nodal_dofs[0]]
        return area_average_to_nodes(self.mesh.p.T, self.mesh.t.T) @ self.p

    def velocity_gradient_at_vertices(self) -> NDArray[np.float64]:
        """(∂u_r/∂r, ∂u_r/∂z, ∂u_z/∂r, ∂u_z/∂z) at the vertices, shape (n, 4).

        Consistent L² projection onto P1, M g = ∫ ∇u φ_i dΩ with M the P1 mass: exact for a
        gradient that is linear (a P2 velocity that is quadratic) at every vertex, those on the
        boundary too, where the lumped projection ∫ g φ_i / ∫ φ_i is not (it reads the gradient
        about a third of an element inside: the wall shear of a film). Tested in
        ``tests/test_fem_gradient.py``.
        """
        vb = self.velocity_basis
        grad = vb.interpolate(self.u).grad
        p1 = vb.with_element(ElementTriP1())
        comps = np.stack([grad[0][0], grad[0][1], grad[1][0], grad[1][1]])
        load = np.zeros((4, self.mesh.nvertices))
        for i, phi in enumerate(p1.basis):
            wphi = np.asarray(phi[0]) * p1.dx
            for c in range(4):
                np.add.at(load[c], p1.element_dofs[i], (comps[c] * wphi).sum(axis=1))
        return splu(asm(_p1_mass, p1).tocsc()).solve(load.T)

    def velocity_gradient_tensor(self) -> NDArray[np.float64]:
        """L (n, 3, 3) at the vertices, hoop rate u_r/r included (``nem.physics.kinematics``),
        from ``velocity_gradient_at_vertices``."""
        g = self.velocity_gradient_at_vertices()
        return kinematics.velocity_gradient(self.mesh.p[0], self.u_r, *g.T)

    @property
    def cells(self) -> NDArray[np.float64]:
        """The mesh triangles (m, 3, 2) in (r, z): the cells of ``verification.norms``."""
        return np.transpose(self.mesh.p[:, self.mesh.t], (2, 1, 0))

    def evaluate(self, bary: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """Velocity (m, q, 2), gradient (m, q, 4), pressure (m, q) at barycentric ``bary`` (q, 3)
        of every element, by scikit-fem's own bases on that quadrature.

        The reference coordinates are (λ₁, λ₂): scikit-fem's reference triangle has its vertices
        at (0, 0), (1, 0), (0, 1) in the order of ``mesh.t`` (affine elements).
        """
        ref = np.ascontiguousarray(bary[:, 1:].T)
        weights = np.full(len(bary), 0.5 / len(bary))  # not used: the caller integrates
        vb = Basis(self.mesh, self.pair.velocity_element, quadrature=(ref, weights))
        u = vb.interpolate(self.u)
        p = vb.with_element(self.pressure_basis.elem).interpolate(self.p)
        g = u.grad
        velocity = np.moveaxis(np.asarray(u), 0, -1)
        gradient = np.stack([g[0][0], g[0][1], g[1][0], g[1][1]], axis=-1)
        return velocity, gradient, np.asarray(p)


def pressure_nullity(B: sp.spmatrix, n_velocity_free: int) -> int:
    """Estimated dimension of ker Bᵀ (spurious pressure modes) of the constrained divergence.

    The count of pressures exceeding free velocities is a lower bound; the zero pivots of a
    symmetric-mode SuperLU factorisation of B Bᵀ give the rest (checked against a dense SVD on
    4×4 to 16×16 structured and criss-cross meshes: equal). A factorisation that SuperLU finds
    exactly singular leaves the lower bound (at least 1).

    Parameters
    ----------
    B : sparse matrix, shape (n_pressure, n_velocity_free)
        Divergence block restricted to the free velocity DOFs.
    n_velocity_free : int
        Number of free velocity DOFs.

    References
    ----------
    Chapelle D., Bathe K. J. (1993). The inf-sup test. Comput. Struct. 47, 537–545.
    https://doi.org/10.1016/0045-7949(93)90340-J
    """
    bound = max(B.shape[0] - n_velocity_free, 0)
    S = (B @ B.T).tocsc()
    try:
        lu = splu(S, permc_spec="COLAMD", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    except RuntimeError:  # exactly singular
        return max(bound, 1)
    d = np.abs(lu.U.diagonal())
    # Pivots below 1e-10 of the largest are zero up to round-off (S is scaled like h⁴ r²).
    return max(bound, int(np.sum(d < 1e-10 * d.max())))


def _dirichlet(
    vb: CellBasis, dirichlet: Mapping[str, VelocityBC], noslip_vertices: NDArray | None = None
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Constrained velocity DOFs and the prescribed values (Lagrange DOFs are point values)."""
    x = np.zeros(vb.N)
    fixed = [vb.get_dofs("axis").all("u^1")] if "axis" in vb.mesh.boundaries else []
    if noslip_vertices is not None and len(noslip_vertices):
        fixed.append(vb.nodal_dofs[:, noslip_vertices].ravel())
    for name, bc in dirichlet.items():
        if name not in vb.mesh.boundaries:
            raise ValueError(f"unknown boundary {name!r}; allowed: {', '.join(vb.mesh.boundaries)}")
        if not (bc == "noslip" or callable(bc)):
            raise ValueError(f"Dirichlet condition on {name!r} must be 'noslip' or a callable")
        dofs = vb.get_dofs(name)
        for comp in (0, 1):
            d = dofs.all(f"u^{comp + 1}")
            if callable(bc):
                x[d] = bc(*vb.doflocs[:, d])[comp]
            fixed.append(d)
    D = np.unique(np.concatenate(fixed)) if fixed else np.zeros(0, dtype=np.int64)
    return D, x


def oriented_facets(mesh: MeshTri, facets: NDArray) -> NDArray:
    """The boundary ``facets`` as vertex pairs (m, 2) with the mesh on their left: each is
    oriented by the third vertex of its triangle (``capillarity.orient_left``)."""
    cells = mesh.t[:, mesh.f2t[0, facets]].T  # (m, 3): one row per facet
    ends = mesh.facets[:, facets].T
    third = cells[(cells != ends[:, :1]) & (cells != ends[:, 1:])]  # row order: one per facet
    return capillarity.orient_left(mesh.p.T, ends, mesh.p[:, third].T)


def capillary_load(
    vb: CellBasis, name: str, gamma: float, form: str = capillarity.FORMS[0]
) -> NDArray:
    """The capillary load (vb.N,) of the boundary ``name``'s straight facets.

    A velocity linear along each facet (P1, and MINI whose bubble vanishes there) carries the
    nodal force of ``nem.physics.capillarity`` in the spatial form ``form`` divided by 2π on its
    vertex dofs (the facets oriented by their triangle's third vertex). A quadratic
    one (P2) takes the same surface-divergence form with its own test functions
    (``forms.surface_tension``; it equals the nodal force on linear traces): the midpoint dofs
    balance the P2 pressure load, which the vertex force alone does not (docs/capillarity.md).
    """
    mesh = vb.mesh
    facets = mesh.boundaries[name]
    if isinstance(vb.elem, ElementVector) and isinstance(vb.elem.elem, ElementTriP2):
        fb = FacetBasis(mesh, vb.elem, facets=facets, intorder=4)
        return asm(forms.surface_tension(gamma), fb)
    segments = oriented_facets(mesh, facets)
    force = capillarity.capillary_force(mesh.p.T, segments, gamma, form) / (2.0 * np.pi)
    load = np.zeros(vb.N)
    load[vb.nodal_dofs[0]] = force[:, 0]
    load[vb.nodal_dofs[1]] = force[:, 1]
    return load


def solve_stokes(
    mesh: MeshTri,
    pair: str | Pair,
    *,
    eta: float,
    Np: float = 0.0,
    a: NDArray[np.float64] | None = None,
    closure: str = "quadratic",
    body_force: Callable[[NDArray, NDArray], tuple[NDArray, NDArray]] | None = None,
    dirichlet: Mapping[str, VelocityBC] | None = None,
    traction: Mapping[str, TractionBC] | None = None,
    penalty: float = 0.1,
    inertia: Callable[[CellBasis], tuple[sp.spmatrix, NDArray]] | None = None,
    noslip_vertices: NDArray | None = None,
    linear: str | LinearSolver = "auto",
    surface_tension: tuple[str, float] | tuple[str, float, str] | None = None,
) -> StokesSolution:
    """Solve the axisymmetric Stokes problem of DESIGN §1 on ``mesh`` with the pair ``pair``.

    Parameters
    ----------
    mesh : skfem.MeshTri
        Mesh in (r, z) with r ≥ 0 and named boundaries (see ``fem_baseline.mesh``).
    pair : str or Pair
        ``"fem-p1p0"``, ``"fem-p1p0-stab"``, ``"fem-p2p1"`` or ``"fem-mini"``.
    eta : float
        Viscosity η [Pa s].
    Np : float
        Particle number N_p; 0 skips the orientation coupling (``a`` is not read).
    a : ndarray, shape (n_vertices, 3, 3), optional
        Orientation tensor at the mesh vertices (interpolated as P1); required if Np > 0.
    closure : str
        Closure of the 4th-order tensor (``nem.physics.closures``).
    body_force : callable, optional
        ``f(r, z) -> (f_r, f_z)`` [N/m³], e.g. the centrifugal load (ρω²r, 0).
    dirichlet : mapping, optional
        Boundary name → ``"noslip"`` or ``g(r, z) -> (v_r, v_z)``. Default ``{"plate": "noslip"}``.
        On a boundary called ``axis`` u_r = 0 is always imposed (and only u_r).
    traction : mapping, optional
        Boundary name → ``t(r, z, n) -> (t_r, t_z)``; all other boundaries are traction free.
    penalty : float
        δ of the pressure-jump term (``fem-p1p0-stab`` only).
    inertia : callable, optional
        ``inertia(velocity_basis) -> (matrix, load)`` added to the velocity block and its
        right-hand side (``fem_baseline.inertia.inertia_system``).
    noslip_vertices : array of int, optional
        Vertices where both velocity components are 0 (plate contact of vertices that landed
        on it), besides the named Dirichlet boundaries.
    linear : str or nem.linalg.LinearSolver
        ``nem.linalg.LINEAR_METHODS`` name, or a solver kept across time steps (warm start, AMG
        reuse). Plain P1–P0 always takes the direct path, which detects its singular systems.
    surface_tension : (boundary name, γ) or (boundary name, γ, form), optional
        The capillary load of the boundary's straight facets (``capillary_load``,
        ``nem.physics.capillarity``; form: ``nem.choices.CAPILLARY_FORMS``, the first by
        default); γ = 0 adds nothing.

    Returns
    -------
    StokesSolution

    References
    ----------
    Cueto et al. (2008), eq. 19, https://doi.org/10.1007/s12289-008-0377-5;
    Burman & Hansbo (2006), https://doi.org/10.1016/j.cma.2005.05.009
    """
    pair = get_pair(pair)
    dirichlet = {"plate": "noslip"} if dirichlet is None else dirichlet
    t0 = time.perf_counter()
    vb = Basis(mesh, pair.velocity_element, intorder=pair.intorder)
    pb = vb.with_element(pair.pressure)
    if Np:
        if a is None:
            raise ValueError("Np > 0 needs the orientation a at the vertices")
        p1 = vb.with_element(ElementTriP1())
        aq = np.stack([np.asarray(p1.interpolate(a[:, i, j])) for i in range(3) for j in range(3)])
        aq = np.moveaxis(aq, 0, -1).reshape(aq.shape[1:] + (3, 3))
        C = constitutive.viscosity_matrix(aq, eta=eta, Np=Np, closure=closure)
        C = np.moveaxis(C, (-2, -1), (0, 1))
    else:
        C = constitutive.viscosity_matrix(None, eta=eta, Np=0.0)[:, :, None, None]
    A = forms.viscous_matrix(vb, C)
    B = -forms.divergence_matrix(vb, pb)
    f = np.zeros(vb.N)
    if inertia is not None:
        matrix, load = inertia(vb)
        A, f = A + matrix, f + load
    if body_force is not None:
        f += asm(forms.body_force(body_force), vb)
    for name, t in (traction or {}).items():
        fb = FacetBasis(mesh, pair.velocity_element, facets=mesh.boundaries[name], intorder=6)
        f += asm(forms.traction(t), fb)
    if surface_tension is not None and surface_tension[1] > 0.0:
        f += capillary_load(vb, *surface_tension)
    C = sp.csr_matrix((pb.N, pb.N))
    if pair.stabilised:
        fbs = [InteriorFacetBasis(mesh, pair.pressure, side=i) for i in (0, 1)]
        C = asm(forms.pressure_jump(penalty, eta), fbs, fbs)
    D, x = _dirichlet(vb, dirichlet, noslip_vertices)
    free_u = np.setdiff1d(np.arange(vb.N), D)
    rhs = np.concatenate([f[free_u] - A[free_u][:, D] @ x[D], -(B[:, D] @ x[D])])
    component = np.zeros(vb.N, dtype=int)
    component[vb.split_indices()[1]] = 1
    system = SaddlePoint(
        A=A[free_u][:, free_u].tocsr(),
        B=B[:, free_u].tocsr(),
        C=C.tocsr() if pair.stabilised else None,
        schur_mass=asm(forms.pressure_mass, pb) / eta,
        component=component[free_u],
    )
    # plain P1–P0 is singular on most meshes (spurious pressure modes): only the direct path
    # detects that; every other pair may take the Krylov path (which falls back to direct)
    if not pair.stabilised and pair.discontinuous_pressure:
        linear = "direct"
    solver = linear if isinstance(linear, LinearSolver) else LinearSolver(linear)
    t1 = time.perf_counter()
    # velocity L² error of degree-k elements ~ (h / L)^(k+1), (h / L)² ~ 1 / n_elements
    rtol = krylov_tolerance(mesh.nelements ** (-(_VELOCITY_DEGREE[pair.name] + 1) / 2))
    status = "ok"
    try:
        solution, linear_info = solver.solve(system, rhs, rtol=rtol)
    except SingularSystem:
        solution = np.full(system.size, np.nan)
        linear_info = {
            "linear_method": "direct",
            "linear_iterations": 0,
            "linear_residual": np.nan,
            "linear_fallback": None,
        }
        status = "singular"
    t2 = time.perf_counter()
    nullity = 0
    if pair.discontinuous_pressure:
        nullity = pressure_nullity(system.B, free_u.size)
    u = x
    u[free_u] = solution[: free_u.size]
    p = solution[free_u.size :]
    residual = linear_info["linear_residual"]
    if status == "ok":
        if not np.all(np.isfinite(solution)):
            status = "nan"
        elif nullity and not pair.stabilised:
            status = "singular"
        elif residual > _RESIDUAL_TOL and linear_info["linear_method"] == "direct":
            status = "inaccurate"
    diagnostics = {
        "n_velocity_free": int(vb.N - D.size),
        "n_pressure": int(pb.N),
        "n_unknowns": int(system.size),
        "pressure_null_space": nullity,
        "residual": residual,
        "assembly_time": t1 - t0,
        "solve_time": t2 - t1,
        **linear_info,
    }
    return StokesSolution(pair, vb, pb, u, p, status, diagnostics)
