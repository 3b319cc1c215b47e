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

NPM ?= npm
FRONTEND := frontend
FRONTEND_SRC := $(shell find $(FRONTEND)/src $(FRONTEND)/public -type f 2>/dev/null) \
	$(FRONTEND)/index.html $(FRONTEND)/openapi.json $(FRONTEND)/vite.config.ts \
	$(FRONTEND)/tsconfig.json $(FRONTEND)/package-lock.json
CHROMIUM ?= /usr/bin/chromium
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: setup run demo test lint typecheck pytest fast bench clean frontend frontend-deps \
	frontend-test api-types chromium browser-bench view3d-bench

setup: $(VENV)/.synced

$(UV):
	$(PYTHON) -m venv $(TOOLS)
	$(TOOLS)/bin/pip install --quiet "uv==$(UV_VERSION)"

# Re-sync whenever the lock, the project definition or this file changes. The packages are
# compiled to bytecode once here: where PYTHONDONTWRITEBYTECODE is set, every process (a CLI
# run, a server, each spawned task) would otherwise compile them again, 3-4 s apiece.
$(VENV)/.synced: $(UV) uv.lock pyproject.toml Makefile
	$(UV) sync --locked --compile-bytecode --python $(PYTHON)
	@touch $@

HOST ?= 127.0.0.1
PORT ?= 8000

# The browser app: npm packages from the lock, then a build whenever a source changed.
frontend-deps: $(FRONTEND)/node_modules/.installed

$(FRONTEND)/node_modules/.installed: $(FRONTEND)/package-lock.json
	cd $(FRONTEND) && $(NPM) ci --no-audit --no-fund
	@touch $@

frontend: $(FRONTEND)/dist/index.html

$(FRONTEND)/dist/index.html: $(FRONTEND)/node_modules/.installed $(FRONTEND_SRC)
	cd $(FRONTEND) && $(NPM) run build

# The API schema the app's types are generated from; a test fails when it is stale.
api-types: setup
	$(BIN)/spinphase openapi $(FRONTEND)/openapi.json
	cd $(FRONTEND) && $(NPM) run api-types

frontend-test: frontend-deps
	cd $(FRONTEND) && $(NPM) run api-types && $(NPM) run typecheck && $(NPM) run lint && $(NPM) test

# Debian's Chromium for the browser tests (never a browser download).
chromium:
	@if [ ! -x $(CHROMIUM) ]; then \
		$(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq --no-install-recommends chromium; fi
	@$(CHROMIUM) --version

# Demo data (analysed by the server when it starts), then the server with the app at
# http://$(HOST):$(PORT)/ (API docs at /api/docs).
run: setup demo frontend
	$(BIN)/spinphase import $(DATA)/demo --data $(DATA) --tag demo --analyse default
	$(BIN)/spinphase serve --host $(HOST) --port $(PORT) --data $(DATA)

# Render three demo spins and a short sortie with two spins, each with its expert .eaf
# (once), analyse the spins, print the Jaccard table.
demo: setup
	@if [ ! -f $(DATA)/demo/manifest.json ]; then \
		$(BIN)/spinphase synth $(DATA)/demo --count 3 --seed 1; fi
	@if [ ! -f $(DATA)/demo/flight/manifest.json ]; then \
		$(BIN)/spinphase synth $(DATA)/demo/flight --flight --seed 37 --spins 2 --width 428 --height 240 --fps 25; fi
	@for v in $(DATA)/demo/*.mp4; do $(BIN)/spinphase analyze "$$v" --json "$${v%.mp4}.spinphase.json"; done
	$(BIN)/spinphase evaluate $(DATA)/demo $(DATA)/demo

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: setup
	$(BIN)/mypy

pytest: setup
	$(BIN)/pytest -n 2 --durations=25

test: lint typecheck frontend-test frontend chromium pytest

# Frame stepping, curve and timeline draw times and script size in a real browser.
browser-bench: setup frontend chromium
	$(BIN)/python scripts/browser_bench.py

# What a playhead step costs the 3D view on the server, with a live viser client.
view3d-bench: setup frontend chromium
	$(BIN)/python scripts/view3d_bench.py

# The fast loop: everything but the end-to-end browser tests.
fast: setup
	$(BIN)/pytest -n 2 -m "not e2e"

bench: setup
	$(BIN)/spinphase bench

clean:
	rm -rf $(VENV) $(TOOLS) .mypy_cache .ruff_cache .pytest_cache $(FRONTEND)/node_modules $(FRONTEND)/dist
