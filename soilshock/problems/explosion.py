"""Explosion of a charge inside soil (the paper's Fig. 3): run, record, compare.

A layered case (charge, then soil) runs in 1D; every step records the state
of the products-soil contact as the decay at the interface face gives it
(contact velocity U and pressure -Sigma: the "contact parameters" of the
paper), the pressure and velocity of the soil cell next to the contact, the
radius of the contact and of the shock front in the soil, and the largest
pressure each soil cell has seen (peak pressure against distance).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..io.case import Case, end_time
from ..riemann import state as Q
from ..solver import godunov1d as G
from .layers import LayersProblem
from .registry import simulation_from_case

#: a soil cell belongs to the disturbed region once its pressure exceeds this
FRONT_PRESSURE = 1e5  # Pa


@dataclass
class ExplosionHistory:
    """Histories of one run (SI): arrays over the recorded steps."""

    predictor: str
    R0: float
    t: np.ndarray
    contact_radius: np.ndarray
    contact_velocity: np.ndarray
    contact_pressure: np.ndarray
    cell_pressure: np.ndarray
    cell_velocity: np.ndarray
    cell_stress: np.ndarray  # sigma_rr = s_rr - p of the soil cell next to the contact
    front_radius: np.ndarray
    peak_radius: np.ndarray
    peak_pressure: np.ndarray
    wall_time: float
    steps: int
    cells: int
    info: dict = field(default_factory=dict)

    def at_front(self, radius: float, what: str = "contact_pressure") -> float:
        """Value of a history when the shock front passes ``radius``."""
        i = int(np.searchsorted(self.front_radius, radius))
        if i >= len(self.t):
            raise ValueError(f"the front never reached r = {radius:g} m (it reached {self.front_radius[-1]:g} m)")
        return float(getattr(self, what)[i])

    def peak_at(self, radius: float) -> float:
        """Peak pressure of the soil at ``radius`` (interpolated over the cells)."""
        return float(np.interp(radius, self.peak_radius, self.peak_pressure))

    def columns(self) -> dict[str, np.ndarray]:
        return {"t": self.t, "contact_radius": self.contact_radius, "contact_velocity": self.contact_velocity,
                "contact_pressure": self.contact_pressure, "cell_pressure": self.cell_pressure,
                "cell_velocity": self.cell_velocity, "cell_stress": self.cell_stress,
                "front_radius": self.front_radius}


def run_explosion(case: Case, *, t_end: float | None = None, every: int = 1) -> ExplosionHistory:
    """Run a layered charge-in-soil case and record its contact histories.

    The interface recorded is the outer face of the first layer (the charge).
    """
    if not isinstance(case.problem, LayersProblem) or len(case.problem.layers) < 2:
        raise ValueError("an explosion case is a 'layers' problem with the charge first and soil after it")
    sim = simulation_from_case(case)
    f = case.problem.layers[0].cells  # interface face; its right cell is the first soil cell
    R0 = case.problem.layers[0].outer
    n_soil = case.problem.layers[1].cells
    soil = slice(f, f + n_soil)
    rec = {k: [] for k in ("t", "r", "U", "pc", "pcell", "ucell", "scell", "front")}
    peak_p = np.zeros(n_soil)
    peak_r = 0.5 * (sim.rf[f:f + n_soil] + sim.rf[f + 1:f + n_soil + 1])

    def record(s):
        p = s.aux[soil, G.AUX_P]
        centres = 0.5 * (s.rf[f:f + n_soil] + s.rf[f + 1:f + n_soil + 1])
        higher = p > peak_p
        peak_p[higher] = p[higher]
        peak_r[higher] = centres[higher]
        if s.step % every:
            return
        hit = np.nonzero(p > FRONT_PRESSURE)[0]
        rec["t"].append(s.t)
        rec["r"].append(s.rf[f])
        rec["U"].append(s.FR[f, G.FR_U])
        rec["pc"].append(-s.FR[f, G.FR_SIGMA])
        rec["pcell"].append(p[0])
        rec["ucell"].append(s.W[f, Q.U])
        rec["scell"].append(s.W[f, Q.S] - p[0])
        rec["front"].append(centres[hit[-1]] if len(hit) else s.rf[f])

    t0 = time.perf_counter()
    sim.run(end_time(case) if t_end is None else t_end, on_step=record)
    wall = time.perf_counter() - t0
    a = {k: np.asarray(v) for k, v in rec.items()}
    return ExplosionHistory(case.solver.predictor, R0, a["t"], a["r"], a["U"], a["pc"], a["pcell"], a["ucell"],
                            a["scell"], a["front"], peak_r.copy(), peak_p.copy(), wall, sim.step, sim.cells,
                            info={"final_profile": sim.profile(), "mass": sim.totals()[0]})
