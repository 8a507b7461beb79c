"""Study 9, rheology: steady-shear apparent viscosity of the suspension model, closure by closure.

Simple shear u_1 = γ̇ x_2 at N_p = 7, D_r = 0.005 s⁻¹ (the seed's fit for the 0.3 wt % treated
CNT suspension): the steady orientation solves the seed's eq. 6, the apparent viscosity is
η_a = σ_12 / γ̇ from its eq. 3 (``nem.physics.rheology``). The seed quotes, at γ̇ = 60 s⁻¹,
10.5 Pa·s measured and 11.3 Pa·s from its model ("an error of about 8 %"). The seed never states
its solvent viscosity η, so each closure's enhancement η_a/η at 60 s⁻¹ *implies* one:
η = 11.3 Pa·s / (η_a/η) reproduces the seed's model value, η = 10.5 Pa·s / (η_a/η) the
measurement. The scenes use η = 10 Pa·s (epoxy); what that gives at 60 s⁻¹ is shown too.
Closures: the seed's quadratic one, linear, hybrid, and the two fitted closures of injection-
moulding practice, IBOF (Chung & Kwon 2002) and ORW3 (Wetzel 1999; Chung & Kwon 2001); the
steady state of the non-quadratic ones is found by Newton from the quadratic one.

Cross-checks: for k = 1 and the quadratic closure the steady a_12 is the root of the cubic
2 Pe x³ + 12 x² + (18/Pe) x − 1 = 0 and η_a = η (1 + 2 N_p x²) (DESIGN §1), evaluated
independently of the eigenvector solver; and fiberoripy's Folgar–Tucker ODE (an independent
implementation), integrated in time to steady state at a few low shear rates.

References
----------
Cueto E., Ma A. W. K., Chinesta F., Mackley M. R. (2008), Int. J. Mater. Form. 1, 89–99, §2 and
Fig. 2. https://doi.org/10.1007/s12289-008-0377-5
Chung D. H., Kwon T. H. (2002), J. Rheol. 46, 169–194. https://doi.org/10.1122/1.1423312
Chung D. H., Kwon T. H. (2001), Polym. Compos. 22, 636–649. https://doi.org/10.1002/pc.10566
"""

from __future__ import annotations

import sys

import numpy as np

from nem.physics.closures import CLOSURES
from nem.physics.rheology import (
    apparent_shear_viscosity,
    shear_velocity_gradient,
    steady_shear_a12_k1,
    steady_shear_orientation,
)

NP, DR = 7.0, 0.005  # the seed's fit (its §2)
GAMMA_SEED = 60.0  # 1/s, where the seed quotes its numbers
ETA_MEASURED = 10.5  # Pa s, seed §2
ETA_MODEL = 11.3  # Pa s, seed §2
SCENE_ETA = 10.0  # Pa s, scenes/paper_drop.toml


def implied_solvent_viscosity(eta_a_target: float, ratio: float) -> float:
    """Solvent viscosity η for which the model gives ``eta_a_target``: η = η_a / (η_a/η)."""
    return eta_a_target / ratio


def relative_gap(value: float, reference: float) -> float:
    """(value − reference) / reference."""
    return (value - reference) / reference


def peak(gamma: np.ndarray, ratio: np.ndarray) -> tuple[float, float]:
    """(γ̇, η_a/η) at the largest sampled η_a/η."""
    i = int(np.argmax(ratio))
    return float(gamma[i]), float(ratio[i])


def _fiberoripy_steady_a12(gamma_dot: float, closure: str, k: float) -> float | None:
    """a_12 after integrating fiberoripy's Folgar–Tucker ODE from I/3 to steady state."""
    try:
        from fiberoripy import closures as fo_closures
        from fiberoripy import orientation as fo
    except ImportError:  # dev dependency only
        return None
    from scipy.integrate import solve_ivp

    L = shear_velocity_gradient(gamma_dot)
    D, W = 0.5 * (L + L.T), 0.5 * (L - L.T)
    G = np.sqrt(2.0 * np.sum(D * D))
    ci = DR / G  # fiberoripy's diffusion 2 C_i G (I − 3a) is ours with D_r = C_i G

    def f(_t, y):
        a = y.reshape(3, 3)
        A = fo_closures.compute_closure(a, closure.upper())
        return fo.folgar_tucker_ode(a, A, D, W, k, Ci=ci).ravel()

    # slowest relaxation is diffusive, rate >= 6 D_r: 60 / (6 D_r) leaves e^-60 of the start
    sol = solve_ivp(
        f, (0.0, 60.0 / (6 * DR)), (np.eye(3) / 3).ravel(), rtol=1e-11, atol=1e-13, method="LSODA"
    )
    return float(sol.y[1, -1])


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    quick = report.quick
    gamma = np.logspace(-2, 3, 26 if quick else 101)
    gamma = np.unique(np.append(gamma, GAMMA_SEED))
    report.section("Rheology: steady-shear apparent viscosity per closure")
    report.text(__doc__.split("\n\n", 1)[1].split("References")[0])
    seed_error = relative_gap(ETA_MODEL, ETA_MEASURED)
    report.figure("rheology.seed_model_error", seed_error)
    report.figure("rheology.seed_measured_eta_a_60", ETA_MEASURED)
    report.figure("rheology.seed_model_eta_a_60", ETA_MODEL)
    from nem.physics.orientation import k_from_aspect_ratio

    k_scene = float(k_from_aspect_ratio(100.0))
    rows, curves = [], {}
    for closure in CLOSURES:
        ratio = np.asarray(apparent_shear_viscosity(gamma, eta=1.0, Np=NP, Dr=DR, closure=closure))
        curves[closure] = ratio
        r60 = float(apparent_shear_viscosity(GAMMA_SEED, eta=1.0, Np=NP, Dr=DR, closure=closure))
        r60_scene_k = float(
            apparent_shear_viscosity(GAMMA_SEED, eta=1.0, Np=NP, Dr=DR, k=k_scene, closure=closure)
        )
        r0 = float(apparent_shear_viscosity(0.0, eta=1.0, Np=NP, Dr=DR, closure=closure))
        g_peak, r_peak = peak(gamma, ratio)
        a = steady_shear_orientation(gamma, Dr=DR, closure=closure)
        eig = np.linalg.eigvalsh(a)
        eta_model = implied_solvent_viscosity(ETA_MODEL, r60)
        eta_meas = implied_solvent_viscosity(ETA_MEASURED, r60)
        scene_eta_a = SCENE_ETA * r60
        p = f"rheology.{closure}"
        for name, value in (
            ("eta_ratio_60", r60),
            ("eta_ratio_60_scene_k", r60_scene_k),
            ("eta_ratio_zero_shear", r0),
            ("eta_ratio_1000", float(ratio[-1])),
            ("peak_eta_ratio", r_peak),
            ("peak_gamma_dot", g_peak),
            ("implied_solvent_viscosity", eta_model),
            ("implied_gap_to_measured", relative_gap(eta_model, ETA_MEASURED)),
            ("solvent_viscosity_for_measured", eta_meas),
            ("scene_eta_a_60", scene_eta_a),
            ("scene_gap_to_measured", relative_gap(scene_eta_a, ETA_MEASURED)),
            ("min_eig_a", float(eig.min())),
            ("max_eig_a", float(eig.max())),
        ):
            report.figure(f"{p}.{name}", value)
        rows.append(
            [
                closure,
                r0,
                r_peak,
                g_peak,
                r60,
                r60_scene_k,
                eta_model,
                relative_gap(eta_model, ETA_MEASURED),
                eta_meas,
                scene_eta_a,
                relative_gap(scene_eta_a, ETA_MEASURED),
                f"[{eig.min():.3g}, {eig.max():.3g}]",
                float(ratio[-1]),
            ]
        )
        print(f"  rheology {closure}: η_a/η(60) = {r60:.5f}", file=sys.stderr, flush=True)
    report.table(
        [
            "closure",
            "η_a/η at 0",
            "peak η_a/η",
            "at γ̇ [1/s]",
            "η_a/η at 60",
            f"… k = {k_scene:.4f}",
            f"η implied by {ETA_MODEL:g} [Pa·s]",
            f"rel. to {ETA_MEASURED:g}",
            f"η implied by {ETA_MEASURED:g} [Pa·s]",
            f"η_a({GAMMA_SEED:g}) with η = {SCENE_ETA:g} [Pa·s]",
            f"rel. to {ETA_MEASURED:g}",
            "eig(a) range",
            "η_a/η at 1000",
        ],
        rows,
    )

    # cross-check 1: k = 1 quadratic against the closed-form cubic
    a12 = steady_shear_orientation(gamma, Dr=DR, k=1.0)[:, 0, 1]
    x = np.array([steady_shear_a12_k1(g / DR) for g in gamma])
    err_a12 = float(np.abs(a12 - x).max())
    err_eta = float(np.abs(curves["quadratic"] / (1.0 + 2.0 * NP * x**2) - 1.0).max())
    report.figure("rheology.crosscheck.k1_cubic_a12_max_error", err_a12)
    report.figure("rheology.crosscheck.k1_cubic_eta_max_rel_error", err_eta)

    # cross-check 2: fiberoripy, time integration to steady state
    fo_rates = (0.01, 0.1, 1.0) if quick else (0.01, 0.1, 1.0, 10.0)
    fo_err = {}
    for closure in CLOSURES:
        errs = []
        # the linear closure's ODE is stiff and slow to settle: stop one decade lower
        for g in fo_rates[:-1] if closure == "linear" else fo_rates:
            theirs = _fiberoripy_steady_a12(g, closure, 1.0)
            if theirs is None:
                break
            ours = float(steady_shear_orientation(g, Dr=DR, k=1.0, closure=closure)[0, 1])
            errs.append(abs(ours - theirs))
        if errs:
            fo_err[closure] = max(errs)
            report.figure(
                f"rheology.crosscheck.fiberoripy.{closure}.a12_max_error", fo_err[closure]
            )
    print("  rheology cross-checks done", file=sys.stderr, flush=True)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for closure, ratio in curves.items():
        ax1.semilogx(gamma, ratio, label=closure)
        ax2.loglog(gamma, SCENE_ETA * ratio, label=f"{closure}, η = {SCENE_ETA:g} Pa·s")
    ax1.axvline(GAMMA_SEED, color="0.6", ls=":", lw=0.8)
    ax1.set_xlabel("γ̇ [1/s]")
    ax1.set_ylabel("η_a / η")
    ax1.set_title(f"Enhancement, N_p = {NP:g}, D_r = {DR:g} 1/s, k = 1")
    ax1.legend()
    ax2.plot([GAMMA_SEED], [ETA_MEASURED], "ks", label=f"seed: measured {ETA_MEASURED:g} Pa·s")
    ax2.plot([GAMMA_SEED], [ETA_MODEL], "r^", label=f"seed: model {ETA_MODEL:g} Pa·s")
    ax2.set_xlabel("γ̇ [1/s]")
    ax2.set_ylabel("η_a [Pa·s]")
    ax2.set_title("Apparent viscosity with the scenes' η")
    ax2.legend(fontsize=7)
    report.plot(fig, "rheology.png", "Steady-shear apparent viscosity per closure")
    plt.close(fig)

    report.text(_verdict(rows, seed_error, err_a12, err_eta, fo_err, fo_rates))


def _verdict(rows, seed_error, err_a12, err_eta, fo_err, fo_rates) -> str:
    lines = [
        f"- The seed's own model error at {GAMMA_SEED:g} s⁻¹ is ({ETA_MODEL:g} − {ETA_MEASURED:g})/"
        f"{ETA_MEASURED:g} = {100 * seed_error:.1f} %."
    ]
    for r in rows:
        closure, r0, r_peak, g_peak, r60 = r[:5]
        eta_model, gap_model, eta_meas, scene_eta_a, scene_gap = r[6:11]
        r_end = r[-1]
        if r_peak <= r0 * (1 + 1e-9):
            shape = f"shear-thins from its zero-shear value {r0:.3g} to {r_end:.4g} at 1000 s⁻¹"
        elif r_peak <= r_end * (1 + 1e-9):
            shape = f"shear-thickens from {r0:.3g} at rest to {r_end:.4g} at 1000 s⁻¹"
        else:
            shape = (
                f"rises from {r0:.3g} at rest to a peak {r_peak:.3g} at γ̇ ≈ {g_peak:.2g} s⁻¹, "
                f"then thins to {r_end:.4g} at 1000 s⁻¹"
            )
        heavier = "above" if gap_model > 0 else "below"
        lines.append(
            f"- **{closure}**: η_a/η {shape}; at {GAMMA_SEED:g} s⁻¹ it is {r60:.4f}, so the seed's "
            f"{ETA_MODEL:g} Pa·s "
            f"implies a solvent η = {eta_model:.3g} Pa·s "
            f"({100 * abs(gap_model):.1f} % {heavier} the measured suspension viscosity "
            f"{ETA_MEASURED:g} Pa·s), and matching the measurement needs "
            f"η = {eta_meas:.3g} Pa·s. With the scenes' η = {SCENE_ETA:g} Pa·s the model gives "
            f"{scene_eta_a:.3g} Pa·s at {GAMMA_SEED:g} s⁻¹ ({100 * scene_gap:+.1f} % vs measured)."
        )
    lines.append(_across_closures(rows))
    tol = 1e-10  # both routes solve to round-off; anything above is a disagreement
    ok = "agrees" if max(err_a12, err_eta) <= tol else "**disagrees**"
    lines.append(
        f"- Cross-check, k = 1 quadratic vs the closed-form cubic: {ok} (max |Δa_12| = "
        f"{err_a12:.2e}, max relative Δη_a = {err_eta:.2e}, tolerance {tol:g})."
    )
    if fo_err:
        fo_tol = 1e-6  # time integration to rtol 1e-11 over 60 relaxation times
        worst = max(fo_err.values())
        verdict = "agrees" if worst <= fo_tol else "**disagrees**"
        lines.append(
            f"- Cross-check, fiberoripy's Folgar–Tucker ODE integrated to steady state at γ̇ = "
            f"{', '.join(f'{g:g}' for g in fo_rates)} s⁻¹ (linear closure: up to "
            f"{fo_rates[-2]:g} s⁻¹): {verdict} (max |Δa_12| = {worst:.2e} "
            f"over the closures, tolerance {fo_tol:g})."
        )
    else:
        lines.append("- fiberoripy is not installed: its cross-check was skipped.")
    return "\n".join(lines)


def _across_closures(rows) -> str:
    """One line: how far apart the closures put η_a(60 s⁻¹) and the solvent η it implies."""
    ratio = {r[0]: r[4] for r in rows}
    implied = {r[0]: r[8] for r in rows}  # η for which the model gives ETA_MEASURED
    shear_thinning = [c for c in ratio if c != "linear"]  # linear: no alignment-driven thinning
    closest = min(ratio, key=lambda c: abs(SCENE_ETA * ratio[c] - ETA_MEASURED))
    lo = min(shear_thinning, key=implied.get)
    hi = max(shear_thinning, key=implied.get)
    apart = 100 * (implied[hi] / implied[lo] - 1)
    return (
        f"- Across closures at {GAMMA_SEED:g} s⁻¹: η_a/η ranges from {min(ratio.values()):.4g} to "
        f"{max(ratio.values()):.4g}; leaving out the linear closure (which does not shear-thin), "
        f"the solvent η that reproduces the measured {ETA_MEASURED:g} Pa·s ranges from "
        f"{implied[lo]:.3g} "
        f"Pa·s ({lo}) to {implied[hi]:.3g} Pa·s ({hi}), {apart:.1f} % apart. With the scenes' "
        f"η = {SCENE_ETA:g} Pa·s the closest to the measurement is {closest} "
        f"({SCENE_ETA * ratio[closest]:.3g} Pa·s)."
    )
