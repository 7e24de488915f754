# `make test` and `make demo` work on a fresh machine: they create .venv when it is missing.
# `make pytest VENV=.venv-3.12 PYTHON=python3.12 EXTRAS=test` runs the suite on another Python
# (what CI does for every Python the package claims: .ci/run).
PYTHON ?= python3
VENV ?= .venv
EXTRAS ?= test,bench,groot
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
LINTED := aiobt tests benchmarks examples conftest.py

.PHONY: test demo lint typecheck pytest conformance bench ci clean system-deps docs-images

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[$(EXTRAS)]'
	touch $(STAMP)

test: $(STAMP) system-deps lint typecheck pytest

# chromium + chromedriver for the viewer's browser tests, Graphviz for render (when root).
system-deps:
	bash .ci/install-browser

lint: $(STAMP)
	$(VENV)/bin/ruff check $(LINTED)
	$(VENV)/bin/ruff format --check $(LINTED)

# The root conftest.py is checked on its own: with examples/testing/conftest.py in the same
# run, mypy would see two modules named "conftest".
typecheck: $(STAMP)
	$(VENV)/bin/mypy
	$(VENV)/bin/mypy conftest.py

pytest: $(STAMP)
	$(PY) -m pytest -q

conformance: $(STAMP)
	$(PY) tests/conformance/run_aiobt.py --backend asyncio
	$(PY) tests/conformance/run_aiobt.py --backend trio

# The pictures of docs/tools.md: the rendered tree, and the viewer as the browser test sees it.
docs-images: $(STAMP) system-deps
	$(PY) -m aiobt render docs/trees/patrol.xml --format svg --engine builtin -o docs/images/patrol.svg
	AIOBT_UPDATE_DOCS=1 $(PY) -m pytest -q tests/web/test_browser.py -k colours

demo: $(STAMP)
	$(PY) examples/demo.py

bench: $(STAMP)
	$(PY) benchmarks/bench_script.py
	$(PY) benchmarks/bench_tick.py
	$(PY) benchmarks/bench_create.py
	$(PY) benchmarks/bench_scale.py

# The whole CI: `make test`, then the suite on every other Python the package claims.
ci:
	.ci/run

clean:
	rm -rf .venv .venv-3.* build *.egg-info
