"""`make verify` on the sweep engine: studies hand back report parts; the report does not
depend on where or beside what they ran (timings aside)."""

import json
from pathlib import Path

import pytest

from verification.__main__ import main
from verification.report import Report


def fake_study(report: Report, k: int) -> None:
    """What a study does to its report: a section, a table, figures and a plot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    report.section(f"Study {k}")
    report.table(["n", "error"], [[k, 10.0**-k]])
    report.figure(f"study{k}.error", 10.0**-k)
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, k])
    report.plot(fig, f"study{k}.png", f"line {k}")
    plt.close(fig)


def test_merged_parts_write_the_same_files_as_one_report(tmp_path):
    direct = Report(tmp_path / "direct", quick=True)
    for k in (1, 2):
        fake_study(direct, k)
    direct.write("# header\n")

    merged = Report(tmp_path / "merged", quick=True)
    for k in (1, 2):  # each in a report of its own, as on a worker, merged in order
        alone = Report(None, quick=True)
        fake_study(alone, k)
        merged.merge(alone.part())
    merged.write("# header\n")

    names = sorted(p.name for p in (tmp_path / "direct").iterdir())
    assert names == ["figures.json", "index.md", "study1.png", "study2.png"]
    for name in names:
        assert (tmp_path / "direct" / name).read_bytes() == (
            tmp_path / "merged" / name
        ).read_bytes()
    assert "![line 2](study2.png)" in (tmp_path / "merged" / "index.md").read_text()


def test_a_report_without_a_folder_cannot_be_written():
    with pytest.raises(ValueError, match="needs an out_dir"):
        Report(None, quick=True).write("# header\n")


def without_timings(folder: Path) -> dict[str, object]:
    """The report's files, less the header line (total time, engine) and the wall_s figures."""
    index = (folder / "index.md").read_text().splitlines()
    assert index[2].startswith("Mode: ")
    figures = json.loads((folder / "figures.json").read_text())
    files: dict[str, object] = {p.name: p.read_bytes() for p in folder.glob("*.png")}
    files["index.md"] = index[:2] + index[3:]
    files["figures.json"] = {k: v for k, v in figures.items() if not k.startswith("wall_s.")}
    return files


@pytest.mark.slow
@pytest.mark.timeout(900)  # two quick studies three times, on a shared 2-core machine
def test_the_report_is_the_same_in_process_and_on_one_or_two_workers(tmp_path):
    studies = ["--only", "patch", "rheology", "--quick"]
    runs = {
        "here": [],
        "one worker": ["--workers", "1"],
        "two workers": ["--workers", "2"],
    }
    reports = {}
    for name, engine in runs.items():
        assert main([*studies, "--out", str(tmp_path / name), *engine]) == 0
        reports[name] = without_timings(tmp_path / name)
    assert sorted(reports["here"]) == [
        "figures.json",
        "index.md",
        "patch_errors.png",
        "rheology.png",
    ]
    assert reports["one worker"] == reports["here"]
    assert reports["two workers"] == reports["here"]
    header = (tmp_path / "two workers" / "index.md").read_text().splitlines()[2]
    assert "WORKERS=2" in header and "on 2 local Dask worker processes" in header


def test_two_workers_share_the_studies_longest_first(monkeypatch):
    """Longest-first list scheduling: the long study takes one worker, the short ones the other.

    Fake studies (sleeps) on two in-process worker threads: a short study queued on the long
    one's worker would run there after it. (The scheduler also placed them so when every study
    was submitted at once: this holds the schedule, it did not reproduce the idle worker.)
    """
    import time

    from verification import engine

    seconds = {"long": 3.0, "short_a": 0.3, "short_b": 0.3, "short_c": 0.3}

    def fake_study(name: str, quick: bool, shared_runs=None) -> engine.StudyResult:
        time.sleep(seconds[name])
        return engine.StudyResult(name, "ok", seconds[name], Report(None, quick=quick).part())

    monkeypatch.setattr(engine, "run_study", fake_study)
    monkeypatch.setattr(engine, "expected_wall", seconds.get)
    from dask.distributed import Client, LocalCluster

    from nem.sweep import engine as sweep_engine

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False) as cluster:
        monkeypatch.setattr(sweep_engine, "dask_client", lambda workers, scheduler: Client(cluster))
        order = ["short_a", "long", "short_b", "short_c"]
        results = engine.run_studies(order, True, workers=2)
    assert [result.name for result in results] == order
    where = {result.name: result.where for result in results}
    assert where["long"] not in {where[name] for name in order if name != "long"}
