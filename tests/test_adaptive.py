"""Time by end time, steps chosen by the flow: scene fields, the driver's schedule, the criteria.

The driver is tested with a stand-in stepper whose proposals and refusals the test sets, so the
schedule (bounds, growth, landing on output times and the end, retries, the smallest step) is
checked exactly; the criteria are checked against the exact Emslie–Bonner–Peck film.
"""

import importlib
import math

import numpy as np
import pytest

from nem.driver import GROWTH, Schedule, run
from nem.errors import StepRejected
from nem.io import Snapshot, read_summary
from nem.scene import SceneError, load_scene, parse_scene
from nem.solver.stepper import NemStepper
from nem.solver.timestep import TimeStep, largest_step, proposed_step, shear_bound
from tests.test_scene import variant


def adaptive(**time):
    """The test scene with ``end`` and adaptive steps (``time`` overrides)."""
    fields = {"dt": 0.1, "steps": None, "end": 1.0, "adaptive": True, **time}
    data = variant()
    data["time"] = {k: v for k, v in fields.items() if v is not None}
    return parse_scene(data)


class Scripted:
    """A stepper whose proposals are ``proposals(t)`` and which refuses any step > ``limit``."""

    name = "scripted"

    def __init__(self, proposal=lambda t: 0.3, limit=math.inf):
        self.proposal, self.limit, self.t = proposal, limit, 0.0
        self.attempts: list[float] = []

    def header(self):
        return {
            "solver": self.name,
            "parameters": dict.fromkeys(("viscosity", "density", "omega", "Np", "Dr", "k"), 1.0),
            "scene": {},
        }

    def solve(self):
        pass

    def propose_dt(self):
        return TimeStep(self.proposal(self.t), "scripted")

    def advance(self, dt):
        self.attempts.append(dt)
        if dt > self.limit:
            raise StepRejected(f"dt {dt:g} > {self.limit:g}", 0.9 * self.limit)
        self.t += dt

    def snapshot(self):
        record = dict.fromkeys(("h_axis", "volume", "max_speed", "min_eig_a", "max_eig_a"), 1.0)
        points = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
        return Snapshot(points, np.array([[0, 1, 2]]), {}, {**record, "n_nodes": 3})


# -- scene fields --------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("time", "field"),
    [
        ({"dt": 0.1, "steps": 3, "end": 1.0}, "time.end"),
        ({"dt": 0.1}, "time.steps"),
        ({"dt": 0.1, "steps": 3, "adaptive": True}, "time.adaptive"),
        ({"dt": 0.1, "end": 1.0, "dt_min": 1e-3}, "time.dt_min"),
        ({"dt": 0.1, "end": 1.0, "adaptive": True, "dt_min": 0.1}, "time.dt_min"),
        ({"dt": 0.1, "end": -1.0}, "time.end"),
        ({"dt": 0.1, "end": 1.0, "adaptive": 1}, "time.adaptive"),
        ({"dt": 0.1, "end": 1.0, "shear_per_step": 0.0}, "time.shear_per_step"),
        ({"dt": 0.1, "end": 1.0, "spacings_per_step": 6.0}, "time.spacings_per_step"),
        ({"dt": 0.1, "end": 1.0, "orientation_per_step": 2.0}, "time.orientation_per_step"),
    ],
)
def test_bad_time_fields_are_refused_naming_the_field(time, field):
    data = variant()
    data["time"] = time
    with pytest.raises(SceneError) as caught:
        parse_scene(data)
    assert caught.value.field == field, caught.value


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"output": {"every": 2, "interval": 0.5}}, "output.every"),
        ({"output": {"interval": 0.0}}, "output.interval"),
        ({"nem": {"remove_length": 0.8}}, "nem.remove_length"),
        ({"nem": {"spacing": "global"}}, "nem.spacing"),
    ],
)
def test_bad_output_and_cloud_fields_are_refused(changes, field):
    with pytest.raises(SceneError) as caught:
        parse_scene(variant(**changes))
    assert caught.value.field == field


def test_end_replaces_steps_in_an_override_and_round_trips():
    scene = parse_scene(variant())
    long = scene.with_overrides({"time.end": 60.0, "time.adaptive": True, "time.dt": 1.0})
    assert (long.time.steps, long.time.t_end, long.time.smallest_step) == (None, 60.0, 1e-6)
    assert parse_scene(long.to_dict()) == long
    back = long.with_overrides({"time.steps": 5, "time.adaptive": False})
    assert (back.time.end, back.time.t_end) == (None, 5.0)


# -- the schedule ------------------------------------------------------------------------
def test_does_a_fixed_step_run_to_an_end_time_land_on_it():
    data = variant()
    data["time"] = {"dt": 0.03, "end": 0.1}
    scene = parse_scene(data)
    result = run(scene, Scripted(), None, progress=False)
    dts = [r["dt"] for r in result.records[1:]]
    assert dts[:3] == [0.03, 0.03, 0.03] and dts[3] == pytest.approx(0.01, rel=1e-12)
    assert result.records[-1]["t"] == 0.1 and scene.time.fixed_steps == 4


def test_does_a_fixed_step_count_keep_t_as_step_times_dt():
    result = run(parse_scene(variant()), Scripted(), None, progress=False)
    assert [r["t"] for r in result.records] == [k * 0.01 for k in range(31)]


def test_do_adaptive_steps_follow_the_proposal_within_the_largest_step():
    scene = adaptive(dt=0.25, end=2.0)
    stepper = Scripted(proposal=lambda t: 0.05 if t < 0.5 - 1e-9 else 1.0)
    result = run(scene, stepper, None, progress=False)
    records = result.records[1:]
    assert result.status == "ok" and result.records[-1]["t"] == 2.0
    for r in records:
        assert r["dt"] <= 0.25 * (1 + 1e-12)
    first = [r for r in records if r["t"] <= 0.5 + 1e-9]
    assert all(r["dt"] == pytest.approx(0.05) for r in first)
    # after the proposal jumps, the step grows by at most GROWTH per step up to time.dt
    later = [r["dt"] for r in records if r["t"] > 0.5 + 1e-9]
    assert later[0] == pytest.approx(GROWTH * 0.05)
    assert {r["dt_criterion"] for r in records} >= {"scripted", "growth", "dt"}


def test_does_output_interval_write_frames_at_its_multiples(tmp_path):
    scene = adaptive(dt=0.25).with_overrides({"output.interval": 0.3, "output.vtk": False})
    result = run(scene, Scripted(proposal=lambda t: 0.07), tmp_path, progress=False)
    written = [s["t"] for s in read_summary(tmp_path)["steps"]]
    assert written == pytest.approx([0.0, 0.3, 0.6, 0.9, 1.0], abs=1e-12)
    assert len(result.records) > len(written)  # every step is in the records
    # the steps land on the output times exactly and never leave a sliver
    times = [r["t"] for r in result.records]
    assert {0.3, 0.6, 0.9} <= set(np.round(times, 12))
    assert min(r["dt"] for r in result.records[1:]) > 0.07 / 2 - 1e-12


def test_is_a_rejected_step_retried_smaller_and_never_written(tmp_path):
    scene = adaptive(dt=0.5).with_overrides({"output.vtk": False})
    stepper = Scripted(proposal=lambda t: 0.4, limit=0.15)
    result = run(scene, stepper, tmp_path, progress=False)
    assert result.status == "ok"
    assert all(r["dt"] <= 0.15 for r in result.records[1:])
    assert result.records[1]["rejected"] >= 1 and "> 0.15" in result.records[1]["rejected_reason"]
    summary = read_summary(tmp_path)
    assert [s["step"] for s in summary["steps"]] == [r["step"] for r in result.records]
    assert all(s["dt"] <= 0.15 for s in summary["steps"][1:])
    # the stepper saw every attempt; time advanced only by the accepted ones
    assert stepper.t == pytest.approx(1.0) and max(stepper.attempts) > 0.15


def test_does_a_step_below_dt_min_stop_the_run_with_the_reason():
    scene = adaptive(dt=0.5, dt_min=1e-3)
    result = run(scene, Scripted(proposal=lambda t: 0.4, limit=0.0), None, progress=False)
    assert result.status == "failed"
    assert "below time.dt_min" in result.reason and "rejected attempts" in result.reason
    assert len(result.records) == 1


def test_does_a_first_proposal_below_dt_min_stop_the_run_with_the_reason():
    scene = adaptive(dt=0.5, dt_min=1e-3)
    result = run(scene, Scripted(proposal=lambda t: 1e-4), None, progress=False)
    assert result.status == "failed"
    assert "Δt = 0.0001 s (scripted) is below time.dt_min" in result.reason
    assert "rejected" not in result.reason


def test_is_an_output_interval_below_the_smallest_step_refused():
    with pytest.raises(SceneError) as caught:
        adaptive(dt=0.5).with_overrides({"output.interval": 1e-7})
    assert caught.value.field == "output.interval" and "5e-07" in str(caught.value)
    adaptive(dt=0.5).with_overrides({"output.interval": 5e-7})  # the smallest step itself is fine


def test_is_a_rejected_step_a_blow_up_of_a_fixed_step_run():
    result = run(parse_scene(variant()), Scripted(limit=0.001), None, progress=False)
    assert result.status == "failed" and "> 0.001" in result.reason


def test_schedule_two_even_steps_instead_of_a_sliver():
    scene = adaptive(dt=1.0, end=1.0)
    schedule = Schedule(scene.time, scene.output)
    step = schedule.next_step(0.5, TimeStep(0.3, "shear"), None)
    assert step == TimeStep(0.25, "shear")  # 0.5 left: 0.3 + 0.2 would follow; 0.25 twice
    assert schedule.next_step(0.75, TimeStep(0.3, "shear"), 0.25) == TimeStep(0.25, "end")


# -- the criteria --------------------------------------------------------------------------
def test_largest_step_names_the_binding_bound_and_ignores_unusable_ones():
    assert largest_step({"a": 2.0, "b": 0.5, "c": math.inf}) == TimeStep(0.5, "b")
    assert largest_step({"a": math.inf, "b": math.nan}) == TimeStep(math.inf, "none")


def test_does_the_shear_bound_of_simple_shear_equal_limit_over_the_shear_rate():
    L = np.zeros((4, 3, 3))
    L[:, 0, 2] = [0.5, 2.0, 1.0, 0.0]  # ∂v_r/∂z
    assert shear_bound(L, 0.5) == pytest.approx(0.25)


def test_does_the_nem_shear_criterion_see_the_wall_shear_rate_of_the_ebp_film():
    # EBP: |L| peaks at the plate at r = R, where only ∂v_r/∂z = ρω²R h/η is not zero
    scene = load_scene("scenes/flat_film.toml").with_overrides({"geometry.nodes": 300})
    stepper = NemStepper(scene)
    stepper.solve()
    f, g = scene.fluid, scene.geometry
    wall = f.density * f.omega**2 * g.radius * g.height / f.viscosity
    L = stepper.velocity_gradient()
    # the SCNI gradient is a mean over the node's cell: at the plate it averages
    # ∂v_r/∂z = γ̇_w (1 - z/h) over a cell of about half a spacing
    cell = stepper.spacing / g.height
    assert np.linalg.norm(L, axis=(1, 2)).max() == pytest.approx(wall * (1 - cell / 4), rel=0.05)
    proposal = stepper.propose_dt()
    bound = scene.time.shear_per_step / np.linalg.norm(L, axis=(1, 2)).max()
    assert proposal.dt <= bound * (1 + 1e-12)


def test_does_a_rejected_nem_step_restore_the_state(monkeypatch):
    scene = load_scene("scenes/paper_drop.toml").with_overrides({"geometry.nodes": 200})
    stepper = NemStepper(scene)
    stepper.solve()
    nodes, a, solution = stepper.nodes.copy(), stepper.a.copy(), stepper.solution
    from nem.errors import BlowUp

    def torn(*args):
        raise BlowUp("test: the film tore")

    monkeypatch.setattr(stepper, "solve", torn)
    with pytest.raises(StepRejected, match="film tore") as caught:
        stepper.advance(scene.time.dt)
    assert caught.value.retry_dt == pytest.approx(0.5 * scene.time.dt)
    np.testing.assert_array_equal(stepper.nodes, nodes)
    np.testing.assert_array_equal(stepper.a, a)
    assert stepper.solution is solution
    monkeypatch.undo()
    stepper.advance(scene.time.dt)  # and the restored state steps on as if nothing happened
    assert not np.array_equal(stepper.nodes, nodes)


def test_is_a_step_whose_carried_boundary_crosses_itself_refused_and_undone(monkeypatch):
    from nem.solver import cloud_edits

    scene = load_scene("scenes/paper_drop_60s.toml").with_overrides(
        {"geometry.nodes": 200, "suspension.Np": 0.0, "nem.carried_region": True}
    )
    stepper = NemStepper(scene)
    stepper.solve()
    stepper.advance(0.05)  # a first step, so the inside nodes are known
    nodes, volume = stepper.nodes.copy(), stepper.domain.volume
    monkeypatch.setattr(cloud_edits, "crosses_itself", lambda segments: True)
    with pytest.raises(StepRejected, match="carried boundary crosses itself") as caught:
        stepper.advance(0.05)
    assert caught.value.retry_dt == pytest.approx(0.025)
    np.testing.assert_array_equal(stepper.nodes, nodes)
    assert stepper.region is None
    monkeypatch.undo()
    stepper.advance(0.05)  # the restored state steps on
    assert stepper.domain.volume == pytest.approx(volume, rel=1e-3)
    # the region decides the surface triangles: with none inside it only the tie-backs keep
    # the surface nodes, and the film loses its surface layer
    alpha_shape_module = importlib.import_module("nem.geometry.alpha_shape")  # not the function
    monkeypatch.setattr(
        alpha_shape_module, "inside_polygon", lambda points, segments: np.zeros(len(points), bool)
    )
    stepper.advance(0.05)
    assert stepper.domain.volume < 0.9 * volume


@pytest.mark.parametrize("solver", ["nem", "fem-p2p1"])
def test_does_an_adaptive_run_of_the_drop_finish_at_its_end(tmp_path, solver):
    from nem.registry import make_stepper

    scene = load_scene("scenes/paper_drop.toml").with_overrides(
        {
            "geometry.nodes": 200,
            "time.end": 0.3,
            "time.dt": 1.0,
            "time.adaptive": True,
            "output.interval": 0.1,
            "output.vtk": False,
        }
    )
    result = run(scene, make_stepper(scene, solver), tmp_path, progress=False)
    assert result.status == "ok", result.reason
    assert result.records[-1]["t"] == 0.3
    criteria = {r["dt_criterion"] for r in result.records[1:]}
    assert criteria & {"shear", "displacement", "orientation"}, criteria
    written = [s["t"] for s in read_summary(tmp_path)["steps"]]
    assert written == pytest.approx([0.0, 0.1, 0.2, 0.3], abs=1e-12)


# -- the long-spin study's helpers ----------------------------------------------------------
def test_is_the_late_slope_of_an_ebp_film_exactly_4k_with_no_spread():
    from verification.study_spin_long import late_slope

    K, H = 1.68e6, 1e-3
    t = np.linspace(0.0, 60.0, 121)
    slope, spread = late_slope(t, H / np.sqrt(1.0 + 4.0 * K * H**2 * t))
    assert slope == pytest.approx(4.0 * K, rel=1e-10) and spread < 1e-9
    # a law still being approached: the two halves of the window disagree, and it says so
    slope, spread = late_slope(t, H / np.sqrt(1.0 + 4.0 * K * H**2 * t**1.1))
    assert spread > 0.01


def test_are_a_volume_shares_gross_parts_the_steps_that_added_and_took():
    from verification.study_spin_long import LongRun

    changes = [0.0, 0.3, -0.2, 0.4, -0.6]
    records = [{"volume": 2.0, "volume_remeshed": c} for c in changes]
    run_ = LongRun("r", "k", "nem", 0.0, "ok", None, records, 1.0, {})
    added, took = run_.share("volume_remeshed", "added"), run_.share("volume_remeshed", "took")
    assert (added, took) == pytest.approx((0.35, -0.4), abs=1e-15)
    assert run_.share("volume_remeshed") == pytest.approx(added + took, abs=1e-15)


def test_does_the_studies_guard_forward_the_adaptive_protocol():
    from verification.study_stability.runs import Guarded

    stepper = Scripted(proposal=lambda t: 0.125)
    assert Guarded(stepper).propose_dt() == TimeStep(0.125, "scripted")
    result = run(adaptive(), Guarded(stepper), None, progress=False)
    assert result.status == "ok" and result.records[-1]["t"] == 1.0


def test_is_the_proposed_step_the_tightest_criterion_with_orientation_only_when_a_evolves():
    from types import SimpleNamespace

    time = SimpleNamespace(shear_per_step=0.5, spacings_per_step=0.25, orientation_per_step=0.01)
    suspension = SimpleNamespace(k=1.0, Dr=0.0, closure="quadratic")
    L = np.zeros((2, 3, 3))
    L[:, 0, 2] = 2.0  # simple shear, |L| = 2: the shear bound is 0.25 s
    v = np.array([[0.5, 0.0], [0.25, 0.0]])  # 0.5 spacing/s: the displacement bound is 0.5 s
    spacing = np.ones((2, 2))
    assert proposed_step(time, L, v, spacing) == TimeStep(0.25, "shear")
    # isotropic a: da/dt = (2k/3) D, |D| = √2, so the orientation bound is 0.01 / (2√2/3) s
    a = np.broadcast_to(np.eye(3) / 3.0, (2, 3, 3)).copy()
    with_a = proposed_step(time, L, v, spacing, a=a, suspension=suspension)
    assert with_a.criterion == "orientation"
    assert with_a.dt == pytest.approx(0.01 / (2.0 * math.sqrt(2.0) / 3.0), rel=1e-12)


def test_is_a_solve_with_a_node_far_faster_than_the_step_before_refused(monkeypatch):
    import dataclasses

    from nem.solver import timestep as stepper_module

    scene = load_scene("scenes/paper_drop.toml").with_overrides({"geometry.nodes": 200})
    stepper = NemStepper(scene)
    stepper.solve()
    fastest = float(np.linalg.norm(stepper.solution.velocity, axis=1).max())
    solve_stokes = stepper._solve_stokes

    def one_node_jumps(*args, **kwargs):
        solution = solve_stokes(*args, **kwargs)
        velocity = solution.velocity.copy()
        velocity[-1] = [stepper_module.SPEED_JUMP * fastest, 0.0]
        return dataclasses.replace(solution, velocity=velocity)

    monkeypatch.setattr(stepper, "_solve_stokes", one_node_jumps)
    with pytest.raises(StepRejected, match="the fastest node of the step before"):
        stepper.advance(scene.time.dt)
    monkeypatch.undo()
    stepper.advance(scene.time.dt)  # an ordinary step is not refused


def test_does_the_ensembles_jitter_move_only_nodes_off_the_plate_and_axis_and_repeat():
    from verification.study_spin_ensemble import JITTER, jittered, spread

    nodes = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0], [2.0, 0.5]])
    np.testing.assert_array_equal(jittered(nodes, 0, 1.0), nodes)
    moved = jittered(nodes, 3, 2.0)
    np.testing.assert_array_equal(moved[:3], nodes[:3])  # axis, plate and their corner stay
    step = np.abs(moved[3:] - nodes[3:])
    assert np.all(step > 0.0) and np.all(step < 10 * JITTER * 2.0)
    np.testing.assert_array_equal(jittered(nodes, 3, 2.0), moved)
    assert not np.array_equal(jittered(nodes, 4, 2.0), moved)
    stats = spread([1.0, 2.0, 4.0])
    assert (stats["min"], stats["max"], stats["mean"]) == (1.0, 4.0, pytest.approx(7 / 3))
    assert stats["std"] == pytest.approx(np.std([1.0, 2.0, 4.0], ddof=1))
    assert spread([5.0])["std"] == 0.0
