"""Ground-shock tables: a spherical charge in sand, checked against the gauges computed independently."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

import soilshock
from soilshock.cli import main
from soilshock.groundshock import GroundShockError, gauge_ground_shock, ground_shock, range_gauges

ROOT = Path(__file__).resolve().parents[2]
SPHERE = ROOT / "examples" / "explosion" / "sand_sphere.toml"
RANGES = [0.2, 0.3, 0.5, 0.8]
TINY = ["problem.layers.0.cells=8", "problem.layers.1.cells=150", "problem.time='1.5 ms'", "output.times=[]",
        "output.gauges=" + json.dumps(range_gauges(RANGES)).replace('"name":', "name =").replace(
            '"position":', "position =")]


@pytest.fixture(scope="module")
def sphere(tmp_path_factory):
    out = tmp_path_factory.mktemp("gs") / "sphere"
    soilshock.run(SPHERE, out=out, set=TINY, figure=False)
    return out


def _gauges(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(line for line in fh if not line.startswith("#")))
    return {n: np.array([float(r[k]) for r in rows[1:]]) for k, n in enumerate(rows[0])}


def _by_hand(t, s, u, fraction):
    """The same quantities, computed another way: a loop over the samples and a dense integral."""
    peak = max(s)
    level = fraction * peak
    k = next(i for i in range(len(s)) if s[i] >= level)
    ta = t[k - 1] + (level - s[k - 1]) * (t[k] - t[k - 1]) / (s[k] - s[k - 1])
    kp = int(np.argmax(s))
    ended = [i for i in range(kp, len(s)) if s[i] <= 0]
    if ended:
        e = ended[0]
        te = t[e - 1] + (0 - s[e - 1]) * (t[e] - t[e - 1]) / (s[e] - s[e - 1])
    else:
        te = t[-1]
    dense = np.linspace(ta, te, 400_001)
    values = np.interp(dense, t, s)
    impulse = float(np.sum(0.5 * (values[1:] + values[:-1]) * np.diff(dense)))
    return {"peak_radial_stress": peak, "peak_particle_velocity": max(u), "arrival_time": ta,
            "positive_phase_duration": te - ta, "impulse": impulse, "positive_phase_ended": int(bool(ended))}


def test_the_table_agrees_with_the_gauges_computed_independently(sphere):
    ds = soilshock.report(sphere)
    cols = _gauges(sphere / "gauges.csv")
    assert list(ds.gauge.values) == ["r200mm", "r300mm", "r500mm", "r800mm"]
    np.testing.assert_array_equal(ds.range.values, RANGES)
    for k, name in enumerate(ds.gauge.values):
        s = -(cols[f"{name}.sigma"] - cols[f"{name}.sigma"][0])
        ref = _by_hand(cols["t"], s, cols[f"{name}.u"], 0.05)
        for key in ("peak_radial_stress", "peak_particle_velocity", "positive_phase_ended"):
            assert ds[key].values[k] == ref[key], (name, key)
        for key in ("arrival_time", "positive_phase_duration"):
            assert ds[key].values[k] == pytest.approx(ref[key], rel=1e-12), (name, key)
        assert ds.impulse.values[k] == pytest.approx(ref["impulse"], rel=1e-6), name
    # the wave weakens with range, arrives later; at 0.3 m its positive phase ends in the run, while
    # at 0.2 m, two charge radii from the centre, the soil stays compressed by the products' pressure
    # to the end (the soil beside the cavity carries its stress: issue 15)
    assert np.all(np.diff(ds.peak_radial_stress.values) < 0) and np.all(np.diff(ds.arrival_time.values) > 0)
    assert ds.positive_phase_ended.values[1] == 1 and ds.peak_radial_stress.values[0] > 100e6
    assert ds.positive_phase_ended.values[0] == 0 and cols["r200mm.sigma"][-1] < cols["r200mm.sigma"][0]
    assert ds.peak_radial_stress.attrs["units"] == "Pa" and ds.impulse.attrs["units"] == "Pa s"


def test_scaled_range_uses_the_charge_mass_of_the_case(sphere):
    ds = soilshock.report(sphere)
    case = soilshock.load_case(json.loads(ds.attrs["case"]))
    layer = case.problem.layers[0]
    mass = 4.0 / 3.0 * math.pi * layer.outer ** 3 * layer.density    # 0.1 m of TNT at 1.6 g/cm^3: 6.70 kg
    assert ds.attrs["charge_mass"] == pytest.approx(mass, rel=1e-12) and mass == pytest.approx(6.702, rel=1e-3)
    assert ds.attrs["tnt_equivalence"] == 1.0 and "TNT preset" in ds.attrs["tnt_note"]
    np.testing.assert_allclose(ds.scaled_range.values, np.array(RANGES) / mass ** (1 / 3), rtol=1e-12)
    assert ds.scaled_range.attrs["units"] == "m/kg^(1/3)"
    heavier = soilshock.report(sphere, tnt_equivalence=1.25)
    np.testing.assert_allclose(heavier.scaled_range.values, np.array(RANGES) / (1.25 * mass) ** (1 / 3), rtol=1e-12)
    assert "as given" in heavier.attrs["tnt_note"]


def test_the_report_command_writes_the_table_csv_netcdf_and_plot(sphere, tmp_path, capsys):
    assert main(["report", str(sphere), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "W = 6.702 kg TNT" in out and "r800mm" in out
    text = (tmp_path / "ground_shock.csv").read_text().splitlines()
    assert text[1] == f"# soilshock_version: {soilshock.__version__}" and any(t.startswith("# case: {") for t in text)
    rows = list(csv.reader(t for t in text if not t.startswith("#")))
    assert rows[0][:3] == ["gauge", "range [m]", "scaled range [m/kg^(1/3)]"] and len(rows) == 5
    import xarray as xr

    xr.testing.assert_identical(xr.load_dataset(tmp_path / "ground_shock.nc", engine="h5netcdf"),
                                soilshock.report(sphere))
    assert (tmp_path / "ground_shock.png").stat().st_size > 20_000


def test_a_cylindrical_charge_scales_by_its_mass_per_metre(tmp_path):
    sets = TINY + ["problem.geometry=cylindrical", "problem.time='0.5 ms'"]
    soilshock.run(SPHERE, out=tmp_path, set=sets, figure=False)
    ds = soilshock.report(tmp_path)
    per_metre = math.pi * 0.1 ** 2 * 1600.0
    assert ds.attrs["charge_mass"] == pytest.approx(per_metre, rel=1e-12) and ds.attrs["charge_mass_units"] == "kg/m"
    np.testing.assert_allclose(ds.scaled_range.values, np.array(RANGES) / per_metre ** 0.5, rtol=1e-12)


def test_a_2d_charge_is_found_in_the_grid_and_its_ranges_from_its_centroid(tmp_path):
    """A cylinder of TNT (radius 20 mm, 40 mm long, centred at x = 0) on the axis of sand, axisymmetric."""
    case = f"""
title = "TNT cylinder in sand, axisymmetric"
[problem]
type = "grid2d"
geometry = "axisymmetric"
x = ["-100 mm", "100 mm"]
y = ["0 mm", "100 mm"]
cells = [20, 10]
time = "15 us"
[[problem.regions]]
x = ["-20 mm", "20 mm"]
y = ["0 mm", "20 mm"]
material = "tnt-products"
density = "1600 kg/m^3"
[[problem.regions]]
x = ["-1 m", "1 m"]
y = ["0 m", "1 m"]
material = "sand"
density = "1760 kg/m^3"
[boundaries]
left = "transmitting"
right = "transmitting"
top = "transmitting"
[[output.gauges]]
name = "axial"
position = "50 mm"
y = "5 mm"
[[output.gauges]]
name = "radial"
position = "5 mm"
y = "55 mm"
"""
    soilshock.run(case, out=tmp_path, figure=False)
    ds = soilshock.report(tmp_path)
    assert ds.attrs["charge_mass"] == pytest.approx(math.pi * 0.02 ** 2 * 0.04 * 1600.0, rel=1e-9)
    assert ds.attrs["geometry"] == "axisymmetric" and ds.attrs["charge_materials"] == "tnt-products"
    np.testing.assert_allclose(ds.attrs["charge_centre"], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(ds.range.sel(gauge="axial"), math.hypot(0.05, 0.005), rtol=1e-12)
    assert np.all(ds.arrived.values == 1) and np.all(ds.peak_radial_stress.values > 1e6)


def test_what_is_not_an_explosion_is_an_error_that_says_so(tmp_path, capsys):
    soilshock.run(None, out=tmp_path / "t1", set=["solver.cells=40"], figure=False)
    with pytest.raises(GroundShockError, match="not an explosion"):
        ground_shock(tmp_path / "t1")
    soilshock.run(SPHERE, out=tmp_path / "nogauges", set=TINY[:3] + ["output.gauges=[]", "problem.time='0.1 ms'"],
                  figure=False)
    assert main(["report", str(tmp_path / "nogauges")]) == 2
    err = capsys.readouterr().err
    assert "no gauges.csv" in err and "output.gauges" in err and "Traceback" not in err
    assert main(["report", str(tmp_path / "t1"), "--arrival-fraction", "1.5"]) == 2
    assert "between 0 and 1" in capsys.readouterr().err


def test_one_gauge_by_hand():
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    s = np.array([0.0, 0.0, 10.0, 4.0, -2.0, -1.0])
    r = gauge_ground_shock(t, s, np.array([0, 0, 3.0, 1.0, 0, 0]), arrival_fraction=0.1)
    assert r["peak_radial_stress"] == 10.0 and r["peak_particle_velocity"] == 3.0 and r["time_of_peak"] == 2.0
    assert r["arrival_time"] == pytest.approx(1.1)                      # 1 of 10 between t = 1 and 2
    assert r["positive_phase_duration"] == pytest.approx(3 + 2 / 3 - 1.1)  # zero between t = 3 and 4
    # trapezoids (1.1, 1) (2, 10) (3, 4) (3.667, 0)
    assert r["impulse"] == pytest.approx(0.5 * 11 * 0.9 + 0.5 * 14 * 1.0 + 0.5 * 4 * (2 / 3))
    assert r["positive_phase_ended"] == 1 and r["arrived"] == 1
    quiet = gauge_ground_shock(t, np.zeros(6), np.zeros(6))
    assert quiet["arrived"] == 0 and math.isnan(quiet["arrival_time"])
