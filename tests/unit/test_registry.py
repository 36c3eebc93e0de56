"""The registry of problem types: a new type is one module, and load_case, validate and run_case take it.

The module below (``pulse``: a bar of one material moving against a wall) is
written into a temporary folder, outside the package.  Once that folder is
one of the folders of ``soilshock.problems`` (as a new file of the package
would be), ``problem.type = "pulse"`` finds it by name; a module anywhere
else joins with ``registry.register``.  Nothing of soilshock is edited.
"""

from __future__ import annotations

import importlib.util
import sys
import textwrap

import h5py
import numpy as np
import pytest

import soilshock.problems
from soilshock.cli import main
from soilshock.io import schema_doc
from soilshock.io.case import CaseError, case_to_dict, load_case
from soilshock.io.gauges import read_gauges_csv
from soilshock.io.hdf5 import nearest_snapshot, read_meta
from soilshock.problems import registry
from soilshock.runner import restart, run_case

PULSE = textwrap.dedent('''
    """Problem type ``pulse``: a bar of one material, moving at ``velocity`` against a wall at its right end."""

    from typing import Literal

    from pydantic import Field

    from soilshock.io.sections import Length, MaterialRef, Section, Time, Velocity, err
    from soilshock.problems.common import simulation_1d
    from soilshock.problems.registry import ProblemType
    from soilshock.runner.trackers import Tracker


    class PulseProblem(Section):
        """A bar at rest density moving at ``velocity`` toward the wall at its right end."""

        type: Literal["pulse"] = Field(..., description="problem type")
        material: MaterialRef = Field("table1", description="material of the bar")
        length: Length = Field(1.0, gt=0, description="length of the bar")
        velocity: Velocity = Field(..., description="velocity of the bar (toward the wall: > 0)")
        time: Time = Field(..., gt=0, description="end time of the run")


    def check(case, errors):
        case.resolve_material(case.problem.material, ("problem", "material"), errors)
        if case.boundaries.right.kind != "wall":
            errors.append(err(("boundaries", "right"), "the bar strikes a wall: kind = 'wall'",
                              case.boundaries.right.kind))


    def build(case):
        from soilshock.riemann import SideState
        from soilshock.solver import Block, Region

        prob = case.problem
        mat = case.material_at(prob.material, ("problem", "material"))
        state = SideState(mat.reference_density, u=prob.velocity)
        return simulation_1d(case, [Block(mat, 0.0, prob.length, case.solver.cells,
                                          [Region(0.0, prob.length, state)])], "planar")


    class StepCount(Tracker):
        """steps.txt: how many steps the run took (an output of this problem type alone)."""

        patterns = ("steps.txt",)

        def start(self, run):
            self.out = run.out

        def resume(self, run, state):
            self.out = run.out

        def finish(self, run, end):
            path = self.out / "steps.txt"
            path.write_text(f"{run.sim.step}\\n")
            self.paths["steps"] = path


    def outputs(case):
        from soilshock.io.gauges import Sampler1D
        from soilshock.runner.trackers import Gauges, ResultsSnapshots

        return [ResultsSnapshots(), Gauges(Sampler1D()), StepCount()]


    PROBLEM_TYPE = ProblemType(name="pulse", schema=PulseProblem, dimension=1, build=build, outputs=outputs,
                               check=check)
''')

CASE = {"title": "A bar against a wall",
        "problem": {"type": "pulse", "velocity": "20 m/s", "time": "0.3 ms"},
        "solver": {"cells": 60},
        "boundaries": {"left": "free", "right": "wall"},
        "output": {"times": ["0.1 ms"], "gauges": [{"name": "wall", "position": "0.99 m"}]}}


@pytest.fixture
def pulse_in_the_package_folder(tmp_path, monkeypatch):
    """``pulse.py`` in a folder of soilshock.problems, as a new module of the package would be."""
    folder = tmp_path / "more_problems"
    folder.mkdir()
    (folder / "pulse.py").write_text(PULSE)
    monkeypatch.setattr(soilshock.problems, "__path__", [*soilshock.problems.__path__, str(folder)])
    registry.forget_discovered()
    yield
    sys.modules.pop("soilshock.problems.pulse", None)
    registry.forget_discovered()


CASE_TOML = """
title = "A bar against a wall"
[problem]
type = "pulse"
velocity = "20 m/s"
time = "0.3 ms"
[solver]
cells = 60
[boundaries]
left = "free"
right = "wall"
[output]
times = ["0.1 ms"]
[[output.gauges]]
name = "wall"
position = "0.99 m"
"""


def test_a_problem_type_from_its_module_alone_loads_validates_and_runs(pulse_in_the_package_folder, tmp_path,
                                                                      capsys):
    case = load_case(CASE)
    assert type(case.problem).__name__ == "PulseProblem" and case.problem.velocity == 20.0
    assert "pulse" in registry.problem_types()
    # its part of the resolved case, and a resolved case loads again
    resolved = case_to_dict(case)
    assert resolved["problem"]["type"] == "pulse" and load_case(resolved) == case
    # soilshock validate takes it, and names its fields
    path = tmp_path / "pulse.toml"
    path.write_text(CASE_TOML)
    assert load_case(path) == case
    assert main(["validate", str(path)]) == 0
    assert main(["validate", str(path), "--set", "problem.velocity='3 MPa'"]) == 2
    assert main(["validate", str(path), "--set", "boundaries.right='free'"]) == 2
    assert main(["validate", str(path), "--set", "problem.lenght=2"]) == 2
    err = capsys.readouterr().err
    assert "problem.velocity" in err and "boundaries.right: the bar strikes a wall" in err
    assert "problem.lenght: unknown key (did you mean 'length'?)" in err and "Traceback" not in err

    # run_case: the controller writes its outputs (results.h5, gauges.csv, and its own steps.txt)
    res = run_case(case, tmp_path / "out", progress=False)
    assert res.completed and res.t == pytest.approx(3e-4, rel=1e-14)
    assert list(res.paths) == ["results", "gauges", "steps"]
    assert (tmp_path / "out" / "steps.txt").read_text() == f"{res.step}\n"
    assert read_meta(tmp_path / "out")["problem"] == "pulse" and res.snapshot_times == [1e-4, 3e-4]
    # the physics: the wall stops the bar's end and compresses it; its free end has not heard of it yet
    last = nearest_snapshot(tmp_path / "out")
    assert abs(last.profile["u"][-1]) < 1.0 and last.profile["u"][0] == pytest.approx(20.0)
    assert last.profile["p"][-1] > 1e6
    g = read_gauges_csv(tmp_path / "out" / "gauges.csv")
    assert g["step"][0] == 0 and g["step"][-1] == res.step and g["wall.p"][-1] > 1e6

    # and the CLI runs and restarts it through the same controller
    out = tmp_path / "cli"
    assert main(["run", str(path), "--out", str(out), "--quiet", "--stop-after", "10"]) == 0
    assert main(["restart", str(out), "--quiet"]) == 0
    with h5py.File(out / "results.h5") as fa, h5py.File(tmp_path / "out" / "results.h5") as fb:
        for name in fb["snapshots"]:
            assert np.array_equal(fa["snapshots"][name]["W"][...], fb["snapshots"][name]["W"][...])


def test_a_problem_type_registered_from_any_module(tmp_path):
    spec = importlib.util.spec_from_file_location("my_pulse", tmp_path / "my_pulse.py")
    (tmp_path / "my_pulse.py").write_text(PULSE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    with pytest.raises(CaseError, match="unknown problem type; allowed: riemann, layers, rod_impact, grid2d"):
        load_case(CASE)
    registry.register(module.PROBLEM_TYPE)
    try:
        res = run_case(load_case(CASE), tmp_path / "out", progress=False, stop_after_steps=5)
        assert res.status == "stopped" and (tmp_path / "out" / "checkpoint.h5").is_file()
        again = restart(tmp_path / "out", progress=False)
        assert again.completed and again.restarted_from == 5
        assert '## `[problem]` with `type = "pulse"`' in schema_doc.render()
        with pytest.raises(ValueError, match="defined twice"):
            registry.register(registry.ProblemType(name="pulse", schema=module.PulseProblem, dimension=1,
                                                   build=module.build, outputs=module.outputs))
    finally:
        registry.unregister("pulse")
    assert "pulse" not in registry.problem_types()


def test_a_problem_type_must_declare_its_type_and_time():
    from soilshock.io.sections import Section

    class NoTime(Section):
        type: str = "x"

    with pytest.raises(TypeError, match="needs a 'time' field"):
        registry.ProblemType(name="x", schema=NoTime, dimension=1, build=print, outputs=list)
    with pytest.raises(ValueError, match="dimension must be 1 or 2"):
        registry.ProblemType(name="x", schema=registry.problem_type("riemann").schema, dimension=3, build=print,
                             outputs=list)


def test_the_built_in_types_and_their_dimensions():
    types = registry.problem_types()
    assert list(types) == ["riemann", "layers", "rod_impact", "grid2d"]
    assert {n: t.dimension for n, t in types.items()} == {"riemann": 1, "layers": 1, "rod_impact": 2, "grid2d": 2}
    assert registry.find("no_such_type") is None and registry.find(3) is None
    with pytest.raises(KeyError, match="there are: riemann, layers"):
        registry.problem_type("no_such_type")
