# opah — run `make` (or `make help`) to list the targets.
#
# Every target uses the Python of the active environment: $VIRTUAL_ENV (or a conda
# environment) if one is active, else ./.venv if it exists, else python3 on PATH.
# Override with `make PYTHON=/path/to/python ...`.
PYTHON ?= $(or $(if $(VIRTUAL_ENV),$(VIRTUAL_ENV)/bin/python),$(if $(CONDA_PREFIX),$(CONDA_PREFIX)/bin/python),$(if $(wildcard .venv/bin/python),.venv/bin/python),python3)
.DEFAULT_GOAL := help

help: ## List the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-12s %s\n", $$1, $$2}'
	@echo "  (Python: $(PYTHON))"

install: ## Install opah with every extra and the test tools (release build of the Rust core)
	@echo ">> pip builds the Rust extension in release mode (a few minutes on two cores)"
	$(PYTHON) -m pip install '.[test]'

dev: ## Editable install for development (release build, rebuild after Rust changes)
	$(PYTHON) -m pip install maturin
	$(PYTHON) -m maturin develop --release --extras test

test: ## Every test: the Rust core (cargo test), then pytest and the docstring examples
	@echo ">> compiling the Rust tests (the first time takes a few minutes; progress below)"
	cargo test --no-run
	@echo ">> running the Rust tests"
	cargo test --quiet
	@echo ">> running the Python tests and the docstring examples with $(PYTHON)"
	$(PYTHON) -m pytest -q
	$(PYTHON) -m pytest -q --doctest-modules --pyargs opah

lint: ## cargo fmt --check, clippy -D warnings, ruff, mypy, stubtest of the binding's stubs
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets -- -D warnings
	$(PYTHON) -m ruff check python tests benches examples docs/build.py
	$(PYTHON) -m ruff format --check python tests benches examples docs/build.py
	$(PYTHON) -m mypy -p opah
	$(PYTHON) -m mypy.stubtest opah._core

docs: ## API reference (pdoc) and the pages of docs/ into build/docs (offline: open index.html)
	$(PYTHON) docs/build.py build/docs

fmt: ## Format Rust and Python sources
	cargo fmt --all
	$(PYTHON) -m ruff format python tests benches examples docs/build.py
	$(PYTHON) -m ruff check --fix python tests benches examples docs/build.py

bench: ## Criterion benches of the core, then opah against its numpy reference side by side
	cargo bench --bench curve
	$(PYTHON) benches/compare_numpy.py

plan: ## Plan the paper's Example 1 (the built-in example)
	$(PYTHON) -m opah plan

.PHONY: help install dev test lint docs fmt bench plan
