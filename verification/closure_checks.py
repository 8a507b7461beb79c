"""The closures study's two checks: rk4 with each closure under stress, and each closure's cost.

The rk4 stress case integrates every non-quadratic closure with plain rk4 and with the
sub-stepped rk4 the solvers use (Δt‖L‖_F <= ``RK4_SUBSTEP_STRAIN`` per sub-step) at the paper
drop's D_r and k, in shear and uni-, bi- and planar elongation from isotropic, planar and aligned
starts, at Δt‖L‖_2 far beyond the paper drop's. The cost: ``contract`` and
``constitutive.viscosity_matrix`` per 10⁵ random tensors.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from nem.physics.closures import CLOSURES, contract
from nem.physics.constitutive import viscosity_matrix
from nem.physics.orientation import RK4_SUBSTEP_STRAIN, step

EIG_TOL = 1e-12  # round-off margin on "eigenvalues of a in [0, 1]"

# rk4 stress case (tests/test_closures.py uses the same flows and starts)
FLOWS = {
    "shear": np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]),
    "uniaxial": np.diag([1.0, -0.5, -0.5]),
    "planar": np.diag([1.0, -1.0, 0.0]),
    "biaxial": np.diag([-1.0, 0.5, 0.5]),
    "shear+stretch": np.array([[0.1, 1.0, 0.0], [0.0, -0.1, 0.0], [0.0, 0.0, 0.0]]),
}
STARTS = {
    "isotropic": np.eye(3) / 3,
    "aligned x": np.diag([1.0, 0.0, 0.0]),
    "aligned y": np.diag([0.0, 1.0, 0.0]),
    "planar": np.diag([0.5, 0.5, 0.0]),
    "near aligned": np.diag([0.98, 0.01, 0.01]),
}
STRESS_K, STRESS_DR = 0.9998, 0.005  # the paper drop's k and D_r
BLOWN_UP = 10.0  # |a_ij| beyond this is far outside the physical set (|a_ij| <= 1 there)


def rk4_eigenvalue_range(
    closure: str, dt_strain: float, strains: float, *, substep_strain: float = RK4_SUBSTEP_STRAIN
) -> tuple[float, float]:
    """Smallest and largest eigenvalue of a over rk4 runs of every ``FLOWS`` from every ``STARTS``.

    Each flow is scaled to ‖L‖_2 = 1, so ``dt_strain`` is Δt‖L‖_2 and ``strains`` the run
    length in strain units. A run that blows up returns (−inf, inf).
    """
    L = np.array([f / np.linalg.norm(f, 2) for f in FLOWS.values() for _ in STARTS])
    a = np.array([s for _ in FLOWS for s in STARTS.values()])
    lo, hi = np.inf, -np.inf
    with np.errstate(all="ignore"):  # a blown-up run overflows before it is caught
        for _ in range(int(round(strains / dt_strain))):
            a = step(
                a,
                L,
                dt_strain,
                k=STRESS_K,
                Dr=STRESS_DR,
                method="rk4",
                closure=closure,
                substep_strain=substep_strain,
            )
            if not np.all(np.abs(a) < BLOWN_UP):
                return -np.inf, np.inf
            eig = np.linalg.eigvalsh(a)
            lo, hi = min(lo, float(eig.min())), max(hi, float(eig.max()))
    return lo, hi


def is_physical(lo: float, hi: float) -> bool:
    """Eigenvalue range inside [0, 1] up to round-off."""
    return lo >= -EIG_TOL and hi <= 1.0 + EIG_TOL


def closure_costs(n: int, repeats: int) -> dict[str, tuple[float, float]]:
    """Best-of-``repeats`` seconds per 10⁵ tensors of ``contract`` and ``viscosity_matrix``."""
    rng = np.random.default_rng(105)
    X = rng.normal(size=(n, 3, 3))
    a = X @ np.swapaxes(X, -1, -2)
    a /= np.trace(a, axis1=-2, axis2=-1)[:, None, None]
    X = rng.normal(size=(n, 3, 3))
    D = 0.5 * (X + np.swapaxes(X, -1, -2))
    costs = {}
    for closure in CLOSURES:
        best = [np.inf, np.inf]
        for _ in range(repeats):
            for i, call in enumerate(
                (
                    lambda: contract(a, D, closure),  # noqa: B023
                    lambda: viscosity_matrix(a, eta=1.0, Np=7.0, closure=closure),  # noqa: B023
                )
            ):
                tic = time.perf_counter()
                call()
                best[i] = min(best[i], time.perf_counter() - tic)
        costs[closure] = (best[0] * 1e5 / n, best[1] * 1e5 / n)
    return costs


def stress_case(report, quick: bool) -> dict:
    strains = 5.0 if quick else 30.0
    steps = (0.3, 1.0)
    rows, out = [], {}
    for closure in CLOSURES[1:]:
        for dt_strain in steps:
            plain = rk4_eigenvalue_range(closure, dt_strain, strains, substep_strain=np.inf)
            sub = rk4_eigenvalue_range(closure, dt_strain, strains)
            out[(closure, dt_strain)] = (plain, sub)
            for name, (lo, hi) in (("plain", plain), ("substepped", sub)):
                key = f"closures.stress.{closure}.dt_strain_{dt_strain:g}.{name}"
                report.figure(f"{key}.min_eig", lo)
                report.figure(f"{key}.max_eig", hi)
            rows.append(
                [
                    closure,
                    dt_strain,
                    eigenvalue_range_text(*plain),
                    eigenvalue_range_text(*sub),
                ]
            )
    print("  closures stress case done", file=sys.stderr, flush=True)
    report.text(
        f"rk4 stress case: eigenvalue range of a over {strains:g} strain units, "
        f"{len(FLOWS)} flows × {len(STARTS)} starts, D_r = {STRESS_DR:g} s⁻¹, k = {STRESS_K:g}; "
        f"sub-steps of Δt‖L‖_F <= {RK4_SUBSTEP_STRAIN:g}:"
    )
    report.table(["closure", "Δt‖L‖₂", "plain rk4", "sub-stepped rk4 (the solvers')"], rows)
    return out


def eigenvalue_range_text(lo: float, hi: float) -> str:
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "**blew up**"
    text = f"[{lo:.3g}, {hi:.6g}]"
    return text if is_physical(lo, hi) else f"**{text}**"
