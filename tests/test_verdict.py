"""The verdict logic of verification.verdict on synthetic points."""

import math

import pytest

from verification.verdict import Point, fastest_below, references_agree, tied, verdict


def test_time_is_median_and_spread_is_max_over_min():
    p = Point(1e-4, (2.0, 1.0, 4.0))
    assert p.time == 2.0
    assert p.spread == 4.0


def test_fastest_below_takes_only_points_below_the_level():
    pts = [Point(2e-3, (0.1,)), Point(5e-4, (1.0,)), Point(1e-5, (3.0,)), Point(math.nan, (0.01,))]
    assert fastest_below(pts, 1e-3).time == 1.0
    assert fastest_below(pts, 1e-4).time == 3.0
    assert fastest_below(pts, 1e-6) is None


def test_first_to_reach_and_ratio_to_nem():
    pts = {
        "nem": [Point(5e-4, (2.0, 2.1, 1.9))],
        "fem": [Point(5e-4, (1.0, 1.05, 0.95))],
        "slow": [Point(2e-3, (0.1, 0.1, 0.1))],
    }
    v = verdict(pts, 1e-3)
    assert v["first"] == "fem"
    assert v["tied_with"] == []
    assert v["methods"]["fem"]["ratio"] == pytest.approx(0.5)
    assert v["methods"]["fem"]["tie_with_base"] is False
    assert v["methods"]["slow"]["time"] is None and v["methods"]["slow"]["ratio"] is None


def test_tie_when_the_ratio_is_inside_the_spread():
    a, b = Point(1e-4, (1.0, 1.2, 1.5)), Point(1e-4, (1.1, 1.1, 1.1))
    assert tied(a, b) and tied(b, a)  # ratio 1.2/1.1 inside spread 1.5
    assert not tied(Point(1e-4, (1.0, 1.01)), Point(1e-4, (2.0, 2.02)))
    v = verdict({"nem": [a], "pfem": [b]}, 1e-3)
    assert v["first"] == "pfem" and v["tied_with"] == ["nem"]
    assert v["methods"]["pfem"]["tie_with_base"] is True


def test_no_method_reaches_the_level():
    v = verdict({"nem": [Point(1e-2, (1.0,))]}, 1e-3)
    assert v["first"] is None and v["methods"]["nem"]["time"] is None


def test_references_agree_or_not():
    assert references_agree({"nem": 1.0, "pfem": 1.0 + 5e-5}) == (
        True,
        pytest.approx(5e-5, rel=1e-3),
    )
    agree, diff = references_agree({"nem": 1.0, "pfem": 1.001})
    assert not agree and diff == pytest.approx(1e-3, rel=1e-2)
    agree, diff = references_agree({"nem": 1.0, "pfem": math.nan})
    assert not agree and math.isnan(diff)


def test_the_verdict_study_is_registered_and_exposes_run():
    from verification import study_verdict
    from verification.__main__ import STUDIES

    assert "verdict" in STUDIES and callable(study_verdict.run)
