"""The edge bead of a pinned spinning film (issue 32, ``verification.capillary_ridge``).

Fast: the top-surface walk and the foot's measures on shapes whose answer is known. Slow: the
edge-bead scene at two surface tensions that no study uses: the centre thins as EBP's, the edge
holds a bead, and the foot's width grows like the lubrication scale L = (γh/(ρω²r))^{1/3}.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from nem.exact_solutions import slip_film_coordinate
from nem.geometry.alpha_shape import ON_AXIS, ON_FREE, ON_PLATE
from verification.capillary_ridge import edge_bead, foot, spun_drop, top_surface, width_exponent
from verification.study_spin_long import late_slope

#: the EBP constant K = ρω²/(3η) [1/(m² s)] and the film of the slip-law checks [m]
K, H0 = 1.6e6, 2e-3


def _slip_film(slip_length: float, t: np.ndarray) -> np.ndarray:
    """h(t) of dh/dt = −2Kh³(1 + 3λ/h) from H0, integrated numerically (independent of the
    closed form)."""

    def rate(_, h):
        return -2.0 * K * (h**3 + 3.0 * slip_length * h**2)

    return solve_ivp(rate, (0.0, t[-1]), [H0], t_eval=t, rtol=1e-12, atol=1e-20).y[0]


@pytest.mark.parametrize("slip_length", [1e-7, 5e-6, 2e-5, 1e-3])
def test_does_the_slip_film_coordinate_grow_as_4Kt_along_the_slip_law(slip_length):
    t = np.linspace(0.0, 60.0, 61)
    h = _slip_film(slip_length, t)
    assert h[-1] < 0.05 * H0  # the film thinned far: the check covers the whole law
    y = slip_film_coordinate(h, slip_length)
    np.testing.assert_allclose(y - y[0], 4.0 * K * t, rtol=1e-8, atol=1e-8 * 4.0 * K * t[-1])


def test_is_the_slip_film_coordinate_h_minus_2_without_slip_and_continuous_at_its_series():
    h = np.geomspace(1e-6, 1e-3, 50)
    np.testing.assert_array_equal(slip_film_coordinate(h, 0.0), h**-2.0)
    # x = 3λ/h on both sides of the series' switch at 1e-3 agree to round-off of Y ≈ h⁻²
    lam = 1e-9
    h = 3.0 * lam / np.array([1e-3 * (1 - 1e-9), 1e-3 * (1 + 1e-9)])
    y = slip_film_coordinate(h, lam)
    assert abs(y[1] / y[0] - (h[1] / h[0]) ** -2.0 * (1 - 2e-9 / 3)) < 1e-9
    with pytest.raises(ValueError, match="slip_length"):
        slip_film_coordinate(h, -1e-6)


def test_does_the_late_slope_read_1_of_the_slip_law_on_a_slipping_film_and_more_without_it():
    t = np.linspace(0.0, 60.0, 121)
    h = _slip_film(2e-5, t)
    slope, spread = late_slope(t, h, 2e-5)
    assert slope / (4.0 * K) == pytest.approx(1.0, abs=1e-6) and spread < 1e-6
    no_slip, _ = late_slope(t, h)
    assert no_slip / (4.0 * K) > 1.0 + 3.0 * 2e-5 / h[60]  # 4K(1 + 3λ/h) at the window's start


def _film_with_a_bead(n: int = 41) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Nodes of a film 0 <= r <= 4 under z = s(r) (a bump near r = 3) in five rows, the
    triangles of its quads, flags and the top row's nodes from the axis outwards."""
    r = np.linspace(0.0, 4.0, n)
    s = 1.0 + 2.0 * np.exp(-((r - 3.0) ** 2) / 0.1)
    rows = [np.column_stack([r, s * k / 4]) for k in range(5)]
    x = np.concatenate(rows)
    q = np.arange(n - 1)[:, None] + n * np.arange(4)[None, :]  # lower-left corner of each quad
    q = q.ravel()
    tri = np.concatenate(
        [np.column_stack([q, q + 1, q + n + 1]), np.column_stack([q, q + n + 1, q + n])]
    )
    flags = np.zeros(len(x), dtype=np.int64)
    flags[x[:, 1] == 0.0] |= ON_PLATE
    flags[x[:, 0] == 0.0] |= ON_AXIS
    top = np.arange(4 * n, 5 * n)
    flags[top] |= ON_FREE
    flags[np.flatnonzero(x[:, 0] == 4.0)] |= ON_FREE  # the lateral side down to the plate
    return x, tri, flags, top


def test_does_the_walk_follow_the_top_surface_out_to_the_plate():
    x, tri, flags, top = _film_with_a_bead()
    path = top_surface(x, tri, flags)
    outer = np.flatnonzero(x[:, 0] == 4.0)[::-1]  # the lateral side, top to plate
    assert np.array_equal(path, np.concatenate([top, outer[1:]]))
    assert flags[path[-1]] & ON_PLATE
    # the same walk on clockwise triangles
    assert np.array_equal(top_surface(x, tri[:, ::-1], flags), path)


def test_is_the_foot_measured_on_a_known_profile():
    """z falls from 1 to the dip 0.9 at r = 2, rises linearly to 5 at r = 3 and falls to 0:
    w = (1.8 − 0.9)/4.1 exactly; L = (γ h_d/(ρω² r_d))^{1/3}."""
    r = np.array([0.0, 1.0, 2.0, 3.0, 3.5])
    z = np.array([1.0, 0.95, 0.9, 5.0, 0.0])
    m = foot(np.column_stack([r, z]), np.arange(5), gamma=0.05, density=1e3, omega=100.0)
    assert (m["dip_r"], m["dip_h"], m["bead_r"], m["bead_h"]) == (2.0, 0.9, 3.0, 5.0)
    assert m["width"] == pytest.approx(0.9 / 4.1, rel=1e-14)
    assert m["scale"] == pytest.approx((0.05 * 0.9 / (1e3 * 1e4 * 2.0)) ** (1 / 3), rel=1e-14)
    assert width_exponent([m, {**m, "width": 8 * m["width"], "scale": 2 * m["scale"]}]) == (
        pytest.approx(3.0, rel=1e-12)
    )


@pytest.mark.slow
def test_does_the_pinned_edge_hold_a_bead_whose_foot_scales_with_l():
    runs = [
        edge_bead({"fluid.surface_tension": g, "geometry.nodes": 800, "output.vtk": False})
        for g in (0.05, 0.2)
    ]
    for r in runs:
        assert r["status"] == "ok", r["reason"]
        assert abs(r["contact_moved"]) < 1e-2, r["contact_moved"]
        assert r["bead_h"] > 3.0 * r["h_axis"], (r["bead_h"], r["h_axis"])
        assert abs(r["volume_drift"]) < 1e-2, r["volume_drift"]  # issue 30's bound for a run
    # the centre is EBP's while the foot is far from it (at γ = 0.2 it reaches within L)
    assert abs(runs[0]["h_axis_error"]) < 5e-3, runs[0]["h_axis_error"]
    assert 0.7 < width_exponent(runs) < 1.3, [(r["width"], r["scale"]) for r in runs]


@pytest.mark.slow
def test_does_the_spun_drop_hold_a_bead_at_a_front_that_moves_only_with_slip():
    """The paper drop with γ for 10 s on 500 nodes: on the no-slip plate the front hardly moves
    and the fluid gathers in a bead over twice the centre's height; with slip and θ_s = 30° the
    front runs out by over a tenth of its radius."""
    over = {"time.end": 10.0, "geometry.nodes": 500, "suspension.Np": 0.0}
    pinned = spun_drop(over)
    slip = spun_drop({**over, "contact.slip_length": 5e-6, "contact.angle": 30.0})
    for r in (pinned, slip):
        assert r["status"] == "ok", r["reason"]
        assert abs(r["volume_drift"]) < 1e-2, r
    assert abs(pinned["front_moved"]) < 0.02 and pinned["bead_over_h_axis"] > 2.0, pinned
    assert slip["front_moved"] > 0.1, slip
