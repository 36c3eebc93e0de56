"""The steel rod striking sand (Fig. 4), axisymmetric 2D, against the 1D decay and the paper's observation.

Independent truth: the first contact force is the decay of steel at the
impact velocity against sand at rest, a 1D problem (the 2D face decay must
give it exactly, times the rod's end area); the paper's report that the
predictors differ by more than 3x at t = 0 and agree by 2 us.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from soilshock.materials import preset
from soilshock.problems.rod_impact import RodImpact, contact_force, rod_impact_simulation, run_rod_impact
from soilshock.riemann import SideState, solve
from soilshock.solver import godunov2d as G2


@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
def test_the_first_contact_force_is_the_decay_of_steel_on_sand(predictor):
    """Every contact face but the outermost decays as the 1D problem; the force is that times pi R^2.

    The outermost face ends at the rod's edge, whose node also follows the
    rod's side and the sand's free surface: its half-step face leans a
    little, so its Sigma and the end's area differ from the 1D ones by about
    1e-7 at the first step.
    """
    case = RodImpact(velocity=200.0, cell=1e-3, predictor=predictor)
    sim = rod_impact_simulation(case)
    sim.advance(sim.stable_dt())
    steel, sand = preset("steel"), preset("sand")
    sigma = solve(SideState(steel.reference_density, u=200.0), SideState(sand.reference_density), steel, sand,
                  predictor).Sigma
    contact = sim.CI == G2.FACE_INTERFACE
    faces = sim.FI[:, :, G2.F_SIGMA][contact]
    assert len(faces) == round(case.rod_radius / case.cell)
    assert np.max(np.abs(faces[:-1] / sigma - 1.0)) < 1e-12
    assert abs(faces[-1] / sigma - 1.0) < 1e-5
    assert contact_force(sim) == pytest.approx(-sigma * math.pi * case.rod_radius ** 2, rel=1e-5)


def test_cells_graded_to_the_rod_edge_keep_the_first_contact_force_and_the_section():
    """edge_cell: radial cells shrinking to the rod's radius (geometrically, on both sides) end at the
    axis, the rod's radius and the soil's radius exactly; the first step's contact force is still the
    1D decay times pi R^2 (every end face but the outermost, to round-off), and the section five
    diameters up reads the uniform grid's force (the bar wave: 1D across the rod)."""
    from soilshock.problems.rod_impact import graded_radii, section_force

    y = graded_radii(0.01, 0.04, 1e-3, 0.125e-3, 1.15)
    dy = np.diff(y)
    assert y[0] == 0.0 and y[-1] == 0.04 and np.any(y == 0.01)
    k = int(np.flatnonzero(y == 0.01)[0])
    assert dy[k - 1] == pytest.approx(0.125e-3) and dy[k] == pytest.approx(0.125e-3)
    assert np.all(dy > 0) and dy.max() <= 1e-3 * (1 + 1e-12)
    assert np.all(dy[1:] / dy[:-1] <= 1.15 * (1 + 1e-9)) and np.all(dy[:-1] / dy[1:] <= 1.15 * (1 + 1e-9))

    case = RodImpact(velocity=200.0, cell=1e-3, edge_cell=0.25e-3)
    sim = rod_impact_simulation(case)
    sim.advance(sim.stable_dt())
    steel, sand = preset("steel"), preset("sand")
    sigma = solve(SideState(steel.reference_density, u=200.0), SideState(sand.reference_density), steel, sand,
                  "nonlinear").Sigma
    faces = sim.FI[:, :, G2.F_SIGMA][sim.CI == G2.FACE_INTERFACE]
    assert len(faces) > round(case.rod_radius / case.cell)
    assert np.max(np.abs(faces[:-1] / sigma - 1.0)) < 1e-12
    assert contact_force(sim) == pytest.approx(-sigma * math.pi * case.rod_radius ** 2, rel=1e-5)
    # a radius that is no whole number of cells: the rod still fills r < R, the slide line lies at R
    odd = rod_impact_simulation(RodImpact(velocity=200.0, cell=3e-3, edge_cell=1e-3))
    xc, yc = odd.centres()
    rod_side = xc < 0.0
    steel = [m.name for m in odd.materials].index("steel")
    assert np.all(odd.mid[rod_side & (yc < 0.01)] == steel) and np.all(odd.mid[rod_side & (yc > 0.01)] < 0)
    assert odd.Y[0, odd.slide_j] == pytest.approx(0.01)
    graded = run_rod_impact(RodImpact(velocity=200.0, cell=1e-3, edge_cell=0.5e-3), 9e-6)
    uniform = run_rod_impact(RodImpact(velocity=200.0, cell=1e-3), 9e-6)
    assert graded.stopped is None and uniform.stopped is None
    # the bar wave reaches the section (100 mm up) at about 20 us: before it, nothing there
    assert abs(graded.section[-1]) < 1e-3 * abs(graded.contact[-1])
    assert graded.contact[-1] == pytest.approx(uniform.contact[-1], rel=0.02)


def test_the_predictors_differ_threefold_at_first_and_agree_by_two_microseconds():
    """The paper's Fig. 4: more than 300 % apart at t = 0, equal by 2 us; closer on a finer grid."""
    gaps = []
    for cell in (1e-3, 0.5e-3):
        runs = {p: run_rod_impact(RodImpact(velocity=200.0, cell=cell, predictor=p), 2.2e-6)
                for p in ("nonlinear", "linearized")}
        a, b = runs["nonlinear"], runs["linearized"]
        assert a.stopped is None and b.stopped is None
        assert a.contact[0] / b.contact[0] > 3.0
        gaps.append(abs(np.interp(2e-6, a.t, a.contact) / np.interp(2e-6, b.t, b.contact) - 1.0))
    assert gaps[0] < 0.05, gaps
    assert gaps[1] < 0.5 * gaps[0], gaps


def test_the_rod_penetrates_and_the_section_five_diameters_up_reads_the_contact_force():
    """The paper's "inverse experiment": the force from the stresses across the rod five diameters
    from its end is the resistance. With the slide line the run goes on past where the grid folded
    without it (about four cells of penetration). The section force then equals the contact force
    one bar-wave transit earlier (0.1 m / sqrt(E / rho) = 19.7 us), within 3 %. The rod is slowed
    by little, so it penetrates nearly V t."""
    case = RodImpact(velocity=200.0, cell=2e-3)
    hist = run_rod_impact(case, 70e-6)
    assert hist.stopped is None
    delay = 0.1 / math.sqrt(200e9 / 7800.0)
    for t in (45e-6, 55e-6, 65e-6, 70e-6):
        section = np.interp(t, hist.t, hist.section)
        earlier = np.interp(t - delay, hist.t, hist.contact)
        assert section == pytest.approx(earlier, rel=0.03), (t, section, earlier)
    assert 0.95 * 200.0 * 70e-6 < hist.penetration[-1] < 200.0 * 70e-6
    assert hist.penetration[-1] > 6.0 * case.cell  # past the fold below


def test_without_the_slide_line_the_grid_folds_at_the_rods_edge():
    """The reason for the slide line: the node at the rod's corner follows the rod, the soil's surface
    nodes beside it do not, and the one row of soil cells between them folds."""
    hist = run_rod_impact(RodImpact(velocity=200.0, cell=2e-3, slide=False, predictor="linearized"), 80e-6)
    assert hist.stopped is not None and "smallest cell" in hist.stopped
    # 5.5 cells (about four before the material surfaces' cells deformed with their faces' own motion,
    # faces.face_flux): the fold, not its exact step, is the point
    assert hist.penetration[-1] < 6.0 * 2e-3


def test_a_zig_zag_of_the_slide_line_ahead_of_the_rod_does_not_grow():
    """Ahead of the rod the soil flows across the slide line; its lower row's nodes there move with the
    row's held nodes (motion.py), not with the upper row's node of their column, which follows the line
    at another x. A zig-zag of 1 % of a cell put into the line ahead of the rod then stays as it is; with
    the column rule it grew 1.67-fold in 30 us on 1 mm cells (and, from round-off on 0.5 mm cells in deep
    sand, folded the grid at 50-58 us: verification.md 8.6)."""
    cell = 1e-3
    sim = rod_impact_simulation(RodImpact(cell=cell, sand_depth=0.2))
    js = sim.slide_j
    ahead = np.where(sim.X[:, js] > 0.01)[0]
    sim.Y[ahead, js] += 0.01 * cell * (-1.0) ** np.arange(len(ahead))
    sim.Y[:, js + 1] = np.interp(sim.X[:, js + 1], sim.X[:, js], sim.Y[:, js])

    def zig_zag():
        lo = sim.Y[:, js]
        d2 = lo[2:] - 2.0 * lo[1:-1] + lo[:-2]
        return float(np.abs(d2[sim.X[1:-1, js] > 0.03]).max()) / 4.0   # (the rod's end stays below 7 mm)

    start = zig_zag()
    assert start == pytest.approx(0.01 * cell, rel=1e-6)
    for t in (10e-6, 20e-6, 30e-6):
        sim.run(t)
        assert zig_zag() <= 1.001 * start, t


def test_the_inverse_experiment_is_the_direct_impact_seen_from_the_rod():
    """The "inverse experiment" of the paper's ref. [18]: the soil moves at -V onto the rod at rest.

    The equations are Galilean invariant, so the forces are the direct impact's.  The grids are
    not: in the direct impact the soil's far sides and the nodes between them stand still in the
    soil's frame (the soil hardly moves through its grid), in the inverse one they stand still in
    the rod's, and the soil streams through its grid at V.  The two discrete solutions therefore
    differ by the scheme's error (the numerical diffusion of a stream at V), which falls under
    refinement: measured on 2 and 1 mm cells (docs/verification.md 8.5).  The first force, one decay
    of the same two states in another frame, is the same to round-off.
    """
    out = {}
    for cell in (2e-3, 1e-3):
        for inverse in (False, True):
            case = RodImpact(velocity=200.0, cell=cell, rod_length=0.2, sand_depth=0.05, sand_radius=0.03,
                             predictor="linearized", inverse=inverse)
            out[cell, inverse] = run_rod_impact(case, 12e-6)
    for cell in (2e-3, 1e-3):
        d, i = out[cell, False], out[cell, True]
        assert d.stopped is None and i.stopped is None
        assert i.contact[0] == pytest.approx(d.contact[0], rel=1e-12)
        assert i.penetration[-1] == pytest.approx(d.penetration[-1], rel=0.05)
    diffs = []
    for cell in (2e-3, 1e-3):
        d, i = out[cell, False], out[cell, True]
        t = np.array(d.t)
        ci = np.interp(t, i.t, i.contact)
        late = t > 4e-6
        diffs.append(float(np.max(np.abs(ci[late] - np.array(d.contact)[late]) / np.array(d.contact)[late])))
    assert diffs[1] < 0.06 and diffs[1] < diffs[0], diffs


def test_the_inverse_experiment_differs_from_the_direct_impact_by_a_scheme_error_growing_with_velocity():
    """Galilean invariance over the sweep's velocities (docs/verification.md 8.6), nonlinear predictor.

    The inverse run's soil streams through its grid at V, so its difference from the direct impact
    is the numerical diffusion of that stream: it grows with V and falls with the cell, at first
    order about halving per halving of the cell (measured 1.01 % and 0.52 % at 400 m/s on 2 and
    1 mm cells, 0.027 % at 50 m/s on 2 mm, to 30 us).  At 50 m/s it must stay inside the 0.23 %
    measured at 200 m/s (the stream is four times slower).  The sand is 100 mm deep so that the
    direct rod does not near its far side (section 8.6: with 60 mm it did at 400 m/s, and only the
    direct run feels it).  The first force, one decay in two frames, agrees to round-off.
    """
    diffs = {}
    for velocity, cell in ((50.0, 2e-3), (400.0, 2e-3), (400.0, 1e-3)):
        runs = {inverse: run_rod_impact(RodImpact(velocity=velocity, cell=cell, rod_length=0.2, sand_depth=0.1,
                                                  sand_radius=0.03, inverse=inverse), 30e-6)
                for inverse in (False, True)}
        d, i = runs[False], runs[True]
        assert d.stopped is None and i.stopped is None
        assert i.contact[0] == pytest.approx(d.contact[0], rel=1e-12)
        assert i.penetration[-1] == pytest.approx(d.penetration[-1], rel=1e-3)
        t = np.array(d.t)
        late = t > 4e-6
        direct = np.array(d.contact)[late]
        diffs[velocity, cell] = float(np.max(np.abs(np.interp(t[late], i.t, i.contact) - direct) / direct))
    assert diffs[50.0, 2e-3] < 0.0023, diffs
    assert diffs[400.0, 2e-3] > diffs[50.0, 2e-3], diffs
    assert diffs[400.0, 1e-3] < 0.6 * diffs[400.0, 2e-3], diffs


@pytest.mark.parametrize("order", [1, 2])
def test_the_step_finds_the_next_cfl_step_of_a_fresh_pass_to_the_last_bit(order):
    """The corrector finds the next step's CFL step (kernels._correct_row) instead of a pass of its own
    over the grid: on the rod impact (moving surfaces, a slide line, two materials) it is, every step,
    the step a fresh pass over the new state finds (kernels.stable_dt), and a state changed by hand
    (refresh) is not given the old one."""
    from soilshock.solver.godunov2d.kernels import stable_dt

    sim = rod_impact_simulation(RodImpact(velocity=200.0, cell=2e-3, order=order))
    for _ in range(40):
        dt = sim.stable_dt()
        fresh = stable_dt(sim.cfl, sim.nu, sim.nodes_data, sim.cell_data, sim.work)
        assert dt == fresh
        sim.advance(dt)
    assert sim._dt_step == sim.step
    before = sim.stable_dt()
    sim.W[:, :, 1] += 300.0  # every cell faster: a smaller CFL step
    sim.refresh()
    assert sim._dt_step is None
    assert sim.stable_dt() < before


def test_the_rods_free_and_pushing_ends_stay_in_uniaxial_stress():
    """A slender rod loaded on its ends by normal tractions only (free rear, free-slip contact with the
    sand, free side) is in uniaxial stress there: its hoop and radial stresses equal, and small against
    the axial one (Saint-Venant; on the axis they are equal by symmetry).

    What this catches: the nodes of a material surface move with the mean contact velocity of their
    faces, so a face moves with (U_k-1 + 2 U_k + U_k+1) / 4, not with its own U_k, and at the surface's
    ends (the axis, the rod's corner) by a quarter of U_0 - U_1.  When a cell's deviator took U while
    its density took the face's motion, the two parted in the steel's end cells, whose stresses come
    from strains of 1e-4: after 0.5 ms |sigma_thth - sigma_yy| reached 114 MPa at the rear and 204 MPa
    at the pushing end against an axial 40 MPa (3 and 5 times it), and grew on (520 MPa at 1 ms;
    verification.md 8.7).  Now both take the face's own motion:
    at most 0.5 and 4 MPa (faces.face_flux, slideline._to_grid_normal).
    """
    case = RodImpact(velocity=100.0, rod_length=0.1, sand_depth=0.15, sand_radius=0.06, cell=5e-3)
    hist = run_rod_impact(case, 0.5e-3)
    assert hist.stopped is None
    sim = hist.simulation
    p = sim.pressures()
    rod = sim.mid == sim.mid.max()
    rows = np.nonzero(rod.any(axis=1))[0]
    sig = {k: sim.W[..., k] - p for k in (G2.SXX, G2.SYY, G2.STT)}
    axial = np.max(np.abs(sig[G2.SXX][rows, :2]))
    assert axial > 20e6   # the rod is loaded
    for ends in (rows[:2], rows[-2:]):   # the free rear, the end on the sand
        shear = np.abs(sig[G2.STT][ends, :2] - sig[G2.SYY][ends, :2])
        assert np.max(shear) < 0.25 * axial, (ends, shear / 1e6, axial / 1e6)


@pytest.mark.slow
def test_the_rod_force_on_a_weak_soil_converges_at_first_order():
    """The contact force of Fig. 4's rod on the sand's EOS with a constant strength of 0.5 MPa, far
    below the dynamic pressure rho0 v^2 = 70 MPa, converges under refinement at order 1 from 25 us on:
    the successive differences on 2, 1, 0.5 mm shrink by 0.37 at 25 us (docs/verification.md 8.2;
    the sand's, with its 80-100 MPa strength ahead of the rod, by 0.84).  About 45 s."""
    weak = preset("sand", strength={"kind": "grigoryan", "shear_modulus": 1e8, "yield_cohesion": 0.5e6,
                                    "yield_slope": 0.0})
    forces = []
    for h in (2e-3, 1e-3, 0.5e-3):
        hist = run_rod_impact(RodImpact(velocity=200.0, cell=h, rod_length=0.25, sand_material=weak), 25e-6)
        assert hist.stopped is None
        k = int(np.argmin(np.abs(np.array(hist.t) - 25e-6)))
        assert abs(hist.t[k] - 25e-6) < 1e-9
        forces.append(hist.contact[k])
    d1, d2 = forces[0] - forces[1], forces[1] - forces[2]
    assert d1 > 0 and d2 > 0 and d2 / d1 <= 0.6, forces
