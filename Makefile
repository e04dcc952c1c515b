# mbs-jitter: set-up, demo, tests, benchmarks.
# Every target installs what it needs into .venv first.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
DEMO_OUT ?= demo-output

.PHONY: demo test test-all bench install clean clean-kernels system-deps docs docs-quick

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): $(PY) pyproject.toml
	$(PY) -m pip install --quiet -e ".[mu,test,docs]"
	touch $(STAMP)

install: $(STAMP)

# Debian packages for the browser tests (headless chromium and its driver).
system-deps:
	@if ! command -v chromium >/dev/null 2>&1 || ! command -v chromedriver >/dev/null 2>&1; then \
		if [ "$$(id -u)" = "0" ]; then \
			apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null; \
		else \
			echo "chromium/chromium-driver missing: browser tests will be skipped (run 'make system-deps' as root)"; \
		fi; \
	fi

demo: $(STAMP)
	$(VENV)/bin/mbs-jitter demo --out $(DEMO_OUT)

test: $(STAMP) system-deps
	$(VENV)/bin/lint-imports
	$(VENV)/bin/mypy --no-error-summary
	$(MAKE) docs-quick
	$(PY) -m pytest -m "not slow" -q --durations=25

test-all: $(STAMP) system-deps
	$(VENV)/bin/lint-imports
	$(VENV)/bin/mypy --no-error-summary
	$(PY) -m pytest -q

# The documentation site, built offline and strictly (a broken link, a missing page, a page left out
# of the navigation or a docstring warning fails it) into site/; the tutorials run in full.
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --quiet

# The same build with the tutorials in their short form (run by `make test`).
docs-quick: $(STAMP)
	MBS_JITTER_DOCS_QUICK=1 NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --quiet

bench: $(STAMP)
	$(PY) benchmarks/run.py --out benchmarks/results.json

clean: clean-kernels
	rm -rf $(VENV) $(DEMO_OUT) .pytest_cache build site *.egg-info

# numba's cache keys a compiled kernel on its own source file only: a kernel that calls or inlines one
# of another file (the budget's loop and the SADM step) keeps its cached code when only that file changes
clean-kernels:
	find mbs_jitter structures nastran_io mbs_io \( -name '*.nbi' -o -name '*.nbc' \) -delete
