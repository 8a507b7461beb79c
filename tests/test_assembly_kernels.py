"""The compiled viscous assembly against the sparse product Bᵀ (W C) B built with scipy."""

import numpy as np
import pytest
import scipy.sparse as sp

from nem.geometry.alpha_shape import alpha_shape
from nem.physics import constitutive
from nem.solver.assembly import viscous_matrix
from nem.solver.problem import NemMethod, integration_rule


def _reference(rule, c: np.ndarray) -> sp.csr_matrix:
    """Σ_q w_q B_qᵀ C_q B_q as scipy products: B stacked (c_rr, c_θθ, c_zz, 2 c_rz) × (v_r, v_z)."""
    zero = sp.csr_matrix(rule.grad_r.shape)
    b = sp.bmat(
        [
            [rule.grad_r, zero],
            [rule.hoop, zero],
            [zero, rule.grad_z],
            [rule.grad_z, rule.grad_r],
        ],
        format="csr",
    )
    q = len(rule.weights)
    blocks = c * rule.weights[:, None, None]
    k_idx, l_idx = np.meshgrid(np.arange(4), np.arange(4), indexing="ij")
    rows = (k_idx[None] * q + np.arange(q)[:, None, None]).ravel()
    cols = (l_idx[None] * q + np.arange(q)[:, None, None]).ravel()
    m = sp.csr_matrix((blocks.ravel(), (rows, cols)), shape=(4 * q, 4 * q))
    return (b.T @ (m @ b)).tocsr()


def _random_orientation(q: int, seed: int) -> np.ndarray:
    m = np.random.default_rng(seed).normal(size=(q, 3, 3))
    a = m @ m.transpose(0, 2, 1)
    return a / np.trace(a, axis1=1, axis2=2)[:, None, None]


@pytest.fixture(scope="module")
def domain():
    """A jittered 31 × 7 grid on [0, 2] × [0, 0.3] (the sides kept straight)."""
    r, z = np.meshgrid(np.linspace(0.0, 2.0, 31), np.linspace(0.0, 0.3, 7))
    nodes = np.column_stack([r.ravel(), z.ravel()])
    inner = (nodes[:, 0] > 0) & (nodes[:, 0] < 2) & (nodes[:, 1] > 0) & (nodes[:, 1] < 0.3)
    jitter = np.random.default_rng(3).uniform(-0.3, 0.3, size=(inner.sum(), 2))
    nodes[inner] += jitter * [2.0 / 30, 0.3 / 6]
    return alpha_shape(nodes, 1.5)


@pytest.mark.parametrize("integration", ["sscni", "scni", "gauss"])
@pytest.mark.parametrize("Np", [0.0, 7.0])
def test_compiled_assembly_equals_the_sparse_product(domain, integration, Np):
    rule = integration_rule(domain, NemMethod(integration=integration))
    q = len(rule.weights)
    a = _random_orientation(q, seed=1) if Np else None
    if Np:
        c = constitutive.viscosity_matrix(a, eta=3.0, Np=Np)
    else:
        c = constitutive.viscosity_matrix(None, eta=3.0, Np=0.0, shape=(q,))
    k = viscous_matrix(rule, eta=3.0, Np=Np, a=a)
    ref = _reference(rule, c)
    scale = abs(ref).max()
    assert abs(k - ref).max() <= 1e-14 * scale
    assert abs(k - k.T).max() <= 1e-14 * scale
    # the pattern holds every entry of the product; columns sorted and unique in each row
    kept = sp.csr_matrix((np.ones(k.nnz), k.indices, k.indptr), shape=k.shape)
    assert abs(ref).multiply(kept).nnz == abs(ref).nnz
    assert sp.csr_matrix(
        (k.data, k.indices.copy(), k.indptr.copy()), shape=k.shape
    ).has_canonical_format


def test_are_the_fused_smoothed_operators_the_three_sparse_products():
    """SCNI's three operators in one compiled pass against scipy's C_k @ φ, C_k the (cells ×
    points) coefficient matrices: random φ, entries in any order, a (cell, point) pair listed
    twice, cells without entries; columns sorted, one pattern for the three."""
    from nem.solver.integration import _smoothed_operators

    rng = np.random.default_rng(5)
    n_points, n_nodes, n_cells, n_entries = 300, 80, 60, 900
    phi = sp.random(n_points, n_nodes, density=0.06, format="csr", random_state=rng)
    cell = rng.integers(0, n_cells - 5, n_entries)  # the last five cells get nothing
    point = rng.integers(0, n_points, n_entries)
    cell[1], point[1] = cell[0], point[0]
    coef = rng.normal(size=(n_entries, 3))
    ops = _smoothed_operators(cell, point, coef, phi, n_cells)
    for k, op in enumerate(ops):
        C = sp.csr_matrix((coef[:, k], (cell, point)), shape=(n_cells, n_points))
        assert np.abs((op - C @ phi).toarray()).max() < 1e-14
        assert np.array_equal(op.indptr, ops[0].indptr) and np.array_equal(
            op.indices, ops[0].indices
        )
        assert all(
            np.all(np.diff(op.indices[a:b]) > 0)
            for a, b in zip(op.indptr[:-1], op.indptr[1:], strict=True)
        )
        assert op.indptr[-1] == op.indptr[-6]
