"""The ``nem`` command: check prints the resolved scene, run maps outcomes to exit codes."""

import io
import subprocess
import sys
import tomllib
import types
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from nem.cli import format_scene, main
from nem.errors import BlowUp, InputError
from nem.progress import Progress
from nem.scene import load_scene, parse_scene

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenes" / "paper_drop.toml"


def bad_scene(tmp_path: Path) -> Path:
    path = tmp_path / "bad.toml"
    path.write_text(PAPER.read_text().replace("viscosity = 10.0", "viscosity = -1.0"))
    return path


def test_check_prints_toml_that_parses_back_to_the_scene(capsys):
    assert main(["check", str(PAPER)]) == 0
    printed = tomllib.loads(capsys.readouterr().out)
    assert parse_scene(printed) == load_scene(PAPER)


def test_check_json(capsys):
    assert main(["check", str(PAPER), "--json"]) == 0
    assert '"omega": 209.4395102393195' in capsys.readouterr().out


def test_format_scene_shows_rpm_and_node_count():
    text = format_scene(load_scene(PAPER))
    assert "# omega = 2000 rpm" in text and "# initial nodes = " in text


def test_check_as_module_in_a_subprocess():
    done = subprocess.run(
        [sys.executable, "-m", "nem", "check", str(PAPER)], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert 'name = "paper_drop"' in done.stdout


def test_check_bad_scene_exits_2_naming_the_field(tmp_path, capsys):
    assert main(["check", str(bad_scene(tmp_path))]) == 2
    err = capsys.readouterr().err
    assert "fluid.viscosity = -1.0 is not allowed: must be > 0 [Pa s]" in err
    assert "Traceback" not in err


def test_check_missing_file_exits_2(tmp_path, capsys):
    assert main(["check", str(tmp_path / "none.toml")]) == 2
    assert "cannot read" in capsys.readouterr().err


@dataclass
class FakeResult:
    status: str
    reason: str | None
    records: list = field(default_factory=list)
    out_dir: Path | None = None
    last: None = None


@pytest.fixture
def fake_solvers(monkeypatch):
    """Stand-ins for nem.registry / nem.driver: record calls, return what a test asks for."""
    calls: dict = {"outcome": FakeResult("ok", None)}

    def make_stepper(scene, name):
        calls["stepper"] = (scene.name, name)
        if name == "fem-p2p1":
            raise InputError("solver 'fem-p2p1' is not built")
        return object()

    def run(scene, stepper, out_dir, *, progress=True):
        calls["run"] = (Path(out_dir), progress)
        if isinstance(calls["outcome"], Exception):
            raise calls["outcome"]
        return calls["outcome"]

    monkeypatch.setitem(
        sys.modules, "nem.registry", types.SimpleNamespace(make_stepper=make_stepper)
    )
    monkeypatch.setitem(sys.modules, "nem.driver", types.SimpleNamespace(run=run))
    return calls


def test_run_ok_uses_default_out_dir(fake_solvers, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(PAPER), "--no-progress"]) == 0
    assert fake_solvers["stepper"] == ("paper_drop", "nem")
    assert fake_solvers["run"] == (Path("out/paper_drop-nem"), False)


def test_run_passes_out_and_solver(fake_solvers, tmp_path):
    out = tmp_path / "here"
    assert main(["run", str(PAPER), "--out", str(out), "--solver", "fem-p1p0"]) == 0
    assert fake_solvers["stepper"] == ("paper_drop", "fem-p1p0")
    assert fake_solvers["run"] == (out, True)


def test_run_failed_status_exits_3_with_reason(fake_solvers, tmp_path, capsys):
    fake_solvers["outcome"] = FakeResult("failed", "step 7: empty alpha-shape")
    assert main(["run", str(PAPER), "--out", str(tmp_path)]) == 3
    assert "step 7: empty alpha-shape" in capsys.readouterr().err


def test_run_blowup_exception_exits_3(fake_solvers, tmp_path, capsys):
    fake_solvers["outcome"] = BlowUp("NaN in velocity")
    assert main(["run", str(PAPER), "--out", str(tmp_path)]) == 3
    assert "NaN in velocity" in capsys.readouterr().err


def test_run_bad_scene_exits_2_before_any_work(fake_solvers, tmp_path, capsys):
    assert main(["run", str(bad_scene(tmp_path))]) == 2
    assert "fluid.viscosity" in capsys.readouterr().err
    assert "stepper" not in fake_solvers and "run" not in fake_solvers


def test_run_solver_input_error_exits_2(fake_solvers, tmp_path, capsys):
    assert main(["run", str(PAPER), "--solver", "fem-p2p1", "--out", str(tmp_path)]) == 2
    assert "fem-p2p1" in capsys.readouterr().err
    assert "run" not in fake_solvers


def test_unknown_solver_is_an_argparse_error(capsys):
    with pytest.raises(SystemExit) as caught:
        main(["run", str(PAPER), "--solver", "fdm"])
    assert caught.value.code == 2
    assert "fdm" in capsys.readouterr().err


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_line_on_a_terminal():
    stream = FakeTerminal()
    bar = Progress(30, enabled=True, stream=stream)
    bar.update(0, 0.0, 1.0, 0.5)
    bar.update(1, 0.01, 1.001, 0.2)
    bar.update(2, 0.02, 1.002, 0.4)
    bar.close()
    text = stream.getvalue()
    assert "step 2/30" in text and "+2.0e-03" in text
    assert "0.3 s/step" in text and "ETA 8.4 s" in text
    assert text.endswith("\n")


@pytest.mark.parametrize("stream", [io.StringIO(), FakeTerminal()], ids=["pipe", "terminal"])
def test_progress_is_silent_when_disabled(stream):
    bar = Progress(5, enabled=False, stream=stream, log_every=0.0)
    bar.update(1, 0.1, 1.0, 0.1)
    bar.close()
    assert stream.getvalue() == ""


def test_progress_on_a_pipe_writes_a_line_every_log_every_seconds():
    stream = io.StringIO()
    bar = Progress(10, enabled=True, stream=stream, log_every=1.0)
    for step in range(1, 11):  # 0.4 s of wall a step: lines after steps 3, 6 and 9
        bar.update(step, 0.1 * step, 1.0, 0.4)
    bar.close()
    lines = stream.getvalue().splitlines()
    assert [line.split()[1] for line in lines] == ["3/10", "6/10", "9/10"]
    assert "\r" not in stream.getvalue()


def test_run_set_overrides_the_scene(fake_solvers, tmp_path, monkeypatch):
    seen = {}
    fake = sys.modules["nem.registry"]

    def make_stepper(scene, name):
        seen["scene"] = scene
        return object()

    monkeypatch.setattr(fake, "make_stepper", make_stepper)
    argv = ["run", str(PAPER), "--out", str(tmp_path), "--set", "suspension.Np=30"]
    assert main([*argv, "--set", "fluid.omega_rpm=3000", "--set", "geometry.nodes=400"]) == 0
    scene = seen["scene"]
    assert scene.suspension.Np == 30.0 and scene.geometry.nodes == 400
    assert scene.fluid.omega_rpm == pytest.approx(3000.0)
    assert scene == load_scene(PAPER).with_overrides(
        {"suspension.Np": 30, "fluid.omega_rpm": 3000, "geometry.nodes": 400}
    )


def test_run_set_bad_key_names_the_valid_keys_of_its_section(fake_solvers, capsys):
    assert main(["run", str(PAPER), "--set", "suspension.Npp=30"]) == 2
    err = capsys.readouterr().err
    assert "suspension.Npp is not a known key: allowed keys are Np, Dr, k, closure" in err
    assert "stepper" not in fake_solvers and "Traceback" not in err


@pytest.mark.parametrize(
    ("item", "message"),
    [
        ("geometry.nodes=4.5", "geometry.nodes = 4.5 is not allowed: must be an integer in [20,"),
        ("time.dt=-1", "time.dt = -1 is not allowed: must be > 0 [s]"),
        ("time.steps", "--set 'time.steps' is not allowed: write section.field=value"),
        ("time.steps=[1]", "--set time.steps: '[1]' is not allowed: give a single value"),
    ],
)
def test_run_set_bad_values_exit_2_with_the_scene_message(fake_solvers, capsys, item, message):
    assert main(["run", str(PAPER), "--set", item]) == 2
    assert message in capsys.readouterr().err


def test_check_set_prints_the_overridden_scene(capsys):
    # the paper drop asks for the exact integrator, which the linear closure does not admit
    argv = ["check", str(PAPER), "--set", "suspension.closure=linear", "--json"]
    assert main(argv) == 2
    assert "time.orientation_method" in capsys.readouterr().err
    assert main([*argv, "--set", "time.orientation_method=rk4"]) == 0
    assert '"closure": "linear"' in capsys.readouterr().out
