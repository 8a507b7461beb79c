# Two commands do everything on a fresh machine (Python ≥ 3.11, pip, gcc):
#   make verify   — set up, run the verification studies (reports/) and the slow test suites
#                   (QUICK=1: reduced sizes, written to out/reports-quick/, never to reports/;
#                    WORKERS=N: the studies as tasks on N local Dask workers;
#                    SCHEDULER=tcp://host:8786: on an existing Dask cluster)
#   make test     — set up, run the fast test suite
#   make bench    — the scaling benchmark, NEM step and FEM P2–P1 solve, into out/bench/
#                   (BENCH_SIZES="1000 10000": other node counts; BENCH_1E6=1: add 10⁶ nodes,
#                    memory-limited in a child process)
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
LOCK   := requirements/lock.txt
# the optional extra `remesh` (gmsh, GPL: docs/ale_remesh.md); REMESH=0 leaves it out
LOCK_REMESH := requirements/lock-remesh.txt
REMESH ?= 1
QUICK  ?=
WORKERS ?=
SCHEDULER ?=
BENCH_SIZES ?=
BENCH_1E6 ?=

.PHONY: install lock test test-latest test-slow verify bench lint format figures clean

install: $(STAMP)

# Installs come from the lock (exact versions, hashes checked), so a fresh machine gets what the
# suite was last run green with; the project itself is installed on top without resolving again.
$(STAMP): pyproject.toml $(LOCK) $(LOCK_REMESH)
	sh viz/install_system_deps.sh
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --require-hashes --no-deps -r $(LOCK)
	$(if $(filter 1,$(REMESH)),$(PY) -m pip install --require-hashes --no-deps -r $(LOCK_REMESH))
	$(PY) -m pip install --no-deps --no-build-isolation -e .
	$(PY) -m nem.compile_kernels  # compile the numba kernels now, not in the first run
	touch $(STAMP)

# Regenerate the lock from pyproject.toml (newest versions its bounds allow) with pip-tools in a
# throwaway venv; run `make test verify` on the result before committing it.
lock:
	$(PYTHON) -m venv .venv-tools
	.venv-tools/bin/python -m pip install --quiet pip-tools
	.venv-tools/bin/pip-compile --quiet --upgrade --extra dev --generate-hashes --allow-unsafe \
		--strip-extras --no-emit-index-url --no-emit-find-links --output-file $(LOCK) \
		pyproject.toml requirements/build.in

# The fast suite on the newest releases pyproject.toml admits (not the lock): drift shows here
# before it reaches the lock.
test-latest:
	$(PYTHON) -m venv .venv-latest
	.venv-latest/bin/python -m pip install --quiet --upgrade pip
	.venv-latest/bin/python -m pip install --quiet --upgrade -e '.[dev]'
	.venv-latest/bin/python -m pytest

test: $(STAMP)
	$(PY) -m pytest

test-slow: $(STAMP)
	$(PY) -m pytest -m slow

# one BLAS thread: on 2 cores a multithreaded OpenBLAS competes with itself and timings jump
verify: $(STAMP)
	OPENBLAS_NUM_THREADS=1 $(PY) -m verification $(if $(QUICK),--quick,) \
		$(if $(WORKERS),--workers $(WORKERS),) $(if $(SCHEDULER),--scheduler $(SCHEDULER),)
	$(PY) -m pytest -m slow

# not part of `make test` or `make verify` (the 10⁵-node size is long); one BLAS thread as verify
bench: $(STAMP)
	OPENBLAS_NUM_THREADS=1 $(PY) -m verification.bench_scaling out/bench \
		$(if $(BENCH_SIZES),--sizes $(BENCH_SIZES),) $(if $(BENCH_1E6),--with-1e6,)

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: $(STAMP)
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .

clean:
	rm -rf $(VENV) .venv-tools .venv-latest out .pytest_cache .ruff_cache

out/paper_drop-nem/series.pvd: $(STAMP) scenes/paper_drop.toml
	$(VENV)/bin/nem run scenes/paper_drop.toml --out out/paper_drop-nem --no-progress

-include viz/figures.mk
