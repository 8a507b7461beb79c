"""verification.run_cache: a run shared by studies is computed once per folder, and only then."""

from __future__ import annotations

import multiprocessing
from pathlib import Path

import pytest

from verification import run_cache, study_spin_ensemble, study_spin_long, study_spin_steps


@pytest.fixture
def folder(tmp_path):
    run_cache.use(tmp_path / "shared")
    yield tmp_path / "shared"
    run_cache.use(None)


def counting(calls: list, value):
    def compute():
        calls.append(value)
        return value

    return compute


def test_without_a_folder_every_call_computes():
    run_cache.use(None)
    calls = []
    for _ in range(2):
        assert run_cache.shared({"k": 1}, counting(calls, 7)) == 7
    assert calls == [7, 7]


def test_a_key_is_computed_once_and_other_keys_apart(folder):
    calls = []
    assert run_cache.shared({"k": 1, "x": [1.5]}, counting(calls, "a")) == "a"
    assert run_cache.shared({"x": [1.5], "k": 1}, counting(calls, "b")) == "a"  # key order
    assert run_cache.shared({"k": 2, "x": [1.5]}, counting(calls, "c")) == "c"
    assert calls == ["a", "c"]


def test_a_failed_run_leaves_no_entry(folder):
    def fail():
        raise RuntimeError("blew up")

    with pytest.raises(RuntimeError, match="blew up"):
        run_cache.shared({"k": 1}, fail)
    calls = []
    assert run_cache.shared({"k": 1}, counting(calls, 3)) == 3
    assert calls == [3]


def _slow_run(folder: str, log: str) -> int:
    import time

    run_cache.use(folder)

    def compute():
        with open(log, "a") as out:
            out.write("computed\n")
        time.sleep(0.5)
        return 42

    return run_cache.shared({"k": "concurrent"}, compute)


def test_two_processes_asking_at_once_compute_once(tmp_path):
    folder, log = str(tmp_path / "shared"), str(tmp_path / "log")
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        values = pool.starmap(_slow_run, [(folder, log), (folder, log)])
    assert values == [42, 42]
    assert Path(log).read_text().splitlines() == ["computed"]


def test_the_long_run_studies_share_their_nem_spins(folder, monkeypatch):
    """spin_long's NEM runs are spin_ensemble's members 0 and spin_steps' ×1 run."""
    computed = []

    def fake(label, key, scene, solver, nodes, progress):
        computed.append(key)
        return study_spin_long.LongRun(
            label, key, solver, scene.suspension.Np, "ok", None, [], 0.0, {}
        )

    monkeypatch.setattr(study_spin_long, "_long_run", fake)
    nodes, end, _ = study_spin_long.settings(True)
    for Np in (0.0, 7.0):
        scene = study_spin_long.spin_scene(nodes, end, Np)
        study_spin_long.long_run("NEM", f"spin_long.nem.np_{Np:g}", scene, "nem")
    ensemble = [run.key for Np in (0.0, 7.0) for run in study_spin_ensemble.members(True, Np)]
    steps = [run.key for run in study_spin_steps.runs(True)]
    # every study gets its own keys back, whoever computed the run
    assert ensemble == [f"spin_ensemble.np_{n}.member_{k}" for n in (0, 7) for k in (0, 1)]
    assert steps == ["spin_steps.x1", "spin_steps.x0.5"]
    assert sorted(computed) == sorted(
        [
            "spin_long.nem.np_0",
            "spin_long.nem.np_7",
            "spin_ensemble.np_0.member_1",
            "spin_ensemble.np_7.member_1",
            "spin_steps.x0.5",
        ]
    )
