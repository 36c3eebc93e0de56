"""General 2D cases (problem type grid2d): validation, the mapping to Simulation2D, history.csv, restarts."""

from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from soilshock.cli import main
from soilshock.io.case import CaseError, load_case
from soilshock.materials import preset
from soilshock.riemann import SideState
from soilshock.io.history import read_history
from soilshock.problems.grid2d import GRID_COLUMNS
from soilshock.runner import run_case
from soilshock.solver import Boundary
from soilshock.solver import Region2D, Simulation2D

ROOT = Path(__file__).resolve().parents[2]
PLATE = ROOT / "examples" / "plate" / "plate_on_sand.toml"
TABLE1 = preset("table1")


def _plane_case(**extra):
    case = {
        "title": "Table 1 along x in a band of two rows",
        "problem": {"type": "grid2d", "geometry": "planar", "x": ["-1 m", "1 m"], "y": ["0 m", "0.02 m"],
                    "cells": [100, 2], "time": "0.2 ms", "motion": "euler",
                    "regions": [{"x": [-1, 0], "y": [-1, 1], "material": "table1", "density": 1360.0,
                                 "stress": "-100 MPa"},
                                {"x": [0, 1], "y": [-1, 1], "material": "table1", "density": 1000.0}]},
        "boundaries": {"left": "wall", "right": "wall", "bottom": "wall", "top": "wall"},
    }
    case.update(extra)
    return case


def test_a_grid2d_case_is_its_simulation2d_to_the_last_bit(tmp_path):
    """The case's regions, states (stress along x), sides and solver options reach Simulation2D as
    written: the run from the case file and the one built by hand agree bit for bit."""
    res = run_case(load_case(_plane_case()), tmp_path, progress=False, figure=False)
    assert res.completed
    hand = Simulation2D("planar", TABLE1, (-1.0, 1.0, 100), (0.0, 0.02, 2),
                        [Region2D(-1, 0, -1, 1, SideState.from_stress(TABLE1, 1360.0, -100e6), "x"),
                         Region2D(0, 1, -1, 1, SideState(1000.0), "x")],
                        boundaries={s: Boundary("wall") for s in ("left", "right", "bottom", "top")},
                        predictor="nonlinear", motion="euler")
    hand.run(0.2e-3)
    assert np.array_equal(res.simulation.W, hand.W) and res.simulation.step == hand.step
    assert hand.W[:, :, 1].max() > 50.0  # the waves ran
    with h5py.File(sorted(tmp_path.glob("fields_*.h5"))[-1], "r") as h:
        assert np.array_equal(h["cells/density"][...], hand.W[:, :, 0])
        assert h.attrs["problem"] == "grid2d"


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
def test_the_side_forces_of_a_state_at_rest_are_its_pressure_times_the_areas(tmp_path, geometry):
    """history.csv: a state at rest under p = 37.5 MPa in a box of walls pushes on each side with p
    times its area (per unit depth in plane strain; over the whole circle axisymmetric: the end
    discs pi R^2, the mantle 2 pi R L); mass and momentum stay."""
    L, R = 1.0, 0.5
    case = _plane_case(problem={"type": "grid2d", "geometry": geometry, "x": [0, L], "y": [0, R],
                                "cells": [10, 5], "time": "1 ms", "motion": "euler",
                                "regions": [{"x": [-9, 9], "y": [-9, 9], "material": "table1", "density": 1150.0}]})
    if geometry == "axisymmetric":
        case["boundaries"].pop("bottom")  # the axis
    res = run_case(load_case(case), tmp_path, progress=False, figure=False)
    h = read_history(tmp_path / "history.csv")
    assert list(h) == list(GRID_COLUMNS)
    p = TABLE1.pressure(1150.0)
    if geometry == "planar":
        areas = {"left": R, "right": R, "bottom": L, "top": L}
    else:
        areas = {"left": math.pi * R * R, "right": math.pi * R * R, "bottom": 0.0, "top": 2 * math.pi * R * L}
    for side, area in areas.items():
        assert h[f"force {side} [N]"][-1] == pytest.approx(p * area, rel=1e-12, abs=1e-6 * p), side
    m = h["mass [kg]"]
    assert m[-1] == pytest.approx(m[0], rel=1e-14) and res.step > 5
    assert max(abs(v) for v in h["momentum x [kg m/s]"]) < 1e-9 * m[0]


def test_the_plate_example_runs_and_restarts_bit_for_bit(tmp_path):
    args = ["--quiet", "--set", "problem.cells=[31, 40]", "--set", "problem.time='8 us'",
            "--set", "output.times=['4 us']",
            "--set", "output.gauges=[{name = 'g', position = '5 mm', y = '10 mm', lagrangian = true}]"]
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    assert main(["run", str(PLATE), "--out", str(whole)] + args) == 0
    assert main(["run", str(PLATE), "--out", str(parts), "--stop-after", "40"] + args) == 0
    assert main(["restart", str(parts), "--quiet"]) == 0
    a, b = read_history(whole / "history.csv"), read_history(parts / "history.csv")
    assert a == b and len(a["t [s]"]) > 60
    ga, gb = read_history(whole / "gauges.csv"), read_history(parts / "gauges.csv")
    assert ga == gb and ga["g.p"][-1] > 0.0
    for name in sorted(p.name for p in whole.glob("fields_*.h5")):
        with h5py.File(whole / name, "r") as fa, h5py.File(parts / name, "r") as fb:
            assert np.array_equal(fa["cells/density"][...], fb["cells/density"][...], equal_nan=True)


@pytest.mark.parametrize("override,path,words", [
    ("problem.regions=[{x = [0, 1], y = [0, 1], void = true}]", "problem.regions", "at least one region"),
    ("problem.regions=[{x = [0, 1], y = [0, 1], void = true, material = 'sand'}]", "problem.regions[0].material",
     "not with void"),
    ("problem.regions=[{x = [0, 1], y = [0, 1], material = 'sand'}]", "problem.regions[0].density",
     "required unless void"),
    ("problem.regions=[{x = [1, 0], y = [0, 1], material = 'sand', density = 1760.0}]", "problem.regions[0].x",
     "must exceed the start"),
    ("problem.slide_y='33.5 mm'", "problem.slide_y", "inner grid row"),
    ("problem.cells=[0, 5]", "problem.cells[0]", "whole number"),
    ("solver.cells=50", "solver.cells", "not used by a grid2d"),
    ("problem.slide_friction=-0.2", "problem.slide_friction", "greater than or equal to 0"),
    ('problem.slide_friction="lots"', "problem.slide_friction", "number"),
    ('solver.tension_cutoff="pull"', "solver.tension_cutoff", "faces"),
    ("problem.regions=[{x = [-1, 1], y = [-1, 1], material = 'sand', density = '1760 m/s'}]",
     "problem.regions[0].density", "density"),
])
def test_bad_grid2d_input_is_named(override, path, words):
    with pytest.raises(CaseError) as exc:
        load_case(PLATE, [override])
    msg = str(exc.value)
    assert path in msg and words in msg, msg


def test_sides_beyond_the_ends_are_refused_for_1d_problems():
    from soilshock.problems.table1 import default_case

    with pytest.raises(CaseError, match=r"boundaries\.top.*only for 2D"):
        default_case(["boundaries.top='wall'"])


def test_gauges_read_their_cell_and_tracers_move_with_the_material(tmp_path):
    """A fixed gauge reads the state of the cell holding it; a tracer in a uniform stream at
    (30, -20) m/s moves by that velocity times t; gauges.csv holds both from step 0."""
    case = _plane_case(problem={
        "type": "grid2d", "geometry": "planar", "x": [0, 1], "y": [0, 1], "cells": [10, 10], "time": "2 ms",
        "motion": "euler",
        "regions": [{"x": [-9, 9], "y": [-9, 9], "material": "table1", "density": 1100.0, "velocity": 30.0,
                     "tangential_velocity": -20.0}]},
        boundaries={s: "transmitting" for s in ("left", "right", "bottom", "top")},
        output={"gauges": [{"name": "fixed", "position": 0.55, "y": 0.35},
                           {"name": "tracer", "position": 0.25, "y": 0.75, "lagrangian": True}]})
    res = run_case(load_case(case), tmp_path, progress=False, figure=False)
    g = read_history(tmp_path / "gauges.csv")
    assert g["step"][0] == 0 and g["step"][-1] == res.step and len(g["t"]) == res.step + 1
    sim = res.simulation
    assert g["fixed.rho"][-1] == sim.W[5, 3, 0] and g["fixed.u_x"][-1] == sim.W[5, 3, 1]
    assert g["fixed.p"][-1] == pytest.approx(TABLE1.pressure(1100.0), rel=1e-12)
    t = g["t"][-1]
    assert g["tracer.x"][-1] == pytest.approx(0.25 + 30.0 * t, rel=1e-12)
    assert g["tracer.y"][-1] == pytest.approx(0.75 - 20.0 * t, rel=1e-12)


@pytest.mark.parametrize("gauge,path,words", [
    ("{name = 'a', position = 0.1}", "output.gauges[0].y", "needs its y"),
])
def test_a_2d_gauge_needs_its_y(gauge, path, words):
    with pytest.raises(CaseError) as exc:
        load_case(PLATE, [f"output.gauges=[{gauge}]"])
    assert path in str(exc.value) and words in str(exc.value)


def test_a_1d_gauge_takes_no_y():
    from soilshock.problems.table1 import default_case

    with pytest.raises(CaseError, match=r"output\.gauges\[0\]\.y.*only for 2D"):
        default_case(["output.gauges=[{name = 'a', position = '0.1 m', y = '0.2 m'}]"])


def test_threads_come_from_the_case_or_the_command_line_and_bad_ones_name_the_field(tmp_path, capsys):
    from soilshock.cli import main
    from soilshock.io.case import CaseError, load_case
    from soilshock.problems.registry import simulation_from_case

    plate = ROOT / "examples" / "plate" / "plate_on_sand.toml"
    assert simulation_from_case(load_case(plate, ["solver.threads=1"])).threads == 1
    with pytest.raises(CaseError, match="solver.threads"):
        load_case(plate, ["solver.threads=0"])
    quick = ["--set", "problem.cells=[31,40]", "--set", 'problem.time="2 us"', "--set", "output.times=[]"]
    assert main(["run", str(plate), "--out", str(tmp_path / "a"), "--quiet", "--threads", "1"] + quick) == 0
    from soilshock.solver.core import threads as T

    assert T._override is None, "--threads must not outlive its command (main runs again in the same process)"
    assert main(["run", str(plate), "--out", str(tmp_path / "b"), "--quiet", "--threads", "0"] + quick) == 2
    assert "--threads must be at least 1" in capsys.readouterr().err
