# The README's two commands. Each creates .venv if missing and installs the project into it.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test install lint clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --upgrade pip

# torch first, pinned: the CPU build that lies on local disk. An unpinned torch pulls CUDA.
# The example plugin (docs/plugins.md) is installed as a user would install theirs, so the
# tests run the tutorial's package through `bench run` and `bench report`.
$(STAMP): $(BIN)/python pyproject.toml examples/ensemble_plugin/pyproject.toml
	$(BIN)/pip install torch==2.13.0
	$(BIN)/pip install -e ".[dev,ray,tensorboard]"
	$(BIN)/pip install -e examples/ensemble_plugin
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/bench run benchsuite/experiments/demo.yaml
	$(BIN)/bench report results/demo

# The suite runs on every core (pytest-xdist, one torch thread per worker: tests/conftest.py),
# worksteal balancing the few long tests; `python -m pytest tests/...` runs serially.
test: $(STAMP)
	$(BIN)/python -m pytest -q -n auto --dist worksteal

lint: $(STAMP)
	$(BIN)/ruff check benchsuite algorithms envs tests benchmarks examples

clean:
	rm -rf $(VENV)
