"""The commit-msg hook refuses subjects over 72 characters (figures go in the body)."""

import shutil
import subprocess

import pytest

from verification.report import REPO

HOOK = REPO / ".githooks" / "commit-msg"


@pytest.mark.skipif(shutil.which("sh") is None, reason="no POSIX shell")
@pytest.mark.parametrize(
    ("subject", "ok"), [("Add a test", True), ("x" * 72, True), ("é" * 73, False)]
)
def test_does_the_hook_refuse_only_subjects_over_72_characters(tmp_path, subject, ok):
    message = tmp_path / "MSG"
    message.write_text(f"{subject}\n\nbody with figures: 3.35 % and more, as long as it likes\n")
    done = subprocess.run(["sh", str(HOOK), str(message)], capture_output=True, text=True)
    assert (done.returncode == 0) is ok, done.stderr
