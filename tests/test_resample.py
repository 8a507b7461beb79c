"""The remesh's boundary resampling and the ALE surface rules keep the volume: the resampling's
change is put back to round-off, splitting on chords changes none, plate landing flattens no
triangle (fem_baseline/resample.py, fem_baseline/surface.py, docs/ale_remesh.md)."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray
from skfem import MeshTri

from fem_baseline.mesh import mesh_profile
from fem_baseline.quality import mesh_quality, signed_areas
from fem_baseline.remesh import boundary_loops
from fem_baseline.resample import (
    MERGE,
    SPLIT,
    Polygon,
    SizeRule,
    _untangled,
    mesh_polygon,
    resampled,
)
from fem_baseline.surface import landed, volume_restored
from fem_baseline.transfer import integral_p1
from nem.solver.contact import CROWD_SPACINGS

R, H = 3e-3, 1e-3


def _volume(mesh):
    return float(integral_p1(mesh, np.ones(mesh.nvertices)))


def _film(nr=40, nz=6):
    """A drop whose free surface is crowded near the axis and stretched at the rim (as a
    spreading film leaves it): r → R ξ² on a smooth profile."""
    mesh = mesh_profile(lambda r: H * np.exp(-((r / 2e-3) ** 2)), R, nr, nz)
    r, z = mesh.p
    xi = r / R
    r2 = R * xi**2
    profile = H * np.exp(-((r2 / 2e-3) ** 2))
    z2 = z / np.maximum(H * np.exp(-((r / 2e-3) ** 2)), 1e-300) * profile
    return replace(mesh, doflocs=np.vstack([r2, z2]))


def test_resampling_changes_the_free_surface_and_restores_the_volume():
    mesh = _film()
    rule = SizeRule(initial=1.5e-4, nodes=mesh.nvertices)
    poly = mesh_polygon(mesh, boundary_loops(mesh))
    plate = np.isclose(mesh.p[1], 0.0)
    new, on_plate, change, _ = resampled(mesh, poly, rule, plate)
    # vertices were removed near the axis (crowded) and added at the rim (stretched)
    kept = new.ends[0, new.s == 0.0]
    assert np.any(new.s > 0.0) and len(kept) < len(poly.xy) and change != 0.0
    assert abs(new.volume() / poly.volume() - 1.0) < 1e-10
    # the corners stay: the axis top, the plate's ends
    for corner in ([0.0, H], [0.0, 0.0], [R, 0.0]):
        assert np.min(np.linalg.norm(new.xy - np.array(corner), axis=1)) < 1e-15
    # every new edge is below SPLIT target sizes where it was split (none much longer)
    e = new.edges()
    length = np.linalg.norm(new.xy[e[:, 1]] - new.xy[e[:, 0]], axis=1)
    mean = 0.5 * (new.size[e[:, 0]] + new.size[e[:, 1]])
    assert np.all(length < 2 * SPLIT * mean)
    # a plate vertex is on z = 0
    assert np.all(new.xy[on_plate, 1] == 0.0)


def test_splitting_alone_changes_no_volume():
    mesh = _film(10, 3)
    rule = SizeRule(initial=5e-5, nodes=10 * mesh.nvertices)  # every edge is long: only splits
    poly = mesh_polygon(mesh, boundary_loops(mesh))
    new, _, change, _ = resampled(mesh, poly, rule, np.isclose(mesh.p[1], 0.0))
    assert len(new.xy) > 2 * len(poly.xy)
    assert abs(change) < 1e-13
    length = np.linalg.norm(np.diff(new.xy[new.edges()], axis=1)[:, 0], axis=1)
    assert np.all(length < SPLIT * 5e-5 * 1.01) and MERGE <= SPLIT


def test_remesh_of_a_resampled_polygon_keeps_its_volume():
    pytest.importorskip("gmsh")
    from fem_baseline.remesh import remesh

    mesh = _film()
    poly = mesh_polygon(mesh, boundary_loops(mesh))
    new, _, _, _ = resampled(mesh, poly, SizeRule.of(mesh), np.isclose(mesh.p[1], 0.0))
    out = remesh(mesh, new)
    assert np.array_equal(out.mesh.p[:, : len(new.xy)].T, new.xy)
    assert abs(_volume(out.mesh) / _volume(mesh) - 1.0) < 1e-10
    assert np.all(signed_areas(out.mesh.p, out.mesh.t) > 0)
    assert set(out.mesh.boundaries) == set(mesh.boundaries)


def test_volume_restored_after_a_move():
    old = mesh_profile(lambda r: H * np.exp(-((r / 2e-3) ** 2)), R, 20, 5)
    rng = np.random.default_rng(1)
    p = old.p.copy()
    top = old.p[1] > 0
    p[:, top] += 1e-6 * rng.normal(size=(2, top.sum())) * (old.p[0, top] > 0)
    p[1, top] += 2e-6 * old.p[1, top] / H  # a net swelling
    moved = replace(old, doflocs=p)
    assert abs(_volume(moved) / _volume(old) - 1) > 1e-4
    plate = np.isclose(old.p[1], 0.0)
    fixed = volume_restored(old, moved, plate)
    assert abs(_volume(fixed) / _volume(old) - 1) < 1e-12
    assert np.array_equal(fixed.p[:, plate], moved.p[:, plate])


def test_rolling_contact_vertex_lands_keeping_the_volume():
    # plate 0-1 (1 the contact vertex), a free vertex 2 rolled past it just above the plate
    p = np.array([[0.0, 1.0, 1.2, 1.0, 0.0], [0.0, 0.0, 0.01, 0.3, 0.5]])
    t = np.array([[0, 1, 3], [1, 2, 3], [0, 3, 4]]).T
    mesh = MeshTri(p, t, sort_t=False)
    facets = {tuple(sorted(e)): k for k, e in enumerate(mesh.facets.T.tolist())}
    tags = {"plate": [(0, 1)], "free": [(1, 2), (2, 3), (3, 4)], "axis": [(0, 4)]}
    mesh = mesh.with_boundaries({k: np.array([facets[e] for e in v]) for k, v in tags.items()})
    poly = mesh_polygon(mesh, boundary_loops(mesh))
    plate = np.array([True, True, False, False, False])
    new, on_plate, change, _ = resampled(mesh, poly, SizeRule(0.4, 5), plate)
    # vertex 2 is on the plate beyond the old contact line, the volume unchanged by its landing
    at = np.flatnonzero((new.ends[0] == 2) & (new.s == 0.0))
    assert on_plate[at].all() and new.xy[at, 1] == 0.0 and new.xy[at, 0] > 1.0
    assert abs(change) < 1e-14
    assert np.all(new.tags[on_plate & np.roll(on_plate, -1)] == "plate")


def test_landing_that_would_flatten_a_triangle_waits():
    # a wedge at a contact line: plate vertices 0, 1 and a free vertex 2 above and beyond 1
    p = np.array([[0.0, 1.0, 1.5, 0.0], [0.0, 0.0, 0.05, 0.6]])
    t = np.array([[0, 1, 2], [0, 2, 3]]).T
    mesh = MeshTri(p, t, sort_t=False).with_boundaries({})
    plate = np.array([True, True, False, False])
    moved = replace(mesh, doflocs=p + np.array([[0.0], [-0.1]]) * np.array([0, 0, 1, 0]))
    out, on_plate = landed(moved, plate, mesh.p)
    assert not on_plate[2] and 0.0 < out.p[1, 2] < 0.05
    assert np.all(signed_areas(out.p, out.t) > 0)


def _drop_60s(**over):
    from nem.scene import load_scene

    scene = load_scene(Path(__file__).resolve().parents[1] / "scenes" / "paper_drop_60s.toml")
    return scene.with_overrides({"output.vtk": False, "fem.remesh": True, **over})


@pytest.mark.slow
def test_remeshed_spin_keeps_its_volume():
    """15 s of the 60 s drop at 400 vertices with ALE + remesh: the volume is the initial one to
    round-off (the moves' corrections restore it every step, and no remesh changes it)."""
    pytest.importorskip("gmsh")
    from fem_baseline.stepper import FemStepper
    from nem.driver import run

    scene = _drop_60s(**{"time.end": 15.0, "geometry.nodes": 400})
    result = run(scene, FemStepper(scene, "fem-p2p1"), None, progress=False)
    assert result.status == "ok", result.reason
    first, last = result.records[0], result.records[-1]
    assert last["t"] == pytest.approx(15.0) and last["n_remesh"] >= 1
    assert abs(last["volume"] / first["volume"] - 1.0) < 1e-10
    assert all(abs(r["remesh_volume_change"]) < 1e-10 for r in result.records)
    assert last["volume_corrected"] != 0.0  # the moves alone do not keep it


def test_volume_corrected_is_each_steps_volume_as_the_clouds():
    """The record holds the volume one step's correction put back (m³, per radian as the
    snapshot's volume), not a running total: summed over the run and over V0, as the
    ``spin_long`` study does for every solver, it is a small fraction of the drop."""
    pytest.importorskip("gmsh")
    from fem_baseline.stepper import FemStepper
    from nem.driver import run
    from verification.study_spin_long import LongRun

    scene = _drop_60s(**{"time.end": 1.0, "geometry.nodes": 150})
    result = run(scene, FemStepper(scene, "fem-p2p1"), None, progress=False)
    assert result.status == "ok", result.reason
    records = result.records
    total = sum(r["volume_corrected"] for r in records) / records[0]["volume"]
    assert 0.0 < abs(total) < 0.05
    long_run = LongRun("remesh", "remesh", "fem-p2p1", 7.0, "ok", None, list(records), 0.0, {})
    assert long_run.share("volume_corrected") == pytest.approx(total, rel=1e-12)


def _rolled_wedge(delta: float) -> tuple[MeshTri, NDArray]:
    """A contact line at r = 1 whose rolled free vertex (1.05, 0.02 − ``delta``) lies ``delta``
    below the chord from the contact vertex to the next free vertex, as a split edge leaves it
    (the quick impact of ``verification/study_impact``): landing it where the volume is kept
    puts it next to the contact vertex. Meshed by ``remesh``; returns the mesh, plate flags."""
    from fem_baseline.remesh import remesh

    plate = [(r, 0.0) for r in (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)]
    free = [(1.05, 0.02 - delta), (1.1, 0.04), (1.0, 0.5), (0.5, 0.55), (0.0, 0.6)]
    xy = np.array(plate + free + [(0.0, 0.4), (0.0, 0.2)])
    n = len(xy)
    tags = np.array(["plate"] * 5 + ["free"] * 6 + ["axis"] * 2, dtype=object)
    ids = np.arange(n)
    size = np.full(n, 0.2)
    poly = Polygon(xy, [ids], np.vstack([ids, ids]), np.zeros(n), tags, size)
    mesh = remesh(None, poly).mesh
    return mesh, np.arange(mesh.nvertices) < len(plate)


@pytest.mark.parametrize("delta", [1e-9, 1e-5])
def test_landing_beside_the_contact_vertex_retires_it(delta):
    """A landing within CROWD_SPACINGS target sizes of the contact vertex removes that vertex
    (the cloud's rule): no two polygon vertices nearly coincide (two at a distance d force an
    angle of about d / S), so the remeshed triangles keep the smallest angle of a quality mesh
    of a polygon with no corner sharper than 80°, and the volume is kept."""
    pytest.importorskip("gmsh")
    from fem_baseline.remesh import remesh

    mesh, plate = _rolled_wedge(delta)
    poly = mesh_polygon(mesh, boundary_loops(mesh))
    new, on_plate, _, _ = resampled(mesh, poly, SizeRule(0.4, mesh.nvertices), plate)
    assert np.any(on_plate & (new.xy[:, 0] > 1.0))  # the rolled vertex landed past r = 1
    e = new.edges()
    length = np.linalg.norm(new.xy[e[:, 1]] - new.xy[e[:, 0]], axis=1)
    assert length.min() > CROWD_SPACINGS * new.size.min()
    out = remesh(mesh, new)
    assert signed_areas(out.mesh.p, out.mesh.t).min() > 0.0
    assert mesh_quality(out.mesh.p, out.mesh.t).min_angle_deg > 15.0
    assert abs(_volume(out.mesh) / _volume(mesh) - 1.0) < 1e-10


def _rectangle_polygon(top: list[tuple[float, float]]) -> Polygon:
    """The polygon of [0, 4] × [0, 1], counter-clockwise from the axis foot, with ``top`` (r, z)
    as its free surface from r = 4 towards the axis."""
    xy = np.array([(0.0, 0.0), (4.0, 0.0), *top, (2.0, 1.0), (1.0, 1.0), (0.0, 1.0)])
    n = len(xy)
    tags = np.array(["plate"] + ["free"] * (n - 2) + ["axis"], dtype=object)
    ids = np.arange(n)
    return Polygon(xy, [ids], np.vstack([ids, ids]), np.zeros(n), tags, np.full(n, 0.25))


#: the free surface from the rim: straight, and rolled over so that C → D crosses A → B
STRAIGHT = [(4.0, 1.0), (3.8, 1.0), (3.6, 1.0), (3.4, 1.0), (3.0, 1.0)]
ROLLED = [(4.0, 1.0), (3.4, 1.0), (3.6, 1.3), (3.7, 0.8), (3.0, 1.0)]


def test_a_nose_that_has_rolled_over_the_film_is_cut_out_at_the_crossing():
    """A free surface that crosses itself (gmsh cannot mesh it, ``fem_baseline.remesh``
    refuses it) is split at the crossing point, its smaller loop dropped and the volume the
    loops' winding held restored, so the remesh goes on (docs/ale_remesh.md)."""
    pytest.importorskip("gmsh")
    from fem_baseline.remesh import remesh
    from nem.geometry.polygon import crossing_pairs

    mesh = remesh(None, _rectangle_polygon(STRAIGHT)).mesh
    poly = mesh_polygon(mesh, boundary_loops(mesh))
    moved = poly.xy.copy()
    for before, after in zip(STRAIGHT, ROLLED, strict=True):
        moved[np.flatnonzero(np.all(poly.xy == before, axis=1))] = after
    rolled = replace(poly, xy=moved)
    assert crossing_pairs(rolled.xy[rolled.edges()], depth=0.0)[0].size == 1
    cut, _, cuts = _untangled(rolled, moved[:, 1] == 0)
    # the crossing point (3.66, 1) is a vertex; the rolled-over vertices B and C are gone
    assert cuts == 1 and np.min(np.linalg.norm(cut.xy - [3.66, 1.0], axis=1)) < 1e-12
    for gone in ROLLED[1:3]:
        assert np.min(np.linalg.norm(cut.xy - gone, axis=1)) > 0.1
    assert len(cut.xy) == len(rolled.xy) - 1
    new, _, change, overhangs = resampled(
        mesh, rolled, SizeRule(0.4, mesh.nvertices), moved[:, 1] == 0
    )
    assert overhangs == 1 and change != 0.0
    assert crossing_pairs(new.xy[new.edges()], depth=0.0)[0].size == 0
    assert abs(new.volume() / rolled.volume() - 1.0) < 1e-10
    out = remesh(mesh, new)
    assert signed_areas(out.mesh.p, out.mesh.t).min() > 0.0
    assert abs(_volume(out.mesh) / rolled.volume() - 1.0) < 1e-10
