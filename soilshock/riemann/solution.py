"""Python-side description of a decay (Riemann) problem and of its solution.

The kernels work on bare arrays (see :mod:`.state`); this module gives the
same information a shape users and tests can read: side states with units
checked, the list of waves, and sampling of the self-similar solution at
xi = (x - x0)/t.

Wave fan of a decay, left to right (``t`` up, ``x`` across)::

           left wave          contact          right wave
      xi_min ... xi_max         U          xi_min ... xi_max
     \\  \\  |                   |                 |  /  /
  U1  \\  \\ |    zone II       |    zone IV      | /  /   U2
       \\  \\|                   |                 |/  /
   -----------------------------+----------------------------- x
                                x0

A composite elastoplastic wave (exact solver) appears as several waves on
one side (elastic precursor, plastic wave) with plateaus between them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from . import state as Q


@dataclass(frozen=True)
class SideState:
    """Initial state of one side of the decay, SI units.

    ``s`` is the normal stress-deviator component s_nn; the normal stress is
    sigma = s - p(rho, rho*).  ``rho_star`` defaults to the material's initial
    compaction memory for this density.
    """

    rho: float
    u: float = 0.0
    s: float = 0.0
    v: float = 0.0
    tau: float = 0.0
    rho_star: float | None = None

    def memory(self, mat) -> float:
        return mat.initial_max_density(self.rho) if self.rho_star is None else self.rho_star

    def vector(self, mat) -> np.ndarray:
        q = np.zeros(Q.NQ)
        q[Q.RHO], q[Q.U], q[Q.V], q[Q.S], q[Q.TAU] = self.rho, self.u, self.v, self.s, self.tau
        q[Q.RHO_STAR] = self.memory(mat)
        return q

    def point(self, mat) -> "Point":
        p = mat.pressure(self.rho, self.memory(mat))
        return Point(self.rho, self.u, p, self.s, self.s - p, self.v, self.tau)

    @classmethod
    def from_stress(cls, mat, rho: float, sigma: float, **kw) -> "SideState":
        """A state given its normal stress sigma (the deviator is sigma + p)."""
        st = cls(rho=rho, **kw)
        p = mat.pressure(rho, st.memory(mat))
        return cls(rho=rho, s=sigma + p, **kw)


@dataclass(frozen=True)
class Point:
    """The solution at one point: density, velocities, pressure, deviator, stresses."""

    rho: float
    u: float
    p: float
    s: float
    sigma: float
    v: float = 0.0
    tau: float = 0.0


VOID = Point(0.0, math.nan, 0.0, 0.0, 0.0, math.nan, 0.0)


@dataclass
class Wave:
    """One wave of the fan, occupying xi_min <= xi <= xi_max.

    kind: "shock", "fan", "contact" or "gap" (the media separate: void).
    side: "left", "right" or "contact".
    label: what the wave is ("elastic precursor", "plastic shock", ...).
    profile: xi -> Point inside a fan; None for jumps.
    """

    kind: str
    side: str
    xi_min: float
    xi_max: float
    label: str = ""
    profile: Callable[[float], Point] | None = None


@dataclass
class RiemannSolution:
    """Solution of a decay problem: waves and the constant states between them.

    ``plateaus[i]`` is the constant state between ``waves[i-1]`` and
    ``waves[i]``; ``plateaus[0]`` is the left initial state and
    ``plateaus[-1]`` the right one.
    """

    solver: str
    U: float
    Sigma: float
    V: float
    T: float
    R_left: float
    R_right: float
    U_right: float
    waves: list[Wave]
    plateaus: list[Point]
    separated: bool = False
    iterations: int = 0
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        if len(self.plateaus) != len(self.waves) + 1:
            raise ValueError("a solution needs one plateau more than waves")

    def sample(self, xi: float) -> Point:
        """The state at xi = (x - x0)/t."""
        for i, w in enumerate(self.waves):
            if xi < w.xi_min:
                return self.plateaus[i]
            if xi <= w.xi_max:
                if w.kind == "gap":
                    return VOID
                if w.profile is not None:
                    return w.profile(xi)
                # a jump: take the side toward which xi lies (left value at equality)
                return self.plateaus[i]
        return self.plateaus[-1]

    def profile(self, x, t: float, x0: float = 0.0) -> dict[str, np.ndarray]:
        """Columns x, rho, u, p, s, sigma (SI) at time t > 0."""
        if t <= 0:
            raise ValueError(f"time must be positive, got {t}")
        x = np.asarray(x, dtype=float)
        pts = [self.sample((xx - x0) / t) for xx in x]
        cols = {"x": x}
        for name in ("rho", "u", "p", "s", "sigma"):
            cols[name] = np.array([getattr(pt, name) for pt in pts])
        return cols

    def describe(self) -> str:
        """Human-readable wave list and contact state."""
        lines = [f"solver: {self.solver}"]
        lines.append("waves (speeds in m/s, left to right):")
        for w in self.waves:
            if w.xi_min == w.xi_max:
                where = f"at {w.xi_min:12.5g}"
            else:
                where = f"{w.xi_min:12.5g} .. {w.xi_max:12.5g}"
            lines.append(f"  {w.side:8s} {w.kind:8s} {where:28s} {w.label}")
        lines.append("plateaus (rho kg/m^3, u m/s, p MPa, s MPa, sigma MPa):")
        for pt in self.plateaus:
            lines.append(f"  {pt.rho:10.5g} {pt.u:10.5g} {pt.p / 1e6:10.5g} {pt.s / 1e6:10.5g} "
                         f"{pt.sigma / 1e6:10.5g}")
        lines.append(f"contact: U = {self.U:.6g} m/s, Sigma = {self.Sigma / 1e6:.6g} MPa, "
                     f"V = {self.V:.6g} m/s, T = {self.T / 1e6:.6g} MPa, "
                     f"R_left = {self.R_left:.6g}, R_right = {self.R_right:.6g} kg/m^3"
                     + ("  (media separate)" if self.separated else ""))
        return "\n".join(lines)
