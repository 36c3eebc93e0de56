"""The 1D Godunov simulation: set-up from blocks of material, stepping, diagnostics.

Problems describe a 1D run as data (:class:`~soilshock.mesh.grid1d.Block`,
:class:`~soilshock.solver.core.boundaries.Boundary`); this module turns them
into the named, ghosted containers the kernels advance (:mod:`.data`) and
drives the steps.  No Python object enters a step: one call of
``godunov_step`` advances all cells.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...errors import SimulationError
from ...materials import material_table
from ...mesh.geometry1d import GEOMETRIES, cell_volume
from ...mesh.ghosts import NG
from ...mesh.grid1d import INTERIOR, Block, face_motion, ghosted, initial_cell_states, lay_out_blocks
from ...riemann import state as Q
from ..core.boundaries import BOUNDARIES, LAGRANGIAN_KINDS, Boundary, check_boundary
from ..core.cellstate import AUX_P, NAUX
from ..core.fields import DeclaredFields
from ..core.predictor import PREDICTORS, compile_predictor_in_background
from ..core.status import FACE_CODES, OK, status_message
from ..core.steploop import StepLoop
from . import data as D
from ..core.threads import threads_for, use_threads
from ..core.stepcall import StepCall
from .kernels import (conservative_from_primitive, for_case, godunov_step, godunov_step_chunks, godunov_step_order2,
                      reconstruct, refresh_aux, stable_dt)

#: the fewest cells per thread for which the chunked sweep on several threads pays (below it one
#: sweep on one core is faster: the chunks' start decays and their fork and join cost about this much)
CELLS_PER_THREAD = 20_000


#: first-order face velocities (StepParams.divergence_free)
FACE_VELOCITIES = {"cell": 0, "divergence_free": 1}

#: where a material's tension cut-off acts (StepParams.principal_cutoff)
TENSION_CUTOFFS = {"faces": 0, "principal": 1}


def check_run_options(geometry: str, cfl: float, left: Boundary, right: Boundary) -> int:
    """Checks shared by the 1D schemes; returns the geometry index nu."""
    if geometry not in GEOMETRIES:
        raise ValueError(f"geometry must be one of {', '.join(GEOMETRIES)}, got {geometry!r}")
    if not (0 < cfl <= 1):
        raise ValueError(f"cfl must be in (0, 1], got {cfl}")
    for b in (left, right):
        check_boundary(b, "boundary")
    return GEOMETRIES[geometry]


class Profile1D:
    """Outputs shared by the 1D schemes (``rf`` are the faces or nodes, ``W`` the cell states)."""

    def profile(self) -> dict[str, np.ndarray]:
        """Cell-centre columns x, rho, u, p, s, sigma (SI), as ``soilshock riemann`` writes."""
        p = self.pressures()
        s = self.W[:, Q.S].copy()
        return {"x": 0.5 * (self.rf[:-1] + self.rf[1:]), "rho": self.W[:, Q.RHO].copy(),
                "u": self.W[:, Q.U].copy(), "p": p, "s": s, "sigma": s - p}

    def volumes(self) -> np.ndarray:
        """Cell volumes (per unit area / radian / steradian)."""
        return np.array([cell_volume(self.nu, a, b) for a, b in zip(self.rf[:-1], self.rf[1:])])

    @property
    def cells(self) -> int:
        return self.W.shape[0]

    def collapse_error(self, dt: float) -> SimulationError:
        widths = np.diff(self.rf)
        i = int(np.argmin(widths))
        return SimulationError(
            f"the time step collapsed to {dt:.3g} s (first step {self.dt_first:.3g} s) at step {self.step}, "
            f"t = {self.t:.6g} s; narrowest cell {i} (r = {0.5 * (self.rf[i] + self.rf[i + 1]):.6g} m, "
            f"width {widths[i]:.3g} m). A cell between a moving face (interface, free or loaded "
            f"surface) and fixed ones is squeezed with motion = 'euler'; 'redistribute' keeps the "
            f"cells of a block in proportion", step=self.step, time=self.t, index=i)


@dataclass
class Simulation1D(Profile1D, DeclaredFields, StepLoop):
    """State and driver of a 1D Godunov run."""

    geometry: str
    blocks: list[Block]
    left: Boundary = field(default_factory=Boundary)
    right: Boundary = field(default_factory=Boundary)
    predictor: str = "nonlinear"
    cfl: float = 0.5
    adaptive_tolerance: float = 0.01
    order: int = 1
    threads: int | None = None   # threads of the sweep on large grids (None: every core; same result for any)
    #: first-order face velocities: "divergence_free" (each cell's u extrapolated to its faces along
    #: u r^nu = const, limited; kernels.divergence_free_velocity) or "cell" (the cell values, as the
    #: scheme was before: it leaves compacted soil beside an expanding cavity unloaded, verification.md 6)
    face_velocity: str = "divergence_free"
    #: where a material's tension cut-off acts: on every principal stress in the corrector
    #: ("principal", core.plasticity.principal_tension_cutoff), or on the pressure and at the faces only
    #: ("faces", the default: the scheme before issue 11, whose lateral stress s_tt - p can pull;
    #: results stay bit for bit those of before)
    tension_cutoff: str = "faces"

    FIELDS = D.FIELDS
    FIELDS_VERSION = D.FIELDS_VERSION

    def __post_init__(self):
        if self.order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {self.order!r}")
        if self.face_velocity not in FACE_VELOCITIES:
            raise ValueError(f"face_velocity must be one of {', '.join(FACE_VELOCITIES)}, got {self.face_velocity!r}")
        if self.tension_cutoff not in TENSION_CUTOFFS:
            raise ValueError(f"tension_cutoff must be one of {', '.join(TENSION_CUTOFFS)}, got {self.tension_cutoff!r}")
        if self.predictor not in PREDICTORS:
            raise ValueError(f"predictor must be one of {', '.join(PREDICTORS)}, got {self.predictor!r}")
        compile_predictor_in_background(self.predictor)   # (a first run: the decays on another core)
        self.nu = check_run_options(self.geometry, self.cfl, self.left, self.right)
        self._build()

    # ------------------------------------------------------------------ set-up
    def _build(self):
        blocks = self.blocks
        self.materials, rf, mid = lay_out_blocks(blocks, self.geometry)
        n = len(mid)
        lag_ends = (self.left.kind in LAGRANGIAN_KINDS, self.right.kind in LAGRANGIAN_KINDS)
        fmode, flo, fhi, anchor = face_motion(blocks, lag_ends)
        W, stt = initial_cell_states(blocks, rf)
        fbc = np.full(n + 1, INTERIOR, dtype=np.int64)
        fbc[0], fbc[n] = 0, 1
        nf = n + 1 + 2 * NG
        m = nf if self.order == 2 else 1  # face states of the second-order predictor
        self.face_data = D.Faces(r=ghosted(rf), w=np.zeros(nf), motion=ghosted(fmode), lo=ghosted(flo + NG),
                             hi=ghosted(fhi + NG), anchor=ghosted(anchor), bc=ghosted(fbc, INTERIOR),
                             record=np.zeros((nf, D.NFR)))
        self.cell_data = D.Cells(mid=ghosted(mid), W=ghosted(W), stt=ghosted(stt),
                                  cons=np.zeros((n + 2 * NG, D.NCONS)), aux=np.zeros((n + 2 * NG, NAUX)))
        self.states = D.FaceStates(SL=np.zeros((m, Q.NQ)), AL=np.zeros((m, NAUX)), SR=np.zeros((m, Q.NQ)),
                                   AR=np.zeros((m, NAUX)))
        self.work = D.Work(scratch=np.zeros((4, Q.NOUT)), diag=np.zeros(2, dtype=np.int64))
        self.mats = material_table(self.materials)
        self.bc_kind = np.array([BOUNDARIES[self.left.kind], BOUNDARIES[self.right.kind]], dtype=np.int64)
        self.bc_value = np.array([self.left.kernel_value(0.0), self.right.kernel_value(0.0)])
        self.kind = PREDICTORS[self.predictor]
        # the interior views: what outputs, tests and checkpoints read (the kernels see the ghosts too)
        f, c = self.face_data, self.cell_data
        self.rf, self.wf, self.fmode, self.FR = (a[NG:-NG] for a in (f.r, f.w, f.motion, f.record))
        self.mid, self.W, self.stt, self.cons, self.aux = (a[NG:-NG] for a in c)
        self.t = 0.0
        self.step = 0
        self.dt_first: float | None = None
        refresh_aux(self.bc_kind, self.bc_value, self.face_data, self.cell_data, self.mats)
        conservative_from_primitive(self.nu, self.face_data, self.cell_data)
        self._dt_next = None
        self._chunk_data = None
        # (second order: the face states first; compiled for this simulation's boundary kinds and predictor)
        self._step_call = StepCall(for_case(godunov_step_order2 if self.order == 2 else godunov_step, self.bc_kind,
                                            self.kind))
        self._one_sweep = n < 2 * CELLS_PER_THREAD   # too small for the chunked sweep on any number of threads
        self._params_key: tuple | None = None
        self._params_rest: tuple = ()

    def from_primitive(self) -> None:
        """Recompute the conserved sums, the cached p and a and the ghosts from W and stt (set by hand)."""
        conservative_from_primitive(self.nu, self.face_data, self.cell_data)
        self.refresh()

    def refresh(self) -> None:
        """Recompute the cached per-cell p and a (and the ghosts) from W (after changing W by hand)."""
        refresh_aux(self.bc_kind, self.bc_value, self.face_data, self.cell_data, self.mats)
        self._dt_next = None

    def _chunks(self):
        """The chunks of the sweep on several threads, or None for one sweep on one core.

        Several threads where the grid is large enough to pay (CELLS_PER_THREAD
        cells per thread); the result is the same bit for bit either way.
        """
        if self._one_sweep:
            return None
        n = self.cells
        threads = threads_for(self.threads)
        nch = min(threads, n // CELLS_PER_THREAD)
        if nch < 2:
            return None
        if self._chunk_data is None or self._chunk_data.bounds.shape[0] != nch + 1:
            bounds = np.array([NG + (k * n) // nch for k in range(nch)] + [NG + n], dtype=np.int64)
            self._chunk_data = D.Chunks(bounds=bounds, scratch=np.zeros((nch, 4, Q.NOUT)),
                                        start=np.zeros((nch, 12)), first=np.zeros((nch, 11)),
                                        u_before=np.zeros(nch), fail=np.zeros(nch, dtype=np.int64),
                                        code=np.zeros(nch, dtype=np.int64), dt=np.zeros(nch), rlast=np.zeros(nch))
        return self._chunk_data

    # ----------------------------------------------------------------- running
    def stable_dt(self) -> float:
        """The CFL step of the current state (the step kernel leaves it behind; else computed)."""
        if self._dt_next is None:
            self._dt_next = stable_dt(self.cfl, self.face_data, self.cell_data)
        return self._dt_next

    def _step_params_rest(self) -> tuple:
        """StepParams without its dt: the same tuple while the settings it holds stay (StepCall.step)."""
        key = (self.cfl, self.kind, self.adaptive_tolerance, self.face_velocity, self.tension_cutoff)
        if key != self._params_key:
            self._params_rest = (float(self.cfl), self.nu, self.kind, float(self.adaptive_tolerance), self.order,
                                 self.bc_kind, self.bc_value, FACE_VELOCITIES[self.face_velocity],
                                 TENSION_CUTOFFS[self.tension_cutoff])
            self._params_key = key
        return self._params_rest

    def advance(self, dt: float) -> None:
        """One step of length dt; raises SimulationError if the state goes bad."""
        self.bc_value[0] = self.left.kernel_value(self.t + 0.5 * dt)
        self.bc_value[1] = self.right.kernel_value(self.t + 0.5 * dt)
        self._dt_next = None
        containers = (self.mats, self.face_data, self.cell_data, self.states, self.work)
        chunks = None if self._one_sweep else self._chunks()
        if chunks is None:
            status = self._step_call.step(D.StepParams, float(dt), self._step_params_rest(), containers)
        else:
            prm = D.StepParams(float(dt), *self._step_params_rest())
            use_threads(self.threads)
            if self.order == 2:
                reconstruct(prm, self.mats, self.face_data, self.cell_data, self.states)
            status = godunov_step_chunks(prm, self.mats, self.face_data, self.cell_data, self.states, self.work,
                                         chunks)
        self.t += dt
        self.step += 1
        if status == OK:
            self._dt_next = float(self.work.scratch[D.DT_NEXT])
            return
        idx = int(self.work.diag[1]) - NG  # the kernels' indices are ghosted
        if status in FACE_CODES:
            where = f"face {idx} (r = {self.rf[idx]:.6g} m)"
        else:
            where = f"cell {idx} (r = {0.5 * (self.rf[idx] + self.rf[min(idx + 1, self.cells)]):.6g} m)"
        raise SimulationError(status_message(status, where, self.step, self.t), step=self.step, time=self.t,
                              index=idx)

    # ------------------------------------------------------------------ output
    def pressures(self) -> np.ndarray:
        return self.aux[:, AUX_P].copy()

    def totals(self) -> tuple[float, float]:
        """Total mass and momentum (per unit area / radian / steradian)."""
        return float(self.cons[:, 0].sum()), float(self.cons[:, 1].sum())
