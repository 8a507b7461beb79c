"""Triangulating a cloud, and taking its natural neighbours, in a metric (``nem.metric``).

A thin film's cloud keeps its layers while it thins, so its columns end up many layer spacings
apart; in the coordinates (r/s_r, z/s_z) it is isotropic again. An affine change of coordinates
keeps linear fields linear, so Sibson in the metric is still linear-complete in (r, z).
"""

from __future__ import annotations

import numpy as np
import pytest

from nem.errors import InputError
from nem.geometry.alpha_shape import alpha_shape
from nem.geometry.boundary import rectangle_sides
from nem.interp import sibson
from nem.solver.stokes import pressure_jump_matrix
from verification.stretched_film import FILM_H, FILM_R, compare, stretched_lattice


def test_is_the_euclidean_metric_the_plain_alpha_shape():
    x, _ = stretched_lattice(4, 1.0, 0.2)
    plain, euclid = alpha_shape(x, 1.5), alpha_shape(x, 1.5, metric=(1.0, 1.0))
    np.testing.assert_array_equal(plain.triangles, euclid.triangles)
    assert (plain.area, plain.volume) == (euclid.area, euclid.volume)
    jumps = [pressure_jump_matrix(d, 0.01, eta=2.0).toarray() for d in (plain, euclid)]
    np.testing.assert_array_equal(*jumps)


@pytest.mark.parametrize("metric", [(0.0, 1.0), (np.nan, 1.0), (1.0,), (1.0, -2.0)])
def test_is_a_bad_metric_refused_naming_it(metric):
    x, _ = stretched_lattice(3, 1.0, 0.0)
    with pytest.raises(InputError, match="metric"):
        alpha_shape(x, 1.5, metric=metric)


def test_does_a_jittered_stretched_film_in_its_metric_keep_the_whole_film():
    x, s = stretched_lattice(4, 10.0, 0.3)
    domain = alpha_shape(x, 1.5, metric=s)
    assert domain.metric == tuple(s)
    np.testing.assert_array_equal(domain.nodes, x)  # the domain itself is physical
    assert domain.area == pytest.approx(FILM_R * FILM_H, rel=1e-12)
    assert len(domain.orphans) == 0


def test_does_sibson_in_a_metric_reproduce_linear_fields_in_r_and_z():
    x, s = stretched_lattice(4, 10.0, 0.3)
    domain = alpha_shape(x, 1.5, metric=s)
    rng = np.random.default_rng(3)
    points = rng.uniform([0.05, 0.05], [0.95, 0.95], (200, 2)) * [FILM_R, FILM_H]
    f = lambda p: 0.3 + 2.0 * p[:, 0] / FILM_R - 5.0 * p[:, 1] / FILM_H  # noqa: E731
    phi = sibson(x, points, domain)
    np.testing.assert_allclose(phi.values.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(phi.values @ f(x), f(points), atol=1e-11)
    np.testing.assert_allclose(phi.dr @ f(x), 2.0 / FILM_R, rtol=1e-9)
    np.testing.assert_allclose(phi.dz @ f(x), -5.0 / FILM_H, rtol=1e-9)


def test_is_sibson_in_a_uniform_metric_the_euclidean_one():
    x, _ = stretched_lattice(3, 1.0, 0.3)
    points = x[:-1] * 0.7 + x[1:] * 0.3
    points = points[(points[:, 0] < FILM_R) & (points[:, 1] < FILM_H)]
    plain = sibson(x, points, alpha_shape(x, 1.5))
    scaled = sibson(x, points, alpha_shape(x, 1.5, metric=(3e-5, 3e-5)))
    for a, b in ((plain.values, scaled.values), (plain.dr, scaled.dr), (plain.dz, scaled.dz)):
        np.testing.assert_allclose(b.toarray(), a.toarray(), rtol=1e-9, atol=1e-9 * abs(a).max())


def test_does_nem_in_the_metric_keep_its_error_on_a_stretched_film():
    """The EBP film on 4 layers: NEM's velocity error with columns 10 layer spacings apart is
    within twice its error on the isotropic cloud, and the centre's thinning rate within 2 %
    (``verification.stretched_film --metric``)."""
    iso, stretched = ({r["method"]: r for r in compare(4, a, 0.0, True)} for a in (1.0, 10.0))
    assert stretched["nem"]["status"] == "ok"
    assert stretched["nem"]["velocity_l2"] < 2.0 * iso["nem"]["velocity_l2"]
    assert abs(stretched["nem"]["rate_error"]) < 2e-2


@pytest.mark.parametrize(("film_aspect", "metric_aspect"), [(4.0, 4.0), (40.0, 10.0)])
def test_does_the_spacing_metric_follow_the_median_target_capped(film_aspect, metric_aspect):
    """``nem.metric = "spacing"``: the stepper's α-shapes are triangulated in the median target
    spacing, its aspect capped at ``METRIC_MAX_ASPECT``; the memo still compares the physical
    target, and the domain judges triangles by it as the Euclidean one does."""
    from nem.scene import load_scene
    from nem.solver.cloud_edits import METRIC_MAX_ASPECT, CloudEdits

    assert METRIC_MAX_ASPECT == 10.0  # the cap the second case checks
    scene = load_scene("scenes/paper_drop_60s.toml").with_overrides({"nem.metric": "spacing"})
    edits = CloudEdits(scene.nem, local=True, spacing=1e-5)
    x, s = stretched_lattice(4, film_aspect, 0.2)
    target = np.tile(s, (len(x), 1))
    sides = rectangle_sides(x, FILM_R, FILM_H)
    inside = ~(sides["top"] | sides["lateral"])  # a run's interior mask: all but the surface
    domain = edits.shape(x, target, inside)
    assert domain.metric[0] / domain.metric[1] == pytest.approx(metric_aspect, rel=1e-12)
    assert edits.shape(x.copy(), target.copy(), inside.copy()) is domain
    np.testing.assert_allclose(domain.spacing, target, rtol=1e-12)
    assert domain.area == pytest.approx(FILM_R * FILM_H, rel=1e-12) and not len(domain.orphans)
