# Two commands set everything up on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip

.PHONY: demo test install install-test install-rl bench clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip

install: $(PY)
	$(PIP) install --quiet -e .

# torch first, pinned: it is the CPU build on local disk; stable-baselines3 would otherwise
# pull a multi-GB CUDA build.
TORCH := torch==2.13.0

install-test: $(PY)
	$(PIP) install --quiet $(TORCH)
	$(PIP) install --quiet -e ".[test]"

install-rl: $(PY)
	$(PIP) install --quiet $(TORCH)
	$(PIP) install --quiet -e ".[rl]"

demo: install
	$(PY) -m mlb_nav_env.cli demo

test: install-test
	$(PY) -m ruff check .
	$(PY) -m mypy
	$(PY) -m pytest -n 2 -q

bench: install
	$(PY) -m benchmarks.planners

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache .mypy_cache
