# Quick start: `make reproduce` (set up, then the main job) and `make test` (all tests).
# Either creates the virtual environment on first use.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp

.PHONY: reproduce test lint lab notebooks benchmark data clean screenshots study book

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test,sweep]"
	touch $(STAMP)

reproduce: $(STAMP)
	$(PY) -m discrete_actions reproduce --data data/experiences.npz --out results

# `make lint` first: a lint or type error fails `make test` (and so CI) before the long tests.
test: lint
	$(PY) -m discrete_actions doctor  # also compiles the DTW engine once, before any kernel needs it
	$(PY) -m pytest tests --nbval notebooks --nbval-sanitize-with notebooks/sanitize.cfg --nbval-cell-timeout=900

# ruff's rules and mypy's settings are in pyproject.toml ([tool.ruff], [tool.mypy]).
lint: $(STAMP)
	$(PY) -m ruff check discrete_actions tests benchmarks tools notebooks
	$(PY) -m ruff format --check discrete_actions tests benchmarks tools notebooks
	$(PY) -m mypy

lab: $(STAMP)
	$(PY) -m discrete_actions doctor --lab-settings
	$(VENV)/bin/jupyter lab notebooks

# Re-execute every notebook in place so the committed outputs are what the library prints now.
notebooks: $(STAMP)
	$(PY) tools/execute_notebooks.py notebooks/*.ipynb

# The course as a static book in build/book/ (open build/book/index.html; no server, no network)
# and build/book/book.pdf, from the notebooks' saved outputs: run `make notebooks` first for
# fresh ones. tests/test_book.py builds it into a temporary folder within `make test`.
BOOK_DIR ?= build/book
book: $(STAMP)
	$(PY) tools/build_book.py --out $(BOOK_DIR)

benchmark: $(STAMP)
	$(PY) benchmarks/bench_simulator.py

# The README's panel screenshots, from the browser tests (needs Debian's chromium).
screenshots: $(STAMP)
	$(PY) -m pytest -q tests/test_browser.py
	cp tests/browser_shots/robot_panel.png tests/browser_shots/dtw_panel.png tests/browser_shots/figure2_panel.png docs/img/

# Regenerate the shipped experience set (tests/test_data.py checks it matches).
data: $(STAMP)
	$(PY) -m discrete_actions simulate --seed 0 --force --out data/experiences.npz

# The study of issue 15 (discrete_actions/study.py): its sweeps into $(STUDY_DIR) (resumable),
# then docs/study.md and docs/img/study_*.png from the results committed beside the page.
STUDY_DIR ?= study-out
STUDY_SEEDS ?= 0-19
STUDY_CONTROL_SEEDS ?= 0-5
STUDY_STABILITY_SEEDS ?= 0-7
STUDY_WORKERS ?= 2
study: $(STAMP)
	$(PY) -m discrete_actions.study run --seeds $(STUDY_SEEDS) --control-seeds $(STUDY_CONTROL_SEEDS) --stability-seeds $(STUDY_STABILITY_SEEDS) --workers $(STUDY_WORKERS) --out $(STUDY_DIR)
	mkdir -p docs/study
	cp $(STUDY_DIR)/results.csv $(STUDY_DIR)/study.json docs/study/
	$(PY) benchmarks/study_warping.py --data $(STUDY_DIR)/default/data --seeds 0-5 --strong-seeds $(STUDY_SEEDS) --out docs/study/warping.json
	$(PY) -m discrete_actions.study report --results docs/study/results.csv --out docs/study.md --img docs/img

clean:
	rm -rf $(VENV) results .pytest_cache
