"""How the time of one NEM step and of one FEM P2–P1 solve grows with the number of unknowns.

    python -m verification.bench_scaling OUT_DIR [--sizes 1000 10000 100000] [--with-1e6]
        [--repeats N]

Per size: one time step of the paper drop (scenes/paper_drop.toml with ``geometry.nodes`` set,
linear method "auto"), split into ``bench_nem.PARTS``, and one FEM P2–P1 solve of the flat film
(``bench_fem.bench``) with as many unknowns as that NEM system (the structured grid meets the
count within its rounding), split into assembly and solve; the best of ``--repeats`` each.
Peak memory is the resident peak of that run alone (``bench_nem.reset_peak_memory`` before it),
the interpreter at rest included. ``--with-1e6`` adds 10⁶ nodes, run in a child process under
an address-space limit of ``CHILD_MEMORY_GIB``: running out of memory there is recorded (the
MemoryError and where, how the child ended, or a timeout after ``--child-timeout-s``) instead
of stopping the benchmark.

Writes ``OUT_DIR/scaling.json`` (the machine, per size the parts, total, peak memory, unknowns,
linear method and iterations, and the fitted log–log slope of every time against unknowns) and
``OUT_DIR/scaling.png``, and prints the table.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from verification import bench_fem, bench_nem
from verification.fits import loglog_slope
from verification.report import atomic_write_bytes, atomic_write_text

SIZES = (1000, 10000, 100000)
MILLION = 1_000_000
CHILD_MEMORY_GIB = 20.0
# A child past the limit does not always raise: OpenBLAS retries a failed buffer allocation
# (inside SuperLU's triangular solves) call after call, and the child spins; after this long
# it is stopped and recorded as timed out. A guess of the 10⁶ run's length with room to spare,
# not a measurement: raise it with --child-timeout-s.
CHILD_TIMEOUT_S = 4 * 3600.0
FEM_PAIR = "fem-p2p1"
FEM_PARTS = ("assembly_s", "solve_s")
# The FEM size when the NEM run of that size failed and gave no count: two velocity components
# and a pressure per node (the NEM's count, less the few fixed boundary components).
UNKNOWNS_PER_NODE = 3
# one colour per part, the same for both methods (NEM solid, FEM dashed)
PART_COLOURS = {
    "geometry_s": "C0",
    "shape_s": "C1",
    "assembly_s": "C2",
    "solve_s": "C3",
    "total_s": "k",
}


def machine() -> dict:
    """Cores, library versions and the thread settings the timings depend on."""
    import numba
    import scipy

    blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
    return {
        "cores": os.cpu_count(),
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "blas": f"{blas.get('name')} {blas.get('version')}",
        "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
        "omp_threads": os.environ.get("OMP_NUM_THREADS"),
        "numba_threads": numba.config.NUMBA_NUM_THREADS,
    }


def nem_step(nodes: int, repeats: int) -> dict:
    """The fastest of ``repeats`` NEM steps of the paper drop with about ``nodes`` nodes."""
    runs = []
    for _ in range(repeats):
        bench_nem.reset_peak_memory()
        runs.append(bench_nem.attempt(nodes, linear="auto"))
    r = min(runs, key=lambda r: r.get("step_s", math.inf))
    if "failed" in r:
        return {k: r[k] for k in ("failed", "elapsed_s", "peak_memory_gib")}
    keys = ("nodes", "unknowns", *bench_nem.PARTS, "other_s", "peak_memory_gib")
    return {
        **{k: r[k] for k in keys},
        "total_s": r["step_s"],
        "linear_method": r["linear_method"],
        "linear_iterations": r["linear_iterations"],
    }


def fem_solve(unknowns: int, repeats: int) -> dict:
    """The fastest of ``repeats`` FEM P2–P1 flat-film solves of about ``unknowns`` unknowns."""
    runs = []
    for _ in range(repeats):
        bench_nem.reset_peak_memory()
        try:
            r = bench_fem.bench(FEM_PAIR, unknowns, "auto")
        except MemoryError as exc:
            runs.append(
                {
                    "failed": bench_nem.memory_failure(exc),
                    "peak_memory_gib": bench_nem.peak_memory_gib(),
                }
            )
            continue
        keys = ("unknowns", "triangles", *FEM_PARTS, "linear_method", "linear_iterations")
        runs.append(
            {
                **{k: r[k] for k in keys},
                "total_s": r["assembly_s"] + r["solve_s"],
                "peak_memory_gib": bench_nem.peak_memory_gib(),
            }
        )
    return min(runs, key=lambda r: r.get("total_s", math.inf))


def measure(nodes: int, repeats: int) -> dict:
    """NEM step and the FEM solve with as many unknowns, at ``nodes`` nodes (in this process)."""
    nem = nem_step(nodes, repeats)
    fem = fem_solve(nem.get("unknowns", UNKNOWNS_PER_NODE * nodes), repeats)
    return {"nodes_target": nodes, "nem": nem, "fem": fem}


def measure_in_child(
    nodes: int, repeats: int, memory_limit_gib: float, timeout_s: float = CHILD_TIMEOUT_S
) -> dict:
    """``measure`` in a child process capped at ``memory_limit_gib`` (RLIMIT_AS).

    A child that ends without writing its table (killed, crashed, out of memory outside
    Python) is recorded as failed with its exit code and last line of stderr; one still running
    after ``timeout_s`` is stopped and recorded as timed out.
    """
    with tempfile.TemporaryDirectory() as tmp:
        argv = [sys.executable, "-m", "verification.bench_scaling", tmp, "--sizes", str(nodes)]
        argv += ["--repeats", str(repeats), "--memory-limit-gib", str(memory_limit_gib)]
        try:
            child = subprocess.run(argv, stderr=subprocess.PIPE, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            failed = {"failed": f"timed out after {timeout_s:.0f} s (limit {memory_limit_gib} GiB)"}
            return {"nodes_target": nodes, "nem": failed, "fem": failed}
        out = Path(tmp) / "scaling.json"
        if child.returncode == 0 and out.exists():
            return json.loads(out.read_text())["sizes"][0]
    lines = child.stderr.strip().splitlines()
    failed = {"failed": f"child exited with {child.returncode}: {lines[-1] if lines else ''}"}
    return {"nodes_target": nodes, "nem": failed, "fem": failed}


def slopes(rows: list[dict]) -> dict:
    """Fitted log–log slope of every time against unknowns over the sizes that ran.

    None where fewer than two sizes ran (valid JSON, as ``Report.figure`` stores it).
    """
    fits = {}
    for method, parts in (("nem", bench_nem.PARTS), ("fem", FEM_PARTS)):
        ran = [r[method] for r in rows if "failed" not in r[method]]
        unknowns = [r["unknowns"] for r in ran]
        fits[method] = {}
        for key in ("total_s", *parts):
            slope = loglog_slope(unknowns, [r[key] for r in ran])
            fits[method][key] = slope if math.isfinite(slope) else None
    return fits


def _slope_text(slope: float | None) -> str:
    return "—" if slope is None else f"{slope:.2f}"


def plot(rows: list[dict], fits: dict) -> bytes:
    """Log–log time against unknowns: NEM parts and total, FEM P2–P1 parts and total (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    for method, label, parts, style in (
        ("nem", "NEM", bench_nem.PARTS, "-"),
        ("fem", "FEM P2–P1", FEM_PARTS, "--"),
    ):
        ran = [r[method] for r in rows if "failed" not in r[method]]
        unknowns = [r["unknowns"] for r in ran]
        for key in (*parts, "total_s"):
            total = key == "total_s"
            ax.loglog(
                unknowns,
                [r[key] for r in ran],
                style,
                color=PART_COLOURS[key],
                marker="o" if total else ".",
                linewidth=2.5 if total else 1.2,
                label=f"{label} {key[:-2]} (slope {_slope_text(fits[method][key])})",
            )
    ax.set_xlabel("unknowns")
    ax.set_ylabel("wall time [s]")
    ax.set_title("One NEM step (paper drop) and one FEM P2–P1 solve (flat film)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return buffer.getvalue()


def table(rows: list[dict], fits: dict) -> str:
    """The measurements as aligned text, one line per size and method, then the slopes."""
    lines = []
    for r in rows:
        nem, fem = r["nem"], r["fem"]
        head = f"{r['nodes_target']:>8d} nodes"
        if "failed" in nem:
            lines.append(f"{head}  NEM: {nem['failed']}")
        else:
            lines.append(
                f"{head}  NEM {nem['unknowns']:>8d} unknowns: "
                + " + ".join(f"{k[:-2]} {nem[k]:.3f}" for k in (*bench_nem.PARTS, "other_s"))
                + f" = {nem['total_s']:.3f} s [{nem['linear_method']}, "
                f"{nem['linear_iterations']} it] peak {nem['peak_memory_gib']:.2f} GiB"
            )
        if "failed" in fem:
            lines.append(f"{'':>14s}  FEM: {fem['failed']}")
        else:
            lines.append(
                f"{'':>14s}  FEM {fem['unknowns']:>8d} unknowns: "
                + " + ".join(f"{k[:-2]} {fem[k]:.3f}" for k in FEM_PARTS)
                + f" = {fem['total_s']:.3f} s [{fem['linear_method']}, "
                f"{fem['linear_iterations']} it] peak {fem['peak_memory_gib']:.2f} GiB"
            )
    for method, label in (("nem", "NEM"), ("fem", "FEM P2–P1")):
        lines.append(
            f"log–log slope vs unknowns, {label}: "
            + ", ".join(f"{k[:-2]} {_slope_text(v)}" for k, v in fits[method].items())
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, nargs="?", default=Path("out/bench"))
    parser.add_argument("--sizes", nargs="+", type=int, default=list(SIZES))
    parser.add_argument("--with-1e6", action="store_true", help="add 10⁶ nodes (child process)")
    parser.add_argument("--repeats", type=int, default=1, help="keep the fastest of N runs")
    parser.add_argument(
        "--child-timeout-s",
        type=float,
        default=CHILD_TIMEOUT_S,
        help="stop the 10⁶-node child after this long",
    )
    parser.add_argument(
        "--memory-limit-gib", type=float, help="address-space limit (RLIMIT_AS) of this process"
    )
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error(f"--repeats must be at least 1, got {args.repeats}")
    if not args.memory_limit_gib and any(n >= MILLION for n in args.sizes):
        parser.error("sizes of 10⁶ nodes and more run only with --with-1e6 (memory-limited)")
    if args.memory_limit_gib:
        bench_nem.limit_address_space(args.memory_limit_gib)
    rows = [measure(n, args.repeats) for n in sorted(args.sizes)]
    if args.with_1e6:
        rows.append(measure_in_child(MILLION, args.repeats, CHILD_MEMORY_GIB, args.child_timeout_s))
    fits = slopes(rows)
    result = {"machine": machine(), "repeats": args.repeats, "sizes": rows, "slopes": fits}
    atomic_write_text(args.out / "scaling.json", json.dumps(result, indent=1))
    atomic_write_bytes(args.out / "scaling.png", plot(rows, fits))
    print(table(rows, fits), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
