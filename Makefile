# Two commands set everything up on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip

.PHONY: demo test install install-test install-rl install-rllib test-rllib bench clean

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
	$(MAKE) test-rllib

# RLlib pins its own gymnasium (1.2.2 for Ray 2.60), so its tests run in a venv of their
# own: the RLlib example (single robot and the multi-agent fleet), the env's checker,
# space and registration tests and the fleet's PettingZoo API tests on that gymnasium.
# The main suite above (newest gymnasium, Ray core) skips tests/rllib.
RLLIB_VENV := .venv-rllib
RLLIB_PY   := $(RLLIB_VENV)/bin/python
RLLIB_TESTS := tests/rllib tests/mlb_nav_env/test_env_checkers.py \
	tests/mlb_nav_env/test_env_spaces.py tests/mlb_nav_env/test_env_registration.py \
	tests/mlb_nav_env/fleet/test_env_api.py

$(RLLIB_PY):
	$(PYTHON) -m venv $(RLLIB_VENV)
	$(RLLIB_PY) -m pip install --quiet --upgrade pip

install-rllib: $(RLLIB_PY)
	$(RLLIB_PY) -m pip install --quiet $(TORCH)
	$(RLLIB_PY) -m pip install --quiet -e ".[rllib]" "pytest>=8" "hypothesis>=6.100" \
		"stable-baselines3>=2.3"

test-rllib: install-rllib
	RAY_AUTH_MODE=disabled $(RLLIB_PY) -m pytest -q -p no:cacheprovider $(RLLIB_TESTS)

bench: install
	$(PY) -m benchmarks.planners

clean:
	rm -rf $(VENV) $(RLLIB_VENV) build *.egg-info .pytest_cache .ruff_cache .mypy_cache
