# hexocp developer entry points. `make demo` and `make test` are the README's Quick start.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test test-slow lint venv clean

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
	$(PY) -m pytest -q

## the slow tests only (CI runs them after `make test`)
test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow

lint: $(STAMP)
	$(PY) -m ruff check hexocp tests

clean:
	rm -rf $(VENV) build *.egg-info
