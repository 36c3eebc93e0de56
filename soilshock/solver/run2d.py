"""The 2D simulation (planar or axisymmetric): set-up on a structured grid, stepping.

What exists: one structured grid on a rectangle (or on given nodes) whose
cells hold one of several materials or void, initial states by rectangular
regions, the five boundary kinds on the four sides, free surfaces where a
material meets void, Lagrangian contacts between materials, the three
predictors; the nodes fixed (``motion = "euler"``), moving with the material
surfaces and redistributed between them (``"surfaces"``), or prescribed as a
velocity field; a slide line along one grid row (``slide_y``).  Case files,
outputs and checkpoints are soilshock.runner2d's; not yet: second order
(docs/models.md, section 15).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..materials import Material, material_table
from ..riemann import SideState
from ..riemann import state as Q
from . import godunov2d as G2
from ..errors import SimulationError
from .core.boundaries import BOUNDARIES, Boundary
from .core.predictor import PREDICTORS
from .core.status import ERR_DECAY, STATUS_TEXT
from .core.fields import DeclaredFields
from .core.steploop import StepLoop

GEOMETRIES_2D = {"planar": 0, "axisymmetric": 1}
SIDES = ("left", "right", "bottom", "top")


@dataclass
class Region2D:
    """Initial state on the box [x0, x1) x [y0, y1).

    ``state`` is a decay-problem state along ``direction`` ("x" or "y"): its
    u, s are the velocity and normal deviator along that axis, v the
    velocity across it, and the deviator is uniaxial (the two other normal
    components -s/2), the state behind a plane wave along that axis.
    """

    x0: float
    x1: float
    y0: float
    y1: float
    state: SideState | None
    direction: str = "x"
    material: Material | None = None   # None: the simulation's material
    void: bool = False                 # no material: free surfaces around it

    def cell_state(self, mat: Material) -> np.ndarray:
        st = self.state
        w = np.zeros(G2.NW)
        w[G2.RHO] = st.rho
        w[G2.RHO_STAR] = st.memory(mat)
        if self.direction == "x":
            w[G2.UX], w[G2.UY] = st.u, st.v
            w[G2.SXX], w[G2.SYY] = st.s, -0.5 * st.s
        else:
            w[G2.UY], w[G2.UX] = st.u, st.v
            w[G2.SYY], w[G2.SXX] = st.s, -0.5 * st.s
        w[G2.SXY] = st.tau
        w[G2.STT] = -0.5 * st.s
        return w


@dataclass
class Simulation2D(DeclaredFields, StepLoop):
    """State and driver of a 2D Godunov run on one structured block of one material."""

    geometry: str
    material: Material
    x: tuple[float, float, int]          # x0, x1, cells
    y: tuple[float, float, int]          # y0, y1, cells
    regions: list[Region2D]
    boundaries: dict[str, Boundary] = field(default_factory=dict)
    predictor: str = "nonlinear"
    cfl: float = 0.5
    adaptive_tolerance: float = 0.01
    node_velocity: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None
    nodes: tuple[np.ndarray, np.ndarray] | None = None   # given node positions instead of a rectangle
    motion: str = "euler"                                # "euler" | "surfaces" (ignored with node_velocity)
    slide_y: float | None = None   # a slide line along the node row at this y (godunov2d.slide_line; with
                                   # motion "surfaces" or a node_velocity, whose two rows may then differ)

    def __post_init__(self):
        if self.geometry not in GEOMETRIES_2D:
            raise ValueError(f"geometry must be one of {', '.join(GEOMETRIES_2D)}, got {self.geometry!r}")
        if self.predictor not in PREDICTORS:
            raise ValueError(f"predictor must be one of {', '.join(PREDICTORS)}, got {self.predictor!r}")
        if not (0 < self.cfl <= 1):
            raise ValueError(f"cfl must be in (0, 1], got {self.cfl}")
        for side, b in self.boundaries.items():
            if side not in SIDES:
                raise ValueError(f"boundaries: side must be one of {', '.join(SIDES)}, got {side!r}")
            if b.kind not in BOUNDARIES:
                raise ValueError(f"boundaries.{side}: kind must be one of {', '.join(BOUNDARIES)}, got {b.kind!r}")
        if self.motion not in ("euler", "surfaces"):
            raise ValueError(f"motion must be 'euler' or 'surfaces', got {self.motion!r}")
        self.nu = GEOMETRIES_2D[self.geometry]
        self._build()

    def _build(self):
        if self.nodes is not None:
            X, Y = (np.ascontiguousarray(a, dtype=np.float64) for a in self.nodes)
        else:
            (x0, x1, nx), (y0, y1, ny) = self.x, self.y
            for name, (a, b, n) in (("x", self.x), ("y", self.y)):
                if not (int(n) == n and n >= 1):
                    raise ValueError(f"{name}: cells must be an integer >= 1, got {n!r}")
                if not b > a:
                    raise ValueError(f"{name}: the end must exceed the start, got {a} .. {b}")
            X, Y = np.meshgrid(np.linspace(x0, x1, int(nx) + 1), np.linspace(y0, y1, int(ny) + 1), indexing="ij")
            X, Y = np.ascontiguousarray(X), np.ascontiguousarray(Y)
        if self.nu == 1 and Y.min() < -1e-14 * max(1.0, float(np.abs(Y).max())):
            raise ValueError(f"axisymmetric: y is the radius and must be >= 0, got {Y.min():g}")
        self.slide_j = -1
        if self.slide_y is not None:
            # the slide line: the node row at slide_y twice (the lower block's top, the upper
            # block's bottom) with an empty cell row between them
            if self.motion != "surfaces" and self.node_velocity is None:
                raise ValueError("slide_y needs motion = 'surfaces' (its lower nodes follow the contact) or a "
                                 "node_velocity")
            rows = np.flatnonzero(np.abs(Y[0, :] - self.slide_y) <= 1e-9 * max(1.0, float(np.abs(Y).max())))
            if len(rows) != 1 or not 0 < rows[0] < Y.shape[1] - 1 or np.ptp(Y[:, rows[0]]) > 0:
                raise ValueError(f"slide_y = {self.slide_y!r} m must be an inner, straight node row of the grid "
                                 f"(rows at y = {', '.join(f'{v:g}' for v in Y[0, :])})")
            js = int(rows[0])
            X = np.ascontiguousarray(np.insert(X, js + 1, X[:, js], axis=1))
            Y = np.ascontiguousarray(np.insert(Y, js + 1, Y[:, js], axis=1))
            self.slide_j = js
        self.X, self.Y = X, Y
        nx, ny = X.shape[0] - 1, X.shape[1] - 1
        self.VX = np.zeros_like(X)
        self.VY = np.zeros_like(Y)
        if self.node_velocity is not None:
            vx, vy = self.node_velocity(X, Y)
            self.VX[...] = vx
            self.VY[...] = vy
        self.materials = [self.material] + [r.material for r in self.regions
                                             if r.material is not None and r.material is not self.material]
        self.materials = [m for k, m in enumerate(self.materials) if m not in self.materials[:k]]
        self.mats = material_table(self.materials)
        self.mid = np.zeros((nx, ny), dtype=np.int64)
        self.W = np.zeros((nx, ny, G2.NW))
        xc = 0.25 * (X[:-1, :-1] + X[1:, :-1] + X[1:, 1:] + X[:-1, 1:])
        yc = 0.25 * (Y[:-1, :-1] + Y[1:, :-1] + Y[1:, 1:] + Y[:-1, 1:])
        if not self.regions:
            raise ValueError("regions: at least one initial region is needed")
        for i in range(nx):
            for j in range(ny):
                if j == self.slide_j:
                    self.mid[i, j] = -1  # the empty row of the slide line
                    continue
                reg = next((r for r in self.regions if r.x0 <= xc[i, j] < r.x1 and r.y0 <= yc[i, j] < r.y1), None)
                if reg is None:
                    raise ValueError(f"cell ({i}, {j}) at ({xc[i, j]:.6g}, {yc[i, j]:.6g}) lies in no region")
                if reg.void:
                    self.mid[i, j] = -1
                    continue
                mat = reg.material or self.material
                if reg.state is None:
                    raise ValueError(f"region {reg}: a state is needed unless void = True")
                self.mid[i, j] = self.materials.index(mat)
                self.W[i, j] = reg.cell_state(mat)
        self.aux = np.zeros((nx, ny, G2.NAUX))
        self.cons = np.zeros((nx, ny, G2.NCONS))
        G2.conservative_from_primitive(self.nu, X, Y, self.W, self.cons)
        self.FI = np.zeros((nx + 1, ny, G2.NF))
        self.FJ = np.zeros((nx, ny + 1, G2.NF))
        self.scratch = np.zeros((4, Q.NOUT))
        self.diag = np.zeros(3, dtype=np.int64)
        default = Boundary("wall")
        sides = [self.boundaries.get(s, default) for s in SIDES]
        if self.nu == 1 and float(Y[:, 0].max()) <= 1e-14 * max(1.0, float(Y.max())):
            sides[G2.BOTTOM] = Boundary("symmetry")  # the axis
        self._sides = sides
        self.bc_kind = np.array([BOUNDARIES[b.kind] for b in sides], dtype=np.int64)
        self.bc_value = np.zeros(4)
        self.CI, self.SI, self.VI, self.CJ, self.SJ, self.VJ = face_codes(self.mid, self.bc_kind)
        if self.motion == "euler" and self.node_velocity is None:
            lagrangian = [G2.FACE_INTERFACE, BOUNDARIES["free"], BOUNDARIES["pressure"]]
            for name, C in (("i", self.CI), ("j", self.CJ)):
                hit = np.argwhere(np.isin(C, lagrangian))
                if len(hit):
                    f = tuple(int(v) for v in hit[0])
                    raise ValueError(
                        f"motion = 'euler' keeps every node fixed, but the {name}-face {f} is a material surface "
                        f"(a contact between two materials, a free or loaded side, or a face against void) that "
                        f"must move with the material: use motion = 'surfaces'")
        if self.slide_j >= 0:
            for jr in (self.slide_j, self.slide_j + 1):
                self.CJ[:, jr] = G2.FACE_SLIDE
                self.SJ[:, jr] = 0
                self.VJ[:, jr] = -1
        self.node_count = np.zeros_like(X)
        self.node_count_y = np.zeros_like(X)
        self.slide_cover = np.zeros((3, nx))
        self.slide_record = np.zeros((1, 1, G2.NF))
        self.kind = PREDICTORS[self.predictor]
        self.t = 0.0
        self.step = 0
        self.dt_first: float | None = None
        self.refresh()

    def refresh(self) -> None:
        """Recompute the cached per-cell p and a from W (after changing W by hand)."""
        G2.refresh_aux(self.mid, self.mats, self.W, self.aux)

    @property
    def shape(self) -> tuple[int, int]:
        return self.W.shape[0], self.W.shape[1]

    @property
    def cells(self) -> int:
        return self.shape[0] * self.shape[1]

    def stable_dt(self) -> float:
        return G2.stable_dt(self.cfl, self.nu, self.X, self.Y, self.VX, self.VY, self.mid, self.W, self.aux)

    def advance(self, dt: float) -> None:
        """One step of length dt; raises SimulationError if the state goes bad."""
        for k, b in enumerate(self._sides):
            self.bc_value[k] = -b.pressure(self.t + 0.5 * dt)
        if self.slide_j >= 0:  # the upper row of the slide line back onto the lower one (drift of O(dt^2))
            js = self.slide_j
            self.Y[:, js + 1] = np.interp(self.X[:, js + 1], self.X[:, js], self.Y[:, js])
        if self.motion == "surfaces" and self.node_velocity is None:
            if not G2.surface_node_velocities(self.kind, self.adaptive_tolerance, self.nu, self.X, self.Y, self.mid,
                                              self.mats, self.W, self.aux, self.CI, self.SI, self.VI, self.CJ,
                                              self.SJ, self.VJ, self.bc_kind, self.bc_value, self.FI, self.FJ,
                                              self.slide_j, self.slide_cover, self.slide_record, self.VX,
                                              self.VY, self.node_count, self.node_count_y, self.scratch):
                raise SimulationError(f"a surface decay failed at step {self.step + 1}, t = {self.t:.6g} s",
                                      step=self.step + 1, time=self.t, index=-1)
        status = G2.godunov2d_step(dt, self.nu, self.kind, self.adaptive_tolerance, self.X, self.Y, self.VX,
                                   self.VY, self.mid, self.mats, self.W, self.cons, self.aux, self.CI, self.SI,
                                   self.VI, self.CJ, self.SJ, self.VJ, self.bc_value, self.FI, self.FJ,
                                   self.slide_j, self.slide_cover, self.slide_record, self.scratch, self.diag)
        self.t += dt
        self.step += 1
        if status != G2.OK:
            i, j = int(self.diag[1]), int(self.diag[2])
            what = "face" if status == ERR_DECAY else "cell"
            raise SimulationError(f"{STATUS_TEXT[status]} at {what} ({i}, {j}), step {self.step}, "
                                  f"t = {self.t:.6g} s", step=self.step, time=self.t, index=i)

    def collapse_error(self, dt: float) -> SimulationError:
        """The error for a collapsing step: names the smallest material cell (a folding grid shows there)."""
        area = np.zeros(self.shape)
        G2.cell_volumes(0, self.X, self.Y, area)
        area = np.where(self.mid >= 0, area, np.inf)
        i, j = np.unravel_index(int(np.argmin(area)), area.shape)
        xc, yc = self.centres()
        return SimulationError(
            f"the time step collapsed to {dt:.3g} s (first step {self.dt_first:.3g} s) at step {self.step}, "
            f"t = {self.t:.6g} s; smallest cell ({i}, {j}) at ({xc[i, j]:.6g}, {yc[i, j]:.6g}) m, area "
            f"{area[i, j]:.3g} m^2: the grid is folding there (node motion, or penetration at a corner)",
            step=self.step, time=self.t, index=int(i))

    # ------------------------------------------------------------------ output
    def pressures(self) -> np.ndarray:
        return self.aux[:, :, G2.AUX_P].copy()

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        X, Y = self.X, self.Y
        return (0.25 * (X[:-1, :-1] + X[1:, :-1] + X[1:, 1:] + X[:-1, 1:]),
                0.25 * (Y[:-1, :-1] + Y[1:, :-1] + Y[1:, 1:] + Y[:-1, 1:]))

    def totals(self) -> tuple[float, float, float]:
        """Total mass and x, y momentum (per radian in the axisymmetric problem)."""
        c = self.cons
        return float(c[:, :, 0].sum()), float(c[:, :, 1].sum()), float(c[:, :, 2].sum())

    def volumes(self) -> np.ndarray:
        V = np.zeros(self.shape)
        G2.cell_volumes(self.nu, self.X, self.Y, V)
        return V


def face_codes(mid: np.ndarray, bc_kind: np.ndarray):
    """Face codes of godunov2d (FACE_FLOW ...) from the cells' materials (-1 void) and the sides' kinds.

    Returns CI, SI, VI for the i-faces and CJ, SJ, VJ for the j-faces: the
    code, the side of the medium at a boundary or free surface (+1 below/left
    of the face) and the index of the face's value in bc_value (-1: none).
    """
    nx, ny = mid.shape
    CI = np.full((nx + 1, ny), G2.FACE_NONE, dtype=np.int64)
    SI = np.zeros((nx + 1, ny), dtype=np.int64)
    VI = np.full((nx + 1, ny), -1, dtype=np.int64)
    CJ = np.full((nx, ny + 1), G2.FACE_NONE, dtype=np.int64)
    SJ = np.zeros((nx, ny + 1), dtype=np.int64)
    VJ = np.full((nx, ny + 1), -1, dtype=np.int64)
    free = BOUNDARIES["free"]

    def code(C, S, V, f, a, b, side_lo, side_hi, k_lo, k_hi):
        # a: the cell below/left of face f or None at the low side; b: above/right or None
        if a is None or b is None:
            cell, side, k = (b, -1, k_lo) if a is None else (a, 1, k_hi)
            if mid[cell] >= 0:
                C[f], S[f] = bc_kind[k], side
                V[f] = k
            return
        ma, mb = mid[a], mid[b]
        if ma < 0 and mb < 0:
            return
        if ma < 0 or mb < 0:
            C[f], S[f] = free, (1 if mb < 0 else -1)
            return
        C[f] = G2.FACE_FLOW if ma == mb else G2.FACE_INTERFACE

    for i in range(nx + 1):
        for j in range(ny):
            code(CI, SI, VI, (i, j), (i - 1, j) if i > 0 else None, (i, j) if i < nx else None,
                 -1, 1, G2.LEFT, G2.RIGHT)
    for i in range(nx):
        for j in range(ny + 1):
            code(CJ, SJ, VJ, (i, j), (i, j - 1) if j > 0 else None, (i, j) if j < ny else None,
                 -1, 1, G2.BOTTOM, G2.TOP)
    return CI, SI, VI, CJ, SJ, VJ
