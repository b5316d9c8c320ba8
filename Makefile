# Two commands: `make run` and `make test` (see README.md).
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
# torch 2.13.0 first: on these machines its CPU wheel is on disk; an unpinned torch pulls a CUDA build.
TORCH_PIN ?= torch==2.13.0

.PHONY: run test test-slow lint bench bench-scale check-library clean-outputs

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)

# -qq: only errors (this machine's pip configuration warns about absent local indexes).
PIP_INSTALL := $(PIP) install -qq --disable-pip-version-check

$(VENV)/.installed-run: pyproject.toml | $(VENV)/bin/python
	@echo "installing into $(VENV) (torch 2.13.0 CPU first, then the project)"
	$(PIP_INSTALL) $(TORCH_PIN)
	$(PIP_INSTALL) -e .
	touch $@

$(VENV)/.installed-dev: pyproject.toml | $(VENV)/bin/python
	@echo "installing into $(VENV) (torch 2.13.0 CPU first, then the project with the dev extra)"
	$(PIP_INSTALL) $(TORCH_PIN)
	$(PIP_INSTALL) -e '.[dev,dask]'
	touch $@ $(VENV)/.installed-run

run: $(VENV)/.installed-run
	$(VENV)/bin/kinect-nao run $(ARGS)

test: $(VENV)/.installed-dev
	$(PY) -m pytest -q $(PYTEST_ARGS)

test-slow: $(VENV)/.installed-dev
	$(PY) -m pytest -q -m slow $(PYTEST_ARGS)

lint: $(VENV)/.installed-dev
	$(VENV)/bin/ruff check pipeline flows tests benchmarks scripts

# every figure beside its anchor, same run (<= 10 min): benchmarks/results.json + results.md
bench: $(VENV)/.installed-dev
	$(PY) -m benchmarks.run_all

# adds 10,000 recordings end to end and the Dask comparison (opt-in: ~10 more minutes)
bench-scale: $(VENV)/.installed-dev
	$(PY) -m benchmarks.run_all --scale

# every exported exemplar of a library against the playability rules, then replayed on the
# URDF-built NAO (scripts/; DATASET=kg10 after the README's Kinder-Gator run)
DATASET ?= synthetic
check-library: $(VENV)/.installed-run
	$(PY) scripts/check_library.py models/motion_library/$(DATASET)
	$(PY) scripts/independent_replay.py models/motion_library/$(DATASET) --kp 40 80 150

clean-outputs:
	rm -rf data/processed/* models/* reports/* data/raw/synthetic
	git checkout -- data/processed/README.md models/README.md reports/README.md 2>/dev/null || true
