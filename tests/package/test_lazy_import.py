"""`import opah` is lazy (PEP 562), and Ctrl-C while the command line loads is one line.

The command line's modules bring numpy, scipy and the core: seconds on a loaded machine. A
Ctrl-C in that time used to print Python's traceback, because it came before ``main()`` could
catch it. Now ``import opah`` and ``import opah.cli`` load nothing heavy, and ``main()``
imports the subcommands inside its own handler.
"""

from __future__ import annotations

import ast
import importlib
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import opah
from child_signals import default_sigint, stop

ROOT = Path(opah.__file__).parent


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT.parent), env.get("PYTHONPATH", "")])
    return env


def test_the_stub_and_the_lazy_table_name_the_same_sources():
    stub = ast.parse((ROOT / "__init__.pyi").read_text(encoding="utf-8"))
    imported, submodules, stub_all = {}, set(), None
    for node in stub.body:
        if isinstance(node, ast.ImportFrom) and node.module is None:
            submodules |= {(a.asname or a.name, a.name) for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module == "paper":
            submodules |= {(a.asname or a.name, f"paper.{a.name}") for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            imported |= {a.name: node.module for a in node.names}
        elif isinstance(node, ast.Assign) and node.targets[0].id == "__all__":
            stub_all = ast.literal_eval(node.value)
    assert imported == opah._SOURCE
    assert submodules == set(opah._SUBMODULES.items())
    assert stub_all == opah.__all__
    assert set(opah.__all__) == set(imported) | set(opah._SUBMODULES)


def test_every_public_name_is_the_object_of_its_module():
    for name in opah.__all__:
        source = opah._SOURCE.get(name) or opah._SUBMODULES[name]
        module = importlib.import_module(f"opah.{source}")
        want = module if name in opah._SUBMODULES else getattr(module, name)
        assert getattr(opah, name) is want, name
    ns: dict = {}
    exec("from opah import *", ns)
    assert set(opah.__all__) <= set(ns)
    assert callable(opah.clearance) and opah.clearance.__module__ == "opah.scene.clearance"
    assert opah.obstacles is opah.scene and opah.examples is opah.paper.examples
    assert opah.planning.plan is opah.plan  # any submodule is an attribute, as before
    try:
        opah.no_such_name  # noqa: B018
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:
        raise AssertionError("opah.no_such_name resolved")


def test_importing_the_package_and_the_command_line_loads_nothing_heavy():
    code = "import sys, opah, opah.cli; print(sorted(m for m in ('numpy', 'scipy') if m in sys.modules))"
    out = subprocess.run(
        [sys.executable, "-c", code], env=_env(), capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]"


def test_ctrl_c_while_the_command_line_imports_is_one_line_and_exit_130():
    """A real SIGINT while `opah plan` is importing numpy (held there by an import hook that
    says when it got there), through the same two lines the console script runs."""
    code = textwrap.dedent(
        """
        import sys, time

        class Hold:
            def find_spec(self, name, path=None, target=None):
                if name == "numpy":
                    print("importing numpy", flush=True)
                    time.sleep(60)
                return None

        sys.meta_path.insert(0, Hold())
        sys.argv = ["opah", "plan", "--samples", "100"]
        from opah.cli import main
        sys.exit(main())
        """
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code],
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,
    )
    try:
        assert proc.stdout.readline() == "importing numpy\n", proc.communicate()
        _, err, _ = stop(proc, signal.SIGINT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert err == "opah: interrupted\n"
