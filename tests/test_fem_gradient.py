"""The FEM's nodal velocity gradient (``StokesSolution.velocity_gradient_at_vertices``).

It drives the orientation of PFEM and ALE at the vertices. A quadratic velocity has a linear
gradient, which P1 holds: its projection must return it at every vertex, the boundary's (the
plate, the free surface, the axis) included.
"""

from __future__ import annotations

import numpy as np
import pytest
from skfem import Basis, MeshTri

from fem_baseline.pairs import get_pair
from fem_baseline.stokes import StokesSolution


def _velocity(x):
    r, z = x
    return np.array([r * z + 2.0 * z**2 - r**2, r**2 - z**2 + 3.0 * r * z])


def _gradient(r, z):
    return np.column_stack([z - 2.0 * r, r + 4.0 * z, 2.0 * r + 3.0 * z, 3.0 * r - 2.0 * z])


@pytest.mark.parametrize("seed", [0, 1])
def test_gradient_of_quadratic_velocity_is_exact_at_every_vertex(seed):
    """Exact to round-off at interior and boundary vertices of a perturbed, stretched mesh."""
    pair = get_pair("fem-p2p1")  # Taylor–Hood: the velocity of ALE P2–P1 and of pfem-p2p1
    mesh = MeshTri.init_tensor(np.linspace(0.0, 2.0, 9), np.linspace(0.0, 0.3, 5))
    rng = np.random.default_rng(seed)
    interior = mesh.interior_nodes()
    p = mesh.p.copy()
    p[:, interior] += rng.uniform(-0.2, 0.2, (2, interior.size)) * np.array([[0.25], [0.075]])
    mesh = MeshTri(p, mesh.t)
    vb = Basis(mesh, pair.velocity_element, intorder=pair.intorder)
    pb = vb.with_element(pair.pressure)
    u = vb.project(_velocity)
    sol = StokesSolution(pair, vb, pb, u, np.zeros(pb.N), "ok", {})
    g = sol.velocity_gradient_at_vertices()
    exact = _gradient(*mesh.p)
    scale = np.abs(exact).max()
    boundary = mesh.boundary_nodes()
    assert np.abs(g[boundary] - exact[boundary]).max() < 1e-10 * scale
    assert np.abs(g - exact).max() < 1e-10 * scale
