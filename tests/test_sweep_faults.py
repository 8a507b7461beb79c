"""Faults lose nothing: a worker process killed mid-case is replaced and its case run again."""

import json
import os
import signal
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import pytest

from nem.io import read_summary
from nem.sweep.case import CASE_FILE, PARTIAL
from nem.sweep.runner import run_sweep
from nem.sweep.spec import parse_sweep

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenes" / "paper_drop.toml"
STEPS = 6


def attempts(out: Path) -> dict[int, list[str]]:
    """pid → cases that worker process is writing now (its private folders under .partial)."""
    found: dict[int, list[str]] = {}
    for folder in (out / PARTIAL).glob("*") if (out / PARTIAL).is_dir() else ():
        case_id, _host, pid, _random = folder.name.rsplit(".", 3)
        found.setdefault(int(pid), []).append(case_id)
    return found


def assert_complete(folder: Path) -> None:
    """An ok run with every step of series.pvd on disk and readable, and its case.json."""
    summary = read_summary(folder)
    assert summary["status"] == "ok", (folder.name, summary["reason"])
    assert [s["step"] for s in summary["steps"]] == list(range(STEPS + 1))
    files = [d.get("file") for d in ET.parse(folder / "series.pvd").getroot().iter("DataSet")]
    assert files == [f"step_{i:04d}.vtu" for i in range(STEPS + 1)]
    for name in files:
        assert len(meshio.read(folder / name).points) > 0
    assert (folder / CASE_FILE).exists()
    assert not list(folder.glob(".*.tmp"))  # no temporary file of an atomic write left


@pytest.mark.timeout(120)  # a hang fails the test instead of blocking the suite
def test_killing_a_worker_mid_case_loses_no_case(tmp_path):
    from dask.distributed import Client, LocalCluster

    # six cases of about a second each on two worker processes
    data = {
        "scene": str(PAPER),
        "set": {"geometry.nodes": 60, "time.steps": STEPS},
        "grid": {"fluid.omega_rpm": [1000, 1500, 2000, 2500, 3000, 3500]},
    }
    sweep = parse_sweep(data, tmp_path / "omega.toml")
    out = tmp_path / "out"
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        Client(cluster) as client,
    ):
        pids = set(client.run(os.getpid).values())
        outcome: dict = {}
        sweep_thread = threading.Thread(
            target=lambda: outcome.update(run=run_sweep(sweep, out, client=client, progress=False))
        )
        sweep_thread.start()
        victim, deadline = None, time.monotonic() + 60
        while victim is None and sweep_thread.is_alive() and time.monotonic() < deadline:
            busy = {pid: cases for pid, cases in attempts(out).items() if pid in pids}
            if busy:  # a worker is in the middle of a case: kill it there
                victim = min(busy)
                os.kill(victim, signal.SIGKILL)
                interrupted = busy[victim]
            time.sleep(0.02)
        sweep_thread.join(timeout=100)
        assert victim is not None, "no worker was seen running a case"
        assert not sweep_thread.is_alive()
        assert victim not in set(client.run(os.getpid).values())  # the nanny replaced it

    rows = outcome["run"].rows
    assert [row["status"] for row in rows] == ["ok"] * len(sweep.cases)
    for case in sweep.cases:
        assert_complete(out / case.case_id)
    assert not (out / PARTIAL).exists()  # the killed attempt's folder is gone
    for case_id in interrupted:  # the case the kill interrupted was run again elsewhere
        assert json.loads((out / case_id / CASE_FILE).read_text())["pid"] != victim
