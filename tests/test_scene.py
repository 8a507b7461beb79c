"""Scene files: bad input refused naming the field; shipped scenes load and round-trip."""

import copy
import dataclasses
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nem.scene import SceneError, load_scene, parse_scene

SCENES = Path(__file__).resolve().parents[1] / "scenes"
SHIPPED = sorted(SCENES.glob("*.toml"))

BASE = {
    "fluid": {"viscosity": 10.0, "density": 1150.0, "omega_rpm": 2000.0},
    "suspension": {"Np": 7.0, "Dr": 0.005, "aspect_ratio": 100.0},
    "geometry": {
        "shape": "gaussian_drop",
        "height": 1e-3,
        "width": 2e-3,
        "radius": 3e-3,
        "nodes": 977,
    },
    "time": {"dt": 0.01, "steps": 30},
}
FILM = {"shape": "flat_film", "height": 1e-3, "radius": 1e-2, "nodes": 500}
DELETE = object()


def variant(**changes):
    """BASE with ``section__key=value`` changes (DELETE removes; ``section=value`` replaces)."""
    data = copy.deepcopy(BASE)
    for name, value in changes.items():
        section, _, key = name.partition("__")
        target = data if not key else data.setdefault(section, {})
        key = key or section
        if value is DELETE:
            target.pop(key)
        else:
            target[key] = value
    return data


MALFORMED = [
    (variant(fluid__viscosity=-1.0), "fluid.viscosity"),
    (variant(fluid__viscosity=0), "fluid.viscosity"),
    (variant(fluid__viscosity="ten"), "fluid.viscosity"),
    (variant(fluid__viscosity=True), "fluid.viscosity"),
    (variant(fluid__density=math.nan), "fluid.density"),
    (variant(fluid__density=math.inf), "fluid.density"),
    (variant(fluid__omega_rpm=-5.0), "fluid.omega_rpm"),
    (variant(fluid__omega=200.0), "fluid.omega_rpm"),
    (variant(fluid__omega_rpm=DELETE), "fluid.omega"),
    (variant(fluid__viscosty=10.0), "fluid.viscosty"),
    (variant(fluid=3), "fluid"),
    (variant(fluid=DELETE), "fluid"),
    (variant(time=DELETE), "time"),
    (variant(geometry=DELETE), "geometry"),
    (variant(solvers={"name": "nem"}), "solvers"),
    (variant(suspension__Np=-1.0), "suspension.Np"),
    (variant(suspension__Np=DELETE), "suspension.Np"),
    (variant(suspension__Dr=-math.inf), "suspension.Dr"),
    (variant(suspension__aspect_ratio=0.5), "suspension.aspect_ratio"),
    (variant(suspension__aspect_ratio=DELETE, suspension__k=1.5), "suspension.k"),
    (variant(suspension__k=0.5), "suspension.aspect_ratio"),
    (variant(suspension__closure="cubic"), "suspension.closure"),
    (variant(nem={"interpolant": "kriging"}), "nem.interpolant"),
    (variant(nem={"integration": "simpson"}), "nem.integration"),
    (variant(nem={"alpha": 0.0}), "nem.alpha"),
    (variant(nem={"alpha": [1.0, 2.0]}), "nem.alpha"),
    (variant(nem={"gauss_order": 0}), "nem.gauss_order"),
    (variant(nem={"pressure": "edge"}), "nem.pressure"),
    (variant(nem={"carried_region": True, "spacing": "initial"}), "nem.carried_region"),
    (variant(nem={"radial_grading": -0.5}), "nem.radial_grading"),
    (
        variant(nem={"radial_grading": 0.5, "spacing": "initial", "carried_region": False}),
        "nem.radial_grading",
    ),
    (variant(fem={"mesh": "hex"}), "fem.mesh"),
    (variant(fem={"penalty": -0.1}), "fem.penalty"),
    (variant(fem={"remesh": "yes"}), "fem.remesh"),
    (variant(fem={"remesh_min_angle": -5.0}), "fem.remesh_min_angle"),
    (variant(fem={"remesh_min_angle": 0.0}), "fem.remesh_min_angle"),
    (variant(fem={"remesh_min_angle": 61.0}), "fem.remesh_min_angle"),
    (variant(time__steps=0), "time.steps"),
    (variant(time__steps=2.5), "time.steps"),
    (variant(time__steps=30.0), "time.steps"),
    (variant(time__dt=0.0), "time.dt"),
    (variant(time__dt="0.01"), "time.dt"),
    (variant(time__orientation_method="rk2"), "time.orientation_method"),
    (variant(time__position_update="rk4"), "time.position_update"),
    (variant(geometry__shape="cube"), "geometry.shape"),
    (variant(geometry__nodes=5), "geometry.nodes"),
    (variant(geometry__nodes=1000.0), "geometry.nodes"),
    (variant(geometry__height=-1e-3), "geometry.height"),
    (variant(geometry__width=DELETE), "geometry.width"),
    (variant(geometry__radius=7e-3), "geometry.radius"),
    (variant(geometry__lateral="exact_traction"), "geometry.lateral"),
    (variant(geometry={**FILM, "width": 2e-3}), "geometry.width"),
    (variant(geometry={**FILM, "lateral": "periodic"}), "geometry.lateral"),
    (
        variant(geometry={**FILM, "lateral": "exact_traction"}, time__volume_correction=True),
        "time.volume_correction",
    ),
    (variant(output={"vtk": 1}), "output.vtk"),
    (variant(output={"every": 0}), "output.every"),
    (variant(output={"orientation": "yes"}), "output.orientation"),
    (variant(name="my scene!"), "name"),
    (variant(description=3), "description"),
]


@pytest.mark.parametrize(("data", "field"), MALFORMED, ids=[f for _, f in MALFORMED])
def test_malformed_scene_is_refused_naming_the_field(data, field):
    with pytest.raises(SceneError) as caught:
        parse_scene(data, source="bad.toml")
    assert caught.value.field == field
    assert str(caught.value).startswith("scene bad.toml: ")
    assert field.split(".")[-1] in str(caught.value)


def test_error_message_names_value_rule_and_unit():
    with pytest.raises(SceneError) as caught:
        parse_scene(variant(fluid__viscosity=-1.0), source="paper_drop.toml")
    assert str(caught.value) == (
        "scene paper_drop.toml: fluid.viscosity = -1.0 is not allowed: must be > 0 [Pa s]"
    )


def test_remesh_angle_message_gives_the_range():
    with pytest.raises(SceneError) as caught:
        parse_scene(variant(fem={"remesh": True, "remesh_min_angle": 75.0}), source="s.toml")
    assert str(caught.value) == (
        "scene s.toml: fem.remesh_min_angle = 75.0 is not allowed: must be > 0 and <= 60 [deg]"
    )


def test_unknown_key_lists_the_allowed_ones():
    with pytest.raises(SceneError, match="allowed keys are viscosity, density, omega"):
        parse_scene(variant(fluid__viscosty=1.0))


@settings(max_examples=60, deadline=None)
@given(
    st.one_of(
        st.floats(max_value=0.0),
        st.just(math.nan),
        st.just(math.inf),
        st.text(),
        st.booleans(),
        st.lists(st.floats(), max_size=2),
        st.none(),
    )
)
def test_any_non_positive_or_non_number_viscosity_is_refused(value):
    with pytest.raises(SceneError) as caught:
        parse_scene(variant(fluid__viscosity=value))
    assert caught.value.field == "fluid.viscosity"


@settings(max_examples=40, deadline=None)
@given(st.floats(min_value=1e-6, max_value=1e6), st.integers(min_value=1, max_value=10**6))
def test_any_positive_dt_and_steps_are_accepted(dt, steps):
    scene = parse_scene(variant(time__dt=dt, time__steps=steps))
    assert (scene.time.dt, scene.time.steps) == (dt, steps)


def test_nan_written_in_toml_is_refused(tmp_path):
    path = tmp_path / "nan.toml"
    text = (SCENES / "paper_drop.toml").read_text().replace("viscosity = 10.0", "viscosity = nan")
    path.write_text(text)
    with pytest.raises(SceneError, match="fluid.viscosity = nan .* finite"):
        load_scene(path)


def test_unreadable_and_invalid_toml_files_are_scene_errors(tmp_path):
    with pytest.raises(SceneError, match="cannot read"):
        load_scene(tmp_path / "missing.toml")
    broken = tmp_path / "broken.toml"
    broken.write_text("[fluid\nviscosity = 1")
    with pytest.raises(SceneError, match="not valid TOML"):
        load_scene(broken)


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_scene_loads_and_round_trips(path):
    scene = load_scene(path)
    assert scene.name == path.stem
    data = json.loads(json.dumps(scene.to_dict()))
    assert parse_scene(data, source="roundtrip") == scene


def test_shipped_scenes_are_the_three_expected():
    assert {p.stem for p in SHIPPED} >= {"paper_drop", "flat_film", "newtonian_drop"}


def test_rpm_is_converted_to_rad_per_s():
    scene = parse_scene(variant(fluid__omega_rpm=60.0))
    assert scene.fluid.omega == pytest.approx(2 * math.pi, rel=1e-15)
    assert scene.fluid.omega_rpm == pytest.approx(60.0)
    direct = parse_scene(variant(fluid__omega_rpm=DELETE, fluid__omega=2 * math.pi))
    assert direct.fluid == scene.fluid
    assert "omega_rpm" not in scene.to_dict()["fluid"]


def test_aspect_ratio_gives_k_and_k_defaults_to_one():
    scene = parse_scene(variant())
    assert scene.suspension.k == pytest.approx((100**2 - 1) / (100**2 + 1), rel=1e-15)
    assert parse_scene(variant(suspension__aspect_ratio=DELETE)).suspension.k == 1.0
    assert parse_scene(variant(suspension__aspect_ratio=1.0)).suspension.k == 0.0


def test_defaults_of_optional_sections():
    scene = parse_scene(variant(), source="x.toml")
    assert scene.name == "x"
    assert (scene.nem.interpolant, scene.nem.integration, scene.nem.pressure) == (
        "sibson",
        "sscni",
        "node",
    )
    assert scene.nem.pressure_jump == 0.01
    assert scene.time.orientation_method == "exact"
    assert (scene.output.vtk, scene.output.every, scene.output.orientation) == (True, 1, False)
    assert scene.geometry.lateral == "free"


def test_are_the_defaults_the_cloud_that_follows_the_film():
    scene = parse_scene(variant())
    assert scene.scheme == "film"
    assert (scene.nem.spacing, scene.nem.remove_length, scene.nem.carried_region) == (
        "local",
        0.5,
        True,
    )
    assert (scene.time.position_update, scene.time.volume_correction) == ("ab2", True)
    assert scene.nem.metric == "spacing"


def test_does_the_seed_scheme_give_the_seeds_settings_under_the_keys_a_scene_leaves_out():
    seed = parse_scene({**variant(), "scheme": "seed"})
    assert (seed.nem.spacing, seed.nem.remove_length, seed.nem.carried_region) == (
        "initial",
        0.0,
        False,
    )
    assert (seed.time.position_update, seed.time.volume_correction) == ("euler", False)
    assert seed.nem.metric == "euclidean"
    stated = parse_scene({**variant(time__position_update="midpoint"), "scheme": "seed"})
    assert stated.time.position_update == "midpoint"
    assert stated.nem.spacing == "initial"


def test_is_an_unknown_scheme_refused_naming_the_choices():
    with pytest.raises(SceneError, match=r"scheme = 'fast'.*film.*seed|scheme.*film.*seed"):
        parse_scene({**variant(), "scheme": "fast"})


def test_is_the_volume_correction_on_only_where_the_volume_is_conserved():
    assert parse_scene(variant()).time.volume_correction is True
    film = load_scene(SCENES / "flat_film.toml")
    assert film.geometry.lateral != "free"
    assert film.time.volume_correction is False


def test_may_an_adaptive_run_leave_out_dt_and_a_fixed_one_not():
    adaptive = parse_scene(variant(time={"end": 30.0, "adaptive": True}))
    assert adaptive.time.steps is None
    assert adaptive.time.dt == pytest.approx(30.0 / 60)
    with pytest.raises(SceneError, match=r"time\.dt is missing"):
        parse_scene(variant(time={"steps": 10}))


def test_paper_drop_matches_the_seed_and_documented_regime():
    scene = load_scene(SCENES / "paper_drop.toml")
    g, f, s = scene.geometry, scene.fluid, scene.suspension
    assert (g.shape, g.nodes, s.Np, s.Dr, scene.time.dt, scene.time.steps) == (
        "gaussian_drop",
        977,
        7.0,
        0.005,
        0.01,
        30,
    )
    assert s.k > 0.999
    stretch = 4 * f.ebp_constant * g.height**2 * scene.time.t_end
    assert stretch == pytest.approx(2.0, rel=0.02)
    crossing = 0.882 / (f.ebp_constant * g.height**2)
    assert crossing > 1.5 * scene.time.t_end


def test_flat_film_thins_by_more_than_twenty_percent():
    scene = load_scene(SCENES / "flat_film.toml")
    g = scene.geometry
    ratio = 1 / math.sqrt(1 + 4 * scene.fluid.ebp_constant * g.height**2 * scene.time.t_end)
    assert ratio < 0.8
    assert g.lateral == "exact_traction" and scene.suspension.Np == 0.0


def test_newtonian_drop_is_the_paper_drop_without_fibres():
    paper = load_scene(SCENES / "paper_drop.toml")
    newtonian = load_scene(SCENES / "newtonian_drop.toml")
    assert newtonian.suspension.Np == 0.0 and newtonian.output.orientation is False
    assert newtonian.geometry == paper.geometry and newtonian.fluid == paper.fluid


def test_profile_is_vectorised_and_zero_outside():
    g = parse_scene(variant()).geometry
    r = np.array([0.0, 2e-3, 3e-3, 3.1e-3, -1e-3])
    expected = [1e-3, 1e-3 / math.e, 1e-3 * math.exp(-2.25), 0.0, 0.0]
    np.testing.assert_allclose(g.profile(r), expected, rtol=1e-14)
    assert g.profile(np.zeros((2, 3))).shape == (2, 3)
    film = parse_scene(variant(geometry=FILM)).geometry
    np.testing.assert_array_equal(film.profile([0.0, 5e-3, 1e-2, 2e-2]), [1e-3, 1e-3, 1e-3, 0.0])


@pytest.mark.parametrize("geometry", [BASE["geometry"], FILM], ids=["drop", "film"])
def test_area_and_volume_match_quadrature(geometry):
    g = parse_scene(variant(geometry=geometry)).geometry
    r = np.linspace(0.0, g.radius, 20001)
    h = g.profile(r)
    assert g.area() == pytest.approx(np.trapezoid(h, r), rel=1e-7)
    assert g.volume() == pytest.approx(2 * np.pi * np.trapezoid(r * h, r), rel=1e-7)


def test_with_overrides_revalidates():
    scene = parse_scene(variant())
    small = scene.with_overrides({"time.steps": 5, "geometry.nodes": 200})
    assert (small.time.steps, small.geometry.nodes) == (5, 200)
    assert small.fluid == scene.fluid
    faster = scene.with_overrides({"fluid.omega_rpm": 60.0, "suspension.aspect_ratio": 1.0})
    assert faster.fluid.omega == pytest.approx(2 * math.pi)
    assert faster.suspension.k == 0.0
    film = scene.with_overrides({"geometry.shape": "flat_film", "geometry.width": None})
    assert film.geometry.width is None
    with pytest.raises(SceneError) as caught:
        scene.with_overrides({"time.steps": 0})
    assert caught.value.field == "time.steps"
    with pytest.raises(SceneError):
        scene.with_overrides({"time.step.size": 1})


def test_dataclasses_replace_revalidates_and_scene_is_frozen():
    scene = parse_scene(variant())
    assert dataclasses.replace(scene.time, steps=3).steps == 3
    with pytest.raises(SceneError) as caught:
        dataclasses.replace(scene.fluid, viscosity=-1.0)
    assert caught.value.field == "fluid.viscosity"
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.fluid.viscosity = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("closure", ["linear", "hybrid", "ibof", "orw3"])
def test_does_the_orientation_method_follow_the_closure(closure):
    raw = tomllib.loads(Path("scenes/newtonian_drop.toml").read_text())
    raw["suspension"]["closure"] = closure
    raw["time"].pop("orientation_method", None)
    assert parse_scene(raw).time.orientation_method == "rk4"  # exact integrates quadratic only
    raw["time"]["orientation_method"] = "exact"
    with pytest.raises(
        SceneError, match=r"time\.orientation_method = \"exact\" is not allowed"
    ) as e:
        parse_scene(raw)
    assert e.value.field == "time.orientation_method" and "allowed with" in str(e.value)
    raw["suspension"]["closure"] = "quadratic"
    assert parse_scene(raw).time.orientation_method == "exact"
