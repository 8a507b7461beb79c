"""Study 11, closures: how much the seed's choice of closure matters on the paper drop.

The seed closes the fourth-order orientation tensor with the quadratic closure A ≈ a ⊗ a,
exact only for perfectly aligned fibres. The paper drop (scenes/paper_drop.toml) is run here
with every closure of ``nem.physics.closures``: quadratic (the seed's), linear (Hand 1962),
hybrid (Advani & Tucker 1990), IBOF (Chung & Kwon 2002) and ORW3 (Wetzel 1999; Chung & Kwon
2001), in NEM and in FEM P2–P1, each with its default orientation integrator
(``orientation.default_method``: exact for the quadratic closure, rk4 for the others). At the
last step the seed's Fig. 10/11 measures of the paper-figures study (``orientation_trends``)
are taken: the mean a_rr − a_zz over the plate nodes (Fig. 10: positive, fibres lie flat) and
a_θθ − a_rr over the free surface (Fig. 11: positive, fibres turn towards θ), with the fraction
of those nodes whose sign is the seed's, beside the centre height h_axis, the eigenvalue range
of a over the run and the wall time.

Two checks go with it. The rk4 stress case: every non-quadratic closure is integrated with
plain rk4 and with the sub-stepped rk4 the solvers use (Δt‖L‖_F <= ``RK4_SUBSTEP_STRAIN`` per
sub-step) at D_r = 0.005 s⁻¹, k = 0.9998, in shear and uni-, bi- and planar elongation from
isotropic, planar and aligned starts, at Δt‖L‖_2 far beyond the paper drop's. And the cost of
each closure, ``contract`` and ``constitutive.viscosity_matrix`` on 10⁵ random tensors.

References
----------
Cueto E., Ma A. W. K., Chinesta F., Mackley M. R. (2008), Int. J. Mater. Form. 1, 89–99,
Figs. 10–11. https://doi.org/10.1007/s12289-008-0377-5
Chung D. H., Kwon T. H. (2002), J. Rheol. 46, 169–194. https://doi.org/10.1122/1.1423312
Chung D. H., Kwon T. H. (2001), Polym. Compos. 22, 636–649. https://doi.org/10.1002/pc.10566
Advani S. G., Tucker C. L. (1990), J. Rheol. 34, 367–386. https://doi.org/10.1122/1.550133
"""

from __future__ import annotations

import sys
import time

import numpy as np

from nem import driver
from nem.physics.closures import CLOSURES
from nem.physics.orientation import default_method
from nem.registry import make_stepper
from nem.scene import load_scene
from verification.closure_checks import (
    closure_costs,
    is_physical,
    stress_case,
)
from verification.orientation_measures import FREE, PLATE, orientation_trends
from verification.report import REPO

SCENE = REPO / "scenes" / "paper_drop.toml"
SOLVERS = ("nem", "fem-p2p1")
SOLVER_LABEL = {"nem": "NEM", "fem-p2p1": "FEM P2–P1"}
# the seed's Fig. 10/11 measures: (trend key, fraction-with-the-seed's-sign key, label)
MEASURES = (
    ("a_rr_minus_a_zz_plate", "frac_a_rr_gt_a_zz_plate", "plate a_rr − a_zz (Fig. 10)"),
    ("a_tt_minus_a_rr_surface", "frac_a_tt_gt_a_rr_surface", "surface a_θθ − a_rr (Fig. 11)"),
)


class _StrainProbe:
    """A stepper that records max Δt‖L‖_2 over the nodes before every step (NEM only)."""

    def __init__(self, stepper):
        self._s = stepper
        self.name = stepper.name
        self.max_dt_strain = 0.0

    def header(self):
        return self._s.header()

    def solve(self):
        self._s.solve()

    def advance(self, dt):
        if hasattr(self._s, "velocity_gradient"):
            L = self._s.velocity_gradient()
            self.max_dt_strain = max(
                self.max_dt_strain, dt * float(np.linalg.norm(L, 2, (-2, -1)).max())
            )
        self._s.advance(dt)

    def snapshot(self):
        return self._s.snapshot()


def run_one(scene, solver: str, closure: str) -> dict:
    """Run the paper drop with ``closure``; the seed's measures at the last step."""
    scene = scene.with_overrides(
        {"suspension.closure": closure, "time.orientation_method": default_method(closure)}
    )
    tic = time.perf_counter()
    probe = _StrainProbe(make_stepper(scene, solver))
    res = driver.run(scene, probe, None, progress=False)
    elapsed = time.perf_counter() - tic
    snap = probe.snapshot()
    a = np.asarray(snap.point_data["orientation"]).reshape(-1, 3, 3)
    boundary = np.asarray(snap.point_data["boundary"], dtype=int)
    out = orientation_trends(a, boundary)
    plate = (boundary & PLATE) > 0
    free = ((boundary & FREE) > 0) & ~plate
    r = np.asarray(snap.points)[:, 0]
    out.update(
        status=res.status,
        reason=res.reason,
        steps_done=res.steps_done,
        h_axis=[rec["h_axis"] for rec in res.records],
        t=[rec["t"] for rec in res.records],
        min_eig_a=float(min(rec["min_eig_a"] for rec in res.records)),
        max_eig_a=float(max(rec["max_eig_a"] for rec in res.records)),
        wall_s=elapsed,
        max_dt_strain=probe.max_dt_strain if solver == "nem" else float("nan"),
        plate_profile=(r[plate], a[plate, 0, 0] - a[plate, 2, 2]),
        surface_profile=(r[free], a[free, 1, 1] - a[free, 0, 0]),
    )
    print(
        f"  closures {solver} {closure}: {res.status} {res.steps_done} steps in {elapsed:.1f} s",
        file=sys.stderr,
        flush=True,
    )
    return out


def spread(values: dict[str, float]) -> tuple[float, str, float, str]:
    """(min, its closure, max, its closure) over closures."""
    lo = min(values, key=values.get)
    hi = max(values, key=values.get)
    return values[lo], lo, values[hi], hi


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    quick = report.quick
    base = load_scene(SCENE)
    if quick:
        base = base.with_overrides({"time.steps": 5, "geometry.nodes": 300})
    report.section("Closures: how much the seed's quadratic closure matters")
    report.text(__doc__.split("\n\n", 1)[1].split("References")[0])
    report.text(
        f"Paper drop: {base.geometry.nodes} nodes, {base.time.steps} steps of Δt = "
        f"{base.time.dt:g} s" + (" (QUICK: fewer nodes and steps)." if quick else ".")
    )

    results = {(s, c): run_one(base, s, c) for s in SOLVERS for c in CLOSURES}
    rows = []
    for (solver, closure), r in results.items():
        p = f"closures.{solver.replace('-', '_')}.{closure}"
        for key in (
            "a_rr_minus_a_zz_plate",
            "frac_a_rr_gt_a_zz_plate",
            "a_tt_minus_a_rr_surface",
            "frac_a_tt_gt_a_rr_surface",
            "min_eig_a",
            "max_eig_a",
            "wall_s",
            "max_dt_strain",
            "steps_done",
        ):
            report.figure(f"{p}.{key}", r[key])
        report.figure(f"{p}.h_axis_end", r["h_axis"][-1])
        report.figure(f"{p}.status", r["status"])
        rows.append(
            [
                SOLVER_LABEL[solver],
                closure,
                r["status"] + (f" ({r['reason']})" if r["reason"] else ""),
                r["steps_done"],
                r["a_rr_minus_a_zz_plate"],
                r["frac_a_rr_gt_a_zz_plate"],
                r["a_tt_minus_a_rr_surface"],
                r["frac_a_tt_gt_a_rr_surface"],
                r["h_axis"][-1] * 1e3,
                f"[{r['min_eig_a']:.3g}, {r['max_eig_a']:.3g}]",
                r["max_dt_strain"],
                r["wall_s"],
            ]
        )
    report.table(
        [
            "solver",
            "closure",
            "status",
            "steps",
            "plate a_rr − a_zz",
            "frac. > 0",
            "surface a_θθ − a_rr",
            "frac. > 0",
            "h_axis end [mm]",
            "eig a range",
            "max Δt‖L‖₂",
            "wall [s]",
        ],
        rows,
    )
    _plot(report, plt, results, base.geometry.height)

    stress = stress_case(report, quick)
    costs = closure_costs(20_000 if quick else 100_000, 3)
    report.text(
        f"Cost per 10⁵ tensors ({'2·10⁴' if quick else '10⁵'} random tensors, best of 3, "
        "one process; `viscosity_matrix` evaluates the closure on the 4 basis strains at once):"
    )
    report.table(
        ["closure", "contract [ms]", "viscosity_matrix [ms]", "contract / quadratic"],
        [[c, 1e3 * t[0], 1e3 * t[1], t[0] / costs["quadratic"][0]] for c, t in costs.items()],
    )
    for c, t in costs.items():
        report.figure(f"closures.cost_per_1e5.{c}.contract_s", t[0])
        report.figure(f"closures.cost_per_1e5.{c}.viscosity_matrix_s", t[1])
    report.text(_verdict(report, results, stress))


def _percent_range(fractions: dict[str, float]) -> str:
    lo, hi = 100 * min(fractions.values()), 100 * max(fractions.values())
    return f"{lo:.0f} %" if round(lo) == round(hi) else f"{lo:.0f}–{hi:.0f} %"


def _plot(report, plt, results: dict, h0: float) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(15, 4), layout="constrained")
    colours = dict(zip(CLOSURES, plt.rcParams["axes.prop_cycle"].by_key()["color"], strict=False))
    for (solver, closure), r in results.items():
        style = "-" if solver == "nem" else "--"
        label = f"{closure}, {SOLVER_LABEL[solver]}"
        for ax, key in zip(axes[:2], ("plate_profile", "surface_profile"), strict=True):
            x, y = r[key]
            order = np.argsort(x)
            ax.plot(x[order] * 1e3, y[order], style, color=colours[closure], lw=1, label=label)
        axes[2].plot(
            r["t"], np.asarray(r["h_axis"]) / h0, style, color=colours[closure], lw=1, label=label
        )
    axes[0].set_title("Fig. 10 measure: a_rr − a_zz on the plate")
    axes[1].set_title("Fig. 11 measure: a_θθ − a_rr on the free surface")
    axes[2].set_title("Centre height")
    for ax in axes[:2]:
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_xlabel("r [mm]")
    axes[0].set_ylabel("a_rr − a_zz")
    axes[1].set_ylabel("a_θθ − a_rr")
    axes[2].set_xlabel("t [s]")
    axes[2].set_ylabel("h_axis / H")
    axes[2].legend(fontsize=6, ncol=2)
    report.plot(
        fig,
        "closures.png",
        "Paper drop at the last step, every closure (solid NEM, dashed FEM P2–P1)",
    )
    plt.close(fig)


def _verdict(report, results: dict, stress: dict) -> str:
    lines = []
    failed = [k for k, r in results.items() if r["status"] != "ok"]
    if failed:
        lines.append(
            "- **Runs that did not finish**: "
            + ", ".join(f"{SOLVER_LABEL[s]} {c} ({results[(s, c)]['reason']})" for s, c in failed)
        )
    for solver in SOLVERS:
        ok = {c: results[(solver, c)] for c in CLOSURES if results[(solver, c)]["status"] == "ok"}
        if not ok:
            continue
        seed = ok.get("quadratic")
        parts = []
        for key, frac_key, label in MEASURES:
            values = {c: r[key] for c, r in ok.items()}
            lo, c_lo, hi, c_hi = spread(values)
            fracs = {c: r[frac_key] for c, r in ok.items()}
            rel = f", {100 * (hi - lo) / abs(seed[key]):.0f} % of the seed's" if seed else ""
            others = [values[c] for c in values if c != "quadratic"]
            among = (
                f" (among the other closures {max(others) - min(others):.2g}, "
                f"{100 * (max(others) - min(others)) / abs(np.mean(others)):.1f} % of their mean)"
                if len(others) > 1
                else ""
            )
            parts.append(
                f"{label} spans {lo:.3g} ({c_lo}) to {hi:.3g} ({c_hi}), a spread of "
                f"{hi - lo:.3g}{rel}{among}; the seed's sign holds on {_percent_range(fracs)} "
                "of those nodes"
            )
            tag = f"closures.{solver.replace('-', '_')}.{key}"
            report.figure(f"{tag}.spread", hi - lo)
            if len(others) > 1:
                report.figure(f"{tag}.spread_without_quadratic", max(others) - min(others))
        h = {c: r["h_axis"][-1] for c, r in ok.items()}
        h_lo, hc_lo, h_hi, hc_hi = spread(h)
        report.figure(f"closures.{solver.replace('-', '_')}.h_axis_end.rel_spread", h_hi / h_lo - 1)
        unphysical = [c for c, r in ok.items() if not is_physical(r["min_eig_a"], r["max_eig_a"])]
        lines.append(
            f"- **{SOLVER_LABEL[solver]}**: " + "; ".join(parts) + f". h_axis at the last step "
            f"spans {h_lo * 1e3:.4g} mm ({hc_lo}) to {h_hi * 1e3:.4g} mm ({hc_hi}), "
            f"{100 * (h_hi / h_lo - 1):.1f} %"
            + (
                ": every closure but the quadratic one enhances the viscosity at a = I/3 by "
                "about 2N_p/15, so the drop thins less"
                if hc_lo == "quadratic"
                else ""
            )
            + ". Eigenvalues of a "
            + (
                "stay inside [0, 1] with every closure."
                if not unphysical
                else f"**leave [0, 1]** with {', '.join(unphysical)}."
            )
        )
    nem = [results[("nem", c)]["max_dt_strain"] for c in CLOSURES]
    plain_bad = [
        f"{c} at {dt:g}" for (c, dt), (plain, _) in stress.items() if not is_physical(*plain)
    ]
    sub_bad = [
        f"{c} at {dt:g}"
        for (c, dt), (_, sub) in stress.items()
        if c != "linear" and not is_physical(*sub)
    ]
    linear_bad = all(not is_physical(*sub) for (c, _), (_, sub) in stress.items() if c == "linear")
    lines.append(
        f"- rk4: the paper drop takes Δt‖L‖₂ <= {np.nanmax(nem):.3g} (NEM nodes, every closure). "
        f"In the stress case plain rk4 leaves [0, 1] for {', '.join(plain_bad) or 'none'}; the "
        "sub-stepped rk4 the solvers use "
        + (
            "keeps a physical in every case with hybrid, ibof and orw3"
            if not sub_bad
            else f"**leaves it** for {', '.join(sub_bad)}"
        )
        + (
            ". The linear closure leaves [0, 1] even sub-stepped: its own equation does, in "
            "elongation, whatever the step."
            if linear_bad
            else "."
        )
    )
    return "\n".join(lines)
