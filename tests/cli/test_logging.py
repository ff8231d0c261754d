"""The library logs through ``logging`` and prints nothing; the CLI shows the logs with -v."""

from __future__ import annotations

import importlib
import logging
import re

import pytest

import opah
from opah.cli import main
from opah.paper.examples import paper

STAGES = ("screen: ", "certify: ", "cluster: ", "choose: ", "plan: ok in ")


@pytest.fixture(scope="module")
def small():
    return paper(1, samples=200)


def test_the_library_configures_no_output():
    handlers = logging.getLogger("opah").handlers
    assert handlers and all(isinstance(h, logging.NullHandler) for h in handlers)


def test_plan_prints_nothing_and_logs_its_stages(small, capsys, caplog):
    caplog.set_level(logging.INFO, logger="opah")
    res = opah.plan(small, keep=100)
    out, err = capsys.readouterr()
    assert (out, err) == ("", "")
    plan_msgs = [r.getMessage() for r in caplog.records if r.name == "opah.planning.plan"]
    for s in STAGES:  # each stage, once
        assert sum(m.startswith(s) for m in plan_msgs) == 1, (s, plan_msgs)
    p = res.pair
    assert f"choose: polygon {p.polygon + 1}, OP_sum {p.op_sum:.6g}" in plan_msgs[3]
    assert all(r.levelno == logging.INFO for r in caplog.records)
    assert {r.name for r in caplog.records} == {"opah.planning.plan", "opah.engine.sweep"}


def test_infeasible_plan_logs_the_reason(caplog):
    caplog.set_level(logging.INFO, logger="opah.planning")
    res = opah.plan(paper(1, samples=50, margin=1e3), keep=10)
    assert not res.ok
    assert caplog.records[-1].getMessage() == f"infeasible: {res.reason}"


def cli(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def untimed(text: str) -> str:
    return re.sub(r"\d+\.\d+ s\b", "… s", text)


def test_cli_output_is_the_same_with_and_without_verbose(capsys):
    quiet = cli(capsys, "plan", "--samples", "200", "--keep", "100", "--quiet")
    assert quiet[0] == 0 and quiet[2] == ""
    for flags in (["-v", "plan"], ["plan", "-v"]):
        code, out, err = cli(capsys, *flags, "--samples", "200", "--keep", "100", "--quiet")
        assert code == 0
        assert untimed(out) == untimed(quiet[1])  # stdout unchanged but for the timings
        lines = err.splitlines()
        assert lines[0].startswith("opah: info: sweep: ")
        assert all(ln.startswith("opah: info: ") for ln in lines), lines
        assert any(ln.startswith("opah: info: cluster: ") for ln in lines)
    # The handler is gone once the command returns.
    assert all(isinstance(h, logging.NullHandler) for h in logging.getLogger("opah").handlers)
    assert logging.getLogger("opah").level == logging.NOTSET


def test_cli_debug_names_the_logger(capsys):
    code, _, err = cli(capsys, "-vv", "plan", "--samples", "100", "--keep", "50", "--quiet")
    assert code == 0
    debug = [ln for ln in err.splitlines() if ln.startswith("opah: debug: ")]
    assert any(
        ln.endswith("[opah.planning.clustering]") and "linkage of 100 curves" in ln for ln in debug
    )
    assert all(ln.endswith("]") for ln in err.splitlines())


def test_cli_shows_library_warnings_without_verbose(capsys, monkeypatch):
    module = importlib.import_module("opah.planning.plan")  # opah.planning.plan is the function
    log = logging.getLogger(module.__name__)
    real = module.rank

    def rank_and_warn(best):
        log.warning("a warning from the library")
        return real(best)

    monkeypatch.setattr(module, "rank", rank_and_warn)
    code, _, err = cli(capsys, "plan", "--samples", "100", "--keep", "50", "--quiet")
    assert code == 0
    assert err == "opah: warning: a warning from the library\n"
