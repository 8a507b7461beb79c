"""Study 2, patch tests: fields every consistent method must reproduce to round-off.

In axisymmetry a linear velocity field with v_r = 0 on the axis and div v = 0 has the form
v_r = c r, v_z = −2 c z + d: the linear patch (DESIGN §2,
``nem.exact_solutions.linear_patch``) and a rigid translation v_z = d, both exact Stokes
solutions with p constant and no body force. The
planar patches of 2-D codes have no other axisymmetric analogue: a shear v_r = γ z violates
v_r = 0 on the axis, and v_z = c r needs a body force f_z = −η c / r that is singular there. The
quadratic field v_z = c r², v_r = 0, p = p0 with f_z = −4 η c is an exact solution that only a
quadratic velocity space (P2–P1) reproduces; the others show their O(h) H¹ error on it.

Every method runs on the same nodes (the vertices of the structured FEM mesh; the criss-cross
P1–P0 mesh adds one vertex per quad), once regular and once with the interior nodes jittered
(boundary nodes slide along their sides only). Boundary conditions: exact velocity on the plate,
v_r = 0 on the axis, exact traction on the top and the lateral side.
"""

from __future__ import annotations

import sys

import numpy as np

from nem.exact_solutions import ExactSolution, linear_patch
from verification.methods import METHODS, Problem, solve

R, H = 2.0, 1.0
BC = {"plate": "dirichlet", "axis": "symmetry", "top": "traction", "lateral": "traction"}
# A relative error below this is round-off: the systems have condition numbers ~1e6–1e8 at these
# sizes, so 1e-8 leaves two decades of headroom over eps·κ without hiding an O(h) defect.
PASS_TOL = 1e-8
JITTER = 0.2  # × the smaller grid spacing: keeps every triangle (also criss-cross) valid
SEED = 20240601


def translation(d: float = 1.0, p0: float = 0.7, eta: float = 1.0) -> ExactSolution:
    """Rigid translation v = (0, d), p = p0: exact with no body force."""
    zero = np.zeros_like
    return ExactSolution(
        velocity=lambda r, z: (zero(r), np.full_like(r, d)),
        gradient=lambda r, z: (zero(r), zero(r), zero(r), zero(r)),
        pressure=lambda r, z: np.full_like(r, p0),
        eta=eta,
    )


def quadratic(c: float = 1.0, p0: float = 0.5, eta: float = 1.0) -> tuple[ExactSolution, object]:
    """v_r = 0, v_z = c r², p = p0 with the body force f = (0, −4 η c)."""
    zero = np.zeros_like
    ex = ExactSolution(
        velocity=lambda r, z: (zero(r), c * r**2 + zero(z)),
        gradient=lambda r, z: (zero(r), zero(r), 2.0 * c * r + zero(z), zero(r)),
        pressure=lambda r, z: np.full_like(r, p0),
        eta=eta,
    )
    return ex, lambda r, z: (zero(r), np.full_like(r, -4.0 * eta * c))


def jitter(nz: int, *, amplitude: float = JITTER, seed: int = SEED):
    """A ``distort`` for ``methods.solve``: move interior nodes, slide boundary nodes along sides.

    Works on any vertex set of the [0, R] × [0, H] grid with nz layers (also criss-cross centres).
    """
    nr = max(1, round(nz * R / H))
    step = amplitude * min(R / nr, H / nz)

    def distort(p: np.ndarray) -> np.ndarray:
        rng = np.random.default_rng(seed)
        d = rng.uniform(-step, step, size=p.shape)
        tol = 1e-9 * H
        on_r = (p[:, 0] <= tol) | (p[:, 0] >= R - tol)  # axis or lateral side: keep r
        on_z = (p[:, 1] <= tol) | (p[:, 1] >= H - tol)  # plate or top: keep z
        d[on_r, 0] = 0.0
        d[on_z, 1] = 0.0
        return p + d

    return distort


def _cases(nz_list):
    quad, f_quad = quadratic()
    patches = {
        "linear": (linear_patch(1.0, 0.3, 1.0), None),
        "translation": (translation(), None),
        "quadratic": (quad, f_quad),
    }
    for pname, (ex, f) in patches.items():
        problem = Problem(f"patch_{pname}", R, H, ex, BC, body_force=f)
        for nz in nz_list:
            for nodes, distort in (("regular", None), ("jittered", jitter(nz))):
                yield pname, problem, nz, nodes, distort


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nz_list = (3, 5) if report.quick else (3, 5, 8)
    rows, res = [], {}
    for pname, problem, nz, nodes, distort in _cases(nz_list):
        for method in METHODS:
            out = solve(method, problem, nz, distort=distort)
            vmax = max(out["velocity_l2"], out["velocity_h1"])
            res.setdefault((pname, method), []).append((nz, nodes, vmax, out))
            rows.append(
                [pname, nodes, nz, method, out["velocity_l2"], out["velocity_h1"],
                 out["pressure_l2"], out["status"]]
            )  # fmt: skip
            print(
                f"  patch {pname:11s} {nodes:8s} nz={nz} {method:14s} v={vmax:.2e} "
                f"p={out['pressure_l2']:.2e} {out['status']}",
                file=sys.stderr,
                flush=True,
            )

    report.section("Patch tests (study 2)")
    report.text(__doc__.split("\n\n", 1)[1])
    report.text(
        f"Grids: nz ∈ {list(nz_list)} layers on [0, {R:g}] × [0, {H:g}] (nr = 2 nz), regular "
        f"and jittered by up to {JITTER:g} of the spacing (seed {SEED}). Errors are relative "
        "(L² and axisymmetric H¹ seminorm of the velocity, L² of the pressure; the H¹ norm of a "
        "translation is 0, so its H¹ error is absolute). Pass: velocity error < "
        f"{PASS_TOL:g}."
    )
    summary, verdicts = [], []
    for method in METHODS:
        lin = res[("linear", method)] + res[("translation", method)]
        vmax = max(x[2] for x in lin)
        pmax = max(x[3]["pressure_l2"] for x in lin)
        statuses = sorted({x[3]["status"] for x in lin})
        quad = res[("quadratic", method)]
        qmax = max(x[2] for x in quad)
        passed = bool(vmax < PASS_TOL)
        report.figure(f"patch.{method}.max_error", vmax)
        report.figure(f"patch.{method}.pressure_max_error", pmax)
        report.figure(f"patch.{method}.passed", passed)
        report.figure(f"patch.{method}.status", ",".join(statuses))
        report.figure(f"patch.quadratic.{method}.max_error", qmax)
        summary.append([method, vmax, pmax, "yes" if passed else "NO", ",".join(statuses), qmax])
        worst = max(lin, key=lambda x: x[2])
        if not passed:
            verdicts.append(
                f"- **{method} fails the linear patch test**: velocity error {vmax:.2e} "
                f"(worst: {worst[1]} nodes, nz = {worst[0]})."
            )
        if pmax >= PASS_TOL:
            wp = max(lin, key=lambda x: x[3]["pressure_l2"])
            verdicts.append(
                f"- {method}: the constant pressure is not reproduced, relative pressure error "
                f"up to {pmax:.2e} ({wp[1]} nodes, nz = {wp[0]}, status {wp[3]['status']})."
            )
        if statuses != ["ok"]:
            verdicts.append(f"- {method}: solver status {', '.join(statuses)} on some patch grids.")
        if qmax < PASS_TOL:
            verdicts.append(f"- {method} reproduces the quadratic field ({qmax:.1e}).")
    report.table(
        ["method", "linear+translation max vel. error", "max pressure error", "passes",
         "status", "quadratic max vel. error"],
        summary,
    )  # fmt: skip
    report.text(
        "What the numbers say:\n"
        + ("\n".join(verdicts) if verdicts else "- every method passes every patch test.")
    )
    report.text("<details><summary>All patch cases</summary>\n")
    report.table(["patch", "nodes", "nz", "method", "vel. L²", "vel. H¹", "p L²", "status"], rows)
    report.text("</details>")

    fig, ax = plt.subplots(figsize=(8, 3.6))
    x = np.arange(len(METHODS))
    floor = 1e-17  # log axis: an exact zero is drawn at the floor
    for k, (pname, marker) in enumerate(
        (("linear", "o"), ("translation", "s"), ("quadratic", "^"))
    ):
        for nodes, fill in (("regular", "full"), ("jittered", "none")):
            vals = [
                max([c[2] for c in res[(pname, m)] if c[1] == nodes] + [floor]) for m in METHODS
            ]
            ax.semilogy(
                x + 0.12 * (k - 1), vals, marker, fillstyle=fill, ls="",
                label=f"{pname}, {nodes}",
            )  # fmt: skip
    ax.axhline(PASS_TOL, color="k", lw=0.8, ls="--", label=f"pass < {PASS_TOL:g}")
    ax.set_xticks(x, METHODS, rotation=30, ha="right")
    ax.set_ylabel("max relative velocity error")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3, which="both")
    report.plot(
        fig,
        "patch_errors.png",
        "Patch tests: largest relative velocity error (L² or H¹) per method and field; "
        "open symbols are jittered nodes.",
    )
    plt.close(fig)
