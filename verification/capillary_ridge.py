"""Spin coating with surface tension: the edge bead of a pinned film (issue 32).

``scenes/edge_bead.toml`` spins a uniform film whose free lateral side keeps its foot on the
no-slip plate. Far from the edge the film thins as Emslie–Bonner–Peck's
h(t) = h₀/(1 + 4Kh₀²t)^{1/2}; the fluid it sheds collects at the edge in a bead that
capillarity holds, joined to the film by a foot with a dip ahead of it (the capillary ridge of
lubrication theory). There the capillary pressure gradient γh/L³ balances the centrifugal
ρω²r, so the foot's width scales with

    L = (γ h / (ρ ω² r))^{1/3}

(Emslie et al. 1958 leave capillarity out; the balance is the one of capillary ridges ahead of
driven fronts, e.g. Troian et al., Europhys. Lett. 10 (1989) 25, with ρω²r the driving force).
Measured on the top surface at the end (``foot``): the dip (the film's lowest point inside the
bead) at r_d with thickness h_d, the foot's width w from the dip to where the film is 2h_d
thick, the bead's height, and w / L with L at (h_d, r_d).
"""

from __future__ import annotations

import math
import time

import numpy as np
from numpy.typing import NDArray

import nem
from nem.exact_solutions import film_thickness
from nem.geometry.alpha_shape import ON_AXIS, ON_FREE, ON_PLATE
from nem.geometry.boundary import boundary_neighbours
from nem.geometry.delaunay import half_edges, signed_areas, unique_edges
from verification.report import REPO

SCENE = REPO / "scenes" / "edge_bead.toml"
SPUN_DROP = REPO / "scenes" / "paper_drop_capillary.toml"
#: Fractions of the run's end time where the spun drop is sampled.
SAMPLES = (1.0 / 6.0, 0.5, 1.0)


def top_surface(points: NDArray, triangles: NDArray, boundary: NDArray) -> NDArray:
    """Node indices of the free surface from the top axis node out to the first plate node.

    The boundary is the triangles' sides that no other triangle shares; on counter-clockwise
    triangles the fluid lies to its left, so the walk outwards follows each boundary side
    backwards. The walk follows the surface where it folds, as a bead's outer face does.
    """
    tri = np.array(triangles)
    flip = signed_areas(points, tri) < 0.0
    tri[flip] = tri[flip][:, ::-1]
    inverse = unique_edges(tri)[2]
    sides = half_edges(tri)[np.bincount(inverse)[inverse] == 1]  # each boundary side once
    outward, _ = boundary_neighbours(sides, len(points))
    axis = np.flatnonzero((boundary & ON_AXIS) > 0)
    path = [int(axis[np.argmax(points[axis, 1])])]
    while not boundary[path[-1]] & ON_PLATE and len(path) <= len(points):
        node = int(outward[path[-1]])
        if node < 0 or not boundary[node] & (ON_FREE | ON_PLATE):
            break
        path.append(node)
    return np.array(path)


def foot(points: NDArray, path: NDArray, gamma: float, density: float, omega: float) -> dict:
    """The dip, the foot's width and the bead along the top surface ``path`` (``top_surface``):
    r_d, h_d, w (dip to 2 h_d, interpolated), the bead's height and radius, L and w / L."""
    r, z = points[path].T
    peak = int(np.argmax(z))
    dip = int(np.argmin(z[: peak + 1]))
    rise = dip + int(np.flatnonzero(z[dip : peak + 1] >= 2.0 * z[dip])[0])
    r_rise = np.interp(2.0 * z[dip], z[rise - 1 : rise + 1], r[rise - 1 : rise + 1])
    width = float(r_rise - r[dip])
    scale = (gamma * z[dip] / (density * omega**2 * r[dip])) ** (1.0 / 3.0)
    return {
        "dip_r": float(r[dip]),
        "dip_h": float(z[dip]),
        "width": width,
        "scale": float(scale),
        "width_over_scale": width / float(scale),
        "bead_h": float(z[peak]),
        "bead_r": float(r[peak]),
        "profile_r": r[: peak + 1],
        "profile_h": z[: peak + 1],
    }


def edge_bead(overrides: dict | None = None) -> dict:
    """Run the edge-bead scene with ``overrides``: ``foot`` at the end, h_axis against EBP, how
    far the contact line moved (r_contact / R − 1), volume drift, steps and wall time."""
    scene = nem.load_scene(SCENE, overrides=overrides or {})
    tic = time.perf_counter()
    result = nem.run(scene, progress=False)
    wall = time.perf_counter() - tic
    rec, last, fluid = result.records, result.last, scene.fluid
    t = float(rec["t"][-1])
    path = top_surface(last.points, last.triangles, last.point_data["boundary"])
    ebp = film_thickness(
        t, scene.geometry.height, density=fluid.density, omega=fluid.omega,
        viscosity=fluid.viscosity,
    )  # fmt: skip
    return {
        **foot(last.points, path, fluid.surface_tension, fluid.density, fluid.omega),
        "status": result.status,
        "reason": result.reason,
        "t_end": t,
        "nodes": int(rec["n_nodes"][0]),
        "steps": len(rec["t"]) - 1,
        "wall_s": wall,
        "h_axis_error": float(rec["h_axis"][-1] / ebp - 1.0),
        "contact_moved": float(rec["r_contact"][-1] / scene.geometry.radius - 1.0),
        "volume_drift": float(rec["volume"][-1] / rec["volume"][0] - 1.0),
        "h_axis": float(rec["h_axis"][-1]),
        "gamma": fluid.surface_tension,
        "dt_max": scene.time.dt,
    }


def width_exponent(runs: list[dict]) -> float:
    """Fitted slope of log w against log L over ``runs`` (1 where the foot scales with L)."""
    w = [math.log(r["width"]) for r in runs]
    s = [math.log(r["scale"]) for r in runs]
    return float(np.polyfit(s, w, 1)[0])


def spun_drop(overrides: dict | None = None) -> dict:
    """Run the spun drop (``SPUN_DROP`` with ``overrides``): at the ``SAMPLES`` fractions of the
    scene's end time (NaN past a stop) the front radius r_contact against the no-capillarity
    law R(t) = (V/π)^{1/2} (4Kt)^{1/4} (the drop as a uniform EBP film of its volume at late
    times), the late slope of h_axis⁻² against 4K
    (EBP's late law h → (4Kt)^{-1/2}; ``study_spin_long.late_slope``), and at the end the
    highest point of the top surface over h_axis (the bead) and where it is. On a slipping
    plate the late slope is also taken against the slip-corrected law
    (``exact_solutions.slip_film_coordinate``; the same as against 4K without slip)."""
    from verification.study_spin_long import late_slope

    scene = nem.load_scene(SPUN_DROP, overrides={"output.vtk": False, **(overrides or {})})
    tic = time.perf_counter()
    result = nem.run(scene, progress=False)
    wall = time.perf_counter() - tic
    rec, last, fluid = result.records, result.last, scene.fluid
    t, h, front = (np.asarray(rec[k]) for k in ("t", "h_axis", "r_contact"))
    k = fluid.ebp_constant
    law = np.sqrt(rec["volume"][0] / np.pi) * (4.0 * k * np.maximum(t, 1e-300)) ** 0.25
    # the scene's sampling times; one a run that stopped did not reach reads NaN
    samples = [f * scene.time.end for f in SAMPLES]
    at = [int(np.argmin(np.abs(t - ts))) if ts <= t[-1] * (1 + 1e-9) else None for ts in samples]
    slope, spread = late_slope(t, h)
    slip = scene.contact.slip_length or 0.0
    slip_slope, _ = late_slope(t, h, slip)
    path = top_surface(last.points, last.triangles, last.point_data["boundary"])
    top = int(np.argmax(last.points[path, 1]))
    return {
        "status": result.status,
        "reason": result.reason,
        "t": samples,
        "front_over_law": [math.nan if i is None else float(front[i] / law[i]) for i in at],
        "front": [math.nan if i is None else float(front[i]) for i in at],
        "late_slope_over_4K": slope / (4.0 * k),
        "late_slope_spread": spread,
        "late_slope_over_slip_law": slip_slope / (4.0 * k),
        "bead_over_h_axis": float(last.points[path[top], 1] / h[-1]),
        "bead_r_over_front": float(last.points[path[top], 0] / front[-1]),
        "front_moved": float(front[-1] / front[0] - 1.0),
        "volume_drift": float(rec["volume"][-1] / rec["volume"][0] - 1.0),
        "steps": len(t) - 1,
        "wall_s": wall,
    }
