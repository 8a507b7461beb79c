"""A written report names no machine path: it reads the same on every checkout."""

import pytest

from verification.report import REPO, Report, repo_relative


def test_does_a_report_refuse_an_absolute_repository_path(tmp_path):
    report = Report(tmp_path / "r", quick=True)
    report.text(f"the run is in {REPO / 'out' / 'run'}")
    with pytest.raises(ValueError, match="absolute path"):
        report.write("# header\n")
    assert not (tmp_path / "r" / "index.md").exists()  # nothing half-written


def test_does_a_report_with_repository_relative_paths_write(tmp_path):
    report = Report(tmp_path / "r", quick=True)
    report.text(f"the run is in {repo_relative(REPO / 'out' / 'run')}")
    report.write("# header\n")
    assert "out/run" in (tmp_path / "r" / "index.md").read_text()
