"""Logs: run.log in the output folder (version, case, timings, numba compile time), --log-level, progress."""

from __future__ import annotations

import json
import sys

import pytest

import soilshock
from soilshock.cli import main


def test_a_run_writes_run_log_with_the_version_the_case_and_the_timings(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False)
    assert main(["run", "--out", str(tmp_path), "--set", "solver.cells=50", "--set", "output.checkpoint_every_steps=10"]) == 0
    cap = capsys.readouterr()
    assert "completed at" in cap.out and cap.err == ""  # no progress bar off a terminal, nothing logged
    text = (tmp_path / "run.log").read_text()
    assert f"soilshock {soilshock.__version__} run into" in text and "numba" in text
    assert "command line: run --out" in text and "solver.cells=50" in text
    line = next(x for x in text.splitlines() if "resolved case (JSON, SI): " in x)
    case = json.loads(line.split("resolved case (JSON, SI): ", 1)[1])
    assert case["solver"]["cells"] == 50
    assert "status completed at t = 0.001 s" in text and "cell-updates/s" in text
    assert "numba compile time" in text and "total wall time" in text
    # a restart appends to the log of the run
    assert main(["restart", str(tmp_path)]) == 0
    again = (tmp_path / "run.log").read_text()
    assert again.startswith(text) and "restart into" in again


def test_log_level_shows_the_log_on_stderr_and_may_follow_the_subcommand(tmp_path, capsys):
    assert main(["run", "--out", str(tmp_path), "--set", "solver.cells=40", "--quiet", "--log-level", "info"]) == 0
    err = capsys.readouterr().err
    assert "soilshock: INFO" in err and "numba compile time" in err
    assert main(["--log-level", "loud", "validate", "x.toml"]) == 2
    assert "--log-level must be one of debug, info, warning, error, got 'loud'" in capsys.readouterr().err


def test_the_python_run_writes_run_log_too(tmp_path):
    res = soilshock.run(None, out=tmp_path, set=["solver.cells=40"], figure=False)
    assert res.status == "completed"
    assert "status completed" in (tmp_path / "run.log").read_text()


def test_a_failed_run_says_so_in_run_log_and_once_on_stderr(tmp_path, capsys):
    from tests.unit.test_runs import BLOW_UP

    sets = []
    for s in BLOW_UP:
        sets += ["--set", s]
    assert main(["run", "--out", str(tmp_path), "--quiet"] + sets) == 1
    err = capsys.readouterr().err
    assert err.count("simulation failed") == 1
    assert "stopped by SimulationError" in (tmp_path / "run.log").read_text()


@pytest.mark.parametrize("quiet,tty,wanted", [(False, True, True), (False, False, False), (True, True, False)])
def test_progress_only_on_a_terminal(quiet, tty, wanted, monkeypatch):
    from soilshock.logs import progress_wanted

    monkeypatch.setattr(sys.stderr, "isatty", lambda: tty)
    assert progress_wanted(quiet) is wanted
