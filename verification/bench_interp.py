"""Throughput of the natural-neighbour shape functions, and their compile time.

Every figure is values and both gradients (three CSR matrices), points per second of CPU time
(the process's, so the figure is the work done even on a shared machine; wall time beside it),
best of ``--repeat`` calls after a warm-up, with ``numba.set_num_threads(1)`` and (2) threads:

- **located**: a uniform random cloud of ``--goal-nodes`` nodes in the unit square (corners
  included), its α-shape with every Delaunay triangle kept (the convex hull, built once),
  ``--goal-points`` uniform random points; the call locates them (walk through neighbours).
- **containing**: the same cloud, at the points the solver evaluates: every point of
  ``scni_rule(domain, shape, cells="piece")`` (the default sscni: segment Gauss points on the
  medians and triangle edges, and the piece centroids), with the containing triangle the rule
  passes (``containing=``), recorded from the rule's own calls.
- **containing_values**: the same points, values only (``gradients=False``): what sscni asks
  for, since its smoothed gradients need φ alone.
- **jittered**: for 10³, 10⁴ and 10⁵ nodes (``--sizes``), a jittered grid on the unit square,
  its α-shape (α = 2) built once, random points inside the domain; beside
  ``scipy.interpolate.LinearNDInterpolator`` on the prebuilt triangulation (values only, the floor
  a natural-neighbour code cannot beat), on the points as given and sorted along a serpentine
  sweep (its best case).
- **compile**: the first call in a fresh process with an empty numba cache (``NUMBA_CACHE_DIR``
  set to a new directory: JIT compile included), and with that cache filled (load only).

Usage::

    python -m verification.bench_interp [OUT.json] [--points N] [--repeat R] [--sizes n ...]
        [--goal-nodes n] [--goal-points N] [--no-compile]

Prints tables and writes JSON to OUT (default ``out/bench_interp.json``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numba
import numpy as np
import scipy
from scipy.interpolate import LinearNDInterpolator

from nem.geometry.alpha_shape import alpha_shape
from nem.interp import laplace, sibson
from nem.solver.integration import scni_rule

SEED = 20240613
FAMILIES = {"sibson": sibson, "laplace": laplace}
# keeps every Delaunay triangle of a cloud in the unit square (circumradii are finite)
HULL_ALPHA = 1e12


def jittered_grid(n: int, rng: np.random.Generator) -> np.ndarray:
    """About n nodes on a jittered square grid of the unit square (boundary nodes kept on it)."""
    m = max(2, round(np.sqrt(n)))
    r, z = np.meshgrid(np.linspace(0, 1, m), np.linspace(0, 1, m))
    nodes = np.column_stack([r.ravel(), z.ravel()])
    inner = (nodes > 0) & (nodes < 1)
    return nodes + rng.uniform(-0.25, 0.25, nodes.shape) / (m - 1) * inner


def random_cloud(n: int, rng: np.random.Generator) -> np.ndarray:
    """n nodes: the unit square's corners and n - 4 uniform random nodes inside it."""
    return np.vstack([rng.random((n - 4, 2)), [[0, 0], [1, 0], [0, 1], [1, 1]]])


def points_in(domain, n: int, rng: np.random.Generator) -> np.ndarray:
    """n random points in random kept triangles (uniform barycentric coordinates)."""
    tri = domain.triangles[rng.integers(len(domain.triangles), size=n)]
    u = rng.random((n, 2))
    flip = u.sum(axis=1) > 1
    u[flip] = 1 - u[flip]
    lam = np.column_stack([1 - u.sum(axis=1), u])
    return np.einsum("nk,nkd->nd", lam, domain.nodes[tri])


def solver_points(domain) -> tuple[np.ndarray, np.ndarray]:
    """The points, and their containing triangles, at which sscni evaluates shape functions."""
    calls = []

    def recording(nodes, points, domain, *, containing=None, gradients=True):
        calls.append((np.asarray(points), np.asarray(containing)))
        return sibson(nodes, points, domain, containing=containing)

    scni_rule(domain, recording, cells="piece")
    return np.vstack([p for p, _ in calls]), np.concatenate([c for _, c in calls])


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


def rates(calls: dict[str, Callable[[], object]], n_points: int, repeat: int) -> dict:
    """Points per CPU second and per wall second of each call, at 1 and 2 threads.

    The calls take turns (round-robin over ``repeat`` rounds, after one warm-up call each) and
    each keeps its best round, so a spell of a slower machine (shared cores, a busy host)
    falls on every call alike and their ratios hold.
    """
    out = {}
    for threads in (1, 2):
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        for fn in calls.values():
            fn()
        wall = {name: [] for name in calls}
        cpu = {name: [] for name in calls}
        for _ in range(repeat):
            for name, fn in calls.items():
                t, c = time.perf_counter(), time.process_time()
                fn()
                wall[name].append(time.perf_counter() - t)
                cpu[name].append(time.process_time() - c)
        for name in calls:
            # two threads: the CPU time adds up both, the wall time is what a caller waits
            out[f"{name}_{threads}t"] = {
                "per_cpu_s": n_points / min(cpu[name]),
                "per_wall_s": n_points / min(wall[name]),
            }
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return out


def goal(n_nodes: int, n_points: int, repeat: int) -> dict:
    """The two goal rows: located random points, and the solver's points with containing."""
    rng = np.random.default_rng(SEED)
    nodes = random_cloud(n_nodes, rng)
    domain = alpha_shape(nodes, HULL_ALPHA)
    points = rng.random((n_points, 2))
    located = rates(
        {k: (lambda f=f: f(nodes, points, domain)) for k, f in FAMILIES.items()},
        n_points,
        repeat,
    )
    pts, tri = solver_points(domain)
    both = rates(
        {
            f"{k}{'' if g else '_values'}": (
                lambda f=f, g=g: f(nodes, pts, domain, containing=tri, gradients=g)
            )
            for k, f in FAMILIES.items()
            for g in (True, False)
        },
        len(pts),
        repeat,
    )
    containing = {k: v for k, v in both.items() if "_values" not in k}
    values_only = {k.replace("_values", ""): v for k, v in both.items() if "_values" in k}
    return {
        "nodes": len(nodes),
        "triangles": len(domain.triangles),
        "located": {"points": n_points, "points_per_s": located},
        "containing": {"points": len(pts), "points_per_s": containing},
        "containing_values": {"points": len(pts), "points_per_s": values_only},
    }


def bench(n_nodes: int, n_points: int, repeat: int) -> dict:
    """Points per second of each method on a jittered grid of about ``n_nodes`` nodes."""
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
        "threads": numba.get_num_threads(),
        "points_per_s": rate,
        "points_per_cpu_s": {k: n_points / cpu for k, (_, cpu) in seconds.items()},
        "ratio_to_linear_nd": {k: rate[k] / rate["linear_nd"] for k in ("sibson", "laplace")},
        "ratio_to_linear_nd_sorted": {
            k: rate[k] / rate["linear_nd_sorted"] for k in ("sibson", "laplace")
        },
    }


FIRST_CALL = """
import time
c, w = time.process_time(), time.perf_counter()
import numpy as np
from nem.interp import sibson
nodes = np.random.default_rng(0).random((1000, 2))
c1, w1 = time.process_time(), time.perf_counter()
sibson(nodes, 0.25 + 0.5 * np.random.default_rng(1).random((1000, 2)))
c2, w2 = time.process_time(), time.perf_counter()
print(c1 - c, w1 - w, c2 - c1, w2 - w1)
"""


def compile_time() -> dict:
    """First call in a fresh process: with an empty numba cache, then with that cache filled."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        for name in ("cold", "warm"):
            run = subprocess.run(
                [sys.executable, "-c", FIRST_CALL], env=env, capture_output=True, text=True
            )
            if run.returncode:
                raise RuntimeError(f"first-call probe failed:\n{run.stderr}")
            import_cpu, import_wall, call_cpu, call_wall = map(float, run.stdout.split())
            out[name] = {
                "import_cpu_s": import_cpu,
                "import_wall_s": import_wall,
                "first_call_cpu_s": call_cpu,
                "first_call_wall_s": call_wall,
            }
    return out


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


def goal_table(g: dict) -> str:
    lines = [f"{'row':<17} {'points':>7} | {'':<8} {'1 thread cpu':>12} {'wall':>9} | "
             f"{'2 threads cpu':>13} {'wall':>9}"]  # fmt: skip
    for row in ("located", "containing", "containing_values"):
        for fam in FAMILIES:
            r = g[row]["points_per_s"]
            one, two = r[f"{fam}_1t"], r[f"{fam}_2t"]
            lines.append(
                f"{row:<17} {g[row]['points']:>7} | {fam:<8} {one['per_cpu_s']:>12.3g} "
                f"{one['per_wall_s']:>9.3g} | {two['per_cpu_s']:>13.3g} {two['per_wall_s']:>9.3g}"
            )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", default="out/bench_interp.json", type=Path)
    parser.add_argument("--points", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    parser.add_argument("--goal-nodes", type=int, default=10_000)
    parser.add_argument("--goal-points", type=int, default=20_000)
    parser.add_argument("--no-compile", action="store_true", help="skip the compile-time probe")
    args = parser.parse_args(argv)
    report = {
        "benchmark": "natural-neighbour shape functions (values + both gradients)",
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "machine": platform.machine(),
        "cpu_count": os.cpu_count(),
        "seed": SEED,
        "repeat": args.repeat,
    }
    if not args.no_compile:
        report["compile"] = compile_time()
        for name, c in report["compile"].items():
            print(
                f"first call, {name} numba cache: {c['first_call_cpu_s']:.2f} s CPU "
                f"({c['first_call_wall_s']:.2f} s wall), after imports of "
                f"{c['import_cpu_s']:.2f} s CPU"
            )
    report["goal"] = goal(args.goal_nodes, args.goal_points, args.repeat)
    print(
        f"points/s, uniform random cloud of {report['goal']['nodes']} nodes "
        f"(best of {args.repeat}; CPU time, wall beside it):"
    )
    print(goal_table(report["goal"]))
    numba.set_num_threads(1)
    report["results"] = [bench(n, args.points, args.repeat) for n in args.sizes]
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    print("jittered grid, 1 thread: points/s (wall; last columns per CPU second)")
    print(table(report["results"]))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n")
    return report


if __name__ == "__main__":
    main()
