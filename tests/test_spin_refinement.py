"""The refinement command of the 60 s spin (``verification.spin_refinement``), on a short spin."""

from __future__ import annotations

import json

import numpy as np
import pytest

from verification.spin_refinement import main


def test_does_the_refinement_command_print_one_slope_per_node_count(capsys):
    """Two node counts of a 3 s spin: one JSON line each, on about the asked node count, with
    a late slope of h⁻² within 5 % of EBP's 4K (the Newtonian centre thins at EBP's rate) and the
    volume kept by the correction."""
    assert main(["nem", "120", "200", "--set", "time.end=3.0", "--set", "suspension.Np=0"]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert all(abs(r["nodes"] - n) < 0.2 * n for r, n in zip(lines, (120, 200), strict=True))
    for r in lines:
        assert r["status"] == "ok" and r["t_end"] == 3.0 and r["nodes_max"] >= r["nodes"]
        assert np.isfinite(r["slope_over_4K"]) and abs(r["slope_over_4K"] - 1.0) < 0.05
        assert abs(r["drift"]) < 1e-6


def test_do_halved_step_limits_take_more_steps_to_the_same_slope(capsys):
    """``--limits 0.5`` halves every per-step limit: a 3 s Newtonian spin takes more steps, and
    its late slope stays within 5 % of 4K; h_axis at 10 s and later is nan (the spin ended)."""
    common = ["nem", "120", "--set", "time.end=3.0", "--set", "suspension.Np=0"]
    assert main(common) == 0 and main([*common, "--limits", "0.5"]) == 0
    whole, half = (json.loads(x) for x in capsys.readouterr().out.splitlines())
    assert (whole["limits"], half["limits"]) == (1.0, 0.5)
    assert half["steps"] > whole["steps"]
    assert abs(half["slope_over_4K"] - 1.0) < 0.05
    assert all(np.isnan(r["h_axis@10s"]) for r in (whole, half))


def test_is_a_step_limit_factor_that_is_not_positive_refused():
    with pytest.raises(ValueError, match="limits"):
        main(["nem", "120", "--limits", "0"])
