"""The Python API (``nem.api``): scenes with overrides, runs as arrays, the last state as a mesh."""

import json
import math
from pathlib import Path

import meshio
import numpy as np
import pytest

import nem
from nem.api import records_as_arrays

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenes" / "paper_drop.toml"
SMALL = {"geometry.nodes": 150, "time.steps": 2}


def test_load_scene_applies_overrides_and_their_alternatives():
    scene = nem.load_scene(PAPER, overrides={"suspension.Np": 0})
    assert scene.suspension.Np == 0.0
    faster = nem.load_scene(PAPER, overrides={"fluid.omega_rpm": 3000})
    assert faster.fluid.omega == pytest.approx(3000 * 2 * math.pi / 60, rel=1e-15)
    assert nem.load_scene(PAPER) == nem.load_scene(PAPER, overrides={})
    assert nem.Scene.from_toml(PAPER, {"suspension.Np": 0}) == scene


def test_load_scene_refuses_a_bad_override_naming_it():
    with pytest.raises(nem.SceneError, match=r"suspension\.Np = -1 is not allowed: must be >= 0"):
        nem.load_scene(PAPER, overrides={"suspension.Np": -1})


def test_records_become_typed_columns():
    columns = records_as_arrays(
        [
            {"step": 0, "t": 0.0, "ok": True, "why": None, "x": None},
            {"step": 1, "t": 0.5, "ok": False, "why": "retry", "x": 2.0, "late": 3},
        ]
    )
    assert list(columns) == ["step", "t", "ok", "why", "x", "late"]
    assert columns["step"].dtype == np.int64 and columns["ok"].dtype == bool
    assert columns["why"].tolist() == [None, "retry"]
    np.testing.assert_array_equal(columns["x"], [np.nan, 2.0])
    np.testing.assert_array_equal(columns["late"], [np.nan, 3.0])  # missing at step 0


@pytest.fixture(scope="module")
def nem_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("api") / "run"
    return nem.run(PAPER, solver="nem", out=out, overrides=SMALL), out


def test_run_returns_every_step_as_arrays(nem_run):
    result, _ = nem_run
    assert result.ok and result.reason is None
    np.testing.assert_array_equal(result.records["step"], [0, 1, 2])
    dt = result.scene.time.dt
    np.testing.assert_array_equal(result.records["t"], [0.0, dt, 2 * dt])  # t = step · dt
    assert result.records["h_axis"].dtype == float
    assert result.records["h_axis"][-1] < result.records["h_axis"][0]  # spinning thins the centre


def test_the_records_are_those_of_summary_json(nem_run):
    result, out = nem_run
    steps = json.loads((out / "summary.json").read_text())["steps"]
    for key in ("h_axis", "volume", "max_speed", "n_nodes"):
        np.testing.assert_array_equal(result.records[key], [s[key] for s in steps])


def test_table_is_a_structured_array_of_the_records(nem_run):
    result, _ = nem_run
    table = result.table()
    assert table.dtype.names == tuple(result.records)
    assert len(table) == 3
    np.testing.assert_array_equal(table["h_axis"], result.records["h_axis"])


def test_mesh_is_the_last_state(nem_run):
    result, out = nem_run
    mesh = result.mesh()
    assert len(mesh.points) == result.records["n_nodes"][-1]
    np.testing.assert_array_equal(mesh.points[:, 2], 0.0)
    r, z = mesh.points[:, 0], mesh.points[:, 1]
    tri = mesh.cells_dict["triangle"]
    area = 0.5 * np.abs(
        (r[tri[:, 1]] - r[tri[:, 0]]) * (z[tri[:, 2]] - z[tri[:, 0]])
        - (r[tri[:, 2]] - r[tri[:, 0]]) * (z[tri[:, 1]] - z[tri[:, 0]])
    )
    volume = 2 * np.pi * np.sum(area * r[tri].mean(axis=1))  # Pappus, exact on triangles
    assert volume == pytest.approx(result.records["volume"][-1], rel=1e-12)
    written = meshio.read(out / "step_0002.vtu")
    np.testing.assert_array_equal(written.points, mesh.points)
    np.testing.assert_array_equal(written.point_data["velocity"], mesh.point_data["velocity"])


def test_to_pyvista_is_the_mesh(nem_run):
    result, _ = nem_run
    grid = result.to_pyvista()
    mesh = result.mesh()
    assert grid.n_points == len(mesh.points) and grid.n_cells == len(mesh.cells_dict["triangle"])
    np.testing.assert_array_equal(grid.point_data["pressure"], mesh.point_data["pressure"])


def test_run_with_a_fem_solver_writes_nothing_without_out(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = nem.run(nem.load_scene(PAPER), "fem-p2p1", overrides=SMALL)
    assert result.ok and result.out_dir is None
    assert list(tmp_path.iterdir()) == []
    assert result.records["h_axis"][-1] < result.records["h_axis"][0]
    assert len(result.mesh().points) == result.records["n_nodes"][-1]


def test_an_unknown_solver_is_refused():
    with pytest.raises(nem.InputError, match="solver 'fdm' is not known"):
        nem.run(PAPER, solver="fdm", overrides=SMALL)
