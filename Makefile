# The whole set-up on a fresh machine is `make run` or `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP_RUN := $(VENV)/.installed-run
STAMP_TEST := $(VENV)/.installed-test

.PHONY: run test lint bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP_RUN): pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e .
	touch $@

$(STAMP_TEST): pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e '.[dev,ros2,mujoco,dask]'
	touch $@ $(STAMP_RUN)

## run: create the venv, install, and run the main job (the closed-loop tube routine on the simulator)
run: $(STAMP_RUN)
	$(BIN)/cavs-tasks run tube-routine-closed --plot --video --out runs/latest

## test: create the venv, install every extra (ROS 2, MuJoCo and Dask included), lint, type-check and run the suite
test: $(STAMP_TEST)
	$(BIN)/ruff check cavs_tasks tests benchmarks
	$(BIN)/mypy
	$(BIN)/python -m pytest -q

## bench: run the side-by-side ratio benchmarks (never fails on time)
bench: $(STAMP_TEST)
	$(BIN)/python -m benchmarks

clean:
	rm -rf $(VENV) runs .pytest_cache .mypy_cache .ruff_cache
