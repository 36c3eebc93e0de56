"""The 2D scheme at second order (MUSCL-Hancock, godunov2d/muscl.py) against independent truth.

Independent truth: the 1D order-2 scheme (itself verified in test_godunov1d.py) for plane
problems in 2D, to round-off; the 1D cylindrical and spherical schemes on fine grids for
round pulses on the 2D grid (which knows nothing of circles and spheres): the order of
convergence; the exact Table 1 solution along the axis; round-off invariants (geometric
conservation, well-balancing, conservation) on skewed moving grids and across a sliding
slide line.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from soilshock.materials import MaterialSpec, build_material, preset
from soilshock.riemann import SideState, solve
from soilshock.solver import godunov2d as G2
from soilshock.solver import Block, Boundary, Region, Region2D, Simulation1D, Simulation2D

from .test_godunov2d import _assert_every_row_is_the_1d_run, _table1_pair

TABLE1 = preset("table1")
HIGH = SideState.from_stress(TABLE1, 1360.0, -100e6)
LOW = SideState(1000.0)
EXACT = solve(HIGH, LOW, TABLE1, TABLE1, "exact")


@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
@pytest.mark.parametrize("along,geometry", [("x", "planar"), ("y", "planar"), ("x", "axisymmetric")])
def test_a_plane_problem_at_order_2_is_the_1d_order_2_scheme_to_round_off(predictor, along, geometry):
    """Table 1 between walls along x or y (planar), and along the axis (axisymmetric: a band next
    to the axis, the wave along x): every row equals the 1D planar order-2 run, slopes, half step,
    the face states' EOS and return, the flattening in the shock and all."""
    _assert_every_row_is_the_1d_run(*_table1_pair(predictor, along=along, geometry=geometry, order=2), along)


def test_table1_along_the_axis_at_order_2_converges_to_the_exact_solution_and_beats_order_1():
    """Table 1 along x on the axisymmetric grid (a band of 2 rows at the axis, walls): the L1
    errors of u and sigma against the exact elastoplastic solution at 1 ms are less than half of
    the first-order ones at 400 cells, as in 1D (verification.md 3)."""
    errors = {}
    for order in (1, 2):
        sim = Simulation2D("axisymmetric", TABLE1, (-1.0, 1.0, 400), (0.0, 0.01, 2),
                           [Region2D(-1, 0, -1, 1, HIGH, "x"), Region2D(0, 1, -1, 1, LOW, "x")],
                           predictor="nonlinear", order=order)
        sim.run(1e-3)
        xc, _ = sim.centres()
        x = xc[:, 0]
        ex = EXACT.profile(x, 1e-3)
        sig = sim.W[:, 0, G2.SXX] - sim.aux[:, 0, G2.AUX_P]
        dx = 2.0 / 400
        errors[order] = (float(np.sum(np.abs(sim.W[:, 0, G2.UX] - ex["u"])) * dx),
                         float(np.sum(np.abs(sig - ex["sigma"])) * dx))
    (u1, s1), (u2, s2) = errors[1], errors[2]
    assert u2 < 0.5 * u1 and s2 < 0.5 * s1, errors


ELASTIC = build_material(MaterialSpec(reference_density=1000.0, eos="linear", bulk_modulus=250e6,
                                      strength="elastic", shear_modulus=150e6), "elastic")
RHO0, EPS, WIDTH, L = 1000.0, 1e-6, 0.1, 0.8


def _pulse(r):
    return np.exp(-(r / WIDTH) ** 2)


def _round_pulse_reference(geometry, t):
    """The 1D run of a round pulse (cylindrical for planar 2D, spherical for axisymmetric) on 4000 cells."""
    ref = Simulation1D("cylindrical" if geometry == "planar" else "spherical",
                       [Block(ELASTIC, 0.0, L, 4000, [Region(0, L, SideState(RHO0))])],
                       Boundary("symmetry"), Boundary("wall"), predictor="linearized", order=2)
    rc = 0.5 * (ref.rf[1:] + ref.rf[:-1])
    ref.W[:, 0] = RHO0 * (1 + EPS * _pulse(rc))
    ref.W[:, 5] = ref.W[:, 0]
    ref.from_primitive()
    ref.run(t)
    return rc, (ref.W[:, 0] / RHO0 - 1) / EPS


def _round_pulse_error(geometry, n, order, reference, t):
    """L1 error (over r < 0.7, per volume) of the density of a round pulse centred at the origin.

    Planar: the quarter plane x, y > 0 between walls (the mirror images make the full pulse); axisymmetric:
    x > 0, the axis at y = 0, a wall at x = 0 (a sphere's half)."""
    sim = Simulation2D(geometry, ELASTIC, (0.0, L, n), (0.0, L, n), [Region2D(-9, 9, -9, 9, SideState(RHO0))],
                       boundaries={s: Boundary("wall") for s in ("left", "right", "bottom", "top")},
                       predictor="linearized", order=order)
    xc, yc = sim.centres()
    r = np.hypot(xc, yc)
    sim.W[:, :, G2.RHO] = RHO0 * (1 + EPS * _pulse(r))
    sim.W[:, :, G2.RHO_STAR] = sim.W[:, :, G2.RHO]
    sim.from_primitive()
    sim.run(t)
    r_ref, d_ref = reference
    err = np.abs((sim.W[:, :, G2.RHO] / RHO0 - 1) / EPS - np.interp(r, r_ref, d_ref))
    vol = sim.volumes()
    inside = r < 0.7
    return float(np.sum(err[inside] * vol[inside]) / np.sum(vol[inside]))


# measured (40, 80, 160 cells per 0.8 m; the pulse of width 0.1 m at 0.35 m from its centre): see
# docs/verification.md section 8.1
@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
def test_a_round_pulse_converges_at_second_order_in_both_geometries(geometry):
    """A small round Gaussian pulse (linear elasticity) centred at the origin of the 2D grid spreads as
    a cylindrical (planar) or spherical (axisymmetric) wave, against the 1D cylindrical or spherical
    order-2 scheme on 4000 cells: the L1 error falls at order >= 1.6 from 80 to 160 cells
    (order 1 under 1.2)."""
    t = 0.35 / ELASTIC.longitudinal_speed(RHO0)
    reference = _round_pulse_reference(geometry, t)
    for order, (lo, hi) in ((2, (1.6, 2.6)), (1, (0.5, 1.2))):
        e = [_round_pulse_error(geometry, n, order, reference, t) for n in (40, 80, 160)]
        rates = [math.log2(e[0] / e[1]), math.log2(e[1] / e[2])]
        assert lo <= rates[1] <= hi, (order, e, rates)
