"""The viz scripts render the tiny synthetic run headless; ellipse glyphs have exact geometry."""

from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from PIL import Image, ImageSequence
from viz_fixture import A_RTHETA, A_RZ, FREE, TIMES, write_run

VIZ = Path(__file__).resolve().parents[1] / "viz"
sys.path.insert(0, str(VIZ))  # the scripts import their helpers (_series, ...) from viz/
SIZE = (320, 200)
# a blank (one-colour) image has variance 0; every figure here has far more than this
MIN_VARIANCE = 25.0


def script(name: str) -> ModuleType:
    """Import ``viz/<name>.py`` (a script or helper on the path, not a package member)."""
    return importlib.import_module(name)


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Directory of the synthetic run."""
    return write_run(tmp_path_factory.mktemp("run")).parent


def assert_picture(image: Image.Image) -> None:
    assert image.size == SIZE
    pixels = np.asarray(image.convert("L"), dtype=float)
    assert pixels.var() > MIN_VARIANCE, f"blank image, variance {pixels.var():.3g}"


def test_series_lists_steps_in_order(run: Path) -> None:
    series = script("_series")
    steps = series.read_series(run / "series.pvd")
    assert [s.t for s in steps] == list(TIMES)
    assert [s.path.name for s in steps] == [f"step_{i:04d}.vtu" for i in range(3)]
    assert [s.index for s in series.select(steps, "0,-1")] == [0, 2]
    assert [s.index for s in series.select(steps, "::2")] == [0, 2]
    assert len(series.read_series(run / "step_0001.vtu")) == 1


@pytest.mark.parametrize("spec", ["7", "x", "1:2:3:4", "5:"])
def test_bad_step_selection_names_the_value(run: Path, spec: str) -> None:
    series = script("_series")
    with pytest.raises(ValueError, match=spec.split(",")[0]):
        series.select(series.read_series(run / "series.pvd"), spec)


@pytest.mark.parametrize(
    ("name", "options", "expected"),
    [
        ("velocity", ["--steps", "1"], ["velocity_step_0001.png"]),
        ("velocity", ["--steps", "1", "--field", "pressure"], ["velocity_pressure_step_0001.png"]),
        (
            "orientation",
            ["--steps", "1"],
            ["orientation_rz_step_0001.png", "orientation_rtheta_step_0001.png"],
        ),
        ("free_surface", [], ["free_surface.png"]),
        (
            "revolve",
            ["--field", "pressure", "--resolution", "24"],
            ["revolve_pressure_step_0002.png"],
        ),
    ],
)
def test_script_writes_a_picture(
    run: Path, tmp_path: Path, name: str, options: list[str], expected: list[str]
) -> None:
    argv = [str(run / "series.pvd"), "--out", str(tmp_path), "--size", *map(str, SIZE)]
    written = script(name).main(argv + options)
    assert [p.name for p in written] == expected
    for path in written:
        assert_picture(Image.open(path))


def test_animation_has_one_frame_per_step(run: Path, tmp_path: Path) -> None:
    argv = [str(run / "series.pvd"), "--out", str(tmp_path), "--size", *map(str, SIZE)]
    (path,) = script("animate").main(argv + ["--field", "lambda1"])
    gif = Image.open(path)
    assert gif.n_frames == len(TIMES)
    for frame in ImageSequence.Iterator(gif):
        assert_picture(frame)


def test_script_runs_from_the_command_line(run: Path, tmp_path: Path) -> None:
    cmd = [sys.executable, str(VIZ / "free_surface.py"), str(run / "series.pvd")]
    out = subprocess.run(
        [*cmd, "--out", str(tmp_path), "--size", *map(str, SIZE)],
        capture_output=True,
        text=True,
        check=True,
    )
    assert Path(out.stdout.strip()) == tmp_path / "free_surface.png"


def radii(outline: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centres (m, 2) and centre-to-outline vectors (m, k, 2) of sampled ellipses."""
    centres = outline.mean(axis=1)  # exact: the samples are uniform in the angle
    return centres, outline - centres[:, None, :]


def major_axis(offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Largest and smallest semi-axis lengths and the major axis angle in [0, π)."""
    length = np.linalg.norm(offsets, axis=-1)
    tip = offsets[np.arange(len(offsets)), length.argmax(axis=1)]
    return length.max(axis=1), length.min(axis=1), np.arctan2(tip[:, 1], tip[:, 0]) % np.pi


def test_isotropic_tensor_gives_circles_of_radius_s_over_3() -> None:
    orientation = script("orientation")
    centres = np.array([[0.0, 0.0], [1.0, 2.0]])
    outline = orientation.ellipses(centres, np.tile(np.eye(2) / 3, (2, 1, 1)), scale=0.6)
    found, offsets = radii(outline)
    np.testing.assert_allclose(found, centres, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(offsets, axis=-1), 0.2, rtol=1e-13)


def test_aligned_tensor_gives_eigenvalue_ratio_along_its_eigenvector() -> None:
    orientation = script("orientation")
    angle = 0.4
    q = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    block = q @ np.diag([0.8, 0.1]) @ q.T
    _, offsets = radii(orientation.ellipses(np.zeros((1, 2)), block[None], scale=2.0))
    major, minor, direction = major_axis(offsets)
    np.testing.assert_allclose(major, 1.6, rtol=1e-13)
    np.testing.assert_allclose(minor, 0.2, rtol=1e-13)
    np.testing.assert_allclose((direction - angle + np.pi / 2) % np.pi, np.pi / 2, atol=1e-12)


@pytest.mark.parametrize(
    ("step", "plane", "ratio", "angle"),
    [
        (0, "rz", 1.0, None),
        (0, "rtheta", 1.0, None),
        (1, "rz", 0.7 / 0.2, np.pi / 6),
        (1, "rtheta", A_RZ[0, 0] / A_RZ[1, 1], 0.0),
        (2, "rtheta", 0.6 / 0.3, np.pi / 3),
        (2, "rz", A_RTHETA[0, 0] / A_RTHETA[2, 2], 0.0),
    ],
)
def test_glyphs_of_the_run_read_the_tensor_blocks(
    run: Path, step: int, plane: str, ratio: float, angle: float | None
) -> None:
    """Is the row-major (r, θ, z) tensor read back into the right 2×2 block and frame?"""
    orientation, series, fields = script("orientation"), script("_series"), script("_fields")
    mesh = series.read_series(run / "series.pvd")[step].load()
    segments = 36
    glyphs = orientation.glyphs(mesh, plane, glyph_scale=0.5, segments=segments)
    outline = np.asarray(glyphs.points)[:, :2].reshape(mesh.n_points, segments, 2)
    centres, offsets = radii(outline)
    np.testing.assert_allclose(centres, np.asarray(mesh.points)[:, :2], atol=1e-15)
    major, minor, direction = major_axis(offsets)
    np.testing.assert_allclose(major / minor, ratio, rtol=1e-10)
    block = orientation.PLANES[plane]
    lam_max = np.linalg.eigvalsh(fields.orientation(mesh)[0][np.ix_(block, block)]).max()
    np.testing.assert_allclose(major, 0.5 * fields.spacing(mesh) * lam_max, rtol=1e-12)
    if angle is not None:
        # axes are undirected: compare angles modulo π
        np.testing.assert_allclose((direction - angle + np.pi / 2) % np.pi, np.pi / 2, atol=1e-10)
    expected_colour = np.linalg.eigvalsh(mesh.point_data["orientation"][0].reshape(3, 3)).max()
    np.testing.assert_allclose(glyphs.point_data["color"], expected_colour, rtol=1e-12)


def test_free_surface_edges_join_free_nodes(run: Path) -> None:
    series, fields = script("_series"), script("_fields")
    mesh = series.read_series(run / "series.pvd")[0].load()
    edges = fields.free_surface_edges(mesh)
    assert len(edges) == 8 + 3  # top row (9 nodes) and outer column (4 nodes) of the fixture
    assert np.all(mesh.point_data["boundary"][edges] & FREE)


@pytest.mark.parametrize(
    ("call", "value"),
    [
        (lambda o, f, m: o.glyphs(m, "xy"), "xy"),
        (lambda o, f, m: o.glyphs(m, "rz", color="red"), "red"),
        (lambda o, f, m: f.scalar(m, "temperature"), "temperature"),
    ],
)
def test_unknown_option_names_the_value(run: Path, call, value: str) -> None:
    mesh = script("_series").read_series(run / "series.pvd")[0].load()
    with pytest.raises(ValueError, match=value):
        call(script("orientation"), script("_fields"), mesh)


def test_revolved_field_sits_on_the_points_it_belongs_to(run: Path) -> None:
    # every point of the swept surface lies at (r, z) of some section point and must carry
    # that point's value: a field attached to renumbered points would not
    mesh = script("_series").read_series(run / "series.pvd")[-1].load()
    solid = script("revolve").revolve(mesh, "v_r", angle=90.0, resolution=6)
    values = script("_fields").scalar(mesh, "v_r")[0]
    x = np.asarray(solid.points)
    rz = np.column_stack([np.hypot(x[:, 0], x[:, 2]), x[:, 1]])
    section = np.asarray(mesh.points)[:, :2]
    nearest = np.argmin(((rz[:, None, :] - section[None, :, :]) ** 2).sum(axis=2), axis=1)
    np.testing.assert_allclose(solid.point_data["v_r"], values[nearest], rtol=1e-12, atol=1e-15)
