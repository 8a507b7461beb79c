"""The report header names the code it came from: commit, clean tree, fingerprint."""

import shutil
import subprocess

import pytest

from verification import provenance as prov

needs_git = pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")


def _git(repo, *args):
    subprocess.run(
        ["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t", *args],
        check=True,
        capture_output=True,
    )


def test_does_a_folder_without_git_stamp_only_the_fingerprint(tmp_path):
    stamp = prov.provenance(tmp_path)
    assert stamp.commit is None and stamp.clean is None
    assert len(stamp.fingerprint) == 16 and int(stamp.fingerprint, 16) >= 0
    assert "unknown" in stamp.markdown() and stamp.fingerprint in stamp.markdown()


def test_does_a_missing_git_executable_not_stop_the_stamp(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # no git on the PATH
    stamp = prov.provenance()
    assert stamp.commit is None and stamp.clean is None


@needs_git
def test_does_the_stamp_tell_a_clean_tree_from_a_changed_one(tmp_path):
    _git(tmp_path, "init", "-q")
    (tmp_path / "a.py").write_text("x = 1\n")
    _git(tmp_path, "add", "a.py")
    _git(tmp_path, "commit", "-q", "-m", "Add a")
    clean = prov.provenance(tmp_path)
    assert clean.clean is True and len(clean.commit) == 40
    assert clean.commit[:12] in clean.markdown() and "clean tree" in clean.markdown()
    (tmp_path / "a.py").write_text("x = 2\n")
    changed = prov.provenance(tmp_path)
    assert changed.clean is False and changed.commit == clean.commit
    assert "uncommitted" in changed.markdown()
