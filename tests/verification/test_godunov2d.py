"""The 2D Godunov scheme (planar and axisymmetric) against the 1D one and exact invariants.

Independent truth: the 1D scheme (verified against the exact solution in
test_godunov1d.py) for problems that are 1D in 2D; round-off invariants
(geometric conservation, well-balanced hoop source, mass conservation, the
symmetry of the axes) on skewed and moving grids.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from soilshock.materials import preset
from soilshock.riemann import SideState
from soilshock.solver import godunov2d as G2
from soilshock.solver import Block, Boundary, Region, Simulation1D
from soilshock.solver import Region2D, Simulation2D

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

TABLE1 = preset("table1")
HIGH = SideState.from_stress(TABLE1, 1360.0, -100e6)
LOW = SideState(1000.0)


def _table1_pair(predictor, n=100, rows=2, along="x", geometry="planar", order=1):
    """Table 1 between walls in 1D (planar) and on a band of rows in 2D along x or y (along x also
    axisymmetric: a band next to the axis)."""
    s1 = Simulation1D("planar", [Block(TABLE1, -1.0, 1.0, n, [Region(-1, 0, HIGH), Region(0, 1, LOW)])],
                      Boundary("wall"), Boundary("wall"), predictor=predictor, order=order)
    band = (0.0, 0.01 * rows, rows)
    if along == "x":
        s2 = Simulation2D(geometry, TABLE1, (-1.0, 1.0, n), band,
                          [Region2D(-1, 0, -1, 1, HIGH, "x"), Region2D(0, 1, -1, 1, LOW, "x")],
                          predictor=predictor, order=order)
    else:
        s2 = Simulation2D(geometry, TABLE1, band, (-1.0, 1.0, n),
                          [Region2D(-1, 1, -1, 0, HIGH, "y"), Region2D(-1, 1, 0, 1, LOW, "y")],
                          predictor=predictor, order=order)
    return s1, s2


def _assert_every_row_is_the_1d_run(s1, s2, along, steps=120):
    """Step both with the same dt (the 2D limit: its cells are as small across), then every row of
    the 2D run equals the 1D one to round-off, and nothing moves across."""
    for _ in range(steps):
        dt = min(s1.stable_dt(), s2.stable_dt())
        s1.advance(dt)
        s2.advance(dt)
    normal, across = (G2.UX, G2.UY) if along == "x" else (G2.UY, G2.UX)
    s_normal = G2.SXX if along == "x" else G2.SYY
    for row in range(2):
        W = s2.W[:, row] if along == "x" else s2.W[row, :]
        assert np.max(np.abs(W[:, G2.RHO] - s1.W[:, 0])) <= 1e-13 * 1360.0
        assert np.max(np.abs(W[:, normal] - s1.W[:, 1])) <= 1e-11 * 100.0
        assert np.max(np.abs(W[:, s_normal] - s1.W[:, 3])) <= 1e-12 * 1e8
        assert np.max(np.abs(W[:, G2.STT] - s1.stt)) <= 1e-12 * 1e8
        assert np.max(np.abs(W[:, across])) < 1e-9
    assert s1.W[:, 1].max() > 50.0  # the waves did run


@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
@pytest.mark.parametrize("along", ["x", "y"])
def test_a_plane_problem_in_2d_is_the_1d_scheme_to_round_off(predictor, along):
    """Table 1 between walls, stepped with the 1D steps: every row equals the 1D solution."""
    _assert_every_row_is_the_1d_run(*_table1_pair(predictor, along=along), along)


@pytest.mark.parametrize("face_velocity", ["divergence_free", "cell"])
@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
def test_an_axisymmetric_radial_problem_is_the_1d_cylindrical_scheme_to_round_off(predictor, face_velocity):
    """y = r, walls across x: every column of the 2D axisymmetric run equals the 1D cylindrical one.

    This holds with the 2D form of the equilibrium reconstruction
    (godunov2d.radial_shift); without it the two differed at first order
    (2.2 %, 1.2 %, 0.6 % in L1(u) at 100, 200, 400 cells).  And it holds with the faces' velocities
    along the divergence-free flow (the defaults: core.radial.divergence_free_velocity in 1D,
    godunov2d.faces.radial_velocity_increment in 2D, issue 15) as with the cell values.
    """
    n = 100
    s1 = Simulation1D("cylindrical", [Block(TABLE1, 0.0, 2.0, n, [Region(0, 0.5, HIGH), Region(0.5, 2, LOW)])],
                      Boundary("symmetry"), Boundary("wall"), predictor=predictor, face_velocity=face_velocity)
    s2 = Simulation2D("axisymmetric", TABLE1, (0.0, 0.04, 2), (0.0, 2.0, n),
                      [Region2D(-1, 1, 0, 0.5, HIGH, "y"), Region2D(-1, 1, 0.5, 2, LOW, "y")],
                      boundaries={"top": Boundary("wall")}, predictor=predictor, face_velocity=face_velocity)
    while s1.t < 0.4e-3:
        dt = min(s1.stable_dt(), s2.stable_dt())  # the 2D limit: its cells are as small across
        s1.advance(dt)
        s2.advance(dt)
    for col in range(2):
        W = s2.W[col]
        assert np.max(np.abs(W[:, G2.UY] - s1.W[:, 1])) <= 1e-11 * 100.0
        assert np.max(np.abs(W[:, G2.RHO] - s1.W[:, 0])) <= 1e-13 * 1360.0
        assert np.max(np.abs(W[:, G2.SYY] - s1.W[:, 3])) <= 1e-11 * 1e8
        assert np.max(np.abs(W[:, G2.STT] - s1.stt)) <= 1e-11 * 1e8
        assert np.max(np.abs(W[:, G2.UX])) < 1e-9
    assert np.abs(s1.W[:, 1]).max() > 20.0


def test_the_2d_step_damps_the_shortest_grid_mode_at_its_stable_time_step():
    """A +-1e-12 m/s across velocity, alternating between the two rows of the Table 1 band, does not
    grow at the 2D step's CFL limit (Courant number 1; runs use 0.5).  At 1.4 times it (the 1D step on rows half as tall as the
    cells are long, which an earlier version of these tests used) it grew by 1.29 per step, from an
    ulp to 6e-4 m/s in 120 steps -- for the elastic medium and the linearized predictor alike: a
    Courant limit, not a physical instability."""
    for courant, grows in ((1.0, False), (1.4, True)):
        s2 = _table1_pair("nonlinear")[1]
        s2.W[:, 0, G2.UY] += 1e-12
        s2.W[:, 1, G2.UY] -= 1e-12
        s2.from_primitive()
        for _ in range(120):
            s2.advance(courant / s2.cfl * s2.stable_dt())
        assert (np.max(np.abs(s2.W[:, :, G2.UY])) > 1e-9) == grows


def _skewed_nodes(nx, ny, Lx, Ly, y0=0.0):
    x, y = np.meshgrid(np.linspace(0, Lx, nx + 1), np.linspace(y0, y0 + Ly, ny + 1), indexing="ij")
    bump = np.sin(np.pi * x / Lx) * np.sin(np.pi * (y - y0) / Ly)
    return x + 0.2 * Lx / nx * bump, y + 0.3 * Ly / ny * bump * np.cos(3 * x / Lx)


def _interior_motion(Lx, Ly, y0=0.0):
    def velocity(X, Y):
        b = np.sin(np.pi * X / Lx) * np.sin(np.pi * (Y - y0) / Ly)
        return 7.0 * b, -5.0 * b * np.cos(2 * X / Lx)
    return velocity


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
@pytest.mark.parametrize("order", [1, 2])
def test_a_state_at_rest_stays_at_rest_on_a_skewed_moving_grid(geometry, order):
    """Geometric conservation and the well-balanced hoop source: uniform p > 0, u = 0."""
    st = SideState(1100.0)
    y0 = 0.0 if geometry == "axisymmetric" else 0.5
    sim = Simulation2D(geometry, TABLE1, (0, 1, 12), (y0, y0 + 1, 10), [Region2D(-9, 9, -9, 9, st)],
                       nodes=_skewed_nodes(12, 10, 1.0, 1.0, y0), node_velocity=_interior_motion(1.0, 1.0, y0),
                       order=order, predictor="linearized")
    p = TABLE1.pressure(1100.0)
    assert p > 1e6
    sim.run(1e-3)
    assert sim.step > 20
    assert np.allclose(sim.W[:, :, G2.RHO], 1100.0, rtol=1e-12, atol=0)
    assert np.max(np.abs(sim.W[:, :, G2.UX:G2.UY + 1])) < 1e-8
    assert np.max(np.abs(sim.W[:, :, G2.SXX:G2.STT + 1])) < 1e-6 * p


@pytest.mark.parametrize("order", [1, 2])
def test_a_uniform_stream_along_the_axis_stays_uniform(order):
    st = SideState(1000.0, u=40.0)
    sim = Simulation2D("axisymmetric", TABLE1, (0, 1, 16), (0, 0.5, 8), [Region2D(-9, 9, -9, 9, st)],
                       boundaries={"left": Boundary("transmitting"), "right": Boundary("transmitting"),
                                   "top": Boundary("wall")}, order=order, predictor="nonlinear")
    sim.run(3e-4)
    assert np.allclose(sim.W[:, :, G2.UX], 40.0, rtol=1e-12, atol=0)
    assert np.allclose(sim.W[:, :, G2.RHO], 1000.0, rtol=1e-13, atol=0)
    assert np.max(np.abs(sim.W[:, :, G2.UY])) < 1e-10


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
@pytest.mark.parametrize("order", [1, 2])
def test_mass_is_conserved_between_walls_on_a_moving_grid(geometry, order):
    y0 = 0.0 if geometry == "axisymmetric" else 0.5
    sim = Simulation2D(geometry, TABLE1, (0, 1, 14), (y0, y0 + 1, 12),
                       [Region2D(-9, 0.4, -9, 9, HIGH), Region2D(0.4, 9, -9, 9, LOW)],
                       nodes=_skewed_nodes(14, 12, 1.0, 1.0, y0), node_velocity=_interior_motion(1.0, 1.0, y0),
                       order=order, predictor="adaptive")
    m0 = sim.totals()[0]
    sim.run(3e-4)
    assert sim.totals()[0] == pytest.approx(m0, rel=1e-13)
    assert np.abs(sim.W[:, :, G2.UX]).max() > 10.0  # something happened


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="geometry"):
        Simulation2D("spherical", TABLE1, (0, 1, 4), (0, 1, 4), [Region2D(-9, 9, -9, 9, LOW)])
    with pytest.raises(ValueError, match="cfl"):
        Simulation2D("planar", TABLE1, (0, 1, 4), (0, 1, 4), [Region2D(-9, 9, -9, 9, LOW)], cfl=1.5)
    with pytest.raises(ValueError, match="lies in no region"):
        Simulation2D("planar", TABLE1, (0, 1, 4), (0, 1, 4), [Region2D(0, 0.5, -9, 9, LOW)])
    with pytest.raises(ValueError, match="radius"):
        Simulation2D("axisymmetric", TABLE1, (0, 1, 4), (-1, 1, 4), [Region2D(-9, 9, -9, 9, LOW)])
    with pytest.raises(ValueError, match="boundaries"):
        Simulation2D("planar", TABLE1, (0, 1, 4), (0, 1, 4), [Region2D(-9, 9, -9, 9, LOW)],
                     boundaries={"north": Boundary("wall")})


@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
@pytest.mark.parametrize("rear", ["side", "void"])
@pytest.mark.parametrize("order", [1, 2])
def test_an_interface_and_a_free_surface_follow_the_material_as_in_1d(predictor, rear, order):
    """A steel rod striking the Table 1 medium, along x: motion = "surfaces" against 1D "redistribute".

    The interface nodes move with the contact, the rod's rear (a free domain
    side, or a face against void cells) with its free surface, and the other
    nodes of each row in proportion between them and the fixed wall: the 1D
    grid of blocks with Lagrangian ends.  The deviator comes from velocity
    differences across a cell, which cancel in a nearly uniform rod: it is
    compared at 1e-9 of its largest value, the rest at round-off.
    """
    steel = preset("steel")
    rod, soil = SideState(7800.0, u=100.0), SideState(1000.0)
    s1 = Simulation1D("planar", [Block(steel, -0.2, 0.0, 40, [Region(-0.2, 0, rod)], motion="redistribute"),
                                 Block(TABLE1, 0.0, 0.4, 80, [Region(0, 0.4, soil)], motion="redistribute")],
                      Boundary("free"), Boundary("wall"), order=order, predictor=predictor)
    if rear == "side":
        x0, skip, regions, left = -0.2, 0, [], Boundary("free")
    else:
        x0, skip, regions, left = -0.25, 10, [Region2D(-1, -0.2, -1, 1, None, void=True)], Boundary("wall")
    regions += [Region2D(-0.2, 0, -1, 1, rod, material=steel), Region2D(0, 1, -1, 1, soil)]
    s2 = Simulation2D("planar", TABLE1, (x0, 0.4, 120 + skip), (0.0, 0.01, 2), regions,
                      boundaries={"left": left, "right": Boundary("wall")}, order=order, predictor=predictor,
                      motion="surfaces")
    rod_cells = s2.mid == s2.materials.index(steel)
    m_rod = s2.cons[:, :, 0][rod_cells].sum()
    while s1.t < 0.12e-3:
        dt = min(s1.stable_dt(), s2.stable_dt())  # the 2D limit: its cells are as small across
        s1.advance(dt)
        s2.advance(dt)
    for row in range(2):
        W = s2.W[skip:, row]
        assert np.max(np.abs(W[:, G2.RHO] - s1.W[:, 0])) <= 1e-13 * 7800.0
        assert np.max(np.abs(W[:, G2.UX] - s1.W[:, 1])) <= 1e-12 * 100.0
        assert np.max(np.abs(W[:, G2.SXX] - s1.W[:, 3])) <= 1e-9 * np.max(np.abs(s1.W[:, 3]))
    assert np.max(np.abs(s2.X[skip:, 0] - s1.rf)) <= 1e-14
    assert s1.rf[40] > 0.01  # the interface moved
    assert s2.cons[:, :, 0][rod_cells].sum() == pytest.approx(m_rod, rel=1e-14)  # nothing crosses the surfaces


def test_a_free_surface_moves_with_the_material_across_it_and_with_the_grid_along_it():
    """A block of the Table 1 medium beside void (its free surface at x = 0, normal along x), sliding along
    the surface at 20 m/s while pushed across it at 50 m/s: the surface's nodes follow the material in x,
    but along the surface (y) they keep level with the interior nodes beside them, which the grid holds
    (Euler in y). Moved along it with the material, they left their neighbours behind by 20 m/s x t (the
    sand's surface column beside the rod folded so: verification.md 8.2)."""
    block = SideState(1000.0, u=-50.0, v=20.0)
    sim = Simulation2D("planar", TABLE1, (-0.02, 0.1, 60), (0.0, 0.05, 25),
                       [Region2D(-1, 0.0, -1, 1, None, void=True), Region2D(0.0, 1, -1, 1, block)],
                       boundaries={"left": Boundary("wall"), "right": Boundary("transmitting"),
                                   "bottom": Boundary("transmitting"), "top": Boundary("transmitting")},
                       motion="surfaces")
    i = int(np.argmin(np.abs(sim.X[:, 0])))   # the surface's node column
    assert sim.X[i, 0] == pytest.approx(0.0, abs=1e-12)
    sim.run(20e-6)
    assert sim.X[i, 5] == pytest.approx(-50.0 * 20e-6, rel=1e-3)          # across: with the material
    assert np.max(np.abs(sim.Y[i, 1:-1] - sim.Y[i + 1, 1:-1])) <= 1e-12   # along: level with its neighbours


def test_a_2d_run_that_goes_bad_names_the_cell_the_step_and_the_time():
    """Nodes driven to cross each other (a prescribed motion that folds the grid): the run stops, named."""
    from soilshock.solver import SimulationError

    def folding(X, Y):
        return 3000.0 * np.sin(10 * np.pi * X) * np.sin(np.pi * Y / 0.1), 0.0 * X

    sim = Simulation2D("planar", TABLE1, (0, 1, 40), (0, 0.1, 4), [Region2D(-9, 9, -9, 9, LOW)],
                       node_velocity=folding, predictor="linearized")
    with pytest.raises(SimulationError) as exc:
        sim.run(1e-3)
    msg = str(exc.value)
    assert ("cell (" in msg or "face (" in msg) and "step" in msg and "t =" in msg
    assert exc.value.step >= 1


# ------------------------------------------------------------------------------------------ slide line
def _band_along_y(slide, predictor, upper_material):
    regions = [Region2D(-1, 1, -1, 0, HIGH, "y"), Region2D(-1, 1, 0, 1, LOW, "y", material=upper_material)]
    return Simulation2D("planar", TABLE1, (0.0, 0.02, 2), (-1.0, 1.0, 100), regions,
                        boundaries={"bottom": Boundary("wall"), "top": Boundary("wall")},
                        predictor=predictor, motion="surfaces", slide_y=0.0 if slide else None)


def _without_slide_row(a, js, nodes=False):
    """The arrays of a run with a slide line without its empty cell row (or its second node row)."""
    k = js + 1 if nodes else js
    return np.concatenate([a[:, :k], a[:, k + 1:]], axis=1)


@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
def test_a_wave_across_a_slide_line_between_two_materials_is_the_interface_to_the_last_bit(predictor):
    """Table 1 along y, the lower half and the upper half different materials (equal parameters): with
    the slide line at the interface the run is the one with an ordinary Lagrangian interface there.
    (Nothing slides: both decays and both node motions must be the same, bit for bit.)"""
    other = dataclasses.replace(TABLE1, name="table1-upper")
    a, b = _band_along_y(False, predictor, other), _band_along_y(True, predictor, other)
    for _ in range(150):
        dt = min(a.stable_dt(), b.stable_dt())
        a.advance(dt)
        b.advance(dt)
    assert np.array_equal(_without_slide_row(b.W, b.slide_j), a.W)
    assert np.array_equal(_without_slide_row(b.Y, b.slide_j, nodes=True), a.Y)
    assert a.Y[0, 50] > 0.05  # the interface moved


@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
def test_a_problem_along_a_slide_line_in_one_material_is_the_plain_grid_to_the_last_bit(predictor):
    """Table 1 along x in a band of 4 rows, a slide line between rows 2 and 3: one material on both
    sides, so the line is an interior face of the flow, and the run is the one without it."""
    def make(slide):
        regions = [Region2D(-1, 0, -1, 1, HIGH, "x"), Region2D(0, 1, -1, 1, LOW, "x")]
        return Simulation2D("planar", TABLE1, (-1.0, 1.0, 100), (0.0, 0.08, 4), regions,
                            boundaries={"left": Boundary("wall"), "right": Boundary("wall")},
                            predictor=predictor, motion="surfaces", slide_y=0.04 if slide else None)
    a, b = make(False), make(True)
    for _ in range(120):
        dt = min(a.stable_dt(), b.stable_dt())
        a.advance(dt)
        b.advance(dt)
    assert np.array_equal(_without_slide_row(b.W, b.slide_j), a.W)
    assert np.array_equal(_without_slide_row(b.X, b.slide_j, nodes=True), a.X)
    assert a.W[:, :, G2.UX].max() > 50.0


@pytest.mark.parametrize("order", [1, 2])
def test_a_block_slides_freely_along_a_slide_line_between_two_materials(order):
    """A steel block at 50 m/s slides over sand at rest (free slip): after it has moved more than half
    a cell along the line, the steel still moves at 50 m/s and the sand is at rest, to round-off;
    mass and momentum are those of the start."""
    steel, sand = preset("steel"), preset("sand")
    regions = [Region2D(-1, 1, -1, 0.0, SideState(7800.0, u=50.0), "x", material=steel),
               Region2D(-1, 1, 0.0, 1, SideState(1760.0), "x", material=sand)]
    s = Simulation2D("planar", sand, (0.0, 0.1, 20), (-0.02, 0.02, 8), regions,
                     boundaries={"left": Boundary("free"), "right": Boundary("free"), "bottom": Boundary("wall"),
                                 "top": Boundary("wall")}, order=order, predictor="nonlinear", motion="surfaces",
                     slide_y=0.0)
    m0, px0, _ = s.totals()
    for _ in range(300):
        s.advance(s.stable_dt())
    js = s.slide_j
    assert s.X[0, js] - s.X[0, js + 1] > 0.6 * 0.005  # slid by more than half a cell
    st, sd = s.mid == s.materials.index(steel), s.mid == s.materials.index(sand)
    assert np.max(np.abs(s.W[:, :, G2.UX][st] - 50.0)) < 1e-10
    assert np.max(np.abs(s.W[:, :, G2.UX][sd])) < 1e-10 and np.max(np.abs(s.W[:, :, G2.UY])) < 1e-9
    m1, px1, _ = s.totals()
    assert m1 == pytest.approx(m0, rel=1e-14) and px1 == pytest.approx(px0, rel=1e-13)


@pytest.mark.parametrize("order", [1, 2])
def test_mass_and_momentum_cross_a_sliding_slide_line_conservatively(order):
    """Sand over sand, the lower layer moving at 30 m/s: across the line the layers exchange mass and
    momentum through faces that no longer match (the shear decay (2.14) drags the upper layer along).
    Between free sides and slip walls the totals of mass and of x-momentum stay those of the start."""
    sand = preset("sand")
    regions = [Region2D(-1, 1, -1, 0.0, SideState(1800.0, u=30.0), "x"),
               Region2D(-1, 1, 0.0, 1, SideState(1800.0, u=-10.0), "x")]
    s = Simulation2D("planar", sand, (0.0, 0.1, 25), (-0.02, 0.02, 8), regions,
                     boundaries={"left": Boundary("free"), "right": Boundary("free"), "bottom": Boundary("wall"),
                                 "top": Boundary("wall")}, order=order, predictor="nonlinear", motion="surfaces",
                     slide_y=0.0)
    m0, px0, _ = s.totals()
    for _ in range(200):
        s.advance(s.stable_dt())
    m1, px1, _ = s.totals()
    js = s.slide_j
    assert abs(s.X[5, js] - s.X[5, js + 1]) > 0.25 * 0.004  # the rows no longer match
    assert m1 == pytest.approx(m0, rel=1e-13)
    assert abs(px1 - px0) <= 1e-13 * m0 * 30.0
    lower = s.W[:, :js, G2.UX]
    upper = s.W[:, js + 1:, G2.UX]
    assert lower.mean() < 30.0 and upper.mean() > -10.0  # the layers drag each other


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
@pytest.mark.parametrize("order", [1, 2])
def test_a_uniform_state_stays_uniform_across_a_sliding_slide_line(geometry, order):
    """Geometric conservation across faces that do not match: the lower row of the line slides by
    more than half a cell under the upper one (and the lower block shears with it). A stream at
    (30, -20) m/s crossing the line (planar), and a state at rest under pressure (axisymmetric:
    the hoop source and the radial shift too), stay as they were to round-off."""
    planar = geometry == "planar"
    st = SideState(1100.0, u=30.0, v=-20.0) if planar else SideState(1100.0)
    y0 = -0.5 if planar else 0.0
    sides = {k: Boundary("transmitting") for k in (("left", "right", "top", "bottom") if planar
                                                     else ("left", "right", "top"))}
    sim = Simulation2D(geometry, TABLE1, (0, 1, 12), (y0, y0 + 1, 10), [Region2D(-9, 9, -9, 9, st, "x")],
                       boundaries=sides, node_velocity=lambda X, Y: (np.zeros_like(X), np.zeros_like(Y)),
                       order=order, predictor="nonlinear", slide_y=y0 + 0.5)
    js = sim.slide_j
    sim.VX[1:-1, :js + 1] = 23.0 * np.linspace(0.0, 1.0, js + 1)[None, :]  # the lower block shears and slides
    sim.run(2e-3)
    assert sim.X[5, js] - sim.X[5, js + 1] > 0.5 / 12
    W = np.delete(sim.W, js, axis=1)
    assert np.max(np.abs(W[:, :, G2.RHO] - 1100.0)) < 1e-12 * 1100.0
    assert np.max(np.abs(W[:, :, G2.UX] - st.u)) < 1e-12 * 30.0
    assert np.max(np.abs(W[:, :, G2.UY] - st.v)) < 1e-12 * 30.0
    assert np.max(np.abs(W[:, :, G2.SXX:G2.STT + 1])) < 1e-13 * TABLE1.pressure(1100.0)


def test_a_fixed_grid_with_a_free_surface_is_refused():
    """A free surface on a fixed grid cannot move with the material: the velocity at it then strains the
    cells while their volumes stay, and a 50 MPa pulse in a steel bar grew to 60 m/s within 10 us.
    Such a set-up is refused, naming the face, unless the nodes follow the surfaces."""
    steel = preset("steel")
    kw = dict(boundaries={"top": Boundary("free")}, predictor="linearized")
    region = [Region2D(-1, 1, -1, 1, SideState(7800.0), "x")]
    with pytest.raises(ValueError, match=r"j-face \(0, 4\) is a material surface.*motion = 'surfaces'"):
        Simulation2D("axisymmetric", steel, (-0.2, 0.0, 20), (0.0, 0.01, 4), region, motion="euler", **kw)
    Simulation2D("axisymmetric", steel, (-0.2, 0.0, 20), (0.0, 0.01, 4), region, motion="surfaces", **kw)


def test_a_spherical_wave_on_the_axisymmetric_grid_converges_to_the_1d_spherical_one():
    """A ball of the Table 1 medium at 1200 kg/m^3 (50 MPa) in the medium at rest, on an (x, r) grid
    that knows nothing of spheres: its pressure field converges to the 1D spherical scheme's (2800
    cells), and the error along the axis and across it is alike (the scheme is isotropic to the
    error itself). The ball's staircase and the fronts make this first-order-slow: measured
    1.06, 0.76, 0.52 MPa at 40, 80, 160 cells per 0.5 m."""
    hi, lo, t = SideState(1200.0), SideState(1000.0), 0.25e-3
    ref = Simulation1D("spherical", [Block(TABLE1, 0.0, 0.7, 2800, [Region(0, 0.2, hi), Region(0.2, 0.7, lo)])],
                       Boundary("symmetry"), Boundary("wall"), predictor="nonlinear")
    ref.run(t)
    r_ref = 0.5 * (ref.rf[:-1] + ref.rf[1:])
    errors = []
    for n in (40, 80):
        sim = Simulation2D("axisymmetric", TABLE1, (-0.5, 0.5, 2 * n), (0.0, 0.5, n), [Region2D(-9, 9, -9, 9, lo)],
                           boundaries={"left": Boundary("wall"), "right": Boundary("wall"), "top": Boundary("wall")},
                           predictor="nonlinear")
        xc, yc = sim.centres()
        rc = np.hypot(xc, yc)
        sim.W[rc < 0.2] = Region2D(0, 0, 0, 0, hi).cell_state(TABLE1)
        sim.from_primitive()
        sim.run(t)
        err = np.abs(sim.pressures() - np.interp(rc, r_ref, ref.pressures()))
        inside = rc < 0.45
        vol = sim.volumes()
        errors.append(np.sum(err[inside] * vol[inside]) / np.sum(vol[inside]))
        angle = np.degrees(np.arctan2(yc, np.abs(xc)))
        along, across = np.mean(err[inside & (angle < 20)]), np.mean(err[inside & (angle > 70)])
        assert abs(along / across - 1.0) < 0.3, (n, along, across)
    assert errors[1] < 0.8 * errors[0], errors
    assert errors[1] < 0.02 * TABLE1.pressure(1200.0), errors


@pytest.mark.parametrize("direction", ["x", "y"])
def test_a_piston_side_drives_the_exact_state_and_balances_mass_and_momentum(direction):
    """A velocity side at 50 m/s into table1 at rest, planar, along x (the left side) or y (the bottom).

    Truth: by symmetry the state behind the piston's waves is the contact of the exact decay of two
    media colliding at 2 u_p, Sigma = -31.7115 MPa; the side's nodes move with the piston; the mass
    and the momentum along the piston change only by what crosses the far side and by the
    piston's impulse (-Sigma A per unit time on its faces).
    """
    from soilshock.riemann import solve

    up = 50.0
    exact = solve(SideState(1000.0, u=2 * up), SideState(1000.0), TABLE1, TABLE1, "exact")
    n, t_end = 400, 1e-3
    rest = SideState(1000.0)
    if direction == "x":
        sim = Simulation2D("planar", TABLE1, (0.0, 1.0, n), (0.0, 0.01, 2), [Region2D(-1, 2, -1, 1, rest)],
                           boundaries={"left": Boundary("velocity", velocities=(up,)),
                                       "right": Boundary("transmitting"), "bottom": Boundary("wall"),
                                       "top": Boundary("wall")}, motion="surfaces")
        faces, k_u, k_s = (lambda s: s.FI[0], lambda s: s.FI[-1]), G2.UX, G2.SXX
    else:
        sim = Simulation2D("planar", TABLE1, (0.0, 0.01, 2), (0.0, 1.0, n), [Region2D(-1, 1, -1, 2, rest, "y")],
                           boundaries={"bottom": Boundary("velocity", velocities=(up,)),
                                       "top": Boundary("transmitting"), "left": Boundary("wall"),
                                       "right": Boundary("wall")}, motion="surfaces")
        faces, k_u, k_s = (lambda s: s.FJ[:, 0], lambda s: s.FJ[:, -1]), G2.UY, G2.SYY
    m0, px0, py0 = sim.totals()
    p0 = px0 if direction == "x" else py0
    acc = {"mass": 0.0, "impulse": 0.0, "t": 0.0}
    k_p = G2.F_PX if direction == "x" else G2.F_PY

    def on_step(s):
        dt = s.t - acc["t"]
        acc["t"] = s.t
        lo, hi = faces[0](s), faces[1](s)
        acc["mass"] += dt * float(np.sum(lo[:, G2.F_MASS]) - np.sum(hi[:, G2.F_MASS]))
        acc["impulse"] += dt * float(np.sum(lo[:, k_p]) - np.sum(hi[:, k_p]))

    sim.run(t_end, on_step=on_step)
    X = sim.X if direction == "x" else sim.Y
    edge = X[0, :] if direction == "x" else X[:, 0]
    assert np.allclose(edge, up * t_end, rtol=1e-9)   # the side moves with the piston
    xc, yc = sim.centres()
    r = xc if direction == "x" else yc
    sel = (r > up * t_end + 0.05) & (r < 0.3)          # behind the plastic shock (0.35 m at 1 ms)
    u = sim.W[:, :, k_u][sel]
    sigma = (sim.W[:, :, k_s] - sim.aux[:, :, G2.AUX_P])[sel]
    assert np.allclose(u, up, rtol=1e-4), (u.min(), u.max())
    assert np.allclose(sigma, exact.Sigma, rtol=2e-4), (sigma.min(), sigma.max())
    m1, px1, py1 = sim.totals()
    p1 = px1 if direction == "x" else py1
    assert abs(m1 - (m0 + acc["mass"])) <= 1e-12 * m0
    assert abs(p1 - (p0 + acc["impulse"])) <= 1e-11 * (abs(acc["impulse"]) + m0 * up)
    width = 0.01
    assert acc["impulse"] == pytest.approx(-exact.Sigma * width * t_end, rel=3e-3)


@pytest.mark.parametrize("extra", [[], ["solver.order=2", "problem.slide_friction=0.3",
                                          'solver.tension_cutoff="principal"']])
def test_the_parallel_passes_give_the_same_result_bit_for_bit_for_any_number_of_threads(extra):
    """The face passes and the corrector run over the columns on numba's threads: a plate striking sand
    (contacts, free surfaces, the slide line, moving nodes) on one thread and on two is the same run."""
    from soilshock.io.case import load_case
    from soilshock.problems.registry import simulation_from_case
    from soilshock.solver.core.threads import max_threads

    case = load_case(EXAMPLES / "plate" / "plate_on_sand.toml", ["problem.cells=[31,40]"] + extra)
    runs = []
    for threads in (1, max(2, max_threads())):
        sim = simulation_from_case(case)
        sim.threads = threads
        sim.run(1.0, max_steps=60)
        runs.append(sim)
    a, b = runs
    assert a.step == b.step == 60 and a.t == b.t
    for name in ("W", "cons", "X", "Y", "FI", "FJ"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.abs(a.W[:, :, G2.UX]).max() > 1.0  # the plate did move the sand


def test_fractured_soil_swept_by_moving_faces_keeps_its_velocities_bounded():
    """Sand at zero stress (loose: below its reference density), opening along x so that every face between
    its cells separates, with u_y alternating +-1 m/s from column to column, on a grid whose nodes move
    at 50 m/s through it (the redistributed cells ahead of a penetrating rod do so at 100 m/s).  Without
    stress only transport acts, so no velocity may exceed the largest of the start (donor cells average).

    Separated faces took the decay's V (the left side's u_t) on both sides: the soil a face moved out of
    a cell carried its left neighbour's velocity along the face, and the alternation grew: 21 m/s and
    0.57 MPa after 300 steps; in the 200 m/s penetration the sand ahead of the rod reached 10^5 m/s and
    the run stopped (verification.md 8.7)."""
    from soilshock.solver import Boundary

    sand = preset("sand")
    rho = 0.97 * sand.reference_density
    assert sand.pressure(rho) == 0.0
    s = Simulation2D("planar", sand, (0.0, 0.2, 40), (0.0, 0.02, 4), [Region2D(-9, 9, -9, 9, SideState(rho))],
                     boundaries={"left": Boundary("transmitting"), "right": Boundary("transmitting"),
                                 "bottom": Boundary("wall"), "top": Boundary("wall")},
                     node_velocity=lambda X, Y: (50.0 + 0.0 * X, 0.0 * Y), predictor="nonlinear")
    xc, _ = s.centres()
    s.W[:, :, G2.UX] = 5.0 * (xc - 0.1) / 0.1
    s.W[:, :, G2.UY] = np.where(np.arange(40)[:, None] % 2 == 0, 1.0, -1.0)
    s.from_primitive()
    for _ in range(300):
        s.advance(s.stable_dt())
        assert np.max(np.abs(s.W[:, :, G2.UY])) <= 1.0 + 1e-12
    assert np.max(s.pressures()) == 0.0
    assert np.max(np.abs(s.W[:, :, G2.UY])) < 0.1   # and the alternation is damped


def test_a_steel_block_leaving_sand_flies_off_unstressed():
    """Steel moving away at 10 m/s from sand at rest: the sand takes no tension, the contact separates at
    once and the steel, a free body, keeps its uniform motion without stress (to round-off).

    The grid can follow only one side of the gap: in its middle, as the contact's nodes were, the
    steel's end cell was stretched over half of it and the steel rang at 220 MPa, its velocity between
    -14.4 and -9.5 m/s.  The nodes now follow the stiffer side (faces.face_flux)."""
    from soilshock.solver import Boundary

    steel, sand = preset("steel"), preset("sand")
    regions = [Region2D(-1, 0.0, -1, 1, SideState(7800.0, u=-10.0), "x", material=steel),
               Region2D(0.0, 1, -1, 1, SideState(sand.reference_density), "x", material=sand)]
    s = Simulation2D("planar", sand, (-0.05, 0.05, 20), (0.0, 0.01, 2), regions,
                     boundaries={"left": Boundary("free"), "right": Boundary("free"), "bottom": Boundary("wall"),
                                 "top": Boundary("wall")}, predictor="nonlinear", motion="surfaces")
    for _ in range(200):
        s.advance(s.stable_dt())
    st = s.mid == s.materials.index(steel)
    assert s.X[10, 0] < -0.3e-3   # the steel's end has left its start by more than 0.3 mm
    sigma = s.W[:, :, G2.SXX] - s.pressures()
    assert np.max(np.abs(sigma[st])) < 1.0   # [Pa]
    assert np.max(np.abs(s.W[:, :, G2.UX][st] + 10.0)) < 1e-9
