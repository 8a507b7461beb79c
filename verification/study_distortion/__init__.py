"""Study 6: mesh distortion — the same node sets distorted progressively, and the paper drop.

(a) shear and (b) jitter of the flat-film rectangle: every method solves the flat-film problem
(exact solution, ``verification.methods``) on the distorted nodes; FEM keeps its connectivity (the
mesh is distorted), NEM re-triangulates (Delaunay / α-shape of the same nodes).
(c) the nodes of an actual NEM paper-drop run at later steps: a smooth non-polynomial Stokes
field (``verification.study_distortion.drop_nodes``) is imposed on them as a manufactured
solution, and NEM and the PFEM pairs (P2–P1, MINI) on the α-shape triangles of the same nodes
are measured against it.
(d) the paper drop itself with NEM and ALE FEM: mesh quality over time, failure, volume drift.
(e) the stretched film: a thin film's cloud with columns many layer spacings apart, NEM and
P2–P1 on the same triangles, Euclidean and in the cloud's spacing
(``verification.study_distortion.stretched``).
"""

from __future__ import annotations

import numpy as np

from verification.methods import METHODS
from verification.study_distortion.paper_drop import paper_drop
from verification.study_distortion.problem import H, R, jitter, shear
from verification.study_distortion.stretched import stretched
from verification.study_distortion.sweeps import sweep


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nz = 4 if report.quick else 8
    shears = (0.0, 0.5, 0.9) if report.quick else (0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 0.95)
    jitters = (0.0, 0.2, 0.4) if report.quick else (0.0, 0.1, 0.2, 0.3, 0.4, 0.45)
    methods = METHODS
    h = H / nz
    report.section("Mesh distortion")
    report.text(
        f"""
The flat-film problem of `verification.methods` (R = {R:g} m, H = {H:g} m, exact solution, no slip
on the plate, symmetry on the axis, exact traction on top and side, body force ρω²r) on nz = {nz}
layers, nodes distorted progressively. FEM keeps the connectivity of its undistorted mesh
(structured, criss-cross for plain P1–P0), so its elements distort; NEM gets the same vertices and
re-triangulates them (Delaunay / α-shape). Errors are relative velocity L2 (and H1) errors against
the exact solution; `error_growth` = error at the largest distortion / undistorted error.

**(a) shear** r' = r + γ (z/H) R sin(π r/R)/π (sides stay in place; ∂r'/∂r ≥ 1 − γ, so the map
stays invertible for γ < 1 while the cells near (R, H) are squeezed by 1 − γ), γ ∈ {shears}.
"""
    )
    sh = sweep(report, "shear", shears, shear, nz, methods)
    report.text(
        f"**(b) jitter**: interior nodes moved by a uniform offset in [−a h, a h]² (h = H/nz, "
        f"seed 1), a ∈ {jitters}."
    )
    ji = sweep(report, "jitter", jitters, lambda a: jitter(a, h), nz, methods)
    lines = []
    for kind, data, amps in (("shear", sh, shears), ("jitter", ji, jitters)):
        s = data["summary"]
        best = min(
            s, key=lambda m: s[m]["error_growth"] if np.isfinite(s[m]["error_growth"]) else 1e9
        )
        worst = max(
            s, key=lambda m: s[m]["error_growth"] if np.isfinite(s[m]["error_growth"]) else 1e9
        )
        qs = data["quality"][-1]
        lines.append(
            f"{kind} up to {amps[-1]}: error growth from {s[best]['error_growth']:.3g} ({best}) "
            f"to {s[worst]['error_growth']:.3g} ({worst}); at the largest amplitude the "
            f"structured FEM mesh has min angle {qs[0]:.1f}° ({qs[1]} inverted), the NEM Delaunay "
            f"triangulation {qs[4]:.1f}°. Most accurate at the largest amplitude: "
            + min(s, key=lambda m: s[m]["error_max"] if np.isfinite(s[m]["error_max"]) else 1e9)
            + "."
        )
        p0 = {m: data["errors"][m][0]["pressure_l2"] for m in methods if m.startswith("nem")}
        p1 = {m: data["errors"][m][-1]["pressure_l2"] for m in methods if m.startswith("nem")}
        lines.append(
            f"{kind}: NEM relative pressure L2 error undistorted → largest amplitude: "
            + ", ".join(f"{m} {p0[m]:.3g} → {p1[m]:.3g}" for m in p0)
            + " (compare the inf-sup study: on the regular grid the node pressure has a "
            "near-spurious mode)."
        )
    report.text("What it shows:\n\n" + "\n".join(f"- {x}" for x in lines))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, (kind, data, amps) in zip(
        axes, (("shear γ", sh, shears), ("jitter a (× h)", ji, jitters)), strict=True
    ):
        for m in methods:
            v = [r["velocity_l2"] for r in data["errors"][m]]
            ax.semilogy(amps, v, "-o" if m.startswith("nem") else "--s", label=m, ms=4)
        ax.set_xlabel(kind)
        ax.set_ylabel("relative velocity L2 error")
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=7)
    report.plot(
        fig, "distortion_error.png", "Velocity error against distortion amplitude (flat film)."
    )
    plt.close(fig)
    paper_drop(report, report.quick)
    stretched(report, report.quick)
