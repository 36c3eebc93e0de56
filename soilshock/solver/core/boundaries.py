"""Boundary kinds and the boundary of a domain end (1D) or side (2D).

The kinds are the kernel codes of :mod:`soilshock.riemann.boundary`, by the
names of case files: ``wall`` (rigid, free slip), ``free`` (zero stress),
``pressure`` (a prescribed pressure history, sigma = -p(t)), ``transmitting``
(the state outside continues the one inside) and ``symmetry`` (r = 0 of a
cylinder or sphere, the axis in 2D: a wall).  How a kind fills the ghost
cells beyond it is :mod:`soilshock.mesh.ghosts`; how it acts at the face is
the boundary form of the decay (riemann/boundary.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...riemann import boundary as B

BC_WALL = B.WALL
BC_FREE = B.FREE
BC_STRESS = B.STRESS
BC_TRANSMIT = B.TRANSMIT
BC_SYMMETRY = B.SYMMETRY

#: name in case files -> kernel code
BOUNDARIES = B.BOUNDARY_KINDS

#: the kinds whose face moves with the material (a material surface loaded from outside)
LAGRANGIAN_KINDS = ("free", "pressure")


@dataclass
class Boundary:
    """A domain end or side: wall, free, pressure (history), transmitting or symmetry."""

    kind: str = "transmitting"
    times: Sequence[float] = ()
    pressures: Sequence[float] = ()

    def pressure(self, t: float) -> float:
        """The outside pressure at time t (0 unless kind = 'pressure'; held beyond the history's ends)."""
        if self.kind != "pressure":
            return 0.0
        if len(self.times) == 1:
            return float(self.pressures[0])
        return float(np.interp(t, self.times, self.pressures))


def check_boundary(b: Boundary, where: str) -> None:
    """ValueError naming ``where`` unless ``b.kind`` is a boundary kind."""
    if b.kind not in BOUNDARIES:
        raise ValueError(f"{where}: kind must be one of {', '.join(BOUNDARIES)}, got {b.kind!r}")
