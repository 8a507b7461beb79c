"""Study 10, the paper's figures: velocity and orientation of the drop at steps 1, 10, 20, 30.

The seed (Cueto et al. 2008, §Numerical results) shows the velocity field (its Fig. 9) and the
orientation ellipses in the r–z plane (Fig. 10) and the r–θ plane (Fig. 11) of the spinning
Gaussian drop at steps 1, 10, 20 and 30, Δt = 0.01 s, and describes two trends:

1. Fig. 10: "CNTs tend to adopt an horizontal orientation in the r − z plane, due to the gradient
   of velocities in this plane, very close to pure shear due to the non-slip boundary
   conditions": near the plate a_rr > a_zz and the principal axis of the r–z block is closer to
   horizontal than to vertical.
2. Fig. 11: "by virtue of the diverging velocity field, CNTs tend to align to the θ direction,
   although the ellipses are not as distorted as those on the r − z plane": a_θθ > a_rr, and the
   r–θ block less anisotropic than the r–z block.

Here the paper drop (scenes/paper_drop.toml) is run with NEM through ``nem.driver.run`` into
``out/paper_drop-nem/`` beside the report folder (the series ``make figures`` renders with the
pyvista scripts in viz/), the figures are drawn from the written VTU files, the trends are
measured as numbers, and the centre height is compared with the FEM Taylor–Hood (P2–P1) baseline
on the same scene. Ellipses: semi-axes along the eigenvectors of the 2×2 block, lengths
proportional to its eigenvalues (a = I/3 is a circle), coloured by the largest eigenvalue λ1 of
the full tensor.

References
----------
Cueto E., Ma A. W. K., Chinesta F., Mackley M. R. (2008), Int. J. Mater. Form. 1, 89–99,
Figs. 9–11. https://doi.org/10.1007/s12289-008-0377-5
"""

from __future__ import annotations

import sys
import time

import numpy as np

from nem import driver
from nem.registry import make_stepper
from nem.scene import load_scene
from verification.orientation_measures import (
    TH,
    R,
    Z,
    block,
    orientation_trends,
    read_step,
    series_files,
)
from verification.report import REPO, repo_relative

SCENE = REPO / "scenes" / "paper_drop.toml"
STEPS = (1, 10, 20, 30)  # the seed's panels (a)-(d)


def _run(scene, solver: str, out_dir):
    tic = time.perf_counter()
    stepper = make_stepper(scene, solver)
    res = driver.run(scene, stepper, out_dir, progress=False)
    elapsed = time.perf_counter() - tic
    print(
        f"  paper_figures {solver}: {res.status} {res.steps_done}/{scene.time.steps} steps in "
        f"{elapsed:.1f} s{'; ' + res.reason if res.reason else ''}",
        file=sys.stderr,
        flush=True,
    )
    return res, stepper, elapsed


def _summary(records: list[dict]) -> dict:
    v0 = records[0]["volume"]
    return {
        "steps_done": int(records[-1]["step"]),
        "h_axis_end": float(records[-1]["h_axis"]),
        "volume_drift": float(records[-1]["volume"] / v0 - 1.0),
        "min_eig_a": float(min(r["min_eig_a"] for r in records)),
        "max_eig_a": float(max(r["max_eig_a"] for r in records)),
        "wall_s": float(sum(r["wall_s"] for r in records[1:])),
        "wall_s_total": float(sum(r["wall_s"] for r in records)),
        "max_speed_end": float(records[-1]["max_speed"]),
    }


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    quick = report.quick
    scene = load_scene(SCENE)
    out_dir = REPO / "out" / "paper_drop-nem"
    fem_steps = 10 if quick else scene.time.steps
    report.section("The paper's figures: the spinning drop at steps 1, 10, 20, 30")
    report.text(__doc__.split("\n\n", 1)[1].split("References")[0])
    report.text(
        f"NEM run written to `{repo_relative(out_dir)}`. FEM P2–P1: {fem_steps} steps"
        + (" (QUICK: fewer steps)." if fem_steps < scene.time.steps else ".")
    )

    res, _, nem_elapsed = _run(scene, "nem", out_dir)
    nem = _summary(res.records)
    nem["status"] = res.status
    for k, v in nem.items():
        report.figure(f"paper_drop.nem.{k}", v)
    report.figure("paper_drop.nem.elapsed_s", nem_elapsed)
    report.figure("paper_drop.nem.n_nodes", int(res.records[0]["n_nodes"]))

    files = series_files(out_dir)
    dt = scene.time.dt
    steps = [s for s in STEPS if s <= res.steps_done]
    fields = {s: read_step(files, s * dt) for s in steps}
    trends = {s: orientation_trends(f["a"], f["boundary"]) for s, f in fields.items()}
    last = steps[-1]
    for k, v in trends[last].items():
        report.figure(f"paper_drop.nem.{k}", v)
    for s in steps:
        report.figure(
            f"paper_drop.nem.step_{s}.max_speed",
            float(np.linalg.norm(fields[s]["velocity"], axis=1).max()),
        )
        report.figure(
            f"paper_drop.nem.step_{s}.a_rr_minus_a_zz_plate", trends[s]["a_rr_minus_a_zz_plate"]
        )
        report.figure(
            f"paper_drop.nem.step_{s}.a_tt_minus_a_rr_surface", trends[s]["a_tt_minus_a_rr_surface"]
        )

    fem_res, fem_stepper, fem_elapsed = _run(
        scene.with_overrides({"time.steps": fem_steps}), "fem-p2p1", None
    )
    fem = _summary(fem_res.records)
    fem["status"] = fem_res.status
    for k, v in fem.items():
        report.figure(f"paper_drop.fem_p2p1.{k}", v)
    report.figure("paper_drop.fem_p2p1.elapsed_s", fem_elapsed)
    fem_snap = fem_stepper.snapshot()
    fem_trends = orientation_trends(
        fem_snap.point_data["orientation"].reshape(-1, 3, 3),
        np.asarray(fem_snap.point_data["boundary"], dtype=int),
    )
    for k, v in fem_trends.items():
        report.figure(f"paper_drop.fem_p2p1.{k}", v)
    common = min(fem["steps_done"], nem["steps_done"])
    h_nem = res.records[common]["h_axis"]
    h_fem = fem_res.records[common]["h_axis"]
    h_diff = h_nem / h_fem - 1.0
    report.figure("paper_drop.h_axis_rel_diff_nem_vs_fem_p2p1", h_diff)
    report.figure("paper_drop.h_axis_compare_step", common)
    if common in trends:
        nem_trends_common = trends[common]
    else:
        f = read_step(files, common * dt)
        nem_trends_common = orientation_trends(f["a"], f["boundary"])

    # -- tables -------------------------------------------------------------------------------
    report.table(
        [
            "run",
            "status",
            "steps",
            "h_axis end [mm]",
            "volume drift",
            "eig a range",
            "wall of the steps [s]",
        ],
        [
            [
                "NEM",
                nem["status"],
                nem["steps_done"],
                nem["h_axis_end"] * 1e3,
                nem["volume_drift"],
                f"[{nem['min_eig_a']:.3g}, {nem['max_eig_a']:.3g}]",
                nem["wall_s"],
            ],
            [
                "FEM P2–P1",
                fem["status"],
                fem["steps_done"],
                fem["h_axis_end"] * 1e3,
                fem["volume_drift"],
                f"[{fem['min_eig_a']:.3g}, {fem['max_eig_a']:.3g}]",
                fem["wall_s"],
            ],
        ],
    )
    names = [
        ("a_rr_minus_a_zz_plate", "mean a_rr − a_zz, plate nodes"),
        ("frac_a_rr_gt_a_zz_plate", "fraction a_rr > a_zz, plate nodes"),
        ("rz_angle_deg_plate", "r–z principal angle from horizontal, plate [°]"),
        ("a_tt_minus_a_rr_surface", "mean a_θθ − a_rr, free-surface nodes"),
        ("frac_a_tt_gt_a_rr_surface", "fraction a_θθ > a_rr, free surface"),
        ("a_tt_minus_a_rr_all", "mean a_θθ − a_rr, all nodes"),
        ("rtheta_angle_deg_surface", "r–θ principal angle from e_r, surface [°]"),
        ("anisotropy_rz", "mean (λ1−λ2)/(λ1+λ2), r–z block"),
        ("anisotropy_rtheta", "mean (λ1−λ2)/(λ1+λ2), r–θ block"),
        ("max_abs_a_rtheta", "max |a_rθ| (0 by symmetry)"),
    ]
    report.table(
        ["measure"] + [f"NEM step {s}" for s in steps] + [f"FEM P2–P1 step {fem['steps_done']}"],
        [[label] + [trends[s][k] for s in steps] + [fem_trends[k]] for k, label in names],
    )

    _plot_velocity(report, plt, fields)
    _plot_ellipses(report, plt, fields, "rz")
    _plot_ellipses(report, plt, fields, "rtheta")
    _plot_history(report, plt, res.records, fem_res.records)
    report.text(
        _verdict(trends[last], last, nem, fem, h_diff, common, nem_trends_common, fem_trends)
    )


def _verdict(t, step, nem, fem, h_diff, common, t_common, fem_t) -> str:
    lines = []
    ok1 = t["a_rr_minus_a_zz_plate"] > 0 and t["rz_angle_deg_plate"] < 45.0
    lines.append(
        f"- Fig. 10 trend (horizontal fibres near the plate): "
        f"{'**reproduced**' if ok1 else '**not reproduced**'} — at step {step} the plate nodes "
        f"have mean a_rr − a_zz = {t['a_rr_minus_a_zz_plate']:.3g} "
        f"({100 * t['frac_a_rr_gt_a_zz_plate']:.0f} % of them with a_rr > a_zz) and their r–z "
        f"principal axis is {t['rz_angle_deg_plate']:.1f}° from horizontal on average."
    )
    ok2 = t["a_tt_minus_a_rr_surface"] > 0
    verdict2 = "**reproduced**" if ok2 else "**not reproduced**"
    lines.append(
        f"- Fig. 11 trend (alignment towards θ): {verdict2}"
        f" — mean a_θθ − a_rr = {t['a_tt_minus_a_rr_surface']:.3g} on the free surface "
        f"({100 * t['frac_a_tt_gt_a_rr_surface']:.0f} % of its nodes with a_θθ > a_rr), "
        f"{t['a_tt_minus_a_rr_all']:.3g} over all nodes."
    )
    ok3 = t["anisotropy_rtheta"] < t["anisotropy_rz"]
    lines.append(
        f"- Fig. 11 vs Fig. 10 (r–θ ellipses less distorted than r–z): "
        f"{'**reproduced**' if ok3 else '**not reproduced**'} — mean block anisotropy "
        f"{t['anisotropy_rtheta']:.3g} (r–θ) vs {t['anisotropy_rz']:.3g} (r–z)."
    )
    phys = nem["min_eig_a"] >= -1e-12 and nem["max_eig_a"] <= 1 + 1e-12  # round-off margin
    lines.append(
        f"- Eigenvalues of a stay {'inside' if phys else '**outside**'} [0, 1] over the NEM run "
        f"([{nem['min_eig_a']:.3g}, {nem['max_eig_a']:.3g}]); volume drift "
        f"{nem['volume_drift']:.2e} (FEM P2–P1: {fem['volume_drift']:.2e}); the NEM steps took "
        f"{nem['wall_s']:.1f} s, the FEM P2–P1 steps {fem['wall_s']:.1f} s "
        f"({fem['steps_done']} steps)."
    )
    lines.append(
        f"- Centre height at step {common}: NEM differs from FEM P2–P1 by {100 * h_diff:+.2f} %; "
        f"plate a_rr − a_zz there: NEM {t_common['a_rr_minus_a_zz_plate']:.3g}, FEM "
        f"{fem_t['a_rr_minus_a_zz_plate']:.3g}."
        if common == fem["steps_done"]
        else f"- Centre height at step {common}: NEM differs from FEM P2–P1 by "
        f"{100 * h_diff:+.2f} %."
    )
    return "\n".join(lines)


# -- plots ------------------------------------------------------------------------------------
def _panels(plt, fields: dict, pad: float):
    """One panel per step, the same r and z limits (mm) on all, true aspect ratio."""
    pts = np.vstack([f["points"] for f in fields.values()]) * 1e3
    fig, axes = plt.subplots(len(fields), 1, figsize=(10, 2.0 * len(fields)), squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        ax.tick_params(labelbottom=i == len(fields) - 1)
        ax.set_xlim(pts[:, 0].min() - pad, pts[:, 0].max() + pad)
        ax.set_ylim(-pad, pts[:, 1].max() + pad)
        ax.set_aspect("equal")
        ax.set_ylabel("z [mm]")
    return fig, axes[:, 0]


def _plot_velocity(report, plt, fields: dict) -> None:
    import matplotlib.tri as mtri

    fig, axes = _panels(plt, fields, 0.05)
    vmax = max(np.linalg.norm(f["velocity"], axis=1).max() for f in fields.values()) * 1e3
    for ax, (step, f) in zip(axes, fields.items(), strict=True):
        p = f["points"] * 1e3
        speed = np.linalg.norm(f["velocity"], axis=1) * 1e3
        tri = mtri.Triangulation(p[:, 0], p[:, 1], f["triangles"])
        tc = ax.tripcolor(tri, speed, shading="gouraud", cmap="viridis", vmin=0, vmax=vmax)
        pick = np.arange(0, len(p), 4)
        v = f["velocity"][pick] * 1e3
        # the fastest arrow is 0.25 mm long on the section's own scale
        ax.quiver(
            p[pick, 0],
            p[pick, 1],
            v[:, 0],
            v[:, 1],
            color="w",
            angles="xy",
            scale_units="xy",
            scale=vmax / 0.25,
            width=0.002,
        )
        ax.set_title(f"step {step}", fontsize=9, loc="left")
    axes[-1].set_xlabel("r [mm]")
    fig.colorbar(tc, ax=list(axes), label="speed [mm/s]", shrink=0.8)
    report.plot(
        fig,
        "paper_drop_velocity.png",
        "Velocity of the paper drop (NEM) at steps 1, 10, 20, 30 (cf. the seed's Fig. 9)",
    )
    plt.close(fig)


def _plot_ellipses(report, plt, fields: dict, plane: str) -> None:
    from matplotlib.collections import EllipseCollection

    j = Z if plane == "rz" else TH
    first = next(iter(fields.values()))["points"]
    spacing = np.sqrt(np.ptp(first[:, 0]) * np.ptp(first[:, 1]) / len(first)) * 1e3
    every = 2
    scale = 1.2 * spacing  # semi-axis of eigenvalue 1 [mm]; I/3 gives radius 0.4 spacing
    fig, axes = _panels(plt, fields, scale)
    for ax, (step, f) in zip(axes, fields.items(), strict=True):
        pick = np.arange(0, len(f["points"]), every)
        p = f["points"][pick] * 1e3
        b = block(f["a"][pick], R, j)
        lam, vec = np.linalg.eigh(b)
        lam = np.maximum(lam, 0.0)  # eigenvalues of a are >= 0; -1e-16 round-off drawn as 0
        angle = np.degrees(np.arctan2(vec[:, 1, 1], vec[:, 0, 1]))
        lam1 = np.linalg.eigvalsh(f["a"][pick])[:, -1]
        ec = EllipseCollection(
            2 * scale * lam[:, 1],
            2 * scale * lam[:, 0],
            angle,
            units="xy",
            offsets=p,
            offset_transform=ax.transData,
            cmap="plasma",
            linewidths=0.2,
            edgecolors="k",
        )
        ec.set_array(lam1)
        ec.set_clim(1 / 3, 1.0)
        ax.add_collection(ec)
        ax.set_title(f"step {step}", fontsize=9, loc="left")
    axes[-1].set_xlabel("r [mm]")
    fig.colorbar(ec, ax=list(axes), label="λ1 of a", shrink=0.8)
    what = (
        "r–z plane (cf. Fig. 10)"
        if plane == "rz"
        else ("r–θ plane drawn in the section: horizontal e_r, vertical e_θ (cf. Fig. 11)")
    )
    report.plot(
        fig,
        f"paper_drop_orientation_{plane}.png",
        f"Orientation ellipses, {what}, steps 1, 10, 20, 30",
    )
    plt.close(fig)


def _plot_history(report, plt, nem_records, fem_records) -> None:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.6))
    for name, recs in (("NEM", nem_records), ("FEM P2–P1", fem_records)):
        t = [r["t"] for r in recs]
        ax1.plot(t, [r["h_axis"] * 1e3 for r in recs], label=name)
        v0 = recs[0]["volume"]
        ax2.plot(t, [r["volume"] / v0 - 1.0 for r in recs], label=name)
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("h_axis [mm]")
    ax1.set_title("Centre height")
    ax1.legend()
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("V / V0 − 1")
    ax2.set_title("Volume drift")
    ax2.legend()
    report.plot(fig, "paper_drop_history.png", "Paper drop: centre height and volume, NEM vs FEM")
    plt.close(fig)
