"""The numerical inf-sup test (verification.infsup) on pairs whose stability is known."""

import numpy as np
import pytest

from verification.infsup import unit_square


@pytest.mark.parametrize("enclosed", [False, True])
def test_is_taylor_hood_beta_bounded_away_from_zero_on_two_meshes(enclosed):
    beta = [unit_square("fem_p2p1", n, enclosed=enclosed) for n in (4, 8)]
    assert all(b.n_spurious == 0 for b in beta)
    # Taylor–Hood is inf-sup stable: β_h of the two meshes agree to a few per cent, and sit
    # well above zero (0.28 enclosed, 0.50 with traction-free top and side).
    assert min(b.beta for b in beta) > 0.2, [b.beta for b in beta]
    assert abs(beta[1].beta / beta[0].beta - 1) < 0.05, [b.beta for b in beta]


def test_does_plain_p1p0_on_a_structured_mesh_have_spurious_modes():
    # enclosed flow: 32 pressures against 21 free velocities on 4 × 4 quads, so at least
    # 32 − 21 − 1 (the constant, removed) = 10 pressures are invisible to the divergence
    res = unit_square("fem_p1p0_structured", 4, enclosed=True)
    assert res.n_spurious >= 10
    assert np.all(np.abs(res.eigenvalues[: res.n_spurious]) < 1e-12)


def test_does_the_p1p0_beta_decay_with_h_without_spurious_modes_when_the_top_is_free():
    coarse, fine = (unit_square("fem_p1p0_structured", n) for n in (4, 8))
    # about halves when h halves (β_h ~ h): locking, not a stable pair
    assert fine.beta < 0.6 * coarse.beta, (coarse.beta, fine.beta)


def test_does_the_stabilised_p1p0_pass():
    res = unit_square("fem_p1p0_stab", 8, enclosed=True)
    assert res.n_spurious == 0 and res.beta > 0.3
