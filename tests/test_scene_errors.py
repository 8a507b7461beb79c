"""A scene with several bad fields is refused once, listing every one with what is allowed.

Each line of the refusal is the message the field alone would give, so a list of problems reads
as the single ones do (``nem.scene.rules.SceneError.combine``).
"""

import json
from pathlib import Path

import pytest

from nem.cli import main
from nem.scene import SceneError, load_scene, parse_scene
from nem.sweep.spec import SweepError, parse_sweep

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenes" / "paper_drop.toml"


def paper(**sections) -> dict:
    """The paper drop as a mapping, with ``section={"field": value}`` entries replaced."""
    data = json.loads(json.dumps(load_scene(PAPER).to_dict()))
    for name, fields in sections.items():
        data.setdefault(name, {}).update(fields)
    return data


def alone(**sections) -> str:
    """The refusal of the paper drop with only these changes."""
    with pytest.raises(SceneError) as caught:
        parse_scene(paper(**sections), source="bad.toml")
    return str(caught.value)


def test_two_bad_fields_in_two_sections_are_both_listed():
    with pytest.raises(SceneError) as caught:
        parse_scene(paper(fluid={"viscosity": -1.0}, time={"dt": 0}), source="bad.toml")
    lines = str(caught.value).splitlines()
    assert lines == [alone(fluid={"viscosity": -1.0}), alone(time={"dt": 0})]
    assert lines[0] == "scene bad.toml: fluid.viscosity = -1.0 is not allowed: must be > 0 [Pa s]"
    assert caught.value.fields == ["fluid.viscosity", "time.dt"]
    assert caught.value.field == "fluid.viscosity"  # the first, as for a single problem


def test_three_problems_of_three_kinds_in_three_sections_are_all_listed():
    data = paper(suspension={"Np": -2.0}, nem={"bogus": 1}, output={"every": 0})
    del data["geometry"]["nodes"]
    with pytest.raises(SceneError) as caught:
        parse_scene(data, source="bad.toml")
    assert caught.value.fields == ["suspension.Np", "geometry.nodes", "nem.bogus", "output.every"]
    text = str(caught.value)
    assert "suspension.Np = -2.0 is not allowed: must be >= 0" in text
    assert "geometry.nodes is missing: required, an integer in [20, 10000000]" in text
    assert "nem.bogus is not a known key: allowed keys are interpolant," in text
    assert "output.every = 0 is not allowed: must be an integer in [1, 10000000]" in text
    assert all(line.startswith("scene bad.toml: ") for line in text.splitlines())


def test_a_missing_field_and_a_bad_one_of_the_same_section_are_both_listed():
    data = paper(fluid={"density": "heavy"})
    del data["fluid"]["viscosity"]
    with pytest.raises(SceneError) as caught:
        parse_scene(data)
    assert caught.value.fields == ["fluid.viscosity", "fluid.density"]
    assert 'fluid.density = "heavy" is not allowed: must be a number > 0 [kg/m3]' in str(
        caught.value
    )


def test_a_missing_section_and_a_bad_field_are_both_listed():
    data = paper(time={"steps": 0})
    del data["fluid"]
    with pytest.raises(SceneError) as caught:
        parse_scene(data)
    assert caught.value.fields == ["fluid", "time.steps"]


def test_a_bad_alternative_is_listed_once_not_also_as_missing():
    data = paper()
    del data["fluid"]["omega"]
    data["fluid"]["omega_rpm"] = -5.0
    with pytest.raises(SceneError) as caught:
        parse_scene(data)
    assert caught.value.fields == ["fluid.omega_rpm"]


def test_overrides_list_every_bad_field():
    with pytest.raises(SceneError) as caught:
        load_scene(PAPER).with_overrides({"fluid.viscosity": 0, "solver.linear": "lu"})
    assert caught.value.fields == ["fluid.viscosity", "solver.linear"]
    assert '"auto", "direct", "krylov"' in str(caught.value)


def test_nem_check_prints_every_problem_on_its_own_line(capsys):
    argv = ["check", str(PAPER), "--set", "fluid.viscosity=-1", "--set", "time.dt=0"]
    assert main(argv) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 2 and all(line.startswith("nem check: scene ") for line in lines)
    assert "fluid.viscosity = -1" in lines[0] and "time.dt = 0" in lines[1]


def test_a_sweep_case_names_the_case_on_every_line(tmp_path):
    grid = {"suspension.Np": [-1], "time.dt": [0]}
    with pytest.raises(SweepError) as caught:
        parse_sweep({"scene": str(PAPER), "grid": grid}, tmp_path / "s.toml")
    lines = str(caught.value).splitlines()
    case = "case nem__suspension.Np=-1__time.dt=0"
    assert len(lines) == 2
    assert all(line.startswith(f"sweep {tmp_path / 's.toml'}: {case}: ") for line in lines)
    assert "suspension.Np = -1 is not allowed" in lines[0] and "time.dt = 0" in lines[1]
