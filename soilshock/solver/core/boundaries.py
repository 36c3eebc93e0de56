"""Boundary kinds and the boundary of a domain end (1D) or side (2D).

The kinds are the kernel codes of :mod:`soilshock.riemann.boundary`, by the
names of case files: ``wall`` (rigid, free slip), ``free`` (zero stress),
``pressure`` (a prescribed pressure history, sigma = -p(t)), ``transmitting``
(the state outside continues the one inside), ``symmetry`` (r = 0 of a
cylinder or sphere, the axis in 2D: a wall) and ``velocity`` (a prescribed
normal velocity u_b(t), constant or a history: a piston, free slip).  How a kind fills the ghost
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
BC_VELOCITY = B.VELOCITY

#: name in case files -> kernel code
BOUNDARIES = B.BOUNDARY_KINDS

#: the kinds whose face moves with the material (a material surface loaded from outside)
LAGRANGIAN_KINDS = ("free", "pressure", "velocity")


@dataclass
class Boundary:
    """A domain end or side: wall, free, pressure (history), transmitting, symmetry or velocity.

    ``velocity``: ``velocities`` is one value (constant) or a history at
    ``times``; the normal velocity along +r (+x, +y): a left end moving in
    has u_b > 0.
    """

    kind: str = "transmitting"
    times: Sequence[float] = ()
    pressures: Sequence[float] = ()
    velocities: Sequence[float] = ()

    def pressure(self, t: float) -> float:
        """The outside pressure at time t (0 unless kind = 'pressure'; held beyond the history's ends)."""
        if self.kind != "pressure":
            return 0.0
        if len(self.times) == 1:
            return float(self.pressures[0])
        return float(np.interp(t, self.times, self.pressures))

    def velocity(self, t: float) -> float:
        """The prescribed normal velocity at time t (0 unless kind = 'velocity'; held beyond the history)."""
        if self.kind != "velocity":
            return 0.0
        if len(self.velocities) == 1:
            return float(self.velocities[0])
        return float(np.interp(t, self.times, self.velocities))

    def kernel_value(self, t: float) -> float:
        """What the boundary form takes (bc_value): the normal stress -p(t), or the velocity u_b(t)."""
        return self.velocity(t) if self.kind == "velocity" else -self.pressure(t)


def check_boundary(b: Boundary, where: str) -> None:
    """ValueError naming ``where`` unless ``b.kind`` is a boundary kind."""
    if b.kind not in BOUNDARIES:
        raise ValueError(f"{where}: kind must be one of {', '.join(BOUNDARIES)}, got {b.kind!r}")
    if b.kind == "velocity":
        n = len(b.velocities)
        if n == 0 or (n > 1 and len(b.times) != n) or (n == 1 and len(b.times) > 1):
            raise ValueError(f"{where}: a velocity boundary needs one velocity, or velocities at as many times; "
                             f"got {n} velocities and {len(b.times)} times")
        if any(t1 <= t0 for t0, t1 in zip(b.times, b.times[1:])):
            raise ValueError(f"{where}: times must increase, got {list(b.times)}")
