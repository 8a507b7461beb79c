"""Static drop (issue 32's first test): a free sphere of radius R with surface tension γ.

The exact solution is v = 0 and p = 2γ/R inside (Laplace). One NEM Stokes solve on the ring
layout of ``nem.layout`` (about 1000 nodes), with v_r = 0 on the axis and v_z = 0 at the centre
node (the sphere's rigid translation along the axis is otherwise free), and the capillary load of
``nem.physics.capillarity`` on the outer ring. Mean interior pressure (nodes within R/2 of the
centre) within 0.5 % of 2γ/R for any R, γ, η; the error and the spurious velocity max|v| / (γ/η)
converge with the spacing at fitted rates (docs/capillarity.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from nem.layout import initial_nodes
from nem.scene import Geometry
from nem.solver.problem import NemMethod, solve_on_nodes


def zero(r, z):
    return 0.0 * r, 0.0 * r


def static_drop(radius: float, gamma: float, eta: float, nodes: int) -> dict:
    """Interior pressure / (2γ/R), its error, max|v| η/γ and the spacing of one solve."""
    g = Geometry(shape="sphere", radius=radius, nodes=nodes, gap=radius)
    x = initial_nodes(g)
    d = np.linalg.norm(x - [0.0, g.centre], axis=1)
    surface = np.isclose(d, radius, rtol=1e-9, atol=0.0)
    sol = solve_on_nodes(
        x,
        NemMethod(),
        eta=eta,
        dirichlet=[(x[:, 0] == 0.0, 0, zero), (d == 0.0, 1, zero)],
        surface_tension=(surface, gamma),
    ).solution
    assert sol.info["status"] == "ok"
    inner = d < 0.5 * radius
    laplace = 2.0 * gamma / radius
    ratio = sol.pressure_nodes[inner].mean() / laplace
    return {
        "pressure_error": abs(ratio - 1.0),
        "pressure": ratio,
        "velocity": float(np.abs(sol.velocity).max() * eta / gamma),
        "spacing": float(np.sort(np.linalg.norm(np.diff(x[surface], axis=0), axis=1))[0]),
        "nodes": len(x),
    }


@pytest.mark.parametrize(
    ("radius", "gamma", "eta"), [(1e-3, 0.072, 1e-3), (3.7e-5, 0.41, 2.0), (0.23, 0.0017, 35.0)]
)
def test_is_the_interior_pressure_laplaces(radius, gamma, eta):
    out = static_drop(radius, gamma, eta, 1000)
    assert 900 < out["nodes"] < 1100
    assert out["pressure_error"] < 5e-3, out


def test_do_pressure_and_spurious_velocity_converge_with_the_nodes():
    """Fitted orders against the ring spacing h = R/K: pressure error at least 1.5, spurious
    velocity at least 0.7 (it decays; the balanced-force round-off level is not reached)."""
    runs = [static_drop(1.3e-3, 0.05, 0.2, n) for n in (250, 1000, 4000)]
    h = np.array([r["spacing"] for r in runs])
    for key, least in (("pressure_error", 1.5), ("velocity", 0.7)):
        e = np.array([r[key] for r in runs])
        order = np.polyfit(np.log(h), np.log(e), 1)[0]
        assert order > least, (key, order, e)
        assert np.all(np.diff(e) < 0.0), (key, e)
