"""2D runs from a case file: the rod striking sand (problem type rod_impact), its outputs and errors."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

from soilshock.cli import main
from soilshock.io.case import CaseError, load_case
from soilshock.problems.rod_impact import FORCE_COLUMNS, RodImpact, read_forces, run_rod_impact
from soilshock.runner import run_case
from soilshock.solver import SimulationError

ROOT = Path(__file__).resolve().parents[2]
FIG4 = ROOT / "examples" / "rod_impact" / "fig4.toml"
QUICK = ["problem.cell='2 mm'", "problem.time='3 us'", "output.times=['1 us']"]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rod") / "out"
    res = run_case(load_case(FIG4, QUICK), out, progress=False)
    return res, out


def test_the_case_file_run_is_the_python_problem_to_the_last_bit(tmp_path):
    """The forces of `soilshock run fig4.toml` are those of problems.rod_impact with the same data
    (no snapshot times in between: a step that lands on one changes the steps after it)."""
    res = run_case(load_case(FIG4, QUICK[:2] + ["output.times=[]"]), tmp_path, progress=False, figure=False)
    assert res.completed and res.t == pytest.approx(3e-6, rel=1e-12)
    f = read_forces(tmp_path / "forces.csv")
    ref = run_rod_impact(RodImpact(cell=2e-3), 3e-6)
    assert f["t"] == ref.t and f["contact"] == ref.contact and f["section"] == ref.section
    assert 100e3 < f["contact"][0] < 110e3  # the 1D decay of steel on sand times pi R^2 (105.2 kN)
    # the section five diameters up the rod is reached by the elastic front only after 17 us
    assert max(abs(x) for x in f["section"]) < 1e-3 * f["contact"][0]


def test_outputs_are_self_describing(quick_run):
    res, out = quick_run
    lines = (out / "forces.csv").read_text().splitlines()
    assert lines[0].startswith("# title: Steel rod striking sand")
    assert any(line.startswith("# status: completed") for line in lines)
    assert next(line for line in lines if not line.startswith("#")) == ",".join(FORCE_COLUMNS)
    snaps = sorted(out.glob("fields_*.h5"))
    assert len(snaps) == 3 == len(res.snapshot_times)  # t = 0, 1 us, the end
    with h5py.File(snaps[1], "r") as h:
        assert h.attrs["time"] == pytest.approx(1e-6, rel=1e-12)
        assert h.attrs["problem"] == "rod_impact" and "rod_impact" in h.attrs["case"]
        rho = h["cells/density"][...]
        assert np.nanmax(rho) > 7800.0
    assert (out / "fields_0001.xmf").is_file() and (out / "forces.png").is_file()
    assert "contact force: first" in res.summary()


def test_a_run_that_folds_stops_named_with_its_history_written(tmp_path):
    """Without the slide line the grid folds at the rod's edge after about four cells of penetration:
    the run stops naming the step, the time and the cell, and forces.csv (status failed) and the
    last fields stay readable."""
    case = load_case(FIG4, ["problem.cell='2 mm'", "problem.time='80 us'", "solver.predictor='linearized'",
                            "problem.slide_line=false"])
    with pytest.raises(SimulationError, match=r"step \d+, t = .* smallest cell"):
        run_case(case, tmp_path, progress=False)
    text = (tmp_path / "forces.csv").read_text()
    assert "# status: failed" in text
    f = read_forces(tmp_path / "forces.csv")
    assert len(f["t"]) > 10 and f["penetration"][-1] > 2e-3
    last = sorted(tmp_path.glob("fields_*.h5"))[-1]
    with h5py.File(last, "r") as h:
        assert h.attrs["time"] == pytest.approx(f["t"][-1], rel=1e-12)


@pytest.mark.parametrize("override,path,words", [
    ("problem.cell='8 mm'", "problem.cell", "2 cells across"),
    ("problem.velocity='-5 m/s'", "problem.velocity", "greater than 0"),
    ("problem.section='399 mm'", "problem.section", "inside the modelled rod"),
    ("problem.rod_length='100 mm'", "problem.section", "five diameters"),
    ("problem.rear='open'", "problem.rear", "free"),
    ("problem.soil_material='clay'", "problem.soil_material", "unknown material"),
    ("solver.cells=100", "solver.cells", "not used by a rod_impact"),
    ("problem.velocity='200 MPa'", "problem.velocity", "velocity"),
    ("problem.soil_sides='rigid'", "problem.soil_sides", "wall"),
    (["problem.inverse=true", "problem.soil_sides='wall'"], "problem.soil_sides", "inverse"),
    ("problem.uniform_depth='30 mm'", "problem.uniform_depth", "needs far_growth"),
    (["problem.far_growth=1.1", "problem.uniform_depth='60 mm'"], "problem.uniform_depth", "before the soil's far"),
    (["problem.far_growth=1.1", "problem.uniform_radius='10 mm'"], "problem.uniform_radius", "exceed the rod"),
    ("problem.far_growth=2", "problem.far_growth", "1.5"),
])
def test_bad_rod_impact_input_is_named(override, path, words):
    with pytest.raises(CaseError) as exc:
        load_case(FIG4, override if isinstance(override, list) else [override])
    msg = str(exc.value)
    assert path in msg and words in msg, msg


def test_a_run_stopped_and_restarted_is_the_uninterrupted_run_bit_for_bit(tmp_path):
    """`soilshock run --stop-after` writes checkpoint.h5 (the whole simulation and the forces so far);
    `soilshock restart` continues: forces.csv and every fields snapshot equal the uninterrupted run's."""
    args = ["--quiet", "--set", "problem.cell='2 mm'", "--set", "problem.time='6 us'",
            "--set", "output.times=['2 us', '4 us']"]
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    assert main(["run", str(FIG4), "--out", str(whole)] + args) == 0
    assert main(["run", str(FIG4), "--out", str(parts), "--stop-after", "30"] + args) == 0
    assert (parts / "checkpoint.h5").is_file()
    assert "# status: stopped" in (parts / "forces.csv").read_text()
    assert main(["restart", str(parts), "--quiet", "--stop-after", "25"]) == 0
    assert main(["restart", str(parts), "--quiet"]) == 0
    a, b = read_forces(whole / "forces.csv"), read_forces(parts / "forces.csv")
    assert a == b and len(a["t"]) > 55
    snaps = sorted(p.name for p in whole.glob("fields_*.h5"))
    assert snaps == sorted(p.name for p in parts.glob("fields_*.h5")) and len(snaps) == 4
    for name in snaps:
        with h5py.File(whole / name, "r") as fa, h5py.File(parts / name, "r") as fb:
            assert fa.attrs["time"] == fb.attrs["time"]
            for key in ("nodes/x", "nodes/y", "cells/density", "cells/velocity_x", "cells/sigma_xx"):
                assert np.array_equal(fa[key][...], fb[key][...], equal_nan=True), (name, key)
    assert "restarts: 2" in (parts / "forces.csv").read_text()
    assert main(["restart", str(parts), "--quiet"]) == 0  # complete already: nothing to do


def test_plot_draws_a_2d_run_and_export_says_what_it_holds(quick_run, capsys):
    """`soilshock plot DIR` of a 2D run: a pressure map of the snapshot nearest --time and the forces;
    `soilshock export` (1D profiles) refuses with a message naming what the folder holds."""
    _, out = quick_run
    assert main(["plot", str(out), "--time", "1us"]) == 0
    assert (out / "fields_0001_pressure.png").stat().st_size > 10_000
    assert (out / "forces_plot.png").stat().st_size > 10_000
    assert main(["export", str(out), "--time", "1us", "--csv", str(out / "x.csv")]) != 0
    err = capsys.readouterr().err
    assert "2D run" in err and "Traceback" not in err


def test_the_cli_says_what_a_failed_2d_run_left(tmp_path, capsys):
    code = main(["run", str(FIG4), "--out", str(tmp_path), "--quiet", "--set", "problem.cell='2 mm'",
                 "--set", "problem.time='80 us'", "--set", "solver.predictor='linearized'",
                 "--set", "problem.slide_line=false"])
    err = capsys.readouterr().err
    assert code == 1 and "simulation failed" in err and "forces.csv" in err and "stays readable" in err


def test_a_rod_stopped_by_the_soil_ends_the_run_at_rest_and_its_velocity_balances_the_contact_force(tmp_path):
    """``stop_at_rest``: a short rod at 10 m/s comes to rest in the sand; the run ends there, completed,
    saying why, before its end time (and with ``section_follows_rod`` the section moves with the rod).  The
    rod's recorded mean velocity is its momentum balance with the recorded contact force (its side slips
    freely, its rear is free): v(t) = v0 - (1/m) int F dt, m the rod's mass, to 1e-4 of v0 (the force
    recorded after a step acts over that step)."""
    import math

    case = load_case(FIG4, ["problem.rod_length='20 mm'", "problem.section='11 mm'", "problem.velocity='10 m/s'",
                            "problem.cell='2 mm'", "problem.soil_depth='40 mm'", "problem.time='2 ms'",
                            "output.times=[]", "problem.stop_at_rest=true", "problem.section_follows_rod=true"])
    res = run_case(case, tmp_path, progress=False, figure=False)
    assert res.completed and res.t < 1e-3
    assert any("the rod came to rest" in n for n in res.notes)
    assert "no plastic strain" in res.summary()       # (steel's yield stress is 1200 MPa)
    # the state at rest is written (the end time, a snapshot time, is not reached): the crater
    with h5py.File(sorted(tmp_path.glob("fields_*.h5"))[-1], "r") as h:
        assert h.attrs["time"] == res.t > 0
    f = read_forces(tmp_path / "forces.csv")
    t, F, v = (np.array(f[k]) for k in ("t", "contact", "velocity"))
    assert v[-1] <= 0.0 < v[-2]
    m = 7800.0 * math.pi * 0.010 ** 2 * 0.020
    # the force recorded after a step is the one of its fluxes (the decays at its start): constant over it
    impulse = np.cumsum(F * np.diff(np.concatenate([[0.0], t])))
    assert np.max(np.abs(v - (10.0 - impulse / m))) < 1e-4 * 10.0
    # the section 11 mm behind the moving end (a cell's centre) decelerates the 9 mm of rod beyond it: over a
    # slow stop (90 transits of the bar wave) its mean force is 9/20 of the contact's (the momentum balance of
    # the rod beyond the section)
    S = np.array(f["section"])
    assert np.mean(S) / np.mean(F) == pytest.approx(0.45, abs=0.01)


SHORT_ROD_AT_REST = ["problem.rod_length='20 mm'", "problem.section='11 mm'", "problem.velocity='10 m/s'",
                     "problem.cell='2 mm'", "problem.soil_depth='40 mm'", "problem.time='2 ms'", "output.times=[]",
                     "problem.stop_at_rest=true"]


def test_a_rod_in_a_rigid_container_gives_its_momentum_to_the_container_s_bottom(tmp_path):
    """``soil_sides = 'wall'``: a rigid free-slip container.  No mass leaves and nothing but the bottom
    pushes along the axis (the rod's rear and the soil's surface are free, the outer wall slips), so the
    grid's x-momentum changes by the impulse of the bottom's force alone, to round-off; without the walls
    (transmitting sides) it does not, and the summary warns that the small target drifts off."""
    import math

    P0 = 7800.0 * 0.010 ** 2 * 0.020 / 2.0 * 10.0   # the rod's momentum per radian [kg m/s]
    for sides in ("wall", "transmitting"):
        rec = []

        def balance(sim):
            _, px, _ = sim.totals()
            rec.append((sim.t, px, sim.side_forces()[1]))

        out = tmp_path / sides
        res = run_case(load_case(FIG4, SHORT_ROD_AT_REST + [f"problem.soil_sides='{sides}'"]), out,
                       progress=False, figure=False, callbacks=[balance])
        assert res.completed and any("the rod came to rest" in n for n in res.notes)
        t, px, bottom = np.array(rec).T
        impulse = np.cumsum(bottom * np.diff(np.concatenate([[0.0], t])))
        assert math.isclose(px[0], P0, rel_tol=1e-12)
        error = np.max(np.abs(px - (P0 - impulse))) / P0
        warned = any(n.startswith("warning: the target is too small") for n in res.notes)
        if sides == "wall":
            assert error < 1e-12 and impulse[-1] > P0    # (the soil springs back from the bottom)
            assert not warned
        else:
            assert error > 0.1   # (momentum leaves with the soil that flows out)
            assert warned, res.notes


@pytest.mark.parametrize("R,S,h,he,g", [(0.01, 0.04, 5e-3, 2.5e-3, 1.15), (0.0071, 0.04, 3e-3, 2.5e-3, 1.05),
                                        (0.013, 0.3, 1e-3, 0.125e-3, 1.5), (0.01, 0.04, 1e-3, 0.125e-3, 1.15)])
def test_cells_graded_to_the_rod_edge_leave_no_thin_cell_at_the_axis(R, S, h, he, g):
    """The cells left between the growing ones and the axis (or the soil's radius) are no smaller than
    the last growing cell over the growth: before, cell 5 mm with edge_cell 2.5 mm left a 1.32 mm cell
    at the axis, which set the time step (the run's estimate assumes edge_cell).  Where a side cannot
    be cut into such cells no larger than cell, its cells are its length over ceil(length / cell)."""
    import math

    from soilshock.problems.rod_impact import graded_radii

    y = graded_radii(R, S, h, he, g)
    dy = np.diff(y)
    assert y[0] == 0.0 and y[-1] == S and np.any(y == R)
    floor = min(he / g, R / math.ceil(R / h), (S - R) / math.ceil((S - R) / h))
    assert dy.min() >= floor * (1 - 1e-12) and dy.max() <= h * (1 + 1e-12)
    k = int(np.flatnonzero(y == R)[0])
    # the edge cell at R on both sides, unless a side is too short to grow in: then it is uniform
    for side in (dy[:k][::-1], dy[k:]):
        assert side[0] == pytest.approx(he) or np.allclose(side, side[0], rtol=1e-12)
    assert max(np.max(dy[1:] / dy[:-1]), np.max(dy[:-1] / dy[1:])) <= 2 * g


def test_growing_cells_are_the_cell_to_the_uniform_part_then_grow_to_end_exactly():
    from soilshock.problems.rod_impact import growing_nodes

    x = growing_nodes(0.4, 3.2, 5e-3, 1.05)
    d = np.diff(x)
    assert x[0] == 0.0 and x[-1] == 3.2 and np.allclose(d[:80], 5e-3, rtol=1e-12, atol=0)
    ratios = d[81:] / d[80:-1]
    assert np.allclose(ratios, 1.05, rtol=1e-9) and d[80] >= 5e-3 * 1.05 * (1 - 1e-12)
    assert d[80] < 5e-3 * 1.05 ** 2                    # (all scaled up alike by less than one growth)
    with pytest.raises(ValueError, match="a cell"):
        growing_nodes(0.4, 0.403, 5e-3, 1.05)


def test_a_large_target_of_growing_cells_stops_the_rod_whatever_its_sides(tmp_path):
    """``far_growth``: the soil's cells grow beyond a uniform core, so a target large enough for its far
    sides not to matter costs the cells of a small one.  The short 10 m/s rod in a 40 x 40 mm target of
    uniform 2 mm cells stops 2.7 % deeper with transmitting sides than in a rigid container (the sides'
    reflections are back within the stop); in a 200 x 100 mm target of 2 mm cells to 40 x 30 mm and
    growing by 1.1 a cell beyond (under a third of the cells of the same target uniform), at the same
    depth to 0.2 %."""
    from soilshock.problems.rod_impact import grid_layout

    base = SHORT_ROD_AT_REST[:4] + ["problem.time='2 ms'", "output.times=[]", "problem.stop_at_rest=true"]
    targets = {"small": ["problem.soil_depth='40 mm'", "problem.soil_radius='40 mm'"],
               "growing": ["problem.soil_depth='200 mm'", "problem.soil_radius='100 mm'", "problem.far_growth=1.1",
                           "problem.uniform_depth='40 mm'", "problem.uniform_radius='30 mm'"]}
    depth, cells = {}, {}
    for name, extra in targets.items():
        for sides in ("transmitting", "wall"):
            case = load_case(FIG4, base + extra + [f"problem.soil_sides='{sides}'"])
            out = tmp_path / f"{name}_{sides}"
            res = run_case(case, out, progress=False, figure=False)
            assert res.completed and any("the rod came to rest" in n for n in res.notes), (name, sides)
            depth[name, sides] = read_forces(out / "forces.csv")["penetration"][-1]
            with h5py.File(out / "fields_0000.h5", "r") as h:
                cells[name] = h["cells/material"].size
    uniform = grid_layout(2e-3, 0.020, 0.200, 0.100, 0.010, None, 1.15)
    assert cells["growing"] < uniform.nx * (uniform.ny + 1) / 3, cells     # (+1: the slide line's empty row)
    assert abs(depth["small", "transmitting"] / depth["small", "wall"] - 1) > 0.02, depth
    assert depth["growing", "transmitting"] == pytest.approx(depth["growing", "wall"], rel=0.002), depth


def test_a_target_deeper_and_wider_than_a_metre_is_soil_to_its_last_cell():
    """The regions of the set-up reach beyond the grid whatever its size (they stopped at 1 m: 'cell (400, 0)
    ... lies in no region' for a 1.5 m deep target)."""
    from soilshock.problems.rod_impact import rod_impact_simulation

    sim = rod_impact_simulation(RodImpact(cell=5e-3, rod_length=0.02, section=0.01, sand_depth=1.2,
                                          sand_radius=1.1))
    sand = sim.materials.index(next(m for m in sim.materials if m.name == "sand"))
    assert sim.mid.shape == (244, 221) and sim.slide_j == 2   # (the slide line's empty row of cells)
    assert np.all(np.delete(sim.mid[4:, :], sim.slide_j, axis=1) == sand)
