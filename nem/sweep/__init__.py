"""Parameter sweeps: a grid of scene overrides × solvers, each case one task on Dask.

Modules: ``overrides`` (``key=value`` and nested tables → dotted overrides), ``spec`` (the sweep
file → validated cases), ``case`` (case ids, scene hashes, running one case into its folder),
``engine`` (a ``dask.distributed`` client: local cluster or an existing scheduler), ``runner``
(resume, submit, collect), ``results`` (sweep.csv, sweep.json), ``plots``, ``progress``.
Only ``engine`` and ``runner`` import dask, and only when called.
"""

#: The end-of-run figures of a case that a sweep can plot against its grid keys.
METRICS = (
    "h_axis",
    "volume_drift",
    "min_eig_a",
    "max_eig_a",
    "h_solids",
    "wall_s",
    "t_end",
    "steps",
)
