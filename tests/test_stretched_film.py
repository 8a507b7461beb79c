"""The stretched EBP film of ``verification.stretched_film``: does the stretch cost NEM?"""

from __future__ import annotations

import numpy as np
import pytest

from nem.geometry.boundary import rectangle_sides
from verification.stretched_film import FILM_H, FILM_R, compare, stretched_lattice


@pytest.mark.parametrize("aspect", [1.0, 5.0, 20.0])
def test_does_the_lattice_have_its_layers_and_aspect_and_keep_its_sides(aspect):
    x, s = stretched_lattice(4, aspect, 0.3)
    assert s[1] == pytest.approx(FILM_H / 4, rel=1e-14)
    assert s[0] / s[1] == pytest.approx(aspect, rel=1e-12)  # R / (h A / layers) is whole here
    sides = rectangle_sides(x, FILM_R, FILM_H)
    assert sides["plate"].sum() == sides["top"].sum() == round(FILM_R / s[0]) + 1
    assert sides["axis"].sum() == sides["lateral"].sum() == 5
    inner = ~np.logical_or.reduce(list(sides.values()))
    lattice, _ = stretched_lattice(4, aspect, 0.0)
    moved = np.abs(x[inner] - lattice[inner]) / s
    assert 0.0 < moved.max() <= 0.3


@pytest.mark.parametrize(
    ("layers", "aspect", "jitter", "field"),
    [(0, 1.0, 0.1, "layers"), (4, 0.0, 0.1, "aspect"), (4, 1.0, 0.5, "jitter")],
)
def test_is_a_bad_lattice_refused_naming_the_field(layers, aspect, jitter, field):
    with pytest.raises(ValueError, match=field):
        stretched_lattice(layers, aspect, jitter)


def test_do_both_methods_get_the_ebp_film_on_an_isotropic_cloud():
    lines = {line["method"]: line for line in compare(3, 1.0, 0.0)}
    for line in lines.values():
        assert line["status"] == "ok"
        assert line["area_fraction"] == pytest.approx(1.0, abs=1e-12)
    # P2–P1 holds v_r (quadratic) exactly and v_z (cubic) nearly; NEM is linear-complete only
    assert lines["pfem-p2p1"]["velocity_l2"] < 1e-3 and abs(lines["pfem-p2p1"]["rate_error"]) < 1e-2
    assert lines["nem"]["velocity_l2"] < 5e-2 and abs(lines["nem"]["rate_error"]) < 5e-2
