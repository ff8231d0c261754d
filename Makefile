# opah — run `make` (or `make help`) to list the targets.
PYTHON ?= python3
.DEFAULT_GOAL := help

help: ## List the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-12s %s\n", $$1, $$2}'

install: ## Install opah with every extra and the test tools (release build of the Rust core)
	$(PYTHON) -m pip install '.[test]'

dev: ## Editable install for development (release build, rebuild after Rust changes)
	$(PYTHON) -m pip install maturin
	maturin develop --release --extras test

test: ## Run every test: the Rust core (cargo test) and the Python suite (pytest)
	cargo test --quiet
	$(PYTHON) -m pytest -q

lint: ## cargo fmt --check, cargo clippy -D warnings, ruff check and ruff format --check
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets -- -D warnings
	ruff check python tests benches
	ruff format --check python tests benches

fmt: ## Format Rust and Python sources
	cargo fmt --all
	ruff format python tests benches
	ruff check --fix python tests benches

bench: ## Criterion benches of the core, then opah against its numpy reference side by side
	cargo bench --bench curve
	$(PYTHON) benches/compare_numpy.py

plan: ## Plan the paper's Example 1 (the built-in example)
	opah plan

.PHONY: help install dev test lint fmt bench plan
