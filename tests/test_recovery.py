"""Recovered-gradient transfer (``fem_baseline.recovery``): exact for quadratics, O(h³), and
a field carried through many remeshes keeps what linear interpolation smooths away."""

from __future__ import annotations

import numpy as np
from skfem import MeshTri

from fem_baseline.recovery import interpolate_recovered, orientation_at
from fem_baseline.transfer import interpolate_p1

WIDTH, HEIGHT = 1.0, 0.3
TRANSFERS = 40  # a spin's worth of remeshes


def _mesh(level: int, seed: int) -> MeshTri:
    """A rectangle WIDTH × HEIGHT of 2^level × 2^(level−2) cells, interior vertices jittered."""
    m = MeshTri.init_tensor(
        np.linspace(0, WIDTH, 2**level + 1), np.linspace(0, HEIGHT, 2 ** (level - 2) + 2)
    )
    p = m.p.copy()
    inner = (p[0] > 0) & (p[0] < WIDTH) & (p[1] > 0) & (p[1] < HEIGHT)
    jitter = 0.2 * WIDTH / 2**level
    p[:, inner] += jitter * np.random.default_rng(seed).standard_normal((2, inner.sum()))
    return MeshTri(p, m.t)


def _points(n: int = 2000) -> np.ndarray:
    return np.random.default_rng(7).uniform([0, 0], [WIDTH, HEIGHT], (n, 2))


def _smooth(x, y):
    return np.sin(3 * x) * np.exp(2 * y)


def test_is_a_quadratic_field_transferred_exactly_where_linear_interpolation_is_not():
    mesh, at = _mesh(4, 0), _points()

    def f(x, y):
        return 1 + 2 * x - y + 3 * x * x - x * y + 5 * y * y

    exact = f(*at.T)
    assert np.abs(interpolate_recovered(mesh, f(*mesh.p), at) - exact).max() < 1e-12
    assert np.abs(interpolate_p1(mesh, f(*mesh.p), at) - exact).max() > 1e-3


def test_does_the_transfer_error_fall_as_h_cubed():
    at = _points()
    errors = []
    for level in (4, 5, 6):
        mesh = _mesh(level, level)
        errors.append(np.abs(interpolate_recovered(mesh, _smooth(*mesh.p), at) - _smooth(*at.T)))
    rates = np.log2(np.array([e.max() for e in errors[:-1]]) / [e.max() for e in errors[1:]])
    assert np.all(rates > 2.6), rates  # P1's is 2


def _orientation(x, y):
    """A unit-trace PSD field that turns from isotropic to aligned across the height."""
    s = np.clip(y / HEIGHT, 0, 1) * (0.8 + 0.2 * np.sin(4 * x))
    angle = 2.0 * x + y
    p = np.stack([np.cos(angle), np.sin(angle), np.zeros_like(x)], axis=-1)
    aligned = np.einsum("ni,nj->nij", p, p)
    return (1 - s)[:, None, None] * np.eye(3) / 3 + s[:, None, None] * aligned


def test_does_an_orientation_carried_through_many_remeshes_keep_its_shape():
    # ping-pong between two meshes of one domain, as ``fem.remesh`` does along a run: the error
    # against the exact field after many transfers, linear against recovered
    meshes = (_mesh(4, 1), _mesh(4, 2))
    exact = [_orientation(*m.p) for m in meshes]
    results = {}
    for name, interpolate in (("linear", interpolate_p1), ("recovered", orientation_at)):
        a = exact[0]
        for k in range(TRANSFERS):
            old, new = meshes[k % 2], meshes[(k + 1) % 2]
            a = interpolate(old, a, new.p.T)
        results[name] = np.abs(a - exact[TRANSFERS % 2]).max()
        assert np.allclose(np.trace(a, axis1=1, axis2=2), 1.0)
        assert np.linalg.eigvalsh(a)[:, 0].min() >= -1e-12
    assert results["recovered"] < 0.2 * results["linear"], results


def test_does_the_orientation_stay_positive_semi_definite_where_the_fit_overshoots():
    # rank-one tensors whose direction jumps between neighbouring columns: the quadratic fit
    # overshoots, and the linear interpolant must take over there
    mesh, at = _mesh(4, 3), _points()
    angle = np.where(np.floor(mesh.p[0] * 2**4) % 2 == 0, 0.0, 0.5 * np.pi)
    p = np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], axis=-1)
    a = np.einsum("ni,nj->nij", p, p)
    out = orientation_at(mesh, a, at)
    assert np.linalg.eigvalsh(out)[:, 0].min() >= -1e-12
    assert np.allclose(np.trace(out, axis1=1, axis2=2), 1.0)
    assert np.allclose(out, np.swapaxes(out, 1, 2))
