"""Runs and their outputs: `soilshock run | restart | export | plot`, results.h5, gauges, checkpoints."""

from __future__ import annotations

import json
import os
import sys

import h5py
import numpy as np
import pytest

from soilshock.cli import _load_run_case, main
from soilshock.io import checkpoint as ckpt_mod
from soilshock.io.case import load_case
from soilshock.io.checkpoint import read_checkpoint, write_checkpoint
from soilshock.io.gauges import GAUGE_QUANTITIES, read_gauges_csv
from soilshock.io.hdf5 import nearest_snapshot, read_case_dict, read_meta, read_snapshot, snapshot_index
from soilshock.io.profiles import PROFILE_COLUMNS, read_profile_csv
from soilshock.problems.registry import simulation_from_case
from soilshock.runner import restart, run_case, snapshot_plan

U_CONTACT = 70.804  # Table 1 plateau (seed-notes' corrected values)

#: a small Table 1 run with gauges in undisturbed regions, one on the plateau and a tracer on the contact
GAUGES = ('output.gauges=[{name = "far", position = "0.95 m"}, {name = "back", position = "-0.97 m"}, '
          '{name = "mid", position = "-0.2 m"}, {name = "contact", position = "0 m", lagrangian = true}]')
SMALL = ["solver.cells=150", GAUGES]


def small_case(*extra):
    return _load_run_case(None, SMALL + list(extra))


# ---------------------------------------------------------------------------------------------
# the default run
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("default") / "soilshock-out"
    assert main(["run", "--out", str(out), "--quiet"]) == 0
    return out


def test_default_run_writes_results_gauges_and_figure(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # the bar is drawn on a terminal only
    assert main(["run"]) == 0  # ./soilshock-out, progress bar and summary
    out = tmp_path / "soilshock-out"
    cap = capsys.readouterr()
    for name in ("results.h5", "gauges.csv", "profiles.png"):
        assert (out / name).is_file(), name
    assert (out / "profiles.png").stat().st_size > 10_000
    assert "cell-updates/s" in cap.out and "L1 error" in cap.out and "steps" in cap.out
    assert "step" in cap.err and "dt =" in cap.err  # the progress bar
    meta = read_meta(out)
    assert meta["status"] == "completed" and meta["scheme"] == "godunov" and meta["cells"] == 400
    last = nearest_snapshot(out)
    assert last.time == 1e-3 and len(last.profile["x"]) == 400
    with h5py.File(out / "results.h5") as f:
        ref = f["reference/exact"]
        # first order on 400 cells: the smeared waves give a few m/s and MPa of mean error, not more
        assert ref.attrs["l1_error_u"] < 3.0 and ref.attrs["l1_error_sigma"] < 2.0e6
        assert np.allclose(ref["x"][()], last.profile["x"])


def test_quiet_prints_nothing(tmp_path, capsys):
    assert main(["run", "--out", str(tmp_path), "--quiet", "--set", "solver.cells=100"]) == 0
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err == ""


def test_progress_bar_is_throttled(tmp_path, capsys):
    res = run_case(small_case("solver.cells=200"), tmp_path, progress=True, figure=False)
    err = capsys.readouterr().err
    frames = [f for f in err.replace("\n", "\r").split("\r") if "step" in f]
    assert res.steps > 100
    assert 1 <= len(frames) <= res.wall_time / 0.1 + 4


def test_default_run_is_self_describing(default_run):
    meta = read_meta(default_run)
    for key in ("soilshock_version", "geometry", "predictor", "scheme", "created", "title", "end_time"):
        assert key in meta, key
    assert meta["geometry"] == "planar" and meta["predictor"] == "nonlinear"
    stored = read_case_dict(default_run)
    case = _load_run_case(None, [])
    assert load_case(stored) == case  # the embedded case re-loads to the same case
    assert stored["solver"]["cells"] == 400 and len(stored["output"]["gauges"]) == 3
    with h5py.File(default_run / "results.h5") as f:
        assert json.loads(f["case"][()]) == stored
        missing = []
        f.visititems(lambda n, o: missing.append(n) if isinstance(o, h5py.Dataset) and n != "case"
                     and "units" not in o.attrs else None)
        assert not missing
        snap = f["snapshots/0000"]
        assert snap["p"].attrs["units"] == "Pa" and snap["x"].attrs["units"] == "m"
        assert snap["W"].attrs["units"].split(", ")[:2] == ["kg/m^3", "m/s"]
        assert snap["rf"].shape == (401,) and snap["W"].shape == (400, 6) and snap["cons"].shape == (400, 5)


def test_default_case_has_gauges_and_they_can_be_replaced():
    case = _load_run_case(None, [])
    assert [g.name for g in case.output.gauges] == ["left", "right", "contact"]
    case = _load_run_case(None, ['output.gauges=[{name = "g", position = 0.1}]'])
    assert [g.name for g in case.output.gauges] == ["g"]


# ---------------------------------------------------------------------------------------------
# snapshots, export, plot
# ---------------------------------------------------------------------------------------------
def test_snapshot_times_are_exactly_the_requested_ones(tmp_path):
    case = small_case("output.times=['0.1 ms', '0.35 ms', '0 ms']", "output.snapshots=4")
    assert snapshot_plan(case) == [0.0, 1e-4, 2.5e-4, 3.5e-4, 5e-4, 7.5e-4, 1e-3]
    res = run_case(case, tmp_path, progress=False, figure=False)
    index = snapshot_index(tmp_path)
    assert [t for _, t, _ in index] == [0.0, 1e-4, 2.5e-4, 3.5e-4, 5e-4, 7.5e-4, 1e-3]  # exact floats
    steps = [s for _, _, s in index]
    assert steps[0] == 0 and steps == sorted(steps) and steps[-1] == res.step
    assert res.t == 1e-3 and res.snapshot_times == [t for _, t, _ in index]
    first = read_snapshot(tmp_path, index[0][0])
    sim0 = simulation_from_case(case)
    assert np.array_equal(first.arrays["W"], sim0.W)  # t = 0 is the initial state
    assert np.array_equal(nearest_snapshot(tmp_path).arrays["W"], res.simulation.W)


def test_snapshot_times_outside_the_run_are_input_errors(capsys):
    assert main(["run", "--quiet", "--set", "output.times=['2 ms']"]) == 2
    err = capsys.readouterr().err
    assert "output.times" in err and "Traceback" not in err


def test_export_writes_the_nearest_snapshot_as_riemann_columns(tmp_path):
    run_case(small_case("output.snapshots=2"), tmp_path, progress=False, figure=False)
    csv = tmp_path / "half.csv"
    assert main(["export", str(tmp_path), "--time", "0.4ms", "--csv", str(csv), "--quiet"]) == 0
    cols = read_profile_csv(csv)
    assert list(cols) == list(PROFILE_COLUMNS)
    snap = nearest_snapshot(tmp_path, 4e-4)
    assert snap.time == 5e-4
    for c in PROFILE_COLUMNS:
        assert np.allclose(cols[c], snap.profile[c], rtol=1e-9, atol=1e-9 * np.abs(snap.profile[c]).max()), c
    # the .h5 file works as well as the folder; the default is the last snapshot
    assert main(["export", str(tmp_path / "results.h5"), "--csv", str(csv), "--quiet"]) == 0
    assert np.allclose(read_profile_csv(csv)["u"], nearest_snapshot(tmp_path).profile["u"], rtol=1e-9)
    assert main(["export", str(tmp_path / "nowhere"), "--csv", str(csv)]) == 2
    assert main(["export", str(tmp_path), "--time", "1 MPa", "--csv", str(csv)]) == 2


def test_plot_draws_snapshots_and_gauges(tmp_path):
    run_case(small_case("output.snapshots=3"), tmp_path, progress=False, figure=False)
    png = tmp_path / "all.png"
    assert main(["plot", str(tmp_path), "--out", str(png), "--quiet"]) == 0
    assert png.stat().st_size > 20_000
    assert main(["plot", str(tmp_path), "--time", "0.3 ms", "--quiet"]) == 0
    assert (tmp_path / "snapshots.png").stat().st_size > 20_000


# ---------------------------------------------------------------------------------------------
# gauges
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def gauged_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("gauged")
    res = run_case(small_case("output.snapshots=2"), out, progress=False, figure=False)
    return res, read_gauges_csv(out / "gauges.csv")


def test_gauge_csv_columns_and_rows(gauged_run):
    res, cols = gauged_run
    expected = ["t", "step"]
    for name, tracer in (("far", False), ("back", False), ("mid", False), ("contact", True)):
        expected += ([f"{name}.x"] if tracer else []) + [f"{name}.{q}" for q in GAUGE_QUANTITIES]
    assert list(cols) == expected
    assert np.array_equal(cols["step"], np.arange(res.step + 1))  # gauge_every = 1, step 0 included
    assert cols["t"][0] == 0.0 and cols["t"][-1] == 1e-3


def test_fixed_gauges_in_undisturbed_regions_keep_the_initial_state(gauged_run):
    _, cols = gauged_run
    # the elastic precursors reach |x| ~ 0.67 m at 1 ms; a first-order scheme lets a faint tail run
    # ahead (one cell per step at most), so "undisturbed" is: within 1e-3 of the jumps of Table 1
    assert cols["far.rho"][0] == 1000.0 and cols["far.sigma"][0] == 0.0
    assert np.all(np.abs(cols["far.rho"] - 1000.0) < 1e-3 * 360.0)
    assert np.all(np.abs(cols["far.u"]) < 1e-3 * U_CONTACT)
    assert np.all(np.abs(cols["far.p"]) < 1e-3 * 90e6) and np.all(np.abs(cols["far.sigma"]) < 1e-3 * 100e6)
    assert np.all(np.abs(cols["back.rho"] - 1360.0) < 1e-3 * 360.0)
    assert np.all(np.abs(cols["back.u"]) < 1e-3 * U_CONTACT)
    assert np.all(np.abs(cols["back.sigma"] + 100e6) < 1e-3 * 100e6)
    # a disturbed one is not: the plateau reaches x = -0.2 m
    assert abs(cols["mid.u"][-1] - U_CONTACT) < 0.02 * U_CONTACT


def test_tracer_moves_with_the_contact_velocity(gauged_run):
    _, cols = gauged_run
    t, x = cols["t"], cols["contact.x"]
    assert x[0] == 0.0 and np.all(np.diff(x) >= 0)
    half = t >= 0.5e-3
    v = np.polyfit(t[half], x[half], 1)[0]
    assert v == pytest.approx(U_CONTACT, rel=5e-3)
    assert x[-1] == pytest.approx(U_CONTACT * 1e-3, rel=2e-2)
    assert np.allclose(cols["contact.u"][half], U_CONTACT, rtol=5e-3)


# ---------------------------------------------------------------------------------------------
# checkpoints and restart
# ---------------------------------------------------------------------------------------------
class Killed(Exception):
    """Stands for a killed process (raised from a step callback)."""


def _killer(step):
    def cb(sim):
        if sim.step == step:
            raise Killed(f"killed at step {step}")
    return cb


def _same_outputs(a, b):
    ia, ib = snapshot_index(a), snapshot_index(b)
    assert ia == ib
    for name, _, _ in ia:
        sa, sb = read_snapshot(a, name), read_snapshot(b, name)
        for k in list(sa.profile) + list(sa.arrays):
            va = sa.profile.get(k, sa.arrays.get(k))
            vb = sb.profile.get(k, sb.arrays.get(k))
            assert np.array_equal(va, vb), (name, k)
    ga, gb = (a / "gauges.csv").read_bytes(), (b / "gauges.csv").read_bytes()
    # the '#' lines hold the resolved case, which differs where a test changes the checkpoint settings
    assert ga.split(b"\nt,", 1)[1] == gb.split(b"\nt,", 1)[1]
    if read_case_dict(a) == read_case_dict(b):
        assert ga == gb


#: Lagrangian faces: the face velocities of the last step matter for the next step's dt
RESTART = ["solver.motion='lagrange'", "output.snapshots=5", "output.gauge_every=3", "output.checkpoint_every_steps=20"]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole")
    case = small_case(*RESTART)
    return case, out, run_case(case, out, progress=False, figure=False)


def test_restart_after_a_kill_is_bit_identical(uninterrupted, tmp_path):
    case, whole, full = uninterrupted
    steps = [s for _, _, s in snapshot_index(whole)]
    # kill two steps after a snapshot that lies between two checkpoints: the snapshot and the gauge
    # rows after the checkpoint are in the files and must be dropped, then written again
    snap_step = next(s for s in steps if 2 <= s % 20 <= 17)
    kill = snap_step + 2
    with pytest.raises(Killed):
        run_case(case, tmp_path, progress=False, figure=False, callbacks=[_killer(kill)])
    ck = read_checkpoint(tmp_path)
    assert ck.step == 20 * (kill // 20) and not ck.complete
    # the killed run's output is readable, including the snapshot written after the checkpoint
    with h5py.File(tmp_path / "results.h5", "r") as f:
        assert f.attrs["status"] == "interrupted"
        assert max(int(g.attrs["step"]) for g in f["snapshots"].values()) == snap_step
    assert read_gauges_csv(tmp_path / "gauges.csv")["step"][-1] > ck.step

    # one step on: the snapshot after the checkpoint is gone until the run reaches it again
    part = restart(tmp_path, progress=False, stop_after_steps=1)
    assert part.status == "stopped" and part.step == ck.step + 1
    assert [s for _, _, s in snapshot_index(tmp_path)] == [s for s in steps if s <= ck.step]
    assert read_gauges_csv(tmp_path / "gauges.csv")["step"][-1] == ck.step + 1 - (ck.step + 1) % 3
    res = restart(tmp_path, progress=False, figure=False)
    assert res.restarted_from == ck.step + 1 and res.completed and res.step == full.step and res.t == full.t
    for k in ("rf", "wf", "W", "stt", "cons"):
        assert np.array_equal(getattr(res.simulation, k), getattr(full.simulation, k)), k
    _same_outputs(whole, tmp_path)
    assert read_meta(tmp_path)["restarts"] == 2 and read_meta(tmp_path)["status"] == "completed"
    # a second restart has nothing to do
    again = restart(tmp_path, progress=False)
    assert again.steps == 0 and again.completed


def test_stop_after_and_restart_from_the_command_line(uninterrupted, tmp_path, capsys):
    _, whole, _ = uninterrupted
    sets = []
    for s in SMALL + RESTART:
        sets += ["--set", s]
    assert main(["run", "--out", str(tmp_path), "--quiet", "--stop-after", "33"] + sets) == 0
    assert read_checkpoint(tmp_path).step == 33 and read_meta(tmp_path)["status"] == "stopped"
    assert main(["restart", str(tmp_path), "--quiet", "--stop-after", "30"]) == 0
    assert read_checkpoint(tmp_path).step == 63
    assert main(["restart", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "restarted from the checkpoint at step 63" in out
    _same_outputs(whole, tmp_path)


def test_wall_time_checkpoints_restart_bit_identical(uninterrupted, tmp_path):
    _, whole, full = uninterrupted
    timed = small_case(*RESTART[:-1], "output.checkpoint_every_seconds=1e-9")
    with pytest.raises(Killed):
        run_case(timed, tmp_path, progress=False, figure=False, callbacks=[_killer(51)])
    assert read_checkpoint(tmp_path).step == 51  # a checkpoint after every step
    res = restart(tmp_path, progress=False, figure=False)
    assert np.array_equal(res.simulation.W, full.simulation.W)
    assert np.array_equal(res.simulation.rf, full.simulation.rf)
    _same_outputs(whole, tmp_path)


def test_checkpoint_is_replaced_atomically(tmp_path, monkeypatch):
    case = small_case()
    sim = simulation_from_case(case)
    path = tmp_path / "checkpoint.h5"
    write_checkpoint(path, sim, case_text="{}", bookkeeping={"n": 1})
    sim.run(1e-4)

    def broken(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(ckpt_mod.os, "replace", broken)
    with pytest.raises(OSError):
        write_checkpoint(path, sim, case_text="{}", bookkeeping={"n": 2})
    old = read_checkpoint(path)
    assert old.step == 0 and old.bookkeeping == {"n": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["checkpoint.h5"]  # no temporary left behind


def test_restart_without_checkpoint_is_an_input_error(tmp_path, capsys):
    assert main(["restart", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "no checkpoint" in err and "Traceback" not in err


# ---------------------------------------------------------------------------------------------
# runs that go bad
# ---------------------------------------------------------------------------------------------
#: a shock-adiabat medium at rest, loaded at 0.5 ms by a pressure rising to 200 GPa on the left:
#: the first cell reaches the limit density of the adiabat
BLOW_UP = ["materials.medium={reference_density = 1000, eos = 'hugoniot', hugoniot_c0 = 1500, "
           "hugoniot_slope = 6}", "problem.left.stress=0", "problem.left.density=1000",
           "boundaries.left={kind = 'pressure', times = ['0.5 ms', '0.52 ms'], pressures = [0, '200 GPa']}",
           "output.times=['0.1 ms', '0.2 ms']", "solver.cells=100",
           'output.gauges=[{name = "g", position = "-0.5 m"}]']


def test_a_bad_run_exits_1_naming_cell_step_and_time(tmp_path, capsys):
    sets = []
    for s in BLOW_UP:
        sets += ["--set", s]
    assert main(["run", "--out", str(tmp_path), "--quiet"] + sets) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert "simulation failed" in err and "cell 0" in err and "step " in err and "t = " in err
    # the output written before the failure stays readable
    with h5py.File(tmp_path / "results.h5", "r") as f:
        assert f.attrs["status"] == "failed" and "cell 0" in f.attrs["message"]
        assert f.attrs["failure_index"] == 0 and f.attrs["failure_time"] > 5e-4
        failed_step = int(f.attrs["failure_step"])
        times = sorted(float(g.attrs["time"]) for g in f["snapshots"].values())
        assert times == [1e-4, 2e-4]
        for g in f["snapshots"].values():
            assert np.all(np.isfinite(g["sigma"][()])) and g["x"].shape == (100,)
    cols = read_gauges_csv(tmp_path / "gauges.csv")
    assert np.array_equal(cols["step"], np.arange(failed_step))  # every step before the bad one
    assert np.all(np.isfinite(cols["g.p"])) and cols["t"][-1] > 4.9e-4
    assert f"step {failed_step}" in err


def test_a_simulation_error_from_the_api_keeps_the_output(tmp_path):
    from soilshock.solver import SimulationError

    case = _load_run_case(None, BLOW_UP)
    sim = simulation_from_case(case)
    with pytest.raises(SimulationError) as info:
        run_case(case, tmp_path, progress=False, simulation=sim)
    assert info.value.index == 0 and info.value.step == sim.step
    assert len(snapshot_index(tmp_path)) == 2
    assert not (tmp_path / "profiles.png").exists()
    assert not os.path.exists(tmp_path / "checkpoint.h5")
