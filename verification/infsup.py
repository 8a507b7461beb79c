"""The numerical inf-sup test of Chapelle & Bathe (1993) for NEM pressure spaces and FEM pairs.

For a velocity space V_h (boundary conditions applied) with the H¹-type matrix K (here the viscous
matrix 2∫ D(v):D(w) r dΩ with η = 1, N_p = 0), a pressure space Q_h with mass matrix
M = ∫ p q r dΩ and the divergence matrix G (G v = ∫ q div v r dΩ), the discrete inf-sup constant is

    β_h² = smallest non-zero eigenvalue λ of   G K⁻¹ Gᵀ q = λ M q,

and every zero eigenvalue is a spurious pressure mode (a pressure the discrete divergence cannot
see). A pair is stable when β_h stays bounded away from zero as h → 0 and has no zero modes. For a
pressure-stabilised method the common variant (G K⁻¹ Gᵀ + C) q = λ M q is used, C the
stabilisation matrix; it tests the stabilised problem, not the bare pair.

The Schur complement is formed densely (one sparse LU of K, n_p right-hand sides) and solved with
``scipy.linalg.eigh``: fine up to a few thousand pressures.

References
----------
Chapelle D., Bathe K. J. (1993). The inf-sup test. Comput. Struct. 47, 537–545.
https://doi.org/10.1016/0045-7949(93)90340-J
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse.linalg import splu
from skfem import Basis, BilinearForm, InteriorFacetBasis, MeshTri, asm

from fem_baseline import forms, mesh_rectangle
from fem_baseline.pairs import get_pair
from nem.geometry.alpha_shape import alpha_shape
from nem.geometry.delaunay import triangle_volumes
from nem.solver.assembly import viscous_matrix
from nem.solver.pressure import divergence_matrix, node_pressure_basis
from nem.solver.problem import SHAPE_FUNCTIONS, NemMethod, integration_rule
from verification.methods import NEM_METHODS

# λ = β² is dimensionless (K, G and M all carry the same r-weighted measure) and lies in [0, 3/2]
# ((div v)² ≤ 3 |D(v)|² and K = 2 ∫ |D|²). Exact zero modes come out at round-off
# (``tests/test_infsup.py``, plain P1–P0's spurious modes); a mode below 1e-10 (β < 1e-5)
# amplifies pressure errors by > 1e5 and is spurious in practice, whatever its exact value.
ZERO_EIGENVALUE = 1e-10


@dataclass(frozen=True)
class InfSupSystem:
    """The three matrices of the test, restricted to the free velocities."""

    K: sp.csr_matrix  # (n_v, n_v) velocity H¹-type matrix, symmetric positive definite
    G: sp.csr_matrix  # (n_p, n_v) divergence
    M: NDArray | sp.spmatrix  # (n_p, n_p) pressure mass ∫ p q r dΩ
    C: sp.spmatrix | None = None  # (n_p, n_p) pressure stabilisation, or None


@dataclass(frozen=True)
class InfSupResult:
    """Outcome of one test: β_h, the count of zero modes and the spectrum (ascending)."""

    beta: float  # sqrt of the smallest eigenvalue above ZERO_EIGENVALUE
    n_spurious: int  # eigenvalues at or below ZERO_EIGENVALUE
    n_velocity: int
    n_pressure: int
    eigenvalues: NDArray


def infsup(
    system: InfSupSystem, *, zero: float = ZERO_EIGENVALUE, remove_constant: bool = False
) -> InfSupResult:
    """Solve (G K⁻¹ Gᵀ [+ C]) q = λ M q densely; β_h² = smallest λ above ``zero``.

    Parameters
    ----------
    system : InfSupSystem
        K (n_v, n_v), G (n_p, n_v), M (n_p, n_p), optional C (n_p, n_p).
    zero : float
        Eigenvalues at or below it count as spurious (zero) modes.
    remove_constant : bool
        Test on the pressures M-orthogonal to the constant (enclosed flow, where the constant
        pressure is a true, non-spurious zero mode).

    Returns
    -------
    InfSupResult
    """
    K, G = sp.csc_matrix(system.K), sp.csr_matrix(system.G)
    S = G @ _solve_many(K, G.T.toarray())  # G K⁻¹ Gᵀ, (n_p, n_p)
    S = 0.5 * (S + S.T)  # symmetric up to the solver's round-off
    if system.C is not None:
        S = S + sp.csr_matrix(system.C).toarray()
    M = system.M
    if sp.issparse(M) and (M - sp.diags(M.diagonal())).count_nonzero() == 0:
        M = M.diagonal()
    if np.ndim(M) == 1:  # lumped / cell masses: diagonal, positive
        massless = np.zeros(len(M), bool)
        T = np.diag(1.0 / np.sqrt(M))
    else:
        M = M.toarray() if sp.issparse(M) else np.asarray(M)
        mu, V = np.linalg.eigh(M)
        # A pressure of zero mass (M q = 0) is invisible to every integral the solver forms, G q
        # included: it is a spurious mode, counted as such, and the test runs on the range of M.
        # 1e-12 of the largest mass is round-off for these well-scaled M.
        massless = mu <= 1e-12 * mu.max()
        T = V[:, ~massless] / np.sqrt(mu[~massless])
    A = T.T @ S @ T  # the problem in M-orthonormal coordinates y, q = T y
    if remove_constant:
        # the constant q = 1 is y_c = T⁺ 1; keep the orthogonal complement of y_c
        y_c = np.linalg.lstsq(T, np.ones(T.shape[0]), rcond=None)[0]
        Q = sla.null_space(y_c[None, :])
        A = Q.T @ A @ Q
    lam = np.concatenate([np.zeros(int(massless.sum())), np.linalg.eigvalsh(A)])
    lam.sort()
    n_zero = int(np.sum(lam <= zero))
    beta = float(np.sqrt(lam[n_zero])) if n_zero < len(lam) else 0.0
    return InfSupResult(beta, n_zero, K.shape[0], G.shape[0], lam)


def _solve_many(K: sp.csc_matrix, B: NDArray) -> NDArray:
    """K⁻¹ B for many right-hand sides: dense Cholesky up to 6000 unknowns, else sparse LU.

    SuperLU's triangular solves go column by column and take seconds for ~10³ columns; a dense
    Cholesky of K (symmetric positive definite with the boundary conditions applied) does it in
    a fraction of that at these sizes.
    """
    if K.shape[0] <= 6000:
        return sla.cho_solve(sla.cho_factor(K.toarray()), B)
    return splu(K, permc_spec="COLAMD").solve(B)


# --- NEM -------------------------------------------------------------------------------------


def nem_system(
    nodes: NDArray, method: NemMethod, fixed: NDArray, *, h: float | None = None
) -> InfSupSystem:
    """K, G, M of a NEM discretisation on ``nodes`` (n, 2); ``fixed`` dofs of [v_r, v_z] removed.

    Pressures whose divergence row vanishes once the fixed velocities are removed are kept: they
    are zero modes of the test. See ``nem_matrices`` for the pressure masses.
    """
    return restrict(nem_matrices(nodes, method, h=h), fixed)


def restrict(system: InfSupSystem, fixed: NDArray) -> InfSupSystem:
    """The system with the velocity dofs ``fixed`` removed (homogeneous Dirichlet conditions)."""
    free = np.setdiff1d(np.arange(system.K.shape[0]), fixed)
    K = system.K[free][:, free].tocsr()
    return InfSupSystem(K, system.G[:, free].tocsr(), system.M, system.C)


def nem_matrices(nodes: NDArray, method: NemMethod, *, h: float | None = None) -> InfSupSystem:
    """K (2n × 2n), G (n_p × 2n), M of a NEM discretisation on ``nodes``, no boundary conditions.

    Pressure masses: node pressure with nodal integration (SCNI) is constant on each node's cell,
    so M = diag(W_I) (``rule.weights``) exactly; otherwise M = Ψᵀ diag(w) Ψ with Ψ the node
    pressures at the rule's points (constant on sub-cells, or the seed's eq. 23 at Gauss points);
    triangle pressure has M = diag(∫_T r dA).
    """
    domain = alpha_shape(nodes, method.alpha, h=h)
    shape = SHAPE_FUNCTIONS[method.interpolant]
    rule = integration_rule(domain, method)
    K = viscous_matrix(rule, eta=1.0)
    G, _ = divergence_matrix(method.pressure, rule, domain, shape)
    if method.pressure == "triangle":
        M = triangle_volumes(domain.nodes, domain.triangles)
    elif rule.nodal:
        M = np.asarray(rule.weights)
    else:
        psi = node_pressure_basis(rule)
        M = (psi.T @ sp.diags(rule.weights) @ psi).tocsr()
    C = None
    if method.stabilisation > 0.0 and method.pressure == "node":
        from nem.solver.stokes import pressure_jump_matrix

        C = pressure_jump_matrix(domain, method.stabilisation)
    return InfSupSystem(K.tocsr(), G.tocsr(), M, C)


def fixed_dofs(nodes: NDArray, tol: float, *, enclosed: bool = False) -> NDArray:
    """Fixed dofs of [v_r, v_z] on the rectangle spanned by ``nodes`` (n, 2).

    No slip on the plate (z ≤ tol) and v_r = 0 on the axis (r ≤ tol); ``enclosed`` adds no slip
    on the top and lateral sides (else they are traction free).
    """
    n = len(nodes)
    walls = nodes[:, 1] <= tol
    if enclosed:
        r_max, z_max = nodes.max(axis=0)
        walls |= (nodes[:, 1] >= z_max - tol) | (nodes[:, 0] >= r_max - tol)
    wall = np.flatnonzero(walls)
    axis = np.flatnonzero(nodes[:, 0] <= tol)
    return np.unique(np.concatenate([wall, n + wall, axis]))


# --- FEM -------------------------------------------------------------------------------------


@BilinearForm
def pressure_mass(p, q, w):
    """∫ p q r dΩ: the L²(Ω; r dr dz) Gram matrix of the pressure space."""
    return p * q * w.x[0]


def fem_system(
    mesh: MeshTri, pair: str, *, penalty: float = 0.1, walls: tuple[str, ...] = ("plate",)
) -> InfSupSystem:
    """K, G, M (and C for ``fem-p1p0-stab``) of a scikit-fem pair on a tagged mesh.

    Boundary conditions: no slip on ``walls``, u_r = 0 on ``axis``, traction free elsewhere. K is
    ``fem_baseline.forms.viscous(1, 0)``, G = ``forms.divergence``, C = ``forms.pressure_jump``
    with the baseline's default δ = ``penalty`` (as ``solve_stokes``), η = 1.
    """
    pr = get_pair(pair)
    vb = Basis(mesh, pr.velocity_element, intorder=pr.intorder)
    pb = vb.with_element(pr.pressure)
    fixed = [vb.get_dofs(name).all() for name in walls]
    if "axis" in mesh.boundaries:
        fixed.append(vb.get_dofs("axis").all("u^1"))
    free = np.setdiff1d(np.arange(vb.N), np.concatenate(fixed))
    K = asm(forms.viscous(1.0, 0.0), vb)[free][:, free]
    G = asm(forms.divergence, vb, pb)[:, free]
    M = asm(pressure_mass, pb)
    C = None
    if pr.stabilised:
        fbs = [InteriorFacetBasis(mesh, pr.pressure, side=i) for i in (0, 1)]
        C = asm(forms.pressure_jump(penalty, 1.0), fbs, fbs)
    return InfSupSystem(K.tocsr(), G.tocsr(), M, C)


def mesh_from_domain(domain) -> MeshTri:
    """A tagged skfem mesh of an α-shape's kept triangles (orphan nodes dropped).

    Boundary tags come from the α-shape's own edge classification: ``plate``, ``axis`` and
    ``free`` (every other boundary edge, including the lateral edge of a film).
    """
    from nem.geometry.alpha_shape import AXIS, PLATE

    used = np.unique(domain.triangles)
    renum = np.full(len(domain.nodes), -1)
    renum[used] = np.arange(len(used))
    p = domain.nodes[used].T
    t = renum[domain.triangles].T
    mesh = MeshTri(p, t, sort_t=False)
    facet_of = {tuple(f): i for i, f in enumerate(np.sort(mesh.facets.T, axis=1))}
    edges = np.sort(renum[domain.boundary_edges], axis=1)
    idx = np.array([facet_of[tuple(e)] for e in edges], dtype=np.int64)
    kind = np.asarray(domain.edge_kind)
    tags = {"plate": idx[kind == PLATE], "axis": idx[kind == AXIS]}
    tags["free"] = idx[(kind != PLATE) & (kind != AXIS)]
    return MeshTri(p, t, sort_t=False, _boundaries={k: v for k, v in tags.items() if v.size})


# --- the unit-square cases of the study -------------------------------------------------------

#: NEM variants of the test: name -> NemMethod (the ``verification.methods`` names, plus the
#: triangle pressure).
NEM_CASES: dict[str, NemMethod] = {
    **NEM_METHODS,
    "nem_triangle": NemMethod("sibson", "scni", "triangle", stabilisation=0.0),
}
#: FEM variants: name -> (pair, mesh kind); ``fem_p1p0`` is criss-cross as in
#: ``verification.methods``.
FEM_CASES: dict[str, tuple[str, str]] = {
    "fem_p1p0": ("fem-p1p0", "criss-cross"),
    "fem_p1p0_structured": ("fem-p1p0", "structured"),
    "fem_p1p0_stab": ("fem-p1p0-stab", "structured"),
    "fem_p2p1": ("fem-p2p1", "structured"),
}
CASES = tuple(NEM_CASES) + tuple(FEM_CASES)


def unit_square(
    case: str, n: int, *, enclosed: bool = False, jitter: float = 0.0, seed: int = 0
) -> InfSupResult:
    """The inf-sup test of ``case`` on [0, 1]² with n × n quads (NEM: the structured vertices).

    Spin-coating boundary conditions (no slip on the plate z = 0, v_r = 0 on the axis r = 0,
    traction-free top and lateral side), or ``enclosed`` (no slip on plate, top and lateral side;
    the constant pressure removed). ``jitter`` moves every interior vertex by a uniform random
    offset in [−jitter h, jitter h]² (h = 1/n, fixed ``seed``): the regular grid is a degenerate
    (co-circular) node set for natural-neighbour interpolants.
    """
    if case in NEM_CASES:
        nodes, full = _nem_unit_square(case, n, jitter, seed)
        system = restrict(full, fixed_dofs(nodes, 1e-9, enclosed=enclosed))
    elif case in FEM_CASES:
        pair, kind = FEM_CASES[case]
        walls = ("plate", "free", "lateral") if enclosed else ("plate",)
        mesh = _jittered(mesh_rectangle(1.0, 1.0, n, n, kind), n, jitter, seed)
        system = fem_system(mesh, pair, walls=walls)
    else:
        raise ValueError(f"case {case!r} is not known: choose one of {CASES}")
    return infsup(system, remove_constant=enclosed)


@lru_cache(maxsize=8)
def _nem_unit_square(case: str, n: int, jitter: float, seed: int):
    """Nodes and unconstrained NEM matrices, cached: both sets of boundary conditions reuse them."""
    mesh = _jittered(mesh_rectangle(1.0, 1.0, n, n, "structured"), n, jitter, seed)
    nodes = mesh.p.T
    return nodes, nem_matrices(nodes, NEM_CASES[case])


def _jittered(mesh: MeshTri, n: int, jitter: float, seed: int) -> MeshTri:
    """Interior vertices of the unit-square mesh moved by U[−jitter/n, jitter/n]² (fixed seed)."""
    if jitter == 0.0:
        return mesh
    rng = np.random.default_rng(seed)
    p = mesh.p.copy()
    inner = np.all((p > 1e-9) & (p < 1.0 - 1e-9), axis=0)
    p[:, inner] += rng.uniform(-jitter / n, jitter / n, (2, int(inner.sum())))
    return replace(mesh, doflocs=p)
