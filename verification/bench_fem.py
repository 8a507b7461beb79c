"""Assembly and solve time of the FEM baseline at about 1e3, 1e4, 1e5 unknowns (DESIGN §4).

The flat-film Stokes problem (exact lateral traction) per element pair on structured meshes of
[0, 2h] × [0, h], nr = 2 nz; reports unknowns, assembly and solve time per linear path
(``nem.linalg``: SuperLU or block-preconditioned GMRES with its iterations), velocity error.

Usage: ``python -m verification.bench_fem OUT.json [--max-unknowns N] [--targets 1e4 1e5]
[--pairs fem-p2p1 fem-p1p0-stab] [--linear direct krylov] [--repeats 1]``
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

import numpy as np

from fem_baseline import mesh_rectangle, solve_stokes
from nem import exact_solutions as exact
from verification import norms

ETA, RHO, OMEGA, H = 10.0, 1150.0, 2000 * 2 * np.pi / 60, 1e-3
# Unknowns per structured quad (two triangles): 2 velocity comps × DOFs per vertex-equivalent +
# pressures; ≈ 2·1 + 2 for P1–P0, 2·4 + 1 for P2–P1 (measured counts are written, these only
# choose the grid).
PER_QUAD = {"fem-p1p0-stab": 4.0, "fem-p2p1": 9.0, "fem-mini": 7.0}
TARGETS = (1e3, 1e4, 1e5)


def flat_film_solve(pair: str, nz: int, linear: str = "auto"):
    """The flat-film Stokes solve on [0, 2h] × [0, h] with 2nz × nz quads; (solution, exact)."""
    ex = exact.flat_film(H, eta=ETA, density=RHO, omega=OMEGA)
    sol = solve_stokes(
        mesh_rectangle(2 * H, H, 2 * nz, nz),
        pair,
        eta=ETA,
        body_force=lambda r, z: (RHO * OMEGA**2 * r, np.zeros_like(r)),
        traction={"lateral": ex.traction},
        linear=linear,
    )
    return sol, ex


def bench(pair: str, target: float, linear: str = "auto") -> dict:
    """One solve of about ``target`` unknowns with ``pair``; timings in seconds."""
    nz = max(2, round(np.sqrt(target / PER_QUAD[pair] / 2)))
    sol, ex = flat_film_solve(pair, nz, linear)
    d = sol.diagnostics
    return {
        "pair": pair,
        "target": target,
        "linear": linear,
        "triangles": int(sol.mesh.nelements),
        "unknowns": d["n_unknowns"],
        "assembly_s": d["assembly_time"],
        "solve_s": d["solve_time"],
        "linear_method": d["linear_method"],
        "linear_iterations": d["linear_iterations"],
        "linear_residual": d["linear_residual"],
        "amg_setup_s": d.get("amg_setup_s", 0.0),
        "solve_cpu_s": d.get("solve_cpu_s", np.nan),
        "status": sol.status,
        "l2_velocity_error": norms.errors(sol, ex)["velocity_l2"],
    }


def main(argv: list[str] | None = None) -> None:
    """Run the table and write it as JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--max-unknowns", type=float, default=1e5)
    ap.add_argument("--targets", nargs="+", type=float, default=list(TARGETS))
    ap.add_argument("--pairs", nargs="+", default=list(PER_QUAD))
    ap.add_argument("--linear", nargs="+", default=["direct", "krylov"])
    ap.add_argument("--repeats", type=int, default=1, help="keep the fastest of N runs")
    args = ap.parse_args(argv)
    rows = []
    for pair in args.pairs:
        for target in (t for t in args.targets if t <= args.max_unknowns):
            for linear in args.linear:
                runs = [bench(pair, target, linear) for _ in range(args.repeats)]
                rows.append(min(runs, key=lambda r: r["solve_s"]))
                r = rows[-1]
                print(
                    f"{r['pair']:14s} {r['unknowns']:7d} unknowns {r['triangles']:6d} tri "
                    f"assembly {r['assembly_s']:6.2f} s  {linear:>6s} solve {r['solve_s']:6.2f} s "
                    f"(CPU {r['solve_cpu_s']:.2f} s, {r['linear_iterations']} it, "
                    f"AMG setup {r['amg_setup_s']:.2f} s, "
                    f"residual {r['linear_residual']:.1e})  {r['status']}  "
                    f"L2 error {r['l2_velocity_error']:.4e}",
                    flush=True,
                )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    payload = {"cores": os.cpu_count(), "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS")}
    args.out.write_text(json.dumps({**payload, "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
