"""The 1D Godunov solver against independent truth.

Exact elastoplastic decay (Table 1), conservation, geometric conservation,
well-balancing, static Lame solutions, and the fluid limit.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from soilshock.materials import MaterialSpec, build_material, preset
from soilshock.riemann import SideState, solve
from soilshock.solver import godunov1d as G
from soilshock.solver import Block, Boundary, Region, Simulation1D, SimulationError

TABLE1 = preset("table1")
LEFT = SideState.from_stress(TABLE1, 1360.0, -100e6)
RIGHT = SideState(1000.0)
EXACT = solve(LEFT, RIGHT, TABLE1, TABLE1, "exact")
GAS = build_material(MaterialSpec(reference_density=1.0, eos="polytropic", state_pressure=1e5, gamma=1.4), "gas")


def table1_run(n, predictor, motion="euler", t=1e-3):
    sim = Simulation1D("planar", [Block(TABLE1, -1.0, 1.0, n, [Region(-1, 0, LEFT), Region(0, 1, RIGHT)],
                                        motion=motion)], predictor=predictor)
    sim.run(t)
    return sim


def l1_errors(sim, exact, t):
    pr = sim.profile()
    ex = exact.profile(pr["x"], t)
    dx = np.diff(sim.rf)
    return {q: float(np.sum(np.abs(pr[q] - ex[q]) * dx)) for q in ("u", "sigma", "p")}


@pytest.mark.parametrize("predictor", ["linearized", "nonlinear", "adaptive"])
def test_table1_converges_to_the_exact_elastoplastic_solution(predictor):
    errs = [l1_errors(table1_run(n, predictor), EXACT, 1e-3) for n in (100, 200, 400)]
    for q in ("u", "sigma"):
        e = [x[q] for x in errs]
        assert e[0] > e[1] > e[2], (q, e)
        order = math.log2(e[1] / e[2])
        assert order > 0.5, (q, e)  # first-order scheme with discontinuities: ~1/2 .. 1
    # the contact plateau is that of the exact solution, not of the predictor's elastic decay
    sim = table1_run(400, predictor)
    pr = sim.profile()
    sel = (pr["x"] > -0.3) & (pr["x"] < -0.05)
    assert np.allclose(pr["u"][sel], EXACT.U, rtol=2e-3)
    assert np.allclose(pr["sigma"][sel], EXACT.Sigma, rtol=2e-3)


@pytest.mark.parametrize("motion", ["lagrange", "redistribute"])
def test_table1_on_moving_grids(motion):
    sim = table1_run(400, "nonlinear", motion=motion)
    pr = sim.profile()
    sel = (pr["x"] > -0.3) & (pr["x"] < -0.05)
    assert np.allclose(pr["u"][sel], EXACT.U, rtol=3e-3)
    e = l1_errors(sim, EXACT, 1e-3)
    e_euler = l1_errors(table1_run(400, "nonlinear"), EXACT, 1e-3)
    for q in ("u", "sigma"):
        assert e[q] < 1.1 * e_euler[q], (q, e, e_euler)


def _impulse_tracker(sim):
    """Accumulate the momentum that enters through the two boundary faces."""
    acc = {"impulse": 0.0, "mass": 0.0, "t": sim.t}

    def on_step(s):
        dt = s.t - acc["t"]
        acc["t"] = s.t
        acc["impulse"] += -dt * (s.FR[-1, G.FR_MOMENTUM] - s.FR[0, G.FR_MOMENTUM])
        acc["mass"] += -dt * (s.FR[-1, G.FR_MASS] - s.FR[0, G.FR_MASS])

    return acc, on_step


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("geometry,bcs", [("planar", ("wall", "wall")), ("planar", ("transmitting", "free")),
                                          ("spherical", ("wall", "transmitting")),
                                          ("cylindrical", ("symmetry", "wall"))])
def test_mass_and_momentum_balance(geometry, bcs, order):
    """Mass and momentum change only by what crosses the ends (planar: to round-off)."""
    r0 = 0.0 if geometry != "planar" else -1.0
    blocks = [Block(TABLE1, r0, 1.0, 200, [Region(r0, 0.3, SideState.from_stress(TABLE1, 1200.0, -50e6, u=20.0)),
                                           Region(0.3, 1.0, SideState(1000.0, u=-10.0))])]
    sim = Simulation1D(geometry, blocks, Boundary(bcs[0]), Boundary(bcs[1]), predictor="nonlinear", order=order)
    m0, p0 = sim.totals()
    acc, on_step = _impulse_tracker(sim)
    sim.run(3e-3, on_step=on_step)  # waves reach and leave through the ends
    m1, p1 = sim.totals()
    assert abs(m1 - (m0 + acc["mass"])) <= 1e-12 * m0
    if geometry == "planar":
        scale = abs(p0) + abs(acc["impulse"]) + m0 * 10.0
        assert abs(p1 - (p0 + acc["impulse"])) <= 1e-12 * scale


def test_uniform_translation_stays_uniform_on_moving_grids():
    """Geometric conservation: a uniform state on any face motion stays uniform to round-off."""
    st = SideState(1000.0, u=37.0)  # p = 0, sigma = 0: free ends move with the material
    # euler: fixed interior faces, so the end cells are squeezed/stretched (the first one is
    # gone after dr/u = 0.54 ms); lagrange and redistribute may run on
    for (motion, t), order in itertools.product((("euler", 4e-4), ("lagrange", 2e-3), ("redistribute", 2e-3)),
                                                (1, 2)):
        sim = Simulation1D("planar", [Block(TABLE1, 0.0, 1.0, 50, [Region(0, 1, st)], motion=motion)],
                           Boundary("free"), Boundary("free"), predictor="nonlinear", order=order)
        sim.run(t)
        assert np.allclose(sim.W[:, 0], 1000.0, rtol=1e-13, atol=0), motion
        assert np.allclose(sim.W[:, 1], 37.0, rtol=1e-12, atol=0), motion
        assert sim.rf[0] == pytest.approx(37.0 * t, rel=1e-12)


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("geometry", ["planar", "cylindrical", "spherical"])
def test_hydrostatic_state_stays_at_rest(geometry, order):
    """Well-balanced hoop source: uniform pressure at rest stays so (pressure on both ends)."""
    st = SideState(1100.0)
    p = TABLE1.pressure(1100.0)
    sim = Simulation1D(geometry, [Block(TABLE1, 0.5, 1.5, 60, [Region(0.5, 1.5, st)], motion="redistribute")],
                       Boundary("pressure", (0.0,), (p,)), Boundary("pressure", (0.0,), (p,)), order=order)
    sim.run(1e-3)
    assert np.max(np.abs(sim.W[:, 1])) < 1e-9
    assert np.allclose(sim.W[:, 0], 1100.0, rtol=1e-12)


def _lame_run(geometry, n=40):
    """Thick shell a = 1 .. b = 2 under a slowly applied internal pressure.

    Returns the time averages of sigma_rr and sigma_thth over 200 transit
    times after the load is on: the first-order scheme damps the smooth
    breathing mode of the shell only slowly (its jumps between cells are
    tiny), and the static state is the mean of that free oscillation.
    """
    a, b, p = 1.0, 2.0, 1e5
    mat = build_material(MaterialSpec(reference_density=1000.0, eos="linear", bulk_modulus=250e6,
                                      strength="elastic", shear_modulus=150e6), "elastic")
    transit = (b - a) / mat.longitudinal_speed(1000.0)
    ramp = 20 * transit
    times = np.linspace(0, ramp, 41)
    pressures = p * 0.5 * (1 - np.cos(np.pi * times / ramp))  # smooth: little ringing
    sim = Simulation1D(geometry, [Block(mat, a, b, n, [Region(a, b, SideState(1000.0))], motion="lagrange")],
                       Boundary("pressure", tuple(times), tuple(pressures)), Boundary("free"),
                       predictor="linearized", cfl=0.9)
    sim.run(ramp + 20 * transit)
    acc = {"t": sim.t, "rr": 0.0, "tt": 0.0, "T": 0.0}

    def on_step(s):
        dt = s.t - acc["t"]
        acc["t"] = s.t
        pr = s.pressures()
        acc["rr"] = acc["rr"] + dt * (s.W[:, 3] - pr)
        acc["tt"] = acc["tt"] + dt * (s.stt - pr)
        acc["T"] += dt

    sim.run(ramp + 220 * transit, on_step=on_step)
    r = 0.5 * (sim.rf[1:] + sim.rf[:-1])
    return r, acc["rr"] / acc["T"], acc["tt"] / acc["T"], a, b, p


@pytest.mark.parametrize("geometry", ["cylindrical", "spherical"])
def test_static_lame_solution(geometry):
    r, sigma_rr, sigma_tt, a, b, p = _lame_run(geometry)
    if geometry == "spherical":
        k = p * a**3 / (b**3 - a**3)
        srr, stt = k * (1 - b**3 / r**3), k * (1 + b**3 / (2 * r**3))
    else:
        k = p * a**2 / (b**2 - a**2)
        srr, stt = k * (1 - b**2 / r**2), k * (1 + b**2 / r**2)
    assert np.max(np.abs(sigma_rr - srr)) < 0.01 * p
    assert np.max(np.abs(sigma_tt - stt)) < 0.01 * p


def test_fluid_limit_converges_to_gas_dynamics():
    """mu = 0: a barotropic shock tube converges to its exact solution (verified independently)."""
    left, right = SideState(1.0), SideState(0.125)
    exact = solve(left, right, GAS, GAS, "exact")
    t = 0.15 * 1.0 / GAS.sound_speed(1.0)
    errs = []
    for n in (100, 200, 400):
        sim = Simulation1D("planar", [Block(GAS, -0.5, 0.5, n, [Region(-0.5, 0, left), Region(0, 0.5, right)])],
                           predictor="nonlinear")
        sim.run(t)
        pr = sim.profile()
        ex = exact.profile(pr["x"], t)
        errs.append(float(np.sum(np.abs(pr["rho"] - ex["rho"]) * np.diff(sim.rf))))
    assert errs[0] > errs[1] > errs[2] and math.log2(errs[1] / errs[2]) > 0.5, errs


def test_two_materials_with_a_lagrangian_interface():
    """Steel striking sand: the interface face moves with the contact; mass stays in each block."""
    steel, sand = preset("steel"), preset("sand")
    blocks = [Block(steel, -0.2, 0.0, 100, [Region(-0.2, 0.0, SideState(7800.0, u=100.0))], name="rod",
                    motion="redistribute"),
              Block(sand, 0.0, 0.4, 200, [Region(0.0, 0.4, SideState(1760.0))], name="sand", motion="redistribute")]
    sim = Simulation1D("planar", blocks, Boundary("free"), Boundary("transmitting"), predictor="nonlinear")
    m_rod = sim.cons[:100, 0].sum()
    sim.run(2e-5)
    assert sim.cons[:100, 0].sum() == pytest.approx(m_rod, rel=1e-13)
    x_if = sim.rf[100]
    assert 0.0 < x_if < 100.0 * 2e-5  # the interface moved into the sand, slower than the rod
    # contact stress of the decay at t = 0 against the exact oracle (nonlinear predictor)
    ex = solve(SideState(7800.0, u=100.0), SideState(1760.0), steel, sand, "exact")
    assert sim.FR[100, G.FR_SIGMA] == pytest.approx(ex.Sigma, rel=0.1)


def test_a_run_that_goes_bad_names_cell_step_and_time():
    sand = preset("sand")  # hurled against a wall far beyond any admissible compression
    sim = Simulation1D("planar", [Block(sand, 0.0, 1.0, 50, [Region(0, 1, SideState(1760.0, u=-4000.0))])],
                       Boundary("wall"), Boundary("transmitting"))
    with pytest.raises(SimulationError) as exc:
        sim.run(1e-3)
    msg = str(exc.value)
    assert "cell" in msg or "face" in msg
    assert "step" in msg and "t =" in msg
    assert exc.value.step >= 1


@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
def test_sand_pulled_apart_opens_a_void_and_the_run_goes_on(predictor):
    """No tension: a void opens; separated sand has no shear stiffness, empty cells stay tame."""
    sand = preset("sand")
    sim = Simulation1D("planar", [Block(sand, -1.0, 1.0, 100, [Region(-1, 0, SideState(1500.0, u=-1000.0)),
                                                             Region(0, 1, SideState(1500.0, u=1000.0))])],
                       predictor=predictor)
    sim.run(1e-3, max_steps=1000)
    assert sim.t == pytest.approx(1e-3) and sim.step < 300
    assert np.all(sim.W[45:55, 0] < 1e-6) and np.all(sim.aux[:, 0] == 0.0)  # the void, no tension
    full = sim.W[:, 0] > 1.0
    assert np.all(np.abs(sim.W[full, 1]) <= 1000.0 * (1 + 1e-9))
    assert np.all(np.abs(sim.W[~full, 1]) <= 1000.0 * (1 + 1e-3))  # void cells: the mean of their faces


def _acoustic_pulse_error(n, order, predictor="linearized"):
    """L1 density error of a small Gaussian pulse that splits into two (linear acoustics)."""
    from soilshock.solver import godunov1d as G

    mat = build_material(MaterialSpec(reference_density=1000.0, eos="linear", bulk_modulus=250e6,
                                      strength="elastic", shear_modulus=150e6), "elastic")
    rho0, eps, width = 1000.0, 1e-6, 0.05
    a = mat.longitudinal_speed(rho0)
    sim = Simulation1D("planar", [Block(mat, 0.0, 1.0, n, [Region(0, 1, SideState(rho0))])], predictor=predictor,
                       order=order)
    xc = 0.5 * (sim.rf[1:] + sim.rf[:-1])
    # cell averages of the pulse (Gauss-Legendre, 4 points), so the initial error is of high order
    gx, gw = np.polynomial.legendre.leggauss(4)
    h = np.diff(sim.rf)
    delta = sum(w * np.exp(-(((xc + 0.5 * h * x) - 0.5) / width) ** 2) for x, w in zip(gx, gw)) / 2
    sim.W[:, 0] = rho0 * (1 + eps * delta)
    sim.W[:, 5] = sim.W[:, 0]
    sim.W[:, 3] = -(4 * 150e6 / 3) * np.log(sim.W[:, 0] / rho0)  # elastic uniaxial path from rest
    sim.stt[:] = -0.5 * sim.W[:, 3]
    sim.from_primitive()
    t = 0.25 / a
    sim.run(t)
    exact = lambda x: 0.5 * (np.exp(-((x - 0.5 - a * t) / width) ** 2) + np.exp(-((x - 0.5 + a * t) / width) ** 2))
    ex = sum(w * exact(xc + 0.5 * h * x) for x, w in zip(gx, gw)) / 2
    return float(np.sum(np.abs((sim.W[:, 0] / rho0 - 1) / eps - ex) * h))


# measured (100/200/400 cells): order 1 gives 0.77, 0.86 (tending to 1); order 2 gives 1.63, 1.67,
# below 2 because the minmod limiter clips the pulse's extrema, as for any TVD reconstruction
@pytest.mark.parametrize("order,expected", [(1, 0.7), (2, 1.5)])
def test_order_of_accuracy_on_a_smooth_acoustic_pulse(order, expected):
    e = [_acoustic_pulse_error(n, order) for n in (100, 200, 400)]
    orders = [math.log2(e[0] / e[1]), math.log2(e[1] / e[2])]
    assert min(orders) > expected, (e, orders)


def test_second_order_is_more_accurate_on_table1():
    e1 = l1_errors(table1_run(400, "nonlinear"), EXACT, 1e-3)
    sim = Simulation1D("planar", [Block(TABLE1, -1.0, 1.0, 400, [Region(-1, 0, LEFT), Region(0, 1, RIGHT)])],
                       predictor="nonlinear", order=2)
    sim.run(1e-3)
    e2 = l1_errors(sim, EXACT, 1e-3)
    assert e2["u"] < 0.5 * e1["u"] and e2["sigma"] < 0.5 * e1["sigma"], (e1, e2)


@pytest.mark.parametrize("predictor", ["nonlinear", "adaptive"])
def test_second_order_deviator_behind_a_slow_overdriven_shock_converges(predictor):
    """Two table1 media meeting at 800 m/s: behind each overdriven shock s = -(2/3) Y exactly.

    The left shock moves at 53.5 m/s through the grid.  A reconstruction
    inside it overshoots and the slowly moving shock sheds that as acoustic
    noise, which unloads the yielded material behind it elastically and for
    good (the deviator is path-dependent): the deviator did not converge at
    order 2 (-9.48 .. -10 MPa at 400 cells, -9.58 .. -10 at 1600, measured
    before the flattening of strong shocks).
    """
    L, R = SideState(1000.0, u=800.0), SideState(1000.0)
    exact = solve(L, R, TABLE1, TABLE1, "exact")
    errs = {}
    for order in (1, 2):
        for n in (400, 1600):
            sim = Simulation1D("planar", [Block(TABLE1, -1.0, 1.0, n, [Region(-1, 0, L), Region(0, 1, R)])],
                               predictor=predictor, order=order)
            sim.run(1e-3)
            pr = sim.profile()
            ex = exact.profile(pr["x"], 1e-3)
            dx = np.diff(sim.rf)
            with np.errstate(under="ignore"):  # differences of denormal size ahead of the waves
                errs[order, n] = {q: float(np.sum(np.abs(pr[q] - ex[q]) * dx)) for q in ("u", "sigma", "s")}
            plateau = (pr["x"] > 0.1) & (pr["x"] < 0.35)  # between the left shock (0.0535) and the contact (0.4)
            assert np.allclose(ex["s"][plateau], -10e6, rtol=1e-12)
            if order == 2:
                # within 1 % of the yield limit everywhere behind the shock (first order: 0.3 %)
                assert np.max(np.abs(pr["s"][plateau] + 10e6)) < 0.1e6, (n, pr["s"][plateau].max())
    for q in ("u", "sigma", "s"):
        assert errs[2, 1600][q] < 0.6 * errs[2, 400][q], (q, errs)
        assert errs[2, 1600][q] < errs[1, 1600][q], (q, errs)


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
def test_products_expanding_into_a_near_vacuum_converge_to_the_exact_expansion(predictor, order):
    """TNT products at 1600 kg/m^3 next to 1e-6 kg/m^3 of them (the first step failed with the nonlinear
    predictor: the decay at the interface could not be solved).

    Truth: the exact decay (a fan to a contact 0.12 % short of the vacuum front 2 c0/(gamma - 1)).  The
    velocity of the near-empty tip is that of a vanishing mass, so the errors are taken in density and
    momentum; no cell may outrun the front.
    """
    g = preset("tnt-products")
    L, R = SideState(1600.0), SideState(1e-6)
    exact = solve(L, R, g, g, "exact")
    front = 2 * math.sqrt(3 * 12e9 / 1600.0) / (3 - 1)
    t = 1e-4
    errs = []
    for n in (200, 400):
        sim = Simulation1D("planar", [Block(g, -1.0, 1.0, n, [Region(-1, 0, L), Region(0, 1, R)])],
                           predictor=predictor, order=order)
        sim.run(t)
        pr = sim.profile()
        ex = exact.profile(pr["x"], t)
        dx = np.diff(sim.rf)
        assert np.all(pr["rho"] > 0) and np.all(np.abs(pr["u"]) <= front)
        errs.append([float(np.sum(np.abs(pr["rho"] - ex["rho"]) * dx)),
                     float(np.sum(np.abs(pr["rho"] * pr["u"] - ex["rho"] * ex["u"]) * dx))])
    assert errs[1][0] < 0.8 * errs[0][0] and errs[1][1] < 0.8 * errs[0][1], errs


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
def test_compressed_sand_next_to_a_near_void_stays_at_the_exact_contact_velocity(predictor, order):
    """Sand at 2000 kg/m^3 next to sand at 1e-3 kg/m^3 (separated: no pressure, no shear stiffness).

    Exact: the sand unloads through an elastic and a plastic fan to 44.67 m/s and stays together.
    Order 2 flung near-empty cells out at 176-205 m/s: its half step took the reloading speed of
    separated sand for a pressure slope.
    """
    sand = preset("sand")
    L, R = SideState(2000.0), SideState(1e-3)
    exact = solve(L, R, sand, sand, "exact")
    assert exact.U == pytest.approx(44.6675, rel=1e-5)
    errs = []
    for n in (200, 400):
        sim = Simulation1D("planar", [Block(sand, -1.0, 1.0, n, [Region(-1, 0, L), Region(0, 1, R)])],
                           predictor=predictor, order=order)
        sim.run(1e-3)
        pr = sim.profile()
        ex = exact.profile(pr["x"], 1e-3)
        assert np.max(pr["u"]) < 1.05 * exact.U, (n, np.max(pr["u"]))  # measured: 44.7 (order 1) .. 46.3
        errs.append(float(np.sum(np.abs(pr["rho"] * pr["u"] - ex["rho"] * ex["u"]) * np.diff(sim.rf))))
    assert errs[1] < 0.8 * errs[0], errs


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
def test_a_piston_into_the_table1_medium_gives_the_exact_state_behind_its_waves(predictor, order):
    """A velocity end at 50 m/s into table1 at rest; mass and momentum balance with its impulse and work.

    Truth: by symmetry the state behind the piston's waves is the contact of the exact decay of two
    media colliding at 2 u_p (its contact moves at u_p): Sigma = -31.7115 MPa, s = -10 MPa.
    """
    up = 50.0
    exact = solve(SideState(1000.0, u=2 * up), SideState(1000.0), TABLE1, TABLE1, "exact")
    assert exact.U == pytest.approx(up, rel=1e-12)
    sim = Simulation1D("planar", [Block(TABLE1, 0.0, 1.0, 400, [Region(0, 1, SideState(1000.0))],
                                        motion="redistribute")],
                       Boundary("velocity", velocities=(up,)), Boundary("transmitting"), predictor=predictor,
                       order=order)
    m0, p0 = sim.totals()
    acc = {"impulse": 0.0, "mass": 0.0, "work": 0.0, "t": 0.0}

    def on_step(s):
        dt = s.t - acc["t"]
        acc["t"] = s.t
        acc["impulse"] += -dt * (s.FR[-1, G.FR_MOMENTUM] - s.FR[0, G.FR_MOMENTUM])
        acc["mass"] += -dt * (s.FR[-1, G.FR_MASS] - s.FR[0, G.FR_MASS])
        acc["work"] += -dt * s.FR[0, G.FR_SIGMA] * up  # the piston's work on the medium

    sim.run(1e-3, on_step=on_step)
    assert sim.rf[0] == pytest.approx(up * 1e-3, rel=1e-12)  # the end face moves with the piston
    pr = sim.profile()
    sel = (pr["x"] > sim.rf[0] + 0.05) & (pr["x"] < 0.3)  # behind the plastic shock (0.35 m at 1 ms)
    assert np.allclose(pr["u"][sel], up, rtol=1e-4)
    assert np.allclose(pr["sigma"][sel], exact.Sigma, rtol=2e-4)
    assert np.max(np.abs(pr["s"][sel] + 10e6)) < 0.02e6, pr["s"][sel].max()  # order 1 next to the piston: 0.12 %
    m1, p1 = sim.totals()
    assert abs(m1 - (m0 + acc["mass"])) <= 1e-12 * m0
    assert abs(p1 - (p0 + acc["impulse"])) <= 1e-12 * (abs(acc["impulse"]) + m0 * up)
    # the piston's impulse is -Sigma t on its face; its work, -Sigma u_p t, is what the medium gained
    assert acc["impulse"] == pytest.approx(-exact.Sigma * 1e-3, rel=2e-3)
    ke = 0.5 * float(np.sum(sim.cons[:, 0] * sim.W[:, 1] ** 2))
    assert 0.3 * acc["work"] < ke < 0.7 * acc["work"]  # the rest is strain energy and plastic work


def test_a_spherical_cavity_expanding_at_constant_speed_is_the_elastic_solution():
    """Cavity wall (r = a) moving out at v0 = 1 mm/s into an elastic medium, spherical geometry.

    Truth: linear elasticity (small amplitude: the wall moves by 1e-6 a), the potential
    phi = f(t - (r - a)/c)/r with the wall condition d phi/dr = v0 at r = a:
    u(r, t) = v0 (a/r) e^(-c tau/a) + v0 (a/r)^2 (1 - e^(-c tau/a)), tau = t - (r - a)/c.
    """
    mat = build_material(MaterialSpec(reference_density=1000.0, eos="linear", bulk_modulus=250e6,
                                      strength="elastic", shear_modulus=150e6), "elastic")
    a, v0 = 0.1, 1e-3
    c = mat.longitudinal_speed(1000.0)
    t = 0.6 / c
    errs = []
    for n in (450, 900):
        sim = Simulation1D("spherical", [Block(mat, a, 1.0, n, [Region(a, 1.0, SideState(1000.0))],
                                             motion="redistribute")],
                           Boundary("velocity", velocities=(v0,)), Boundary("transmitting"), predictor="linearized")
        sim.run(t)
        pr = sim.profile()
        r = pr["x"]
        tau = t - (r - a) / c
        exact = np.where(tau > 0, v0 * (a / r) * np.exp(-c * np.maximum(tau, 0) / a)
                         + v0 * (a / r) ** 2 * (1 - np.exp(-c * np.maximum(tau, 0) / a)), 0.0)
        sel = r < a + 0.5  # behind the front (0.6 m out at t)
        errs.append(float(np.sum(np.abs(pr["u"][sel] - exact[sel]) * np.diff(sim.rf)[sel]) / (v0 * 0.5)))
        assert sim.rf[0] == pytest.approx(a + v0 * t, rel=1e-12)
    assert errs[1] < 0.03 and errs[1] < 0.75 * errs[0], errs


@pytest.mark.parametrize("geometry, predictor, order, left", [
    ("planar", "nonlinear", 1, "transmitting"), ("spherical", "linearized", 2, "symmetry"),
    ("cylindrical", "adaptive", 1, "wall")])
def test_the_sweep_in_chunks_on_threads_is_the_serial_sweep_bit_for_bit(monkeypatch, geometry, predictor, order,
                                                                         left):
    """Large 1D grids sweep in chunks on several threads (godunov_step_chunks): the same run as one sweep."""
    from soilshock.solver.core.threads import max_threads
    from soilshock.solver.godunov1d import simulation as S

    monkeypatch.setattr(S, "CELLS_PER_THREAD", 50)   # chunks of 200 cells for the test
    sand = preset("sand")
    a, b = SideState(2000.0, u=50.0), SideState(1760.0)
    runs = []
    for threads in (1, 2):
        sim = Simulation1D(geometry, [Block(sand, 0.0, 1.0, 400, [Region(0, 0.5, a), Region(0.5, 1, b)],
                                            motion="redistribute")], Boundary(left), Boundary("free"),
                           predictor=predictor, order=order, threads=threads)
        assert (sim._chunks() is not None) == (threads == 2 and max_threads() >= 2)
        sim.run(1.0, max_steps=80)
        runs.append(sim)
    one, two = runs
    assert np.array_equal(one.W, two.W) and np.array_equal(one.rf, two.rf) and np.array_equal(one.FR, two.FR)
    assert one.stable_dt() == two.stable_dt()
    assert np.abs(one.W[:, 1] - 50.0).max() > 1.0   # the waves did run
