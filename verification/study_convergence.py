"""Study 4, h-refinement: observed convergence rates of every method on exact solutions.

Problems (stationary, ``verification.methods.solve``, the same nodes for NEM and FEM):

- ``manufactured``: the sympy-derived solution of ``verification.manufactured`` with N_p = 7 and
  a fixed, spatially varying orientation a(r, z), body force f = −div σ, on [0, 1]²;
- ``manufactured_np0``: the same velocity and pressure with N_p = 0 (its own body force): a
  control that separates the fibre term (a interpolated from the nodes) from the rest;
- ``flat_film``: the Emslie–Bonner–Peck film (h = 1 mm, R = 2 mm, the flat_film scene's fluid);
- ``quadratic``: v_z = r², v_r = 0, p = const, f_z = −4 (exact for P2–P1, see the patch study).

Boundary conditions: exact velocity on the plate, v_r = 0 on the axis, exact traction (with the
fibre term) on the top and the lateral side. Rates are least-squares slopes of log(error) against
log(h) over all levels. Expected (optimal) rates for smooth solutions: P1 velocity spaces (NEM
Sibson/Laplace, P1–P0) 2 in L², 1 in H¹, 1 for a piecewise-constant / nodal pressure in L²;
P2–P1 3, 2, 2.

Every error is measured by ``verification.norms`` (one quadrature for every method, each
method's fields where they are defined: NEM's node pressure is constant on the median-dual cells
with SCNI and the seed's eq. 23 average with Gauss integration), and measured a second time with
a higher degree (the quadrature check below).
"""

from __future__ import annotations

import sys
from functools import cache

import numpy as np

from nem import exact_solutions as nem_exact
from nem.exact_solutions import ExactSolution
from verification import norms
from verification.fits import loglog_slope
from verification.methods import METHODS, Problem, solve

BC = {"plate": "dirichlet", "axis": "symmetry", "top": "traction", "lateral": "traction"}
NORMS = ("velocity_l2", "velocity_h1", "pressure_l2")
EXPECTED = {  # optimal rates (velocity L², velocity H¹, pressure L²)
    "nem": (2, 1, 1),
    "nem_scni": (2, 1, 1),
    "nem_gauss": (2, 1, 1),
    "nem_laplace": (2, 1, 1),
    "fem_p1p0": (2, 1, 1),
    "fem_p1p0_stab": (2, 1, 1),
    "fem_p2p1": (3, 2, 2),
}
PROBLEMS = ("manufactured", "manufactured_np0", "flat_film", "quadratic")
PROBLEMS_QUICK = ("manufactured", "flat_film")
MARGIN = 0.25  # an observed rate this far below the expected one is reported as a miss
FIBRE_RATE_LOSS = 0.5  # a velocity L² rate lost to the fibre term beyond this is reported
#: The quadrature check: every error measured again with this rule (``norms.errors``); a higher
#: degree on the same cells (subdividing them too is tested in tests/test_norms.py: 4× the cost).
CHECK = {"degree": norms.DEGREE + 4, "subdivisions": 1}
# Relative errors below this are round-off (the patch study's pass threshold, study_patch.PASS_TOL):
# the quadrature check skips their digits, which are noise.
ROUND_OFF = 1e-8
# The flat_film scene's fluid (scenes/flat_film.toml): η = 10 Pa s, ρ = 1150 kg/m³, 2000 rpm.
FILM = {"h": 1.0e-3, "R": 2.0e-3, "eta": 10.0, "density": 1150.0, "omega": 2000 * np.pi / 30}


def levels(quick: bool) -> tuple[int, ...]:
    """Layer counts nz of the refinement (h = H / nz)."""
    return (4, 8, 16) if quick else (4, 8, 16, 32)


@cache
def problem(name: str) -> Problem:
    """The named stationary problem (cached: the manufactured one runs sympy once)."""
    if name in ("manufactured", "manufactured_np0"):
        from verification.manufactured import manufactured

        m = manufactured(7.0 if name == "manufactured" else 0.0)
        return Problem(
            name, 1.0, 1.0, m.exact, BC, body_force=m.body_force, Np=m.Np, orientation=m.orientation
        )
    if name == "flat_film":
        f = FILM
        ex = nem_exact.flat_film(f["h"], eta=f["eta"], density=f["density"], omega=f["omega"])
        k = f["density"] * f["omega"] ** 2
        return Problem(
            name, f["R"], f["h"], ex, BC, body_force=lambda r, z: (k * r, np.zeros_like(r))
        )
    if name == "quadratic":
        zero = np.zeros_like
        ex = ExactSolution(
            velocity=lambda r, z: (zero(r), r**2 + zero(z)),
            gradient=lambda r, z: (zero(r), zero(r), 2.0 * r + zero(z), zero(r)),
            pressure=lambda r, z: np.full_like(r, 0.5),
            eta=1.0,
        )
        return Problem(
            name, 1.0, 1.0, ex, BC, body_force=lambda r, z: (zero(r), np.full_like(r, -4.0))
        )
    raise ValueError(f"problem {name!r} is not known")


@cache
def case(name: str, method: str, nz: int) -> dict:
    """One solve (cached so that the work–precision study reuses it in the same run).

    Its errors by ``norms.errors`` and, under ``"check"``, by the rule ``CHECK``.
    """
    out = solve(method, problem(name), nz, check=CHECK)
    print(
        f"  convergence {name:16s} {method:14s} nz={nz:3d} u_L2={out['velocity_l2']:.2e} "
        f"u_H1={out['velocity_h1']:.2e} p_L2={out['pressure_l2']:.2e} {out['status']} "
        f"{out['wall_s']:.2f} s",
        file=sys.stderr,
        flush=True,
    )
    return out


def slope(h, err) -> float:
    """Least-squares slope of log(err) against log(h); nan if any error is not positive."""
    err = np.asarray(err, float)
    if len(err) < 2 or not np.all(np.isfinite(err)) or np.any(err <= 0):
        return float("nan")
    return loglog_slope(h, err)


def rates(name: str, method: str, nz_list) -> dict:
    """Errors per level and the fitted rate of each norm."""
    cases = [case(name, method, nz) for nz in nz_list]
    h = [c["h"] for c in cases]
    out = {"h": h, "nz": list(nz_list), "cases": cases}
    out["status"] = sorted({c["status"] for c in cases})
    for key in NORMS:
        out[key] = [c[key] for c in cases]
        out[f"{key}_rate"] = slope(h, out[key])
        out[f"{key}_check"] = [c["check"][key] for c in cases]
        out[f"{key}_rate_check"] = slope(h, out[f"{key}_check"])
    return out


def quadrature_check(results: dict) -> tuple[dict[tuple[str, str], float], list[str]]:
    """Largest relative change under ``CHECK`` per (nem | fem, norm), and the printed values it
    changes.

    ``results``: (problem, method) -> ``rates(...)``. Errors are compared as printed (``.2e``),
    rates as printed (``.2f``); a norm whose errors are all round-off (< ``ROUND_OFF``) is skipped.
    """
    largest = {(family, key): 0.0 for family in ("nem", "fem") for key in NORMS}
    changed = []
    for (name, method), res in results.items():
        family = method.split("_")[0]
        for key in NORMS:
            pairs = list(zip(res["nz"], res[key], res[f"{key}_check"], strict=True))
            if all(max(a, b) < ROUND_OFF for _, a, b in pairs):
                continue
            for nz, a, b in pairs:
                if np.isfinite(a) and np.isfinite(b) and a != 0.0:
                    largest[family, key] = max(largest[family, key], abs(b / a - 1.0))
                if f"{a:.2e}" != f"{b:.2e}":
                    changed.append(f"{name}/{method} {key} nz={nz}: {a:.2e} → {b:.2e}")
            a, b = res[f"{key}_rate"], res[f"{key}_rate_check"]
            if f"{a:.2f}" != f"{b:.2f}":
                changed.append(f"{name}/{method} {key} rate: {a:.2f} → {b:.2f}")
    return largest, changed


def rule_text(degree: int, subdivisions: int) -> str:
    """'degree 13' or 'degree 9 on cells split in 4'."""
    return f"degree {degree}" + (
        f" on cells split in {subdivisions**2}" if subdivisions > 1 else " on the cells"
    )


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nz_list = levels(report.quick)
    report.section("Convergence under h-refinement (study 4)")
    report.text(__doc__.split("\n\n", 1)[1])
    from verification.manufactured import manufactured

    fm = manufactured().formulas
    report.text(
        f"Manufactured fields: v_r = {fm['v_r']}, v_z = {fm['v_z']}, p = {fm['p']}; "
        f"a = (1 − s) I/3 + s n⊗n, n = (cos φ, 0, sin φ), s = {fm['s']}, φ = {fm['phi']}. "
        f"Levels nz = {list(nz_list)} (nr = nz R / H)."
    )
    results = {}
    names = PROBLEMS_QUICK if report.quick else PROBLEMS
    if report.quick:
        report.text(
            f"QUICK run: problems {', '.join(names)} only (the full run adds "
            f"{', '.join(p for p in PROBLEMS if p not in names)})."
        )
    for name in names:
        prefix = "convergence." if name == "manufactured" else f"convergence.{name}."
        rows, misses = [], []
        for method in METHODS:
            res = rates(name, method, nz_list)
            results[(name, method)] = res
            for key in NORMS:
                report.figure(f"{prefix}{method}.{key}_rate", res[f"{key}_rate"])
                report.figure(f"{prefix}{method}.{key}_finest", res[key][-1])
            report.figure(f"{prefix}{method}.status", ",".join(res["status"]))
            exp = EXPECTED[method]
            rows.append(
                [method]
                + [
                    f"{res[k][-1]:.2e} ({res[f'{k}_rate']:.2f} / {e})"
                    for k, e in zip(NORMS, exp, strict=True)
                ]
                + [",".join(res["status"])]
            )
            if name == "quadratic" and method == "fem_p2p1":
                continue  # exact: errors are round-off, a rate means nothing
            for key, e in zip(NORMS, exp, strict=True):
                got = res[f"{key}_rate"]
                if not np.isfinite(got) or got < e - MARGIN:
                    misses.append(
                        f"- {method}: {key.replace('_', ' ')} rate {got:.2f}, expected {e} "
                        f"(errors {', '.join(f'{x:.2e}' for x in res[key])})."
                    )
        report.text(f"**{name}** — finest error (observed rate / expected):")
        report.table(["method", "velocity L²", "velocity H¹", "pressure L²", "status"], rows)
        if name == "quadratic":
            q = results[(name, "fem_p2p1")]
            report.text(
                f"P2–P1 reproduces the quadratic field: largest velocity error "
                f"{max(q['velocity_l2'] + q['velocity_h1']):.1e}."
            )
        report.text(
            "Rates that miss the expected ones by more than "
            f"{MARGIN:g}:\n" + ("\n".join(misses) if misses else "- none.")
        )
        fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
        for ax, key in zip(axes, NORMS, strict=True):
            for method in METHODS:
                res = results[(name, method)]
                err = np.asarray(res[key], float)
                ok = np.isfinite(err) & (err > 0)
                ax.loglog(
                    np.asarray(res["h"])[ok], err[ok], "o-", ms=3,
                    label=f"{method} ({res[f'{key}_rate']:.2f})",
                )  # fmt: skip
            ax.set_title(key.replace("_", " "))
            ax.set_xlabel("h")
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=6)
        axes[0].set_ylabel("relative error")
        report.plot(
            fig,
            f"convergence_{name}.png",
            f"h-refinement on {name}: relative errors, observed rates in the legend ",
        )
        plt.close(fig)

    largest, changed = quadrature_check(results)
    for (family, key), value in largest.items():
        report.figure(f"convergence.quadrature_check.{family}.{key}_max_change", value)
    report.figure("convergence.quadrature_check.printed_values_changed", len(changed))
    report.text(
        f"Quadrature check: every error above measured again with "
        f"{rule_text(CHECK['degree'], CHECK['subdivisions'])} instead of "
        f"{rule_text(norms.DEGREE, 1)}. Largest relative change, "
        + "; ".join(
            f"{family.upper()}: "
            + ", ".join(f"{k.replace('_', ' ')} {largest[family, k]:.1e}" for k in NORMS)
            for family in ("nem", "fem")
        )
        + ". Printed values (errors .2e, rates .2f) that change: "
        + (f"{len(changed)} —\n" + "\n".join(f"- {c}" for c in changed) if changed else "none.")
    )
    report.text(
        "Why NEM errors move and FEM errors do not: FEM integrands are polynomials on the "
        "elements (but for the hoop term at elements touching the axis with one vertex). The "
        "natural-neighbour fields are rational and change form on every circumcircle arc, which "
        "crosses the cells: Sibson gradients are continuous there with a kink, Laplace gradients "
        "and the eq. 23 pressure (nem_gauss) jump, so a fixed rule on triangles converges only "
        "algebraically for them, and a change listed above is the size of the quadrature "
        "uncertainty of that error (SCNI node pressures are constant on the cells: their error "
        "integrand is smooth there)."
    )

    # What the control problem says about the fibre term.
    notes = []
    for method in METHODS if "manufactured_np0" in names else ():
        a, b = results[("manufactured", method)], results[("manufactured_np0", method)]
        ra, rb = a["velocity_l2_rate"], b["velocity_l2_rate"]
        if np.isfinite(ra) and np.isfinite(rb) and rb - ra > FIBRE_RATE_LOSS:
            notes.append(
                f"- {method}: velocity L² rate {ra:.2f} with N_p = 7 against {rb:.2f} with "
                "N_p = 0 on the same fields: the fibre term (a interpolated linearly from the "
                "nodes, an O(h²) error in the viscosity tensor) caps the rate."
            )
    if "manufactured_np0" in names:
        report.text(
            "Fibre term (N_p = 7 vs the N_p = 0 control):\n"
            + (
                "\n".join(notes)
                if notes
                else f"- no method loses more than {FIBRE_RATE_LOSS:g} in rate to it."
            )
        )
