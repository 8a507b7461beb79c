"""Sweeps on Dask: resume, --force, failed cases, a worker with other code, the command."""

import csv
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from nem.cli import main
from nem.sweep.case import PARTIAL
from nem.sweep.engine import WorkerMismatch, check_worker, code_fingerprint, dask_client
from nem.sweep.runner import run_sweep
from nem.sweep.spec import parse_sweep

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenes" / "paper_drop.toml"
TINY = {"geometry.nodes": 60, "time.steps": 2}  # a case of about a second

pytestmark = pytest.mark.timeout(180)  # a hung cluster fails the test instead of blocking CI


@pytest.fixture(scope="module")
def cluster():
    """Two worker threads in this process, quick to start, on TCP like an external cluster.

    The worker-process path is tested by the command below and by test_sweep_faults.
    """
    from dask.distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=False,
        protocol="tcp://",
        dashboard_address=":0",
    ) as running:
        yield running


@pytest.fixture(scope="module")
def client(cluster):
    from dask.distributed import Client

    with Client(cluster) as c:
        yield c


def omega_sweep(tmp_path, values, **extra):
    data = {"scene": str(PAPER), "set": {**TINY, **extra}, "grid": {"fluid.omega_rpm": values}}
    return parse_sweep(data, tmp_path / "omega.toml")


def test_a_rerun_skips_what_is_done_and_reruns_what_is_not(tmp_path, client):
    out = tmp_path / "out"
    sweep = omega_sweep(tmp_path, [1000, 2000, 3000])
    first = run_sweep(sweep, out, client=client, progress=False)
    assert [row["status"] for row in first.rows] == ["ok"] * 3
    assert not any(row["resumed"] for row in first.rows)
    assert not (out / PARTIAL).exists()

    again = run_sweep(sweep, out, client=client, progress=False)
    assert all(row["resumed"] for row in again.rows)
    assert [row["h_axis"] for row in again.rows] == [row["h_axis"] for row in first.rows]

    # a sweep killed mid-case leaves a summary still "running"; another case never started
    ids = [case.case_id for case in sweep.cases]
    summary = json.loads((out / ids[0] / "summary.json").read_text())
    (out / ids[0] / "summary.json").write_text(json.dumps({**summary, "status": "running"}))
    for path in (out / ids[1]).iterdir():
        path.unlink()
    (out / ids[1]).rmdir()
    resumed = run_sweep(sweep, out, client=client, progress=False)
    assert [row["resumed"] for row in resumed.rows] == [False, False, True]
    assert [row["status"] for row in resumed.rows] == ["ok"] * 3

    forced = run_sweep(sweep, out, client=client, force=True, progress=False)
    assert not any(row["resumed"] for row in forced.rows)
    # the same scene gives the same numbers, run again
    assert [row["h_axis"] for row in forced.rows] == [row["h_axis"] for row in first.rows]

    # another resolved scene in the same folder (one more step) is not taken for done
    longer = omega_sweep(tmp_path, [1000, 2000, 3000], **{"time.steps": 3})
    rerun = run_sweep(longer, out, client=client, progress=False)
    assert not any(row["resumed"] for row in rerun.rows)
    assert [row["steps"] for row in rerun.rows] == [3, 3, 3]


def test_a_failed_case_is_recorded_and_the_sweep_goes_on(tmp_path, client):
    data = {"scene": str(PAPER), "set": TINY, "grid": {"time.dt": [0.01, 10.0, 0.02]}}
    sweep = parse_sweep(data, tmp_path / "dt.toml")
    done = run_sweep(sweep, tmp_path / "out", client=client, progress=False)
    assert [row["status"] for row in done.rows] == ["ok", "failed", "ok"]
    assert "spacings" in done.failed[0]["reason"]
    rerun = run_sweep(sweep, tmp_path / "out", client=client, progress=False)
    assert [row["resumed"] for row in rerun.rows] == [True, False, True]  # failed: tried again


def test_a_worker_with_other_code_stops_the_sweep(tmp_path, client, monkeypatch):
    with pytest.raises(WorkerMismatch, match="runs other code"):
        check_worker("0" * 16)
    with pytest.raises(WorkerMismatch, match="not visible on the Dask worker"):
        check_worker(code_fingerprint(), str(tmp_path / "elsewhere"))
    import nem.sweep.runner

    monkeypatch.setattr(nem.sweep.runner, "code_fingerprint", lambda: "0" * 16)
    with pytest.raises(WorkerMismatch, match="install the same revision"):
        run_sweep(omega_sweep(tmp_path, [1000, 2000]), tmp_path / "out", client=client)


def test_a_sweep_on_a_running_scheduler(tmp_path, cluster):
    sweep = omega_sweep(tmp_path, [1000, 2000])
    done = run_sweep(sweep, tmp_path / "out", scheduler=cluster.scheduler_address, progress=False)
    assert [row["status"] for row in done.rows] == ["ok", "ok"]
    assert all((tmp_path / "out" / case.case_id / "summary.json").exists() for case in sweep.cases)


def test_an_unreachable_scheduler_is_an_input_error(monkeypatch):
    import nem.sweep.engine

    monkeypatch.setattr(nem.sweep.engine, "CONNECT_TIMEOUT", "1s")
    with pytest.raises(ValueError, match="cannot reach the Dask scheduler tcp://127.0.0.1:9"):
        with dask_client(scheduler="tcp://127.0.0.1:9"):
            pass


def test_engine_options_are_checked():
    with pytest.raises(ValueError, match="not both"):
        with dask_client(2, "tcp://127.0.0.1:1"):
            pass
    with pytest.raises(ValueError, match="workers = 0 is not allowed"):
        with dask_client(0):
            pass


def test_the_command_runs_a_sweep_on_local_worker_processes(tmp_path, capsys):
    sweep = tmp_path / "dt.toml"
    sweep.write_text(
        f'scene = "{PAPER}"\n[set]\n"geometry.nodes" = 60\n"time.steps" = 2\n'
        '[grid]\n"time.dt" = [0.01, 10.0]\n'
    )
    out = tmp_path / "out"
    argv = ["sweep", str(sweep), "--out", str(out), "--workers", "1", "--no-progress"]
    assert main(argv) == 3  # one case failed
    captured = capsys.readouterr()
    assert "1 of 2 cases ok (0 already done), 1 failed" in captured.out
    assert "nem__time.dt=10 failed: step 1 (t = 0 s): nodes would move" in captured.err
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    assert [(r["case_id"], r["status"]) for r in rows] == [
        ("nem__time.dt=0.01", "ok"),
        ("nem__time.dt=10", "failed"),
    ]
    assert (out / "sweep.json").exists()
    assert (out / "sweep_h_axis_t.png").exists() and (out / "sweep_h_axis.png").exists()
    assert (out / "nem__time.dt=0.01" / "series.pvd").exists()
    # the same ok case in a sweep of its own is found done: no cluster is started
    sweep.write_text(sweep.read_text().replace("[0.01, 10.0]", "[0.01]"))
    assert main(argv) == 0
    assert "1 of 1 cases ok (1 already done), 0 failed" in capsys.readouterr().out


def test_bad_sweep_options_exit_2(tmp_path, capsys):
    assert main(["sweep", str(tmp_path / "none.toml")]) == 2
    assert "cannot read the file" in capsys.readouterr().err
    sweep = tmp_path / "s.toml"
    sweep.write_text(f'scene = "{PAPER}"\n[grid]\n"suspension.Npp" = [1]\n')
    assert main(["sweep", str(sweep)]) == 2
    err = capsys.readouterr().err
    assert "case nem__suspension.Npp=1: suspension.Npp is not a known key" in err
    assert "Traceback" not in err
    sweep.write_text(f'scene = "{PAPER}"\n')
    assert main(["sweep", str(sweep), "--workers", "0"]) == 2
    assert "--workers 0 is not allowed" in capsys.readouterr().err


def test_nem_run_does_not_import_dask():
    code = "import sys, nem.cli; print('dask' in sys.modules, 'matplotlib' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["False", "False"]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper_drop_Dr", "solver_resolution"])
def test_every_case_of_the_example_sweeps_runs(tmp_path, client, name):
    path = ROOT / "scenes" / "sweeps" / f"{name}.toml"
    data = tomllib.loads(path.read_text())
    data["set"] = {**data.get("set", {}), "time.steps": 2}  # each case's scene and solver, briefly
    sweep = parse_sweep(data, path)
    done = run_sweep(sweep, tmp_path, client=client, progress=False)
    assert [row["status"] for row in done.rows] == ["ok"] * len(sweep.cases)
    assert [row["steps"] for row in done.rows] == [2] * len(sweep.cases)
