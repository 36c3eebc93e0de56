"""Every example runs (small grids, Agg backend)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from soilshock.io.case import load_case

ROOT = Path(__file__).resolve().parents[2]


def _module(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_case_file_validates():
    cases = sorted((ROOT / "examples").rglob("*.toml"))
    assert cases
    for path in cases:
        load_case(path)


def test_fig2_example_draws_the_four_methods(tmp_path, capsys):
    fig2 = _module(ROOT / "examples" / "riemann" / "fig2.py")
    assert fig2.main(["--cells", "100", "--out", str(tmp_path)]) == 0
    for q in ("p", "sigma", "u"):
        assert (tmp_path / f"fig2_{q}.png").stat().st_size > 10_000
    res = fig2.compute(100)
    assert set(res["profiles"]) == {"exact", "linearized", "nonlinear", "cross"}
    # the two predictors agree closely: the paper's point about the first-order scheme
    e = res["errors"]
    assert abs(e["linearized"]["u"] - e["nonlinear"]["u"]) < 0.05 * e["nonlinear"]["u"]
    assert all(np.isfinite(v) for m in e.values() for v in m.values())


def test_fig3_example_writes_its_figures(tmp_path, capsys):
    fig3 = _module(ROOT / "examples" / "explosion" / "fig3.py")
    assert fig3.main(["--scale", "0.2", "--time", "0.05ms", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "front at" in out and "linearized:" in out and "nonlinear:" in out
    for name in ("fig3a.png", "fig3b.png", "peak_pressure.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def test_material_command_shows_and_draws_the_sand(tmp_path, capsys):
    from soilshock.cli import main

    assert main(["material", "sand", "--plot", str(tmp_path / "sand.png")]) == 0
    out = capsys.readouterr().out
    assert "RECONSTRUCTION" in out and "a = 275.2" in out
    assert (tmp_path / "sand.png").stat().st_size > 20_000
    assert main(["material", "soil", "--case", str(ROOT / "examples" / "explosion" / "sand_sphere.toml")]) == 0
    assert main(["material", "no-such"]) == 2


def test_fig4_example_draws_the_contact_forces(tmp_path, capsys):
    fig4 = _module(ROOT / "examples" / "rod_impact" / "fig4.py")
    assert fig4.main(["--time", "1us", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "ratio 3.49" in out and "first force of the exact decay" in out
    assert (tmp_path / "fig4_contact_force.png").stat().st_size > 10_000
    for pred in ("nonlinear", "linearized"):
        rows = np.loadtxt(tmp_path / f"forces_{pred}.csv", delimiter=",", skiprows=1)
        assert rows.shape[1] == 4 and rows[-1, 0] > 0.9e-6
        assert (tmp_path / f"fields_{pred}.xmf").read_text().count("<Attribute ") == 10


def test_force_velocity_example_tabulates_and_draws_a_rod_sweep(tmp_path, capsys):
    """examples/rod_impact/force_velocity.py on a tiny sweep of examples/rod_impact/sweep_velocity.toml
    (3 us, three velocities, direct and inverse): its tables, its fits, its figure."""
    import soilshock

    base = ROOT / "examples" / "rod_impact" / "sweep_velocity.toml"
    soilshock.sweep(base, ["problem.time=3us", "problem.rod_length=0.2", "problem.soil_depth=0.03",
                           "problem.velocity=100,200,300", "problem.inverse=false,true"],
                    out=tmp_path / "sw", workers=1, plot=False)
    mod = _module(ROOT / "examples" / "rod_impact" / "force_velocity.py")
    assert mod.main(["--sweep", f"2mm={tmp_path / 'sw'}", "--sweep", f"2mm again={tmp_path / 'sw' / 'summary.csv'}",
                     "--figure", str(tmp_path / "fv.png")]) == 0
    out = capsys.readouterr().out
    rows = [r for r in out.splitlines() if r.startswith("| 200 | 2mm |")]
    assert len(rows) == 2 and rows[1].split("|")[3].strip() == "+0.00"  # the inverse's first force: the same
    assert "| 2mm | A + B V^2 | A = " in out and "| 2mm | B V + C V^2 | B = " in out
    assert "| 300 | 2mm -> 2mm again | +0.00 | +0.00 |" in out  # a grid against itself: no spread
    assert (tmp_path / "fv.png").stat().st_size > 20_000


def test_penetration_example_runs_to_rest_and_draws_its_histories(tmp_path, capsys):
    """examples/rod_impact/penetration.toml (a short, slow rod here: the whole rod takes minutes) ends at
    rest, and penetration.py tabulates and draws its forces.csv."""
    from soilshock.runner import run_case

    case = load_case(ROOT / "examples" / "rod_impact" / "penetration.toml",
                     ["problem.rod_length='20 mm'", "problem.section='10 mm'", "problem.velocity='10 m/s'",
                      "problem.cell='2 mm'", "problem.soil_depth='40 mm'", "problem.soil_radius='40 mm'",
                      "output.times=[]"])
    res = run_case(case, tmp_path / "run", progress=False, figure=False)
    assert res.completed and res.t < 1e-3
    pen = _module(ROOT / "examples" / "rod_impact" / "penetration.py")
    assert pen.main([str(tmp_path / "run"), "--out", str(tmp_path / "pen.png")]) == 0
    line = capsys.readouterr().out.splitlines()[1].split()
    assert line[:2] == ["10", "m/s"] and line[4] == "transmitting" and line[9] == "True"   # at rest
    assert (tmp_path / "pen.png").stat().st_size > 20_000
