"""Does a drop scene that states only physics, geometry and its end time spin right? (slow)

Each scene of a small grid (rotation speed, viscosity, aspect ratio H/w) leaves every setting but
the fluid, the geometry, ``time.end`` and ``time.adaptive`` at its default (the "film" scheme)
and is spun for 30 s with NEM, Newtonian (N_p = 0, where EBP's K is the whole law). Each is
held to the long-run goals of issue 31:

- volume drift below 1 % at the end;
- the late slope of h_axis⁻² within 3 % of Emslie–Bonner–Peck's 4K, K = ρω²/(3η): the
  lubrication equation gives d(h⁻²)/dt = 4K where the film is flat;
- the front radius within 2 % of the late-time law R = (V/π)^{1/2} (4Kt)^{1/4} of a film that
  thins uniformly (V = π R² h with h⁻² ≈ 4Kt); the law has no rim, which the Stokes film keeps
  at its edge, so it is not held tighter than the rim's share of the radius.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nem import driver
from nem.registry import make_stepper
from nem.scene import parse_scene
from verification.study_spin_long import late_slope

pytestmark = pytest.mark.slow

END = 30.0  # s
NODES = 977
DRIFT_LIMIT = 0.01
SLOPE_LIMIT = 0.03
FRONT_LIMIT = 0.02

# (rpm, viscosity [Pa s], H [m], w [m]): H/w from 0.5 to 0.25, 4 K H² t from about 150 to 450
GRID = [
    (3000.0, 10.0, 1.0e-3, 2.0e-3),
    (2000.0, 5.0, 0.6e-3, 2.0e-3),
    (4000.0, 30.0, 1.0e-3, 4.0e-3),
]


def scene_for(rpm: float, viscosity: float, height: float, width: float):
    """A drop scene with only physics, geometry, ``time.end`` and ``time.adaptive`` given."""
    return parse_scene(
        {
            "fluid": {"viscosity": viscosity, "density": 1150.0, "omega_rpm": rpm},
            "suspension": {"Np": 0.0, "Dr": 0.0},
            "geometry": {
                "shape": "gaussian_drop",
                "height": height,
                "width": width,
                "radius": 1.5 * width,
                "nodes": NODES,
            },
            "time": {"end": END, "adaptive": True},
            "output": {"vtk": False},
        }
    )


def spin(case: tuple[float, float, float, float]) -> dict:
    """The run's status and the three goal measures."""
    scene = scene_for(*case)
    result = driver.run(scene, make_stepper(scene, "nem"), None, progress=False)
    records = result.records
    t = np.array([r["t"] for r in records])
    h = np.array([r["h_axis"] for r in records])
    volume = np.array([r["volume"] for r in records])
    K = scene.fluid.ebp_constant
    slope, _ = late_slope(t, h)
    law = math.sqrt(volume[0] / math.pi) * (4.0 * K * t[-1]) ** 0.25
    return {
        "status": result.status,
        "reason": result.reason,
        "t_end": float(t[-1]),
        "drift": float(volume[-1] / volume[0] - 1.0),
        "slope": slope / (4.0 * K) - 1.0,
        "front": records[-1]["r_contact"] / law - 1.0,
        "overhangs": sum(r["n_overhang"] for r in records),
    }


@pytest.fixture(scope="module")
def outcomes() -> dict:
    # one after another in this process: a forked worker pool deadlocked once earlier tests of
    # the session had started threads
    found = {case: spin(case) for case in GRID}
    for case, out in found.items():
        print(f"default drop {case}: {out}")  # shown with -s or -rA
    return found


@pytest.mark.parametrize("case", GRID, ids=lambda c: f"{c[0]:g}rpm-eta{c[1]:g}-Hw{c[2] / c[3]:g}")
def test_does_a_default_drop_scene_meet_the_long_run_goals(outcomes, case):
    out = outcomes[case]
    assert out["status"] == "ok" and out["t_end"] == pytest.approx(END), out
    assert abs(out["drift"]) < DRIFT_LIMIT, out
    assert abs(out["slope"]) < SLOPE_LIMIT, out
    assert abs(out["front"]) < FRONT_LIMIT, out


def test_does_the_first_drops_rolled_nose_touch_down(outcomes):
    # its rim's nose overhangs the dry plate near 29 s; without the touch-down (decision 0018)
    # it ran out as a tongue and the run stopped (decision 0017)
    assert outcomes[GRID[0]]["overhangs"] > 0, outcomes[GRID[0]]
