"""Runs shared by the studies of one verification: computed once, read by the others.

Some studies run the same run: the 60 s NEM spins of ``spin_long`` are member 0 of
``spin_ensemble``'s ensembles and the ×1 run of ``spin_steps``. ``python -m verification``
gives every study one folder (:func:`use`) for the whole invocation; :func:`shared` keys a run by
what determines it and computes it the first time it is asked for. A study that asks while
another computes it waits for it (an exclusive lock on the key's file, so two Dask worker
processes never compute the same run twice), then reads it.

The folder lives as long as the invocation: without one (a study run on its own, the tests)
every call computes, and nothing is read from an earlier invocation, so every figure of a report
comes from a run of that report's invocation.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import pickle
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")

_folder: Path | None = None


def use(folder: str | Path | None) -> None:
    """Share runs through ``folder`` from now on in this process (None: compute every call)."""
    global _folder
    _folder = None if folder is None else Path(folder)
    if _folder is not None:
        _folder.mkdir(parents=True, exist_ok=True)


def digest(key: Mapping[str, Any]) -> str:
    """SHA-256 of ``key`` as canonical JSON (sorted keys; values JSON cannot hold by repr)."""
    text = json.dumps(key, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def shared(key: Mapping[str, Any], compute: Callable[[], T]) -> T:
    """The value of ``compute()`` for ``key``: computed once per folder, read after that.

    ``key`` must hold everything the run depends on but the code (one folder, one code
    revision). The value is written to a temporary file and renamed, so a run that fails leaves
    no entry and the next caller computes it again.
    """
    if _folder is None:
        return compute()
    name = digest(key)
    path = _folder / f"{name}.pkl"
    with open(_folder / f"{name}.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if path.exists():
            with open(path, "rb") as stored:
                return pickle.load(stored)
        value = compute()
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        with open(partial, "wb") as out:
            pickle.dump(value, out, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(partial, path)
        return value
