"""The stability study's two figures: the Δt sweep and the long run."""

from __future__ import annotations

from verification.study_stability.dt_sweep import SchemeSweep
from verification.study_stability.long_run import LongRun


def plot_dt_sweep(report, plt, sweeps: list[SchemeSweep]) -> None:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for sw in sweeps:
        lo = [r.summary.min_eig_a for r in sw.runs]
        hi = [r.summary.max_eig_a for r in sw.runs]
        (line,) = ax1.semilogx(sw.dts, lo, "o-", label=f"{sw.name}: min")
        ax1.semilogx(sw.dts, hi, "s--", color=line.get_color(), label=f"{sw.name}: max")
        err = [r.h_axis_error for r in sw.runs[1:]]
        ax2.loglog(sw.dts[1:], err, "o-", color=line.get_color(), label=sw.name)
    dts = sweeps[0].dts
    for ax in (ax1, ax2):
        ax.minorticks_off()
        ax.set_xticks(dts, [f"{d:g}" for d in dts], fontsize=7)
    ax1.axhline(0.0, color="k", lw=0.6)
    ax1.axhline(1.0, color="k", lw=0.6)
    ax1.set_xlabel("Δt [s]")
    ax1.set_ylabel("eigenvalue of a (over the run)")
    ax1.set_title("Eigenvalue range of a vs Δt")
    ax1.legend(fontsize=6, ncol=2)
    ax2.set_xlabel("Δt [s]")
    ax2.set_ylabel("|h_axis / h_axis(smallest Δt) − 1|")
    ax2.set_title("Time-step error of the centre height")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    report.plot(fig, "stability_dt_sweep.png", "Δt sweep on the paper drop")
    plt.close(fig)


def plot_long_run(report, plt, runs: list[LongRun]) -> None:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for run in runs:
        if not run.records:
            continue
        steps = [r["t"] for r in run.records]  # time: the adaptive run has other steps
        v0 = run.records[0]["volume"]
        ax1.plot(steps, [r["volume"] / v0 - 1.0 for r in run.records], label=run.label)
        ax2.plot(steps, [r["min_eig_a"] for r in run.records], label=f"{run.label}: min eig a")
        ax2.plot(
            steps, [r["max_eig_a"] for r in run.records], "--", label=f"{run.label}: max eig a"
        )
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("V / V0 − 1")
    ax1.set_title("Long run: volume drift")
    ax1.legend()
    ax2.set_xlabel("t [s]")
    ax2.set_title("Long run: eigenvalue range of a")
    ax2.legend(fontsize=7)
    report.plot(fig, "stability_long_run.png", "Long run of the paper drop: volume and a")
    plt.close(fig)
