"""The principal tension cut-off (issue 11 item 3) and Coulomb friction on slide lines (item 4).

Independent truth: the 1D scheme for a plane wave in sand (no lateral stress of the 2D run may
pull where the 1D one carries none: both obey sigma_k <= -p_cut); the closed form of the
projection on a few deviators; the momentum balance of a block sliding on sand under a constant
normal load (its mean velocity falls at T / (rho H), T = mu |Sigma|, or the sand's shear strength
Y(p)/sqrt(3) where that is less).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from soilshock.materials import preset
from soilshock.riemann import SideState
from soilshock.solver import godunov2d as G2
from soilshock.solver import Block, Boundary, Region, Region2D, Simulation1D, Simulation2D
from soilshock.solver.core.plasticity import principal_tension_cutoff

SAND = preset("sand")
STEEL = preset("steel")


def test_the_cut_off_projects_the_principal_deviator_keeping_its_trace_and_axes():
    """sigma = s - p: eigenvalues of s above p - p_cut are set to it, the others share the excess."""
    # uniaxial compression along x at p = 0.1 MPa: s_yy = s_zz = 0.3 MPa > p pull; both cut to p, s_xx = -2p
    a, b, c, d, cut = principal_tension_cutoff(0.1e6, 0.0, -0.6e6, 0.3e6, 0.3e6, 0.0)
    assert cut and (a, b, c, d) == pytest.approx((-0.2e6, 0.1e6, 0.1e6, 0.0), abs=1e-6)
    # one tensile eigenvalue on rotated axes (45 degrees): s = diag(0.5, -0.2, -0.3) MPa rotated, p = 0.2 MPa
    l1, l2, l3, p = 0.5e6, -0.2e6, -0.3e6, 0.2e6
    s1, s2, s12 = 0.5 * (l1 + l2), 0.5 * (l1 + l2), 0.5 * (l1 - l2)
    a, b, c, d, cut = principal_tension_cutoff(p, 0.0, s1, s2, l3, s12)
    # l1 -> 0.2, the excess 0.3 shared: l2 -> -0.05, l3 -> -0.15; the axes kept
    assert cut and (a, b, c, d) == pytest.approx((0.075e6, 0.075e6, -0.15e6, 0.125e6), abs=1e-6)
    assert a + b + c == pytest.approx(s1 + s2 + l3, abs=1e-6)
    # at the cut-off pressure nothing remains; inside nothing changes; no cut-off, nothing either
    assert principal_tension_cutoff(0.0, 0.0, -0.6e6, 0.3e6, 0.3e6, 0.1e6)[:4] == pytest.approx((0, 0, 0, 0))
    assert principal_tension_cutoff(1e6, 0.0, -0.6e6, 0.3e6, 0.3e6, 0.0) == (-0.6e6, 0.3e6, 0.3e6, 0.0, False)
    assert principal_tension_cutoff(0.0, -1e300, -0.6e6, 0.3e6, 0.3e6, 0.0)[4] is False


def _sand_plane_wave(cutoff, order):
    n = 200
    s1 = Simulation1D("planar", [Block(SAND, 0.0, 0.2, n, [Region(0, 0.2, SideState(1760.0))], motion="redistribute")],
                      Boundary("velocity", velocities=(100.0,)), Boundary("wall"), predictor="nonlinear",
                      order=order, tension_cutoff=cutoff)
    s2 = Simulation2D("planar", SAND, (0.0, 0.2, n), (0.0, 0.002, 2), [Region2D(-1, 1, -1, 1, SideState(1760.0))],
                      boundaries={"left": Boundary("velocity", velocities=(100.0,)), "right": Boundary("wall"),
                                  "bottom": Boundary("wall"), "top": Boundary("wall")}, predictor="nonlinear",
                      order=order, tension_cutoff=cutoff, motion="surfaces")
    for _ in range(250):
        dt = min(s1.stable_dt(), s2.stable_dt())
        s1.advance(dt)
        s2.advance(dt)
    return s1, s2


@pytest.mark.parametrize("order", [1, 2])
def test_a_plane_wave_in_sand_is_the_1d_run_again_with_the_principal_cut_off(order):
    """A piston at 100 m/s into sand between walls (open issue 0): with the cut-off on the principal
    stresses (both schemes) every row of the 2D run is the 1D run to round-off and no lateral stress
    pulls; with the cut-off at the faces only, the row faces separate behind the front where the
    sand's lateral stress s_yy - p > 0 (low pressure: the power law's zero slope), and the 2D run
    leaves the 1D one."""
    s1, s2 = _sand_plane_wave("principal", order)
    scale = np.max(np.abs(s1.W[:, 3]))
    # measured: s_xx 2.4e-13, u 5.5e-14, rho 2.9e-13 (order 1); 9.3e-11, 4.8e-11, 6.6e-12 (order 2: the
    # round-off of the two cut-offs' arithmetic -- 2D eigenvalues, 1D components -- through the limiter)
    tol, tol_rho = (1e-12, 1e-12) if order == 1 else (3e-10, 3e-11)
    for row in range(2):
        assert np.max(np.abs(s2.W[:, row, G2.SXX] - s1.W[:, 3])) <= tol * scale
        assert np.max(np.abs(s2.W[:, row, G2.UX] - s1.W[:, 1])) <= tol * 100.0
        assert np.max(np.abs(s2.W[:, row, G2.RHO] - s1.W[:, 0])) <= tol_rho * 1760.0
    assert np.max(np.abs(s2.W[:, :, G2.UY])) < 1e-9
    for sig in (s2.W[:, :, G2.SYY] - s2.aux[:, :, G2.AUX_P], s2.W[:, :, G2.STT] - s2.aux[:, :, G2.AUX_P],
                s1.stt - s1.aux[:, 0]):
        assert sig.max() <= 1e-9 * scale
    assert s1.rf[0] > 0.004 and s1.W[:, 1].max() > 90.0   # the piston did drive the sand
    # the cut-off at the faces only (measured: 2.6e-4 and 2.6e-5 of s_xx; laterally 0.05-0.12 MPa of tension)
    f1, f2 = _sand_plane_wave("faces", order)
    assert np.max(np.abs(f2.W[:, 0, G2.SXX] - f1.W[:, 3])) > 1e-5 * scale
    assert (f1.stt - f1.aux[:, 0]).max() > 0.02e6 and (f2.W[:, :, G2.SYY] - f2.aux[:, :, G2.AUX_P]).max() > 0.02e6


def _block_on_sand(mu, v0=10.0, top="wall", order=1):
    """A steel layer 2 mm thick sliding at v0 over sand 10 mm deep, both at the pressure P of sand at
    1800 kg/m^3 (hydrostatic, held by walls above and below: no grid motion along x, which a loaded
    Lagrangian top dragged along by the steel would bring); transmitting sides (uniform along x)."""
    p = SAND.pressure(1800.0)
    rho_s = brentq(lambda r: STEEL.pressure(r) - p, 7000.0, 8500.0, xtol=1e-12)
    regions = [Region2D(-1, 1, -1, 0.0, SideState(1800.0), material=SAND),
               Region2D(-1, 1, 0.0, 1, SideState(rho_s, u=v0), material=STEEL)]
    sim = Simulation2D("planar", SAND, (0.0, 0.004, 4), (-0.010, 0.002, 12), regions,
                       boundaries={"left": Boundary("transmitting"), "right": Boundary("transmitting"),
                                   "bottom": Boundary("wall"), "top": Boundary(top)},
                       predictor="nonlinear", motion="surfaces", slide_y=0.0, slide_friction=mu, order=order)
    return sim, p, rho_s


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("mu, t_end", [(0.2, 60e-6), (2.0, 40e-6)])
def test_a_block_sliding_on_sand_decelerates_as_the_friction_predicts(mu, t_end, order):
    """Coulomb friction: the steel's mean velocity falls at T / (rho_s H), T = mu P (mu = 0.2), or the
    sand's shear strength Y(P)/sqrt(3) where mu P exceeds it (mu = 2).

    Measured: 8.29176 against 8.29200 m/s at mu = 0.2 (1.4e-4 of the loss), 5.17 against 5.15 at
    mu = 2 (the sand's pressure at the contact, and so its strength, moves by 0.3 % as the shear wave
    it carries goes down).  At mu = 2 the run ends at 40 us: the shear wave comes back from the wall
    below at about 44 us, the sand at the contact takes the steel's velocity and the contact sticks.
    """
    v0, H = 10.0, 0.002
    sim, p, rho_s = _block_on_sand(mu, v0, order=order)
    steel = sim.mid == sim.materials.index(STEEL)
    sim.run(t_end)
    strength = float(SAND.yield_stress(p)) / math.sqrt(3.0)
    T = min(mu * p, strength)
    mean_u = float(np.sum(sim.cons[:, :, 1][steel]) / np.sum(sim.cons[:, :, 0][steel]))
    expected = v0 - T * t_end / (rho_s * H)
    assert expected < v0 - 0.5  # the friction is measurable
    assert mean_u == pytest.approx(expected, abs=0.01 * (v0 - expected)), (mean_u, expected)
    js = sim.slide_j
    tau = np.abs(sim.FJ[:, js, G2.F_TAU])
    sig = np.abs(sim.FJ[:, js, G2.F_SIGMA])
    assert np.all(sim.W[:, js + 1, G2.UX] > sim.W[:, js - 1, G2.UX] + 0.1)   # still sliding
    if mu * p < strength:   # the Coulomb law itself, on the contact's own normal stress
        np.testing.assert_allclose(tau, mu * sig, rtol=1e-12)
    else:                   # the softer side's strength
        assert np.all(tau < 0.9 * mu * sig)
        np.testing.assert_allclose(tau, strength, rtol=0.01)


def test_without_friction_the_block_keeps_its_velocity():
    sim, _, _ = _block_on_sand(0.0)
    steel = sim.mid == sim.materials.index(STEEL)
    sim.run(60e-6)
    assert np.max(np.abs(sim.W[:, :, G2.UX][steel] - 10.0)) < 1e-9


def test_bad_friction_and_cut_off_input_is_named():
    """Case files and the Python set-up refuse them naming the key."""
    from pathlib import Path

    from soilshock.io.case import CaseError, load_case

    examples = Path(__file__).resolve().parents[2] / "examples"
    plate = examples / "plate" / "plate_on_sand.toml"
    text = "\n".join(ln for ln in plate.read_text().splitlines() if not ln.startswith("slide_y"))
    for case, override, words in (
            (plate, "problem.slide_friction=-0.1", "problem.slide_friction"),
            (examples / "rod_impact" / "fig4.toml", "problem.slide_line=false", "needs slide_line = true"),
            (examples / "rod_impact" / "fig4.toml", 'solver.tension_cutoff="pull"', "solver.tension_cutoff")):
        extra = ["problem.slide_friction=0.3"] if "slide_line" in override else []
        with pytest.raises(CaseError, match=words.replace(".", r"\.")):
            load_case(case, [override] + extra)
    with pytest.raises(CaseError, match="needs slide_y"):
        import tempfile

        with tempfile.TemporaryDirectory() as d:
            path = Path(d) / "plate.toml"
            path.write_text(text)
            load_case(path, ["problem.slide_friction=0.3"])
    region = [Region2D(-1, 1, -1, 1, SideState(1800.0))]
    for kw, name in (({"slide_friction": float("nan")}, "slide_friction"), ({"slide_friction": -1.0}, "slide_friction"),
                     ({"tension_cutoff": "pull"}, "tension_cutoff"), ({"order": 3}, "order"),
                     ({"slide_friction": 0.2}, "slide_friction.*slide_y")):
        with pytest.raises(ValueError, match=name):
            Simulation2D("planar", SAND, (0, 1, 4), (0, 1, 4), region, **kw)
    with pytest.raises(ValueError, match="tension_cutoff"):
        Simulation1D("planar", [Block(SAND, 0.0, 1.0, 4, [Region(0, 1, SideState(1800.0))])], Boundary("wall"),
                     Boundary("wall"), tension_cutoff="pull")
