"""soilshock.open: the outputs of 1D, grid2d and rod_impact runs as xarray, equal to the files; netCDF export."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr

import soilshock
from soilshock.cli import main
from soilshock.io.dataset import RunFolderError, read_gauges

ROOT = Path(__file__).resolve().parents[2]
PLATE = ROOT / "examples" / "plate" / "plate_on_sand.toml"
FIG4 = ROOT / "examples" / "rod_impact" / "fig4.toml"
TINY_PLATE = ["problem.cells=[12,16]", "problem.time='20 us'", "output.times=['10 us']"]
TINY_ROD = ["problem.cell='2 mm'", "problem.time='3 us'", "output.times=['1 us']",
            "output.gauges=[{name='ahead', position='5 mm', y='2 mm'}, "
            "{name='edge', position='3 mm', y='9 mm', lagrangian=true}]"]


def _csv_columns(path: Path) -> dict[str, np.ndarray]:
    """Columns of a CSV by header, read with the csv module (comment lines skipped)."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(line for line in fh if not line.startswith("#")))
    return {name: np.array([float(r[k]) for r in rows[1:]]) for k, name in enumerate(rows[0])}


@pytest.fixture(scope="module")
def run1d(tmp_path_factory):
    out = tmp_path_factory.mktemp("open") / "t1"
    res = soilshock.run(ROOT / "examples" / "riemann" / "table1.toml", out=out, set=["solver.cells=80"])
    return res, out


@pytest.fixture(scope="module")
def run_plate(tmp_path_factory):
    out = tmp_path_factory.mktemp("open") / "plate"
    soilshock.run(PLATE, out=out, set=TINY_PLATE, figure=False)
    return out


@pytest.fixture(scope="module")
def run_rod(tmp_path_factory):
    out = tmp_path_factory.mktemp("open") / "rod"
    soilshock.run(FIG4, out=out, set=TINY_ROD, figure=False)
    return out


def test_run_returns_a_result_that_opens(run1d):
    res, out = run1d
    assert isinstance(res, soilshock.Result)
    assert res.status == "completed" and res.out == out and res.t == pytest.approx(1e-3)
    assert res.case.solver.cells == 80 and "completed at" in res.summary()
    assert set(res.open().children) == {"snapshots", "reference", "gauges"}


def test_1d_snapshots_are_the_values_of_results_h5_with_units(run1d):
    _, out = run1d
    tree = soilshock.open(out)
    snaps = tree["snapshots"].to_dataset()
    with h5py.File(out / "results.h5", "r") as f:
        names = sorted(f["snapshots"], key=lambda n: f["snapshots"][n].attrs["time"])
        assert snaps.sizes == {"time": len(names), "cell": 80, "face": 81, "conserved": 5}
        for k, name in enumerate(names):
            g = f["snapshots"][name]
            assert snaps.time[k] == g.attrs["time"] and snaps.step[k] == g.attrs["step"]
            for q in ("x", "rho", "u", "p", "s", "sigma", "stt", "rf", "wf", "mid"):
                np.testing.assert_array_equal(snaps[q].isel(time=k).values, g[q][()])
            np.testing.assert_array_equal(snaps.rho_star.isel(time=k).values, g["W"][:, 5])
            np.testing.assert_array_equal(snaps.cons.isel(time=k).values, g["cons"][()])
            assert snaps[q].attrs["units"] == g[q].attrs["units"]
        case = json.loads(f["case"][()])
        ref = f["reference/exact"]
        np.testing.assert_array_equal(tree["reference"].sigma.values, ref["sigma"][()])
    assert snaps.sigma.attrs["units"] == "Pa" and "compression" in snaps.sigma.attrs["description"]
    assert snaps.x.attrs["units"] == "m" and snaps.time.attrs["units"] == "s"
    assert snaps.sigma.dims == ("time", "cell") and snaps.x.dims == ("time", "cell")
    assert json.loads(tree.attrs["case"]) == case == json.loads(snaps.attrs["case"])
    assert tree.attrs["status"] == "completed" and tree.attrs["soilshock_version"] == soilshock.__version__


def test_1d_gauges_are_the_csv_values(run1d):
    _, out = run1d
    g = soilshock.open(out)["gauges"].to_dataset()
    cols = _csv_columns(out / "gauges.csv")
    assert list(g.gauge.values) == ["left", "right", "contact"]
    np.testing.assert_array_equal(g.time.values, cols["t"])
    for name in ("left", "right", "contact"):
        for q in ("rho", "u", "p", "s", "sigma"):
            np.testing.assert_array_equal(g[q].sel(gauge=name).values, cols[f"{name}.{q}"])
    np.testing.assert_array_equal(g.x.sel(gauge="contact").values, cols["contact.x"])
    assert np.all(g.x.sel(gauge="left").values == -0.5)  # a fixed gauge stands where it is
    assert list(g.lagrangian.values) == [0, 0, 1] and list(g.position.values) == [-0.5, 0.5, 0.0]
    assert g.u.attrs["units"] == "m/s" and g.p.attrs["units"] == "Pa"


def test_a_gauges_csv_with_comment_lines_reads_the_same(run1d, tmp_path):
    _, out = run1d
    # the rows without the file's own commented header, then a header of other values
    text = "".join(ln for ln in (out / "gauges.csv").read_text().splitlines(True) if not ln.startswith("#"))
    case = json.loads(soilshock.open(out).attrs["case"])
    commented = tmp_path / "gauges.csv"
    commented.write_text(f"# title: a title\n# soilshock: 9.9\n# case: {json.dumps(case)}\n# status: completed\n"
                         + text)
    a, b = read_gauges(out / "gauges.csv", case=case), read_gauges(commented)
    xr.testing.assert_equal(a, b)
    assert b.attrs["soilshock_version"] == "9.9" and b.attrs["status"] == "completed"
    assert json.loads(b.attrs["case"]) == case


def test_grid2d_fields_history_and_gauges_are_the_files(run_plate):
    out = run_plate
    tree = soilshock.open(out)
    assert set(tree.children) == {"fields", "history", "gauges"}
    fields = tree["fields"].to_dataset()
    files = sorted(out.glob("fields_*.h5"))
    assert fields.sizes["time"] == len(files) == 3
    for k, path in enumerate(files):
        with h5py.File(path, "r") as h:
            assert fields.time[k] == h.attrs["time"]
            assert (fields.sizes["i"], fields.sizes["j"]) == h["cells/density"].shape
            np.testing.assert_array_equal(fields.x_node.isel(time=k).values, h["nodes/x"][()])
            np.testing.assert_array_equal(fields.y_node.isel(time=k).values, h["nodes/y"][()])
            for name in h["cells"]:
                np.testing.assert_array_equal(fields[name].isel(time=k).values, h["cells"][name][()])
                assert fields[name].attrs["units"] == (h["cells"][name].attrs["unit"] or "1")
            X = h["nodes/x"][()]
            np.testing.assert_allclose(fields.x.isel(time=k).values[3, 4], X[3:5, 4:6].mean(), rtol=1e-14)
    assert fields.pressure.dims == ("time", "i", "j") and fields.pressure.attrs["units"] == "Pa"
    assert fields.attrs["geometry"] == "axisymmetric"
    hist = tree["history"].to_dataset()
    cols = _csv_columns(out / "history.csv")
    np.testing.assert_array_equal(hist.time.values, cols["t [s]"])
    np.testing.assert_array_equal(hist.force_right.values, cols["force right [N]"])
    np.testing.assert_array_equal(hist.momentum_x.values, cols["momentum x [kg m/s]"])
    assert hist.force_right.attrs["units"] == "N" and hist.mass.attrs["units"] == "kg"
    assert hist.attrs["status"] == tree.attrs["status"] == "completed"
    g = tree["gauges"].to_dataset()
    gcols = _csv_columns(out / "gauges.csv")
    for q in ("rho", "u_x", "u_y", "p", "sigma_xx", "sigma_yy", "sigma_xy"):
        np.testing.assert_array_equal(g[q].sel(gauge="mid").values, gcols[f"mid.{q}"])
    np.testing.assert_array_equal(g.y.sel(gauge="edge").values, gcols["edge.y"])
    assert g.position_x.sel(gauge="mid") == pytest.approx(0.025) and g.position_y.sel(gauge="mid") == 0.001
    assert json.loads(tree.attrs["case"])["problem"]["type"] == "grid2d"


def test_rod_impact_history_and_fields_are_the_files(run_rod):
    out = run_rod
    tree = soilshock.open(out)
    hist = tree["history"].to_dataset()
    cols = _csv_columns(out / "forces.csv")
    np.testing.assert_array_equal(hist.contact_force.values, cols["contact force [N]"])
    np.testing.assert_array_equal(hist.penetration.values, cols["penetration [m]"])
    assert hist.contact_force.attrs["units"] == "N" and hist.penetration.attrs["units"] == "m"
    assert hist.attrs["status"] == "completed" and float(hist.attrs["velocity"]) == 200.0
    fields = tree["fields"].to_dataset()
    with h5py.File(out / "fields_0001.h5", "r") as h:
        np.testing.assert_array_equal(fields.density.isel(time=1).values, h["cells/density"][()])
        assert tree.attrs["materials"] == ",".join(x.decode() if isinstance(x, bytes) else x
                                                   for x in h.attrs["materials"])
    assert set(fields.material.values.ravel()) <= {-1, 0, 1}
    g = tree["gauges"].to_dataset()
    assert list(g.lagrangian.values) == [0, 1] and g.sizes["time"] == len(_csv_columns(out / "gauges.csv")["t"])


@pytest.mark.parametrize("which", ["run1d", "run_plate", "run_rod"])
def test_the_netcdf_export_reopens_equal(which, request, tmp_path, capsys):
    out = request.getfixturevalue(which)
    out = out[1] if isinstance(out, tuple) else out
    nc = tmp_path / "run.nc"
    assert main(["export", str(out), "--netcdf", str(nc)]) == 0
    assert "wrote" in capsys.readouterr().out
    xr.testing.assert_identical(soilshock.open(nc), soilshock.open(out))
    with xr.open_datatree(nc, engine="h5netcdf") as other:  # a plain xarray reader sees the same
        assert set(other.children) == set(soilshock.open(out).children)


def test_open_and_export_of_something_else_say_what_is_missing(tmp_path, capsys):
    with pytest.raises(RunFolderError, match="holds no run's output"):
        soilshock.open(tmp_path)
    with pytest.raises(RunFolderError, match="no such file or folder"):
        soilshock.open(tmp_path / "nothing")
    assert main(["export", str(tmp_path), "--netcdf", str(tmp_path / "x.nc")]) == 2
    assert "holds no run's output" in capsys.readouterr().err
    assert main(["export", str(tmp_path)]) == 2
    assert "--netcdf" in capsys.readouterr().err


def test_import_soilshock_stays_light():
    code = ("import sys, soilshock; heavy = [m for m in ('numpy', 'numba', 'xarray', 'h5py') if m in sys.modules];"
            "print(heavy); assert callable(soilshock.run) and callable(soilshock.open)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
