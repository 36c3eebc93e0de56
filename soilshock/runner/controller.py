"""The run controller: one loop for every problem type and dimension, fresh runs and restarts alike.

Pipeline::

    Case --registry: problem_type(case).build--> simulation (1D or 2D) at t = 0
         --sim.run(t_end, stop_times, on_step, max_steps)--> every step: each tracker's step(sim)
                                                             (the problem's outputs, the progress bar,
                                                             the checkpoints, then the callbacks)

A run is one :class:`Run`: its case, output folder, simulation and
trackers (:mod:`soilshock.runner.trackers`): the outputs its problem type
declares (``ProblemType.outputs``), then :class:`~soilshock.runner.trackers.Progress`
and :class:`~soilshock.runner.trackers.Checkpoints`.  Both lock the output
folder first (:mod:`soilshock.runner.folder`: one run at a time).  A fresh run
(:func:`run_case`) sets the files of the run there aside, starts each tracker,
and only then lets the old files go; a restart (:func:`restart`) verifies the
checkpoint, rebuilds the simulation from the case stored in it, restores every
array, has every tracker verify the folder's files and then resumes each from
its state in the checkpoint's bookkeeping -- then both step through the same
:meth:`Run.execute` and end in the same :meth:`Run.finish`, so a restarted
run is the uninterrupted one bit for bit.

The simulation lands exactly on every snapshot time (``stop_times``); the
end is reached when ``sim.t >= t_end (1 - 1e-14)``.  A run that goes bad
raises :class:`~soilshock.solver.SimulationError` (naming the cell, the step
and the time) after every tracker has recorded the failure (results.h5
``status = "failed"``, a 2D run's history and last fields), and an
interruption (Ctrl-C, SIGTERM, an exception from a callback) is recorded the
same way as ``interrupted`` (a signal stops the run at the end of its step
and writes a checkpoint: :class:`Interrupted`); a full disk stops it before
the write that would not fit (:class:`~soilshock.io.space.DiskFullError`);
what was written before stays readable.

>>> from soilshock.problems.table1 import default_case
>>> from soilshock.runner import run_case
>>> res = run_case(default_case(["solver.cells=200"]), "out", progress=False)  # doctest: +SKIP
>>> res.status, res.step, res.paths["results"]  # doctest: +SKIP
('completed', 146, PosixPath('out/results.h5'))
"""

from __future__ import annotations

import math
import signal
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

from .._version import __version__
from ..io.case import Case, CaseError, end_time, load_case
from ..io.checkpoint import CHECKPOINT_NAME, CheckpointError, read_checkpoint, restore_simulation, write_checkpoint
from ..io.hdf5 import case_json, now_iso
from ..io.space import DiskFullError, ensure_space, guard, is_disk_full
from ..problems.registry import problem_type
from ..solver.core.predictor import compile_predictor_in_background
from ..solver import SimulationError
from .folder import FolderInUse, RunFolder
from .trackers import TIME_RTOL, Checkpoints, EndOfRun, Progress, RunEnd, Tracker, format_time

__all__ = ["Run", "RunResult", "run_case", "restart", "snapshot_plan", "format_time", "explain_failure",
           "Interrupted", "FolderInUse", "DiskFullError"]

#: the signals a run stops on cleanly (at the end of the step: histories flushed, a checkpoint written)
STOP_SIGNALS = tuple(s for s in (getattr(signal, "SIGINT", None), getattr(signal, "SIGTERM", None)) if s is not None)


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal: Ctrl-C (SIGINT) or SIGTERM (what ``kill``, ``timeout`` and schedulers send).

    ``at_step_end``: it stopped between two steps (the first signal), so the outputs were flushed and a
    checkpoint written (``checkpoint``: its path, None if none could be); a second signal stops at once.
    """

    def __init__(self, signum: int, at_step_end: bool = True):
        self.signum = int(signum)
        self.at_step_end = at_step_end
        self.checkpoint = None
        super().__init__(self.signal_name)

    @property
    def signal_name(self) -> str:
        try:
            return signal.Signals(self.signum).name
        except ValueError:  # pragma: no cover
            return f"signal {self.signum}"

    def __str__(self) -> str:
        return f"{self.signal_name} " + ("at the end of a step" if self.at_step_end else "during a step")


def snapshot_plan(case: Case, t_end: float | None = None) -> list[float]:
    """Sorted snapshot times: output.times, output.snapshots evenly spaced ones, and the end.

    Times closer than 1e-12 of the end time are merged (the earlier value is
    kept unless one of them is the end).  Raises ValueError for a time outside
    [0, end] (validation refuses such a case already: ``Case`` checks).
    """
    t_end = end_time(case) if t_end is None else t_end
    out = case.output
    bad = [t for t in out.times if not (0 <= t <= t_end * (1 + 1e-12))]
    if bad:
        raise ValueError(f"output.times: {', '.join(format_time(t) for t in bad)} outside the run "
                         f"(0 .. {format_time(t_end)}; the end is solver.end_time or problem.time)")
    times = [min(float(t), t_end) for t in out.times]
    n = out.snapshots
    times += [t_end * k / n for k in range(1, n)] if n > 1 else []
    merged: list[float] = []
    for t in sorted(times):
        if merged and t - merged[-1] <= 1e-12 * t_end:
            continue
        merged.append(t)
    merged = [t for t in merged if t_end - t > 1e-12 * t_end] + [t_end]
    return merged


@dataclass
class RunResult:
    """What a run did: the final simulation, files written, timings."""

    case: Case
    simulation: Any
    out_dir: Path
    paths: dict[str, Path]
    status: str                      # "completed" | "stopped" (failures raise SimulationError)
    t: float
    t_end: float
    step: int
    steps: int                       # steps taken by this call
    wall_time: float                 # seconds spent stepping (with the output plugins), this call
    setup_time: float                # seconds to build (or restore) the simulation
    snapshot_times: list[float]      # times of every snapshot written (results.h5, or the fields files)
    errors: dict[str, float] | None = None   # L1 error against the exact solution (Riemann problems)
    restarted_from: int | None = None        # step of the checkpoint this call started from
    notes: list[str] = field(default_factory=list)
    compile_time: float = 0.0        # seconds of numba compilation in this call (set-up and stepping: kernels
                                     # compiled on first use; 0 when every kernel came from the cache)
    stepping_compile_time: float = 0.0   # the part of compile_time inside wall_time

    @property
    def computing_time(self) -> float:
        """Seconds of stepping without compilation: what the rate is of."""
        return max(self.wall_time - self.stepping_compile_time, 0.0)

    @property
    def cell_updates_per_second(self) -> float:
        """Cell-updates per second of stepping, compilation not counted."""
        t = self.computing_time
        return self.simulation.cells * self.steps / t if t > 0 else math.nan

    @property
    def completed(self) -> bool:
        return self.status == "completed"

    def summary(self) -> str:
        case, sim = self.case, self.simulation
        opts = case.solver
        what = f"{opts.scheme}" + (f", {opts.predictor} predictor" if opts.scheme == "godunov" else "")
        lines = [f"{case.title}: {what}, {sim.cells} cells, {getattr(sim, 'geometry', 'planar')}"]
        if self.restarted_from is not None:
            lines.append(f"  restarted from the checkpoint at step {self.restarted_from}")
        state = ("completed at" if self.completed else "stopped at")
        if self.steps == 0 and self.restarted_from is not None:
            lines += [f"  note: {n}" for n in self.notes]
            return "\n".join(lines)
        compiling = (f"; compiling the kernels {self.compile_time:.3g} s (first run only), not counted"
                     if self.compile_time > 0.05 else "")
        setup = max(self.setup_time - (self.compile_time - self.stepping_compile_time), 0.0)
        lines.append(f"  {state} t = {format_time(self.t)} (end {format_time(self.t_end)}), step {self.step}: "
                     f"{self.steps} steps in {self.computing_time:.3g} s (set-up {setup:.3g} s{compiling}), "
                     f"{self.cell_updates_per_second:.3g} cell-updates/s")
        if self.errors:
            lines.append(f"  L1 error against the exact solution (mean |error| over the cells): "
                         f"u {self.errors['u']:.4g} m/s, sigma {self.errors['sigma'] * 1e-6:.4g} MPa")
        lines += [f"  note: {n}" for n in self.notes]
        files, seen = [], set()
        for key, p in self.paths.items():
            if str(p) in seen:   # (the first and the last fields file of a run of one snapshot)
                continue
            seen.add(str(p))
            if key == "results":
                k = len(self.snapshot_times)
                files.append(f"{p} ({k} snapshot{'s' if k != 1 else ''})")
            else:
                files.append(str(p))
        lines.append("  wrote " + ", ".join(files))
        return "\n".join(lines)


def _limiting_cell(sim) -> tuple[int, float] | None:
    """The cell of a 1D run that sets the CFL step (index, centre), for messages; None if unknown."""
    try:
        from ..materials.eos import pressure_c2
        from ..materials.strength import longitudinal_speed2
        from ..riemann import state as Q

        w = getattr(sim, "wf", None)
        if w is None:
            w = getattr(sim, "u")  # node velocities of a Lagrangian grid
        best, cell = math.inf, -1
        for i in range(sim.cells):
            mat = sim.mats[sim.mid[i]]
            rho = float(sim.W[i, Q.RHO])
            c2 = pressure_c2(mat, rho, float(sim.W[i, Q.RHO_STAR]))[1]
            a = math.sqrt(max(longitudinal_speed2(mat, rho, c2), 0.0))
            u = float(sim.W[i, Q.U])
            v = max(abs(u - w[i]), abs(u - w[i + 1]))
            d = (sim.rf[i + 1] - sim.rf[i]) / (v + a) if v + a > 0 else math.inf
            if not d >= best:  # NaN also ends up here
                best, cell = d, i
                if math.isnan(d):
                    break
        return (cell, 0.5 * (sim.rf[cell] + sim.rf[cell + 1])) if cell >= 0 else None
    except Exception:  # a diagnostic must never hide the error it explains
        return None


def explain_failure(sim, exc: SimulationError) -> SimulationError:
    """``exc`` with the cell that limits the step added when it names none (1D runs; 2D errors name theirs)."""
    if exc.index >= 0 or getattr(sim, "rf", None) is None:
        return exc
    where = _limiting_cell(sim)
    if where is None:
        return exc
    cell, r = where
    return SimulationError(f"{exc}; the step is limited by cell {cell} (r = {r:.6g} m)",
                           step=exc.step, time=exc.time, index=cell)


class Run:
    """One invocation of a run (fresh or restarted): its case, folder, simulation and trackers.

    The trackers read what they need from here (see :mod:`soilshock.runner.trackers`):
    ``case``, ``out``, ``sim``, ``t_end``, ``times``, ``case_text``,
    ``created``, ``restarts``, ``run_id``, ``figure``, :meth:`wall_time`, and write a
    checkpoint with :meth:`checkpoint`.
    """

    def __init__(self, case: Case, out_dir: Path, sim, *, progress: bool = True, figure: bool = True,
                 callbacks: Sequence[Callable] = ()):
        self.case = case
        self.out = Path(out_dir)
        self.sim = sim
        self.problem = problem_type(case)
        self.case_text = case_json(case)
        self.t_end = end_time(case)
        self.times = snapshot_plan(case, self.t_end)
        self.figure = figure
        self.callbacks = list(callbacks)
        self.created = now_iso()
        self.run_id = uuid.uuid4().hex   # the identity of the run: in results.h5, fields files, checkpoints
        self.restarts = 0
        self.wall_before = 0.0   # wall time of earlier invocations
        self._w0: float | None = None
        self._wall: float | None = None
        self._signal: int | None = None
        self._stopping = False
        self._ended: str | None = None   # why the problem ended the run (trackers.EndOfRun), if it did
        self.limit = case.solver.max_steps
        out = case.output
        self.checkpoints = Checkpoints(out.checkpoint_every_steps, out.checkpoint_every_seconds)
        self.progress = Progress(progress)
        self.trackers: list[Tracker] = list(self.problem.outputs(case)) + [self.progress, self.checkpoints]
        names = [t.name for t in self.trackers if t.name]
        if len(set(names)) != len(names):
            raise ValueError(f"problem type {self.problem.name!r}: two outputs keep their state under one name "
                             f"({', '.join(names)})")
        self.folder = RunFolder(self.out, [p for tr in self.trackers for p in tr.patterns])

    # ---- bookkeeping ----
    def wall_time(self) -> float:
        """Seconds of stepping so far, over every invocation of the run."""
        if self._wall is not None:
            return self.wall_before + self._wall
        return self.wall_before + (time.perf_counter() - self._w0 if self._w0 is not None else 0.0)

    def snapshot_times(self) -> list[float]:
        return [t for tr in self.trackers for t in tr.snapshot_times]

    def bookkeeping(self) -> dict[str, Any]:
        """The run's state besides the simulation's arrays: the controller's and each tracker's."""
        return {"problem": self.case.problem.type, "planned_times": self.times, "t_end": self.t_end,
                "wall_time": self.wall_time(), "restarts": self.restarts, "created": self.created,
                "run_id": self.run_id, "snapshot_times": self.snapshot_times(),
                "trackers": {tr.name: tr.state() for tr in self.trackers if tr.name}}

    def checkpoint_bytes(self) -> int:
        """About the size of a checkpoint of this run (its arrays and some room for the rest)."""
        from ..io.checkpoint import simulation_arrays

        return int(sum(a.nbytes for a in simulation_arrays(self.sim).values())) + 256 * 1024

    def checkpoint(self, complete: bool = False) -> Path:
        """Write checkpoint.h5: the simulation and :meth:`bookkeeping` (atomically).

        Refused before it writes (:class:`~soilshock.io.space.DiskFullError`) if the disk has no room
        for it: the checkpoint there stays the last good one.
        """
        ensure_space(self.out, self.checkpoint_bytes(), "a checkpoint")
        with guard(self.out, "a checkpoint"):
            return write_checkpoint(self.out / CHECKPOINT_NAME, self.sim, case_text=self.case_text,
                                    bookkeeping=self.bookkeeping(), complete=complete, version=__version__)

    # ---- fresh start / resume ----
    def start(self) -> None:
        """A fresh run: the files of the run in the folder set aside, each tracker started (t = 0); once
        they have started the old files go (if one fails, the old run is put back as it was).  The
        folder must be locked (:func:`run_case` does it)."""
        folder = self.folder
        if not folder.locked:
            folder.lock("run")
        folder.remove_temporaries()
        ensure_space(self.out, self.checkpoint_bytes(), "the start of the run")
        try:
            folder.set_aside()
            with guard(self.out, "the first outputs"):
                for tr in self.trackers:
                    tr.start(self)
        except BaseException:
            self._close()
            folder.restore()
            raise
        folder.discard()
        from .. import logs

        logs.claim_folder(self.out)

    def resume(self, book: dict[str, Any], source: Path | str = "the checkpoint") -> None:
        """Continue from a checkpoint's bookkeeping (the simulation is restored already).

        Every tracker first checks that the files of the folder are those the checkpoint was written
        with (``verify``: the same run, files long enough), and only then does any resume.
        """
        states = book.get("trackers")
        if not isinstance(states, dict):
            raise CheckpointError(f"{source} was written by an earlier soilshock (its bookkeeping has no tracker "
                                  "states): its run cannot be continued; run the case again")
        try:
            planned = [float(t) for t in book["planned_times"]]
            self.wall_before = float(book.get("wall_time", 0.0))
            self.restarts = int(book.get("restarts", 0)) + 1
        except (KeyError, TypeError, ValueError) as exc:
            raise CheckpointError(f"{source}: its bookkeeping is damaged ({type(exc).__name__}: {exc})") from None
        if planned != self.times:
            raise CheckpointError("the checkpoint's snapshot times differ from the case's")
        self.created = str(book.get("created", self.created))
        self.run_id = str(book.get("run_id", "")) or None
        for tr in self.trackers:
            if tr.name and tr.name not in states:
                raise CheckpointError(f"{source} has no state of the output {tr.name!r}")
        for tr in self.trackers:
            try:
                tr.verify(self, states.get(tr.name))
            except CheckpointError:
                raise
            except (KeyError, TypeError, ValueError, IndexError) as exc:
                raise CheckpointError(f"{source}: the state of the output {tr.name or type(tr).__name__!r} "
                                      f"is damaged ({type(exc).__name__}: {exc})") from None
        with guard(self.out, "the outputs of the restart"):
            for tr in self.trackers:
                tr.resume(self, states.get(tr.name))
        if self.run_id is None:  # a checkpoint of an older soilshock: the run gets its identity now
            self.run_id = uuid.uuid4().hex
        from .. import logs

        logs.claim_folder(self.out)

    # ---- the loop ----
    def _tell(self, hook: str, exc: BaseException) -> None:
        for tr in self.trackers:
            try:
                getattr(tr, hook)(self, exc)
            except Exception:  # keep the original error
                pass

    def _close(self) -> None:
        for tr in self.trackers:
            try:
                tr.close()
            except Exception:
                pass

    def _on_signal(self, signum, frame) -> None:
        """SIGINT or SIGTERM: stop at the end of the step; a second one stops at once (but not while the run
        is flushing its files and writing its checkpoint)."""
        if self._stopping:
            return
        if self._signal is not None:
            raise Interrupted(signum, at_step_end=False)
        self._signal = signum
        self.progress.say(f"{Interrupted(signum).signal_name}: stopping at the end of this step (again to stop "
                          "at once)")

    def _handle_signals(self):
        """Install the stop-at-the-end-of-the-step handlers (main thread only); returns the old ones."""
        if threading.current_thread() is not threading.main_thread():
            return {}
        old = {}
        for sig in STOP_SIGNALS:
            try:
                old[sig] = signal.signal(sig, self._on_signal)
            except (ValueError, OSError):  # pragma: no cover - not allowed here
                pass
        return old

    def execute(self, stop_after_steps: int | None = None) -> int:
        """Step to the end (or ``solver.max_steps``, or ``stop_after_steps`` more steps); returns the steps taken.

        Ctrl-C and SIGTERM stop the run at the end of the step: the outputs are flushed, a checkpoint
        is written and :class:`Interrupted` is raised (a second signal stops at once, without a
        checkpoint).  A full disk stops it before the write that would not fit
        (:class:`~soilshock.io.space.DiskFullError`).
        """
        sim = self.sim
        self.limit = self.case.solver.max_steps
        if stop_after_steps is not None:
            self.limit = min(self.limit, sim.step + int(stop_after_steps))
        step0 = sim.step
        actions = [tr.step for tr in self.trackers if type(tr).step is not Tracker.step] + self.callbacks

        def on_step(s) -> None:
            for act in actions:
                act(s)
            if self._signal is not None:
                raise Interrupted(self._signal)

        stops = sorted({t for tr in self.trackers for t in tr.stop_times(self)})
        self._signal = None
        self._stopping = False
        old_handlers = self._handle_signals()
        self._w0 = time.perf_counter()
        self.progress.stepping_begins(sim)
        try:
            if sim.step < self.limit:
                sim.run(self.t_end, stop_times=stops, on_step=on_step, max_steps=self.limit)
        except EndOfRun as exc:   # (the problem's own end, at the end of a step: completed)
            self._ended = f"ended at step {sim.step}, t = {format_time(sim.t)}: {exc}"
        except SimulationError as exc:
            self._stopping = True
            self._wall = time.perf_counter() - self._w0
            exc = explain_failure(sim, exc)
            self._tell("failed", exc)
            self._close()
            raise exc from None
        except (OSError, RuntimeError) as exc:
            self._stopping = True
            self._wall = time.perf_counter() - self._w0
            if not is_disk_full(exc):
                self._tell("interrupted", exc)
                self._close()
                raise
            full = exc if isinstance(exc, DiskFullError) else DiskFullError(
                f"the disk of {self.out} is full: a write failed ({type(exc).__name__}: {exc})")
            self._tell("failed", full)
            self._close()
            raise full from None
        except BaseException as exc:
            self._stopping = True
            self._wall = time.perf_counter() - self._w0
            if isinstance(exc, Interrupted) and exc.at_step_end:
                try:  # the state is that of a whole step: it can be continued
                    exc.checkpoint = self.checkpoint()
                except Exception:  # (a full disk) the last checkpoint stays the one to restart from
                    exc.checkpoint = None
            self._tell("interrupted", exc)
            self._close()
            raise
        finally:
            self.progress.stepping_ends()
            for sig, handler in old_handlers.items():
                try:
                    signal.signal(sig, handler)
                except (ValueError, OSError, TypeError):  # pragma: no cover
                    pass
        self._wall = time.perf_counter() - self._w0
        return sim.step - step0

    def end(self) -> RunEnd:
        """How the stepping ended: completed (at the end, or at the problem's own end: trackers.EndOfRun), or
        stopped (by ``solver.max_steps`` or on request)."""
        sim = self.sim
        if self._ended:
            return RunEnd("completed", "problem_end", self._ended)
        if sim.t >= self.t_end * (1 - TIME_RTOL):
            return RunEnd("completed")
        max_steps = self.case.solver.max_steps
        msg = f"stopped at step {sim.step}, t = {sim.t!r} s, before the end {self.t_end!r} s: "
        if sim.step >= max_steps:
            return RunEnd("stopped", "max_steps", msg + f"solver.max_steps = {max_steps} reached (a restart would "
                          "stop again: run the case with a larger solver.max_steps)")
        return RunEnd("stopped", "stop_after", msg + "stop requested; continue with `soilshock restart`")

    def finish(self, steps: int, setup_time: float, restarted_from: int | None = None) -> RunResult:
        """The end of the stepping: a checkpoint if one is due, each tracker's finish; the result."""
        end = self.end()
        checkpoint = None
        try:
            with guard(self.out, "the last outputs"):
                if not end.completed or self.checkpoints.cadence or (self.out / CHECKPOINT_NAME).exists():
                    checkpoint = self.checkpoint(complete=end.completed)
                for tr in self.trackers:
                    tr.finish(self, end)
        except DiskFullError as exc:
            self._tell("failed", exc)
            raise
        finally:
            self._close()
        paths: dict[str, Path] = {}
        for tr in self.trackers:
            paths.update(tr.paths)
        if checkpoint is not None:
            paths["checkpoint"] = checkpoint
        notes = ([end.message] if end.message else []) + [n for tr in self.trackers for n in tr.notes]
        errors = next((tr.errors for tr in self.trackers if tr.errors is not None), None)
        sim = self.sim
        return RunResult(case=self.case, simulation=sim, out_dir=self.out, paths=paths, status=end.status,
                         t=float(sim.t), t_end=self.t_end, step=int(sim.step), steps=steps,
                         wall_time=self._wall or 0.0, setup_time=setup_time, snapshot_times=self.snapshot_times(),
                         errors=errors, restarted_from=restarted_from, notes=notes,
                         compile_time=self.progress.compile_time, stepping_compile_time=self.progress.stepping_compile)


# --------------------------------------------------------------------------
# the API
# --------------------------------------------------------------------------
def run_case(case: Case, out_dir: str | Path, *, progress: bool = True, stop_after_steps: int | None = None,
             figure: bool = True, simulation=None, callbacks: Sequence[Callable] = (),
             wrap_simulation: Callable | None = None) -> RunResult:
    """Run a case from its start, writing its outputs into ``out_dir`` (any problem type, 1D or 2D).

    Parameters
    ----------
    case
        A validated case (:func:`soilshock.io.case.load_case`).
    out_dir
        Output folder (created, and locked while the run goes: a second run
        into it raises :class:`~soilshock.runner.folder.FolderInUse`).  The
        files of the run there (any problem type's) are replaced once this
        run has started: until then they are set aside, and put back if the
        start fails.
    progress
        Show a tqdm progress bar (stderr).
    stop_after_steps
        Stop after this many steps and write a checkpoint (continue with
        :func:`restart`).
    figure
        Draw the figure at the end (``profiles.png`` of a 1D run, against the
        exact solution for a Riemann problem; the history's of a 2D run).
    simulation
        A simulation already built from ``case`` (at t = 0) to use instead of
        the one its problem type builds.
    callbacks
        Functions ``f(sim)`` called after every step, after the outputs.
    wrap_simulation
        ``f(sim, case)`` -> the simulation to run instead of the built one
        (an MPI run's rank 0: the distributed simulation, soilshock/parallel).

    Raises
    ------
    SimulationError
        The run went bad (the message names the cell, the step and the time);
        what was written stays readable (results.h5 ``status = "failed"``; a
        2D run's history and the fields of its last state).
    DiskFullError
        The disk had no room for the next write (checked before it).
    Interrupted
        Ctrl-C or SIGTERM: stopped at the end of a step, a checkpoint written
        (``.checkpoint``).
    FolderInUse
        Another run holds the folder.
    ValueError
        Input that passed validation but cannot be run.
    """
    out = Path(out_dir)
    t0 = time.perf_counter()
    watch = Progress.watch_compilation(progress)
    if simulation is None and case.solver.scheme == "godunov" and problem_type(case).dimension == 1:
        compile_predictor_in_background(case.solver.predictor)   # (before the set-up, which compiles too; 2D: its own)
    with watch:
        sim = problem_type(case).build(case) if simulation is None else simulation
        if wrap_simulation is not None:
            sim = wrap_simulation(sim, case)
        if sim.step != 0 or sim.t != 0:
            raise ValueError("run_case needs a simulation at its start (t = 0, step 0); continue with restart()")
        run = Run(case, out, sim, progress=progress, figure=figure, callbacks=callbacks)
        run.progress.adopt(watch)
        run.folder.lock("run")   # nothing in the folder is touched before this (a second run stops here)
        try:
            run.start()
            setup = time.perf_counter() - t0
            steps = run.execute(stop_after_steps)
            return run.finish(steps, setup)
        finally:
            run.folder.unlock()


def restart(out_dir: str | Path, *, progress: bool = True, stop_after_steps: int | None = None,
            figure: bool = True, callbacks: Sequence[Callable] = (),
            wrap_simulation: Callable | None = None) -> RunResult:
    """Continue the run of ``out_dir`` (or of its ``results.h5``) from its checkpoint.

    The checkpoint is verified first (its checksums; that the folder's files
    are of its run): :class:`~soilshock.io.checkpoint.CheckpointError` if it
    is not what was written, with nothing in the folder touched.  The case is
    the one stored in the checkpoint; every array is restored, so the result
    is bit-identical to an uninterrupted run.  Snapshots and gauge rows
    written after the checkpoint are dropped, then written again.  A complete
    run is left as it is.  A disk without room for a checkpoint and a
    snapshot refuses the restart before it writes (``DiskFullError``).
    ``wrap_simulation`` as for :func:`run_case` (the restored simulation: a
    checkpoint holds the global arrays, so it restarts on any number of ranks).
    """
    out = Path(out_dir)
    if out.suffix == ".h5" and out.is_file():
        out = out.parent
    t0 = time.perf_counter()
    if not (out / CHECKPOINT_NAME).is_file():
        read_checkpoint(out)  # the message: no checkpoint there (nothing touched)
    folder = RunFolder(out)
    folder.lock("restart")   # a run going on in the folder stops a restart here
    try:
        folder.remove_temporaries()
        watch = Progress.watch_compilation(progress)
        with watch:
            ckpt = read_checkpoint(out)   # verified: its checksums, then its case
            try:
                case = load_case(ckpt.case_dict)
            except (CaseError, ValueError) as exc:
                raise CheckpointError(f"{ckpt.path}: its case does not load ({exc})") from None
            sim = problem_type(case).build(case)
            restore_simulation(sim, ckpt)
            if wrap_simulation is not None and not ckpt.complete:
                sim = wrap_simulation(sim, case)
            run = Run(case, out, sim, progress=progress, figure=figure, callbacks=callbacks)
            run.folder = folder
            run.progress.adopt(watch)
            if ckpt.complete:
                from .. import logs

                logs.claim_folder(out)  # (the checkpoint is good: the run's log says what was asked)
                note = f"the run was already complete (t = {sim.t!r} s, step {sim.step}); nothing done"
                return RunResult(case=case, simulation=sim, out_dir=out, paths={"checkpoint": ckpt.path},
                                 status="completed", t=float(sim.t), t_end=run.t_end, step=int(sim.step), steps=0,
                                 wall_time=0.0, setup_time=time.perf_counter() - t0,
                                 snapshot_times=[float(t) for t in ckpt.bookkeeping.get("snapshot_times", [])],
                                 restarted_from=int(sim.step), notes=[note])
            # room for what the restart writes first (a checkpoint, a snapshot), before it writes anything
            ensure_space(out, 2 * run.checkpoint_bytes(), "the restart")
            run.resume(ckpt.bookkeeping, ckpt.path)
            # the count of restarts goes into the checkpoint now: a restart killed before its first
            # checkpoint still counts
            run.checkpoint(complete=False)
            setup = time.perf_counter() - t0
            step0 = sim.step
            steps = run.execute(stop_after_steps)
            return run.finish(steps, setup, restarted_from=step0)
    finally:
        folder.unlock()
