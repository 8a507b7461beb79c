"""Run output: VTU/PVD/summary written atomically, readable back, schema enforced."""

import copy
import json
import os
import stat
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest
import pyvista

import nem.io
from nem.io import SeriesWriter, Snapshot, header_for, read_summary, validate_summary
from nem.scene import load_scene

SCENE = load_scene(Path(__file__).resolve().parents[1] / "scenes" / "paper_drop.toml")
HEADER = header_for(SCENE, "nem")


def snapshot(step: int, n: int = 6) -> Snapshot:
    rng = np.random.default_rng(step)
    points = rng.uniform(0.0, 1e-3, size=(n, 2))
    a = rng.uniform(size=(n, 3, 3))
    return Snapshot(
        points=points,
        triangles=np.array([[0, 1, 2], [2, 3, 4], [3, 4, 5]]),
        point_data={
            "velocity": rng.normal(size=(n, 3)),
            "pressure": rng.normal(size=n),
            "orientation": a.reshape(n, 9),
            "orientation_eigenvalues": rng.uniform(size=(n, 3)),
            "boundary": np.arange(n) % 3,
            "extra_field": rng.normal(size=n),
        },
        record={
            "h_axis": 1e-3 / (1 + step),
            "volume": 1.0,
            "max_speed": 0.1,
            "min_eig_a": 0.1,
            "max_eig_a": 0.5,
            "n_nodes": n,
            "alpha_changes": 2,
        },
    )


def write_run(out: Path, steps: int = 3, **kwargs) -> list[Snapshot]:
    writer = SeriesWriter(out, header=HEADER, **kwargs)
    snaps = [snapshot(i) for i in range(steps)]
    for i, snap in enumerate(snaps):
        writer.write_step(i, 0.01 * i, snap)
    writer.finish()
    return snaps


def test_vtu_reads_back_with_meshio_and_vtk(tmp_path):
    """nem.vtu's files, read by two independent readers (meshio, VTK through pyvista), give
    every point, triangle and field back bit for bit."""
    snaps = write_run(tmp_path)
    for i, snap in enumerate(snaps):
        mesh = meshio.read(tmp_path / f"step_{i:04d}.vtu")
        np.testing.assert_array_equal(mesh.points[:, :2], snap.points)
        np.testing.assert_array_equal(mesh.points[:, 2], 0.0)
        np.testing.assert_array_equal(mesh.cells_dict["triangle"], snap.triangles)
        for name, values in snap.point_data.items():
            np.testing.assert_array_equal(mesh.point_data[name], values, err_msg=name)
        assert mesh.point_data["orientation"].shape == (6, 9)
        grid = pyvista.read(tmp_path / f"step_{i:04d}.vtu")
        np.testing.assert_array_equal(grid.points[:, :2], snap.points)
        np.testing.assert_array_equal(grid.cells_dict[pyvista.CellType.TRIANGLE], snap.triangles)
        for name, values in snap.point_data.items():
            got = np.asarray(grid.point_data[name]).reshape(values.shape)
            np.testing.assert_array_equal(got, values, err_msg=name)


def test_pvd_lists_every_step_with_its_time(tmp_path):
    write_run(tmp_path, steps=4)
    root = ET.parse(tmp_path / "series.pvd").getroot()
    assert root.get("type") == "Collection"
    sets = root.findall("./Collection/DataSet")
    assert [d.get("file") for d in sets] == [f"step_{i:04d}.vtu" for i in range(4)]
    assert [float(d.get("timestep")) for d in sets] == [0.01 * i for i in range(4)]


def test_summary_validates_and_carries_header_and_records(tmp_path):
    write_run(tmp_path)
    summary = read_summary(tmp_path)
    assert summary["status"] == "ok" and summary["reason"] is None
    assert summary["solver"] == "nem"
    assert summary["parameters"]["omega"] == pytest.approx(2000 * 2 * np.pi / 60)
    assert summary["parameters"]["k"] == SCENE.suspension.k
    assert summary["scene"] == SCENE.to_dict()
    assert [s["step"] for s in summary["steps"]] == [0, 1, 2]
    assert summary["steps"][1]["alpha_changes"] == 2
    assert all(s["wall_s"] >= 0 for s in summary["steps"])


def test_is_the_summary_file_the_summary_after_every_step(tmp_path):
    """summary.json is assembled from records encoded once: is it, after each step and after
    finish, exactly the writer's summary (as json would write it whole)?"""
    writer = SeriesWriter(tmp_path, header=HEADER, write_vtk=False)
    assert json.loads((tmp_path / "summary.json").read_text()) == writer.summary
    for i in range(4):
        writer.write_step(i, 0.01 * i, snapshot(i))
        assert json.loads((tmp_path / "summary.json").read_text()) == writer.summary
    writer.finish("failed", "a reason")
    assert json.loads((tmp_path / "summary.json").read_text()) == writer.summary


def test_status_is_running_until_finish(tmp_path):
    writer = SeriesWriter(tmp_path, header=HEADER)
    writer.write_step(0, 0.0, snapshot(0))
    assert read_summary(tmp_path)["status"] == "running"
    writer.finish()
    assert read_summary(tmp_path)["status"] == "ok"
    with pytest.raises(RuntimeError):
        writer.write_step(1, 0.01, snapshot(1))


def test_no_vtk_writes_only_the_summary(tmp_path):
    write_run(tmp_path, write_vtk=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]
    assert len(read_summary(tmp_path)["steps"]) == 3


def test_failed_run_keeps_written_steps_and_reason(tmp_path):
    writer = SeriesWriter(tmp_path, header=HEADER)
    for i in range(2):
        writer.write_step(i, 0.01 * i, snapshot(i))
    with pytest.raises(ValueError, match="reason"):
        writer.finish("failed")
    writer.finish("failed", "step 2: node below the plate")
    summary = read_summary(tmp_path)
    assert summary["status"] == "failed"
    assert summary["reason"] == "step 2: node below the plate"
    assert len(summary["steps"]) == 2
    assert all((tmp_path / f"step_{i:04d}.vtu").is_file() for i in range(2))


def assert_no_temporaries(directory: Path) -> None:
    assert not [p.name for p in directory.iterdir() if p.name.startswith(".")]


def test_failed_replace_leaves_previous_files_intact(tmp_path, monkeypatch):
    writer = SeriesWriter(tmp_path, header=HEADER)
    writer.write_step(0, 0.0, snapshot(0))
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}

    def refuse(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", refuse)
    with pytest.raises(OSError, match="disk full"):
        writer.write_step(1, 0.01, snapshot(1))
    monkeypatch.undo()
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    assert_no_temporaries(tmp_path)
    assert len(read_summary(tmp_path)["steps"]) == 1


def test_writer_dying_mid_file_leaves_no_partial_file(tmp_path, monkeypatch):
    writer = SeriesWriter(tmp_path, header=HEADER)
    writer.write_step(0, 0.0, snapshot(0))
    pvd = (tmp_path / "series.pvd").read_text()

    def half_write(path, points, triangles, point_data):
        Path(path).write_text("<VTKFile partial")
        raise KeyboardInterrupt

    monkeypatch.setattr(nem.io, "write_vtu", half_write)
    with pytest.raises(KeyboardInterrupt):
        writer.write_step(1, 0.01, snapshot(1))
    assert not (tmp_path / "step_0001.vtu").exists()
    assert (tmp_path / "series.pvd").read_text() == pvd
    assert_no_temporaries(tmp_path)
    monkeypatch.undo()
    writer.finish("failed", "interrupted")
    assert meshio.read(tmp_path / "step_0000.vtu").points.shape == (6, 3)
    assert len(read_summary(tmp_path)["steps"]) == 1


def test_stale_steps_of_an_earlier_run_are_removed(tmp_path):
    write_run(tmp_path, steps=4)
    write_run(tmp_path, steps=2)
    assert sorted(p.name for p in tmp_path.glob("step_*.vtu")) == ["step_0000.vtu", "step_0001.vtu"]


def test_non_finite_record_values_become_null_in_strict_json(tmp_path):
    writer = SeriesWriter(tmp_path, header=HEADER)
    snap = snapshot(0)
    snap.record["max_speed"] = float("nan")
    snap.record["volume"] = np.float64(2.0)
    writer.write_step(0, 0.0, snap)

    def no_constants(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    data = json.loads((tmp_path / "summary.json").read_text(), parse_constant=no_constants)
    assert data["steps"][0]["max_speed"] is None
    assert data["steps"][0]["volume"] == 2.0


def test_record_missing_a_required_key_is_refused(tmp_path):
    writer = SeriesWriter(tmp_path, header=HEADER)
    snap = snapshot(0)
    del snap.record["h_axis"]
    with pytest.raises(ValueError, match="h_axis"):
        writer.write_step(0, 0.0, snap)
    assert read_summary(tmp_path)["steps"] == []


def test_snapshot_refuses_wrong_shapes():
    with pytest.raises(ValueError, match="orientation"):
        Snapshot(np.zeros((4, 2)), np.zeros((0, 3)), {"orientation": np.zeros((4, 3, 3))})
    with pytest.raises(ValueError, match="points"):
        Snapshot(np.zeros((4, 3)), np.zeros((0, 3)))
    with pytest.raises(ValueError, match="extra"):
        Snapshot(np.zeros((4, 2)), np.zeros((0, 3)), {"extra": np.zeros(5)})


def valid_summary() -> dict:
    return {
        **copy.deepcopy(HEADER),
        "status": "ok",
        "reason": None,
        "steps": [
            {"step": i, "t": 0.01 * i, "n_nodes": 6, "wall_s": 0.1}
            | {k: 1.0 for k in ("h_axis", "volume", "max_speed", "min_eig_a", "max_eig_a")}
            for i in range(2)
        ],
    }


def break_parameter(d):
    del d["parameters"]["Dr"]


def break_status(d):
    d["status"] = "done"


def break_order(d):
    d["steps"][1]["step"] = 0


def break_time(d):
    d["steps"][1]["t"] = -1.0


def break_record(d):
    del d["steps"][0]["volume"]


def break_count(d):
    d["steps"][0]["n_nodes"] = 6.0


def break_reason(d):
    d["status"] = "failed"


BREAKS = [break_parameter, break_status, break_order, break_time, break_record, break_count]


@pytest.mark.parametrize("breaker", [*BREAKS, break_reason], ids=lambda f: f.__name__)
def test_validate_summary_rejects_broken_summaries(breaker):
    data = json.loads(json.dumps(valid_summary()))
    validate_summary(data)
    breaker(data)
    with pytest.raises(ValueError, match="summary"):
        validate_summary(data)


def test_are_output_files_readable_like_plainly_written_ones(tmp_path):
    # mkstemp makes private 0600 files; run output is shared (cluster filesystems), so the
    # written file takes the usual 0666 & ~umask
    from nem.io import atomic_write

    old = os.umask(0o022)
    try:
        atomic_write(tmp_path / "a.txt", lambda tmp: tmp.write_text("x"))
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o644
