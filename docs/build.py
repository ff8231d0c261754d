"""Builds the offline HTML documentation: the API reference from the docstrings (pdoc) with the
pages of docs/ beside it.

    python docs/build.py [OUT_DIR]          # default build/docs; then open OUT_DIR/index.html

The pages are Markdown files in this directory; each becomes the docstring of a module of a
generated package ``docs`` that pdoc renders next to ``opah``, so they share one navigation and
one search index. The result needs no network (no math or diagram scripts are loaded). Any
warning pdoc gives (a module that fails to import, a broken cross-reference) fails the build,
so the reference cannot rot silently.
"""

from __future__ import annotations

import pkgutil
import re
import sys
import tempfile
import warnings
from pathlib import Path

import pdoc
import pdoc.render

HERE = Path(__file__).resolve().parent
# index.md is the package page; every other page of this directory follows it, so a new page
# cannot be left out of the site.
PAGES = ("index", *sorted(p.stem for p in HERE.glob("*.md") if p.stem != "index"))


def _check_links(name: str, text: str) -> None:
    # A link to a page the site does not build would be a dead link in it.
    for target in re.findall(r"\]\((\w+)\.md\)", text):
        if target not in PAGES:
            raise SystemExit(f"docs/{name}.md links to {target}.md, which docs/ does not hold")


def _page_module(text: str, prefix: str) -> str:
    # Links between the pages point at .md files (readable on a forge); in the site the page
    # "design" is the module docs.design, rendered as docs/design.html (and the package page
    # index.md as docs.html, one directory up).
    text = re.sub(r"\]\((\w+)\.md\)", lambda m: f"]({prefix}{m.group(1)}.html)", text)
    return repr(text) + "\n"


def modules(package: str = "opah") -> list[str]:
    """Every public module of the package (pdoc alone would follow ``__all__`` only)."""
    pkg = __import__(package)
    names = [package]
    for info in pkgutil.walk_packages(pkg.__path__, package + "."):
        parts = info.name.split(".")
        if any(p.startswith("_") for p in parts[1:]):  # _core, _validate, plot._base, __main__
            continue
        names.append(info.name)
    return names


def build(out: Path) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        pkg = Path(tmp) / "docs"
        pkg.mkdir()
        for name in PAGES:
            text = (HERE / f"{name}.md").read_text(encoding="utf-8")
            _check_links(name, text)
            target = pkg / ("__init__.py" if name == "index" else f"{name}.py")
            prefix = "docs/" if name == "index" else ""
            target.write_text(_page_module(text, prefix), encoding="utf-8")
        sys.path.insert(0, tmp)
        pdoc.render.configure(
            docformat="google", math=False, mermaid=False, search=True, show_source=True
        )
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            # Listing every module repeats some that pdoc finds from the package itself.
            warnings.filterwarnings("ignore", message="The module specification .* already")
            # The deprecated alias modules (opah.obstacles, ...) warn on import by design.
            warnings.filterwarnings(
                "ignore", message=r"opah\.\w+ is deprecated", category=DeprecationWarning
            )
            pages = ["docs"] + [f"docs.{name}" for name in PAGES if name != "index"]
            pdoc.pdoc(*modules(), *pages, output_directory=out)
    print(f"wrote {out / 'index.html'}")


if __name__ == "__main__":
    build(Path(sys.argv[1] if len(sys.argv) > 1 else "build/docs"))
