"""Figures of the impact study: the α-shape family (the seed's Fig. 6), the free surface over
time (Fig. 8), speed and pressure snapshots, β(t), the Reynolds sweep, the decay checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nem.errors import InputError
from nem.geometry import ON_FREE
from nem.geometry.alpha_shape import alpha_shape
from nem.geometry.delaunay import unique_edges
from verification.study_paper_figures import series_files

MM = 1e3  # metres to millimetres


def read_fields(out_dir: Path, t: float) -> dict:
    """Time, points, triangles, speed, pressure and boundary bits of the VTU nearest ``t``."""
    import meshio

    files = series_files(out_dir)
    near = min(files, key=lambda s: abs(s - t))
    m = meshio.read(files[near])
    v = m.point_data["velocity"]
    return {
        "t": near,
        "points": m.points[:, :2],
        "triangles": m.cells_dict["triangle"],
        "speed": np.linalg.norm(v, axis=1),
        "pressure": m.point_data["pressure"],
        "boundary": m.point_data["boundary"].astype(int),
    }


def _domain(ax, points, triangles, edges, colour="0.85") -> None:
    from matplotlib.collections import LineCollection, PolyCollection

    xy = points * MM
    ax.add_collection(PolyCollection(xy[triangles], facecolors=colour, edgecolors="0.6", lw=0.2))
    ax.add_collection(LineCollection(xy[edges], colors="k", linewidths=1.0))
    ax.set_aspect("equal")
    ax.autoscale()


def plot_alpha_family(report, plt, points: np.ndarray, h: float, alphas, t: float) -> list:
    """S_α of one cloud for each α (× the spacing h): kept triangles and boundary; returns the
    kept triangle counts (0 for an empty shape)."""
    fig, axes = plt.subplots(1, len(alphas), figsize=(3.2 * len(alphas), 3.4), layout="constrained")
    counts = []
    for ax, alpha in zip(axes, alphas, strict=True):
        try:
            shape = alpha_shape(points, alpha, h=h)
        except InputError:  # α below every circumradius: S_α is the bare nodes
            shape = None
        ax.plot(points[:, 0] * MM, points[:, 1] * MM, ".", ms=1.2, color="C0")
        if shape is not None:
            _domain(ax, points, shape.triangles, shape.boundary_edges)
        counts.append(0 if shape is None else len(shape.triangles))
        name = "∞" if alpha >= 100 else f"{alpha:g}"
        ax.set_title(f"α = {name} h: {counts[-1]} triangles", fontsize=9)
        ax.set_xlabel("r [mm]")
    axes[0].set_ylabel("z [mm]")
    report.plot(
        fig,
        "impact_alpha_family.png",
        f"The family S_α of the impact cloud at t = {t * 1e3:.3g} ms (the seed's Fig. 6), α in "
        f"units of the initial spacing h = {h * MM:.3g} mm: below the spacing the shape falls "
        "apart, at large α it is the convex hull (it bridges the air over the plate and the "
        "concave neck).",
    )
    plt.close(fig)
    return counts


def plot_free_surface(report, plt, out_dir: Path, times) -> None:
    """The fluid domain and its free surface at several times (the seed's Fig. 8)."""
    fig, axes = plt.subplots(len(times), 1, figsize=(9, 1.6 * len(times)), layout="constrained")
    for ax, t in zip(axes, times, strict=True):
        f = read_fields(out_dir, t)
        _domain(ax, f["points"], f["triangles"], _free_edges(f["triangles"], f["boundary"]))
        ax.set_ylabel(f"t = {f['t'] * 1e3:.3g} ms\nz [mm]", fontsize=8)
        ax.axhline(0.0, color="0.3", lw=2)
    xmax = max(ax.get_xlim()[1] for ax in axes)
    for ax in axes:
        ax.set_xlim(0.0, xmax)
    axes[-1].set_xlabel("r [mm]")
    report.plot(
        fig,
        "impact_free_surface.png",
        "The drop's section and its free surface (black) at several times (the seed's Fig. 8); "
        "grey: the α-shape triangles. Free edges on the plate are air the model traps there.",
    )
    plt.close(fig)


def _free_edges(triangles: np.ndarray, boundary: np.ndarray) -> np.ndarray:
    """Boundary edges of the triangulation whose two nodes carry the free-surface bit."""
    edges, _, inverse = unique_edges(triangles)
    outer = edges[np.bincount(inverse, minlength=len(edges)) == 1]
    return outer[((boundary[outer] & ON_FREE) > 0).all(axis=1)]


def plot_snapshots(report, plt, out_dir: Path, times) -> None:
    """Speed and pressure on the section at several times."""
    fig, axes = plt.subplots(
        len(times),
        2,
        figsize=(12, 1.7 * len(times)),
        layout="constrained",
        squeeze=False,
        sharex=True,
    )
    for row, t in zip(axes, times, strict=True):
        f = read_fields(out_dir, t)
        xy = f["points"] * MM
        for ax, key, label in ((row[0], "speed", "|v| [m/s]"), (row[1], "pressure", "p [Pa]")):
            art = ax.tripcolor(xy[:, 0], xy[:, 1], f["triangles"], f[key], shading="gouraud")
            fig.colorbar(art, ax=ax, label=label, shrink=0.8)
            ax.set_aspect("equal")
            ax.set_title(f"t = {f['t'] * 1e3:.3g} ms", fontsize=8)
    report.plot(
        fig,
        "impact_snapshots.png",
        "Speed (left) and pressure (right) of the impact at several times; the pressure peak "
        "under the drop at contact decays as the lamella forms. Step 0 is the initial condition "
        "(no pressure is computed for it).",
    )
    plt.close(fig)


def plot_history(report, plt, runs) -> None:
    """β(t), volume drift and kinetic energy of impact runs."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6), layout="constrained")
    for run in runs:
        t = run.series("t") * 1e3
        axes[0].plot(t, run.beta, label=run.label)
        v = run.series("volume")
        axes[1].plot(t, v / v[0] - 1.0, label=run.label)
        if "kinetic_energy" in run.records[0]:
            e = run.series("kinetic_energy")
            axes[2].semilogy(t, e / e[0], label=run.label)
    for ax, name in zip(axes, ("β = r_contact / R₀", "V / V₀ − 1", "E_kin / E_kin,0"), strict=True):
        ax.set_xlabel("t [ms]")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    report.plot(
        fig,
        "impact_history.png",
        "Spreading factor, volume drift and kinetic energy of the impact runs.",
    )
    plt.close(fig)


def plot_reynolds(report, plt, sweep, followers: dict) -> None:
    """β_max over Re, log–log, with the Re^{1/5} slope; ``followers``: label → their sweeps."""
    fig, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
    re, b = np.array(sweep.reynolds), np.array(sweep.beta_max)
    ax.loglog(re, b, "o-", label="NEM")
    ax.loglog(re, b[-1] * (re / re[-1]) ** 0.2, "k--", label="∝ Re^{1/5}")
    for label, other in followers.items():
        ax.loglog(other.reynolds, other.beta_max, "s:", label=label)
    for run in [*sweep.runs, *(r for other in followers.values() for r in other.runs)]:
        if run.status != "ok":  # stopped before its β_max: shown, not fitted
            ax.loglog([run.reynolds], [run.beta_max], "rx")
    ax.set_xlabel("Re = ρUR₀/η")
    ax.set_ylabel("β_max")
    ax.legend(title="red ×: stopped early", fontsize=8)
    ax.grid(alpha=0.3, which="both")
    report.plot(fig, "impact_reynolds.png", "β_max against Re (no surface tension).")
    plt.close(fig)


def plot_decay(report, plt, runs, orders) -> None:
    """Amplitude of the pipe mode against exp(−σt), and the Δt sweep's self-differences."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), layout="constrained")
    for label, run in runs:
        s = run.times[1:] * run.exact_rate
        axes[0].semilogy(s, np.abs(run.amplitude[1:] * np.exp(s) - 1.0), label=label)
    axes[0].set_xlabel("σ t")
    axes[0].set_ylabel("|a(t) e^{σt} / a(0) − 1|")
    axes[0].legend(fontsize=8)
    for scheme, steps, diffs, _ in orders:
        axes[1].loglog(steps[:-1], diffs, "o-", label=scheme)
    axes[1].set_xlabel("σ Δt")
    axes[1].set_ylabel("|a_Δt(T) − a_Δt/2(T)|")
    axes[1].legend()
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
    report.plot(
        fig,
        "impact_decay.png",
        "The decaying axial mode of a pipe: relative deviation of the amplitude from the exact "
        "exp(−σt) (left; BDF2) and the time-step sweep (right; successive differences remove "
        "the spatial error).",
    )
    plt.close(fig)
