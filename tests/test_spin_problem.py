"""The spin problem of the verdict study: sampling, errors and the two-method reference rule."""

import math

import pytest

from verification import spin_problem as spin
from verification.verdict import reference

TIMES = (0.05, 0.1)


@pytest.fixture(scope="module")
def tiny_run():
    """NEM on a coarse cloud of the 60 s scene, spun to 0.1 s."""
    return spin.spin_run("nem", 60, 0.1, TIMES)


def test_a_run_lands_on_every_sampling_time_and_has_every_quantity(tiny_run):
    assert tiny_run["status"] == "ok", tiny_run["reason"]
    assert set(tiny_run["values"]) == set(spin.quantities(TIMES))
    assert all(math.isfinite(v) and v > 0 for v in tiny_run["values"].values())
    # the drop thins at the centre and spreads: h_axis falls, the front moves out
    v = tiny_run["values"]
    assert v["h_axis@0.1s"] < v["h_axis@0.05s"]
    assert v["r_front@0.1s"] >= v["r_front@0.05s"]


def test_a_run_against_itself_has_zero_error(tiny_run):
    v = tiny_run["values"]
    assert all(e == 0.0 for e in spin.spin_errors(v, v).values())
    assert spin.spin_error(v, v) == 0.0


def test_errors_are_relative_and_a_missing_quantity_leaves_no_point():
    ref = {"h_axis@1s": 2.0, "r_front@1s": 4.0}
    err = spin.spin_errors({"h_axis@1s": 2.2, "r_front@1s": 3.0}, ref)
    assert err == pytest.approx({"h_axis@1s": 0.1, "r_front@1s": 0.25})
    assert spin.spin_error({"h_axis@1s": 2.2, "r_front@1s": 3.0}, ref) == pytest.approx(0.25)
    assert math.isnan(spin.spin_error({"h_axis@1s": 2.2, "r_front@1s": math.nan}, ref))


def test_sample_gives_nan_for_a_time_the_run_did_not_reach():
    records = [
        {"t": 0.0, "h_axis": 1.0, "r_contact": 2.0},
        {"t": 1.0, "h_axis": 0.5, "r_contact": 3.0},
    ]
    out = spin.sample(records, (1.0, 2.0))
    assert out["h_axis@1s"] == 0.5 and out["r_front@1s"] == 3.0
    assert math.isnan(out["h_axis@2s"]) and math.isnan(out["r_front@2s"])


@pytest.mark.parametrize("times", [(), (0.0, 1.0), (1.0, 1.5), (1.0, 3.0)])
def test_bad_sampling_times_are_refused(times):
    with pytest.raises(ValueError, match="times"):
        spin.spin_run("nem", 60, 2.0, times)


@pytest.mark.parametrize("quick", [True, False])
def test_the_studys_sampling_times_are_sampleable(quick):
    _, end, times, _ = spin.settings(quick)
    assert spin._sampleable(times, end)


def test_the_reference_agrees_only_when_every_quantity_does():
    same = reference({"nem": {"a": 1.0, "b": 2.0}, "pfem": {"a": 1.0 + 5e-5, "b": 2.0}})
    assert same["agree"] and same["ref"]["a"] == pytest.approx(1.0 + 2.5e-5)
    assert same["largest_diff"] == pytest.approx(5e-5, rel=1e-3)
    apart = reference({"nem": {"a": 1.0, "b": 2.0}, "pfem": {"a": 1.0, "b": 2.01}})
    assert not apart["agree"] and apart["diff"]["a"] == 0.0
    assert apart["largest_diff"] == pytest.approx(5e-3, rel=1e-2)
    failed = reference({"nem": {"a": 1.0}, "pfem": {"a": math.nan}})
    assert not failed["agree"] and math.isnan(failed["largest_diff"])
    with pytest.raises(ValueError, match="two methods"):
        reference({"nem": {"a": 1.0}})


def test_the_spin_reaches_the_verdict_table_as_no_verdict_when_references_differ():
    from verification.study_verdict import LEVELS, _table
    from verification.verdict import Point

    class Report:
        def __init__(self):
            self.figures = {}

        def figure(self, key, value):
            self.figures[key] = value

        def text(self, _):
            pass

        def table(self, *_):
            pass

    rep = Report()
    pts = {"nem": [Point(1e-5, (1.0, 1.1))], "pfem_p2p1": [Point(1e-5, (0.5, 0.6))]}
    lines = _table(rep, "spin", pts, draw=False)
    assert all("no verdict" in line for line in lines) and len(lines) == len(LEVELS)
    assert all(rep.figures[f"verdict.spin.{lv:g}.first"] is None for lv in LEVELS)


def test_the_verdicts_first_spin_repeat_is_the_shared_run_and_the_others_fresh(monkeypatch):
    from verification import study_verdict

    fresh = []
    monkeypatch.setattr(spin, "spin_run", lambda *a, fresh: fresh_calls(fresh))

    def fresh_calls(flag):
        fresh.append(flag)
        return {}

    call = study_verdict._first_shared("nem", 60, 1.0, (1.0,))
    for _ in range(3):
        call()
    assert fresh == [False, True, True]
