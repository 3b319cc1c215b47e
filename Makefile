# SpinPhase: `make run` serves the demo, `make test` checks everything. Both set up first.
SHELL := /bin/bash
PYTHON ?= python3
UV_VERSION := 0.13.8
TOOLS := .tools
UV := $(TOOLS)/bin/uv
VENV := .venv
BIN := $(VENV)/bin
DATA ?= data
export UV_PYTHON_DOWNLOADS := never
export UV_PROJECT_ENVIRONMENT := $(VENV)

.PHONY: setup run demo test lint typecheck pytest fast bench clean

setup: $(VENV)/.synced

$(UV):
	$(PYTHON) -m venv $(TOOLS)
	$(TOOLS)/bin/pip install --quiet "uv==$(UV_VERSION)"

# Re-sync whenever the lock or the project definition changes.
$(VENV)/.synced: $(UV) uv.lock pyproject.toml
	$(UV) sync --locked --python $(PYTHON)
	@touch $@

HOST ?= 127.0.0.1
PORT ?= 8000

# Demo data, then the server on it (API docs at http://$(HOST):$(PORT)/api/docs).
run: setup demo
	$(BIN)/spinphase import $(DATA)/demo --data $(DATA) --tag demo
	$(BIN)/spinphase serve --host $(HOST) --port $(PORT) --data $(DATA)

# Render three demo spins with their expert .eaf (once), analyse them, print the Jaccard table.
demo: setup
	@if [ ! -f $(DATA)/demo/manifest.json ]; then \
		$(BIN)/spinphase synth $(DATA)/demo --count 3 --seed 1; fi
	@for v in $(DATA)/demo/*.mp4; do $(BIN)/spinphase analyze "$$v" --json "$${v%.mp4}.spinphase.json"; done
	$(BIN)/spinphase evaluate $(DATA)/demo $(DATA)/demo

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: setup
	$(BIN)/mypy

pytest: setup
	$(BIN)/pytest -n 2

test: lint typecheck pytest

# The fast loop: everything but the end-to-end browser tests.
fast: setup
	$(BIN)/pytest -n 2 -m "not e2e"

bench: setup
	$(BIN)/spinphase bench

clean:
	rm -rf $(VENV) $(TOOLS) .mypy_cache .ruff_cache .pytest_cache
