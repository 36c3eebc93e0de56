"""The 1D simulation: set-up from blocks of material, stepping, diagnostics.

Problems describe a 1D run as data (:class:`Block`, :class:`Boundary`); this
module turns them into the arrays the kernels advance and drives the steps.
No Python object enters a step: one call of ``godunov_step`` advances all
cells.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ..errors import SimulationError
from ..materials import Material, material_table
from ..riemann import SideState
from ..riemann import state as Q
from ..riemann.boundary import BOUNDARY_KINDS as BOUNDARIES
from ..riemann.dispatch import KERNEL_SOLVERS
from . import godunov1d as G
from .geometry import GEOMETRIES, cell_volume

PREDICTORS = {**KERNEL_SOLVERS, "adaptive": G.ADAPTIVE}
MOTIONS = {"euler": G.FIXED, "lagrange": G.LAGRANGE, "redistribute": G.REDISTRIBUTE}



@dataclass
class Region:
    """Initial state on [r0, r1) of a block."""

    r0: float
    r1: float
    state: SideState


@dataclass
class Block:
    """Cells of one material between r0 and r1."""

    material: Material
    r0: float
    r1: float
    cells: int
    regions: list[Region]
    motion: str = "euler"
    name: str = ""


@dataclass
class Boundary:
    """A domain end: wall, free, pressure (history), transmitting or symmetry."""

    kind: str = "transmitting"
    times: Sequence[float] = ()
    pressures: Sequence[float] = ()

    def pressure(self, t: float) -> float:
        if self.kind != "pressure":
            return 0.0
        if len(self.times) == 1:
            return float(self.pressures[0])
        return float(np.interp(t, self.times, self.pressures))


def check_run_options(geometry: str, cfl: float, left: Boundary, right: Boundary) -> int:
    """Checks shared by the 1D schemes; returns the geometry index nu."""
    if geometry not in GEOMETRIES:
        raise ValueError(f"geometry must be one of {', '.join(GEOMETRIES)}, got {geometry!r}")
    if not (0 < cfl <= 1):
        raise ValueError(f"cfl must be in (0, 1], got {cfl}")
    for b in (left, right):
        if b.kind not in BOUNDARIES:
            raise ValueError(f"boundary must be one of {', '.join(BOUNDARIES)}, got {b.kind!r}")
    return GEOMETRIES[geometry]


def lay_out_blocks(blocks: list[Block], geometry: str) -> tuple[list[Material], np.ndarray, np.ndarray]:
    """Check the blocks and lay out their faces: (materials, face positions, material index per cell)."""
    if not blocks:
        raise ValueError("a 1D run needs at least one block")
    nu = GEOMETRIES[geometry]
    mats: list[Material] = []
    faces = [np.array([blocks[0].r0])]
    mid: list[int] = []
    for k, b in enumerate(blocks):
        if b.material not in mats:
            mats.append(b.material)
        if b.cells < 1:
            raise ValueError(f"block {b.name or k}: cells must be >= 1, got {b.cells}")
        if not b.r1 > b.r0:
            raise ValueError(f"block {b.name or k}: r1 must exceed r0, got {b.r0} .. {b.r1}")
        if k > 0 and abs(b.r0 - blocks[k - 1].r1) > 1e-12 * max(1.0, abs(b.r0)):
            raise ValueError(f"block {b.name or k} starts at {b.r0} but the previous one ends at "
                             f"{blocks[k - 1].r1}: blocks must touch")
        if b.motion not in MOTIONS:
            raise ValueError(f"block {b.name or k}: motion must be one of {', '.join(MOTIONS)}, got {b.motion!r}")
        if nu > 0 and b.r0 < 0:
            raise ValueError(f"block {b.name or k}: r must be >= 0 in {geometry} geometry")
        faces.append(np.linspace(b.r0, b.r1, b.cells + 1)[1:])
        mid += [mats.index(b.material)] * b.cells
    return mats, np.ascontiguousarray(np.concatenate(faces), dtype=np.float64), np.array(mid, dtype=np.int64)


def initial_cell_states(blocks: list[Block], rf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cell states W (layout riemann/state.py) and hoop deviators from the blocks' regions."""
    n = len(rf) - 1
    W = np.zeros((n, Q.NQ))
    stt = np.zeros(n)
    centres = 0.5 * (rf[:-1] + rf[1:])
    c0 = 0
    for b in blocks:
        for i in range(c0, c0 + b.cells):
            x = centres[i]
            reg = next((r for r in b.regions if r.r0 <= x < r.r1), None)
            if reg is None:
                reg = min(b.regions, key=lambda r: min(abs(x - r.r0), abs(x - r.r1)))
            W[i] = reg.state.vector(b.material)
            stt[i] = -0.5 * reg.state.s  # uniaxial initial deviator: s_tt = -s_rr/2
        c0 += b.cells
    return W, stt


class StepLoop:
    """The driving loop and outputs shared by the 1D schemes.

    A scheme provides ``t``, ``step``, ``dt_first``, ``rf``, ``W``, ``nu``,
    ``stable_dt()``, ``advance(dt)`` and ``pressures()``; it may replace
    ``_landing_dt(dt, target)`` and ``_collapse(dt)`` (a 2D grid has no ``rf``).
    """

    def run(self, t_end: float, *, stop_times: Sequence[float] = (), on_step: Callable | None = None,
            on_stop_time: Callable | None = None, dt_collapse: float = 1e-6, max_steps: int = 10**9) -> None:
        """Advance to t_end, landing exactly on each of ``stop_times``.

        ``on_step(sim)`` runs after every step, ``on_stop_time(sim)`` on landing
        on a stop time.  The run stops with a SimulationError if dt falls below
        ``dt_collapse`` times the first step's dt (a collapsing time step), and
        after ``max_steps`` steps (counted from step 0).
        """
        stops = sorted(t for t in stop_times if self.t < t <= t_end)
        while self.t < t_end * (1 - 1e-14):
            dt = self.stable_dt()
            if self.dt_first is None:
                self.dt_first = dt
            if not (dt > dt_collapse * self.dt_first) or not math.isfinite(dt):
                raise self._collapse(dt)
            dt, landing = self._landing_dt(dt, stops[0] if stops else t_end)
            target = stops[0] if stops else t_end
            self.advance(dt)
            if landing:
                self.t = target
            if on_step is not None:
                on_step(self)
            if landing and stops:
                stops.pop(0)
                if on_stop_time is not None:
                    on_stop_time(self)
            if self.step >= max_steps:
                break

    def _landing_dt(self, dt: float, target: float) -> tuple[float, bool]:
        """The step toward ``target``: the stable one, the rest if it lands, two even halves for a sliver."""
        if self.t + dt >= target * (1 - 1e-14):
            return target - self.t, True
        if self.t + 2 * dt > target:
            return 0.5 * (target - self.t), False
        return dt, False

    def _collapse(self, dt: float) -> "SimulationError":
        widths = np.diff(self.rf)
        i = int(np.argmin(widths))
        return SimulationError(
            f"the time step collapsed to {dt:.3g} s (first step {self.dt_first:.3g} s) at step {self.step}, "
            f"t = {self.t:.6g} s; narrowest cell {i} (r = {0.5 * (self.rf[i] + self.rf[i + 1]):.6g} m, "
            f"width {widths[i]:.3g} m). A cell between a moving face (interface, free or loaded "
            f"surface) and fixed ones is squeezed with motion = 'euler'; 'redistribute' keeps the "
            f"cells of a block in proportion", step=self.step, time=self.t, index=i)

    def profile(self) -> dict[str, np.ndarray]:
        """Cell-centre columns x, rho, u, p, s, sigma (SI), as ``soilshock riemann`` writes."""
        p = self.pressures()
        s = self.W[:, Q.S].copy()
        return {"x": 0.5 * (self.rf[:-1] + self.rf[1:]), "rho": self.W[:, Q.RHO].copy(),
                "u": self.W[:, Q.U].copy(), "p": p, "s": s, "sigma": s - p}

    def volumes(self) -> np.ndarray:
        """Cell volumes (per unit area / radian / steradian)."""
        return np.array([cell_volume(self.nu, a, b) for a, b in zip(self.rf[:-1], self.rf[1:])])


@dataclass
class Simulation1D(StepLoop):
    """State and driver of a 1D Godunov run."""

    geometry: str
    blocks: list[Block]
    left: Boundary = field(default_factory=Boundary)
    right: Boundary = field(default_factory=Boundary)
    predictor: str = "nonlinear"
    cfl: float = 0.5
    adaptive_tolerance: float = 0.01
    order: int = 1

    def __post_init__(self):
        if self.order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {self.order!r}")

        if self.predictor not in PREDICTORS:
            raise ValueError(f"predictor must be one of {', '.join(PREDICTORS)}, got {self.predictor!r}")
        self.nu = check_run_options(self.geometry, self.cfl, self.left, self.right)
        self._build()

    # ------------------------------------------------------------------ set-up
    def _build(self):
        blocks = self.blocks
        self.materials, self.rf, self.mid = lay_out_blocks(blocks, self.geometry)
        n = len(self.mid)
        # face motion: a block's own mode inside it, Lagrangian at block ends (interfaces),
        # redistributed faces anchored at their block's ends
        fmode, flo, fhi = [], [], []
        start = 0
        for b in blocks:
            end = start + b.cells
            for f in range(start, end + 1):
                if len(fmode) > f:  # the shared face between two blocks: an interface
                    fmode[f], flo[f], fhi[f] = G.LAGRANGE, f, f
                    continue
                fmode.append(MOTIONS[b.motion] if start < f < end else G.LAGRANGE)
                flo.append(start)
                fhi.append(end)
            start = end
        for side, f in ((self.left, 0), (self.right, n)):
            fmode[f] = G.LAGRANGE if side.kind in ("free", "pressure") else G.FIXED
        self.fmode = np.array(fmode, dtype=np.int64)
        self.flo = np.array(flo, dtype=np.int64)
        self.fhi = np.array(fhi, dtype=np.int64)
        red = self.fmode == G.REDISTRIBUTE
        self.anchor = np.zeros(n + 1, dtype=np.int64)
        self.anchor[self.flo[red]] = 1
        self.anchor[self.fhi[red]] = 1
        self.mats = material_table(self.materials)
        self.W, self.stt = initial_cell_states(blocks, self.rf)
        self.wf = np.zeros(n + 1)
        self.aux = np.zeros((n, G.NAUX))
        # face states of the second-order predictor (left and right of each face)
        m = n + 1 if self.order == 2 else 1
        self.SL = np.zeros((m, Q.NQ))
        self.SR = np.zeros((m, Q.NQ))
        self.AL = np.zeros((m, G.NAUX))
        self.AR = np.zeros((m, G.NAUX))
        self.cons = np.zeros((n, 5))
        G.conservative_from_primitive(self.nu, self.rf, self.W, self.stt, self.cons)
        self.FR = np.zeros((n + 1, G.NFR))
        self.scratch = np.zeros((4, Q.NOUT))
        self.diag = np.zeros(2, dtype=np.int64)
        self.bc_kind = np.array([BOUNDARIES[self.left.kind], BOUNDARIES[self.right.kind]], dtype=np.int64)
        self.bc_value = np.zeros(2)
        self.kind = PREDICTORS[self.predictor]
        self.t = 0.0
        self.step = 0
        self.dt_first: float | None = None
        self.refresh()

    def refresh(self) -> None:
        """Recompute the cached per-cell p and a from W (after changing W by hand)."""
        G.refresh_aux(self.mid, self.mats, self.W, self.aux)
        self._dt_next = None

    # ----------------------------------------------------------------- running
    @property
    def cells(self) -> int:
        return self.W.shape[0]

    def stable_dt(self) -> float:
        """The CFL step of the current state (the step kernel leaves it behind; else computed)."""
        if self._dt_next is None:
            self._dt_next = G.stable_dt(self.cfl, self.rf, self.wf, self.W, self.aux)
        return self._dt_next

    def advance(self, dt: float) -> None:
        """One step of length dt; raises SimulationError if the state goes bad."""
        self.bc_value[0] = -self.left.pressure(self.t + 0.5 * dt)
        self.bc_value[1] = -self.right.pressure(self.t + 0.5 * dt)
        self._dt_next = None
        status = G.godunov_step(dt, self.cfl, self.nu, self.kind, self.adaptive_tolerance, self.order, self.rf,
                                self.wf, self.fmode, self.flo, self.fhi, self.anchor, self.mid, self.mats, self.W, self.stt,
                                self.cons, self.aux, self.SL, self.AL, self.SR, self.AR, self.bc_kind,
                                self.bc_value, self.FR, self.scratch, self.diag)
        self.t += dt
        self.step += 1
        if status == G.OK:
            self._dt_next = float(self.scratch[G.DT_NEXT])
        else:
            idx = int(self.diag[1])
            what = "face" if status in (G.ERR_DECAY,) else "cell"
            where = self.rf[idx] if what == "face" else 0.5 * (self.rf[idx] + self.rf[min(idx + 1, self.cells)])
            raise SimulationError(f"{G.STATUS_TEXT[status]} at {what} {idx} (r = {where:.6g} m), step "
                                  f"{self.step}, t = {self.t:.6g} s", step=self.step, time=self.t, index=idx)

    # ------------------------------------------------------------------ output
    def pressures(self) -> np.ndarray:
        return self.aux[:, G.AUX_P].copy()

    def totals(self) -> tuple[float, float]:
        """Total mass and momentum (per unit area / radian / steradian)."""
        return float(self.cons[:, 0].sum()), float(self.cons[:, 1].sum())

