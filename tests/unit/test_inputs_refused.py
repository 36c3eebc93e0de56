"""Inputs read exactly or refused naming their field, by `validate` as by `run` (issue 12, items 8-14).

Each test here failed before the fix it names: a value misread without a word, a traceback, or a
case that `validate` called valid and `run` refused (or ran into nonsense).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from soilshock.cli import main
from soilshock.io.case import CaseError, load_case
from soilshock.units import UnitError, to_si

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples"
TABLE1 = EX / "riemann" / "table1.toml"
PLATE = EX / "plate" / "plate_on_sand.toml"
FIG4 = EX / "rod_impact" / "fig4.toml"
SPHERE = EX / "explosion" / "sand_sphere.toml"


def refused(capsys, *args) -> str:
    """Run the command line; it must refuse (exit 2) with one message and no traceback."""
    assert main([str(a) for a in args]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err, err
    return err


def validate_and_run_refuse(capsys, tmp_path, source, sets, path, words=""):
    """`validate` and `run` refuse the same case, naming ``path``; the run leaves its folder untouched."""
    args = [a for s in sets for a in ("--set", s)]
    err = refused(capsys, "validate", source, *args)
    assert path in err and words in err, err
    out = tmp_path / "refused"
    err = refused(capsys, "run", source, "--out", out, "--quiet", *args)
    assert path in err and words in err, err
    assert not out.exists()  # a refused input touches nothing


# --------------------------------------------------------------------------
# item 8: units read exactly
# --------------------------------------------------------------------------
@pytest.mark.parametrize("text,value", [("\u221250 m/s", -50.0), ("-50 m/s", -50.0), ("5m/s", 5.0), ("1_000 m/s", 1000.0),
                                        (".5 m/s", 0.5), ("3 km/h", 3 / 3.6), ("1e-300 m/s", 1e-300)])
def test_quantities_that_read_exactly(text, value):
    assert to_si(text, "velocity") == pytest.approx(value, rel=1e-14)


@pytest.mark.parametrize("text,dimension", [("1,5 m/s", "velocity"), ("1,36 g/cm^3", "density"),
                                            ("1 000 m/s", "velocity"), ("1e-400 m/s", "velocity"),
                                            ("1e-400", "velocity"), ("1e-320 m/s", "velocity"),
                                            ("1e-300 ns", "time"), ("2*3 m/s", "velocity"), ("(1+2) m/s", "velocity"),
                                            ("MPa", "pressure"), ("\u2013 5 m/s", "velocity"), ("\u00bd m/s", "velocity")])
def test_quantities_that_would_be_misread_are_refused(text, dimension):
    with pytest.raises(UnitError, match="cannot read|too small"):
        to_si(text, dimension)


@pytest.mark.parametrize("value,words", [("1,5 m/s", "decimal point"), ("1 000 m/s", "no spaces"),
                                         ("1e-400 m/s", "too small"), ("1e-400", "too small")])
def test_misread_units_are_refused_naming_the_field(capsys, tmp_path, value, words):
    validate_and_run_refuse(capsys, tmp_path, TABLE1, [f"problem.left.velocity={value}"], "problem.left.velocity",
                            words)


def test_the_unicode_minus_is_a_minus():
    case = load_case(TABLE1, ["problem.left.velocity=\u221250 m/s"])
    assert case.problem.left.velocity == -50.0


def test_a_toml_float_that_underflows_is_refused_naming_its_key():
    text = TABLE1.read_text().replace('velocity = "0 m/s"', "velocity = 1e-400", 1)
    with pytest.raises(CaseError, match=r"problem\.left\.velocity: 1e-400 is too small"):
        load_case(text)


# --------------------------------------------------------------------------
# item 9: no tracebacks
# --------------------------------------------------------------------------
@pytest.mark.parametrize("nest", ["a = " + "[" * 5000 + "]" * 5000, "a = " + "{b = " * 3000 + "1" + "}" * 3000,
                                  "a = " + "[" * 60 + "]" * 60])
def test_deeply_nested_case_files_are_refused(capsys, tmp_path, nest):
    path = tmp_path / "deep.toml"
    path.write_text('title = "deep"\n' + nest + "\n")
    assert "nested" in refused(capsys, "validate", path)


def test_deep_tables_as_dotted_keys_are_refused(capsys, tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text('title = "deep"\n[' + ".".join(["t"] * 5000) + "]\nx = 1\n")
    assert "nested more than" in refused(capsys, "validate", path)


def test_riemann_of_a_case_without_two_states_is_refused(capsys):
    err = refused(capsys, "riemann", SPHERE)
    assert "problem.type" in err and "riemann" in err


def test_too_many_riemann_points_are_refused(capsys):
    err = refused(capsys, "riemann", TABLE1, "--points=-1:1:1000000000")
    assert "--points" in err and "10000000" in err


# --------------------------------------------------------------------------
# item 10: errors that name the field
# --------------------------------------------------------------------------
@pytest.mark.parametrize("sets,path", [(["materials.medium.bulk_modulus=1e300"], "problem.left"),
                                       (["problem.left.density=1e300"], "problem.left"),
                                       (['title="a\\u0000b"'], "title"),
                                       (["output.gauges=[{name = \"g\\u0000\", position = 0.1}]"], "output.gauges")])
def test_extreme_and_binary_values_name_their_field(capsys, tmp_path, sets, path):
    validate_and_run_refuse(capsys, tmp_path, TABLE1, sets, path)


def test_a_utf8_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + TABLE1.read_bytes())
    assert load_case(path).title == load_case(TABLE1).title


# --------------------------------------------------------------------------
# item 9: runs that cannot fit in memory are refused before anything is allocated
# --------------------------------------------------------------------------
@pytest.mark.parametrize("source,sets,path", [(PLATE, ["problem.cells=[100000000, 100000000]"], "problem.cells"),
                                              (FIG4, ["problem.cell='1 nm'"], "problem.cell"),
                                              (SPHERE, ["problem.layers.1.cells=100000000"], "problem.layers[1].cells"),
                                              (TABLE1, ["solver.cells=100000000"], "solver.cells")])
def test_a_run_too_large_for_memory_is_refused_naming_its_key(capsys, tmp_path, monkeypatch, source, sets, path):
    from soilshock.problems import size

    monkeypatch.setattr(size, "available_memory", lambda: 8 * 2 ** 30)  # a machine of 8 GiB free
    validate_and_run_refuse(capsys, tmp_path, source, sets, path, "of memory")


def test_the_memory_estimate_covers_what_a_run_allocates():
    """BYTES_PER_CELL (problems/size.py) is at least twice the arrays a simulation holds per cell."""
    from soilshock.problems.common import BYTES_PER_CELL
    from soilshock.problems.registry import problem_type

    def array_bytes(obj, seen) -> int:
        import numpy as np

        if isinstance(obj, np.ndarray):
            base = obj
            while isinstance(base.base, np.ndarray):
                base = base.base
            if id(base) in seen:
                return 0
            seen.add(id(base))
            return base.nbytes
        if isinstance(obj, tuple):
            return sum(array_bytes(x, seen) for x in obj)
        return 0

    for source, sets, cells, dim in [(TABLE1, ["solver.cells=2000"], 2000, 1),
                                     (TABLE1, ["solver.cells=2000", "solver.scheme=cross"], 2000, 1),
                                     (PLATE, ["problem.cells=[62, 80]"], 62 * 80, 2)]:
        case = load_case(source, sets)
        sim = problem_type(case).build(case)
        seen: set = set()
        per_cell = sum(array_bytes(v, seen) for v in vars(sim).values()) / cells
        assert 2 * per_cell <= BYTES_PER_CELL[dim], (source, sets, per_cell)


# --------------------------------------------------------------------------
# items 11 and 12: validate refuses what run refuses, and what would run into nonsense
# --------------------------------------------------------------------------
@pytest.mark.parametrize("source,sets,path,words", [
    (TABLE1, ["output.gauges=[{name = 'g', position = 5}]"], "output.gauges[0].position", "outside the grid"),
    (PLATE, ["output.gauges=[{name = 'g', position = 0.01, y = 0.5}]"], "output.gauges[0].y", "outside the grid"),
    (FIG4, ["output.gauges=[{name = 'g', position = -0.5, y = 0.001}]"], "output.gauges[0].position", "outside"),
    (PLATE, ["problem.regions.0.x=['-10 mm', '-9.9 mm']"], "problem.regions[0]", "covers no cell"),
    (PLATE, ["problem.regions.1.x=['-1 m', '-11 mm']"], "problem.regions", "lies in no region"),  # a gap
    (PLATE, ["problem.motion='euler'"], "problem.slide_y", "motion = 'surfaces'"),
    (SPHERE, ["boundaries.left='transmitting'"], "boundaries.left", "centre r = 0"),
    (SPHERE, ["problem.inner=0.01"], "boundaries.left", "a symmetry end is the centre"),
    (SPHERE, ["boundaries.right='symmetry'"], "boundaries.right", "never its outer end"),
    (TABLE1, ["output.gauges=[{name = 't', position = 0.1}]"], "output.gauges[0].name", "CSV column prefix"),
    (TABLE1, ["problem.time=1e-310"], "problem.time", "too small"),
])
def test_validate_refuses_what_would_run_into_nonsense(capsys, tmp_path, source, sets, path, words):
    validate_and_run_refuse(capsys, tmp_path, source, sets, path, words)


def test_a_non_ascii_gauge_name_runs_and_reads_back(tmp_path):
    """Issue 12 items 1 and 10: a non-ASCII gauge name turned results.h5 into a stub ('ascii' codec)."""
    from soilshock.io.gauges import read_gauges_csv

    assert main(["validate", str(TABLE1), "--set", "output.gauges=[{name = 'Meßpunkt-é', position = 0.1}]"]) == 0
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), "--quiet", "--set", "solver.cells=40",
                 "--set", "output.gauges=[{name = 'Meßpunkt-é', position = 0.1}]"]) == 0
    assert "Meßpunkt-é.sigma" in read_gauges_csv(out / "gauges.csv")


def test_gauges_csv_says_its_units_version_and_case(tmp_path):
    """Issue 12 item 14: gauges.csv had no units, version or case (history.csv had them)."""
    import json

    from soilshock import __version__

    out = tmp_path / "run"
    assert main(["run", "--out", str(out), "--quiet", "--set", "solver.cells=40"]) == 0
    head = [line for line in (out / "gauges.csv").read_text().splitlines() if line.startswith("#")]
    assert head[1] == f"# soilshock: {__version__}" and head[2].startswith("# units: t [s], step [-]")
    assert json.loads(head[3].split(": ", 1)[1])["solver"]["cells"] == 40


# --------------------------------------------------------------------------
# item 13: an enormous run says so before it starts
# --------------------------------------------------------------------------
@pytest.mark.parametrize("source,sets,words", [(TABLE1, ["problem.time='1e9 s'", "output.times=[]"], "steps"),
                                               (TABLE1, ["solver.cfl=1e-9"], "steps"),
                                               (SPHERE, ["problem.layers.0.outer='1 nm'"], "problem.layers[0].cells")])
def test_an_enormous_run_is_announced(capsys, source, sets, words):
    assert main(["validate", str(source)] + [a for s in sets for a in ("--set", s)]) == 0
    out = capsys.readouterr().out
    assert "note: this run is estimated at" in out and words in out and ("years" in out or "days" in out
                                                                          or "solver.max_steps" in out)


@pytest.mark.parametrize("source,sets", [(TABLE1, []), (EX / "rod_impact" / "fig4.toml", ["problem.cell='2 mm'"])])
def test_the_estimated_step_is_the_first_step_s_lower_bound(source, sets):
    """The estimate's dt (problem.common.estimate) against the step the simulation takes first: a lower
    bound, within 5 %.  The 2D step is cfl 2 A / sum L (|u.n| + a), h / 2a for a square cell: the estimate
    had taken the 1D rule, twice the 2D step, and announced half the steps of a rod impact."""
    from soilshock.problems.common import estimate
    from soilshock.problems.registry import problem_type

    case = load_case(source, sets)
    sim = problem_type(case).build(case)
    dt = estimate(case)["dt"]
    assert dt * (1 - 1e-12) <= sim.stable_dt() <= 1.05 * dt, (dt, sim.stable_dt())


def test_an_ordinary_run_is_not_announced(capsys):
    assert main(["validate", str(TABLE1)]) == 0
    assert "estimated" not in capsys.readouterr().out


# --------------------------------------------------------------------------
# issue 13 item 1: the face motion of two-material problems
# --------------------------------------------------------------------------
TWO = """
title = "a stiffer medium at 300 m/s into the Table 1 medium at rest"
[materials.stiff]
reference_density = "2.5 g/cm^3"
eos = "linear"
bulk_modulus = "1000 MPa"
strength = "mises"
shear_modulus = "400 MPa"
yield_stress = "60 MPa"
[problem]
type = "riemann"
domain = ["-1 m", "1 m"]
time = "0.5 ms"
[problem.left]
material = "stiff"
density = "2.5 g/cm^3"
velocity = "300 m/s"
[problem.right]
material = "table1"
density = "1 g/cm^3"
"""


def test_a_moving_interface_runs_under_the_defaults_and_converges(tmp_path):
    """The default face motion ('auto') is 'redistribute' here (fixed faces stopped at step 98 with a
    collapsed step); the run converges to the exact solution (the run's /reference/exact is the exact
    solver's, as `soilshock riemann CASE --solver exact` gives it)."""
    from soilshock.io.case import case_to_dict
    from soilshock.runner import run_case

    errors = []
    for n in (200, 800):
        case = load_case(TWO, [f"solver.cells={n}"])
        assert case.solver.motion == "redistribute" and case_to_dict(case)["solver"]["motion"] == "redistribute"
        res = run_case(case, tmp_path / f"n{n}", progress=False, figure=False)
        assert res.completed
        errors.append(res.errors)
    assert errors[1]["u"] < 0.6 * errors[0]["u"] and errors[1]["sigma"] < 0.6 * errors[0]["sigma"]
    assert errors[1]["u"] < 0.01 * 300.0


def test_fixed_faces_with_a_moving_interface_are_refused_naming_solver_motion(capsys, tmp_path):
    path = tmp_path / "two.toml"
    path.write_text(TWO)
    validate_and_run_refuse(capsys, tmp_path, path, ["solver.motion='euler'"], "solver.motion", "redistribute")


def test_one_material_between_fixed_ends_keeps_fixed_faces():
    """Table 1 stays on fixed faces (its outputs bit for bit); a free end picks moving ones."""
    assert load_case(TABLE1).solver.motion == "euler"
    assert load_case(TABLE1, ["boundaries.right='free'"]).solver.motion == "redistribute"
    assert load_case(TABLE1, ["solver.scheme='cross'"]).solver.motion == "euler"
    assert load_case(TWO, ["solver.motion='lagrange'"]).solver.motion == "lagrange"


# --------------------------------------------------------------------------
# issue 13 item 2 (the user's part): compilation said, and kept out of rates and ETAs
# --------------------------------------------------------------------------
def test_compilation_is_announced_and_kept_out_of_the_rate(capsys, monkeypatch, tmp_path):
    from soilshock.runner import run_case, trackers

    progress = trackers.Progress(enabled=True)

    class FakeEvent:
        def __init__(self, start):
            self.is_start, self.is_end = start, not start

    watch = trackers.Progress.watch_compilation(True)
    watch.notify(FakeEvent(True))   # a compilation begins: said at once
    assert "compiling the kernels (first run only)" in capsys.readouterr().err
    watch._t0 -= 30.0               # ... and lasted 30 s
    watch.notify(FakeEvent(False))
    assert watch.total() >= 30.0
    progress.adopt(watch)
    assert progress.announced and progress.compile_time >= 30.0

    res = run_case(load_case(TABLE1, ["solver.cells=40"]), tmp_path / "run", progress=False, figure=False)
    res.stepping_compile_time = 0.75 * res.wall_time
    assert res.cell_updates_per_second == pytest.approx(40 * res.steps / (0.25 * res.wall_time))
    res.compile_time = 30.0
    assert "compiling the kernels 30 s (first run only), not counted" in res.summary()


def test_the_eta_leaves_the_compilation_out():
    from soilshock.runner import trackers

    p = trackers.Progress(enabled=False)
    p.t_end = 1.0

    class W:
        value = 0.0

        def total(self):
            return self.value

    p.watch = W()

    class S:
        t = 0.0

    p.stepping_begins(S())
    p._w0 -= 100.0          # 100 s since the stepping began ...
    p.watch.value = 99.0    # ... 99 of them compiling
    assert p.eta(0.1) == pytest.approx(9.0, rel=0.05)  # 1 s for a tenth: 9 s to go, not 900
