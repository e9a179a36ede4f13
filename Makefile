# dak: two commands for a newcomer: `make report` and `make test`.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: report record test test-slow lint bench held-out app docs venv clean

venv: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade "pip==26.3"
	$(PY) -m pip install --quiet -r environment.txt
	$(PY) -c "import matplotlib.pyplot"  # build the font cache now, not inside the first report
	touch $(STAMP)

## execute every notebook in a fresh kernel and write reports/ (tables, figures, html)
report: $(STAMP)
	$(PY) -m dak report --jobs 2

## after a deliberate change of results: the build recorded in reports/record/ (commit it, naming the change)
record: report
	$(PY) -m dak.report.record write reports

## the web app (Voila): page 1 the paper's finger, page 2 your own; http://127.0.0.1:8866, Ctrl-C stops it
APP_PORT ?= 8866
app: $(STAMP)
	$(PY) -m dak.app --port $(APP_PORT)

## one style (ruff), then the fast tests on two workers: all but the ones marked slow (about 100 s warm on 2 cores, 2026-12-20)
test: lint
	$(PY) -m pytest -n 2 --dist loadgroup -m "not slow" --durations=10

## the slow tests: every notebook executed, the report builds, the browsers, the example photographs (CI runs both)
test-slow: $(STAMP)
	$(PY) -m pytest -n 2 --dist loadgroup -m slow --durations=10

## the documentation (Sphinx, PyData theme) into docs/_build/html, offline; the notebooks as the last `make report` ran them
docs: $(STAMP)
	test -f reports/notebooks/00-index.ipynb || $(MAKE) report
	rm -rf docs/api/generated
	$(VENV)/bin/sphinx-build -E -W --keep-going -q -b html docs docs/_build/html
	@echo "make docs: docs/_build/html/index.html"

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

## speed of the control-loop paths (pytest-benchmark, and the exported C header); writes reports/benchmarks*.json
bench: $(STAMP)
	mkdir -p reports
	$(PY) -m pytest benchmarks -q --benchmark-json=reports/benchmarks.json --benchmark-columns=median,iqr,rounds
	$(PY) benchmarks/c_speed.py reports/benchmarks_c.json
	$(PY) benchmarks/summary.py reports/benchmarks.json
	$(PY) benchmarks/app_class.py --sessions 8

## the detector and dak outline on scenes drawn at random (benchmarks/held_out*.py): run it before and after a change
held-out: $(STAMP)
	$(PY) benchmarks/held_out.py 30
	$(PY) benchmarks/held_out_outline.py 30

clean:
	rm -rf reports/tables reports/html reports/notebooks reports/index.html docs/_build docs/api/generated
