"""What code wrote a report: the git commit, whether the tree was clean, and a code fingerprint.

Computed when the run starts, so the report header names the code its figures came from. The
fingerprint (``nem.sweep.engine.code_fingerprint``: SHA-256 over the sources of ``nem/``,
``fem_baseline/``, ``verification/`` and the scenes) needs no git, so a tarball without
``.git`` still stamps it; the commit and the clean flag are then reported as unknown.
"""

from __future__ import annotations

import subprocess
from dataclasses import dataclass
from pathlib import Path

from nem.sweep.engine import code_fingerprint
from verification.report import REPO

GIT_TIMEOUT_S = 30.0  # a git that hangs (a locked index on a network drive) must not stop verify


@dataclass(frozen=True)
class Provenance:
    """``commit`` (40 hex digits) and ``clean`` are None when git or the repository is absent."""

    commit: str | None
    clean: bool | None
    fingerprint: str

    def markdown(self) -> str:
        """One sentence for the report header."""
        commit = f"`{self.commit[:12]}`" if self.commit else "unknown (no git repository)"
        if self.clean is None:
            tree = "tree state unknown"
        else:
            tree = "clean tree" if self.clean else "**tree with uncommitted changes**"
        return f"Code: commit {commit}, {tree}, code fingerprint `{self.fingerprint}`."


def _git(args: list[str], repo: Path) -> str | None:
    """The stdout of ``git -C repo ARGS``, or None if git is missing or fails."""
    try:
        done = subprocess.run(
            ["git", "-C", str(repo), *args],
            capture_output=True,
            text=True,
            timeout=GIT_TIMEOUT_S,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout if done.returncode == 0 else None


def provenance(repo: Path = REPO) -> Provenance:
    """The commit of ``repo``, whether ``git status --porcelain`` is empty, and the fingerprint."""
    head = _git(["rev-parse", "HEAD"], repo)
    commit = head.strip() if head else None
    status = _git(["status", "--porcelain"], repo) if commit else None
    clean = None if status is None else status.strip() == ""
    return Provenance(commit, clean, code_fingerprint())
