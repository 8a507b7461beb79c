"""Solver status: every table's status is the solver's own, for NEM and FEM alike."""

import scipy.sparse.linalg as spla

from nem.exact_solutions import linear_patch
from nem.linalg import direct
from verification.methods import Problem, solve

BC = {"plate": "dirichlet", "axis": "symmetry", "top": "traction", "lateral": "traction"}
PATCH = Problem("patch", 2.0, 1.0, linear_patch(1.0, 0.3, 1.0), BC)


def test_is_a_regular_nem_solve_reported_ok():
    assert solve("nem", PATCH, 3)["status"] == "ok"


def test_does_a_failed_symmetric_factorisation_show_as_fallback(monkeypatch):
    original = spla.splu

    def no_symmetric_mode(a, permc_spec=None, **options):
        if permc_spec == "MMD_AT_PLUS_A":
            raise RuntimeError("Factor is exactly singular")
        return original(a, permc_spec=permc_spec, **options)

    monkeypatch.setattr(direct.spla, "splu", no_symmetric_mode)
    out = solve("nem", PATCH, 3)
    assert out["status"] == "fallback"
    assert out["velocity_l2"] < 1e-10  # COLAMD still solved it: the status is not an error


def test_is_the_fem_status_the_solvers_own():
    # velocity prescribed on the lateral side too: plain P1–P0 on the criss-cross mesh then has
    # spurious pressure modes, and fem_baseline says so
    bc = {**BC, "lateral": "dirichlet"}
    boxed = Problem("boxed", 1.0, 1.0, linear_patch(1.0, 2.0, 1.0), bc)
    assert solve("fem_p1p0", boxed, 3)["status"] == "singular"
    assert solve("fem_p1p0_stab", boxed, 3)["status"] == "ok"
