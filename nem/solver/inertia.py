"""Inertia of the updated-Lagrangian NEM: ρ Dv/Dt at material nodes, implicit in time (DESIGN §6).

The nodes are material points, so the acceleration Dv/Dt of the fluid at a node is the time
derivative of that node's own velocity: there is no convective term. The velocities of the last
steps are carried by the nodes, and a step of size Δt solves, on the current cloud,

    (ρ c₀/Δt) M v^{n+1} + K v^{n+1} − Gᵀ p = f + (ρ/Δt) M (c₁ v^n − c₂ v^{n−1}),

with the backward-differentiation coefficients of :func:`bdf_coefficients` (backward Euler, or
BDF2 with a variable step ratio). M is the mass matrix of the rule's source sub-rule
(:func:`mass_matrix`): the rule that already integrates the body forces, so M·1 is exactly the
load of a uniform body force divided by it, and a uniform acceleration (free fall) is reproduced
to round-off with either kind of M.

References
----------
Idelsohn S. R., Oñate E., Del Pin F. (2004). The particle finite element method: a powerful tool
to solve incompressible flows with free-surfaces and breaking waves. Int. J. Numer. Meth. Engng
61, 964–989. https://doi.org/10.1002/nme.1096 (the Lagrangian momentum equation without
convection). Hairer E., Wanner G. (1996), Solving Ordinary Differential Equations II, §III.5
(variable-step BDF2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from nem.choices import INERTIA_SCHEMES as SCHEMES
from nem.choices import MASSES
from nem.solver.integration import IntegrationRule

# SCHEMES (``[inertia] scheme``): BDF2 (second order), backward Euler. MASSES (``[inertia]
# mass``): consistent on the source sub-rule, or its row sums.


@dataclass(frozen=True)
class VelocityHistory:
    """Values carried by the nodes through the last two solves: the velocities v^n (n, 2) and
    v^{n−1} (or None), and the last step Δt_{n−1}; or the velocity gradients L (n, 9).

    Inertia's ρ Dv/Dt reads the velocities, and so do the Adams–Bashforth node update and, with
    the gradients, its orientation step (``time.position_update = "ab2"``, :meth:`extrapolated`)."""

    current: NDArray
    previous: NDArray | None = None
    dt_previous: float | None = None

    def advanced(self, velocity: NDArray, dt: float) -> VelocityHistory:
        """The history after a step of ``dt`` that ended with ``velocity`` (n, 2) (or L (n, 9))."""
        return VelocityHistory(np.array(velocity, dtype=float), self.current, float(dt))

    def extrapolated(self, dt: float) -> NDArray:
        """v at t_n + Δt/2, linear in t through v^{n−1} and v^n: (1 + ω/2) v^n − (ω/2) v^{n−1},
        ω = Δt / Δt_{n−1}; x^{n+1} = x^n + Δt times it is the variable-step second-order
        Adams–Bashforth update (Hairer, Nørsett & Wanner, Solving ODEs I, §III.5), exact when
        v is linear in t. Needs a previous step."""
        if self.previous is None or self.dt_previous is None:
            raise ValueError("the Adams–Bashforth velocity needs the velocity of a previous step")
        half = 0.5 * dt / self.dt_previous
        return (1.0 + half) * self.current - half * self.previous

    def appended(self, weights: sp.spmatrix) -> VelocityHistory:
        """New nodes appended with the velocities ``weights @ v`` (rows: interpolation weights
        of the new nodes on the old ones, e.g. Sibson at their material points)."""

        def extend(v: NDArray | None) -> NDArray | None:
            return None if v is None else np.concatenate([v, weights @ v])

        return VelocityHistory(extend(self.current), extend(self.previous), self.dt_previous)

    def kept(self, keep: NDArray) -> VelocityHistory:
        """The history of the nodes selected by ``keep`` (a mask or indices), e.g. after removal."""
        previous = None if self.previous is None else self.previous[keep]
        return VelocityHistory(self.current[keep], previous, self.dt_previous)


def bdf_coefficients(
    scheme: str, dt: float, dt_previous: float | None
) -> tuple[float, float, float]:
    """(c₀, c₁, c₂) with Dv/Dt(t_{n+1}) ≈ (c₀ v^{n+1} − c₁ v^n + c₂ v^{n−1}) / Δt.

    Backward Euler: (1, 1, 0). BDF2 with ω = Δt / Δt_{n−1}: ((1 + 2ω)/(1 + ω), 1 + ω,
    ω²/(1 + ω)), which is (3/2, 2, 1/2) for a constant step; exact on quadratics in t. BDF2 with
    no previous step (the first one) is backward Euler.
    """
    if scheme not in SCHEMES:
        raise ValueError(f"inertia scheme {scheme!r} is not known: choose one of {SCHEMES}")
    if scheme == "euler" or dt_previous is None:
        return 1.0, 1.0, 0.0
    w = dt / dt_previous
    return (1.0 + 2.0 * w) / (1.0 + w), 1.0 + w, w * w / (1.0 + w)


def mass_matrix(rule: IntegrationRule, kind: str = "consistent") -> sp.csr_matrix:
    """Scalar mass matrix (n × n) of ∫ u w r dΩ on the rule's source sub-rule.

    ``"consistent"``: M_IJ = Σ_p w_p φ_I(x_p) φ_J(x_p), the points that integrate the body force
    (for ``sscni`` and Gauss rules the rule's own points; for ``scni`` one point per median-dual
    piece). ``"lumped"``: its row sums M_II = Σ_p w_p φ_I(x_p) = ∫ φ_I r dΩ on the same points
    (partition of unity keeps the total mass and M·1). Both are symmetric positive
    (semi-)definite.
    """
    if kind not in MASSES:
        raise ValueError(f"mass matrix {kind!r} is not known: choose one of {MASSES}")
    phi, w = rule.source_values, rule.source_weights
    if kind == "lumped":
        return sp.diags(phi.T @ w).tocsr()
    return (phi.T @ sp.diags(w) @ phi).tocsr()


def inertia_terms(
    rule: IntegrationRule,
    history: VelocityHistory,
    dt: float,
    *,
    density: float,
    scheme: str = "bdf2",
    mass: str = "consistent",
) -> tuple[sp.csr_matrix, NDArray]:
    """The velocity-block matrix (ρ c₀/Δt) M (2n × 2n) and the load (ρ/Δt) M (c₁vⁿ − c₂vⁿ⁻¹).

    Unknowns ordered [v_r (n), v_z (n)] as in ``nem.solver.assembly``; the load is (2n,).
    """
    c0, c1, c2 = bdf_coefficients(scheme, dt, history.dt_previous)
    m = mass_matrix(rule, mass)
    past = c1 * history.current
    if c2:
        past = past - c2 * history.previous
    scale = density / dt
    block = sp.block_diag([m, m], format="csr")
    load = scale * np.concatenate([m @ past[:, 0], m @ past[:, 1]])
    return (scale * c0) * block, load


def kinetic_energy(
    rule: IntegrationRule, velocity: NDArray, *, density: float, mass: str = "consistent"
) -> float:
    """E = ½ ρ ∫ |v|² dV = π ρ Σ_c v_cᵀ M v_c [J] of nodal ``velocity`` (n, 2) (2π r dΩ)."""
    m = mass_matrix(rule, mass)
    return float(np.pi * density * sum(v @ (m @ v) for v in velocity.T))
