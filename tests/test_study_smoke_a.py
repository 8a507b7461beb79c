"""Smoke tests of verification studies 1, 8, 9, 10: they import, and their pure helpers behave.

No study is run here (they take minutes); `make verify` runs them.
"""

import importlib

import numpy as np
import pytest

STUDIES = ("completeness", "stability", "rheology", "paper_figures")


@pytest.mark.parametrize("name", STUDIES)
def test_study_module_imports_and_exposes_run(name):
    module = importlib.import_module(f"verification.study_{name}")
    assert callable(module.run)


def test_completeness_identities_are_exact_for_p1_shape_functions():
    from scipy.sparse import csr_matrix
    from scipy.spatial import Delaunay

    from nem.interp import ShapeFunctions
    from verification.study_completeness import identity_errors, merge_max, sample_points

    # P1 hat functions on one triangle reproduce linears exactly: every identity is ~0
    nodes = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 1.0]])
    rng = np.random.default_rng(0)
    inside, mid = sample_points(nodes, Delaunay(nodes).simplices, 5, rng)
    pts = np.vstack([inside, mid])
    lam_r = np.array([-0.5, 0.5, 0.0])  # ∂λ/∂r of the three hats
    lam_z = np.array([-1.0, 0.0, 1.0])
    values = np.column_stack([1 - pts[:, 0] / 2 - pts[:, 1], pts[:, 0] / 2, pts[:, 1]])
    sf = ShapeFunctions(
        csr_matrix(values),
        csr_matrix(np.tile(lam_r, (len(pts), 1))),
        csr_matrix(np.tile(lam_z, (len(pts), 1))),
    )
    err = identity_errors(nodes, pts, sf)
    assert max(err[k] for k in ("pu", "pu_grad", "lin_value", "lin_grad")) < 1e-14
    # a wrong gradient is caught, in the normalised units of the cloud
    bad = ShapeFunctions(sf.values, sf.dr * 1.1, sf.dz)
    assert identity_errors(nodes, pts, bad)["lin_grad"] == pytest.approx(0.1)
    assert merge_max({"pu": 1.0, "min_value": -1.0}, {"pu": 2.0, "min_value": 0.0}) == {
        "min_value": -1.0,
        "pu": 2.0,
    }


def test_completeness_clouds_have_the_requested_shape():
    from verification.study_completeness import CLOUDS, make_cloud

    rng = np.random.default_rng(1)
    for name in CLOUDS:
        nodes, domain = make_cloud(name, 60, rng)
        assert nodes.ndim == 2 and nodes.shape[1] == 2 and len(nodes) >= 20
        assert (domain is None) == (name not in ("lshape", "drop"))
    stretched, _ = make_cloud("stretched", 100, rng)
    assert np.ptp(stretched[:, 0]) == pytest.approx(30 * np.ptp(stretched[:, 1]))


def test_stability_helpers():
    from verification.study_stability.dt_sweep import DtRun, SchemeSweep
    from verification.study_stability.runs import summarise
    from verification.study_stability.thin_films import film_layers, film_nodes_for

    assert film_nodes_for(0.1, 2) == 63
    assert film_layers(1e-3, 8, 20000) == 4 and film_layers(1e-1, 8, 20000) == 8
    records = [
        {
            "step": 0,
            "t": 0.0,
            "volume": 2.0,
            "min_eig_a": 0.3,
            "max_eig_a": 0.4,
            "h_axis": 1.0,
            "wall_s": 0.1,
            "n_nodes": 10,
        },
        {
            "step": 1,
            "t": 0.1,
            "volume": 1.99,
            "min_eig_a": -0.1,
            "max_eig_a": 0.5,
            "h_axis": 0.9,
            "wall_s": 0.1,
            "n_nodes": 12,
        },
    ]
    s = summarise(records, "ok", None, 1)
    assert s.volume_drift == pytest.approx(-0.005)
    assert (s.min_eig_a, s.max_eig_a, s.steps_done, s.n_nodes_end) == (-0.1, 0.5, 1, 12)
    assert not s.stable and "left the physical set" in s.why_unstable()  # negative eigenvalue
    records[1]["min_eig_a"] = 0.2
    assert summarise(records, "ok", None, 1).stable
    assert not summarise(records, "ok", None, 2).stable  # did not finish
    good, bad = summarise(records, "ok", None, 1), summarise(records, "failed", "x", 1)

    def sweep(dts, ok):
        return SchemeSweep(
            "exact",
            "euler",
            "nem",
            [DtRun(d, good if o else bad, 0.0) for d, o in zip(dts, ok, strict=True)],
        )

    assert sweep([0.01, 0.02, 0.04], [True, True, False]).max_stable_dt() == 0.02
    assert sweep([0.04, 0.01, 0.02], [True, True, True]).max_stable_dt() == 0.04
    assert sweep([0.01, 0.02], [False, True]).max_stable_dt() is None
    assert sweep([0.01], [True]).name == "exact_euler"  # NEM's figure keys as before FEM
    fem = SchemeSweep("exact", "midpoint", "fem_p1p0_stab", [])
    assert fem.name == "exact_midpoint_fem_p1p0_stab"


def test_rheology_helpers():
    from verification.study_rheology import implied_solvent_viscosity, peak, relative_gap

    assert implied_solvent_viscosity(11.3, 1.13) == pytest.approx(10.0)
    assert relative_gap(11.3, 10.5) == pytest.approx(0.0762, abs=1e-4)
    assert peak(np.array([1.0, 2.0, 3.0]), np.array([1.0, 5.0, 2.0])) == (2.0, 5.0)


def test_paper_figure_measures():
    from verification.orientation_measures import (
        anisotropy,
        block,
        orientation_trends,
        principal_angle_deg,
    )

    iso = np.broadcast_to(np.eye(3) / 3, (2, 3, 3))
    assert np.allclose(anisotropy(block(iso, 0, 2)), 0.0)
    # fibre along r: angle 0 from e_r; along z: 90°; at 45° in the r–z plane: 45°
    p = np.array([[1.0, 0, 0], [0, 0, 1.0], [np.sqrt(0.5), 0, np.sqrt(0.5)]])
    a = np.einsum("ni,nj->nij", p, p)
    assert np.allclose(principal_angle_deg(block(a, 0, 2)), [0.0, 90.0, 45.0])
    assert np.allclose(anisotropy(block(a, 0, 2)), 1.0)
    # one plate node aligned along r, one free-surface node aligned along θ
    a2 = np.stack([np.diag([1.0, 0, 0]), np.diag([0, 1.0, 0])])
    t = orientation_trends(a2, np.array([1, 4]))
    assert t["a_rr_minus_a_zz_plate"] == 1.0 and t["a_tt_minus_a_rr_surface"] == 1.0
    assert t["rz_angle_deg_plate"] == 0.0


def test_loglog_slope():
    from verification.fits import loglog_slope

    dt = [0.01, 0.02, 0.04]
    assert loglog_slope(dt, [3 * d**2 for d in dt]) == pytest.approx(2.0)
    assert loglog_slope(dt, [-3 * d**2 for d in dt]) == pytest.approx(2.0)  # |y|
    assert np.isnan(loglog_slope(dt, [0.0, float("nan"), 1.0]))


def test_every_stability_method_is_a_registered_solver_with_its_own_figure_keys():
    from nem.registry import SOLVERS
    from verification.study_ebp import solver_for
    from verification.study_stability.dt_sweep import CONFIGS, SchemeSweep
    from verification.study_stability.long_run import FOLLOWERS, sizes

    methods = {m for *_, m in CONFIGS} | set(FOLLOWERS) | set(sizes(False)[1])
    assert all(solver_for(m, None)[0] in SOLVERS for m in methods)
    names = [SchemeSweep(o, p, m, []).name for o, p, m in CONFIGS]
    assert len(set(names)) == len(names)  # no two schemes write the same figure keys
    remesh = SchemeSweep("exact", "midpoint", "fem_p2p1_remesh", [])
    assert remesh.solver == "fem-p2p1 + remesh" and remesh.name.endswith("_fem_p2p1_remesh")
