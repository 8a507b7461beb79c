"""Study 5: the numerical inf-sup test (Chapelle & Bathe 1993) for each NEM pressure and FEM pair.

β_h² is the smallest non-zero eigenvalue of (G K⁻¹ Gᵀ [+ C]) q = λ M q (``verification.infsup``)
on the unit square [0, 1]² with n × n quads, under two sets of boundary conditions:

- spin coating: no slip on the plate, v_r = 0 on the axis, traction-free top and lateral side
  (the problem the solvers solve; the pressure is determined, no constant mode);
- enclosed: no slip on plate, top and lateral side, the constant pressure removed (the classical
  setting, where spurious modes are exact zeros and can be counted without ambiguity).
"""

from __future__ import annotations

import sys
import time

import numpy as np

from verification.fits import loglog_slope
from verification.infsup import CASES, ZERO_EIGENVALUE, unit_square

ALIASES: dict[str, tuple[str, ...]] = {}
LABELS = {
    "nem": "NEM Sibson sub-cell SCNI, node p + jump (δ = 0.01)",
    "nem_scni": "NEM Sibson SCNI, node p",
    "nem_gauss": "NEM Sibson Gauss, node p (eq. 23)",
    "nem_laplace": "NEM Laplace sub-cell SCNI, node p + jump (δ = 0.01)",
    "nem_triangle": "NEM Sibson SCNI, triangle p",
    "fem_p1p0": "FEM P1-P0 criss-cross",
    "fem_p1p0_structured": "FEM P1-P0 structured",
    "fem_p1p0_stab": "FEM P1-P0 + pressure jump (δ = 0.1)",
    "fem_p2p1": "FEM P2-P1",
}
# boundary conditions / node sets of the test, and their prefix in the figure names
VARIANTS = {"spin": {}, "enclosed": {"enclosed": True}, "jittered": {"jitter": 0.2}}
# |slope of log β vs log h| below this counts as bounded: over a factor 4–6 in h it is a change of
# β by less than ~25 %, against slopes of ~1 for the pairs known to lock.
BOUNDED_SLOPE = 0.15
# a β_h on a coarser mesh below this fraction of the finest one: the levels disagree (regular grids
# put NEM node pressures on a parity-dependent near-spurious mode), so no trend is claimed
DIP = 0.2


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    levels = (4, 8, 12) if report.quick else (4, 8, 16, 24)
    report.section("Inf-sup test (Chapelle & Bathe 1993)")
    report.text(
        f"""
β_h² = smallest non-zero eigenvalue of G K⁻¹ Gᵀ q = λ M q on the unit square [0, 1]² (r ∈ [0, 1]
from the axis) with n × n quads, n ∈ {levels}: K the viscous matrix 2∫ D(v):D(w) r dΩ (η = 1,
N_p = 0) with the boundary conditions applied, G the divergence matrix, M = ∫ p q r dΩ the
pressure mass. NEM nodes are the vertices of the structured mesh (a regular grid: co-circular
nodes). For P1–P0-stab the stabilised variant (G K⁻¹ Gᵀ + C) q = λ M q is solved, C the
pressure-jump matrix of the baseline (δ = 0.1, η = 1): it tests the stabilised problem, not the
bare pair. Eigenvalues ≤ {ZERO_EIGENVALUE:g} (β < {np.sqrt(ZERO_EIGENVALUE):g}) count as
spurious (zero) modes; a pressure of zero mass (M q = 0) counts as one too. Two sets of boundary
conditions: **spin coating** (no slip on the plate, v_r = 0 on the axis, traction-free top and
lateral side: the problem the solvers solve) and **enclosed** (no slip on plate, top and side,
constant pressure removed: the classical setting, where spurious modes are exact zeros), and
**jittered**: spin-coating conditions on the same vertices with every interior one moved by a
uniform random offset in [−0.2 h, 0.2 h]² (seed 0), because the regular grid is a degenerate,
co-circular node set for natural-neighbour interpolants. The `infsup.<method>.*` figures are for
spin-coating conditions on the grid, `infsup.<method>.enclosed.*` and `.jittered.*` for the
others. A method is called bounded when the slope of log β vs log h is < {BOUNDED_SLOPE}, it
has no spurious mode on the finest mesh, and no coarser mesh has β_h below {DIP} × the finest one
(`.worst_beta` is the smallest β_h over the meshes); otherwise erratic, decaying or spurious.
"""
    )
    results: dict[tuple[str, str], list] = {}
    for case in CASES:
        for variant, kwargs in VARIANTS.items():
            out = []
            for n in levels:
                tic = time.perf_counter()
                res = unit_square(case, n, **kwargs)
                wall = time.perf_counter() - tic
                out.append(res)
                print(
                    f"  infsup {case} {variant} n={n}: "
                    f"β={res.beta:.3g} spurious={res.n_spurious} ({wall:.1f} s)",
                    file=sys.stderr,
                    flush=True,
                )
            results[case, variant] = out
    rows = []
    for case in CASES:
        for i, n in enumerate(levels):
            spin = results[case, "spin"][i]
            lam = spin.eigenvalues
            nxt = lam[spin.n_spurious + 1] if len(lam) > spin.n_spurious + 1 else float("nan")
            row = [LABELS[case], n, spin.n_velocity, spin.n_pressure]
            row += [spin.n_spurious, spin.beta, float(np.sqrt(nxt))]
            for variant in ("enclosed", "jittered"):
                other = results[case, variant][i]
                row += [other.n_spurious, other.beta]
            rows.append(row)
    h = 1.0 / np.asarray(levels, float)
    summary = {}
    for case in CASES:
        entry = {}
        for variant in VARIANTS:
            prefix = "" if variant == "spin" else variant + "."
            res = results[case, variant]
            beta = np.array([r.beta for r in res])
            entry[prefix + "min_beta"] = float(beta[-1])
            entry[prefix + "beta_rate"] = loglog_slope(h, beta)
            entry[prefix + "spurious_modes"] = int(res[-1].n_spurious)
            entry[prefix + "worst_beta"] = float(beta.min())
        for name in ALIASES.get(case, (case,)):
            for key, value in entry.items():
                report.figure(f"infsup.{name}.{key}", value)
        summary[case] = entry
    report.table(
        ["method", "n", "free velocities", "pressures", "spurious", "β_h", "next β"]
        + ["spurious (enclosed)", "β_h (enclosed)", "spurious (jittered)", "β_h (jittered)"],
        rows,
    )
    headers = ["method", "figure name"]
    for variant in VARIANTS:
        headers += [f"β_h {variant}", "slope", "spurious"]
    table = []
    for c, e in summary.items():
        row = [LABELS[c], "/".join(ALIASES.get(c, (c,)))]
        for variant in VARIANTS:
            prefix = "" if variant == "spin" else variant + "."
            row += [e[prefix + k] for k in ("min_beta", "beta_rate", "spurious_modes")]
        table.append(row)
    report.table(headers, table)

    def verdict(e: dict, prefix: str) -> str:
        slope = e[prefix + "beta_rate"]
        if e[prefix + "spurious_modes"]:
            return f"{e[prefix + 'spurious_modes']} spurious mode(s)"
        if not np.isfinite(slope) or slope >= BOUNDED_SLOPE:
            return "β_h decays"
        if e[prefix + "worst_beta"] < DIP * e[prefix + "min_beta"]:
            return f"erratic: β_h dips to {e[prefix + 'worst_beta']:.2g} on a coarser mesh"
        return "bounded"

    lines = []
    for c, e in summary.items():
        parts = []
        for variant in VARIANTS:
            prefix = "" if variant == "spin" else variant + "."
            parts.append(
                f"{variant}: β_h = {e[prefix + 'min_beta']:.3g}, slope "
                f"{e[prefix + 'beta_rate']:.2f}, {verdict(e, prefix)}"
            )
        lines.append(f"{LABELS[c]} — " + "; ".join(parts))
    stable = [
        LABELS[c]
        for c, e in summary.items()
        if all(verdict(e, "" if v == "spin" else v + ".") == "bounded" for v in VARIANTS)
    ]
    unstable = [LABELS[c] for c in summary if LABELS[c] not in stable]
    # the spin-coating spectra of the node pressures: an isolated smallest eigenvalue?
    gap_lines = []
    for c in ("nem", "nem_scni", "nem_laplace"):
        for variant in ("spin", "jittered"):
            res = results[c, variant][-1]
            lam = res.eigenvalues[res.n_spurious :]
            if len(lam) > 1:
                gap_lines.append(
                    f"{LABELS[c]} ({variant}): smallest β = {np.sqrt(lam[0]):.3g}, next "
                    f"{np.sqrt(lam[1]):.3g} (ratio {np.sqrt(lam[1] / lam[0]):.1f})"
                )
    report.text(
        "What it shows (generated from the numbers above; finest mesh n = "
        f"{levels[-1]}):\n\n"
        + "\n".join(f"- {x}" for x in lines)
        + "\n\n"
        + f"Bounded in all three settings: {', '.join(stable) or 'none'}. "
        + "Not bounded in at least one (decaying β_h or spurious modes): "
        + f"{', '.join(unstable) or 'none'}.\n\n"
        + "Node-pressure spectra (spin coating): "
        + "; ".join(gap_lines)
        + ". A smallest eigenvalue far below the next is one near-spurious pressure mode that "
        "the rest of the spectrum does not share."
    )
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), sharey=True)
    titles = {"spin": "spin-coating BCs", "enclosed": "enclosed", "jittered": "spin BCs, jittered"}
    for ax, variant in zip(axes, VARIANTS, strict=True):
        for case in CASES:
            beta = np.array([r.beta for r in results[case, variant]])
            style = "-o" if case.startswith("nem") else "--s"
            ax.loglog(h, np.where(beta > 0, beta, np.nan), style, label=LABELS[case], ms=4)
        ax.set_xlabel("h (unit square, 1/n)")
        ax.set_title(f"β_h, {titles[variant]}")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("β_h (smallest non-zero)")
    axes[2].legend(fontsize=7, loc="lower right")
    report.plot(
        fig,
        "infsup_beta.png",
        "Inf-sup constant β_h against h (spin-coating BCs on the grid; enclosed; spin-coating BCs "
        "on nodes jittered by ±0.2 h). Flat lines are bounded, lines falling towards small h lock.",
    )
    plt.close(fig)
