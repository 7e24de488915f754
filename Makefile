# `make test` and `make demo` work on a fresh machine: they create .venv when it is missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: test demo lint typecheck pytest conformance bench clean system-deps docs-images

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,bench]'
	touch $(STAMP)

test: $(STAMP) system-deps lint typecheck pytest

# chromium + chromedriver for the viewer's browser tests, Graphviz for render (when root).
system-deps:
	bash .ci/install-browser

lint: $(STAMP)
	$(VENV)/bin/ruff check aiobt tests benchmarks examples
	$(VENV)/bin/ruff format --check aiobt tests benchmarks examples

typecheck: $(STAMP)
	$(VENV)/bin/mypy

pytest: $(STAMP)
	$(PY) -m pytest -q

conformance: $(STAMP)
	$(PY) ../shared/conformance/run_aiobt.py

# The pictures of docs/tools.md: the rendered tree, and the viewer as the browser test sees it.
docs-images: $(STAMP) system-deps
	$(PY) -m aiobt render docs/trees/patrol.xml --format svg --engine builtin -o docs/images/patrol.svg
	AIOBT_UPDATE_DOCS=1 $(PY) -m pytest -q tests/web/test_browser.py -k colours

demo: $(STAMP)
	$(PY) examples/demo.py

bench: $(STAMP)
	$(PY) benchmarks/bench_script.py
	$(PY) benchmarks/bench_tick.py

clean:
	rm -rf $(VENV) build *.egg-info
