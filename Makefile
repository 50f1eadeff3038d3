# hexocp developer entry points. `make demo` and `make test` are the README's Quick start.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test test-slow test-heavy lint format check bench venv clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[all]"
	touch $(STAMP)

venv: $(STAMP)

## the main job: set everything up, then run it
demo: $(STAMP)
	$(PY) -m hexocp demo

## the default test suite (slow simulation tests excluded)
test: $(STAMP)
	$(PY) -m pytest -q --durations=10

## the slow tests only (CI runs them after `make test`)
test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow --durations=10

## the heavy tests (the production attitude-OCP C, about 6 minutes of compilation; the worst tick
## of every scheme under callgrind, 5-10 minutes)
test-heavy: $(STAMP)
	$(PY) -m pytest -q -m heavy

## the committed solvers/ is what `hexocp codegen` generates
check: $(STAMP)
	$(VENV)/bin/hexocp codegen --check

## speed: generated C vs CasADi vs Python, side by side
bench: $(STAMP)
	$(VENV)/bin/hexocp bench

## ruff: lint and formatting (CI and the pre-commit hook run the same two checks)
lint: $(STAMP)
	$(PY) -m ruff check hexocp tests benchmarks scripts
	$(PY) -m ruff format --check hexocp tests benchmarks scripts

format: $(STAMP)
	$(PY) -m ruff check --fix hexocp tests benchmarks scripts
	$(PY) -m ruff format hexocp tests benchmarks scripts

clean:
	rm -rf $(VENV) build *.egg-info
