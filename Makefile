# Two commands do everything on a fresh machine (Python ≥ 3.11, pip, gcc):
#   make verify   — set up, run the verification studies (reports/) and the slow test suites
#                   (QUICK=1: reduced sizes, written to out/reports-quick/, never to reports/)
#   make test     — set up, run the fast test suite
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
QUICK  ?=

.PHONY: install test test-slow verify lint format figures clean

install: $(STAMP)

$(STAMP): pyproject.toml
	sh viz/install_system_deps.sh
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip
	$(PY) -m pip install -e '.[dev]'
	$(PY) -m nem.interp  # compile the numba kernels now, not in the first run
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest

test-slow: $(STAMP)
	$(PY) -m pytest -m slow

# one BLAS thread: on 2 cores a multithreaded OpenBLAS competes with itself and timings jump
verify: $(STAMP)
	OPENBLAS_NUM_THREADS=1 $(PY) -m verification $(if $(QUICK),--quick,)
	$(PY) -m pytest -m slow

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: $(STAMP)
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .

clean:
	rm -rf $(VENV) out .pytest_cache .ruff_cache

out/paper_drop-nem/series.pvd: $(STAMP) scenes/paper_drop.toml
	$(VENV)/bin/nem run scenes/paper_drop.toml --out out/paper_drop-nem --no-progress

-include viz/figures.mk
