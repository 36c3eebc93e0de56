"""The soil beside an expanding cavity (issue 15): what the first-order faces must get right.

In a volume-keeping radial flow, u r^nu = const, neighbouring cells differ in velocity by
-nu u dr / r without any compression.  A decay that reads that jump as a collision puts
Z |du| / 2 into the face stress, and on the stiff unloading branch of a compacted soil
(Z = rho a ~ 1e7 Pa s/m) the cells were left ~rho a dr nu u / (2 r) less compressed than their
faces: beside the charge of Fig. 3 more than the whole pressure, so the soil came apart while
the contact still carried 120 MPa.  The faces now see each cell's velocity along that flow
(godunov1d.kernels.divergence_free_velocity; docs/models.md section 13.2, verification.md 6).

The truths checked here: the radial stress is continuous across the charge-soil contact; a
compacted soil moved uniformly across a redistributed grid keeps its state exactly, and a
memory jump in it keeps the pressure uniform; a divergence-free flow of compacted soil keeps
its stress; the near field of Fig. 3 converges under refinement.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from soilshock.io.case import load_case
from soilshock.materials import preset
from soilshock.problems.registry import simulation_from_case
from soilshock.riemann import SideState
from soilshock.riemann import state as Q
from soilshock.solver import Block, Boundary, Region, Simulation1D
from soilshock.solver import godunov1d as G

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "examples" / "explosion" / "sand_sphere.toml"

SAND = preset("sand")
RHO_STAR = 2650.0   # compacted by ~4 GPa (the soil beside the charge of Fig. 3 reaches 2650-2690)
P0 = 50e6           # unloaded to 50 MPa: 2 kg/m^3 above its separation density on a 24 MPa/(kg/m^3) branch


def _on_branch(p: float, rho_star: float) -> float:
    """The density at pressure p on the unloading branch from rho_star."""
    return brentq(lambda r: SAND.pressure(r, rho_star) - p, 0.8 * rho_star, rho_star, xtol=1e-12)


def _fig3(overrides=(), face_velocity="divergence_free"):
    case = load_case(CASE, list(overrides))
    sim = simulation_from_case(case)
    sim.face_velocity = face_velocity
    return sim, case.problem.layers[0].cells


def _stress_at_contact(sim, f: int) -> tuple[float, float]:
    """(contact stress Sigma, the soil's sigma_rr extrapolated to the contact from its first two cells)."""
    rc = 0.5 * (sim.rf[f:f + 2] + sim.rf[f + 1:f + 3])
    sig = sim.W[f:f + 2, Q.S] - sim.aux[f:f + 2, G.AUX_P]
    return float(sim.FR[f, G.FR_SIGMA]), float(sig[0] + (sig[1] - sig[0]) * (sim.rf[f] - rc[0]) / (rc[1] - rc[0]))


@pytest.mark.parametrize("predictor", ["nonlinear", "linearized"])
def test_the_soil_beside_the_charge_carries_the_contact_stress(predictor):
    """Fig. 3 as shipped: sigma_rr of the soil at the contact equals the contact stress within 3 %.

    Measured (nonlinear / linearized): within 0.6-2.0 % / 0.2-2.2 % from 0.05 to 1 ms.  With
    the cell velocities at the faces the soil read 2.8 MPa against the contact's 124 MPa at
    0.1 ms (nonlinear; 0 linearized) and was apart from then on.
    """
    sim, f = _fig3([f"solver.predictor={predictor}"])
    for t in (5e-5, 1e-4, 2e-4, 5e-4):
        sim.run(t)
        contact, soil = _stress_at_contact(sim, f)
        assert contact < -1e6
        assert abs(soil - contact) <= 0.03 * abs(contact), (t, contact, soil)
    old, f = _fig3([f"solver.predictor={predictor}"], face_velocity="cell")
    old.run(1e-4)
    contact, soil = _stress_at_contact(old, f)
    assert abs(soil - contact) > 0.5 * abs(contact)  # the defect of issue 15, which this test sees


def _planar_soil(regions_left, state_right, u):
    """Two redistributed blocks of sand between fixed transmitting ends; their interface moves with u."""
    return Simulation1D("planar", [Block(SAND, 0.0, 0.5, 50, regions_left, motion="redistribute"),
                                   Block(SAND, 0.5, 1.0, 50, [Region(0.5, 1.0, state_right)], motion="redistribute")],
                        Boundary("transmitting"), Boundary("transmitting"))


def test_a_uniform_compacted_soil_moved_across_a_redistributed_grid_keeps_its_pressure_and_memory():
    """u = 100 m/s through faces that move at 0..100 m/s: every cell keeps rho, rho*, p, u to round-off.

    The pressure is a stiff function of the density here (dp/drho = 24 MPa per kg/m^3): a mixing
    error of 1e-9 in density would show as 60 kPa.
    """
    rho = _on_branch(P0, RHO_STAR)
    st = SideState(rho, u=100.0, rho_star=RHO_STAR)
    sim = _planar_soil([Region(0.0, 0.5, st)], st, 100.0)
    for _ in range(300):
        sim.advance(sim.stable_dt())
    assert sim.rf[50] - 0.5 > 0.025  # the interface, and the faces with it, moved by half a cell or more
    stiffness = rho * SAND.sound_speed(rho, RHO_STAR) ** 2  # rho dp/drho
    assert np.max(np.abs(sim.W[:, Q.RHO] - rho)) <= 1e-12 * rho
    assert np.max(np.abs(sim.W[:, Q.RHO_STAR] - RHO_STAR)) <= 1e-12 * RHO_STAR
    assert np.max(np.abs(sim.pressures() - P0)) <= 1e-12 * stiffness
    assert np.max(np.abs(sim.W[:, Q.U] - 100.0)) <= 1e-9


def test_a_memory_jump_moved_across_a_redistributed_grid_keeps_the_pressure_uniform():
    """Soils of rho* 2650 and 2400 at the same 50 MPa and 100 m/s: the jump translates, p stays 50 MPa.

    The donor-cell transport of M rho* mixes the two states in the cells the jump crosses; at the
    same pressure the mixture stays on a branch at that pressure to within 0.15 MPa (0.3 %), with
    densities 2499 and 2202 kg/m^3 that would each be 7 GPa off on the other's branch.  So the
    transport of the memory is not what unloaded the soil of Fig. 3.
    """
    rs2 = 2400.0
    a = SideState(_on_branch(P0, RHO_STAR), u=100.0, rho_star=RHO_STAR)
    b = SideState(_on_branch(P0, rs2), u=100.0, rho_star=rs2)
    sim = _planar_soil([Region(0.0, 0.25, a), Region(0.25, 0.5, b)], b, 100.0)
    for _ in range(300):
        sim.advance(sim.stable_dt())
    mixed = (sim.W[:, Q.RHO_STAR] < RHO_STAR - 1.0) & (sim.W[:, Q.RHO_STAR] > rs2 + 1.0)
    assert mixed.sum() >= 3  # the jump was smeared over cells: they hold mixtures
    assert np.max(np.abs(sim.pressures() - P0)) <= 0.01 * P0


def _shell(n: int, face_velocity: str, t_end: float = 2e-5):
    """A spherical shell of compacted sand, 0.2-0.4 m, in the volume-keeping flow u = 20 m/s (0.2/r)^2.

    Both surfaces are loaded with 50 MPa and move with the material.
    """
    r0, r1 = 0.2, 0.4
    st = SideState(_on_branch(P0, RHO_STAR), rho_star=RHO_STAR)
    sim = Simulation1D("spherical", [Block(SAND, r0, r1, n, [Region(r0, r1, st)], motion="redistribute")],
                       Boundary("pressure", (0.0,), (P0,)), Boundary("pressure", (0.0,), (P0,)),
                       face_velocity=face_velocity)
    rc = 0.5 * (sim.rf[:-1] + sim.rf[1:])
    sim.W[:, Q.U] = 20.0 * (r0 / rc) ** 2
    sim.from_primitive()
    sim.run(t_end)
    return sim


def test_a_divergence_free_flow_of_compacted_soil_keeps_its_radial_stress():
    """No volume changes, so sigma_rr stays at the -50 MPa of both surfaces (within 1 MPa: the
    flow's deceleration needs a gradient of 0.5 MPa across the shell), at any resolution.

    With the cell velocities at the faces the cells lost 9.7, 5.4, 3.2 MPa at 25, 50, 100 cells
    (first order: the offset rho a dr nu u / (2 r) is 10.8, 5.4, 2.7 MPa at the inner surface).
    The deviator grows as in uniaxial strain, s_rr = -4 mu u t / r (e_rr = -2 u / r, no volume
    change), which the cells reproduce.
    """
    for n in (25, 50):
        sim = _shell(n, "divergence_free")
        sigma = sim.W[:, Q.S] - sim.pressures()
        assert np.max(np.abs(sigma + P0)) <= 1e6, (n, sigma.min(), sigma.max())
        rc = 0.5 * (sim.rf[:-1] + sim.rf[1:])
        s_exact = -4.0 * SAND.shear_modulus * sim.W[:, Q.U] * sim.t / rc
        assert np.max(np.abs(sim.W[:, Q.S] - s_exact)) <= 0.05 * np.max(np.abs(s_exact))
    sigma_old = [np.max(np.abs(s.W[:, Q.S] - s.pressures() + P0)) for s in (_shell(n, "cell") for n in (25, 50))]
    assert sigma_old[0] > 5e6 and 1.5 < sigma_old[0] / sigma_old[1] < 2.5  # the first-order offset, seen


def _near_field(scale: int, t: float = 1e-4):
    """sigma_rr, rho*, u of the soil against the mass coordinate from the contact (Fig. 3 at ``scale`` x cells)."""
    sim, f = _fig3([f"problem.layers.0.cells={25 * scale}", f"problem.layers.1.cells={725 * scale}"])
    m0 = np.concatenate([[0.0], np.cumsum(sim.cons[f:, 0])])
    m_window = float(np.interp(0.2, sim.rf[f:], m0))  # the soil that lay within 0.1 m of the charge
    sim.run(t)
    m = np.concatenate([[0.0], np.cumsum(sim.cons[f:, 0])])
    mc = 0.5 * (m[:-1] + m[1:])
    fields = {"sigma": sim.W[f:, Q.S] - sim.aux[f:, G.AUX_P], "rho_star": sim.W[f:, Q.RHO_STAR], "u": sim.W[f:, Q.U]}
    return mc, fields, m_window, -float(sim.FR[f, G.FR_SIGMA])


def test_the_near_field_of_fig3_converges_under_refinement():
    """The soil within 0.1 m of the charge at 0.1 ms, on 1, 2, 4 times the case's cells, by material point.

    The stress is a result from the case's own grid on: its fields differ by 0.9 and 1.0 MPa
    (L1 mean) between successive grids, under 1 % of the 120 MPa at the contact (with the cell
    velocities at the faces: 25.8 and 16.6 MPa).  The memory and the velocity, which the shock of
    the first microseconds sets, converge at the order of a first-order scheme through a shock:
    measured 0.94 / 0.79 (rho*) and 0.60 / 0.64 (u).
    """
    runs = {s: _near_field(s) for s in (1, 2, 4)}
    mq = np.linspace(0.0, runs[1][2], 402)[1:-1]
    contact = runs[1][3]

    def diffs(q):
        prof = {s: np.interp(mq, runs[s][0], runs[s][1][q]) for s in runs}
        return [float(np.mean(np.abs(prof[a] - prof[2 * a]))) for a in (1, 2)]

    d_sigma = diffs("sigma")
    assert max(d_sigma) <= 0.02 * contact, d_sigma
    for q in ("rho_star", "u"):
        d = diffs(q)
        assert np.log2(d[0] / d[1]) >= 0.5, (q, d)
