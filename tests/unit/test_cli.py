"""The command line as a user meets it: the README's default run, riemann, validate, errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from soilshock.cli import main
from soilshock.io.profiles import PROFILE_COLUMNS, read_profile_csv

ROOT = Path(__file__).resolve().parents[2]
TABLE1 = ROOT / "examples" / "riemann" / "table1.toml"


def test_riemann_command_reproduces_corrected_table1(tmp_path, capsys):
    csv = tmp_path / "out.csv"
    assert main(["riemann", str(TABLE1), "--solver", "exact", "--time", "1ms", "--points", "-1:1:2001",
                 "--csv", str(csv), "--plot", str(tmp_path / "t.png")]) == 0
    text = capsys.readouterr().out
    assert "plastic shock" in text and "contact: U = 70.80" in text
    cols = read_profile_csv(csv)
    assert list(cols) == list(PROFILE_COLUMNS)
    assert len(cols["x"]) == 2001
    # plateau between the plastic fan and the contact, seed-notes' corrected Table 1
    sel = (cols["x"] > -0.42) & (cols["x"] < 0.06)
    assert np.allclose(cols["u"][sel], 70.804, rtol=5e-3)
    assert np.allclose(cols["sigma"][sel], -43.251e6, rtol=5e-3)
    sel = (cols["x"] > 0.56) & (cols["x"] < 0.68)  # erratum 3: sigma = -22.818 MPa
    assert np.allclose(cols["sigma"][sel], -22.818e6, rtol=5e-3)
    sel = (cols["x"] > -0.57) & (cols["x"] < -0.44)  # erratum 2: u = 63.61 m/s
    assert np.allclose(cols["u"][sel], 63.61, rtol=5e-3)


@pytest.mark.parametrize("args,needle", [
    (["riemann", str(TABLE1), "--time", "1 MPa"], "--time"),
    (["riemann", str(TABLE1), "--points", "1:0:5"], "--points"),
    (["riemann", str(TABLE1), "--solver", "magic"], "--solver"),
    (["riemann", str(TABLE1), "--set", "problem.left.density=1 MPa"], "problem.left.density"),
    (["validate", "no-such-file.toml"], "no-such-file.toml"),
    (["run", str(TABLE1), "--set", "problem.tim=2ms"], "problem.tim"),
])
def test_input_errors_are_clear_and_exit_2(args, needle, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err


def test_console_script_runs_without_traceback_on_bad_case(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('title = "x"\n[problem]\ntype = "riemann"\ntime = -1\n')
    r = subprocess.run([sys.executable, "-m", "soilshock.cli", "validate", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2
    assert "problem.time" in r.stderr and "Traceback" not in r.stderr
