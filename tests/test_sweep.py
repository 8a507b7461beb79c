"""Sweeps without Dask: overrides, case ids and hashes, the sweep file, one case, results."""

import csv
import io
import json
from pathlib import Path

import pytest

from nem.errors import InputError
from nem.io import SeriesWriter, header_for, read_summary
from nem.scene import SceneError, load_scene
from nem.sweep import METRICS
from nem.sweep.case import (
    CASE_FILE,
    MAX_ID_LENGTH,
    PARTIAL,
    Case,
    case_row,
    is_done,
    make_case_id,
    run_case,
    scene_hash,
)
from nem.sweep.overrides import flatten, parse_assignments, parse_value
from nem.sweep.plots import LABELS, plot_sweep
from nem.sweep.progress import CaseProgress
from nem.sweep.results import columns, csv_text, json_text
from nem.sweep.spec import SweepError, load_sweep, parse_sweep

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenes" / "paper_drop.toml"
TINY = {"geometry.nodes": 60, "time.steps": 2}  # a case of about a second


def sweep_of(tmp_path, **data):
    """A sweep on the paper drop from keyword tables, as if read from tmp_path/s.toml."""
    return parse_sweep({"scene": str(PAPER), **data}, tmp_path / "s.toml")


# --- overrides --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "value"),
    [("30", 30), ("0.05", 0.05), ("1e-3", 0.001), ("true", True), ('"linear"', "linear")],
)
def test_values_are_toml_scalars(text, value):
    assert parse_value(text) == value and type(parse_value(text)) is type(value)


def test_a_bare_word_is_a_string_but_arrays_and_junk_are_refused():
    assert parse_value("laplace") == "laplace"
    with pytest.raises(InputError, match="single value"):
        parse_value("[1, 2]")
    with pytest.raises(InputError, match="not a TOML value"):
        parse_value("1 2")


def test_assignments_name_the_bad_item():
    assert parse_assignments(["suspension.Np=30", "fluid.omega_rpm = 3000"]) == {
        "suspension.Np": 30,
        "fluid.omega_rpm": 3000,
    }
    with pytest.raises(InputError, match="section.field=value"):
        parse_assignments(["suspension.Np"])
    with pytest.raises(InputError, match="given twice"):
        parse_assignments(["time.steps=1", "time.steps=2"])
    with pytest.raises(InputError, match="--set time.steps"):
        parse_assignments(["time.steps=[1]"])


def test_nested_tables_flatten_to_dotted_keys():
    assert flatten({"time": {"steps": 10}, "suspension.Np": [0, 7]}) == {
        "time.steps": 10,
        "suspension.Np": [0, 7],
    }
    with pytest.raises(InputError, match="time.steps is given twice"):
        flatten({"time": {"steps": 10}, "time.steps": 5})


# --- case ids and hashes ----------------------------------------------------------------------


def test_case_ids_are_readable_and_stable():
    point = {"suspension.Np": 7.0, "suspension.Dr": 0.005}
    assert make_case_id("nem", point) == "nem__suspension.Np=7__suspension.Dr=0.005"
    assert make_case_id("nem", {}) == "nem"
    assert make_case_id("fem-p2p1", {"output.vtk": False}) == "fem-p2p1__output.vtk=false"


def test_case_ids_with_unsafe_or_many_characters_get_a_hash():
    odd = make_case_id("nem", {"description": "a/b c"})
    assert "/" not in odd and " " not in odd and odd.startswith("nem__description=a_b_c__")
    # the same text after sanitising, but a different point: the hashes tell them apart
    assert odd != make_case_id("nem", {"description": "a_b c"})
    long = make_case_id("nem", {f"nem.k{i}": 0.123456789 for i in range(10)})
    assert len(long) == MAX_ID_LENGTH - 10 + 2 + 8
    assert long == make_case_id("nem", {f"nem.k{i}": 0.123456789 for i in range(10)})


def test_scene_hash_is_recognised_from_the_summary_a_run_writes(tmp_path):
    scene = load_scene(PAPER).with_overrides({"suspension.Np": 30})
    SeriesWriter(tmp_path, header=header_for(scene, "fem-p2p1")).finish()
    summary = read_summary(tmp_path)
    assert scene_hash(summary["scene"], summary["solver"]) == scene_hash(
        scene.to_dict(), "fem-p2p1"
    )
    assert scene_hash(scene.to_dict(), "nem") != scene_hash(scene.to_dict(), "fem-p2p1")
    other = load_scene(PAPER).with_overrides({"suspension.Np": 31}).to_dict()
    assert scene_hash(other, "fem-p2p1") != scene_hash(scene.to_dict(), "fem-p2p1")


# --- the sweep file ---------------------------------------------------------------------------


def test_a_sweep_is_the_product_of_its_grid_times_its_solvers(tmp_path):
    sweep = sweep_of(
        tmp_path,
        solvers=["nem", "fem-p2p1"],
        set={"time": {"steps": 10}},
        grid={"suspension.Np": [0, 7, 30], "suspension.Dr": [0.005, 0.05]},
    )
    assert len(sweep.cases) == 3 * 2 * 2
    first, second = sweep.cases[:2]
    assert (first.solver, second.solver) == ("nem", "fem-p2p1")
    assert first.point == {"suspension.Np": 0, "suspension.Dr": 0.005}
    assert sweep.cases[2].point == {"suspension.Np": 0, "suspension.Dr": 0.05}
    assert first.scene["time"]["steps"] == 10 and first.scene["suspension"]["Np"] == 0.0
    assert (
        sweep.cases[-1].scene["suspension"] | {"Np": 30.0, "Dr": 0.05}
        == (sweep.cases[-1].scene["suspension"])
    )
    assert len({case.case_id for case in sweep.cases}) == len(sweep.cases)
    assert len({case.scene_hash for case in sweep.cases}) == len(sweep.cases)


def test_the_scene_path_is_relative_to_the_sweep_file(tmp_path):
    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "drop.toml").write_text(PAPER.read_text())
    (tmp_path / "sweeps").mkdir()
    path = tmp_path / "sweeps" / "dr.toml"
    path.write_text('scene = "../scenes/drop.toml"\n[grid]\n"suspension.Dr" = [0.001, 0.05]\n')
    sweep = load_sweep(path)
    assert sweep.scene_path == (tmp_path / "scenes" / "drop.toml").resolve()
    assert [c.case_id for c in sweep.cases] == [
        "nem__suspension.Dr=0.001",
        "nem__suspension.Dr=0.05",
    ]


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (
            {"grid": {"suspension.Npp": [1]}},
            "case nem__suspension.Npp=1: suspension.Npp is not a "
            "known key: allowed keys are Np, Dr, k, closure, aspect_ratio",
        ),
        (
            {"grid": {"suspension.Np": [0, -1]}},
            "case nem__suspension.Np=-1: suspension.Np = -1 is not allowed: must be >= 0",
        ),
        (
            {"grid": {"suspension.Np": []}},
            "grid.suspension.Np = [] is not allowed: must be a non-empty list",
        ),
        (
            {"grid": {"suspension.Np": 7}},
            "grid.suspension.Np = 7 is not allowed: must be a non-empty list",
        ),
        ({"grid": {"suspension.Np": [[1, 2]]}}, "each entry must be a single value"),
        ({"grid": {"suspension.Np": [1, 1]}}, "a value repeats"),
        ({"solvers": ["nem", "fdm"]}, "solver 'fdm' is not known: choose from fem-mini, fem-p1p0,"),
        ({"solvers": []}, "solvers = [] is not allowed"),
        ({"set": {"time.steps": [1, 2]}}, "set.time.steps = [1, 2] is not allowed: a single value"),
        ({"set": {"time.dt": -1}}, "[set]: time.dt = -1 is not allowed: must be > 0 [s]"),
        ({"set": {"time.steps": 2}, "grid": {"time.steps": [1, 2]}}, "in both [set] and [grid]"),
        ({"grids": {}}, "grids is not a known key: allowed keys are scene, solvers, set, grid"),
    ],
)
def test_bad_sweeps_are_refused_before_anything_runs(tmp_path, data, message):
    with pytest.raises(SweepError) as caught:
        sweep_of(tmp_path, **data)
    assert message in str(caught.value)
    assert str(caught.value).startswith(f"sweep {tmp_path / 's.toml'}: ")


def test_a_missing_scene_or_sweep_file_is_refused(tmp_path):
    with pytest.raises(SweepError, match="scene = 'none.toml': no such file"):
        parse_sweep({"scene": "none.toml"}, tmp_path / "s.toml")
    with pytest.raises(SweepError, match="scene is missing"):
        parse_sweep({}, tmp_path / "s.toml")
    with pytest.raises(SweepError, match="cannot read the file"):
        load_sweep(tmp_path / "nothing.toml")


def test_the_example_sweeps_are_valid():
    dr = load_sweep(ROOT / "scenes" / "sweeps" / "paper_drop_Dr.toml")
    assert [c.scene["suspension"]["Dr"] for c in dr.cases] == [0.001, 0.005, 0.05]
    assert {c.scene["suspension"]["Np"] for c in dr.cases} == {7.0}
    grid = load_sweep(ROOT / "scenes" / "sweeps" / "solver_resolution.toml")
    assert len(grid.cases) == len(grid.solvers) * len(grid.grid["geometry.nodes"]) >= 4
    dry = load_sweep(ROOT / "scenes" / "sweeps" / "dry_thickness_speed.toml")
    assert {c.solver for c in dry.cases} == {"lubrication"} and len(dry.cases) >= 4
    assert {c.scene["evaporation"]["rate"] for c in dry.cases} == {5e-7}  # constant E


# --- one case, its folder and its row ---------------------------------------------------------


def tiny_case(tmp_path, **overrides) -> Case:
    return sweep_of(tmp_path, set={**TINY, **overrides}).cases[0]


def test_a_case_runs_into_a_complete_folder_and_is_then_done(tmp_path):
    case = tiny_case(tmp_path)
    row = run_case(case, str(tmp_path))
    folder = tmp_path / case.case_id
    assert row["status"] == "ok" and row["reason"] is None and row["steps"] == 2
    assert row["t_end"] == pytest.approx(0.02) and row["history"]["t"] == [0.0, 0.01, 0.02]
    assert 0 < row["h_axis"] < 1e-3  # the centre thins from H = 1 mm
    summary = read_summary(folder)
    assert row["h_axis"] == summary["steps"][-1]["h_axis"]
    volumes = [s["volume"] for s in summary["steps"]]
    assert row["volume_drift"] == pytest.approx(volumes[-1] / volumes[0] - 1)
    assert row["min_eig_a"] == min(s["min_eig_a"] for s in summary["steps"])
    assert (folder / "series.pvd").exists() and len(list(folder.glob("step_*.vtu"))) == 3
    assert json.loads((folder / CASE_FILE).read_text())["scene_hash"] == case.scene_hash
    assert list((tmp_path / PARTIAL).iterdir()) == []  # nothing left of the attempt
    assert is_done(folder, case)
    assert not is_done(folder, tiny_case(tmp_path, **{"time.steps": 3}))  # another scene


def test_a_running_or_foreign_folder_is_not_done(tmp_path):
    case = tiny_case(tmp_path)
    run_case(case, str(tmp_path))
    folder = tmp_path / case.case_id
    summary = json.loads((folder / "summary.json").read_text())
    (folder / "summary.json").write_text(json.dumps({**summary, "status": "running"}))
    assert not is_done(folder, case)
    (folder / "summary.json").write_text(json.dumps(summary))
    assert is_done(folder, case)
    (folder / CASE_FILE).unlink()
    assert not is_done(folder, case)


def test_a_blow_up_is_a_failed_case_with_its_reason(tmp_path):
    case = tiny_case(tmp_path, **{"time.dt": 10.0})  # nodes would move tens of spacings
    row = run_case(case, str(tmp_path))
    assert row["status"] == "failed" and "spacings" in row["reason"]
    assert read_summary(tmp_path / case.case_id)["status"] == "failed"
    assert not is_done(tmp_path / case.case_id, case)


def test_a_case_that_cannot_start_is_a_failed_case(tmp_path, monkeypatch):
    import nem.registry

    def refuse(scene, name):
        raise InputError("this solver refuses the scene")

    monkeypatch.setattr(nem.registry, "make_stepper", refuse)
    case = tiny_case(tmp_path)
    row = run_case(case, str(tmp_path))
    assert row["status"] == "failed"
    assert row["reason"] == "InputError: this solver refuses the scene"
    assert row["steps"] is None and row["history"] == {"t": [], "h_axis": []}
    assert case_row(tmp_path / case.case_id) == row


def test_results_name_every_grid_key_and_plots_are_written(tmp_path):
    sweep = sweep_of(tmp_path, set=TINY, grid={"suspension.Np": [0, 7], "time.dt": [0.01, 10.0]})
    rows = [{**run_case(case, str(tmp_path)), "resumed": False} for case in sweep.cases]
    table = list(csv.DictReader(io.StringIO(csv_text(sweep, rows))))
    assert list(table[0]) == columns(sweep)
    assert list(table[0])[:4] == ["case_id", "solver", "suspension.Np", "time.dt"]
    # one list of end-of-run figures: the csv columns, the plot labels, ``--plot``'s choices
    assert list(table[0])[6:-1] == list(METRICS) == list(LABELS)
    assert [r["status"] for r in table] == ["ok", "failed", "ok", "failed"]
    assert table[2]["suspension.Np"] == "7" and table[2]["resumed"] == "false"
    assert float(table[2]["h_axis"]) == rows[2]["h_axis"]
    # a failed case reports the last step it reached: step 0, the initial height
    assert table[1]["steps"] == "0" and float(table[1]["h_axis"]) == pytest.approx(1e-3)
    data = json.loads(json_text(sweep, rows))
    assert data["grid"] == {"suspension.Np": [0, 7], "time.dt": [0.01, 10.0]}
    assert data["cases"][2]["scene"]["suspension"]["Np"] == 7.0
    written = plot_sweep(sweep, rows, tmp_path, ["h_axis", "max_eig_a"])
    names = [p.name for p in written]
    assert names == ["sweep_h_axis_t.png", "sweep_h_axis.png", "sweep_max_eig_a.png"]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in written)
    # no grid key: only the history
    lone = sweep_of(tmp_path, set=TINY)
    assert [p.name for p in plot_sweep(lone, rows[:1], tmp_path / "lone")] == ["sweep_h_axis_t.png"]


# --- progress ---------------------------------------------------------------------------------


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_prints_one_line_per_case_to_a_log():
    stream = io.StringIO()
    bar = CaseProgress(3, resumed=1, stream=stream)
    bar.update({"case_id": "nem__a=1", "status": "ok", "reason": None, "wall_s": 1.25})
    bar.update({"case_id": "nem__a=2", "status": "failed", "reason": "step 1: NaN", "wall_s": 2.0})
    bar.close()
    assert stream.getvalue() == (
        "[2/3] nem__a=1: ok (1.2 s)\n[3/3] nem__a=2: failed: step 1: NaN (2.0 s)\n"
    )
    assert bar.counts == {"ok": 2, "failed": 1}


def test_progress_bar_on_a_terminal():
    stream = FakeTerminal()
    bar = CaseProgress(4, stream=stream)
    bar.update({"case_id": "x", "status": "ok", "reason": None, "wall_s": 1.0})
    assert "cases 1/4 [#####---------------]  ok 1  failed 0  resumed 0" in stream.getvalue()
    assert bar.line(10.0).endswith("10 s  ETA 30 s")
    bar.close()
    assert stream.getvalue().endswith("\n")


def test_a_bad_base_scene_is_reported_against_its_own_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(PAPER.read_text().replace("viscosity = 10.0", "viscosity = -1.0"))
    with pytest.raises(SceneError, match=r"scene .*bad.toml: fluid.viscosity = -1.0 is not"):
        parse_sweep({"scene": "bad.toml"}, tmp_path / "s.toml")
