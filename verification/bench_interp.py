"""Throughput of the natural-neighbour shape functions, beside scipy's LinearNDInterpolator.

For 10³, 10⁴ and 10⁵ nodes (a jittered grid on the unit square, its α-shape built once), time
``sibson`` and ``laplace`` (values and both gradients as CSR matrices) on the same random points
inside the domain, and ``scipy.interpolate.LinearNDInterpolator`` on the prebuilt triangulation
(values only): the floor a natural-neighbour code cannot beat. LinearNDInterpolator locates points
by walking from the previous point, so it is timed on the points as given (random order) and
sorted along a serpentine sweep (its best case); the natural-neighbour functions sort internally.
numpy and scipy run these kernels on one core.

Usage::

    python -m verification.bench_interp [OUT.json] [--points N] [--repeat R] [--sizes n ...]

Prints a table and writes JSON to OUT (default ``out/bench_interp.json``).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import scipy
from scipy.interpolate import LinearNDInterpolator

from nem.geometry import alpha_shape
from nem.interp import laplace, sibson

SEED = 20240613


def jittered_grid(n: int, rng: np.random.Generator) -> np.ndarray:
    """About n nodes on a jittered square grid of the unit square (boundary nodes kept on it)."""
    m = max(2, round(np.sqrt(n)))
    r, z = np.meshgrid(np.linspace(0, 1, m), np.linspace(0, 1, m))
    nodes = np.column_stack([r.ravel(), z.ravel()])
    inner = (nodes > 0) & (nodes < 1)
    return nodes + rng.uniform(-0.25, 0.25, nodes.shape) / (m - 1) * inner


def points_in(domain, n: int, rng: np.random.Generator) -> np.ndarray:
    """n random points in random kept triangles (uniform barycentric coordinates)."""
    tri = domain.triangles[rng.integers(len(domain.triangles), size=n)]
    u = rng.random((n, 2))
    flip = u.sum(axis=1) > 1
    u[flip] = 1 - u[flip]
    lam = np.column_stack([1 - u.sum(axis=1), u])
    return np.einsum("nk,nkd->nd", lam, domain.nodes[tri])


def best_time(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """Smallest wall and CPU (process) time of `repeat` calls, after one warm-up call.

    On a shared machine the CPU time is the steadier measure of the work done.
    """
    fn()
    wall, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return min(wall), min(cpu)


def serpentine(x: np.ndarray) -> np.ndarray:
    """Order of the points along a serpentine sweep of a coarse grid."""
    cells = max(1, int(np.sqrt(len(x) / 4)))
    i, j = np.minimum((x * cells).astype(int), cells - 1).T
    return np.argsort(i * cells + np.where(i % 2 == 0, j, cells - 1 - j), kind="stable")


def bench(n_nodes: int, n_points: int, repeat: int) -> dict:
    """Points per second of each method at one size."""
    rng = np.random.default_rng(SEED + n_nodes)
    nodes = jittered_grid(n_nodes, rng)
    domain = alpha_shape(nodes, 2.0)
    points = points_in(domain, n_points, rng)
    values = rng.random(len(nodes))
    linear = LinearNDInterpolator(domain.delaunay, values)
    ordered = points[serpentine(points)]
    seconds = {
        "sibson": best_time(lambda: sibson(nodes, points, domain), repeat),
        "laplace": best_time(lambda: laplace(nodes, points, domain), repeat),
        "linear_nd": best_time(lambda: linear(points), repeat),
        "linear_nd_sorted": best_time(lambda: linear(ordered), repeat),
    }
    rate = {k: n_points / wall for k, (wall, _) in seconds.items()}
    return {
        "nodes": len(nodes),
        "points": n_points,
        "triangles": len(domain.triangles),
        "points_per_s": rate,
        "points_per_cpu_s": {k: n_points / cpu for k, (_, cpu) in seconds.items()},
        "ratio_to_linear_nd": {k: rate[k] / rate["linear_nd"] for k in ("sibson", "laplace")},
        "ratio_to_linear_nd_sorted": {
            k: rate[k] / rate["linear_nd_sorted"] for k in ("sibson", "laplace")
        },
    }


def table(results: list[dict]) -> str:
    head = (
        f"{'nodes':>7} {'points':>7} | {'sibson':>9} {'laplace':>9} | "
        f"{'LinearND':>9} {'sorted':>9} | {'S/LND':>6} {'L/LND':>6} {'S/srt':>6} {'L/srt':>6} | "
        f"{'sibson/cpu-s':>12} {'laplace/cpu-s':>13}"
    )
    lines = [head, "-" * len(head)]
    for r in results:
        p, q, s = r["points_per_s"], r["ratio_to_linear_nd"], r["ratio_to_linear_nd_sorted"]
        c = r["points_per_cpu_s"]
        lines.append(
            f"{r['nodes']:>7} {r['points']:>7} | {p['sibson']:>9.3g} {p['laplace']:>9.3g} | "
            f"{p['linear_nd']:>9.3g} {p['linear_nd_sorted']:>9.3g} | {q['sibson']:>6.2f} "
            f"{q['laplace']:>6.2f} {s['sibson']:>6.2f} {s['laplace']:>6.2f} | "
            f"{c['sibson']:>12.3g} {c['laplace']:>13.3g}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", default="out/bench_interp.json", type=Path)
    parser.add_argument("--points", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    args = parser.parse_args(argv)
    results = [bench(n, args.points, args.repeat) for n in args.sizes]
    print("points/s (wall; last columns per CPU second), values + ∂/∂r + ∂/∂z (LinearND: values)")
    print(table(results))
    report = {
        "benchmark": "natural-neighbour shape functions vs scipy LinearNDInterpolator",
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "machine": platform.machine(),
        "seed": SEED,
        "results": results,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n")
    return report


if __name__ == "__main__":
    main()
