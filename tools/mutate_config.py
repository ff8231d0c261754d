"""Narrow the staged copy's [tool.mutmut] to some source files and their tests.

Used by ``make mutate MUTATE_PATHS=... MUTATE_TESTS=...`` (see docs/mutation.md): rewrites
``source_paths`` (paths under python/opah/, staged as src/opah/) and
``pytest_add_cli_args_test_selection`` (test files and ``--deselect=`` options) of the given
pyproject.toml, keeping the other settings.

    python tools/mutate_config.py build/mutate/pyproject.toml "engine/cells.py" \
        "tests/engine/test_cells.py --deselect=tests/engine/test_cells.py::test_x"
"""

from __future__ import annotations

import sys

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib


def _toml_list(items: list[str]) -> str:
    return "[" + ", ".join(f'"{x}"' for x in items) + "]"


def main(path: str, paths: str, tests: str) -> None:
    text = open(path, encoding="utf-8").read()
    config = tomllib.loads(text)["tool"]["mutmut"]
    start = text.index("[tool.mutmut]")
    end = text.find("\n[", start + 1)
    end = len(text) if end < 0 else end + 1
    sources = [f"src/opah/{p}" for p in paths.split()] if paths.split() else None
    selection = tests.split() if tests.split() else None
    lines = ["[tool.mutmut]"]
    for key, value in config.items():
        if key == "source_paths" and sources:
            value = sources
        elif key == "pytest_add_cli_args_test_selection" and selection:
            value = selection
        lines.append(f"{key} = {_toml_list(value) if isinstance(value, list) else repr(value)}")
    block = "\n".join(lines).replace("'", '"') + "\n"
    new = text[:start] + block + text[end:]
    tomllib.loads(new)  # still valid TOML
    open(path, "w", encoding="utf-8").write(new)


if __name__ == "__main__":
    main(*sys.argv[1:4])
