"""Spin the paper drop a few steps with NEM and with FEM P2–P1, print the centre height of each
step by step beside Emslie–Bonner–Peck's H / sqrt(1 + 4 K H² t), and write the last NEM state as
a VTU (open it in ParaView, or ``result.to_pyvista()`` in a notebook).

    python examples/spin_a_drop.py [--steps N] [--nodes N] [--out DIR] [--quick]

EBP is the thin-film law of a Newtonian film (``nem.exact_solutions.film_thickness``); the paper
drop is neither thin (H / w = 1/2) nor Newtonian (N_p = 7), so its centre need not follow it.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import nem

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "paper_drop.toml"
SOLVERS = ("nem", "fem-p2p1")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10, help="time steps (default 10)")
    parser.add_argument("--nodes", type=int, default=977, help="target node count (default 977)")
    parser.add_argument("--out", default="out/examples", help="folder of the VTU")
    parser.add_argument("--quick", action="store_true", help="2 steps on 200 nodes (the tests)")
    args = parser.parse_args(argv)
    steps, nodes = (2, 200) if args.quick else (args.steps, args.nodes)

    scene = nem.load_scene(SCENE, overrides={"time.steps": steps, "geometry.nodes": nodes})
    results = {solver: nem.run(scene, solver=solver) for solver in SOLVERS}
    for solver, result in results.items():
        if not result.ok:
            raise SystemExit(f"{solver} failed: {result.reason}")

    height, k = scene.geometry.height, scene.fluid.ebp_constant
    names = " ".join(f"{solver + ' h/H':>12}" for solver in SOLVERS)
    print(f"{'step':>4} {'t [s]':>7} {names}  EBP h/H")
    for row, t in enumerate(results["nem"].records["t"]):
        values = " ".join(f"{results[s].records['h_axis'][row] / height:12.5f}" for s in SOLVERS)
        ebp = 1.0 / math.sqrt(1.0 + 4.0 * k * height**2 * t)
        print(f"{row:4d} {t:7.3f} {values}  {ebp:7.5f}")

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "spin_a_drop_nem_last.vtu"
    results["nem"].mesh().write(path)
    print(f"last NEM state ({results['nem'].records['n_nodes'][-1]} nodes) written to {path}")


if __name__ == "__main__":
    main()
