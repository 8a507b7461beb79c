"""One axisymmetric mixed Stokes solve on a node cloud: assemble, impose, factorise, solve.

    [ K   −Gᵀ ] [v]   [f]
    [ −G  −C  ] [p] = [0]

K from ``assembly.viscous_matrix``, G from ``pressure.divergence_matrix``, C the optional
pressure-jump term. Dirichlet values are eliminated; the remaining symmetric indefinite system
is solved by ``nem.linalg`` (SuperLU, or GMRES with a block preconditioner) and checked.
Pressure cells whose divergence row vanishes after elimination (every velocity around them is
prescribed) carry no information: they are dropped, set to zero and counted in ``info``.
``info["status"]`` says how the solve went (``_status``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from nem.errors import BlowUp
from nem.geometry.delaunay import triangle_volumes, unique_edges
from nem.linalg import (
    DIRECT_RESIDUAL_TOL,
    LinearSolver,
    SaddlePoint,
    SingularSystem,
    krylov_tolerance,
)
from nem.solver.assembly import body_force_vector, viscous_matrix
from nem.solver.integration import IntegrationRule, ShapeFunction
from nem.solver.pressure import divergence_matrix, node_pressure_basis
from nem.solver.quadrature import segment_rule


@dataclass(frozen=True)
class StokesSolution:
    velocity: NDArray  # (n, 2) nodal (v_r, v_z)
    pressure: NDArray  # (n_p,) in the pressure space
    pressure_nodes: NDArray  # (n,) averaged to the nodes
    info: dict = field(default_factory=dict)


def traction_vector(nodes: NDArray, edges: NDArray, traction) -> NDArray:
    """Load ∮ t·w r dΓ (2n,) on boundary ``edges`` (b, 2), domain on the left of each edge.

    ``traction(r, z, normal) -> (t_r, t_z)``, ``normal`` of shape (2, ...) = (n_r, n_z). The
    α-NEM shape functions are linear along boundary edges (they depend only on the edge's two
    nodes), so the edge hat functions are exact here.
    """
    n = len(nodes)
    out = np.zeros(2 * n)
    if len(edges) == 0:
        return out
    xi, wxi = segment_rule(3)
    p0, p1 = nodes[edges[:, 0]], nodes[edges[:, 1]]
    d = p1 - p0
    length = np.linalg.norm(d, axis=1)
    normal = np.stack([d[:, 1], -d[:, 0]], axis=1) / length[:, None]
    pts = p0[:, None] + xi[None, :, None] * d[:, None]  # (b, g, 2)
    tr, tz = traction(pts[..., 0], pts[..., 1], normal.T[:, :, None])
    w = wxi[None, :] * length[:, None] * pts[..., 0]
    for comp, t in ((0, tr), (1, tz)):
        np.add.at(out, comp * n + edges[:, 0], np.sum(w * t * (1 - xi), axis=1))
        np.add.at(out, comp * n + edges[:, 1], np.sum(w * t * xi, axis=1))
    return out


def solve_stokes(
    domain,
    rule: IntegrationRule,
    shape: ShapeFunction,
    *,
    eta: float,
    body_force: tuple[NDArray, NDArray],
    fixed: tuple[NDArray, NDArray],
    pressure: str = "node",
    Np: float = 0.0,
    a_points: NDArray | None = None,
    closure: str = "quadratic",
    load: NDArray | None = None,
    stabilisation: float = 0.0,
    jump_inertia: float = 0.0,
    mass: sp.spmatrix | None = None,
    linear: str | LinearSolver = "auto",
) -> StokesSolution:
    """Solve for nodal velocity and pressure.

    Parameters
    ----------
    body_force : (f_r, f_z) sampled at ``rule.source_points``.
    fixed : (dofs, values), prescribed entries of [v_r (n), v_z (n)].
    load : extra right-hand side (2n,), e.g. from ``traction_vector``.
    stabilisation : δ of the pressure-jump term −(δ/η) Σ_e |e|² r_e [p]_e [q]_e over the
        Delaunay edges joining two node pressures (node pressure only, ignored for triangle
        pressure; 0 = none).
    jump_inertia : ρ c₀/Δt of an inertial step (0 = Stokes): the jump weight becomes
        δ|e|²/(η + ρ c₀|e|²/Δt), the transient scaling of PSPG, so the term fades with Δt.
    mass : extra velocity-block matrix (2n × 2n) added to K before the Dirichlet values are
        eliminated: the inertia term (ρ c₀/Δt) M of ``nem.solver.inertia`` (its right-hand
        side comes in ``load``).
    linear : ``nem.linalg.LINEAR_METHODS`` name, or a ``LinearSolver`` kept across time steps
        (warm start, AMG reuse).
    """
    n = len(domain.nodes)
    tic = time.perf_counter()
    k = viscous_matrix(rule, eta=eta, Np=Np, a=a_points, closure=closure)
    if mass is not None:
        k = (k + mass).tocsr()
    f = body_force_vector(rule, *body_force)
    if load is not None:
        f = f + load
    g, to_nodes = divergence_matrix(pressure, rule, domain, shape)
    t_assemble = time.perf_counter() - tic

    dofs, values = fixed
    is_free = np.ones(2 * n, dtype=bool)
    is_free[dofs] = False
    prescribed = np.zeros(2 * n)
    prescribed[dofs] = values
    free = np.flatnonzero(is_free)
    k_ff = k[free][:, free]
    g_f = g[:, free]
    rhs_v = f[free] - k[free] @ prescribed
    rhs_p = g @ prescribed
    keep = np.flatnonzero(np.asarray(abs(g_f).sum(axis=1)).ravel() > 0.0)
    # unknown p̃ = p / s with s = η / ℓ (ℓ the mean spacing): both blocks then scale alike, which
    # keeps the LU accurate (G ~ r ℓ against K ~ η r)
    s = eta / np.sqrt(domain.area / n)
    g_f, rhs_p = s * g_f[keep], s * rhs_p[keep]
    c = None
    if stabilisation > 0.0 and pressure == "node":  # jumps between node pressures
        jumps = pressure_jump_matrix(domain, stabilisation, eta=eta, inertia=jump_inertia)
        c = s**2 * jumps[keep][:, keep]
    mass = _lumped_pressure_mass(pressure, rule, domain)[keep]
    system = SaddlePoint(
        A=k_ff.tocsr(),
        B=-g_f.tocsr(),
        C=c,
        schur_mass=s**2 * mass / eta,
        component=(free >= n).astype(int),  # [v_r (n), v_z (n)]
    )
    solver = linear if isinstance(linear, LinearSolver) else LinearSolver(linear)
    try:
        # velocity L² error of a linearly complete interpolant ~ (h / L)², h / L = n^(-1/2)
        x, linear_info = solver.solve(
            system, np.concatenate([rhs_v, rhs_p]), rtol=krylov_tolerance(1.0 / n)
        )
    except SingularSystem as exc:
        raise BlowUp(f"Stokes system is singular ({exc})") from exc
    if linear_info["linear_residual"] > DIRECT_RESIDUAL_TOL and linear_info["ordering"]:
        raise BlowUp(
            "Stokes system is ill-conditioned: relative residual "
            f"{linear_info['linear_residual']:.2g} with every SuperLU ordering"
        )
    v = prescribed.copy()
    v[free] = x[: len(free)]
    p = np.zeros(g.shape[0])
    p[keep] = s * x[len(free) : len(free) + len(keep)]
    info = {
        "status": _status(
            linear_info["ordering"], pivot_free=system.pivot_free, dropped=g.shape[0] - len(keep)
        ),
        "n_velocity_dofs": int(len(free)),
        "n_pressure_dofs": int(len(keep)),
        "dropped_pressures": int(g.shape[0] - len(keep)),
        "assembly_s": t_assemble,
        **linear_info,
    }
    return StokesSolution(np.stack([v[:n], v[n:]], axis=1), p, to_nodes @ p, info)


STATUSES = ("ok", "fallback", "singular")


def _status(ordering: str | None, *, pivot_free: bool, dropped: int) -> str:
    """What the solve knows of itself (``info["status"]``, one of ``STATUSES``).

    ``"singular"``: pressures were dropped (their cells touch no free velocity: the pressure
    there is not determined and is set to 0); ``"fallback"``: the symmetric ordering without
    pivoting failed (zero pivot or residual above ``nem.linalg.DIRECT_RESIDUAL_TOL``), a sign of
    a nearly singular system, and COLAMD with partial pivoting met the residual check; ``"ok"``:
    the first ordering, or the Krylov path, met its check. A solve that meets no check raises
    ``BlowUp`` instead.
    """
    if dropped:
        return "singular"
    return "fallback" if pivot_free and ordering == "COLAMD" else "ok"


def _lumped_pressure_mass(kind: str, rule: IntegrationRule, domain) -> NDArray:
    """Row sums of the r-weighted pressure mass ∫ ψ_I ψ_J r dΩ of the pressure space (n_p,).

    Node pressure: the pressure basis is a partition of unity, so the row sums are Ψᵀ w — the
    SCNI cell volumes W_I, or the lumped eq. 23 mass under Gauss integration. Triangle
    pressure: ∫_T r dA (the mass is diagonal).
    """
    if kind == "node":
        return node_pressure_basis(rule).T @ rule.weights
    return triangle_volumes(domain.nodes, domain.triangles)


def pressure_jump_matrix(
    domain, delta: float, *, eta: float = 1.0, inertia: float = 0.0
) -> sp.csr_matrix:
    """Σ_e δ|e|² r_e/(η + inertia |e|²) (e_I − e_J)(e_I − e_J)ᵀ over the kept triangles' edges.

    The interior-penalty pressure stabilisation of Burman & Hansbo (CMAME 195 (2006) 2393-2410,
    https://doi.org/10.1016/j.cma.2005.05.009) for pressures carried by the nodes: it damps the
    node-to-node pressure (and velocity) oscillations that one pressure per node allows, and
    vanishes on a constant pressure, so the patch test still passes exactly. ``inertia`` = ρ c₀/Δt
    gives the transient weight of PSPG (Tezduyar 1992's τ with the 1/Δt term): the edge's
    viscous time |e|²ρ/η against Δt decides how much of the Stokes weight δ|e|²/η is kept.
    On a domain triangulated in a metric, |e| is the edge's length measured in its ends' local
    spacing s = (s_r, s_z) (``AlphaShape.spacing``; the metric itself without one) times
    min(s_r, s_z): the element size across a stretched cell, as anisotropic stabilisations take
    it, and |e| itself wherever the cloud is isotropic.
    """
    tri, x = domain.triangles, domain.nodes
    i, j = unique_edges(tri)[0].T
    s = np.asarray(domain.metric) if domain.spacing is None else domain.spacing
    s = np.broadcast_to(s, x.shape)  # Euclidean: s = (1, 1), and the length is |e| exactly
    local = 0.5 * (s[i] + s[j])
    length2 = np.sum(((x[i] - x[j]) / local * local.min(axis=1)[:, None]) ** 2, axis=1)
    w = delta * length2 / (eta + inertia * length2) * 0.5 * (x[i, 0] + x[j, 0])
    n = len(x)
    lap = sp.csr_matrix(
        (np.concatenate([w, w, -w, -w]), (np.r_[i, j, i, j], np.r_[i, j, j, i])), shape=(n, n)
    )
    return lap
