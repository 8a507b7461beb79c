"""Spin coating with surface tension (issue 32): the edge bead of a pinned film.

``scenes/edge_bead.toml`` across γ (``verification.capillary_ridge``): the centre against
Emslie–Bonner–Peck, the bead's height, the foot's width w against the lubrication scale
L = (γh/(ρω²r))^{1/3} and the slope of log w against log L over the runs whose edge held (1
where the foot scales with L), and the same run on twice the nodes. NEM only: the others refuse
the semi-implicit surface tension whose steps this film needs (``nem.registry``), and the
explicit capillary limit η h/γ would take some 10⁴ steps here. Test:
``tests/test_edge_bead.py``.

The spun drop: ``scenes/paper_drop_capillary.toml`` (the 60 s paper drop with γ), as it is and
Newtonian (N_p = 0, where EBP's late law h⁻² ≈ 4Kt is exact), on the no-slip plate and on one
that slips with a contact angle (``SPUN_RUNS``): the late slope of h_axis⁻² against 4K, the
front radius against the no-capillarity law R(t) = (V/π)^{1/2}(4Kt)^{1/4}, and the bead
(``capillary_ridge.spun_drop``).
"""

from __future__ import annotations

from verification.capillary_ridge import SAMPLES, edge_bead, spun_drop, width_exponent

#: The edge held if the contact line moved by less than this fraction of the film's radius.
PINNED = 1e-2
MEASURES = ("h_axis_error", "width", "scale", "width_over_scale", "contact_moved")
MEASURES += ("volume_drift", "steps", "wall_s", "nodes")
HEADERS = ["γ [N/m]", "nodes", "largest Δt [s]", "status", "h_axis / EBP − 1"]
HEADERS += ["h_d / h_axis", "bead / h_axis"]
HEADERS += ["w [µm]", "L [µm]", "w / L", "contact moved / R", "volume drift", "steps", "wall [s]"]


#: Nodes of the full γ series (the quick one has 800), and the largest step [s] of the run that
#: measures the step's share (the scene's is 0.5 s).
NODES, SMALL_STEP = 1500, 0.1


def _tag(gamma: float, suffix: str = "") -> str:
    """Figure label of a run: ``g`` and γ (``g0p04``), and what else differs from the series."""
    return "g" + f"{gamma:g}".replace(".", "p") + suffix


#: Labels of the run on twice the nodes and of the run with the smaller step.
FINE = _tag(0.04, f".n{2 * NODES}")
SMALL = _tag(0.08, ".dt" + f"{SMALL_STEP:g}".replace(".", "p"))


#: (label, overrides) of the spun drop's runs. The slip length is of the order of the late
#: film's thickness (tens of µm at 60 s), so slip speeds up the centre's thinning too.
SPUN_RUNS = (
    ("scene", {}),
    ("newtonian", {"suspension.Np": 0.0}),
    (
        "newtonian.slip",
        {"suspension.Np": 0.0, "contact.slip_length": 2e-5, "contact.angle": 30.0},
    ),
)
SPUN_HEADERS = ["run", "status", "late slope of h⁻² / 4K", "its spread", "/ slip law"]
SPUN_MEASURES = ("late_slope_over_4K", "late_slope_spread", "late_slope_over_slip_law")
SPUN_MEASURES += ("front_moved", "bead_over_h_axis")
SPUN_MEASURES += ("bead_r_over_front", "volume_drift", "steps", "wall_s")


def spun(report) -> None:
    """The spun drop's table (module doc)."""
    over = {"time.end": 10.0} if report.quick else {}
    runs = [(label, spun_drop({**over, **extra})) for label, extra in SPUN_RUNS]
    times = runs[0][1]["t"]
    report.text(
        "The spun drop: `scenes/paper_drop_capillary.toml` (γ = 0.04 N/m, no-slip plate), as "
        "it is, Newtonian, and Newtonian on a plate with Navier slip λ = 20 µm and θ_s = 30° "
        "(module doc of verification.study_edge_bead). The front is r_contact against "
        "R(t) = (V/π)^{1/2}(4Kt)^{1/4} at t = " + ", ".join(f"{t:.3g}" for t in times) + " s; "
        "the bead is the top surface's highest point at the end. "
        "'/ slip law': the late slope against the slip-corrected EBP law, dh/dt = "
        "−2Kh³(1 + 3λ/h) (nem.exact_solutions.slip_film_coordinate; against 4K without slip)."
    )
    headers = SPUN_HEADERS + [f"front / R(t), t = {t:.3g} s" for t in times]
    headers += ["front moved", "bead / h_axis", "bead r / front", "volume drift", "steps"]
    headers += ["wall [s]"]
    rows = []
    for label, r in runs:
        for name in SPUN_MEASURES:
            report.figure(f"edge_bead.spun.{label}.{name}", r[name])
        for f, value in zip(SAMPLES, r["front_over_law"], strict=True):
            report.figure(f"edge_bead.spun.{label}.front_over_law_t{f:.2f}", value)
        rows.append(
            [label, r["status"], *(r[k] for k in SPUN_MEASURES[:3])]
            + r["front_over_law"]
            + [r[k] for k in SPUN_MEASURES[3:]]
        )
        if r["reason"]:
            report.text(f"{label}: {r['reason']}.")
    report.table(headers, rows)


def _runs(quick: bool) -> list[tuple[str, float, dict]]:
    """(figure label, γ, result) of each run: the γ series, then (full mode) ``FINE``, ``SMALL``."""
    gammas = (0.04, 0.16) if quick else (0.01, 0.04, 0.08, 0.16)
    nodes = 800 if quick else NODES
    runs = [(_tag(g), g, edge_bead({"fluid.surface_tension": g, "geometry.nodes": nodes}))
            for g in gammas]  # fmt: skip
    if not quick:
        runs.append((FINE, 0.04, edge_bead({"geometry.nodes": 2 * nodes})))
        small = edge_bead(
            {"fluid.surface_tension": 0.08, "geometry.nodes": nodes, "time.dt": SMALL_STEP}
        )
        runs.append((SMALL, 0.08, small))
    return runs


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    report.section("Capillarity: spin coating with surface tension, the edge bead (issue 32)")
    runs = _runs(report.quick)
    first = runs[0][2]
    report.text(
        "A uniform film on a plate whose edge holds it (`scenes/edge_bead.toml`, "
        f"t_end = {first['t_end']:g} s), NEM with the scene's defaults, γ varied. w: the foot's "
        "width from the dip (the film's lowest point inside the bead, at r_d with thickness h_d) "
        "to where the film is 2 h_d thick; L = (γ h_d/(ρω² r_d))^{1/3} (module doc of "
        "verification.capillary_ridge). The centre's h_axis is against EBP's h(t_end)."
    )
    rows, pinned = [], []
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for label, gamma, r in runs:
        for name in MEASURES:
            report.figure(f"edge_bead.{label}.{name}", r[name])
        report.figure(f"edge_bead.{label}.dip_over_h_axis", r["dip_h"] / r["h_axis"])
        report.figure(f"edge_bead.{label}.bead_over_h_axis", r["bead_h"] / r["h_axis"])
        rows.append(
            [gamma, r["nodes"], r["dt_max"], r["status"], r["h_axis_error"]]
            + [r["dip_h"] / r["h_axis"], r["bead_h"] / r["h_axis"]]
            + [1e6 * r["width"], 1e6 * r["scale"]]
            + [r["width_over_scale"], r["contact_moved"], r["volume_drift"], r["steps"]]
            + [r["wall_s"]]
        )
        if label not in (FINE, SMALL) and abs(r["contact_moved"]) < PINNED:
            pinned.append(r)
        x = (r["profile_r"] - r["dip_r"]) / r["scale"]
        text = f"γ = {gamma:g} N/m, {r['nodes']} nodes, Δt ≤ {r['dt_max']:g} s"
        ax.plot(x, r["profile_h"] / r["dip_h"], label=text)
    report.table(HEADERS, rows)
    if len(pinned) > 1:
        report.figure("edge_bead.width_exponent", width_exponent(pinned))
        report.text(
            f"Over the {len(pinned)} runs whose edge held (contact moved < {PINNED:g} R), "
            f"log w against log L has slope {width_exponent(pinned):.3f} (1: the foot scales "
            "with L). A run whose edge did not hold is a front that rolls over the plate, where "
            "the bead is not pinned."
        )
    if not report.quick:
        runs = {label: r for label, _, r in runs}
        coarse, fine = runs[_tag(0.04)], runs[FINE]
        change = fine["width_over_scale"] / coarse["width_over_scale"] - 1.0
        report.figure("edge_bead.resolution.width_over_scale_change", change)
        base, small = runs[_tag(0.08)], runs[SMALL]
        for name in ("h_axis_error", "width_over_scale"):
            report.figure(f"edge_bead.step_share.{name}", small[name] - base[name])
        report.text(
            f"The step's share at γ = 0.08 N/m: with steps up to {SMALL_STEP:g} s instead of "
            f"{base['dt_max']:g} s, h_axis / EBP − 1 goes from {base['h_axis_error']:.3g} to "
            f"{small['h_axis_error']:.3g} and w / L from {base['width_over_scale']:.3g} to "
            f"{small['width_over_scale']:.3g}."
        )
    ax.set_xlabel("(r − r_d) / L")
    ax.set_ylabel("h / h_d")
    ax.set_xlim(-4.0, 8.0)
    ax.set_ylim(0.0, 8.0)
    ax.legend(fontsize=7)
    fig.tight_layout()
    report.plot(
        fig, "edge_bead_profiles.png",
        "The top surface at the end, scaled by the dip's thickness h_d and the lubrication "
        "scale L about the dip r_d: where the foot scales with L the curves collapse.",
    )  # fmt: skip
    plt.close(fig)
    spun(report)
