"""Sweeps: 2 x 2 tiny cases, one of which goes bad; local processes, in-process, a local Dask cluster; resume."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

import soilshock
from soilshock.cli import main
from soilshock.sweeps import CASE_MARKER, SweepInputError, plan_sweep, split_values

ROOT = Path(__file__).resolve().parents[2]

#: a shock-adiabat medium loaded on the left by a pressure rising at 0.5 ms (as tests/unit/test_runs.py):
#: with 200 GPa and an end after 0.5 ms the grid tangles; the other three cases complete
FIXED = ["materials.medium={reference_density = 1000, eos = 'hugoniot', hugoniot_c0 = 1500, hugoniot_slope = 6}",
         "problem.left.stress=0", "problem.left.density=1000",
         "boundaries.left={kind = 'pressure', times = ['0.5 ms', '0.52 ms'], pressures = [0, '200 GPa']}",
         "solver.cells=40", "output.times=[]", 'output.gauges=[{name = "g", position = "-0.5 m"}]']
SWEPT = ["boundaries.left.pressures=[0, '1 GPa'],[0, '200 GPa']", "problem.time=0.3ms,0.6ms"]
SETS = FIXED + SWEPT


def test_values_split_at_the_commas_outside_brackets_and_quotes():
    assert split_values("50,100, 200") == ["50", "100", "200"]
    assert split_values("[0, '1 GPa'],[0, '2 GPa']") == ["[0, '1 GPa']", "[0, '2 GPa']"]
    assert split_values("'a,b',{x = 1, y = 2}") == ["'a,b'", "{x = 1, y = 2}"]
    plan = plan_sweep(None, ["problem.time=1ms", "solver.cells=40,80", "solver.predictor=linearized,nonlinear"])
    assert [c.values for c in plan.cases] == [
        {"solver.cells": "40", "solver.predictor": "linearized"}, {"solver.cells": "40", "solver.predictor": "nonlinear"},
        {"solver.cells": "80", "solver.predictor": "linearized"}, {"solver.cells": "80", "solver.predictor": "nonlinear"}]
    assert plan.fixed == ["problem.time=1ms"] and plan.dims == {"solver.cells": "cells", "solver.predictor": "predictor"}
    assert plan.cases[3].si_values == {"solver.cells": 80, "solver.predictor": None}


@pytest.mark.parametrize("sets,words", [
    (["solver.cells=40,-3"], ["solver.cells=-3", "solver.cells", "greater than or equal to 2"]),
    (["solver.cells"], ["expected KEY.PATH=VALUE"]),
    (["solver.cells=40,,80"], ["an empty value"]),
    (["solver.cells=40,80", "solver.cells=10"], ["given twice"]),
])
def test_a_bad_sweep_is_an_input_error_before_anything_runs(sets, words, tmp_path):
    with pytest.raises(SweepInputError) as info:
        soilshock.sweep(None, sets, out=tmp_path / "sw")
    for w in words:
        assert w in str(info.value)
    assert not (tmp_path / "sw").exists()


def test_an_unknown_scalar_names_the_allowed_ones(tmp_path, capsys):
    assert main(["sweep", "--out", str(tmp_path), "--set", "solver.cells=40,80", "--scalar", "peak_force"]) == 2
    err = capsys.readouterr().err
    assert "peak_force: not given by these cases" in err and "peak_p_left" in err and "Traceback" not in err


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "local"
    ds = soilshock.sweep(None, SETS, out=out, workers=2)
    return ds, out


def _failed(ds):
    return ds.status.sel(time=6e-4).isel(pressures=1)


def test_a_failing_case_is_reported_and_the_others_finish(local_sweep):
    ds, out = local_sweep
    assert dict(ds.sizes) == {"pressures": 2, "time": 2}
    assert list(ds.time.values) == [3e-4, 6e-4] and ds.time.attrs["key"] == "problem.time"
    assert list(ds.pressures.values) == ["[0, '1 GPa']", "[0, '200 GPa']"]  # not a number: as given
    status = ds.status.values
    assert sorted(status.ravel().tolist()) == ["completed"] * 3 + ["failed"]
    assert _failed(ds) == "failed"
    assert "simulation failed" in str(ds.message.sel(time=6e-4).isel(pressures=1).values)
    assert np.isnan(ds.peak_p_g.sel(time=6e-4).isel(pressures=1))
    done = ds.peak_p_g.where(ds.status == "completed")
    assert int(np.isfinite(done.values).sum()) == 3
    assert ds.end_time.sel(time=3e-4).isel(pressures=0) == pytest.approx(3e-4)
    assert ds.peak_p_g.attrs["units"] == "Pa"
    rows = (out / "summary.csv").read_text().splitlines()
    assert rows[0] == f"# soilshock_version: {soilshock.__version__}" and any(r.startswith("# case: ") for r in rows)
    table = [r for r in rows if not r.startswith("#")]
    assert table[0].startswith("boundaries.left.pressures,problem.time,status,folder,peak_p_g [Pa]")
    assert len(table) == 5 and sum(",failed," in r for r in table) == 1
    assert (out / "summary.png").stat().st_size > 10_000
    import xarray as xr

    xr.testing.assert_identical(xr.load_dataset(out / "summary.nc", engine="h5netcdf"), ds)


def test_the_cases_equal_the_same_runs_done_one_by_one(local_sweep, tmp_path):
    ds, out = local_sweep
    plan = plan_sweep(None, SETS)
    for sc in plan.cases:
        folder = out / sc.folder
        record = json.loads((folder / CASE_MARKER).read_text())
        assert record["overrides"] == sc.overrides
        if record["status"] == "failed":
            with pytest.raises(soilshock.api._simulation_error()):
                soilshock.run(None, out=tmp_path / sc.folder, set=sc.overrides, figure=False)
            continue
        alone = soilshock.run(None, out=tmp_path / sc.folder, set=sc.overrides, figure=False)
        assert alone.status == "completed"
        assert (folder / "gauges.csv").read_bytes() == (tmp_path / sc.folder / "gauges.csv").read_bytes()
        with h5py.File(folder / "results.h5", "r") as a, h5py.File(tmp_path / sc.folder / "results.h5", "r") as b:
            for name in a["snapshots"]:
                for q in a["snapshots"][name]:
                    np.testing.assert_array_equal(a["snapshots"][name][q][()], b["snapshots"][name][q][()])
        assert (folder / "run.log").is_file()


def test_an_interrupted_sweep_resumes_skipping_the_finished_cases(tmp_path):
    out = tmp_path / "sw"
    seen = []

    def stop_after_two(record):
        seen.append(record["status"])
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        soilshock.sweep(None, SETS, out=out, workers=1, _on_case_done=stop_after_two)
    partial = (out / "summary.csv").read_text()  # the summary so far is written
    assert partial.count(",not run,") == 2 and partial.count(",completed,") == 2
    markers = sorted(out.glob(f"*/{CASE_MARKER}"))
    assert len(markers) == 2
    stamps = {p: p.stat().st_mtime_ns for p in markers}
    ds = soilshock.sweep(None, SETS, out=out, workers=1)
    assert int(ds.reused.sum()) == 2 and sorted(ds.status.values.ravel().tolist()) == ["completed"] * 3 + ["failed"]
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items())  # finished cases were not run again
    # a third time: everything is finished (the failed case too, unless retried)
    again = soilshock.sweep(None, SETS, out=out, workers=1)
    assert int(again.reused.sum()) == 4
    retried = soilshock.sweep(None, SETS, out=out, workers=1, retry_failed=True)
    assert int(retried.reused.sum()) == 3 and _failed(retried) == "failed"


def test_a_sweep_on_a_local_dask_cluster_gives_the_same_summary(local_sweep, tmp_path):
    distributed = pytest.importorskip("distributed")
    ds_local, _ = local_sweep
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        ds = soilshock.sweep(None, SETS, out=tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert (ds.status == ds_local.status).all()
    for name in ("peak_p_g", "peak_speed_g", "end_time"):
        np.testing.assert_array_equal(ds[name].values, ds_local[name].values)


def test_the_command_line_sweep_exits_1_when_a_case_failed(tmp_path, capsys):
    args = ["sweep", "--out", str(tmp_path / "sw"), "--workers", "1"]
    for s in SETS:
        args += ["--set", s]
    assert main(args) == 1
    captured = capsys.readouterr()
    assert "4 cases: 3 completed, 1 failed" in captured.out
    assert "failed in" in captured.err and "simulation failed" in captured.err and "Traceback" not in captured.err
    assert main(["sweep", "--out", str(tmp_path / "x"), "--set", "solver.cells=40,80", "--workers", "0"]) == 2
    assert "--workers must be at least 1" in capsys.readouterr().err


def test_the_late_mean_is_the_time_mean_over_the_second_half_of_a_history():
    """Known means: a line on uneven points (the trapezoidal rule is exact on it, the window's start
    interpolated between points), a ramp that stops at 0.6 t_end (piecewise linear with a kink at a
    point), a transient that is left out; NaN when there is no second half to average."""
    from soilshock.sweeps import late_mean

    rng = np.random.default_rng(7)
    t = np.sort(np.concatenate(([0.0, 1e-4], rng.uniform(0.0, 1e-4, 57))))
    assert late_mean(t, 3.0 + 2e4 * t) == pytest.approx(3.0 + 2e4 * 0.75e-4, rel=1e-12)
    # 10 -> 4 from 0.5 to 0.6 t_end, 4 after: mean (7 * 0.1 + 4 * 0.4) / 0.5
    s = np.linspace(0.0, 1.0, 11)
    ramp = np.where(s < 0.5, 10.0, np.where(s < 0.6, 10.0 - 60.0 * (s - 0.5), 4.0))
    assert late_mean(s, ramp) == pytest.approx((7.0 * 0.1 + 4.0 * 0.4) / 0.5, rel=1e-12)
    # a large first transient before t_end / 2 does not count
    spike = np.where(s < 0.3, 1e6, 5.0)
    assert late_mean(s, spike) == pytest.approx(5.0, rel=1e-12)
    assert np.isnan(late_mean([1.0], [2.0]))
    assert np.isnan(late_mean([0.6, 1.0], [2.0, 3.0]))  # the history starts after t_end / 2


def test_a_rod_impact_declares_the_peak_contact_force_after_the_release_from_its_edge():
    """The problem type's own scalar: the largest contact force after R / c_L of the rod (1.70 us for
    10 mm of steel), not the first decay's force before it."""
    import xarray as xr

    from soilshock.io.case import load_case
    from soilshock.problems.rod_impact import edge_release_time, scalars

    case = load_case(ROOT / "examples" / "rod_impact" / "sweep_velocity.toml")
    assert edge_release_time(case) == pytest.approx(0.010 / 5875.097, rel=1e-5)
    t = np.linspace(0.1e-6, 10e-6, 100)
    force = np.where(t < 1.6e-6, 100e3, 50e3) + 1e3 * np.exp(-((t - 4e-6) / 1e-6) ** 2)
    hist = xr.Dataset({"contact_force": ("time", force)}, coords={"time": t})
    declared = scalars(case)
    assert list(declared) == ["peak_contact_force_2d"] and declared["peak_contact_force_2d"].units == "N"
    assert declared["peak_contact_force_2d"].value(hist) == pytest.approx(51e3, rel=1e-6)


def test_a_sweep_of_the_rod_example_gives_its_scalars(tmp_path):
    """The rod's sweep case (docs/verification.md 8.6), tiny: the summary holds the late means and the
    problem's scalar, computed from each case's forces.csv; direct and inverse give the same first force."""
    from soilshock.problems.rod_impact import read_forces
    from soilshock.sweeps import late_mean

    case = ROOT / "examples" / "rod_impact" / "sweep_velocity.toml"
    ds = soilshock.sweep(case, ["problem.time=3us", "problem.rod_length=0.2", "problem.soil_depth=0.03",
                                "problem.velocity=100,300", "problem.inverse=false,true"],
                         out=tmp_path / "sw", workers=1, plot=False)
    assert (ds.status == "completed").all()
    assert list(ds.velocity.values) == [100.0, 300.0] and list(ds.inverse.values) == ["false", "true"]
    for v in (100.0, 300.0):
        for inverse in ("false", "true"):
            one = ds.sel(velocity=v, inverse=inverse)
            forces = read_forces(tmp_path / "sw" / str(one.folder.values) / "forces.csv")
            assert float(one.late_mean_contact_force) == late_mean(forces["t"], forces["contact"])
            assert float(one.peak_contact_force) == max(forces["contact"]) == forces["contact"][0]
            assert 0.5 * forces["contact"][0] < float(one.peak_contact_force_2d) < forces["contact"][0]
        pair = ds.sel(velocity=v)
        assert float(pair.peak_contact_force.sel(inverse="true")) == pytest.approx(
            float(pair.peak_contact_force.sel(inverse="false")), rel=1e-12)
