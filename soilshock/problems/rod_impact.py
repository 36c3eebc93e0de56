"""The steel rod striking sand (the paper's Fig. 4), axisymmetric.

A flat-ended steel rod (20 mm diameter in the paper, 1000 mm long; 400 mm
modelled) strikes sand at rest. The paper gives no impact velocity
(seed-notes: the group's experiments span 50-450 m/s); ``velocity`` sets it.
One structured grid in (x, r): the rod for x < 0, r < R; void beside it; the
sand for x > 0. The contact is a Lagrangian interface; the rod's side and
rear and the sand's surface are free surfaces (``motion = "surfaces"``).

A slide line along r = R (``slide``, godunov2d.slide_line) splits the grid
into the rod with the sand ahead of it, and the void with the sand around.
Along the rod's side the rod slips freely on the sand; ahead of the rod the
sand flows out across the line. Without it the grid folds at the rod's edge
once the rod has penetrated about four cells.

Recorded every step: the contact force on the rod's end, the force across
the rod five diameters from its end (the paper's "inverse experiment"
reading), and the penetration on the axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..materials import preset
from ..materials.model import Material
from ..riemann import SideState
from ..solver import godunov2d as G2
from ..solver import Boundary, SimulationError
from ..solver import Region2D, Simulation2D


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
    stopped: str | None = None   # why the run ended before t_end (the SimulationError's message), if it did
    simulation: Simulation2D | None = field(default=None, repr=False)   # the run, as it ended


def rod_impact_simulation(case: RodImpact) -> Simulation2D:
    """The Simulation2D of the problem (x: the axis, y: the radius)."""
    steel, sand = case.materials()
    if case.rear not in ("transmitting", "free"):
        raise ValueError(f"rear must be 'transmitting' or 'free', got {case.rear!r}")
    if steel.name == sand.name:
        raise ValueError(f"the rod and the soil must be different materials, got {steel.name!r} for both")
    h = case.cell
    nx_rod = round(case.rod_length / h)
    nx_sand = round(case.sand_depth / h)
    ny = round(case.sand_radius / h)
    ny_rod = round(case.rod_radius / h)
    if ny_rod < 2 or ny <= ny_rod:
        raise ValueError(f"cell = {h:g} m: the rod needs at least 2 cells across its radius and the sand must "
                         f"be wider than the rod (rod_radius {case.rod_radius:g} m, sand_radius "
                         f"{case.sand_radius:g} m)")
    x0 = -nx_rod * h
    regions = [Region2D(x0 - 1, 0.0, -1.0, ny_rod * h, SideState(steel.reference_density, u=case.velocity), material=steel),
               Region2D(x0 - 1, 0.0, ny_rod * h, 1.0, None, void=True),
               Region2D(0.0, 1.0, -1.0, 1.0, SideState(sand.reference_density), material=sand)]
    return Simulation2D("axisymmetric", sand, (x0, nx_sand * h, nx_rod + nx_sand), (0.0, ny * h, ny), regions,
                        boundaries={"left": Boundary(case.rear), "right": Boundary("transmitting"),
                                    "top": Boundary("transmitting")},
                        predictor=case.predictor, cfl=case.cfl, adaptive_tolerance=case.adaptive_tolerance,
                        motion="surfaces",
                        slide_y=ny_rod * h if case.slide else None)


def contact_force(sim: Simulation2D) -> float:
    """Force of the sand on the rod's end face, 2 pi sum(-Sigma A) over the contact faces [N]."""
    inter = sim.CI == G2.FACE_INTERFACE
    return float(2.0 * math.pi * np.sum(-sim.FI[:, :, G2.F_SIGMA][inter] * sim.FI[:, :, G2.F_AREA][inter]))


def section_force(sim: Simulation2D, x: float, rod: str = "steel") -> float:
    """Compressive force across the cells of material ``rod`` whose column holds x: 2 pi sum(-sigma_xx y dy) [N]."""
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

    def record(s):
        if s.step == 1 or s.step % every == 0:
            hist.t.append(s.t)
            hist.contact.append(contact_force(s))
            hist.section.append(section_force(s, x_section, rod))
            hist.penetration.append(float(s.X[i_contact, 0]))
    return record


def run_rod_impact(case: RodImpact, t_end: float, every: int = 1) -> ForceHistory:
    """Run to t_end and record the forces after every ``every`` steps (and after the first).

    A run that goes bad (without the slide line, the grid folds at the rod's
    edge after about four cells of penetration) ends early: the history
    keeps what was recorded and ``stopped`` says why, with the step and time.
    """
    sim = rod_impact_simulation(case)
    hist = ForceHistory(simulation=sim)
    try:
        sim.run(t_end, on_step=force_recorder(case, hist, every))
    except SimulationError as err:
        hist.stopped = str(err)
    return hist


def rod_impact_from_case(case) -> RodImpact:
    """The RodImpact of a validated case whose problem is ``rod_impact`` (soilshock.io.case)."""
    prob = case.problem
    return RodImpact(velocity=prob.velocity, rod_radius=prob.rod_radius, rod_length=prob.rod_length,
                     sand_depth=prob.soil_depth, sand_radius=prob.soil_radius, cell=prob.cell,
                     predictor=case.solver.predictor, cfl=0.5 if case.solver.cfl is None else case.solver.cfl,
                     adaptive_tolerance=case.solver.adaptive_tolerance,
                     section=prob.section, slide=prob.slide_line, rear=prob.rear,
                     rod_material=case.problem_material("rod"),
                     sand_material=case.problem_material("soil"))
