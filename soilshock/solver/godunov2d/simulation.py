"""The 2D simulation (planar or axisymmetric): set-up on a structured grid, stepping.

What exists: one structured grid on a rectangle (or on given nodes) whose
cells hold one of several materials or void, initial states by rectangular
regions, the five boundary kinds on the four sides, free surfaces where a
material meets void, Lagrangian contacts between materials, the three
predictors; the nodes fixed (``motion = "euler"``), moving with the material
surfaces and redistributed between them (``"surfaces"``), or prescribed as a
velocity field; a slide line along one grid row (``slide_y``).  Case files
are the problem types' (problems/grid2d.py, rod_impact.py), outputs the
runner's trackers, checkpoints the declared fields (data.FIELDS); first
order (the paper's scheme) or second (``order = 2``: MUSCL-Hancock face
states, muscl.py; docs/models.md, section 15).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ...errors import SimulationError
from ...materials import Material, material_table
from ...mesh.ghosts import NG
from ...mesh.grid2d import (BOTTOM, FACE_CODE_DTYPE, FACE_INTERFACE, FACE_NONE, FACE_SLIDE, SIDES, cell_volumes,
                            face_codes, ghosted, interior)
from ...riemann import SideState
from ...riemann import state as Q
from ..core.boundaries import BOUNDARIES, Boundary, check_boundary
from ..core.cellstate import AUX_P, NAUX
from ..core.fields import DeclaredFields
from ..core.predictor import PREDICTORS, decay_kinds
from ..core.status import FACE_CODES, status_message
from ..core.steploop import StepLoop
from ..core.exactsum import NLIMB, exact_sums, partial_sums, rounded
from ..core.threads import threads_for, use_threads
from . import data as D
from .kernels import (conservative_from_primitive, godunov2d_step, reconstruct, refresh_aux, smallest_column_dt,
                      stable_dt)
from .faces import compile_face_lines_in_background
from .slideline import slide_line
from .motion import surface_node_velocities

#: first-order face velocities (StepParams.divergence_free), as Simulation1D's
FACE_VELOCITIES = {"cell": 0, "divergence_free": 1}

GEOMETRIES_2D = {"planar": 0, "axisymmetric": 1}

#: where a material's tension cut-off acts (StepParams.principal_cutoff)
TENSION_CUTOFFS = {"faces": 0, "principal": 1}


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
        w = np.zeros(D.NW)
        w[D.RHO] = st.rho
        w[D.RHO_STAR] = st.memory(mat)
        if self.direction == "x":
            w[D.UX], w[D.UY] = st.u, st.v
            w[D.SXX], w[D.SYY] = st.s, -0.5 * st.s
        else:
            w[D.UY], w[D.UX] = st.u, st.v
            w[D.SYY], w[D.SXX] = st.s, -0.5 * st.s
        w[D.SXY] = st.tau
        w[D.STT] = -0.5 * st.s
        return w


def side_face_boxes(nx: int, ny: int) -> tuple[tuple[int, int, int, int], ...]:
    """(i0, i1, j0, j1) of the faces of the left, right (i-faces) and bottom, top (j-faces) sides of a grid."""
    return (0, 1, 0, ny), (nx, nx + 1, 0, ny), (0, nx, 0, 1), (0, nx, ny, ny + 1)


def side_force_limbs(sim, boxes) -> np.ndarray:
    """The exact sums (limbs, core/exactsum.py) of -Sigma A over the faces of each side that hold material.

    ``boxes``: (i0, i1, j0, j1) of the left, right, bottom and top side's faces in ``sim``'s own face
    arrays (FI, CI for left and right, FJ, CJ for bottom and top); an empty box sums to zero.
    """
    out = np.zeros((4, NLIMB), dtype=np.int64)
    for k, (i0, i1, j0, j1) in enumerate(boxes):
        F, C = (sim.FI, sim.CI) if k < 2 else (sim.FJ, sim.CJ)
        F = F[i0:i1, j0:j1]
        if F.size:
            values = -F[:, :, D.F_SIGMA] * F[:, :, D.F_AREA] * (C[i0:i1, j0:j1] >= 0)
            out[k] = partial_sums(values.reshape(-1, 1, 1), 1)[0]
    return out


@dataclass
class Simulation2D(DeclaredFields, StepLoop):
    """State and driver of a 2D Godunov run on one structured block of one material.

    The kernels advance named, ghosted containers (``nodes``, ``cell_data``,
    ``faces``, ``work``: data.py); the attributes ``X, Y, VX, VY, mid, W, cons,
    aux, CI, SI, VI, CJ, SJ, VJ, FI, FJ`` are their interior views, which
    outputs, tests and checkpoints (``FIELDS``) read.
    """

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
    threads: int | None = None   # threads of the face passes and the corrector (None: all cores); the
                                 # results are the same bit for bit for any number
    face_velocity: str = "divergence_free"   # axisymmetric, first order: the faces see each side's u_y along
                                             # the divergence-free radial flow (faces.radial_velocity_increment;
                                             # "cell": the cell values, the scheme before issue 15)
    slide_y: float | None = None   # a slide line along the node row at this y (slideline.py; with
                                   # motion "surfaces" or a node_velocity, whose two rows may then differ)
    order: int = 1   # 1: the paper's scheme; 2: MUSCL-Hancock face states (muscl.py)
    slide_friction: float = 0.0   # Coulomb friction coefficient on the slide line between two materials
                                  # (0: free slip; slideline.py)
    tension_cutoff: str = "faces"   # a material's tension cut-off on every principal stress in the corrector
                                    # ("principal"), or on the pressure and at the faces only ("faces", the
                                    # default, the scheme before issue 11: the lateral stress of 2D sand pulls)

    FIELDS = D.FIELDS
    FIELDS_VERSION = D.FIELDS_VERSION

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
            check_boundary(b, f"boundaries.{side}")
        if self.threads is not None and not (isinstance(self.threads, int) and self.threads >= 1):
            raise ValueError(f"threads must be a whole number >= 1 (None: every core), got {self.threads!r}")
        if self.face_velocity not in FACE_VELOCITIES:
            raise ValueError(f"face_velocity must be one of {', '.join(FACE_VELOCITIES)}, got {self.face_velocity!r}")
        if self.tension_cutoff not in TENSION_CUTOFFS:
            raise ValueError(f"tension_cutoff must be one of {', '.join(TENSION_CUTOFFS)}, got {self.tension_cutoff!r}")
        if self.order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {self.order!r}")
        if not (self.slide_friction >= 0.0 and np.isfinite(self.slide_friction)):
            raise ValueError(f"slide_friction must be a finite number >= 0, got {self.slide_friction!r}")
        if self.slide_friction > 0 and self.slide_y is None:
            raise ValueError(f"slide_friction = {self.slide_friction!r} acts on a slide line: give slide_y too")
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
        self.W = np.zeros((nx, ny, D.NW))
        xc = 0.25 * (X[:-1, :-1] + X[1:, :-1] + X[1:, 1:] + X[:-1, 1:])
        yc = 0.25 * (Y[:-1, :-1] + Y[1:, :-1] + Y[1:, 1:] + Y[:-1, 1:])
        if not self.regions:
            raise ValueError("regions: at least one initial region is needed")
        # each cell takes the first region that holds its centre (whole arrays: a loop over the
        # cells took 14 s of set-up at 10^6 cells)
        UNSET = -2
        rid = np.full((nx, ny), UNSET, dtype=np.int64)
        if self.slide_j >= 0:
            rid[:, self.slide_j] = -1  # the empty row of the slide line
        for k, r in enumerate(self.regions):
            inside = (rid == UNSET) & (r.x0 <= xc) & (xc < r.x1) & (r.y0 <= yc) & (yc < r.y1)
            rid[inside] = k
        stateless = np.array([not r.void and r.state is None for r in self.regions] + [False, False])
        bad = np.argwhere((rid == UNSET) | stateless[rid])   # (index -1 and -2: the two Falses)
        if len(bad):
            i, j = (int(v) for v in bad[0])   # the first in the order of the cells (i, then j)
            if rid[i, j] == UNSET:
                raise ValueError(f"cell ({i}, {j}) at ({xc[i, j]:.6g}, {yc[i, j]:.6g}) lies in no region")
            raise ValueError(f"region {self.regions[rid[i, j]]}: a state is needed unless void = True")
        self.mid[rid == -1] = -1
        for k, reg in enumerate(self.regions):
            cells = rid == k
            if reg.void:
                self.mid[cells] = -1
            elif cells.any():
                mat = reg.material or self.material
                self.mid[cells] = self.materials.index(mat)
                self.W[cells] = reg.cell_state(mat)
        default = Boundary("wall")
        sides = [self.boundaries.get(s, default) for s in SIDES]
        if self.nu == 1 and float(Y[:, 0].max()) <= 1e-14 * max(1.0, float(Y.max())):
            sides[BOTTOM] = Boundary("symmetry")  # the axis
        self._sides = sides
        self.bc_kind = np.array([BOUNDARIES[b.kind] for b in sides], dtype=np.int64)
        self.bc_value = np.zeros(4)
        CI, SI, VI, CJ, SJ, VJ = face_codes(self.mid, self.bc_kind)
        if self.motion == "euler" and self.node_velocity is None:
            lagrangian = [FACE_INTERFACE, BOUNDARIES["free"], BOUNDARIES["pressure"], BOUNDARIES["velocity"]]
            for name, C in (("i", CI), ("j", CJ)):
                hit = np.argwhere(np.isin(C, lagrangian))
                if len(hit):
                    f = tuple(int(v) for v in hit[0])
                    raise ValueError(
                        f"motion = 'euler' keeps every node fixed, but the {name}-face {f} is a material surface "
                        f"(a contact between two materials, a free or loaded side, or a face against void) that "
                        f"must move with the material: use motion = 'surfaces'")
        if self.slide_j >= 0:
            for jr in (self.slide_j, self.slide_j + 1):
                CJ[:, jr] = FACE_SLIDE
                SJ[:, jr] = 0
                VJ[:, jr] = -1
        # the named, ghosted containers the kernels take; the attributes are their interior views
        self.nodes_data = D.Nodes(X=ghosted(X), Y=ghosted(Y), VX=ghosted(self.VX), VY=ghosted(self.VY))
        self.cell_data = D.Cells(mid=ghosted(self.mid, -1), W=ghosted(self.W),
                                 cons=np.zeros((nx + 2 * NG, ny + 2 * NG, D.NCONS)),
                                 aux=np.zeros((nx + 2 * NG, ny + 2 * NG, NAUX)))
        self.faces = D.Faces(CI=ghosted(CI, FACE_NONE), SI=ghosted(SI), VI=ghosted(VI, -1),
                             FI=np.zeros((nx + 1 + 2 * NG, ny + 2 * NG, D.NF)),
                             CJ=ghosted(CJ, FACE_NONE), SJ=ghosted(SJ), VJ=ghosted(VJ, -1),
                             FJ=np.zeros((nx + 2 * NG, ny + 1 + 2 * NG, D.NF)))
        self.work = self._make_work(nx)
        self.states = self._make_states(nx, ny)
        self.X, self.Y, self.VX, self.VY = (interior(a) for a in self.nodes_data)
        self.mid, self.W, self.cons, self.aux = (interior(a) for a in self.cell_data)
        self.CI, self.SI, self.VI, self.FI, self.CJ, self.SJ, self.VJ, self.FJ = (interior(a) for a in self.faces)
        self.kind = PREDICTORS[self.predictor]
        # a first run: the face lines and the decays on another core (before the first compile here)
        compile_face_lines_in_background(self._params(0.0), self.mats, self.nodes_data, self.cell_data, self.faces,
                                         self.states, self.work, decay_kinds(self.predictor),
                                         slide_line if self.slide_j >= 0 else None)
        self.t = 0.0
        self.step = 0
        self.dt_first: float | None = None
        conservative_from_primitive(self.nu, self.nodes_data, self.cell_data)
        self.refresh()

    def _make_work(self, nx: int) -> D.Work:
        """The work arrays of the kernels for a grid of nx columns (nodes_data set already)."""
        # the node motion's anchors only where the material surfaces move the nodes (else one dummy
        # element each: 16 bytes per cell less)
        anchors = self.nodes_data.X.shape if self._surfaces_move() else (1, 1)
        return D.Work(scratch=np.zeros((4, Q.NOUT)), diag=np.zeros(3, dtype=np.int64),
                      cover=np.zeros((4, nx + 2 * NG)), frec=np.zeros((1, 1, D.NF)),
                      cnt=np.zeros(anchors), cnty=np.zeros(anchors),
                      flips=np.array(D.MIRROR_FLIPS, dtype=np.int64),
                      rows=np.zeros(nx + 1 + 2 * NG, dtype=np.int64),
                      rows_j=np.full(nx + 1 + 2 * NG, -1, dtype=np.int64),
                      rows_scratch=np.zeros((nx + 1 + 2 * NG, 4, Q.NOUT)),
                      rows_dt=np.zeros(nx + 2 * NG))

    def saved_field(self, name: str, saved: np.ndarray, fields_version: int) -> np.ndarray:
        """A field of a checkpoint of an older fields version in this version's layout (data.FIELDS_VERSION):
        before version 4 cons also held M s_ij and M rho* (M times W: dropped), the face codes were int64,
        and the face records held the donor's values where they now hold them times the mass flux."""
        if fields_version < 4 and name == "cons" and saved.ndim == 3 and saved.shape[2] == 8:
            return saved[:, :, :D.NCONS]
        if fields_version < 4 and name in ("FI", "FJ") and saved.ndim == 3 and saved.shape[2] == D.NF:
            out = saved.copy()
            out[:, :, D.F_TRANSPORT:D.F_TRANSPORT + 5] *= saved[:, :, D.F_MASS:D.F_MASS + 1]
            return out
        if fields_version < 4 and name in ("CI", "CJ") and saved.dtype == np.int64:
            narrow = saved.astype(FACE_CODE_DTYPE)
            return narrow if np.array_equal(narrow, saved) else saved
        return saved

    def _surfaces_move(self) -> bool:
        """Do the material surfaces move the nodes (motion "surfaces" without a prescribed node velocity)?"""
        return self.motion == "surfaces" and self.node_velocity is None

    def _make_states(self, nx: int, ny: int) -> D.FaceStates:
        """The face states of the second order for a grid of nx by ny cells (one dummy row at order 1)."""
        si, sj = ((nx + 1 + 2 * NG, ny + 2 * NG), (nx + 2 * NG, ny + 1 + 2 * NG)) if self.order == 2 else ((1, 1),
                                                                                                          (1, 1))
        return D.FaceStates(IL=np.zeros(si + (D.NW,)), AIL=np.zeros(si + (NAUX,)),
                            IR=np.zeros(si + (D.NW,)), AIR=np.zeros(si + (NAUX,)),
                            JL=np.zeros(sj + (D.NW,)), AJL=np.zeros(sj + (NAUX,)),
                            JR=np.zeros(sj + (D.NW,)), AJR=np.zeros(sj + (NAUX,)))

    def _use_threads(self) -> None:
        """The threads of the parallel passes (core/threads.py: --threads, ``threads``, or all cores)."""
        use_threads(self.threads)

    def _params(self, dt: float, cfl: float = 0.0) -> D.StepParams:
        js = self.slide_j + NG if self.slide_j >= 0 else -1
        return D.StepParams(dt, self.nu, self.kind, self.adaptive_tolerance, js, self.bc_kind, self.bc_value,
                            FACE_VELOCITIES[self.face_velocity], self.order, TENSION_CUTOFFS[self.tension_cutoff],
                            float(self.slide_friction), float(cfl))

    def from_primitive(self) -> None:
        """Recompute the conserved sums, the cached p and a and the ghosts from W (set by hand)."""
        conservative_from_primitive(self.nu, self.nodes_data, self.cell_data)
        self.refresh()

    def refresh(self) -> None:
        """Recompute the cached per-cell p and a (and the ghosts) from W (after changing W by hand)."""
        self._dt_step = None
        refresh_aux(self._params(0.0), self.mats, self.nodes_data, self.cell_data, self.work)

    @property
    def shape(self) -> tuple[int, int]:
        return self.W.shape[0], self.W.shape[1]

    @property
    def cells(self) -> int:
        return self.shape[0] * self.shape[1]

    #: the step kernel finds the next step's CFL step as it corrects the cells (kernels._correct_row); an
    #: MPI tile's cells change after the step (the halo exchange), so it finds it afresh (parallel/tile.py)
    _fused_dt = True
    _dt_step = None  # the step whose kernel found the CFL step in work.rows_dt (None: none since a change)

    def stable_dt(self) -> float:
        """The CFL step of the current state: the one the last step found, unless the state changed since."""
        if self._fused_dt and self._dt_step == self.step:
            return smallest_column_dt(self.work.rows_dt, self.shape[0])
        self._use_threads()
        return stable_dt(self.cfl, self.nu, self.nodes_data, self.cell_data, self.work)

    def advance(self, dt: float) -> None:
        """One step of length dt; raises SimulationError if the state goes bad."""
        for k, b in enumerate(self._sides):
            self.bc_value[k] = b.kernel_value(self.t + 0.5 * dt)
        if self.slide_j >= 0:  # the upper row of the slide line back onto the lower one (drift of O(dt^2))
            js = self.slide_j
            self.Y[:, js + 1] = np.interp(self.X[:, js + 1], self.X[:, js], self.Y[:, js])
        self._use_threads()
        if self.order == 2:
            # the face states first (the nodes' half-step positions with the velocities they have: a
            # fixed or prescribed grid's, or the last step's), so that the material surfaces move with
            # the decays of the second order, as the 1D Lagrangian faces do
            reconstruct(self._params(dt), self.mats, self.nodes_data, self.cell_data, self.states, self.work)
        if self._surfaces_move():
            # (the decays on the current grid: a step of length 1 at rest)
            ok = surface_node_velocities(self._params(1.0), self.mats, self.nodes_data, self.cell_data,
                                         self.faces, self.states, self.work)
            if not self._motion_done(ok):
                raise SimulationError(f"a surface decay failed at step {self.step + 1}, t = {self.t:.6g} s",
                                      step=self.step + 1, time=self.t, index=-1)
        self._dt_step = None
        status = godunov2d_step(self._params(dt, self.cfl if self._fused_dt else 0.0), self.mats, self.nodes_data,
                                self.cell_data, self.faces, self.states, self.work)
        self.t += dt
        self.step += 1
        if status == 0 and self._fused_dt:
            self._dt_step = self.step
        status, i, j = self._step_done(status)
        if status != 0:
            what = "face" if status in FACE_CODES else "cell"
            raise SimulationError(status_message(status, f"{what} ({i}, {j})", self.step, self.t), step=self.step,
                                  time=self.t, index=i)

    def _motion_done(self, ok: bool) -> bool:
        """After the node velocities of motion "surfaces": did every decay succeed? (A tile of an MPI run
        completes its nodes from its neighbours here: soilshock/parallel.)"""
        return bool(ok)

    def _step_done(self, status: int) -> tuple[int, int, int]:
        """After the step kernel: its status and the interior indices of the offending cell or face (a
        tile of an MPI run agrees on them with the other tiles here: soilshock/parallel)."""
        return int(status), int(self.work.diag[1]), int(self.work.diag[2])

    def collapse_error(self, dt: float) -> SimulationError:
        """The error for a collapsing step: names the smallest material cell (a folding grid shows there)."""
        area = self._volumes(0)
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
        return self.aux[:, :, AUX_P].copy()

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        X, Y = self.X, self.Y
        return (0.25 * (X[:-1, :-1] + X[1:, :-1] + X[1:, 1:] + X[:-1, 1:]),
                0.25 * (Y[:-1, :-1] + Y[1:, :-1] + Y[1:, 1:] + Y[:-1, 1:]))

    def totals(self) -> tuple[float, float, float]:
        """Total mass and x, y momentum (per radian in the axisymmetric problem).

        Each the exact sum of the cells' values, rounded once (core/exactsum.py): the same to the
        last bit for any order of the cells, so MPI tiles each sum their own cells
        (parallel/distributed.py) and give the serial run's totals.
        """
        m, px, py = exact_sums(self.cons, 3, threads_for(self.threads))
        return m, px, py

    def side_forces(self) -> tuple[float, float, float, float]:
        """The force of the medium on the left, right, bottom and top side (per radian, axisymmetric).

        Each the integral of -Sigma over the side's faces that hold material (compression positive),
        an exact sum rounded once (core/exactsum.py): MPI tiles each sum the faces they own.
        """
        left, right, bottom, top = rounded(side_force_limbs(self, side_face_boxes(*self.shape)))
        return left, right, bottom, top

    def volumes(self) -> np.ndarray:
        """Cell volumes (per radian, axisymmetric; areas per unit depth, planar)."""
        return self._volumes(self.nu)

    def _volumes(self, nu: int) -> np.ndarray:
        V = np.zeros(self.cell_data.mid.shape)
        cell_volumes(nu, self.nodes_data.X, self.nodes_data.Y, V)
        return interior(V).copy()
