"""Order in Δt of the coupled time step: the paper drop with its fibres (N_p = 7) on both solvers.

The midpoint rule solves at t_n + Δt/2 with the orientation of t_n + Δt/2 and takes that
solve's velocity gradient for the step's orientation update; with either half at t_n or
t_{n+1} the scheme is first order. Adams–Bashforth 2 extrapolates both the velocity of the
move and the velocity gradient of the orientation step to t_n + Δt/2 from the last two
solves; with Lⁿ in the orientation step it is first order. Halving Δt divides the change of
h_axis between successive halvings by 4 for a second-order scheme, by 2 for a first-order one.
"""

import pytest

from nem.registry import make_stepper
from nem.scene import load_scene

T_END = 0.32  # s: a whole number of steps at every Δt below


def _h_axis_at_end(solver: str, dt: float, position_update: str = "midpoint") -> float:
    scene = load_scene("scenes/paper_drop.toml").with_overrides(
        {
            "geometry.nodes": 200,
            "time.dt": dt,
            "time.steps": round(T_END / dt),
            "time.position_update": position_update,
            "output.vtk": False,
        }
    )
    stepper = make_stepper(scene, solver)
    stepper.solve()
    for _ in range(scene.time.steps):
        stepper.advance(dt)
    return stepper.snapshot().record["h_axis"]


@pytest.mark.parametrize("solver", ["nem", "fem-p1p0-stab"])
def test_is_the_coupled_midpoint_step_second_order_in_dt(solver):
    h = [_h_axis_at_end(solver, dt) for dt in (0.16, 0.08, 0.04)]
    ratio = (h[0] - h[1]) / (h[1] - h[2])
    # measured 3.75 (NEM) and 4.10 (FEM); with a^{n+1} in the half step 2.36 and 1.87
    assert ratio > 3.2, ratio


@pytest.mark.parametrize("solver", ["nem", "fem-p1p0-stab"])
def test_is_the_coupled_adams_bashforth_step_second_order_in_dt(solver):
    h = [_h_axis_at_end(solver, dt, "ab2") for dt in (0.02, 0.01, 0.005)]
    ratio = (h[0] - h[1]) / (h[1] - h[2])
    # measured 3.52 (NEM) and 3.14 (FEM); with Lⁿ in the orientation step 1.44 and 1.02
    # (first order); 2.8 is the geometric mean of 2 and 4
    assert ratio > 2.8, ratio
