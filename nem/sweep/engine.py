"""The engine sweeps and ``make verify`` run on: a ``dask.distributed`` client.

Default: a ``LocalCluster`` of worker *processes*, one thread each (the solvers are
single-threaded numpy; Dask's nanny already sets ``OPENBLAS_NUM_THREADS=1`` and friends in its
workers), its HTTP endpoint on a free port (8787 may be taken by another cluster).
``scheduler="tcp://host:8786"`` connects to an existing cluster instead. Dask is imported here,
inside the functions, so that ``nem run`` never pays for it.

A worker that dies mid-task is replaced by its nanny and the task is run again on another worker
(the scheduler's ``distributed.scheduler.allowed-failures``, 3 by default, bounds how often).

Every task checks first that its worker runs the client's code (:func:`check_worker`): a worker
on an external cluster with another revision of this repository would otherwise give answers
from other code without saying so.
"""

from __future__ import annotations

import hashlib
import os
import socket
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from typing import Any

from nem.errors import InputError

REPO = Path(__file__).resolve().parents[2]
#: What a worker must share with the client: the packages' sources and the scenes they read.
SOURCES = (
    ("nem", "*.py"),
    ("fem_baseline", "*.py"),
    ("verification", "*.py"),
    ("scenes", "*.toml"),
)
#: Dask settings of the local cluster: the statistical profiler samples every task's stack for
#: a dashboard nobody reads here, at a cost in every task's CPU time.
LOCAL_CONFIG = {"distributed.worker.profile.enabled": False}
CONNECT_TIMEOUT = "30s"  # reaching a scheduler; a scheduler that is up answers in milliseconds


class WorkerMismatch(InputError):
    """A worker that cannot run the client's tasks (other code, or a folder it cannot see)."""


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """SHA-256 (16 hex digits) of the repository's sources and scenes, by relative path."""
    digest = hashlib.sha256()
    for folder, pattern in SOURCES:
        for path in sorted((REPO / folder).rglob(pattern)):
            digest.update(str(path.relative_to(REPO)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def check_worker(fingerprint: str, shared_dir: str | None = None) -> None:
    """Refuse to run on a worker with other code, or that cannot see ``shared_dir``.

    Raises
    ------
    WorkerMismatch
        naming the worker's host and what to fix.
    """
    host = socket.gethostname()
    if code_fingerprint() != fingerprint:
        raise WorkerMismatch(
            f"the Dask worker on {host} runs other code than the client (sources in {REPO}): "
            "install the same revision of nem-spincoat on every worker"
        )
    if shared_dir is not None and not Path(shared_dir).is_dir():
        raise WorkerMismatch(
            f"the output folder {shared_dir} is not visible on the Dask worker on {host}: "
            "a sweep on a cluster needs it on a filesystem every worker shares, at the same path"
        )


def default_workers(tasks: int) -> int:
    """One worker per core, but no more workers than tasks."""
    return max(1, min(os.cpu_count() or 1, tasks))


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None) -> Iterator[Any]:
    """A ``dask.distributed.Client``: on ``scheduler`` if given, else a local cluster.

    Parameters
    ----------
    workers : int >= 1, worker processes of the local cluster (default: one per core)
    scheduler : str, address of a running scheduler (``tcp://host:8786``)

    Raises
    ------
    InputError
        for both options at once, a worker count below 1 or a scheduler that cannot be reached.
    """
    if workers is not None and scheduler is not None:
        raise InputError("give a worker count or a scheduler address, not both")
    if workers is not None and workers < 1:
        raise InputError(f"workers = {workers} is not allowed: must be an integer >= 1")
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError) as error:
            raise InputError(f"cannot reach the Dask scheduler {scheduler}: {error}") from None
        with client:
            yield client
        return
    n = workers or os.cpu_count() or 1
    with (
        dask.config.set(LOCAL_CONFIG),
        LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client
