"""Study 1, completeness: do Sibson and Laplace shape functions reproduce constants and linears?

For every interpolant × node cloud the shape functions are evaluated at random points inside the
domain (a few per triangle), at the midpoints of every edge (interior edges are the co-circular
degeneracy of regular grids, boundary edges the closed-form limit) and at the nodes, and these
identities are measured (max over the points, dimensionless):

- partition of unity            |Σ φ_I − 1|  and  |Σ ∇φ_I| · ℓ_j
- linear reproduction, values   |Σ φ_I x_I − x| / ℓ_k
- linear reproduction, gradient |Σ ∂_j φ_I x_{I,k} − δ_jk| · ℓ_j / ℓ_k
- Kronecker delta at the nodes  |φ_I(x_J) − δ_IJ|

with ℓ the extent of the cloud in r and z (the errors are those of the affinely normalised cloud,
so the stretched 30:1 cloud is measured on the same footing as the others). The evaluation speed
(points per second, the interior points only) is timed beside the errors.

References
----------
N. Sukumar, B. Moran, A. Y. Semenov, V. V. Belikov, Int. J. Numer. Meth. Engng 50 (2001) 1-27.
E. Cueto, M. Doblaré, L. Gracia, Int. J. Numer. Meth. Engng 49 (2000) 519-546.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from nem.geometry.alpha_shape import alpha_shape
from nem.geometry.delaunay import nodal_spacing, unique_edges
from nem.interp import laplace, sibson
from nem.layout import initial_nodes
from nem.scene import load_scene

INTERPOLANTS = {"sibson": sibson, "laplace": laplace}
CLOUDS = ("random", "jittered", "regular", "stretched", "lshape", "drop")
IDENTITIES = ("pu", "pu_grad", "lin_value", "lin_grad", "kronecker")
# round-off target: the shape functions are sums of O(10) terms built from differences of
# coordinates; 1e-10 is far above that and far below any real consistency error
TARGET = 1e-10
SEED = 20080618  # fixed: the seed paper's publication date


def grid(nr: int, nz: int, length_r: float = 1.0, length_z: float = 1.0) -> np.ndarray:
    """Regular (co-circular) grid of nr × nz nodes on [0, length_r] × [0, length_z], (n, 2)."""
    r, z = np.meshgrid(np.linspace(0, length_r, nr), np.linspace(0, length_z, nz), indexing="ij")
    return np.column_stack([r.ravel(), z.ravel()])


def jitter_interior(nodes: np.ndarray, spacing: float, amount: float, rng) -> np.ndarray:
    """Move nodes off every boundary line r, z = const of the box by up to amount·spacing."""
    out = nodes.copy()
    lo, hi = nodes.min(axis=0), nodes.max(axis=0)
    interior = np.all((nodes > lo + 1e-12) & (nodes < hi - 1e-12), axis=1)
    out[interior] += amount * spacing * rng.uniform(-1, 1, (interior.sum(), 2))
    return out


def make_cloud(name: str, n: int, rng) -> tuple[np.ndarray, object]:
    """Node cloud ``name`` with about ``n`` nodes, and its domain (None: the convex hull).

    random: uniform in the unit square plus its corners; jittered: a square grid with interior
    nodes moved by up to 0.3 spacings; regular: the square grid itself (co-circular); stretched:
    a grid 30 times longer in r than in z with as many nodes per side (cells 30:1); lshape: a
    jittered grid on an L-shaped domain with its α-shape (α = 1.5); drop: the paper drop's
    initial cloud with its α-shape (the solver's α = 1.5).
    """
    side = max(3, round(np.sqrt(n)))
    if name == "random":
        nodes = np.vstack([rng.uniform(0, 1, (n - 4, 2)), [[0, 0], [1, 0], [0, 1], [1, 1]]])
        return nodes, None
    if name == "regular":
        return grid(side, side), None
    if name == "jittered":
        return jitter_interior(grid(side, side), 1.0 / (side - 1), 0.3, rng), None
    if name == "stretched":
        return grid(side, side, 30.0, 1.0), None
    if name == "lshape":
        m = max(3, round(np.sqrt(4 * n / 3))) | 1  # odd: a grid line at 0.5
        nodes = jitter_interior(grid(m, m), 1.0 / (m - 1), 0.25, rng)
        keep = ~((nodes[:, 0] > 0.5 + 1e-9) & (nodes[:, 1] > 0.5 + 1e-9))
        nodes = nodes[keep]
        # the re-entrant sides r = 0.5, z = 0.5 must stay straight: put nodes there back on them
        near = np.abs(grid(m, m)[keep] - 0.5) < 1e-9
        nodes[near] = 0.5
        return nodes, alpha_shape(nodes, 1.5, h=nodal_spacing(nodes))
    if name == "drop":
        scene = load_scene(_scene_path()).with_overrides({"geometry.nodes": n})
        nodes = initial_nodes(scene.geometry)
        return nodes, alpha_shape(nodes, scene.nem.alpha, h=nodal_spacing(nodes))
    raise ValueError(f"unknown cloud {name!r}; allowed: {', '.join(CLOUDS)}")


def _scene_path():
    from pathlib import Path

    return Path(__file__).resolve().parents[1] / "scenes" / "paper_drop.toml"


def triangles_of(nodes: np.ndarray, domain) -> np.ndarray:
    """Triangles (m, 3) covering the domain: the kept α-shape ones, or all Delaunay ones."""
    if domain is not None:
        return np.asarray(domain.triangles)
    from scipy.spatial import Delaunay

    return Delaunay(nodes).simplices


def sample_points(nodes: np.ndarray, triangles: np.ndarray, per_triangle: int, rng):
    """Random points inside the triangles, and the midpoints of all their edges.

    Returns (inside (k, 2), edge midpoints (e, 2)).
    """
    u = rng.uniform(size=(len(triangles), per_triangle, 2))
    flip = u.sum(axis=2) > 1.0
    u[flip] = 1.0 - u[flip]  # fold the unit square onto the triangle u1 + u2 <= 1
    # keep strictly inside: a point on an edge is a separate (degenerate) case below
    u = 1e-3 + (1.0 - 3e-3) * u
    p0, p1, p2 = (nodes[triangles[:, k]][:, None, :] for k in range(3))
    inside = p0 + u[..., :1] * (p1 - p0) + u[..., 1:] * (p2 - p0)
    edges = unique_edges(triangles)[0]
    mid = 0.5 * (nodes[edges[:, 0]] + nodes[edges[:, 1]])
    return inside.reshape(-1, 2), mid


def identity_errors(nodes: np.ndarray, points: np.ndarray, sf, *, at_nodes: bool = False) -> dict:
    """Max errors of the completeness identities of shape functions ``sf`` at ``points``.

    Parameters
    ----------
    nodes : (n, 2) node coordinates.
    points : (N, 2) evaluation points (the rows of ``sf``).
    sf : ShapeFunctions with values, dr, dz of shape (N, n).
    at_nodes : the points are the nodes themselves (adds the Kronecker-delta error).

    Returns
    -------
    dict with "pu", "pu_grad", "lin_value", "lin_grad" (and "kronecker"), dimensionless as in
    the module docstring, and "min_value" (the smallest φ; natural-neighbour φ are >= 0).
    """
    ext = np.ptp(nodes, axis=0)
    ones = np.ones(len(nodes))
    phi, grads = sf.values, (sf.dr, sf.dz)
    out = {
        "pu": float(np.abs(phi @ ones - 1.0).max()),
        "pu_grad": max(float(np.abs(g @ ones).max()) * ext[j] for j, g in enumerate(grads)),
        "lin_value": max(
            float(np.abs(phi @ nodes[:, k] - points[:, k]).max()) / ext[k] for k in range(2)
        ),
        "lin_grad": max(
            float(np.abs(g @ nodes[:, k] - (1.0 if j == k else 0.0)).max()) * ext[j] / ext[k]
            for j, g in enumerate(grads)
            for k in range(2)
        ),
        "min_value": float(min(phi.data.min(), 0.0)) if phi.nnz else 0.0,
    }
    if at_nodes:
        delta = phi - _identity(len(nodes))
        out["kronecker"] = float(np.abs(delta.data).max()) if delta.nnz else 0.0
    return out


def _identity(n: int):
    from scipy.sparse import identity

    return identity(n, format="csr")


def merge_max(*results: dict) -> dict:
    """Key-wise max over several ``identity_errors`` results (min for ``min_value``)."""
    keys = set().union(*results)
    return {
        k: (min if k == "min_value" else max)(r[k] for r in results if k in r) for k in sorted(keys)
    }


def run(report) -> None:
    quick = report.quick
    n_nodes = 300 if quick else 1000
    per_triangle = 2 if quick else 6
    rng = np.random.default_rng(SEED)
    report.section("Completeness of the natural-neighbour shape functions")
    report.text(
        __doc__.split("\n\n", 1)[1].split("References")[0]
        + f"\nClouds of about {n_nodes} nodes, {per_triangle} random points per triangle; "
        f"target: every identity at round-off (≤ {TARGET:g})."
    )
    rows, worst = [], {name: 0.0 for name in INTERPOLANTS}
    clouds = {name: make_cloud(name, n_nodes, rng) for name in CLOUDS}
    for cloud, (nodes, domain) in clouds.items():
        inside, mid = sample_points(nodes, triangles_of(nodes, domain), per_triangle, rng)
        for interp, fn in INTERPOLANTS.items():
            fn(nodes, inside[:10], domain)  # warm-up (imports, caches) outside the timing
            tic = time.perf_counter()
            sf_in = fn(nodes, inside, domain)
            speed = len(inside) / (time.perf_counter() - tic)
            res = merge_max(
                identity_errors(nodes, inside, sf_in),
                identity_errors(nodes, mid, fn(nodes, mid, domain)),
                identity_errors(nodes, nodes, fn(nodes, nodes, domain), at_nodes=True),
            )
            err = max(res[k] for k in IDENTITIES)
            worst[interp] = max(worst[interp], err)
            prefix = f"completeness.{interp}.{cloud}"
            report.figure(f"{prefix}.max_error", err)
            for k in IDENTITIES:
                report.figure(f"{prefix}.{k}", res[k])
            report.figure(f"{prefix}.points_per_s", speed)
            report.figure(f"{prefix}.min_value", res["min_value"])
            rows.append(
                [interp, cloud, len(nodes), len(inside) + len(mid) + len(nodes)]
                + [res[k] for k in IDENTITIES]
                + [res["min_value"], speed, "yes" if err <= TARGET else "**no**"]
            )
            print(
                f"  completeness {interp:8s} {cloud:10s} max error {err:.2e}, {speed:.3g} points/s",
                file=sys.stderr,
                flush=True,
            )
    for interp, value in worst.items():
        report.figure(f"completeness.{interp}.max_error", value)
    report.table(
        [
            "interpolant",
            "cloud",
            "nodes",
            "points",
            "PU",
            "∇PU",
            "linear value",
            "linear gradient",
            "Kronecker",
            "min φ",
            "points/s",
            f"≤ {TARGET:g}",
        ],
        rows,
    )
    _plot(report, rows)
    report.text(_verdict(rows, worst))


def _verdict(rows: list, worst: dict) -> str:
    lines = []
    for interp, value in worst.items():
        failing = [r[1] for r in rows if r[0] == interp and r[-1] != "yes"]
        if failing:
            lines.append(
                f"- **{interp}** misses the round-off target on {', '.join(failing)} "
                f"(worst identity error {value:.2e} > {TARGET:g})."
            )
        else:
            lines.append(
                f"- **{interp}** passes every identity on every cloud (worst {value:.2e})."
            )
        speeds = [r[-2] for r in rows if r[0] == interp]
        lines[-1] += f" Evaluation speed {min(speeds):.3g}–{max(speeds):.3g} points/s."
    negative = [f"{r[0]}/{r[1]}" for r in rows if r[-3] < -TARGET]
    if negative:
        lines.append(
            f"- Negative shape-function values (beyond round-off) in: {', '.join(negative)}."
        )
    return "\n".join(lines)


def _plot(report, rows: list) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 3.8))
    x = np.arange(len(CLOUDS))
    width = 0.8 / (len(INTERPOLANTS) * len(IDENTITIES))
    tiny = 1e-18  # exact zeros shown at the bottom of the log axis
    for i, interp in enumerate(INTERPOLANTS):
        by_cloud = {r[1]: r for r in rows if r[0] == interp}
        for j, ident in enumerate(IDENTITIES):
            vals = [max(by_cloud[c][4 + j], tiny) for c in CLOUDS]
            off = (i * len(IDENTITIES) + j) * width - 0.4
            ax.bar(
                x + off,
                vals,
                width,
                label=f"{interp}: {ident}",
                color=plt.cm.tab10(j),
                alpha=1.0 if i == 0 else 0.45,
                hatch=None if i == 0 else "//",
            )
    ax.axhline(TARGET, color="k", ls="--", lw=0.8, label=f"target {TARGET:g}")
    ax.set_yscale("log")
    ax.set_xticks(x, CLOUDS)
    ax.set_ylabel("max error")
    ax.set_title("Completeness identities (solid: Sibson, hatched: Laplace)")
    ax.legend(fontsize=6, ncol=4, loc="upper left")
    report.plot(fig, "completeness.png", "Max error of each identity per cloud and interpolant")
    plt.close(fig)
