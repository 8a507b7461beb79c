"""The report's headline figures, pinned as scikit-fem pins its examples.

Each figure is held to a reference that does not come from the run under test: an exact
solution where one exists (EBP), otherwise an independent discretisation of the same scene, with
the tolerance each method's own refinement change gives. The fast tests also read
``reports/figures.json``: a committed figure that the code no longer gives, beyond the error the
report itself measured, fails the build until ``make verify`` rewrites it.
"""

from __future__ import annotations

import json
from functools import cache

import pytest

from nem import driver
from nem.registry import make_stepper
from nem.scene import load_scene
from verification.report import REPO
from verification.study_ebp import TARGET, film_run, film_settings
from verification.study_paper_figures import SCENE as PAPER_DROP
from verification.study_paper_figures import _summary

FIGURES = REPO / "reports" / "figures.json"
COARSE_NODES = 245  # a quarter of the paper drop's 977: half its spacing in r and in z
#: The report prints the flat-film error to two significant digits (``.1e``): a change beyond
#: half a unit of the second digit makes the printed figure wrong.
PRINTED_DIGITS = 0.05
IMPACT_COARSE = 480  # about half the impact scene's nodes
#: The claim the impact study makes of its scene: β_max resolved to 5 %, i.e. the coarse and the
#: scene's cloud give β_max within 5 % of each other.
SPREAD_RESOLVED = 0.05
PAPER_KEYS = ("h_axis_end", "min_eig_a", "max_eig_a")  # at step 30 (extremes over the run)


@cache
def _figures() -> dict:
    return json.loads(FIGURES.read_text(encoding="utf-8"))


@cache
def _paper_drop(solver: str, nodes: int | None = None) -> dict:
    """``scenes/paper_drop.toml`` as the file says (the seed's scheme), 30 steps, no output."""
    scene = load_scene(PAPER_DROP).with_overrides({"output.vtk": False})
    if nodes is not None:
        scene = scene.with_overrides({"geometry.nodes": nodes})
    result = driver.run(scene, make_stepper(scene, solver), None, progress=False)
    assert result.status == "ok", result.reason
    assert result.steps_done == 30
    return _summary(result.records)


def test_are_the_paper_drops_report_figures_what_the_code_gives():
    # tolerance: the report's own measured error of each figure, its distance from FEM P2–P1 on
    # the same scene (paper_drop.nem.* against paper_drop.fem_p2p1.*)
    now, figures = _paper_drop("nem"), _figures()
    for key in PAPER_KEYS:
        reported = figures[f"paper_drop.nem.{key}"]
        measured_error = abs(reported - figures[f"paper_drop.fem_p2p1.{key}"])
        assert abs(now[key] - reported) <= measured_error, (key, now[key], reported)
    assert 0.0 <= now["min_eig_a"] <= 1.0 / 3.0 <= now["max_eig_a"] <= 1.0  # a stays physical


@pytest.mark.slow
@pytest.mark.parametrize(
    "key",
    [
        "h_axis_end",
        *(
            pytest.param(
                key,
                marks=pytest.mark.xfail(
                    strict=True,
                    reason="P2-P1's extremes of a sit at the contact node, where the no-slip "
                    "gradient is singular; its vertex gradient, exact at the plate (7d657a2), "
                    "follows the singularity and the extremes drift like log h with refinement "
                    "(NEM's cell-averaged gradient does not: its extremes are inside the plate), "
                    "so the coarse-to-fine change bounds no error",
                ),
            )
            for key in ("min_eig_a", "max_eig_a")
        ),
    ],
)
def test_does_the_paper_drop_agree_with_p2p1_within_both_discretisation_errors(key):
    # Two approximations of one quantity differ by at most the sum of their errors; each error
    # is bounded by the method's change from the coarse cloud/mesh (half the spacing) to the
    # scene's, for a method that converges. h_axis and a's eigenvalue extremes at step 30.
    nem, fem = _paper_drop("nem"), _paper_drop("fem-p2p1")
    nem_coarse = _paper_drop("nem", COARSE_NODES)
    fem_coarse = _paper_drop("fem-p2p1", COARSE_NODES)
    bound = abs(nem[key] - nem_coarse[key]) + abs(fem[key] - fem_coarse[key])
    assert abs(nem[key] - fem[key]) <= bound, (key, nem[key], fem[key], bound)


def test_is_the_flat_films_thinning_within_the_target_of_the_exact_ebp_solution():
    nodes, steps, dt = film_settings(quick=False)
    run = film_run("nem", nodes[-1], steps, dt)  # the report's finest cloud
    assert run["status"] == "ok", run["reason"]
    assert run["rel_error"] < TARGET  # against Emslie–Bonner–Peck's exact h(t)
    reported = _figures()["ebp.flat_film.nem.rel_error"]
    assert abs(run["rel_error"] - reported) <= PRINTED_DIGITS * reported, (run, reported)


@pytest.mark.slow
def test_is_the_impacts_beta_max_in_the_report_within_its_discretisation_error():
    # No exact β_max exists (no surface tension, no air): the reference is the same impact on a
    # coarser cloud. Their difference bounds the scene's discretisation error (a converging
    # method), and the report's figure must lie within it of what the code gives now.
    from verification.study_impact.spreading import run_impact

    scene = load_scene(REPO / "scenes" / "drop_impact.toml").with_overrides({"output.vtk": False})
    fine = run_impact("fine", scene)
    coarse = run_impact("coarse", scene.with_overrides({"geometry.nodes": IMPACT_COARSE}))
    assert fine.status == coarse.status == "ok"
    error = abs(fine.beta_max - coarse.beta_max)
    assert error <= SPREAD_RESOLVED * fine.beta_max, (fine.beta_max, coarse.beta_max)
    reported = _figures()["impact.nem.beta_max"]
    assert abs(fine.beta_max - reported) <= error, (fine.beta_max, reported, error)
