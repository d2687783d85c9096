# qplan: `make install` once, then `make test` (`make test-fast` while editing), `make demo`,
# `make bench`, `make lint`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install test test-fast demo bench bench-smoke bench-all lint clean

install: $(STAMP)

$(STAMP): pyproject.toml
	@# Graphviz lays out the explored-graph pictures; Chromium renders the HTML report in its test.
	@# Both come from Debian's packages (root installs them; others are told what is missing).
	command -v dot >/dev/null || (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq graphviz) \
	  || echo "make install: could not install graphviz (dot); graphs are written as .dot files only" >&2
	command -v chromium >/dev/null || (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) \
	  || echo "make install: could not install chromium; the HTML-in-a-browser tests will skip" >&2
	@# bubblewrap jails the code AutoToS's models write (qplan/sandbox; docs/autotos.md).
	command -v bwrap >/dev/null || (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq bubblewrap) \
	  || echo "make install: could not install bubblewrap (bwrap); the autotos and tos planners will refuse to run" >&2
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	CMAKE_ARGS="-DGGML_NATIVE=OFF" $(BIN)/python -m pip install --quiet -e '.[test,dev,local,graphs,ray,serve,bench]'
	touch $(STAMP)

# The suite spreads over every core (pytest-xdist); a test file's tests stay in one worker, so a
# module's Ray head or fault server is started once. Files are handed out in collection order,
# longest first (tests/conftest.py), not xdist's default of most tests first. test-fast leaves
# out the tests marked slow.
PYTEST := $(BIN)/python -m pytest -q -n auto --dist loadfile --no-loadscope-reorder --durations=15
test: install
	$(PYTEST)

test-fast: install
	$(PYTEST) -m "not slow"

# The main job, offline, about 2-3 minutes on an idle 2-core machine (docs/benchmarks.md):
# 1. the bundled local model with Boomerang and ToI-DFS on two shipped problems (a few
#    decisions each: the 270M model plans poorly; the point is the pipeline, counts, traces);
# 2. the classical default on the first 29 shipped problems of the paper's three PDDL domains,
#    whose success within 20 WMQ the report sets beside the paper's figures.
# Rerunning resumes (nothing left to run) and answers from the demo's own LLM cache.
DEMO_LOCAL := domains/blocksworld/problems/p001.pddl domains/grippers/problems/p001.pddl
DEMO_CLASSICAL := $(foreach d,blocksworld grippers logistics,$(wildcard domains/$(d)/problems/p00[1-9].pddl \
	domains/$(d)/problems/p01?.pddl domains/$(d)/problems/p02?.pddl))
DEMO_OUT := demo-out
PAPER_RUNS := $(wildcard ../shared/paper_runs)
demo: export QPLAN_HOME = $(CURDIR)/$(DEMO_OUT)/home
demo: install
	$(BIN)/qplan bench $(DEMO_LOCAL) --planner boomerang,toi-dfs --model local/gemma3-270m \
	  --budget 20 --max-steps 2 -o format_retries=0 --out $(DEMO_OUT)/local
	$(BIN)/qplan bench $(DEMO_CLASSICAL) --planner classical --budget 20 --jobs 2 --out $(DEMO_OUT)/classical
	$(BIN)/qplan report $(DEMO_OUT)/local $(DEMO_OUT)/classical --reference paper \
	  $(if $(PAPER_RUNS),--paper-runs $(PAPER_RUNS)) --plots $(DEMO_OUT)/plots --html $(DEMO_OUT)/report.html \
	  --graphs $(DEMO_OUT)/graphs
	$(BIN)/qplan llm stats
	@echo "results, traces, figures, explored graphs and report.html in $(DEMO_OUT)/; replay a run with"
	@echo "  $(BIN)/qplan replay $(DEMO_OUT)/local/traces/<file>.json --rerun"

# Every benchmark in one table: bench-out/benchmarks.json and benchmarks.md (docs/benchmarks.md).
# SMOKE=1 (or bench-smoke): every script at its smoke size, a few minutes; bench-all: the long ones
# (600-problem Ray and Fast Downward comparisons, the IPC collection, Ray faults, make demo) at
# full size too. The peers compared against (pyperplan, pymimir) are the bench extra, which
# make install installs so that the smoke test in make test covers them.
bench: install
	$(BIN)/python benchmarks/run_all.py $(if $(SMOKE),--smoke) --out bench-out

bench-smoke: install
	$(BIN)/python benchmarks/run_all.py --smoke --out bench-out

bench-all: install
	$(BIN)/python benchmarks/run_all.py --all --out bench-out

lint: install
	$(BIN)/python -m ruff check qplan tests benchmarks

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
