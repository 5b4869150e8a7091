# Quick start: `make demo` and `make test` (each creates .venv on first use).
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
PYTEST_ARGS ?=
# pytest-xdist workers for `make test` (the suite is CPU-bound; CI machines have 2 cores); 0 = serial
PYTEST_JOBS ?= 2
EXTRAS ?= test
DEMO_SCENARIO ?= abdallah_position_only

.PHONY: demo test lint docs venv bench clean

# Installs go through uv (PyPI's pip-compatible installer, into the venv): on this 2-core VM a
# fresh clone's `pip install -e .` took 44 s, `uv pip install -e .` 4 s with an empty uv cache.
# uv reads UV_INDEX_URL, not pip.conf: behind a private index, `make PIP="$(VENV)/bin/python -m
# pip install --quiet" demo` installs with pip instead.
PIP ?= $(BIN)/uv pip install --quiet --python $(BIN)/python

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(BIN)/uv: | $(BIN)/python
	$(BIN)/python -m pip install --quiet uv

$(VENV)/.installed: pyproject.toml | $(BIN)/uv
	$(PIP) -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/uv
	$(PIP) -e '.[$(EXTRAS)]'
	touch $@ $(VENV)/.installed

$(VENV)/.installed-docs: pyproject.toml | $(BIN)/uv
	$(PIP) -e '.[docs]'
	touch $@ $(VENV)/.installed

$(VENV)/.installed-lint: pyproject.toml | $(BIN)/uv
	$(PIP) -e '.[lint]'
	touch $@ $(VENV)/.installed

venv: $(VENV)/.installed

demo: $(VENV)/.installed
	$(BIN)/drake-coop run $(DEMO_SCENARIO) --out out/demo

test: $(VENV)/.installed-test
	$(BIN)/python -m pytest -n $(PYTEST_JOBS) $(PYTEST_ARGS)

# The documentation site (Sphinx + autodoc) into out/docs; any warning is an error.
docs: $(VENV)/.installed-docs
	@command -v dot >/dev/null || { echo "make docs: the controllers' diagrams need Graphviz's dot (Debian: apt install graphviz)" >&2; exit 2; }
	rm -rf docs/api docs/reference
	$(BIN)/python -m sphinx -W --keep-going -q -b html docs out/docs
	@echo "documentation: out/docs/index.html"

# ruff (lint + format check) and mypy, configured in pyproject.toml.
lint: $(VENV)/.installed-lint
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

bench: $(VENV)/.installed
	for b in benchmarks/bench_*.py; do $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) out build dist .pytest_cache .hypothesis
