"""The steel rod striking sand (the paper's Fig. 4), axisymmetric.

A flat-ended steel rod (20 mm diameter in the paper, 1000 mm long; 400 mm
modelled) strikes sand at rest. The paper gives no impact velocity
(seed-notes: the group's experiments span 50-450 m/s); ``velocity`` sets it.
One structured grid in (x, r): the rod for x < 0, r < R; void beside it; the
sand for x > 0. The contact is a Lagrangian interface; the rod's side and
rear and the sand's surface are free surfaces (``motion = "surfaces"``).

A slide line along r = R (``slide``, solver.godunov2d.slideline) splits the grid
into the rod with the sand ahead of it, and the void with the sand around.
Along the rod's side the rod slips freely on the sand; ahead of the rod the
sand flows out across the line. Without it the grid folds at the rod's edge
once the rod has penetrated about five cells.

Recorded every step: the contact force on the rod's end, the force across
the rod five diameters from its end (the paper's "inverse experiment"
reading), and the penetration on the axis.

This module is also the problem type ``rod_impact`` of case files: its
``[problem]`` table (:class:`RodImpactProblem`), its checks, the set-up from
a case (:func:`rod_impact_from_case`, :func:`rod_impact_simulation`) and its
outputs (fields snapshots, gauges, ``forces.csv`` by :class:`RodForces` and
``forces.png``).  The solver is imported when a simulation is built, not
with this module (validating a case imports it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Literal, NamedTuple

import numpy as np
from pydantic import Field, model_validator

from ..io.history import FORCES_NAME, read_history
from ..io.sections import NO_VALUE, Length, MaterialRef, Section, Time, Velocity, err, raise_errors
from ..materials import preset
from ..materials.model import Material
from .registry import ProblemType, RunScalar, RunSize

if TYPE_CHECKING:  # pragma: no cover
    from ..io.case import Case
    from ..solver import Simulation2D

#: the columns of forces.csv
FORCE_COLUMNS = ("t [s]", "contact force [N]", "section force [N]", "penetration [m]", "rod velocity [m/s]")


@dataclass
class RodImpact:
    """The problem as data (SI units)."""

    velocity: float = 200.0        # impact velocity [m/s] (at 200 m/s the two predictors' first forces differ 3.5x)
    rod_radius: float = 0.010      # [m], the paper's 20 mm diameter
    rod_length: float = 0.400      # modelled length [m]: the rear's reflection reaches the section five diameters
                                   # up after (2 L - 0.1 m) / c_bar = 138 us, the end after 158 us
    sand_depth: float = 0.060      # [m] along the axis
    sand_radius: float = 0.040     # [m]
    cell: float = 0.5e-3           # cell size [m]
    predictor: str = "nonlinear"
    cfl: float = 0.5
    adaptive_tolerance: float = 0.01   # the adaptive predictor's jump threshold
    section: float | None = None   # distance of the recorded section from the rod's end [m] (None: 5 diameters)
    slide: bool = True   # a slide line along r = R (free slip rod/soil), so the rod can penetrate
    rear: str = "free"   # the modelled rod's rear: "free" (its end) or "transmitting" (the rod goes on; in 2D
                         # about 10 % of the bar wave comes back from it: docs/verification.md, section 8)
    rod_material: Material | None = None    # None: the preset "steel"
    sand_material: Material | None = None   # None: the preset "sand"
    threads: int | None = None   # threads of the 2D passes (None: every core; the results do not depend on it)
    order: int = 1                 # 1: the paper's first-order scheme; 2: MUSCL-Hancock (godunov2d/muscl.py)
    slide_friction: float = 0.0    # Coulomb friction of the rod's side on the soil along the slide line (0: free slip)
    inverse: bool = False          # the "inverse experiment": the soil moves at -velocity onto the rod at rest
    tension_cutoff: str = "faces"  # "principal": no principal tension in the soil beyond its cut-off (Simulation2D)
    edge_cell: float | None = None  # [m] radial cell size at r = rod_radius, growing by edge_growth per cell to
                                    # ``cell`` on both sides (None: uniform); resolves the relief at the rod's corner
    edge_growth: float = 1.15
    far_growth: float | None = None    # the soil's cells grow by this per cell beyond uniform_depth along the
                                       # axis and uniform_radius across it (None: uniform to the far sides)
    uniform_depth: float | None = None   # [m] (None: the rod's length)
    uniform_radius: float | None = None  # [m] (None: ten rod radii)
    stop_at_rest: bool = False   # end the run when the rod's mean velocity (in the soil's frame) has fallen to zero
    section_follows_rod: bool = False   # the section is read at section_distance behind the rod's current end
                                        # (False: at the point where the end was at the start, fixed in the soil)
    soil_sides: str = "transmitting"   # the soil's bottom and outer side: "transmitting" or "wall" (a rigid,
                                       # free-slip container)

    @property
    def section_distance(self) -> float:
        return 10.0 * self.rod_radius if self.section is None else self.section

    def materials(self) -> tuple[Material, Material]:
        """(rod, soil) materials."""
        return (self.rod_material or preset("steel"), self.sand_material or preset("sand"))


@dataclass
class ForceHistory:
    t: list[float] = field(default_factory=list)
    contact: list[float] = field(default_factory=list)   # force on the rod's end face [N], compression > 0
    section: list[float] = field(default_factory=list)   # force across the rod five diameters from its end [N]
    penetration: list[float] = field(default_factory=list)  # displacement of the contact on the axis [m]
    velocity: list[float] = field(default_factory=list)  # the rod's mean velocity along x (its momentum over its
                                                          # mass) in the soil's frame [m/s]
    rod_stress_ratio: float = 0.0   # the largest von Mises stress in the rod over its yield stress, so far
    stopped: str | None = None   # why the run ended before t_end (the SimulationError's message), if it did
    simulation: "Simulation2D | None" = field(default=None, repr=False)   # the run, as it ended


def rod_impact_simulation(case: RodImpact) -> "Simulation2D":
    """The Simulation2D of the problem (x: the axis, y: the radius)."""
    from ..riemann import SideState
    from ..solver import Boundary, Region2D, Simulation2D

    steel, sand = case.materials()
    if case.rear not in ("transmitting", "free"):
        raise ValueError(f"rear must be 'transmitting' or 'free', got {case.rear!r}")
    if steel.name == sand.name:
        raise ValueError(f"the rod and the soil must be different materials, got {steel.name!r} for both")
    if case.soil_sides not in ("transmitting", "wall"):
        raise ValueError(f"soil_sides must be 'transmitting' or 'wall', got {case.soil_sides!r}")
    if case.soil_sides == "wall" and case.inverse:
        raise ValueError("soil_sides = 'wall' with the inverse experiment: a container moving onto the rod is "
                         "not modelled")
    h = case.cell
    g = grid_layout(h, case.rod_length, case.sand_depth, case.sand_radius, case.rod_radius, case.edge_cell,
                    case.edge_growth, case.far_growth, case.uniform_depth, case.uniform_radius)
    if g.ny_rod < 2 or g.ny_uniform <= g.ny_rod:
        raise ValueError(f"cell = {h:g} m: the rod needs at least 2 cells across its radius and the sand must "
                         f"be wider than the rod (rod_radius {case.rod_radius:g} m, sand_radius "
                         f"{case.sand_radius:g} m)")
    x0, ny, r_rod = g.x0, g.ny, g.r_rod
    nodes = None
    if g.x is not None or g.y is not None:   # graded cells (a node row at the rod's radius itself)
        X, Y = np.meshgrid(np.linspace(x0, g.x1, g.nx + 1) if g.x is None else g.x,
                           np.linspace(0.0, g.y1, g.ny + 1) if g.y is None else g.y, indexing="ij")
        nodes = (X, Y)
    u_rod, u_soil = (0.0, -case.velocity) if case.inverse else (case.velocity, 0.0)
    # (the regions reach beyond the grid on every side but the rod's radius and the soil's surface x = 0)
    beyond = 1.0 + g.x1 - x0 + g.y1
    regions = [Region2D(x0 - beyond, 0.0, -beyond, r_rod, SideState(steel.reference_density, u=u_rod), material=steel),
               Region2D(x0 - beyond, 0.0, r_rod, g.y1 + beyond, None, void=True),
               Region2D(0.0, g.x1 + beyond, -beyond, g.y1 + beyond, SideState(sand.reference_density, u=u_soil),
                        material=sand)]
    return Simulation2D("axisymmetric", sand, (x0, g.x1, g.nx), (0.0, g.y1, ny), regions,
                        boundaries={"left": Boundary(case.rear), "right": Boundary(case.soil_sides),
                                    "top": Boundary(case.soil_sides)},
                        predictor=case.predictor, cfl=case.cfl, adaptive_tolerance=case.adaptive_tolerance,
                        motion="surfaces", order=case.order, slide_friction=case.slide_friction,
                        tension_cutoff=case.tension_cutoff,
                        slide_y=r_rod if case.slide else None,
                        threads=case.threads, nodes=nodes)


class GridLayout(NamedTuple):
    """Where a rod impact's grid lies (x: the axis, the rod's end at 0; y: the radius)."""

    x0: float           # the rod's rear [m]
    x1: float           # the soil's far side [m]
    nx: int             # cells along x
    ny: int             # cells along y
    y1: float           # the soil's radius on the grid [m]
    y: np.ndarray | None  # the node radii with edge_cell or far_growth, else None: uniform
    r_rod: float        # the rod's radius on the grid (its node row) [m]
    ny_rod: int         # uniform cells across the rod's radius
    ny_uniform: int     # uniform cells across the soil's radius (with far_growth: to uniform_radius)
    x: np.ndarray | None = None   # the node positions along x with far_growth, else None: uniform


def grid_layout(h: float, rod_length: float, depth: float, radius: float, rod_radius: float,
                edge_cell: float | None, edge_growth: float, far_growth: float | None = None,
                uniform_depth: float | None = None, uniform_radius: float | None = None) -> GridLayout:
    """The grid of a rod impact on cells of size h: for the simulation, and for a case's size and domain.

    With ``far_growth`` the soil's cells are h to ``uniform_depth`` along the axis and to
    ``uniform_radius`` across it (defaults: the rod's length, ten rod radii), then grow by
    ``far_growth`` a cell to the far sides at ``depth`` and ``radius`` exactly (growing_nodes)."""
    nx_rod = round(rod_length / h)
    ny_rod = round(rod_radius / h)
    x = None
    if far_growth is None:
        nx_soil = round(depth / h)
        x1 = nx_soil * h
        ny_uniform = round(radius / h)
    else:
        soil_x = growing_nodes(rod_length if uniform_depth is None else uniform_depth, depth, h, far_growth)
        x = np.concatenate([np.linspace(-nx_rod * h, 0.0, nx_rod + 1)[:-1], soil_x])
        nx_soil, x1 = len(soil_x) - 1, depth
        ny_uniform = round((10.0 * rod_radius if uniform_radius is None else uniform_radius) / h)
    y, ny, r_rod = None, ny_uniform, ny_rod * h
    if edge_cell is not None:
        y = graded_radii(rod_radius, ny_uniform * h, h, edge_cell, edge_growth)
        r_rod = rod_radius
    if far_growth is not None:
        radial = growing_nodes(ny_uniform * h, radius, h, far_growth)
        y = radial if y is None else np.concatenate([y, radial[ny_uniform + 1:]])
    y1 = ny_uniform * h
    if y is not None:
        ny, y1 = len(y) - 1, float(y[-1])
    return GridLayout(-nx_rod * h, x1, nx_rod + nx_soil, ny, y1, y, r_rod, ny_rod, ny_uniform, x)


def growing_nodes(uniform: float, end: float, h: float, growth: float) -> np.ndarray:
    """Nodes on [0, end]: cells of size h to round(uniform / h) h, then growing by ``growth`` a cell
    (h growth, h growth², ...), as many as fit, all scaled up alike to end exactly at ``end`` (so no cell
    is smaller than h: the time step stays the uniform cells')."""
    n = max(1, round(uniform / h))
    nodes = list(np.linspace(0.0, n * h, n + 1))
    rest = end - n * h
    if rest < h:
        raise ValueError(f"must end a cell ({h:g} m) before the soil's far side ({end:g} m) at least: "
                         f"{n} cells of {h:g} m")
    sizes, d = [], h * growth
    while sum(sizes) + d <= rest:
        sizes.append(d)
        d *= growth
    if not sizes:
        sizes = [rest]
    scale = rest / sum(sizes)
    for size in sizes:
        nodes.append(nodes[-1] + size * scale)
    nodes[-1] = end
    return np.array(nodes)


def graded_radii(R: float, S: float, h: float, he: float, growth: float) -> np.ndarray:
    """Node radii on [0, S] with cells of size ``he`` at R, growing by ``growth`` per cell away from R
    up to ``h`` (then uniform, no larger than ``h`` nor smaller than the last growing cell over
    ``growth``, to end exactly at 0 and S)."""
    if not (0 < he <= h and growth > 1.0):
        raise ValueError(f"edge_cell must be in (0, cell] and edge_growth > 1, got {he!r}, {growth!r}")

    def side(length: float) -> list[float]:
        sizes = []
        d = he
        while d < h and sum(sizes) + d < length:
            sizes.append(d)
            d *= growth
        rest = length - sum(sizes)
        n = max(1, math.ceil(rest / h - 1e-9))
        # the rest's cells shrink from the last graded one by no more than the growth: a thin rest
        # (cell 5 mm, edge_cell 2.5 mm, R = 10 mm left 1.32 mm at the axis) would set the time step
        # below the edge cell's; it is merged with the last graded cells
        while sizes and rest / n < sizes[-1] / growth:
            rest += sizes.pop()
            n = max(1, math.ceil(rest / h - 1e-9))
        sizes += [rest / n] * n
        return sizes

    inner = side(R)   # from R towards the axis
    outer = side(S - R)
    y = [R]
    for d in inner:
        y.insert(0, y[0] - d)
    y[0] = 0.0
    for d in outer:
        y.append(y[-1] + d)
    y[-1] = S
    return np.array(y)


def contact_force(sim: "Simulation2D") -> float:
    """Force of the sand on the rod's end face, 2 pi sum(-Sigma A) over the contact faces [N]."""
    from ..solver import godunov2d as G2

    inter = sim.CI == G2.FACE_INTERFACE
    return float(2.0 * math.pi * np.sum(-sim.FI[:, :, G2.F_SIGMA][inter] * sim.FI[:, :, G2.F_AREA][inter]))


def section_force(sim: "Simulation2D", x: float, rod: str = "steel") -> float:
    """Compressive force across the cells of material ``rod`` whose column holds x: 2 pi sum(-sigma_xx y dy) [N]."""
    from ..solver import godunov2d as G2

    steel_id = next(k for k, m in enumerate(sim.materials) if m.name == rod)
    xc, _ = sim.centres()
    col = int(np.argmin(np.abs(xc[:, 0] - x)))
    F = 0.0
    for j in range(sim.shape[1]):
        if sim.mid[col, j] != steel_id:
            continue
        y0 = 0.5 * (sim.Y[col, j] + sim.Y[col + 1, j])
        y1 = 0.5 * (sim.Y[col, j + 1] + sim.Y[col + 1, j + 1])
        sig_xx = sim.W[col, j, G2.SXX] - sim.aux[col, j, G2.AUX_P]
        F += -sig_xx * 0.5 * (y1 * y1 - y0 * y0)
    return 2.0 * math.pi * F


def force_recorder(case: RodImpact, hist: ForceHistory, every: int = 1):
    """The ``on_step`` function that appends the forces to ``hist`` after every ``every`` steps (and the first)."""
    i_contact = round(case.rod_length / case.cell)
    x_section = -case.section_distance
    rod = case.materials()[0].name
    # the inverse experiment is the direct impact seen from the rod: its section is read at the point
    # of the direct impact's reading (fixed in the soil's frame), its penetration relative to the soil
    v_frame = case.velocity if case.inverse else 0.0

    yield_rod = case.materials()[0].yield_stress(0.0)

    def record(s):
        if s.step == 1 or s.step % every == 0:
            hist.t.append(s.t)
            hist.contact.append(contact_force(s))
            x_end = float(s.X[i_contact, 0])
            hist.section.append(section_force(s, x_end + x_section if case.section_follows_rod
                                              else x_section - v_frame * s.t, rod))
            hist.penetration.append(x_end + v_frame * s.t)
            velocity, ratio = rod_motion(s, rod, yield_rod)
            hist.velocity.append(velocity + v_frame)
            hist.rod_stress_ratio = max(hist.rod_stress_ratio, ratio)
        hist.simulation = s   # (the summary reads the soil's motion from the last state)
    return record


#: a transmitting target's far sides moving faster than this fraction of the impact velocity, or than half
#: the rod's velocity at the end: too small a target for the rod's rest (the summary warns)
DRIFT_WARNING = 0.01


def soil_drift(sim: "Simulation2D", soil: str) -> tuple[float, float]:
    """How the soil moves as a whole: its momentum over its mass along x on the grid, and the largest
    mass-weighted mean outward normal velocity of its two far sides (the bottom x = x1: u_x over the soil
    cells of the last cell row; the outer side y = y1: u_y over those of the last column) [m/s].

    With transmitting far sides a target is a half-space only while the rod's momentum has not reached
    them; once it has, the target drifts off with it, and a slow rod comes to rest on moving soil."""
    soil_id = next(k for k, m in enumerate(sim.materials) if m.name == soil)
    cells = sim.mid == soil_id
    c = sim.cons
    mass = float(np.sum(c[..., 0][cells]))
    drift = float(np.sum(c[..., 1][cells]) / mass) if mass > 0 else 0.0
    sides = []
    for side, k in ((np.s_[-1, :], 1), (np.s_[:, -1], 2)):
        m, on = c[side][:, 0], cells[side]
        if np.any(on):
            sides.append(float(np.sum(c[side][:, k][on]) / np.sum(m[on])))
    return drift, max(sides, default=0.0)


def rod_motion(sim: "Simulation2D", rod: str, yield_stress: float) -> tuple[float, float]:
    """The rod's mean velocity along x (its momentum over its mass) [m/s], and its largest von Mises stress
    over ``yield_stress`` (sqrt(3 J2), J2 = (s_xx² + s_yy² + s_tt²)/2 + s_xy²; below 1 the rod is elastic
    everywhere: no plastic strain)."""
    from ..solver import godunov2d as G2

    rod_id = next(k for k, m in enumerate(sim.materials) if m.name == rod)
    cells = sim.mid == rod_id
    c = sim.cons[cells]
    velocity = float(np.sum(c[:, 1]) / np.sum(c[:, 0]))
    W = sim.W[cells]
    j2 = 0.5 * (W[:, G2.SXX] ** 2 + W[:, G2.SYY] ** 2 + W[:, G2.STT] ** 2) + W[:, G2.SXY] ** 2
    ratio = float(np.sqrt(3.0 * np.max(j2)) / yield_stress) if yield_stress > 0 and len(W) else 0.0
    return velocity, ratio


def run_rod_impact(case: RodImpact, t_end: float, every: int = 1) -> ForceHistory:
    """Run to t_end and record the forces after every ``every`` steps (and after the first).

    A run that goes bad (without the slide line, the grid folds at the rod's
    edge after about five cells of penetration) ends early: the history
    keeps what was recorded and ``stopped`` says why, with the step and time.
    """
    from ..solver import SimulationError

    sim = rod_impact_simulation(case)
    hist = ForceHistory(simulation=sim)
    try:
        sim.run(t_end, on_step=force_recorder(case, hist, every))
    except SimulationError as failure:
        hist.stopped = str(failure)
    return hist


def rod_impact_from_case(case: "Case") -> RodImpact:
    """The RodImpact of a validated case whose problem is ``rod_impact``."""
    prob = case.problem
    return RodImpact(velocity=prob.velocity, rod_radius=prob.rod_radius, rod_length=prob.rod_length,
                     sand_depth=prob.soil_depth, sand_radius=prob.soil_radius, cell=prob.cell,
                     predictor=case.solver.predictor, cfl=0.5 if case.solver.cfl is None else case.solver.cfl,
                     adaptive_tolerance=case.solver.adaptive_tolerance,
                     section=prob.section, slide=prob.slide_line, rear=prob.rear, threads=case.solver.threads,
                     order=case.solver.order, slide_friction=prob.slide_friction, inverse=prob.inverse,
                     tension_cutoff=case.solver.tension_cutoff, edge_cell=prob.edge_cell, edge_growth=prob.edge_growth,
                     stop_at_rest=prob.stop_at_rest, section_follows_rod=prob.section_follows_rod,
                     soil_sides=prob.soil_sides, far_growth=prob.far_growth, uniform_depth=prob.uniform_depth,
                     uniform_radius=prob.uniform_radius,
                     rod_material=case.material_at(prob.rod_material, ("problem", "rod_material")),
                     sand_material=case.material_at(prob.soil_material, ("problem", "soil_material")))


# --------------------------------------------------------------------------
# the problem type of case files
# --------------------------------------------------------------------------
class RodImpactProblem(Section):
    """A flat-ended rod striking a soil half-space head on, axisymmetric 2D (the paper's Fig. 4).

    The rod (x < 0, r < rod_radius) moves at ``velocity`` into the soil
    (x > 0) at rest; beside the rod is void.  One structured grid of square
    cells of side ``cell``; the contact is a Lagrangian interface, the rod's
    side and rear and the soil's surface are free surfaces, the soil's far
    sides transmitting or a rigid container (``soil_sides``; docs/models.md, section 15).  Recorded every step:
    the contact force on the rod's end, the force across the rod at
    ``section`` from its end, the penetration on the axis.
    """

    type: Literal["rod_impact"] = Field(..., description="problem type")
    rod_material: MaterialRef = Field("steel", description="material of the rod: a name defined in [materials], a "
                                      "preset name, or an inline material table", json_schema_extra={"kind": "material"})
    soil_material: MaterialRef = Field("sand", description="material of the soil: a name defined in [materials], a "
                                       "preset name, or an inline material table",
                                       json_schema_extra={"kind": "material"})
    velocity: Velocity = Field(200.0, gt=0, description="impact velocity (the paper gives none)")
    rod_radius: Length = Field(0.010, gt=0, description="rod radius (the paper: 20 mm diameter)")
    rod_length: Length = Field(0.400, gt=0, description="modelled length of the rod (the paper's is 1 m; the "
                               "reflection from a free rear reaches the end after 2 L / c, 158 us in steel)")
    rear: Literal["free", "transmitting"] = Field("free", description="the modelled rod's rear: its free end, or "
                                                  "transmitting (the rod goes on; in 2D about 10 % of a bar wave "
                                                  "comes back from it)")
    slide_line: bool = Field(True, strict=True, description="a slide line along the rod's radius (free slip of "
                             "rod on soil, soil flowing across it ahead of the rod), so the rod can penetrate; "
                             "without it the grid folds at the rod's edge after about five cells")
    slide_friction: float = Field(0.0, ge=0, description="Coulomb friction coefficient of the rod's side on the "
                                  "soil along the slide line: |T| <= mu |Sigma|, limited by the softer side's "
                                  "shear strength (0: free slip)")
    inverse: bool = Field(False, strict=True, description="the inverse experiment: the soil moves at -velocity "
                          "onto the rod at rest (the forces are the direct impact's by Galilean invariance; the "
                          "section is read where the direct impact reads it, the penetration relative to the soil)")
    soil_depth: Length = Field(0.060, gt=0, description="depth of the soil along the axis")
    soil_sides: Literal["transmitting", "wall"] = Field(
        "transmitting", description="the soil's bottom and outer side: transmitting (the soil goes on; once the "
        "rod's momentum has reached them, the target drifts off with it, and a slow rod comes to rest on the "
        "moving soil, not in the laboratory: the summary says how fast the soil's far sides move) or wall (a "
        "rigid free-slip container that keeps the momentum: its reflections are part of the result)")
    soil_radius: Length = Field(0.040, gt=0, description="radius of the soil")
    cell: Length = Field(1e-3, gt=0, description="cell size (square cells)")
    edge_cell: Length | None = Field(None, gt=0, description="radial cell size at the rod's radius: the cells "
                                     "grow from it by edge_growth a cell to `cell` on both sides (a study of the "
                                     "relief at the rod's corner, docs/verification.md 8.2; the time step follows "
                                     "the smallest cell). Default: uniform cells")
    edge_growth: float = Field(1.15, gt=1, le=2, description="growth of the radial cell size per cell away from "
                               "the rod's radius, with edge_cell [-]")
    far_growth: float | None = Field(None, gt=1, le=1.5, description="the soil's cells grow by this factor a "
                                     "cell beyond uniform_depth along the axis and uniform_radius across it, to "
                                     "the far sides: a large target (whose sides send back little, and late) for "
                                     "about the cells of a small one (docs/verification.md 8.7) [-]. Default: "
                                     "uniform cells to the far sides")
    uniform_depth: Length | None = Field(None, gt=0, description="with far_growth: the depth of the soil's "
                                         "uniform cells (default: the rod's length)")
    uniform_radius: Length | None = Field(None, gt=0, description="with far_growth: the radius of the soil's "
                                          "uniform cells (default: ten rod radii)")
    section: Length | None = Field(None, gt=0, description="distance from the rod's end of the section whose "
                                   "force is recorded (default five diameters, the paper's)")
    time: Time = Field(25e-6, gt=0, description="end time of the run")
    section_follows_rod: bool = Field(False, strict=True, description="read the section force at `section` "
                                      "behind the rod's current end (for a long penetration); false: where the "
                                      "end was at the start, fixed in the soil (Fig. 4's 100 us)")
    stop_at_rest: bool = Field(False, strict=True, description="end the run (completed) once the rod's mean "
                               "velocity in the soil's frame has fallen to zero: the rod has come to rest (time is "
                               "then the longest the run may take)")

    @model_validator(mode="after")
    def _check(self):
        h = self.cell
        errors = []
        if round(self.rod_radius / h) < 2:
            errors.append(err(("cell",), f"must give the rod at least 2 cells across its radius "
                               f"({self.rod_radius:g} m)", h))
        if round(self.soil_radius / h) <= round(self.rod_radius / h):
            errors.append(err(("soil_radius",), f"must exceed the rod radius ({self.rod_radius:g} m) by a cell "
                               f"({h:g} m) at least", self.soil_radius))
        for name in ("rod_length", "soil_depth"):
            if round(getattr(self, name) / h) < 2:
                errors.append(err((name,), f"must hold at least 2 cells of {h:g} m", getattr(self, name)))
        if not self.section_distance <= self.rod_length - 2 * h:
            errors.append(err(("section",), f"{self.section_distance:g} m from the rod's end must lie inside the "
                               f"modelled rod, two cells from its rear at least (rod_length {self.rod_length:g} m)",
                               self.section if self.section is not None else "five diameters (the default)"))
        if self.edge_cell is not None and not self.edge_cell <= h:
            errors.append(err(("edge_cell",), f"must not exceed the cell size ({h:g} m)", self.edge_cell))
        if self.far_growth is None:
            for name in ("uniform_depth", "uniform_radius"):
                if getattr(self, name) is not None:
                    errors.append(err((name,), "sets where the cells start to grow: needs far_growth",
                                      getattr(self, name)))
        else:
            for name, far, uniform in (("uniform_depth", self.soil_depth, self.rod_length),
                                       ("uniform_radius", self.soil_radius, 10.0 * self.rod_radius)):
                value = getattr(self, name)
                try:   # (the layout's own check: validate refuses what the run would)
                    growing_nodes(uniform if value is None else value, far, h, self.far_growth)
                except ValueError as exc:
                    errors.append(err((name,), str(exc), value if value is not None
                                      else f"{uniform:g} m (the default)"))
            if max(1, round((10.0 * self.rod_radius if self.uniform_radius is None else self.uniform_radius)
                            / h)) <= round(self.rod_radius / h):
                errors.append(err(("uniform_radius",), f"must exceed the rod radius ({self.rod_radius:g} m) "
                                  f"by a cell ({h:g} m) at least", self.uniform_radius))
        if self.soil_sides == "wall" and self.inverse:
            errors.append(err(("soil_sides",), "wall (a rigid container) is not modelled with the inverse "
                              "experiment (inverse = true), whose soil moves onto the rod", self.soil_sides))
        if self.slide_friction > 0 and not self.slide_line:
            errors.append(err(("slide_friction",), "acts on the slide line: needs slide_line = true",
                              self.slide_friction))
        if errors:
            raise_errors(errors)
        return self

    @property
    def section_distance(self) -> float:
        return 10.0 * self.rod_radius if self.section is None else self.section


def check(case: "Case", errors: list) -> None:
    """Two different materials; Godunov's scheme; no grid, motion or sides of [solver], [boundaries]."""
    prob: RodImpactProblem = case.problem
    mats = [case.resolve_material(getattr(prob, f"{role}_material"), ("problem", f"{role}_material"), errors)
            for role in ("rod", "soil")]
    if all(m is not None for m in mats) and mats[0].name == mats[1].name:
        errors.append(err(("problem", "soil_material"), f"must be another material than the rod's "
                          f"({mats[0].name!r}: the forces are read by material)", prob.soil_material))
    solver = case.solver
    if solver.scheme != "godunov":
        errors.append(err(("solver", "scheme"), "a rod_impact problem runs with the godunov scheme only",
                          solver.scheme))
    # (compared with the defaults, not with what was set: a resolved case lists every key)
    for key in ("cells", "motion"):
        if getattr(solver, key) != type(solver).model_fields[key].default:
            errors.append(err(("solver", key), "not used by a rod_impact problem (its grid is set by "
                              "problem.cell, its nodes follow the surfaces)", getattr(solver, key)))
    default_ends = type(case.boundaries)()
    for key in ("left", "right", "bottom", "top"):
        if getattr(case.boundaries, key) != getattr(default_ends, key):
            errors.append(err(("boundaries", key), "not used by a rod_impact problem (the rod's sides "
                              "are free, the soil's far sides are set by problem.soil_sides)", NO_VALUE))


def _grid(prob: "RodImpactProblem") -> GridLayout:
    """The grid of a case (as rod_impact_simulation lays it out; an edge_cell above the cell, which the
    case's check refuses, taken as the cell)."""
    return grid_layout(prob.cell, prob.rod_length, prob.soil_depth, prob.soil_radius, prob.rod_radius,
                       None if prob.edge_cell is None else min(prob.edge_cell, prob.cell), prob.edge_growth,
                       prob.far_growth, prob.uniform_depth, prob.uniform_radius)


def domain(case: "Case") -> tuple:
    g = _grid(case.problem)
    return ((g.x0, g.x1), (0.0, g.y1))


def size(case: "Case") -> RunSize:
    prob: RodImpactProblem = case.problem
    g = _grid(prob)
    nx, ny = g.nx, g.ny
    speed = 0.0
    for role in ("rod", "soil"):
        try:
            mat = case.material_at(getattr(prob, f"{role}_material"), ("problem", f"{role}_material"))
            rho = mat.reference_density
            speed = max(speed, float(mat.longitudinal_speed(rho, mat.initial_max_density(rho))))
        except Exception:
            pass
    smallest, key = (prob.cell, "cell") if prob.edge_cell is None else (min(prob.edge_cell, prob.cell), "edge_cell")
    return RunSize(nx * ny, ("problem", "cell"), smallest, ("problem", key), speed + prob.velocity, 2)


def edge_release_time(case: "Case") -> float:
    """R / c_L of the rod at rest [s]: when the release from the rod's free side has reached its axis.

    Until then the middle of the end face is in the one-dimensional impact of the
    first decay (its force pi R^2 times the decay's stress, the paper's
    "instantaneous" force at t = 0); after it the whole face has felt its edge.
    """
    prob: RodImpactProblem = case.problem
    rod = case.material_at(prob.rod_material, ("problem", "rod_material"))
    rho = rod.reference_density
    return prob.rod_radius / float(rod.longitudinal_speed(rho, rod.initial_max_density(rho)))


def scalars(case: "Case") -> dict[str, RunScalar]:
    """``peak_contact_force_2d``: the largest contact force after :func:`edge_release_time`.

    The largest contact force of the whole history (``peak_contact_force``) is the
    first one, the 1D decay's; this one is the largest once the release from the
    rod's edge has crossed the end face (at 200 m/s 0.88 of the first on 1 mm
    cells, at 2 us: docs/verification.md 8.6).
    """
    t_release = edge_release_time(case)

    def peak_after_release(history) -> float:
        t = np.asarray(history.time.values, dtype=float)
        force = np.asarray(history["contact_force"].values, dtype=float)
        later = force[(t > t_release) & np.isfinite(force)]
        return float(later.max()) if later.size else math.nan

    return {"peak_contact_force_2d": RunScalar(
        "N", f"largest contact force after the release from the rod's edge has reached its axis "
             f"(t > R / c_L of the rod = {t_release * 1e6:.3g} us)", peak_after_release)}


def build(case: "Case") -> "Simulation2D":
    """The Simulation2D of a rod_impact case at t = 0."""
    return rod_impact_simulation(rod_impact_from_case(case))


class RodForces:
    """forces.csv of a rod impact: the contact and section forces and the penetration, a row per step
    (the recorder of a :class:`soilshock.runner.trackers.History`)."""

    file_name = FORCES_NAME
    columns = FORCE_COLUMNS

    def __init__(self, problem: RodImpact):
        self.problem = problem
        self.hist = ForceHistory()
        self.record = force_recorder(problem, self.hist)

    @property
    def rows(self) -> dict[str, list]:
        h = self.hist
        return {"t": h.t, "contact": h.contact, "section": h.section, "penetration": h.penetration,
                "velocity": h.velocity}

    def run_over(self) -> str | None:
        """With ``stop_at_rest``: why the run ends at this step (the rod's mean velocity has fallen to zero)."""
        h = self.hist
        if self.problem.stop_at_rest and len(h.velocity) > 1 and h.velocity[-1] <= 0.0:
            return (f"the rod came to rest (its mean velocity fell to zero) at a penetration of "
                    f"{h.penetration[-1] * 1e3:.4g} mm")
        return None

    def header(self) -> dict:
        pb = self.problem
        out = {"velocity [m/s]": pb.velocity, "predictor": pb.predictor, "cell [m]": pb.cell,
               "section [m from the rod's end]": pb.section_distance}
        for key, value, default in (("order", pb.order, 1), ("slide friction", pb.slide_friction, 0.0),
                                    ("section follows the rod", pb.section_follows_rod, False),
                                    ("inverse experiment", pb.inverse, False),
                                    ("tension cut-off", pb.tension_cutoff, "faces"),
                                    ("soil sides", pb.soil_sides, "transmitting")):
            if value != default:  # (the header of a run of the defaults stays as it was)
                out[key] = value
        return out

    def notes(self) -> list[str]:
        from ..runner.trackers import format_time

        h = self.hist
        if not h.contact:
            return []
        k = max(range(len(h.contact)), key=lambda i: h.contact[i])
        notes = [f"contact force: first {h.contact[0] / 1e3:.4g} kN, largest {h.contact[k] / 1e3:.4g} kN at "
                 f"{format_time(h.t[k])}, last {h.contact[-1] / 1e3:.4g} kN; penetration "
                 f"{h.penetration[-1] * 1e3:.3g} mm; the rod's velocity {h.velocity[-1]:.4g} m/s; its largest von "
                 f"Mises stress {h.rod_stress_ratio:.3g} of its yield stress"
                 + (" (no plastic strain)" if h.rod_stress_ratio < 1.0 else " (it yields)")]
        pb = self.problem
        if h.simulation is not None and not pb.inverse:
            drift, far = soil_drift(h.simulation, pb.materials()[1].name)
            notes.append(f"the soil: momentum over mass {drift:.3g} m/s along the axis; its far sides move "
                         f"outward at up to {far:.3g} m/s ({pb.soil_sides})")
            v_end = h.velocity[-1]
            riding = v_end > 0.0 and far >= 0.5 * v_end
            if pb.stop_at_rest and pb.soil_sides == "transmitting" and (riding or far > DRIFT_WARNING * pb.velocity):
                notes.append(f"warning: the target is too small for the rod's rest: its far sides move at "
                             f"{far:.3g} m/s (" + (f"the rod at {v_end:.3g} m/s" if riding else
                                                   f"more than {DRIFT_WARNING:.0%} of the impact velocity")
                             + "). The rod's momentum has reached them and the target drifts off with it, so "
                             "the rod comes to rest on moving soil and its penetration goes on with the soil. "
                             "Give a larger soil_depth and soil_radius, or soil_sides = 'wall' (a rigid "
                             "container); docs/verification.md 8.7")
        return notes

    def plot(self, path: Path, title: str) -> Path:
        return plot_forces(path, self.hist, title, self.problem.section_distance * 1e3)


def read_forces(path: str | Path) -> dict[str, list[float]]:
    """The columns of a rod impact's forces.csv by short name (t, contact, section, penetration)."""
    cols = read_history(path)
    # (a file written before the rod velocity was recorded has no such column)
    return {k: cols[c] for k, c in zip(("t", "contact", "section", "penetration", "velocity"), FORCE_COLUMNS)
            if c in cols}


def plot_forces(path: Path, hist: ForceHistory, title: str, section_mm: float) -> Path:
    """The contact force and the section force against time."""
    from ..plot import plot_force_histories

    return plot_force_histories(path, hist.t, [("contact, rod's end", hist.contact, {"color": "k", "ls": "-"}),
                                               (f"section {section_mm:g} mm up the rod", hist.section,
                                                {"color": "k", "ls": "-."})], title)


def outputs(case: "Case") -> list:
    """fields_NNNN.h5/.xmf, forces.csv, gauges.csv and forces.png."""
    from ..io.gauges import Sampler2D
    from ..runner.trackers import FieldsSnapshots, Gauges, History, HistoryFigure

    history = History(RodForces(rod_impact_from_case(case)))
    return [FieldsSnapshots(), history, Gauges(Sampler2D()), HistoryFigure(history)]


PROBLEM_TYPE = ProblemType(name="rod_impact", schema=RodImpactProblem, dimension=2, build=build, outputs=outputs,
                           check=check, domain=domain, size=size, scalars=scalars, order=30)
