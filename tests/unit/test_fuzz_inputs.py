"""Fuzzing the inputs of a run: case values and command-line options, as a hostile user types them.

Whatever comes in: no traceback, exit status 0, 1 or 2; every refusal names its field (each issue
line is ``path: message``); and a case `validate` calls valid is never refused by `run` (one check
serves both).  The default examples are few enough for every test run; ``-m slow`` tries many more.
"""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from soilshock.cli import main
from soilshock.problems.table1 import default_case_path

ROOT = Path(__file__).resolve().parents[2]
PLATE = ROOT / "examples" / "plate" / "plate_on_sand.toml"
SPHERE = ROOT / "examples" / "explosion" / "sand_sphere.toml"
TABLE1 = default_case_path()

#: keys a user overrides, of the three examples fuzzed
KEYS = {
    TABLE1: ["problem.time", "problem.interface", "problem.domain", "problem.left.density", "problem.left.velocity",
             "problem.left.stress", "problem.right.density", "problem.right.material", "materials.medium.bulk_modulus",
             "materials.medium.shear_modulus", "materials.medium.yield_stress", "materials.medium.reference_density",
             "solver.cells", "solver.cfl", "solver.motion", "solver.order", "solver.scheme", "solver.predictor",
             "solver.end_time", "solver.max_steps", "boundaries.left", "boundaries.right", "output.times",
             "output.snapshots", "output.gauges", "output.gauge_every", "output.checkpoint_every_steps", "title",
             "riemann.points"],
    SPHERE: ["problem.inner", "problem.geometry", "problem.layers.0.outer", "problem.layers.0.cells",
             "problem.layers.1.density", "problem.layers.1.cells", "boundaries.left", "boundaries.right",
             "solver.motion", "output.gauges", "problem.time"],
    PLATE: ["problem.cells", "problem.x", "problem.y", "problem.slide_y", "problem.motion", "problem.geometry",
            "problem.regions.0.x", "problem.regions.0.velocity", "problem.regions.2.density", "boundaries.top",
            "boundaries.bottom", "output.gauges", "problem.time"],
}

HOSTILE = ["\u221250 m/s", "1,5 m/s", "1 000 m/s", "1e-400", "1e-400 m/s", "1e400", "-0", "0", "-1", "1e300",
           "1e-300", "nan", "inf", "\"\\u0000\"", "\"é\"", "\"t\"", "\"\"", "[]", "[[]]", "{}", "true", "2ms", "1 us",
           "\"1 nm\"", "\"10 km\"", "\"-5 mm\"", "100000000", "[100000000, 100000000]", "[3, 4]", "[-1, 1]",
           "[1, -1]", "\"free\"", "\"symmetry\"", "\"euler\"", "\"lagrange\"", "\"cross\"", "\"pressure\"",
           "{kind = \"velocity\", velocities = [\"10 m/s\"]}", "[{name = \"g\", position = 99}]",
           "[{name = \"g\", position = 0.1, y = 0.1}]", "[{name = \"é\\u0000\", position = 0.0}]", "\"0.5 ms\"",
           "[\"0.1 ms\", \"9 s\"]", "\"1.36 g/cm^3\"", "\"250 MPa\"", "\"3 MPa\"", "[" * 40 + "]" * 40, "\"MPa\"",
           "\"sand\"", "\"table1\"", "\"steel\"", "1.5", "2", "1e9", "\"1e9 s\""]

ISSUE = re.compile(r"^  (\S[^:]*): ")


def _quiet_main(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's own refusals
            code = exc.code if isinstance(exc.code, int) else 2
    return code, out.getvalue(), err.getvalue()


def _names_its_fields(err: str) -> bool:
    lines = err.splitlines()
    if not lines:
        return False
    head = lines[0]
    if "invalid case" not in head:
        return True  # a refusal of an option or a file: one line saying which
    issues = [ln for ln in lines[1:] if ln.startswith("  ")]
    return bool(issues) and all(ISSUE.match(ln) or ln.startswith("  ") and ": " in ln for ln in issues)


@pytest.fixture(autouse=True)
def small_machine(monkeypatch):
    """A machine of 300 MiB free memory: what cannot fit is refused by validation, and no fuzzed run
    allocates gigabytes."""
    from soilshock.problems import size

    monkeypatch.setattr(size, "available_memory", lambda: 300 * 2 ** 20)


def check_case(source: Path, sets: list[str], tmp: Path) -> None:
    args = [a for s in sets for a in ("--set", s)]
    code, out, err = _quiet_main(["validate", str(source)] + args)
    assert "Traceback" not in err + out and "internal error" not in err, err
    assert code in (0, 2), (code, err)
    if code == 2:
        assert _names_its_fields(err), err
        return
    # valid: the run does not refuse it (it may go bad: exit 1, named)
    run_out = tmp / "run"
    code, out, err = _quiet_main(["run", str(source), "--out", str(run_out), "--quiet", "--stop-after", "2"] + args)
    assert "Traceback" not in err + out, err
    assert code in (0, 1), (code, sets, err)


overrides = st.lists(st.tuples(st.sampled_from(range(100)), st.sampled_from(HOSTILE)), min_size=1, max_size=3)
FUZZ = settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
FUZZ_LONG = settings(max_examples=400, deadline=None, suppress_health_check=list(HealthCheck))


def _sets(source, picks) -> list[str]:
    keys = KEYS[source]
    return [f"{keys[k % len(keys)]}={v}" for k, v in picks]


@pytest.mark.parametrize("source", [TABLE1, SPHERE, PLATE], ids=["table1", "sand_sphere", "plate"])
@FUZZ
@given(picks=overrides)
def test_fuzzed_case_values_are_run_or_refused_naming_their_field(source, picks, tmp_path_factory):
    check_case(source, _sets(source, picks), tmp_path_factory.mktemp("fuzz"))


@pytest.mark.slow
@pytest.mark.parametrize("source", [TABLE1, SPHERE, PLATE], ids=["table1", "sand_sphere", "plate"])
@FUZZ_LONG
@given(picks=overrides)
def test_fuzzed_case_values_long(source, picks, tmp_path_factory):
    check_case(source, _sets(source, picks), tmp_path_factory.mktemp("fuzz"))


# --------------------------------------------------------------------------
# command-line options
# --------------------------------------------------------------------------
OPTION_VALUES = ["", "-1", "0", "1", "3", "abc", "1e400", "-1:1:1000000000", "-1:1:0", "1:-1:10", "a:b:c", "-1:1",
                 "1 ms", "-1 ms", "\u22121 ms", "nan", "1e-400 s", "exact", "bogus", "--quiet", "x.toml",
                 "/nonexistent/dir/file.csv", "\u0000"]
COMMANDS = [
    ("validate", [str(TABLE1)], ["--set"]),
    ("riemann", [str(TABLE1)], ["--time", "--points", "--solver", "--set"]),
    ("riemann", [str(SPHERE)], ["--time"]),
    ("run", [], ["--stop-after", "--set"]),
    ("restart", ["{out}"], ["--stop-after"]),
    ("export", ["{out}"], ["--time", "--csv"]),
    ("plot", ["{out}"], ["--time"]),
    ("material", ["sand"], ["--plot", "--case"]),
    ("material", ["nosuch"], []),
]


@st.composite
def command_lines(draw):
    cmd, fixed, options = draw(st.sampled_from(COMMANDS))
    argv = [cmd] + list(fixed)
    for _ in range(draw(st.integers(0, 3))):
        if not options:
            break
        opt = draw(st.sampled_from(options))
        value = draw(st.sampled_from(OPTION_VALUES))
        if opt == "--set":
            value = f"{draw(st.sampled_from(KEYS[TABLE1]))}={draw(st.sampled_from(HOSTILE))}"
        argv += [opt, value]
    return argv


@pytest.fixture(scope="module")
def a_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("a_run")
    assert main(["run", "--out", str(out), "--quiet", "--set", "solver.cells=40", "--stop-after", "10"]) == 0
    return out


def check_command_line(argv: list[str], a_run: Path, tmp: Path) -> None:
    out = tmp / "out"
    argv = [a.replace("{out}", str(a_run)) for a in argv]
    if argv[0] == "run":
        argv += ["--out", str(out), "--quiet", "--stop-after", "3", "--set", "solver.cells=40"]
    if argv[0] in ("export", "plot") and "--csv" not in argv:
        argv += ["--csv", str(tmp / "x.csv")] if argv[0] == "export" else ["--out", str(tmp / "x.png")]
    if argv[0] == "restart":  # a copy: the fuzzed restart must not finish the shared run
        import shutil

        copy = tmp / "copy"
        shutil.copytree(a_run, copy, ignore=shutil.ignore_patterns(".soilshock.lock"))
        argv[1] = str(copy)
    import contextlib

    with contextlib.chdir(tmp):   # what a fuzzed relative path writes stays in the test's folder
        code, stdout, err = _quiet_main(argv)
    assert "Traceback" not in err + stdout, (argv, err)
    assert code in (0, 1, 2), (argv, code, err)


@FUZZ
@given(argv=command_lines())
def test_fuzzed_command_lines_never_give_a_traceback(argv, a_run, tmp_path_factory):
    check_command_line(argv, a_run, tmp_path_factory.mktemp("cli"))


@pytest.mark.slow
@FUZZ_LONG
@given(argv=command_lines())
def test_fuzzed_command_lines_long(argv, a_run, tmp_path_factory):
    check_command_line(argv, a_run, tmp_path_factory.mktemp("cli"))
