"""verification.norms: one quadrature and one set of r-weighted norms for every method."""

from math import factorial

import numpy as np
import pytest
import sympy as sp
from skfem import Basis

from fem_baseline import PAIRS, mesh_rectangle
from fem_baseline.stokes import StokesSolution as FemSolution
from nem.exact_solutions import ExactSolution, flat_film, linear_patch
from nem.geometry.alpha_shape import alpha_shape
from nem.solver.problem import SHAPE_FUNCTIONS, NemMethod, NodeSolution, integration_rule
from nem.solver.quadrature import conical_product_rule
from nem.solver.stokes import StokesSolution as NemSolution
from verification import norms
from verification.methods import Problem, solve

PATCH = linear_patch(c=0.7, p0=2.0, eta=1.0)
NEM_VARIANTS = [
    NemMethod(interp, integration, pressure)
    for interp in ("sibson", "laplace")
    for integration in ("scni", "sscni", "gauss")
    for pressure in ("node", "triangle")
]


@pytest.mark.parametrize("degree", range(14))
def test_is_the_conical_product_rule_exact_for_every_monomial_of_its_degree(degree):
    bary, w = conical_product_rule(degree)
    assert np.all(bary > 0.0) and w.sum() == pytest.approx(1.0, abs=1e-15)
    for i in range(degree + 1):
        for j in range(degree + 1 - i):
            mean = 2.0 * factorial(i) * factorial(j) / factorial(i + j + 2)  # ∫ λ₁^i λ₂^j / |T|
            assert np.sum(w * bary[:, 1] ** i * bary[:, 2] ** j) == pytest.approx(mean, rel=1e-13)


POLY = {  # a polynomial solution-like field: every integrand of the norms has degree <= 7
    "v_r": lambda r, z: r**2 * z,
    "v_z": lambda r, z: z**3 - r * z,
    "p": lambda r, z: 1.0 + r * z**2,
}


def _polynomial_exact() -> ExactSolution:
    return ExactSolution(
        velocity=lambda r, z: (POLY["v_r"](r, z), POLY["v_z"](r, z)),
        gradient=lambda r, z: (2 * r * z, r**2 + 0 * z, -z + 0 * r, 3 * z**2 - r),
        pressure=lambda r, z: POLY["p"](r, z),
        eta=1.0,
    )


def _polynomial_norms(r0, r1, z0, z1) -> dict[str, float]:
    """The same norms by sympy, exactly, on the rectangle [r0, r1] × [z0, z1]."""
    r, z = sp.symbols("r z")
    vr, vz, p = (POLY[k](r, z) for k in ("v_r", "v_z", "p"))
    grad = [sp.diff(vr, r), sp.diff(vr, z), sp.diff(vz, r), sp.diff(vz, z)]
    squares = [vr**2 + vz**2, sum(g**2 for g in grad) + (vr / r) ** 2, p**2]
    total = [sp.integrate(sp.expand(s * r), (r, r0, r1), (z, z0, z1)) for s in squares]
    return {k: float(sp.sqrt(t)) for k, t in zip(norms.KEYS, total, strict=True)}


def _rectangle_cells(r0, r1, z0, z1, n):
    mesh = mesh_rectangle(r1 - r0, z1 - z0, n, n, "structured")
    cells = np.transpose(mesh.p[:, mesh.t], (2, 1, 0)).copy()
    cells[..., 0] += r0
    cells[..., 1] += z0
    return cells


@pytest.mark.parametrize("subdivisions", [1, 3])
def test_are_the_norms_of_polynomials_times_r_exact(subdivisions):
    cells = _rectangle_cells(0.5, 1.5, 0.2, 1.0, 2)
    got = norms.exact_norms(cells, _polynomial_exact(), subdivisions=subdivisions)
    want = _polynomial_norms(0.5, 1.5, 0.2, 1.0)
    for key in norms.KEYS:
        assert got[key] == pytest.approx(want[key], rel=1e-13), key
    # and the test bites: a degree-3 rule is not exact for these degree-7 integrands
    low = norms.exact_norms(cells, _polynomial_exact(), degree=3)
    assert abs(low["velocity_l2"] / want["velocity_l2"] - 1.0) > 1e-6


def test_cell_rule_refuses_bad_subdivisions_and_degrees():
    with pytest.raises(ValueError, match="subdivisions = 0"):
        norms.cell_rule(9, 0)
    with pytest.raises(ValueError, match="degree = -1"):
        norms.cell_rule(-1)


def _jittered_nodes(n: int = 7, seed: int = 3) -> np.ndarray:
    r, z = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    x = np.column_stack([r.ravel(), z.ravel()])
    inner = (x > 0).all(axis=1) & (x < 1).all(axis=1)
    x[inner] += np.random.default_rng(seed).uniform(-0.25, 0.25, (inner.sum(), 2)) / (n - 1)
    return x


def _nem_fields(method: NemMethod, velocity, pressure_of) -> NodeSolution:
    """A NodeSolution holding given nodal values (no solve): the method's interpolant of them."""
    x = _jittered_nodes()
    domain = alpha_shape(x, method.alpha)
    rule = integration_rule(domain, method)
    n_p = len(x) if method.pressure == "node" else len(domain.triangles)
    v = np.column_stack(velocity(*x.T))
    sol = NemSolution(v, pressure_of(n_p), np.zeros(len(x)))
    return NodeSolution(sol, domain, rule, SHAPE_FUNCTIONS[method.interpolant], method)


def _fem_fields(pair_name: str, velocity, pressure_value: float) -> FemSolution:
    """A FEM StokesSolution holding the L² projections of the given fields (no solve)."""
    pair = PAIRS[pair_name]
    mesh = mesh_rectangle(1.0, 1.0, 6, 6, "structured")
    vb = Basis(mesh, pair.velocity_element, intorder=pair.intorder)
    pb = vb.with_element(pair.pressure)
    u = vb.project(lambda x: np.stack(velocity(x[0], x[1])))
    p = pb.project(lambda x: np.full_like(x[0], pressure_value))
    return FemSolution(pair, vb, pb, u, p, "ok")


@pytest.mark.parametrize(
    "method", NEM_VARIANTS, ids=lambda m: f"{m.interpolant}-{m.integration}-{m.pressure}"
)
def test_is_every_nem_interpolant_of_the_linear_patch_exact_to_round_off(method):
    fields = _nem_fields(method, PATCH.velocity, lambda n_p: np.full(n_p, 2.0))
    err = norms.errors(fields, PATCH)
    ref = norms.exact_norms(fields.cells, PATCH)
    for key in norms.KEYS:
        assert err[key] < 1e-12 * ref[key], (key, err[key], ref[key])


@pytest.mark.parametrize("pair", list(PAIRS))
def test_is_every_fem_interpolant_of_the_linear_patch_exact_to_round_off(pair):
    fields = _fem_fields(pair, PATCH.velocity, 2.0)
    err = norms.errors(fields, PATCH)
    ref = norms.exact_norms(fields.cells, PATCH)
    for key in norms.KEYS:
        assert err[key] < 1e-12 * ref[key], (key, err[key], ref[key])


ZERO = ExactSolution(
    velocity=lambda r, z: (0 * r, 0 * r),
    gradient=lambda r, z: (0 * r, 0 * r, 0 * r, 0 * r),
    pressure=lambda r, z: 0 * r,
    eta=1.0,
)


def test_do_nem_and_fem_give_the_same_norm_of_a_field_both_represent_exactly():
    # the error against zero is the norm of the discrete field itself
    nem = norms.errors(
        _nem_fields(NemMethod(), PATCH.velocity, lambda n_p: np.full(n_p, 2.0)), ZERO
    )
    exact = norms.exact_norms(_rectangle_cells(0.0, 1.0, 0.0, 1.0, 4), PATCH)
    for pair in ("fem-p1p0", "fem-p2p1"):
        fem = norms.errors(_fem_fields(pair, PATCH.velocity, 2.0), ZERO)
        for key in norms.KEYS:
            assert nem[key] == pytest.approx(fem[key], rel=1e-12), (pair, key)
            assert fem[key] == pytest.approx(exact[key], rel=1e-12), (pair, key)


def test_is_the_scni_node_pressure_the_value_of_the_nearest_vertex_by_barycentric_coordinate():
    fields = _nem_fields(NemMethod("sibson", "sscni"), PATCH.velocity, lambda n_p: np.arange(n_p))
    bary, _ = norms.cell_rule(5)
    _, _, p = fields.evaluate(bary)
    points = np.einsum("qk,mkd->mqd", bary, fields.cells)
    tri = fields.domain.triangles[np.arange(len(fields.cells)) // 6]  # (c, 3)
    xy = fields.domain.nodes[tri]
    # barycentric coordinates of each point in its α-shape triangle
    t = np.stack([xy[:, 1] - xy[:, 0], xy[:, 2] - xy[:, 0]], axis=-1)  # (c, 2, 2) columns
    lam12 = np.linalg.solve(t[:, None], (points - xy[:, None, 0])[..., None])[..., 0]
    lam = np.concatenate([1.0 - lam12.sum(-1, keepdims=True), lam12], axis=-1)
    nearest = np.take_along_axis(tri[:, None, :], lam.argmax(-1)[..., None], axis=-1)[..., 0]
    assert np.array_equal(p, nearest.astype(float))


def test_is_the_gauss_node_pressure_the_mean_over_the_natural_neighbours():
    fields = _nem_fields(
        NemMethod("sibson", "gauss", stabilisation=0.0), PATCH.velocity, lambda n_p: np.arange(n_p)
    )
    bary, _ = norms.cell_rule(1)  # the centroid of every cell
    _, _, p = fields.evaluate(bary)
    points = np.einsum("qk,mkd->mqd", bary, fields.cells).reshape(-1, 2)
    phi = SHAPE_FUNCTIONS["sibson"](fields.domain.nodes, points, fields.domain).values.toarray()
    want = [np.flatnonzero(row > 0.0).mean() for row in phi]  # seed eq. 23 with p_I = I
    np.testing.assert_allclose(p.ravel(), want, rtol=1e-14)


FILM = Problem(
    "flat_film",
    2e-3,
    1e-3,
    flat_film(1e-3, eta=10.0, density=1150.0, omega=209.44),
    {"plate": "dirichlet", "axis": "symmetry", "top": "traction", "lateral": "traction"},
    body_force=lambda r, z: (1150.0 * 209.44**2 * r, 0 * r),
)
# Relative change of each error (velocity L², H¹, pressure L²) under a higher degree on cells split
# in four. FEM: polynomial integrands up to degree 7 are exact; only the hoop term of elements
# touching the axis at one vertex is not polynomial (v_r/r is direction-dependent there; measured
# 3e-6 in H¹ for P2–P1). NEM Sibson: rational shape
# functions, gradients only C⁰ across circumcircle arcs (measured 7e-6 in L², 5e-4 in H¹); the SCNI
# pressure is constant on the cells, its error integrand a polynomial (exact). Laplace: gradients
# jump across circumcircle arcs, first-order quadrature convergence (measured 2e-4 in L², 8e-3
# in H¹).
DEGREE_TOLERANCE = {
    "fem_p2p1": (1e-12, 1e-5, 1e-12),
    "fem_p1p0_stab": (1e-12, 1e-5, 1e-12),
    "nem": (1e-4, 2e-3, 1e-12),
    "nem_laplace": (1e-3, 2e-2, 1e-12),
}


@pytest.mark.parametrize("method", list(DEGREE_TOLERANCE))
def test_does_raising_the_degree_change_the_errors_less_than_the_stated_tolerance(method):
    out = solve(method, FILM, 4, check={"degree": norms.DEGREE + 4, "subdivisions": 2})
    for key, tol in zip(norms.KEYS, DEGREE_TOLERANCE[method], strict=True):
        change = abs(out["check"][key] / out[key] - 1.0)
        assert change < tol, (method, key, out[key], out["check"][key])
