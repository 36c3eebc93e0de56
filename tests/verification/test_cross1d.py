"""Verification of the Lagrangian "cross" scheme (soilshock.solver.cross1d).

The paper (section 3, Fig. 2) repeats its Table 1 decay problem with the
"cross" scheme at Courant number 1 without artificial viscosity.  Checked here:
convergence in L1 against the exact oracle (with and without viscosity) and
the contact plateau of Table 1 (seed-notes, errata 2-3), mass and momentum
balance with the boundary impulses, hydrostatic rest in every geometry, a
spherical cavity against the Godunov run, the non-reflecting end, the
multi-block set-up, landing on stop times, and the error report of a run that
goes bad.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from soilshock.riemann import SideState, solve
from soilshock.solver.cross1d import CrossSimulation1D
from soilshock.solver import Block, Boundary, Region, Simulation1D, SimulationError

MPA = 1e6
T1 = 1e-3                       # Table 1 is at t = 1 ms, x in metres
U_CONTACT, SIGMA_CONTACT = 70.804, -43.251e6   # seed-notes, Table 1 exact


@pytest.fixture(scope="module")
def table1_states(table1):
    return SideState.from_stress(table1, 1360.0, -100 * MPA), SideState(1000.0)


@pytest.fixture(scope="module")
def table1_exact(table1, table1_states):
    left, right = table1_states
    return solve(left, right, table1, table1, "exact")


def table1_run(mat, states, cells, viscosity=0.0, left="transmitting", right="transmitting", t=T1):
    L, R = states
    sim = CrossSimulation1D("planar", [Block(mat, -1.0, 1.0, cells, [Region(-1.0, 0.0, L), Region(0.0, 1.0, R)])],
                            Boundary(left), Boundary(right), cfl=1.0, viscosity=viscosity)
    sim.run(t)
    return sim


def l1_errors(sim, exact):
    """L1 norms (over the current cell widths) of the u and sigma errors at t = 1 ms."""
    pr = sim.profile()
    ex = exact.profile(pr["x"], T1)
    dx = np.diff(sim.rf)
    return float(np.sum(np.abs(pr["u"] - ex["u"]) * dx)), float(np.sum(np.abs(pr["sigma"] - ex["sigma"]) * dx))


def plateau(sim):
    pr = sim.profile()
    sel = (pr["x"] > -0.35) & (pr["x"] < 0.0)
    return float(pr["u"][sel].mean()), float(pr["sigma"][sel].mean())


# --------------------------------------------------------------------- Table 1
@pytest.fixture(scope="module")
def table1_convergence(table1, table1_states, table1_exact):
    out = {}
    for visc in (0.0, 2.0):
        for n in (200, 400, 800, 1600):
            sim = table1_run(table1, table1_states, n, viscosity=visc)
            out[visc, n] = (l1_errors(sim, table1_exact), plateau(sim))
    return out


def test_table1_l1_converges_with_viscosity(table1_convergence):
    """With c_q = 2 the L1 errors of u and sigma fall by ~2x per refinement.

    Measured (u in m/s*m, sigma in MPa*m): 2.02/1.38, 1.04/0.72, 0.565/0.41,
    0.313/0.23 for 200..1600 cells; orders 0.8-0.96.
    """
    errs = [table1_convergence[2.0, n][0] for n in (200, 400, 800, 1600)]
    for coarse, fine in zip(errs[:-1], errs[1:]):
        for k in range(2):
            order = math.log2(coarse[k] / fine[k])
            assert order > 0.7, (errs, order)
    assert errs[-1][0] < 0.4 and errs[-1][1] < 0.3 * MPA


def test_table1_l1_decreases_without_viscosity(table1_convergence):
    """The paper's set-up (cfl 1, no viscosity) rings, but the error falls from 200 to 800 cells.

    Measured: u 2.18, 1.41, 1.20, 0.96 m/s*m and sigma 1.93, 1.13, 1.31,
    1.04 MPa*m for 200, 400, 800, 1600 cells.  The fall is not monotone and
    slows down: without dissipation the elastic precursor is a dispersive
    shock whose ringing pushes the material past the yield point, so the
    precursor plateau settles ~2 % above the Rankine-Hugoniot state.
    """
    e = {n: table1_convergence[0.0, n][0] for n in (200, 400, 800, 1600)}
    for k in range(2):
        assert e[400][k] < 0.8 * e[200][k], e
        assert e[800][k] < 0.8 * e[200][k], e
        assert e[1600][k] < 0.6 * e[200][k], e


@pytest.mark.parametrize("visc, tol", [(0.0, 0.015), (2.0, 0.003)])
def test_table1_contact_plateau(table1_convergence, visc, tol):
    """Contact plateau x in [-0.35, 0]: u = 70.80 m/s, sigma = -43.25 MPa (Table 1, corrected)."""
    u, sig = table1_convergence[visc, 1600][1]
    assert abs(u - U_CONTACT) / U_CONTACT < tol, u
    assert abs(sig - SIGMA_CONTACT) / abs(SIGMA_CONTACT) < tol, sig / MPA
    u8, sig8 = table1_convergence[visc, 800][1]   # the brief's finest grid of 800 cells too
    assert abs(u8 - U_CONTACT) / U_CONTACT < 0.015
    assert abs(sig8 - SIGMA_CONTACT) / abs(SIGMA_CONTACT) < 0.015


def test_table1_wave_positions(table1, table1_states):
    """The elastic precursor fills x6..x7; ahead of x7 = 0.684 only its smeared foot (< 1 % after 8 cells)."""
    sim = table1_run(table1, table1_states, 800, viscosity=2.0)
    pr = sim.profile()
    ahead = pr["x"] > 0.684 + 8 * 2.0 / 800
    assert np.abs(pr["u"][ahead]).max() < 0.01 * 33.359
    mid = (pr["x"] > 0.58) & (pr["x"] < 0.66)
    assert np.allclose(pr["u"][mid], 33.359, rtol=0.01)


# ---------------------------------------------------------------- conservation
def test_mass_and_momentum_balance_with_walls(table1, table1_states):
    """Walls at both ends: mass exact, momentum change = wall impulse (to round-off)."""
    L, R = table1_states
    sim = CrossSimulation1D("planar", [Block(table1, -0.2, 0.2, 160, [Region(-0.2, 0.0, L), Region(0.0, 0.2, R)])],
                            Boundary("wall"), Boundary("wall"))
    m0, p0 = sim.totals()
    sim.run(1.5e-3)   # the waves reflect at both walls
    assert sim.step > 100
    m1, p1 = sim.totals()
    assert m1 == m0
    assert np.allclose(sim.W[:, 0] * sim.volumes(), sim.mass, rtol=1e-13, atol=0)
    scale = abs(sim.boundary_impulse).max()
    assert scale > 1e4   # 100 MPa on the left wall: a real impulse
    assert abs((p1 - p0) - sim.boundary_impulse.sum()) < 1e-12 * scale


def test_symmetric_impact_keeps_zero_momentum(table1):
    a = SideState(1000.0, u=50.0)
    b = SideState(1000.0, u=-50.0)
    sim = CrossSimulation1D("planar", [Block(table1, -0.5, 0.5, 200, [Region(-0.5, 0.0, a), Region(0.0, 0.5, b)])],
                            Boundary("wall"), Boundary("wall"), viscosity=1.0)
    m0, p0 = sim.totals()
    scale = sim.mass.sum() * 50.0
    assert abs(p0) < 1e-14 * scale
    sim.run(2e-3)
    assert abs(sim.totals()[1]) < 1e-12 * scale
    assert np.allclose(sim.u, -sim.u[::-1], atol=1e-9)


# ---------------------------------------------------------------- rest states
@pytest.mark.parametrize("geometry, r0", [("planar", -1.0), ("cylindrical", 0.0), ("cylindrical", 0.3),
                                          ("spherical", 0.0), ("spherical", 0.3)])
def test_hydrostatic_state_stays_at_rest(table1, geometry, r0):
    """Uniform hydrostatic stress held by the outside pressure: no motion, to round-off."""
    rho = 1200.0
    p = table1.pressure(rho)
    left = Boundary("symmetry") if r0 == 0.0 else Boundary("pressure", times=(0.0,), pressures=(p,))
    right = Boundary("pressure", times=(0.0,), pressures=(p,))
    sim = CrossSimulation1D(geometry, [Block(table1, r0, r0 + 1.0, 100, [Region(r0, r0 + 1.0, SideState(rho))])],
                            left, right)
    r_init = sim.rf.copy()
    sim.run(2e-3)
    assert sim.step > 100
    u_ref = p / (rho * table1.longitudinal_speed(rho))
    assert np.abs(sim.u).max() < 1e-12 * u_ref
    assert np.allclose(sim.rf, r_init, rtol=0, atol=1e-15)
    assert np.allclose(sim.W[:, 0], rho, rtol=1e-13)
    assert np.allclose(sim.profile()["sigma"], -p, rtol=1e-13)


@pytest.mark.parametrize("kind", ["wall", "transmitting"])
def test_uniaxial_state_stays_at_rest_planar(table1, table1_states, kind):
    """The compressed Table 1 left state (s != 0, on the yield surface) at rest between walls / far fields."""
    L, _ = table1_states
    sim = CrossSimulation1D("planar", [Block(table1, 0.0, 1.0, 50, [Region(0.0, 1.0, L)])],
                            Boundary(kind), Boundary(kind))
    w0 = sim.W.copy()
    sim.run(2e-3)
    assert np.abs(sim.u).max() < 1e-12
    assert np.allclose(sim.W, w0, rtol=1e-13, atol=0)


# ------------------------------------------------------- spherical vs Godunov
def test_spherical_cavity_matches_godunov(table1):
    """1 MPa step in a spherical cavity (elastic range): far-field u agrees with Simulation1D.

    Measured at r = 1.5 m (3 cavity radii), t = 2 ms: Godunov 0.1868 m/s,
    cross 0.1854 m/s (0.8 %).
    """
    r0, r1 = 0.5, 2.5
    st = SideState(1000.0)
    u = {}
    for cls in (Simulation1D, CrossSimulation1D):
        sim = cls("spherical", [Block(table1, r0, r1, 400, [Region(r0, r1, st)])],
                  left=Boundary("pressure", times=(0.0,), pressures=(1e6,)), right=Boundary("transmitting"))
        sim.run(2e-3)
        pr = sim.profile()
        sel = (pr["x"] > 1.3) & (pr["x"] < 1.6)
        u[cls] = (float(np.interp(1.5, pr["x"], pr["u"])), float(pr["u"][sel].mean()))
    g, c = u[Simulation1D], u[CrossSimulation1D]
    assert g[0] > 0.1
    assert abs(c[0] - g[0]) / g[0] < 0.03, (g, c)
    assert abs(c[1] - g[1]) / abs(g[1]) < 0.03, (g, c)


# ---------------------------------------------------------------- boundaries
@pytest.mark.parametrize("geometry, limit", [("planar", 0.025), ("spherical", 0.05)])
def test_transmitting_end_lets_a_pulse_out(table1, geometry, limit):
    """A 2 MPa pulse leaves through the transmitting end; what comes back is small and falls with dr.

    Reflected / incident peak velocity, measured: planar 3.8 %, 1.7 %, 0.87 %
    (200, 400, 800 cells: first order); spherical 7.9 %, 3.9 %, 2.3 % (the
    plane-wave dashpot does not absorb the near field); a wall: 100 %, 157 %.
    """
    r0 = 0.2
    res = {}
    for kind, n in (("transmitting", 400), ("transmitting", 800), ("wall", 400)):
        left = Boundary("pressure", times=(0.0, 5e-5, 1e-4, 1.0), pressures=(0.0, 2e6, 0.0, 0.0))
        sim = CrossSimulation1D(geometry, [Block(table1, r0, r0 + 1.0, n, [Region(r0, r0 + 1.0, SideState(1000.0))])],
                                left, Boundary(kind), viscosity=1.0)
        probe = int(0.8 * n)   # r = 1.0 m
        incident = []
        sim.run(1.45e-3, on_step=lambda s: incident.append(abs(s.u[probe])))
        sim.run(2.4e-3)        # the reflection, if any, is on its way back
        res[kind, n] = np.abs(sim.u).max() / max(incident)
    assert res["transmitting", 400] < limit, res
    assert res["transmitting", 800] < 0.75 * res["transmitting", 400], res
    assert res["wall", 400] > 0.9, res


def test_free_end_reflects_with_opposite_stress(table1):
    """A compression pulse reflects from a free end as tension, doubling the surface velocity."""
    left = Boundary("pressure", times=(0.0, 5e-5, 1e-4, 1.0), pressures=(0.0, 1e6, 0.0, 0.0))
    sim = CrossSimulation1D("planar", [Block(table1, 0.0, 1.0, 400, [Region(0.0, 1.0, SideState(1000.0))])],
                            left, Boundary("free"), viscosity=1.0)
    u_in = []
    sim.run(0.8e-3, on_step=lambda s: u_in.append(np.abs(s.u[200])))
    u_end = []
    sim.run(2.0e-3, on_step=lambda s: u_end.append(abs(s.u[-1])))
    assert max(u_end) == pytest.approx(2 * max(u_in), rel=0.05)


# ----------------------------------------------------------- set-up and API
def test_two_blocks_same_as_one(table1, table1_states):
    """A welded interface between two blocks of the same material changes nothing."""
    L, R = table1_states
    one = table1_run(table1, table1_states, 200, viscosity=1.0)
    two = CrossSimulation1D("planar", [Block(table1, -1.0, 0.0, 100, [Region(-1.0, 0.0, L)]),
                                       Block(table1, 0.0, 1.0, 100, [Region(0.0, 1.0, R)])],
                            Boundary("transmitting"), Boundary("transmitting"), viscosity=1.0)
    two.run(T1)
    assert two.step == one.step
    # node positions differ in the last bit (linspace per block): round-off only
    assert np.allclose(two.W, one.W, rtol=1e-10, atol=1e-3)
    assert np.allclose(two.u, one.u, rtol=0, atol=1e-9)
    assert np.allclose(two.rf, one.rf, rtol=0, atol=1e-14)


def test_initial_nodes_from_cells(table1, table1_states):
    """Interface node: mass-weighted mean velocity; a wall node at rest; W[:, U] = node mean."""
    a = SideState(1360.0, u=10.0)
    b = SideState(1000.0, u=-20.0)
    sim = CrossSimulation1D("planar", [Block(table1, -1.0, 1.0, 10, [Region(-1.0, 0.0, a), Region(0.0, 1.0, b)])],
                            Boundary("wall"), Boundary("free"))
    assert sim.rf[5] == 0.0
    assert sim.u[5] == pytest.approx((1360 * 10.0 - 1000 * 20.0) / 2360)
    assert sim.u[0] == 0.0 and sim.u[-1] == -20.0
    assert np.array_equal(sim.W[:, 1], 0.5 * (sim.u[:-1] + sim.u[1:]))
    # sum of the cell momenta less that of the half cell held by the wall
    assert sim.totals()[1] == pytest.approx(0.2 * (1360 * 10.0 - 1000 * 20.0) * 5 - 0.1 * 1360 * 10.0, rel=1e-14)


def test_run_lands_on_stop_times(table1, table1_states):
    sim = table1_run(table1, table1_states, 100, t=0.0)
    seen = []
    sim.run(T1, stop_times=(1e-4, 3.3e-4, 2.0), on_stop_time=lambda s: seen.append(s.t))
    assert seen == [1e-4, 3.3e-4]
    assert sim.t == T1
    steps = sim.step
    sim.run(T1)
    assert sim.step == steps


def test_public_interface_matches_godunov(table1, table1_states):
    L, R = table1_states
    blocks = [Block(table1, -1.0, 1.0, 20, [Region(-1.0, 0.0, L), Region(0.0, 1.0, R)])]
    god = Simulation1D("planar", blocks)
    cross = CrossSimulation1D("planar", blocks)
    for name in ("t", "step", "cells", "rf", "W", "stt", "materials", "mid"):
        g, c = getattr(god, name), getattr(cross, name)
        if isinstance(g, np.ndarray):
            assert c.shape == g.shape and c.dtype == g.dtype, name
        else:
            assert type(c) is type(g), name
    assert np.array_equal(cross.W, god.W) and np.array_equal(cross.stt, god.stt)
    assert set(cross.profile()) == set(god.profile())
    for k in cross.profile():
        assert np.allclose(cross.profile()[k], god.profile()[k]), k
    assert cross.totals()[0] == pytest.approx(god.totals()[0], rel=1e-14)
    assert cross.stable_dt() > god.stable_dt()   # Courant 1 against 0.5


@pytest.mark.parametrize("bad", [dict(cfl=1.5), dict(cfl=0.0), dict(viscosity=-1.0)])
def test_bad_options_are_refused(table1, table1_states, bad):
    L, R = table1_states
    with pytest.raises(ValueError):
        CrossSimulation1D("planar", [Block(table1, 0.0, 1.0, 10, [Region(0.0, 1.0, L)])], **bad)


def test_axis_needs_symmetry(table1):
    with pytest.raises(ValueError, match="symmetry"):
        CrossSimulation1D("spherical", [Block(table1, 0.0, 1.0, 10, [Region(0.0, 1.0, SideState(1000.0))])],
                          Boundary("free"), Boundary("free"))


# ------------------------------------------------------------------- failures
def test_collapse_raises_simulation_error(table1):
    """A huge inward velocity turns the cells at the impact inside out: cell, step and time are named."""
    a = SideState(1000.0, u=5000.0)
    b = SideState(1000.0, u=-5000.0)
    sim = CrossSimulation1D("planar", [Block(table1, -1.0, 1.0, 200, [Region(-1.0, 0.0, a), Region(0.0, 1.0, b)])],
                            Boundary("wall"), Boundary("wall"))
    with pytest.raises(SimulationError) as info:
        sim.run(1e-3)
    err = info.value
    assert err.index in (99, 100)
    assert err.step == 1 and err.time == sim.t > 0.0
    msg = str(err)
    assert f"cell {err.index}" in msg and "step 1" in msg and "t = " in msg
    assert "negative" in msg


def test_linear_viscosity_comes_from_the_case_file():
    from pathlib import Path

    from soilshock.io.case import load_case
    from soilshock.problems.registry import simulation_from_case

    case = load_case(Path(__file__).resolve().parents[2] / "examples" / "riemann" / "table1.toml",
                     ["solver.scheme=cross", "solver.viscosity=2", "solver.linear_viscosity=0.1", "solver.cells=50"])
    sim = simulation_from_case(case)
    assert sim.viscosity == 2.0 and sim.linear_viscosity == 0.1


def test_strong_shocks_without_viscosity_are_warned_and_viscosity_resolves_them():
    """A 10 GPa decay in sand: without viscosity (the paper's setting) the cross scheme's peak stress is
    2.2 GPa at 400 cells against 0.86 GPa exact, and the run is warned; with c_q = 2, c_l = 0.1 it is
    within 10 %, unwarned.  Table 1 (initial strain 0.22) is not warned."""
    import warnings

    from scipy.optimize import brentq

    from soilshock.errors import StrongShockWarning
    from soilshock.materials import preset
    from soilshock.riemann import SideState, solve
    from soilshock.solver import Block, Region
    from soilshock.solver.cross1d import CrossSimulation1D

    sand = preset("sand")
    rho = brentq(lambda r: float(sand.loading_pressure(r)) - 10e9, 1761.0, sand.max_density * (1 - 1e-9))
    L, R = SideState(rho), SideState(1760.0)
    exact = solve(L, R, sand, sand, "exact")
    blocks = [Block(sand, -1, 1, 400, [Region(-1, 0, L), Region(0, 1, R)])]
    with pytest.warns(StrongShockWarning, match="viscosity"):
        sim = CrossSimulation1D("planar", blocks)
    sim.run(1e-4)
    assert -sim.profile()["sigma"].min() > 2.0 * -exact.Sigma  # what the warning is about
    with warnings.catch_warnings():
        warnings.simplefilter("error", StrongShockWarning)
        sim = CrossSimulation1D("planar", blocks, viscosity=2.0, linear_viscosity=0.1)
        sim.run(1e-4)
        pr = sim.profile()
        assert -pr["sigma"][pr["x"] > 0].min() == pytest.approx(-exact.Sigma, rel=0.1)
        from soilshock.materials import preset as _p
        t1 = _p("table1")
        CrossSimulation1D("planar", [Block(t1, -1, 1, 50, [Region(-1, 0, SideState.from_stress(t1, 1360.0, -100e6)),
                                                          Region(0, 1, SideState(1000.0))])])


def test_a_piston_end_node_moves_with_the_piston_and_gives_the_exact_state():
    from soilshock.materials import preset
    from soilshock.riemann import SideState, solve
    from soilshock.solver import Block, Boundary, Region
    from soilshock.solver.cross1d import CrossSimulation1D

    m = preset("table1")
    exact = solve(SideState(1000.0, u=100.0), SideState(1000.0), m, m, "exact")
    sim = CrossSimulation1D("planar", [Block(m, 0.0, 1.0, 400, [Region(0, 1, SideState(1000.0))])],
                            Boundary("velocity", velocities=(50.0,)), Boundary("transmitting"), viscosity=2.0,
                            linear_viscosity=0.1)
    p0 = sim.totals()[1]
    sim.run(1e-3)
    assert sim.rf[0] == pytest.approx(0.05, rel=1e-12)
    pr = sim.profile()
    sel = (pr["x"] > 0.1) & (pr["x"] < 0.3)
    assert np.allclose(pr["u"][sel], 50.0, rtol=1e-4) and np.allclose(pr["sigma"][sel], exact.Sigma, rtol=1e-3)
    assert sim.totals()[1] - p0 == pytest.approx(sim.boundary_impulse.sum(), rel=1e-12)
