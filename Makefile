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

test: ## The Python tests and the docstring examples, against the installed build (no compile)
	@echo ">> running the Python tests and the docstring examples with $(PYTHON) (the installed opah)"
	$(PYTHON) -m pytest -q
	$(PYTHON) -m pytest -q --doctest-modules --pyargs opah

# The core's own Rust tests are a second build (the dev profile with the tests' dependencies):
# kept out of `make test`, which only runs against the build pip installed, so that installing
# and testing compile the core once. CI runs both.
test-rust: ## The Rust core's tests (cargo test; compiles a dev build of its own, minutes)
	@echo ">> compiling the Rust tests (the first time takes a few minutes; progress below)"
	cargo test --no-run
	@echo ">> running the Rust tests"
	cargo test --quiet

test-all: test-rust test ## Both: the Rust core's tests, then the Python tests and examples

# The release wheel: the stable ABI of CPython >= 3.10 (one wheel for every version), linked by
# zig (ziglang from PyPI) against glibc 2.28, so that it installs on any manylinux_2_28 system;
# auditwheel checks the tag. The sdist beside it. CARGO_TARGET_DIR is honoured.
wheel: ## Release wheel (abi3, manylinux_2_28) and sdist into dist/
	$(PYTHON) -m pip install --quiet 'maturin>=1.9.4,<2' ziglang auditwheel
	rm -f dist/opah-*.whl dist/opah-*.tar.gz
	@# maturin runs zig as `python3 -m ziglang`: the python3 of this environment, first on PATH.
	bin=$$($(PYTHON) -c 'import os, sys; print(os.path.dirname(sys.executable))'); \
	  PATH="$$bin:$$PATH" $(PYTHON) -m maturin build --release --zig --compatibility manylinux_2_28 --out dist
	$(PYTHON) -m maturin sdist --out dist
	$(PYTHON) -m auditwheel show dist/opah-*.whl

test-wheel: wheel ## Install the wheel where no Rust is on PATH (two CPythons), then the sdist
	PYTHON=$(PYTHON) .ci/test-wheel dist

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

MUTATE_DIR ?= build/mutate
# One file or package at a time, with its own tests (docs/mutation.md has the commands):
#   make mutate MUTATE_DIR=build/mutate-cells MUTATE_PATHS="engine/cells.py" \
#     MUTATE_TESTS="tests/engine/test_cells.py tests/engine/test_cells_pinned.py" JOBS=1
# MUTANTS="name ..." reruns only those mutants.
mutate: ## Mutation testing (mutmut) of planning/, scene/, the engine's cells, bound and reducers, and input checks; lists the survivors
	@# mutmut imports the mutants only from a ./, src/ or source/ layout, and the package lives
	@# in python/, so the run happens in a staged copy: $(MUTATE_DIR)/src/opah (with the built
	@# core), tests/ and pyproject.toml ([tool.mutmut] there names src/ paths). The staged
	@# mutants/ folder is kept between runs, so a second run only redoes what changed.
	@set -e; py=$$($(PYTHON) -c 'import sys; print(sys.executable)'); \
	core=$$(ls python/opah/_core.* 2>/dev/null | head -n 1); \
	if [ -z "$$core" ]; then \
	  core=$$(cd / && env -u PYTHONPATH $$py -c 'import opah._core as c; print(c.__file__)') || \
	    { echo "make mutate: no built core; run make dev first"; exit 1; }; \
	fi; \
	rm -rf $(MUTATE_DIR)/src $(MUTATE_DIR)/tests; mkdir -p $(MUTATE_DIR)/src; \
	cp -Rp python/opah $(MUTATE_DIR)/src/opah; cp -Rp tests pyproject.toml $(MUTATE_DIR)/; \
	find $(MUTATE_DIR)/src $(MUTATE_DIR)/tests -name __pycache__ -prune -exec rm -rf {} +; \
	ls $(MUTATE_DIR)/src/opah/_core.* >/dev/null 2>&1 || cp -p "$$core" $(MUTATE_DIR)/src/opah/; \
	if [ -n "$(MUTATE_PATHS)$(MUTATE_TESTS)" ]; then \
	  $$py tools/mutate_config.py $(MUTATE_DIR)/pyproject.toml "$(MUTATE_PATHS)" "$(MUTATE_TESTS)"; \
	fi; \
	cd $(MUTATE_DIR); \
	env -u PYTHONPATH nice -n 19 $$py -m mutmut run --max-children $(or $(JOBS),2) $(MUTANTS) || true; \
	env -u PYTHONPATH $$py -m mutmut results

.PHONY: help install dev test test-rust test-all wheel test-wheel lint docs fmt bench plan mutate
