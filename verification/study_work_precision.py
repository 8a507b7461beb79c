"""Study 7, work–precision: error against wall time, and which method reaches 1e-3 first.

Three problems, every point a run of this report (runs shared with studies 3 and 4 when they ran
in the same process are reused, not repeated):

- ``manufactured_stationary``: one stationary solve of study 4's manufactured problem (the
  non-polynomial N_p = 7 field of ``verification.manufactured`` on [0, 1]², which no method
  reproduces: the polynomial EBP film favoured P2–P1), relative velocity L² error against the
  solve's wall time (assembly + solve);
- ``flat_film``: the time-dependent flat-film run (study 3), |h_axis/h_EBP − 1| at t_end against
  the wall time of the whole run;
- ``drop``: a thin Gaussian drop (H/w = 0.1, to half the EBP crossing time), the centre height
  against a reference run of FEM P2–P1 on a finer mesh with the same Δt (the EBP characteristic
  itself is off by the lubrication gap, study 3, larger than the target);
- ``spin``: the paper drop of ``scenes/paper_drop_60s.toml`` spun (``verification.spin_problem``,
  the same runs as the verdict study's), the largest relative error of h_axis and of the front
  radius at the sampling times against the mean of NEM's and PFEM P2–P1's runs on a finer cloud,
  by NEM and the finite elements that follow the process (PFEM, ALE with remeshing) and ALE
  P2–P1 without remeshing.

``time_to_1e-3`` is the smallest measured wall time of a run whose error is below 1e-3 (None if no
run of the method got there): measured points only, no interpolation.
"""

from __future__ import annotations

import sys

import numpy as np

from verification import spin_problem as spin
from verification import study_convergence as conv
from verification import study_ebp as ebp
from verification.methods import METHODS

TARGET = 1e-3
#: Study 4's problem of the stationary work–precision points.
STATIONARY = "manufactured"
DROP_RATIO = 0.1
#: the spin's methods: NEM, ALE P2–P1 and the finite elements that follow the process
SPIN_METHODS = ("nem", "fem_p2p1", "pfem_p2p1", "pfem_mini", "fem_p2p1_remesh")


def _drop_settings(quick: bool):
    """(node counts, steps, reference nodes, methods)."""
    if quick:
        return (150, 300), 5, ebp.DROP_REFERENCE_NODES[0], ("nem", "fem_p1p0_stab", "fem_p2p1")
    return (200, 400, 800), 10, ebp.DROP_REFERENCE_NODES[1], METHODS


def _points(quick: bool) -> dict[str, dict[str, list[tuple[float, float]]]]:
    """problem -> method -> [(wall time, error)]."""
    pts: dict[str, dict[str, list[tuple[float, float]]]] = {}
    nz_list = conv.levels(quick)
    pts[f"{STATIONARY}_stationary"] = {
        m: [
            (c["wall_s"], c["velocity_l2"])
            for c in (conv.case(STATIONARY, m, nz) for nz in nz_list)
        ]
        for m in METHODS
    }
    nodes, steps, dt = ebp.film_settings(quick)
    pts["flat_film"] = {
        m: [(c["wall_s"], c["rel_error"]) for c in (ebp.film_run(m, n, steps, dt) for n in nodes)]
        for m in METHODS
    }
    dnodes, dsteps, ref_nodes, dmethods = _drop_settings(quick)
    refs = ebp.drop_reference(DROP_RATIO, ref_nodes, dsteps)
    good = [r["h_axis"] for r in refs.values() if r["status"] == "ok"]
    h_ref = float(np.mean(good)) if good else float("nan")
    pts["drop"], fails = {}, {}
    for m in dmethods:
        runs = [ebp.drop_run(m, DROP_RATIO, n, dsteps) for n in dnodes]
        pts["drop"][m] = [(c["wall_s"], abs(c["h_axis"] / h_ref - 1.0)) for c in runs]
        fails[m] = [f"{n}: {c['reason']}" for n, c in zip(dnodes, runs, strict=True) if c["reason"]]
    pts["_drop_ref"] = {"h": h_ref, "runs": refs, "fails": fails}
    snodes, send, stimes, _ = spin.settings(quick)
    sref = spin.reference_runs(quick)
    pts["spin"], sref["fails"] = {}, {}
    for m in SPIN_METHODS:
        runs = [spin.spin_run(m, n, send, stimes) for n in snodes]
        pts["spin"][m] = [(c["wall_s"], spin.spin_error(c["values"], sref["ref"])) for c in runs]
        sref["fails"][m] = [
            f"{n}: {c['reason']}" for n, c in zip(snodes, runs, strict=True) if c["reason"]
        ]
    pts["_spin_ref"] = sref
    return pts


def _quadrature_check(quick: bool) -> list[str]:
    """Stationary values of the table that change under study 4's quadrature check."""
    moved = []
    for m in METHODS:
        cases = [conv.case(STATIONARY, m, nz) for nz in conv.levels(quick)]
        base = [(c["wall_s"], c["velocity_l2"]) for c in cases]
        check = [(c["wall_s"], c["check"]["velocity_l2"]) for c in cases]
        a, b = min(e for _, e in base), min(e for _, e in check)
        if f"{a:.3g}" != f"{b:.3g}":
            moved.append(f"{m} smallest error {a:.3g} → {b:.3g}")
        if time_to(base) != time_to(check):
            moved.append(f"{m} time to {TARGET:g}: {time_to(base)} → {time_to(check)}")
    return moved


def time_to(points: list[tuple[float, float]], target: float = TARGET) -> float | None:
    """Smallest wall time among the points with error below ``target`` (None if none)."""
    ok = [w for w, e in points if np.isfinite(e) and e < target]
    return min(ok) if ok else None


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = _points(report.quick)
    ref = pts.pop("_drop_ref")
    sref = pts.pop("_spin_ref")
    dnodes, dsteps, ref_nodes, _ = _drop_settings(report.quick)
    report.section("Work–precision (study 7)")
    report.text(__doc__.split("\n\n", 1)[1])
    runs = ref["runs"]
    desc = "; ".join(
        f"{m}: {r['h_axis']:.6e} m" if r["status"] == "ok" else f"{m}: failed ({r['reason']})"
        for m, r in runs.items()
    )
    ok = [r["h_axis"] for r in runs.values() if r["status"] == "ok"]
    spread = abs(ok[0] / ok[1] - 1.0) if len(ok) == 2 else float("nan")
    report.figure("work_precision.drop.reference_spread", spread)
    report.text(
        f"Drop: H/w = {DROP_RATIO:g}, nodes ≈ {list(dnodes)}, {dsteps} midpoint steps. Reference: "
        f"the mean of the runs on ≈ {ref_nodes} nodes that succeeded ({desc}), "
        f"h_ref = {ref['h']:.6e} m"
        + (
            f"; the two references differ by {spread:.1e}"
            + (
                f", below the target {TARGET:g}."
                if spread < TARGET
                else f", not below the target {TARGET:g}: a 'reached {TARGET:g}' on the drop is "
                "within the reference uncertainty."
            )
            if np.isfinite(spread)
            else "; only one reference run succeeded: its method is favoured."
        )
    )
    failed = [f"{m} ({'; '.join(f)})" for m, f in ref["fails"].items() if f]
    if failed:
        report.text("Drop runs that failed (no error point): " + ", ".join(failed) + ".")
    snodes, send, stimes, sref_nodes = spin.settings(report.quick)
    report.figure("work_precision.spin.reference_spread", sref["largest_diff"])
    sfailed = [f"{m} ({'; '.join(f)})" for m, f in sref["fails"].items() if f]
    report.text(
        f"Spin: to {send:g} s, nodes ≈ {list(snodes)}, sampled at "
        f"{', '.join(f'{t:g}' for t in stimes)} s; reference: the mean of "
        + " and ".join(f"{m} ({r['status']})" for m, r in sref["runs"].items())
        + f" on ≈ {sref_nodes} nodes, which differ by up to {sref['largest_diff']:.1e}"
        + (
            f", below the target {TARGET:g}."
            if sref["largest_diff"] < TARGET
            else f", not below the target {TARGET:g} (or a run failed): a 'reached {TARGET:g}' "
            "on the spin is within the reference uncertainty."
        )
        + (
            " Spin runs that failed (no error point): " + ", ".join(sfailed) + "."
            if sfailed
            else ""
        )
    )
    film_nodes, film_steps, film_dt = ebp.film_settings(report.quick)
    p2 = ebp.film_run("fem_p2p1", film_nodes[-1], film_steps, film_dt)
    floor = p2["rel_error"] if p2["rate_error"] < 0.1 * p2["rel_error"] else None
    lines = []
    for prob, per_method in pts.items():
        rows, best = [], []
        for m, p in per_method.items():
            t = time_to(p)
            report.figure(f"work_precision.{prob}.{m}.time_to_1e-3", t)
            report.figure(
                f"work_precision.{prob}.{m}.best_error",
                min((e for _, e in p if np.isfinite(e)), default=np.nan),
            )
            rows.append(
                [
                    m,
                    min((e for _, e in p if np.isfinite(e)), default=np.nan),
                    sum(w for w, _ in p),
                    "never" if t is None else t,
                ]
            )
            if t is not None:
                best.append((t, m))
        report.text(f"**{prob}**")
        report.table(
            ["method", "smallest error", "total wall [s]", f"time to {TARGET:g} [s]"], rows
        )
        if best:
            t, m = min(best)
            others = sorted(best)[1:]
            report.figure(f"work_precision.{prob}.first_to_1e-3", m)
            lines.append(
                f"- {prob}: **{m}** reaches {TARGET:g} first, in {t:.2f} s"
                + (
                    "; then " + ", ".join(f"{mm} ({tt:.2f} s)" for tt, mm in others)
                    if others
                    else ""
                )
                + ". Never: "
                + (", ".join(mm for mm in per_method if mm not in {b[1] for b in best}) or "—")
                + "."
            )
        else:
            report.figure(f"work_precision.{prob}.first_to_1e-3", None)
            lines.append(f"- {prob}: no method reaches {TARGET:g} in these runs.")
    if floor is not None:
        lines.append(
            f"- flat_film: the Δt floor of these runs (P2–P1, spatially exact to "
            f"{p2['rate_error']:.0e}) is {floor:.1e}"
            + (
                f" > {TARGET:g}: a method below {TARGET:g} got there by cancellation of its "
                "spatial and time errors, not by accuracy."
                if floor > TARGET
                else f" < {TARGET:g}: the target is resolvable in time."
            )
        )
    finest = conv.levels(report.quick)[-1]
    lines.append(
        f"- {STATIONARY}_stationary measures the velocity only; the relative pressure L² errors "
        f"of the same solves at nz = {finest} (study 4): "
        + ", ".join(f"{m} {conv.case(STATIONARY, m, finest)['pressure_l2']:.1e}" for m in METHODS)
        + "."
    )
    moved = _quadrature_check(report.quick)
    report.figure(f"work_precision.{STATIONARY}_stationary.quadrature_check_changes", len(moved))
    lines.append(
        f"- {STATIONARY}_stationary, quadrature check (study 4's: every error measured again with "
        f"degree {conv.CHECK['degree']}): printed smallest errors and times to {TARGET:g} that "
        "change: " + ("; ".join(moved) if moved else "none") + "."
    )
    report.text(f"Which method reaches {TARGET:g} first:\n" + "\n".join(lines))
    report.text(
        "Wall times are measured on a shared 2-core machine while other work runs: read them as "
        "ratios of a few × at best."
    )
    print(f"  work_precision: {len(lines)} problems", file=sys.stderr, flush=True)

    fig, axes = plt.subplots(1, len(pts), figsize=(4.2 * len(pts), 3.8))
    for ax, (prob, per_method) in zip(np.atleast_1d(axes), pts.items(), strict=True):
        for m, p in per_method.items():
            p = sorted((w, e) for w, e in p if np.isfinite(e) and e > 0)
            if p:
                ax.loglog(*zip(*p, strict=True), "o-", ms=3, label=m)
        ax.axhline(TARGET, color="k", ls="--", lw=0.8)
        ax.set_title(prob)
        ax.set_xlabel("wall time [s]")
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    np.atleast_1d(axes)[0].set_ylabel("relative error")
    report.plot(
        fig,
        "work_precision.png",
        f"Work–precision: relative error against wall time per method (dashed: {TARGET:g}).",
    )
    plt.close(fig)
