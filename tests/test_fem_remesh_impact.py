"""ALE P2–P1 with remeshing follows the quick impact of ``verification/study_impact`` (200
vertices, Δt = 40 µs) through its contact-line landings (fem_baseline/resample.py, remesh.py,
stepper.py; docs/ale_remesh.md): every step is taken, no triangle is flat, the volume is kept."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("gmsh")

from fem_baseline.quality import signed_areas  # noqa: E402
from fem_baseline.remesh import FLAT  # noqa: E402
from fem_baseline.stepper import FemStepper  # noqa: E402
from fem_baseline.surface import mesh_volume  # noqa: E402
from nem.scene import load_scene  # noqa: E402

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "drop_impact.toml"
#: steps in which the contact line lands vertices and the mesh is remeshed several times
STEPS = 25
#: a step after the first contact-line landings, made to take halves (``test_a_halved_...``)
FORCED = 10


def _flatness(mesh) -> float:
    """The smallest height over longest edge of ``mesh``'s triangles (0: a flat one)."""
    corners = mesh.p[:, mesh.t]  # (2, 3, m)
    longest = np.max(np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=0), axis=0)
    return float(np.min(2.0 * signed_areas(mesh.p, mesh.t) / longest**2))


def test_quick_impact_keeps_the_triangles_and_the_volume():
    over = {"fem.remesh": True, "geometry.nodes": 200, "time.dt": 4e-5, "output.vtk": False}
    scene = load_scene(SCENE).with_overrides(over)
    stepper = FemStepper(scene, "fem-p2p1")
    stepper.solve()
    volume = mesh_volume(stepper.mesh)
    for step in range(1, STEPS + 1):
        stepper.advance(scene.time.dt)
        mesh = stepper.mesh
        assert stepper.step_count == step
        assert _flatness(mesh) > FLAT, f"a flat triangle at step {step}"
    assert stepper.remesh_record["n_remesh"] > 0
    assert abs(mesh_volume(stepper.mesh) / volume - 1.0) < 1e-2


def test_a_halved_steps_volume_record_sums_its_moves(monkeypatch):
    """``volume_corrected`` of a step is what all the moves it took put back: a step taken in
    halves records both, a refused move none. Step FORCED of the quick impact is made to take
    halves: its first two moves (the move and the move on a new mesh) are refused after their
    correction, as a move that inverts a triangle is."""
    import fem_baseline.stepper as stepper_module

    over = {"fem.remesh": True, "geometry.nodes": 200, "time.dt": 4e-5, "output.vtk": False}
    scene = load_scene(SCENE).with_overrides(over)
    stepper = FemStepper(scene, "fem-p2p1")
    stepper.solve()
    pending, taken = [], []  # corrections of the move under way; those of the moves taken
    refused = []  # the moves of step FORCED refused so far
    restore = stepper_module.volume_restored

    def spy_restore(old, new, on_plate):
        restored = restore(old, new, on_plate)
        pending.append(mesh_volume(restored) - mesh_volume(new))
        if stepper.step_count == FORCED and len(refused) < 2:
            refused.append(pending[-1])
            raise stepper_module._Inverted("refused by the test")
        return restored

    move = stepper._ale_step

    def spy_move(dt):
        pending.clear()
        move(dt)  # a refused move raises: its correction is not taken
        taken.extend(pending)

    monkeypatch.setattr(stepper_module, "volume_restored", spy_restore)
    monkeypatch.setattr(stepper, "_ale_step", spy_move)
    for step in range(1, FORCED + 2):
        taken.clear()
        stepper.advance(scene.time.dt)
        assert stepper.remesh_record["volume_corrected"] == pytest.approx(sum(taken), abs=1e-30)
        if step == FORCED:
            assert len(refused) == 2 and len(taken) == 2  # taken in halves
            assert all(c != 0.0 for c in refused + taken)
