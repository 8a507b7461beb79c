"""Static drop (issue 32's first test): a free sphere of radius R with surface tension γ, NEM.

The exact solution is v = 0 and p = 2γ/R inside (Laplace). ``verification.study_capillarity``
solves it once on the ring layout (about 1000 nodes): the mean interior pressure is 2γ/R within
0.5 % for any R, γ, η, and the error and the spurious velocity max|v| / (γ/η) converge with the
spacing at fitted orders (docs/capillarity.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from verification.study_capillarity import order, relaxing_drop, static_drop


@pytest.mark.parametrize(
    ("radius", "gamma", "eta"), [(1e-3, 0.072, 1e-3), (3.7e-5, 0.41, 2.0), (0.23, 0.0017, 35.0)]
)
def test_is_the_interior_pressure_laplaces(radius, gamma, eta):
    out = static_drop(radius, gamma, eta, 1000)
    assert 900 < out["nodes"] < 1100
    assert out["pressure_error"] < 5e-3, out


def test_do_pressure_and_spurious_velocity_converge_with_the_nodes():
    """Fitted orders against the ring spacing: pressure error at least 1.5, spurious velocity
    at least 0.7 (it decays; the balanced-force round-off level is not reached)."""
    runs = [static_drop(1.3e-3, 0.05, 0.2, n) for n in (250, 1000, 4000)]
    for key, least in (("pressure_error", 1.5), ("velocity", 0.7)):
        assert order(runs, key) > least, (key, runs)
        assert np.all(np.diff([r[key] for r in runs]) < 0.0), (key, runs)


@pytest.mark.slow
def test_does_the_spurious_current_of_a_relaxing_drop_shrink():
    """A drop at rest stepped with inertia for 2.5 τ (τ = ηR/γ): the spurious current falls
    below half its first-step value and keeps 2γ/R within 0.5 %, and with four times the nodes
    (half the spacing) it is at least halved. It settles; it does not decay to round-off."""
    runs = [relaxing_drop("nem", n, 2.5, 2e-4) for n in (250, 1000)]
    for r in runs:
        assert r["velocity"] < 0.5 * r["velocity_first"], r
        assert r["pressure"] == pytest.approx(1.0, abs=5e-3), r
    assert runs[1]["velocity"] < 0.5 * runs[0]["velocity"], runs
