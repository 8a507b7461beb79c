"""The remesh of the ALE baseline keeps the boundary polygon, and its transfer is exact where P1
(P2) interpolation is: docs/ale_remesh.md, fem_baseline/remesh.py, fem_baseline/transfer.py."""

import numpy as np
import pytest

pytest.importorskip("gmsh")

from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

from skfem import Basis, ElementTriMini, ElementTriP2, ElementVector  # noqa: E402

from fem_baseline.mesh import mesh_profile  # noqa: E402
from fem_baseline.quality import signed_areas  # noqa: E402
from fem_baseline.remesh import boundary_loops, remesh  # noqa: E402
from fem_baseline.transfer import integral_p1, interpolate_p1, transfer_dofs  # noqa: E402

R, H = 3e-3, 1e-3


def _distorted(nr: int, nz: int):
    """A Gaussian-drop mesh whose vertices are sheared by a smooth map (the same at every
    refinement), as an ALE motion leaves it: boundary vertices stay on the boundary."""
    mesh = mesh_profile(lambda r: H * np.exp(-((r / 2e-3) ** 2)), R, nr, nz)
    r, z = mesh.p
    xi, zeta = r / R, z / mesh.p[1].max()
    # radial shear vanishing on r = 0 and r = R, so the polygon's corners stay in place
    dr = 0.3 * R * xi * (1 - xi) * zeta**2
    moved = replace(mesh, doflocs=np.vstack([r + dr, z]))
    assert np.all(signed_areas(moved.p, moved.t) > 0)
    return moved


def _volume(mesh):
    return float(integral_p1(mesh, np.ones(mesh.nvertices)))


def test_remesh_keeps_polygon_volume_and_tags():
    old = _distorted(30, 8)
    new = remesh(old)
    m = new.mesh
    # the boundary vertices are the old ones, bit for bit, and the volume is the polygon's
    kept_new, kept_old = new.kept()
    assert np.array_equal(m.p[:, kept_new], old.p[:, kept_old])
    assert abs(_volume(m) / _volume(old) - 1) < 1e-13
    assert np.all(signed_areas(m.p, m.t) > 0)
    # every old boundary vertex is a new boundary vertex: the loops hold the same vertices
    assert sorted(np.concatenate(boundary_loops(old))) == sorted(kept_old)
    # no node is added on the boundary (a remesh after a remesh would split it again), and any
    # boundary node lies on an old straight edge (collinear to round-off)
    assert np.all(new.s == 0.0)
    i, j = new.ends
    x = m.p[:, : new.s.size]
    cross = (old.p[0, j] - old.p[0, i]) * (x[1] - old.p[1, i])
    cross -= (old.p[1, j] - old.p[1, i]) * (x[0] - old.p[0, i])
    assert np.max(np.abs(cross)) < 1e-14 * R * R
    # every tag covers the same stretch of boundary, the old vertices on it and the new between
    for name, facets in old.boundaries.items():
        old_vertices = set(old.facets[:, facets].ravel())
        on_tag = np.unique(m.facets[:, m.boundaries[name]])
        assert set(kept_old[np.isin(kept_new, on_tag)]) == old_vertices, name
        assert set(new.ends[:, on_tag].ravel()) == old_vertices, name


def test_transfer_reproduces_linear_a_exactly():
    old = _distorted(20, 6)
    new = remesh(old).mesh
    rng = np.random.default_rng(3)
    c = rng.normal(size=(3, 3, 3))  # a_ij = c0 + c1 r / R + c2 z / H

    def a(p):
        return c[0] + c[1] * (p[0] / R)[:, None, None] + c[2] * (p[1] / H)[:, None, None]

    moved = interpolate_p1(old, a(old.p), new.p.T)
    assert np.max(np.abs(moved - a(new.p))) < 1e-12 * np.abs(c).sum()


def _smooth(p):
    return np.cos(2.0 * p[0] / R) * np.exp(-p[1] / H)


def test_transfer_conserves_integral_to_interpolation_error():
    changes, bounds, errors = [], [], []
    for n in (4, 8, 16):  # the asymptotic range of these (non-nested) remeshes
        old = _distorted(10 * n, 3 * n)
        new = remesh(old).mesh
        f_new = interpolate_p1(old, _smooth(old.p), new.p.T)
        before, after = integral_p1(old, _smooth(old.p)), integral_p1(new, f_new)
        changes.append(abs(after - before) / abs(before))
        errors.append(np.max(np.abs(f_new - _smooth(new.p))))
        # the change is of the size of the interpolation error: V max |f_new − f| / |∫ f|
        bounds.append(_volume(old) * errors[-1] / abs(before))
    # P1 interpolation is second order in h at the new vertices, and the change of ∫ follows
    # it down within its bound (not monotonically: it is a sum of errors of both signs)
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 1.8), (errors, rates)
    assert np.all(np.array(changes) < np.array(bounds)), (changes, bounds)
    assert changes[-1] < changes[0] / 4, changes


@pytest.mark.parametrize("element", [ElementTriP2(), ElementTriMini()])
def test_velocity_transfer_is_exact_in_the_element_space(element):
    old = _distorted(12, 4)
    new = remesh(old).mesh
    vb_old = Basis(old, ElementVector(element))
    vb_new = Basis(new, ElementVector(element))
    if isinstance(element, ElementTriP2):  # a quadratic field, in both P2 spaces

        def field(x):
            return np.stack([(x[0] / R) ** 2 - x[0] * x[1] / (R * H), (x[1] / H) ** 2 + x[0] / R])

    else:  # MINI holds the linear fields exactly

        def field(x):
            return np.stack([x[0] / R - 2 * x[1] / H, 1 + x[0] / R])

    u = vb_old.project(field)
    moved = transfer_dofs(vb_old, u, vb_new)
    exact = vb_new.project(field)
    assert np.max(np.abs(moved - exact)) < 1e-9


def _drop_60s(**fem):
    from nem.scene import load_scene

    scene = load_scene(Path(__file__).resolve().parents[1] / "scenes" / "paper_drop_60s.toml")
    return scene.with_overrides({"time.end": 1.0, "output.vtk": False, **fem})


@pytest.mark.slow
def test_remeshed_drop_passes_where_the_plain_ale_inverts():
    """The 60 s drop with P2–P1: plain ALE stops at an inverted element before t = 1 s; with
    fem.remesh the run reaches it, each remesh keeping the volume to round-off."""
    from fem_baseline.stepper import FemStepper
    from nem.driver import run

    plain_scene = _drop_60s()
    plain = run(plain_scene, FemStepper(plain_scene, "fem-p2p1"), None, progress=False)
    assert plain.status == "failed" and "inverted" in plain.reason
    scene = _drop_60s(**{"fem.remesh": True})
    remeshed = run(scene, FemStepper(scene, "fem-p2p1"), None, progress=False)
    assert remeshed.status == "ok", remeshed.reason
    last = remeshed.records[-1]
    assert last["t"] == pytest.approx(1.0)
    assert last["t"] > plain.records[-1]["t"]
    assert last["n_remesh"] >= 1 and last["n_inverted"] == 0
    assert all(abs(r["remesh_volume_change"]) < 1e-12 for r in remeshed.records)


def test_a_polygon_that_crosses_itself_is_refused_naming_its_edges():
    """gmsh cannot mesh a self-crossing polygon: the remesh stops with the two edges."""
    from fem_baseline.resample import Polygon
    from nem.errors import BlowUp

    xy = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])  # a bow tie
    ids = np.arange(4)
    tags = np.array(["plate", "free", "free", "axis"], dtype=object)
    poly = Polygon(xy, [ids], np.vstack([ids, ids]), np.zeros(4), tags, np.full(4, 0.3))
    with pytest.raises(BlowUp, match=r"crosses itself: free edge \(1, 0\), \(0, 1\)"):
        remesh(None, poly)


def _fibre_slowdown(solver: str, **fem) -> float:
    """h_axis with N_p = 7 over h_axis with N_p = 0, minus 1, of the 60 s drop at 400 nodes
    spun for 12 s."""
    from nem.driver import run
    from nem.registry import make_stepper

    h = []
    for Np in (7.0, 0.0):
        scene = _drop_60s(**fem).with_overrides(
            {"time.end": 12.0, "geometry.nodes": 400, "suspension.Np": Np}
        )
        result = run(scene, make_stepper(scene, solver), None, progress=False)
        assert result.status == "ok", result.reason
        h.append(result.records[-1]["h_axis"])
    return h[0] / h[1] - 1.0


@pytest.mark.slow
def test_do_the_fibres_slow_the_remeshed_film_as_they_slow_the_lagrangian_one():
    """The fibres' slowdown of the thinning under ``fem.remesh`` against PFEM's on the same
    scene: a carries its whole strain history, which a remesh every few steps must not smooth
    away (``fem_baseline.recovery``). The linear transfer loses more than half of it by 12 s;
    NEM and PFEM, which carry a at their particles, agree far closer than the 15 % allowed."""
    remeshed = _fibre_slowdown("fem-p2p1", **{"fem.remesh": True})
    lagrangian = _fibre_slowdown("pfem-p2p1")
    assert lagrangian > 0.0 and remeshed > 0.0  # fibres only add dissipation
    assert abs(remeshed - lagrangian) < 0.15 * lagrangian, (remeshed, lagrangian)
