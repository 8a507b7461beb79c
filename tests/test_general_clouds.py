"""Natural-neighbour interpolation is a general 2-D tool: any finite cloud, anywhere in the plane.

Shape functions are invariant under translation of nodes and points together, so the same cloud
moved below the plate and behind the axis must give the same matrices (to round-off relative to
the shift); NaN, coincident, collinear and too-small clouds are still refused.
"""

import numpy as np
import pytest

from nem.errors import InputError
from nem.geometry.alpha_shape import alpha_shape
from nem.interp import laplace, sibson

RNG = np.random.default_rng(11)
NODES = RNG.random((200, 2))
POINTS = 0.1 + 0.8 * RNG.random((500, 2))
SHIFT = np.array([-3.25, -7.5])


@pytest.mark.parametrize("family", [sibson, laplace])
@pytest.mark.parametrize("with_domain", [False, True])
def test_does_a_translated_cloud_give_the_same_shape_functions(family, with_domain):
    def evaluate(offset):
        nodes = NODES + offset
        domain = alpha_shape(nodes, 50.0) if with_domain else None  # all of [0.1, 0.9]²
        return family(nodes, POINTS + offset, domain)

    here, there = evaluate(0.0), evaluate(SHIFT)
    for name in ("values", "dr", "dz"):
        a, b = getattr(here, name), getattr(there, name)
        scale = np.abs(a).max()
        # coordinates of size |SHIFT| ≈ 8 instead of ≤ 1 cost about that factor in round-off
        assert np.abs((a - b).toarray()).max() <= 1e-11 * scale, name


@pytest.mark.parametrize(
    ("nodes", "message"),
    [
        ([[-1, -1], [0, -1], [-1, 0], [0, np.nan]], "node 3 is not finite"),
        ([[-1, -1], [0, -1], [-1, 0], [0, -1]], "coincide"),
        ([[-1, -1], [-2, -2], [-3, -3]], "lie on one line"),
        ([[-1, -1], [0, -1]], "at least 3 nodes"),
    ],
)
def test_are_degenerate_clouds_still_refused_anywhere_in_the_plane(nodes, message):
    with pytest.raises(InputError, match=message):
        sibson(nodes, [[-0.5, -0.8]])
