# qplan: `make install` once, then `make test`, `make demo`, `make bench`, `make lint`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install test demo bench lint clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	CMAKE_ARGS="-DGGML_NATIVE=OFF" $(BIN)/python -m pip install --quiet -e '.[test,dev,local]'
	touch $(STAMP)

test: install
	$(BIN)/python -m pytest -q

# Solve shipped problems with the default planner and a second configuration; a run
# that is not a success exits 1 (reported), anything else stops the demo.
DEMO_PROBLEMS := domains/blocksworld/problems/p001.pddl domains/blocksworld/problems/p002.pddl \
	domains/grippers/problems/p001.pddl domains/logistics/problems/p001.pddl
demo: install
	$(BIN)/qplan planners
	@for planner in classical classical:astar-lmcut; do \
	  for problem in $(DEMO_PROBLEMS); do \
	    echo "== $$planner on $$problem"; \
	    $(BIN)/qplan solve $$problem --planner $$planner --budget 20; rc=$$?; \
	    if [ $$rc -gt 1 ]; then exit $$rc; fi; \
	  done; \
	done

bench: install
	cd benchmarks && ../$(BIN)/python help_time.py
	cd benchmarks && ../$(BIN)/python oracle_overhead.py
	cd benchmarks && ../$(BIN)/python llm_client.py
	cd benchmarks && ../$(BIN)/python classical_planbench.py

lint: install
	$(BIN)/python -m ruff check qplan tests benchmarks

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
