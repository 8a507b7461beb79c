"""NEM and P2–P1 on one stretched cloud of the EBP film: does the cloud's aspect ratio cost NEM?

``python -m verification.stretched_film [--layers N] [--aspects A ...] [--jitter J]`` lays ``N``
node layers across a thin film (h = ``FILM_H``, radius ``FILM_R``, the flat-film scene's fluid) in
columns s_r = A s_z apart, moves every interior node by a uniform offset of up to J spacings in
each direction (fixed seed), and takes the α-shape in the local spacing (s_r, s_z), as a long run's
cloud does (``nem.solver.cloud``). On it: NEM with the scene defaults (``NemMethod()``), and FEM
P2–P1 on the same α-shape triangles (PFEM's discretisation,
``verification.infsup.mesh_from_domain``). ``--metric`` triangulates the cloud, and takes NEM's
natural neighbours and pressure-jump lengths, in the lattice's spacings (r/s_r, z/s_z)
(``nem.geometry.alpha_shape(metric=...)``): the isotropic cloud it is in those units. Exact EBP
velocity on the plate, v_r = 0 on the axis, exact traction on the rest. One JSON line per aspect
and method: the α-shape's area over the film's (below 1 where it lost triangles), the relative
velocity L² error on that domain (``verification.norms``) and the centre's thinning rate v_z at the
top of the axis against EBP's −2Kh³. A 60 s spin stretches its cloud to A ≈ H/h(t) at the centre
(every column keeps its layers while the film thins), so this is that cloud's spatial error, free
of any history; it is a command, not a study of ``make verify``.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from numpy.typing import NDArray

from fem_baseline import mesh_rectangle, solve_stokes
from nem import exact_solutions
from nem.errors import BlowUp
from nem.geometry.boundary import plate_and_axis, rectangle_sides
from nem.solver.problem import NemMethod, solve_on_nodes
from verification import norms
from verification.infsup import mesh_from_domain
from verification.study_convergence import FILM

#: The film: 0.1 mm thick on a 2 mm radius (R/h = 20, a late spin film's proportions) [m].
FILM_H, FILM_R = 1e-4, 2e-3


def stretched_lattice(layers: int, aspect: float, jitter: float, seed: int = 1) -> tuple:
    """Nodes of the film in ``layers`` layers and columns ``aspect`` layer spacings apart, the
    interior ones moved by up to ``jitter`` spacings per direction; and the spacings (s_r, s_z)."""
    if layers < 1 or not aspect > 0.0 or not 0.0 <= jitter < 0.5:
        raise ValueError(
            f"layers = {layers}, aspect = {aspect}, jitter = {jitter}: need layers >= 1, "
            "aspect > 0 and 0 <= jitter < 0.5"
        )
    columns = max(1, round(layers * FILM_R / (FILM_H * aspect)))
    s = np.array([FILM_R / columns, FILM_H / layers])
    x = mesh_rectangle(FILM_R, FILM_H, columns, layers, "structured").p.T.copy()
    inner = ~np.logical_or.reduce(list(rectangle_sides(x, FILM_R, FILM_H).values()))
    rng = np.random.default_rng(seed)
    x[inner] += rng.uniform(-jitter, jitter, (int(inner.sum()), 2)) * s
    return x, s


def compare(layers: int, aspect: float, jitter: float, metric: bool = False) -> list[dict]:
    """One line per method on the stretched cloud (module doc); ``metric``: the cloud
    triangulated, and NEM's natural neighbours taken, in the lattice's spacings (r/s_r, z/s_z)."""
    x, s = stretched_lattice(layers, aspect, jitter)
    ex = exact_solutions.flat_film(
        FILM_H, eta=FILM["eta"], density=FILM["density"], omega=FILM["omega"]
    )
    k = FILM["density"] * FILM["omega"] ** 2

    def load(r: NDArray, z: NDArray) -> tuple[NDArray, NDArray]:
        return k * r, np.zeros_like(r)

    def zero(r: NDArray, z: NDArray) -> tuple[NDArray, NDArray]:
        return np.zeros_like(r), np.zeros_like(r)

    plate, axis = plate_and_axis(x)
    nem = solve_on_nodes(
        x,
        NemMethod(),
        eta=ex.eta,
        body_force=load,
        dirichlet=[(plate, 0, ex.velocity), (plate, 1, ex.velocity), (axis, 0, zero)],
        traction=(~plate, ex.traction),
        spacing=None if metric else np.tile(s, (len(x), 1)),
        metric=tuple(s) if metric else None,
    )
    domain = nem.domain
    norm = norms.exact_norms(nem.cells, ex)["velocity_l2"]
    rate = float(
        exact_solutions.thinning_rate(
            FILM_H, density=FILM["density"], omega=FILM["omega"], viscosity=FILM["eta"]
        )
    )
    top = np.flatnonzero(axis)[np.argmax(x[axis, 1])]
    mesh = mesh_from_domain(domain)
    fem = solve_stokes(
        mesh,
        "fem-p2p1",
        eta=ex.eta,
        body_force=load,
        dirichlet={"plate": ex.velocity},
        traction={"free": ex.traction},
    )
    fem_top = np.argmin(np.sum((mesh.p.T - x[top]) ** 2, axis=1))  # the same node, renumbered
    common = {"layers": layers, "aspect": aspect, "jitter": jitter, "metric": metric}
    common["nodes"] = len(x)
    common["area_fraction"] = domain.area / (FILM_R * FILM_H)
    return [
        {
            **common,
            "method": "nem",
            "status": nem.solution.info["status"],
            "velocity_l2": float(norms.errors(nem, ex)["velocity_l2"] / norm),
            "rate_error": float(nem.solution.velocity[top, 1] / rate - 1.0),
        },
        {
            **common,
            "method": "pfem-p2p1",
            "status": fem.status,
            "velocity_l2": float(norms.errors(fem, ex)["velocity_l2"] / norm),
            "rate_error": float(fem.velocity_at_vertices()[fem_top, 1] / rate - 1.0),
        },
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m verification.stretched_film")
    parser.add_argument("--layers", type=int, default=6)
    parser.add_argument("--aspects", type=float, nargs="+", default=[1.0, 2.0, 5.0, 10.0, 20.0])
    parser.add_argument("--jitter", type=float, default=0.15, metavar="J")
    parser.add_argument(
        "--metric", action="store_true", help="triangulate and interpolate in (r/s_r, z/s_z)"
    )
    args = parser.parse_args(argv)
    for aspect in args.aspects:
        try:
            lines = compare(args.layers, aspect, args.jitter, args.metric)
        except (BlowUp, ValueError) as exc:  # a solve that fails is a result: say why
            lines = [{"layers": args.layers, "aspect": aspect, "failed": str(exc)}]
        for line in lines:
            print(json.dumps(line), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
