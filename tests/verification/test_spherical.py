"""Spherical solver: Blake's pressurised cavity, and the explosion set-up's invariants."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from soilshock.io.case import load_case
from soilshock.materials import MaterialSpec, build_material
from soilshock.problems.explosion import run_explosion
from soilshock.riemann import SideState
from soilshock.solver import Block, Boundary, Region, Simulation1D

SAND_SPHERE = Path(__file__).resolve().parents[2] / "examples" / "explosion" / "sand_sphere.toml"


def blake_velocity(r, t, a, P, rho, K, mu):
    """Radial velocity of Blake's problem: a step pressure P in a spherical cavity of radius a.

    Displacement potential phi = f(tau)/r, tau = t - (r - a)/c, with
    f'' + 2 alpha f' + w0^2 f = -P a / rho, alpha = 2 b^2/(c a), w0 = 2 b / a
    (b^2 = mu/rho, c^2 = (K + 4 mu/3)/rho), f(0) = f'(0) = 0; the radial
    velocity is v = -f''(tau)/(c r) - f'(tau)/r^2 (Blake 1952).
    """
    c = math.sqrt((K + 4 * mu / 3) / rho)
    b2 = mu / rho
    alpha = 2 * b2 / (c * a)
    w0 = 2 * math.sqrt(b2) / a
    beta = math.sqrt(w0**2 - alpha**2)
    finf = -P * a**3 / (4 * mu)
    tau = t - (r - a) / c
    tau = np.maximum(tau, 0.0)
    e = np.exp(-alpha * tau)
    f1 = finf * (w0**2 / beta) * e * np.sin(beta * tau)
    f2 = finf * (w0**2 / beta) * e * (beta * np.cos(beta * tau) - alpha * np.sin(beta * tau))
    v = -f2 / (c * r) - f1 / r**2
    return np.where(t - (r - a) / c > 0, v, 0.0), c


def test_blake_pressurised_cavity():
    """A small pressure step in a spherical cavity of an elastic medium: gauges at 3a and 5a."""
    a, P, rho, K, mu = 0.1, 1e5, 2000.0, 2e9, 1e9
    mat = build_material(MaterialSpec(reference_density=rho, eos="linear", bulk_modulus=K, strength="elastic",
                                      shear_modulus=mu), "elastic")
    R = 12 * a
    n = 2200
    sim = Simulation1D("spherical", [Block(mat, a, R, n, [Region(a, R, SideState(rho))], motion="lagrange")],
                       Boundary("pressure", (0.0,), (P,)), Boundary("transmitting"), predictor="linearized", cfl=0.9)
    gauges = (3 * a, 5 * a)
    c = math.sqrt((K + 4 * mu / 3) / rho)
    t_end = (5 * a - a) / c + 4.05 * a / c  # 4 a/c of signal at the farther gauge
    hist = {g: [] for g in gauges}
    times = []

    def on_step(s):
        times.append(s.t)
        centres = 0.5 * (s.rf[1:] + s.rf[:-1])
        for g in gauges:
            hist[g].append(np.interp(g, centres, s.W[:, 1]))

    sim.run(t_end, on_step=on_step)
    t = np.asarray(times)
    for g in gauges:
        v = np.asarray(hist[g])
        ex, _ = blake_velocity(g, t, a, P, rho, K, mu)
        peak = np.max(np.abs(ex))
        # away from the front, which a first-order scheme smears over some 20 cells
        # (measured: 0.09 % of the peak 40 cells behind it at 3a with 2200 cells)
        after = t > (g - a) / c + 40 * (R - a) / n / c
        assert np.max(np.abs(v[after] - ex[after])) < 0.02 * peak, g
        # the history over 4 a/c from the arrival, front included, in L1 (first-order convergence
        # of the smeared front: at 3a 3.9 % with 1100 cells, 2.6 % with 2200, 1.8 % with 4400)
        win = (t > (g - a) / c) & (t < (g - a) / c + 4 * a / c)
        err = np.sum(np.abs(v - ex)[win]) / np.sum(np.abs(ex)[win])
        assert err < 0.04, (g, err)


def _sand_case(overrides=()):
    # (the example's gauges at 1.5 and 2 m lie beyond this 1 m domain: a gauge outside the grid is refused)
    return load_case(SAND_SPHERE, ["problem.time=0.1ms", "problem.layers.0.cells=8",
                                   "problem.layers.1.cells=120", "problem.layers.1.outer=1.0", "output.gauges=[]",
                                   *overrides])


def test_explosion_conserves_mass_to_round_off():
    case = _sand_case(["solver.predictor=linearized", "boundaries.right=wall"])
    from soilshock.problems.registry import simulation_from_case

    sim = simulation_from_case(case)
    m0 = sim.totals()[0]
    sim.run(1e-4)
    assert abs(sim.totals()[0] - m0) <= 1e-13 * m0


@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
def test_explosion_is_self_similar(predictor):
    """No rate dependence: doubling R0 (and every length) gives the same curves in r/R0 and t/R0."""
    h1 = run_explosion(_sand_case([f"solver.predictor={predictor}"]))
    h2 = run_explosion(_sand_case([f"solver.predictor={predictor}", "problem.time=0.2ms",
                                   "problem.layers.0.outer=0.2", "problem.layers.1.outer=2.0"]))
    assert h1.steps == h2.steps
    assert np.allclose(h2.t / 0.2, h1.t / 0.1, rtol=1e-9)
    for q in ("contact_pressure", "contact_velocity"):
        a, b = getattr(h1, q), getattr(h2, q)
        assert np.max(np.abs(a - b)) <= 0.01 * np.max(np.abs(a)), q
    assert np.allclose(h2.contact_radius / 0.2, h1.contact_radius / 0.1, rtol=1e-9)
