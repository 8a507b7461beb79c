"""Step time of the NEM solver split into geometry / shape functions / assembly / solve.

    python -m verification.bench_nem OUT.json [--sizes 1000 10000 100000]

Each size is the paper drop (scenes/paper_drop.toml) with ``geometry.nodes`` set; one solve of
the initial cloud and one time step are timed. Writes the table as JSON and prints it.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from nem.scene import load_scene
from nem.solver.stepper import NemStepper
from verification.report import atomic_write_text

PARTS = ("geometry_s", "shape_s", "assembly_s", "solve_s")


def bench(nodes: int, scene_path: str = "scenes/paper_drop.toml") -> dict:
    """Time one solve and one step of the paper drop with about ``nodes`` nodes."""
    scene = load_scene(scene_path).with_overrides({"geometry.nodes": nodes})
    stepper = NemStepper(scene)
    tic = time.perf_counter()
    stepper.solve()
    first = time.perf_counter() - tic
    tic = time.perf_counter()
    stepper.advance(scene.time.dt)
    step = time.perf_counter() - tic
    row = {"nodes": len(stepper.nodes), "first_solve_s": first, "step_s": step}
    row.update({k: stepper.timings[k] for k in PARTS})
    row["other_s"] = step - sum(row[k] for k in PARTS)
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("out", nargs="?", default="out/bench_nem.json")
    parser.add_argument("--sizes", nargs="+", type=int, default=[1000, 10000, 100000])
    args = parser.parse_args(argv)
    rows = []
    for n in args.sizes:
        rows.append(bench(n))
        r = rows[-1]
        print(
            f"{r['nodes']:>7d} nodes: step {r['step_s']:.3f} s = "
            + " + ".join(f"{k[:-2]} {r[k]:.3f}" for k in PARTS)
            + f" + other {r['other_s']:.3f}",
            flush=True,
        )
    atomic_write_text(
        Path(args.out),
        json.dumps({"cores": os.cpu_count(), "rows": rows}, indent=1),
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
