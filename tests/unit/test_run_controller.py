"""The run controller and its trackers: what validation refuses for a run, 2D gauges as they come, the CSV header."""

from __future__ import annotations

import dataclasses
import json
from contextlib import contextmanager
from pathlib import Path

import pytest

from soilshock import __version__
from soilshock.cli import main
from soilshock.io.case import CaseError, load_case, read_case_dict
from soilshock.io.gauges import read_gauges_csv
from soilshock.io.history import read_history
from soilshock.problems import registry
from soilshock.problems.table1 import default_case_path
from soilshock.runner import run_case
from soilshock.runner.trackers import Tracker

ROOT = Path(__file__).resolve().parents[2]
PLATE = ROOT / "examples" / "plate" / "plate_on_sand.toml"
FIG4 = ROOT / "examples" / "rod_impact" / "fig4.toml"
SAND_SPHERE = ROOT / "examples" / "explosion" / "sand_sphere.toml"
SMALL_PLATE = ["problem.cells=[31, 40]", "problem.time='8 us'", "output.times=['4 us']"]


@contextmanager
def unchecked(name: str):
    """Problem type ``name`` without its checks, to see what its set-up does with a case they refuse."""
    ptype = registry.problem_type(name)
    registry.register(dataclasses.replace(ptype, check=lambda case, errors: None), replace=True)
    try:
        yield
    finally:
        registry.register(ptype, replace=True)


#: (case file, overrides, path named, words): each one the set-up (or the old run) refused at run time
REFUSED = [
    (None, ["output.times=['2 ms']"], "output.times[0]", "outside the run"),
    (None, ["output.gauges=[{name = 'a,b', position = 0.1}]"], "output.gauges[0].name", "CSV column prefix"),
    (FIG4, ["problem.soil_material='steel'"], "problem.soil_material", "another material than the rod's"),
    (PLATE, ["problem.regions=[{x = [0, 1], y = [0, 1], material = 'sand', density = 1760.0}]"],
     "problem.regions", "lies in no region"),
    (PLATE, ["problem.motion='euler'"], "problem.slide_y", "needs problem.motion = 'surfaces'"),
    (SAND_SPHERE, ["solver.scheme='cross'", "boundaries.left='transmitting'"], "boundaries.left",
     "'symmetry' (or 'wall') left end"),
]


@pytest.mark.parametrize("source,overrides,path,words", REFUSED)
def test_validate_refuses_what_a_run_refuses(source, overrides, path, words, capsys):
    case_file = str(default_case_path() if source is None else source)
    args = ["validate", case_file]
    for o in overrides:
        args += ["--set", o]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert path in err and words in err and "Traceback" not in err


def test_fixed_nodes_on_material_surfaces_are_refused_as_the_set_up_refuses_them():
    """The plate without its slide line on fixed nodes: the disc meets void and the sand; validation names
    problem.motion and each kind of surface, and the set-up refuses the same case. (The free left side is
    no surface: the column along it is void.)"""
    case_raw, _ = read_case_dict(PLATE)
    case_raw["problem"].pop("slide_y")
    case_raw["problem"].update(cells=[31, 40], time="8 us", motion="euler")
    case_raw["output"]["times"] = ["4 us"]
    with pytest.raises(CaseError) as info:
        load_case(case_raw)
    msg = str(info.value)
    assert "problem.motion: 'euler' keeps every node fixed" in msg
    assert "a contact between two materials" in msg and "a face against void" in msg
    assert "boundaries.left" not in msg and "use motion = 'surfaces'" in msg and "1 problem" in msg
    case_raw["problem"]["x"] = ["-10 mm", "50 mm"]  # the disc's back on the free side now
    with pytest.raises(CaseError, match=r"a free side \(boundaries\.left\)"):
        load_case(case_raw)
    with unchecked("grid2d"):
        case = load_case(case_raw)
        with pytest.raises(ValueError, match="motion = 'euler' keeps every node fixed"):
            registry.problem_type(case).build(case)


@pytest.mark.parametrize("source,overrides,match", [
    (FIG4, ["problem.soil_material='steel'"], "different materials"),
    (PLATE, ["problem.regions=[{x = [0, 1], y = [0, 1], material = 'sand', density = 1760.0}]"], "lies in no region"),
    (PLATE, ["problem.motion='euler'"], "slide_y needs motion = 'surfaces'"),
    (SAND_SPHERE, ["solver.scheme='cross'", "boundaries.left='transmitting'"], "needs a 'symmetry'"),
])
def test_the_checks_stand_for_refusals_of_the_set_up(source, overrides, match):
    """Each check of a problem type names a case its set-up refuses: without the check, the set-up raises."""
    kind = load_case(source).problem.type
    with unchecked(kind):
        case = load_case(source, overrides)
        with pytest.raises(ValueError, match=match):
            registry.problem_type(case).build(case)


def test_a_good_plate_on_fixed_nodes_still_validates():
    """Fixed nodes are fine where nothing is a surface: one material filling the grid, walls around."""
    case_raw = {"title": "sand at rest", "problem": {
        "type": "grid2d", "geometry": "axisymmetric", "x": [0, 0.05], "y": [0, 0.04], "cells": [10, 8],
        "time": "5 us", "motion": "euler",
        "regions": [{"x": [-1, 1], "y": [-1, 1], "material": "sand", "density": 1760.0}]},
        "boundaries": {"left": "wall", "right": "wall", "top": "transmitting"}}
    case = load_case(case_raw)
    assert registry.problem_type(case).build(case).shape == (10, 8)


# ---------------------------------------------------------------------------------------------
# gauges.csv of 2D runs: written as the run goes, with its '#' lines
# ---------------------------------------------------------------------------------------------
class Killed(Exception):
    pass


def test_a_killed_2d_run_keeps_its_gauge_rows_and_its_history(tmp_path):
    gauge = "output.gauges=[{name = 'g', position = '5 mm', y = '10 mm', lagrangian = true}]"
    case = load_case(PLATE, SMALL_PLATE + [gauge])
    whole = run_case(case, tmp_path / "whole", progress=False, figure=False)

    def kill(sim):
        if sim.step == 17:
            raise Killed("killed at step 17")

    with pytest.raises(Killed):
        run_case(case, tmp_path / "killed", progress=False, figure=False, callbacks=[kill])
    g = read_gauges_csv(tmp_path / "killed" / "gauges.csv")
    assert list(g["step"]) == list(range(18))  # every row up to the kill, flushed when it was stopped
    full = read_gauges_csv(tmp_path / "whole" / "gauges.csv")
    for col, values in g.items():  # the same numbers as the whole run's first rows, bit for bit
        assert [repr(v) for v in values] == [repr(v) for v in full[col][:18]], col
    text = (tmp_path / "killed" / "history.csv").read_text()
    assert "# status: interrupted" in text and len(read_history(tmp_path / "killed" / "history.csv")["t [s]"]) == 17
    assert whole.completed


def test_gauges_csv_says_what_its_run_is(tmp_path):
    res = run_case(load_case(default_case_path(), ["solver.cells=100"]), tmp_path, progress=False, figure=False)
    lines = (tmp_path / "gauges.csv").read_text().splitlines()
    head = {ln[2:].split(": ", 1)[0]: ln[2:].split(": ", 1)[1] for ln in lines if ln.startswith("# ")}
    assert head["title"] == res.case.title and head["soilshock"] == __version__
    assert head["units"].startswith("t [s], step [-], then per gauge NAME.x [m] (tracers only), NAME.rho [kg/m^3]")
    assert load_case(json.loads(head["case"])) == res.case
    first = next(ln for ln in lines if not ln.startswith("#"))
    assert first.startswith("t,step,left.rho,")
    assert len(read_gauges_csv(tmp_path / "gauges.csv")["t"]) == res.step + 1


def test_2d_gauges_header_names_the_2d_quantities(tmp_path):
    gauge = "output.gauges=[{name = 'g', position = '5 mm', y = '10 mm'}]"
    run_case(load_case(PLATE, SMALL_PLATE + [gauge]), tmp_path, progress=False, figure=False)
    text = (tmp_path / "gauges.csv").read_text()
    assert "# units: t [s], step [-], then per gauge NAME.x [m], NAME.y [m] (tracers only), NAME.rho [kg/m^3], " \
           "NAME.u_x [m/s]" in text
    assert "\nt,step,g.rho,g.u_x,g.u_y,g.p,g.sigma_xx,g.sigma_yy,g.sigma_xy\n" in text


def test_a_problem_type_s_outputs_are_plain_trackers(tmp_path):
    """The controller calls every tracker's hooks in order: start, a step per step, state at checkpoints,
    finish; a tracker added to a run's outputs sees exactly the run's steps."""
    calls = []

    class Spy(Tracker):
        name = "spy"

        def start(self, run):
            calls.append(("start", run.sim.step))

        def step(self, sim):
            calls.append(("step", sim.step))

        def state(self):
            calls.append(("state", None))
            return {"n": len(calls)}

        def finish(self, run, end):
            calls.append(("finish", end.status))

    ptype = registry.problem_type("riemann")
    registry.register(dataclasses.replace(ptype, outputs=lambda case: ptype.outputs(case) + [Spy()]), replace=True)
    try:
        res = run_case(load_case(default_case_path(), ["solver.cells=50", "output.checkpoint_every_steps=10"]),
                       tmp_path, progress=False, figure=False)
    finally:
        registry.register(ptype, replace=True)
    steps = [s for k, s in calls if k == "step"]
    assert calls[0] == ("start", 0) and steps == list(range(1, res.step + 1)) and calls[-1] == ("finish", "completed")
    assert sum(k == "state" for k, _ in calls) == res.step // 10 + 1  # every 10 steps, and at the end


def test_a_checkpoint_without_tracker_states_is_refused_by_name(tmp_path, capsys):
    """A checkpoint written before the run controller (its bookkeeping has no 'trackers') cannot be
    continued: restart says so, with exit status 2 and no traceback."""
    from soilshock.io.checkpoint import read_checkpoint, write_checkpoint

    out = tmp_path / "out"
    assert main(["run", "--out", str(out), "--quiet", "--set", "solver.cells=60", "--stop-after", "5"]) == 0
    ck = read_checkpoint(out)
    book = {k: v for k, v in ck.bookkeeping.items() if k != "trackers"}
    sim = registry.simulation_from_case(load_case(ck.case_dict))
    write_checkpoint(out / "checkpoint.h5", sim, case_text=ck.case_text, bookkeeping=book)
    assert main(["restart", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "written by an earlier soilshock" in err and "run the case again" in err and "Traceback" not in err
