"""Parameter sweeps: a grid of scene overrides × solvers, each case one task on Dask.

Modules: ``overrides`` (``key=value`` and nested tables → dotted overrides), ``spec`` (the sweep
file → validated cases), ``case`` (case ids, scene hashes, running one case into its folder),
``engine`` (a ``dask.distributed`` client: local cluster or an existing scheduler), ``runner``
(resume, submit, collect), ``results`` (sweep.csv, sweep.json), ``plots``, ``progress``.
Only ``engine`` and ``runner`` import dask, and only when called.
"""

#: The end-of-run figures of a case, in the order of their ``sweep.csv`` columns
#: (``nem.sweep.results``); a sweep can plot each against its grid keys.
METRICS = (
    "steps",
    "t_end",
    "h_axis",
    "volume_drift",
    "min_eig_a",
    "max_eig_a",
    "h_solids",
    "wall_s",
)
