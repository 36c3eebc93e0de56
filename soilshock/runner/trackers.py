"""The output plug-ins of a run (trackers), called by the run controller on their cadence.

A problem type lists the trackers that write its files
(``ProblemType.outputs``, :mod:`soilshock.problems.registry`); the controller
(:mod:`soilshock.runner.controller`) adds the progress bar and the checkpoints
and calls each tracker at the same moments, whatever the dimension::

    fresh run      the files of the run there set aside, then start(run)   (then the old files go)
    restart        verify(run, state) of every tracker, then resume(run, state)
                                               (state: what state() gave at the checkpoint)
    every step     step(sim)                   (after the step; each tracker keeps its own cadence)
    a checkpoint   state() -> JSON-able dict   (files flushed: the state matches them)
    the end        finish(run, end)            (end: completed, or stopped and why)
    a failure      failed(run, exc)            (SimulationError), interrupted(run, exc) (anything else)
    always         close()

``run`` is the controller's view of the run (:class:`soilshock.runner.controller.Run`):
``case``, ``out`` (the folder), ``sim``, ``t_end``, ``times`` (the snapshot
plan), ``case_text`` (the resolved case, JSON), ``created``, ``restarts``,
``figure`` (draw figures) and ``wall_time()``.  A tracker reads the
simulation (``t``, ``step``, the arrays) and never changes it: the order of
the trackers changes no number.

What a tracker reports back: ``paths`` (files for the summary), ``notes``,
``snapshot_times``, ``errors`` (against an exact solution).

=====================  ======  ==================================================================
tracker                dim.    writes
=====================  ======  ==================================================================
:class:`Progress`      any     the tqdm bar of simulated time (stderr), at most every 0.1 s
:class:`Checkpoints`   any     checkpoint.h5 every N steps and/or T seconds of wall time
:class:`ResultsSnapshots` 1D   results.h5: metadata, snapshots at the snapshot times, status
:class:`FieldsSnapshots`  2D   fields_NNNN.h5 + .xmf at t = 0, the snapshot times, a stop or a failure
:class:`Gauges`        any     gauges.csv (its sampler: io.gauges.Sampler1D or Sampler2D)
:class:`History`       any     a history CSV (forces.csv, history.csv): one row per step
:class:`HistoryFigure` any     the history's figure at the end
:class:`ExactReference` 1D     /reference/exact in results.h5 and the L1 errors (Riemann problems)
:class:`ProfilesFigure` 1D     profiles.png at the end (against the exact solution if there is one)
=====================  ======  ==================================================================
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from .._version import __version__

__all__ = ["Tracker", "RunEnd", "Cadence", "Progress", "Checkpoints", "ResultsSnapshots", "FieldsSnapshots",
           "Gauges", "History", "HistoryFigure", "ExactReference", "ProfilesFigure", "format_time",
           "PROGRESS_INTERVAL", "FIGURE_NAME", "TIME_RTOL", "fields_name"]

#: seconds between two updates of the progress bar
PROGRESS_INTERVAL = 0.1
#: the figure of a 1D run's profiles at the end
FIGURE_NAME = "profiles.png"
#: relative tolerance of "the run has reached a time" (the simulation lands on it exactly)
TIME_RTOL = 1e-14


def format_time(t: float) -> str:
    """``0.000512`` -> ``0.512 ms`` (s, ms or us by magnitude)."""
    a = abs(t)
    if a == 0:
        return "0 s"
    if a < 1e-3:
        return f"{t * 1e6:.4g} us"
    if a < 1:
        return f"{t * 1e3:.4g} ms"
    return f"{t:.4g} s"


def fields_name(k: int) -> str:
    """The file of 2D fields snapshot ``k``: ``fields_0003.h5`` (its XDMF twin ``fields_0003.xmf``)."""
    return f"fields_{k:04d}.h5"


@dataclass(frozen=True)
class RunEnd:
    """How a run's stepping ended: ``status`` completed | stopped; a stop's ``reason`` and ``message``."""

    status: str
    reason: str = ""      # "stop_after" (asked for) | "max_steps" (solver.max_steps) | "problem_end" (completed
                          # before the end time: the problem's own end, EndOfRun) | "" (completed at the end time)
    message: str = ""     # the note the summary prints, results.h5's message

    @property
    def completed(self) -> bool:
        return self.status == "completed"


class EndOfRun(Exception):
    """Raised by a tracker's ``step`` to end the run there, completed: the problem's own end (a rod come to
    rest). Its text is the run's note of why it ended (the summary, results.h5)."""


@dataclass
class Cadence:
    """Every ``steps`` steps and/or every ``seconds`` of wall time (0: not by that measure)."""

    steps: int = 0
    seconds: float = 0.0
    last: float = 0.0     # time.monotonic() of the last action

    def __bool__(self) -> bool:
        return bool(self.steps or self.seconds)

    def reset(self, now: float | None = None) -> None:
        self.last = time.monotonic() if now is None else now

    def due(self, step: int, now: float) -> bool:
        return bool((self.steps and step % self.steps == 0) or (self.seconds and now - self.last >= self.seconds))

    def take(self, step: int) -> bool:
        """Is it due now?  If so, the next interval starts now."""
        now = time.monotonic()
        if not self.due(step, now):
            return False
        self.reset(now)
        return True


class Tracker:
    """Base of the output plug-ins: every hook does nothing (see the module docstring)."""

    #: key of the tracker's state in a checkpoint's bookkeeping ("": it keeps none)
    name = ""
    #: glob patterns of the files it owns in the output folder (a fresh run removes them)
    patterns: tuple[str, ...] = ()

    def __init__(self):
        self.paths: dict[str, Path] = {}
        self.notes: list[str] = []
        self.errors: dict[str, float] | None = None

    @property
    def snapshot_times(self) -> list[float]:
        """Times of the snapshots written so far (snapshot trackers)."""
        return []

    def stop_times(self, run) -> list[float]:
        """Times the simulation must land on exactly (those not reached yet)."""
        return []

    def start(self, run) -> None:
        pass

    def resume(self, run, state: Any) -> None:
        pass

    def verify(self, run, state: Any) -> None:
        """Before any tracker resumes: check that the folder's files are those ``state`` was written with
        (the same run, long enough); raise :class:`soilshock.io.checkpoint.CheckpointError` if not.
        Nothing may be written here."""
        pass

    def step(self, sim) -> None:
        pass

    def state(self) -> Any:
        return None

    def failed(self, run, exc) -> None:
        pass

    def interrupted(self, run, exc) -> None:
        pass

    def finish(self, run, end: RunEnd) -> None:
        pass

    def close(self) -> None:
        pass


# --------------------------------------------------------------------------
# every run
# --------------------------------------------------------------------------
COMPILING = "compiling the kernels (first run only)"


def _eta(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, sec = divmod(rest, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m:02d}:{sec:02d}"


class Progress(Tracker):
    """tqdm bar of simulated time on stderr, updated at most every PROGRESS_INTERVAL seconds.

    It says "compiling the kernels (first run only)" while numba compiles (a
    :class:`soilshock.logs.CompileWatch`, :meth:`watch_compilation`), and its
    ETA is of the stepping without the compilation (the bar's own estimate
    would count a 30 s compilation of the first step as the pace of the run).
    ``compile_time`` and ``stepping_compile`` are the seconds of compilation
    of the whole call and of its stepping (RunResult keeps them out of the
    rates).
    """

    def __init__(self, enabled: bool = True):
        super().__init__()
        self.enabled = enabled
        self.bar = None
        self.last = -math.inf
        self.dt = math.nan
        self.t_prev = 0.0
        self.t_end = math.inf
        self.watch = None
        self.announced = False
        self._w0 = None            # wall clock, simulated time and compile total when the stepping began
        self._t0 = 0.0
        self._c0 = 0.0
        self.stepping_compile = 0.0

    # ---- compilation ----
    @staticmethod
    def watch_compilation(enabled: bool = True):
        """A :class:`~soilshock.logs.CompileWatch` to enter around the set-up and the stepping (the run
        controller does); until a Progress adopts it, a compilation is announced on stderr if ``enabled``."""
        from ..logs import CompileWatch

        watch = CompileWatch()
        holder = Progress(enabled)
        watch.on_start = holder._compiling
        watch._holder = holder  # type: ignore[attr-defined]
        return watch

    def adopt(self, watch) -> None:
        """Report the compilations of ``watch`` (one already announced is not announced again)."""
        self.watch = watch
        holder = getattr(watch, "_holder", None)
        self.announced = bool(holder is not None and holder.announced)
        watch.on_start = self._compiling

    @property
    def compile_time(self) -> float:
        return self.watch.total() if self.watch is not None else 0.0

    def _compiling(self) -> None:
        if self.announced:
            return
        self.announced = True
        from ..logs import log

        log.info("%s", COMPILING)
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.set_description_str(COMPILING + " ...", refresh=True)
        else:
            import sys

            print(f"soilshock: {COMPILING} ...", file=sys.stderr, flush=True)

    def say(self, text: str) -> None:
        """A line on stderr above the bar (and in the log)."""
        from ..logs import log

        log.info("%s", text)
        if not self.enabled:
            return
        if self.bar is not None:
            from tqdm import tqdm

            tqdm.write(text)
        else:
            import sys

            print(text, file=sys.stderr, flush=True)

    # ---- the bar ----
    def _open(self, run) -> None:
        self.t_end = run.t_end
        self.t_prev = float(run.sim.t)
        if self.enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=run.t_end, initial=run.sim.t, bar_format="{percentage:3.0f}%|{bar}| {desc} "
                            "[{elapsed}]", dynamic_ncols=True, leave=True)

    def start(self, run) -> None:
        self._open(run)

    def resume(self, run, state) -> None:
        self._open(run)

    def stepping_begins(self, sim) -> None:
        self._w0, self._t0, self._c0 = time.perf_counter(), float(sim.t), self.compile_time

    def stepping_ends(self) -> None:
        if self._w0 is not None:
            self.stepping_compile = max(self.compile_time - self._c0, 0.0)

    def eta(self, t: float) -> float:
        """Seconds of wall time left at this pace, compilation not counted (NaN before a measure)."""
        if self._w0 is None:
            return math.nan
        spent = time.perf_counter() - self._w0 - (self.compile_time - self._c0)
        done = t - self._t0
        if not (done > 0 and spent > 0):
            return math.nan
        return max(self.t_end - t, 0.0) * spent / done

    def step(self, sim) -> None:
        self.update(sim, time.monotonic())

    def update(self, sim, now: float, force: bool = False) -> None:
        dt = float(sim.t) - self.t_prev
        self.t_prev = float(sim.t)
        if dt > 0:
            self.dt = dt
        if self.bar is None or (not force and now - self.last < PROGRESS_INTERVAL):
            return
        self.last = now
        self.bar.n = min(float(sim.t), self.t_end)
        dt_text = f", dt = {self.dt:.3g} s" if math.isfinite(self.dt) else ""
        eta = self.eta(float(sim.t))
        eta_text = f", ETA {_eta(eta)}" if math.isfinite(eta) and sim.t < self.t_end else ""
        self.bar.set_description_str(f"t = {format_time(sim.t)}, step {sim.step}{dt_text}{eta_text}", refresh=False)
        self.bar.refresh()

    def finish(self, run, end: RunEnd) -> None:
        self.update(run.sim, time.monotonic(), force=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


class Checkpoints(Tracker):
    """checkpoint.h5 every ``output.checkpoint_every_steps`` steps and/or ``_seconds`` of wall time.

    The controller writes the checkpoint (:meth:`Run.checkpoint`: the
    simulation and every tracker's ``state()``); it comes after the other
    trackers of a step, so their states include that step.
    """

    def __init__(self, every_steps: int = 0, every_seconds: float = 0.0):
        super().__init__()
        from ..io.checkpoint import CHECKPOINT_NAME

        self.patterns = (CHECKPOINT_NAME,)
        self.cadence = Cadence(steps=every_steps, seconds=every_seconds)
        self.run = None

    def start(self, run) -> None:
        self.run = run
        self.cadence.reset()

    def resume(self, run, state) -> None:
        self.start(run)

    def step(self, sim) -> None:
        if self.cadence and self.cadence.due(sim.step, time.monotonic()):
            self.run.checkpoint()
            self.cadence.reset()


# --------------------------------------------------------------------------
# snapshots
# --------------------------------------------------------------------------
def _due(times: list[float], done: int, t: float) -> bool:
    return done < len(times) and t >= times[done] * (1 - TIME_RTOL)


class ResultsSnapshots(Tracker):
    """results.h5 of a 1D run (io/hdf5.py): metadata, the resolved case, a snapshot at each snapshot time.

    The file is opened and closed for each write; its root ``status`` says
    running, completed, stopped, failed or interrupted (with the failure's
    step, time and cell).
    """

    name = "results"

    def __init__(self):
        super().__init__()
        from ..io.hdf5 import RESULTS_NAME

        self.patterns = (RESULTS_NAME,)
        self.done = 0          # snapshots 0 .. done-1 are written
        self.times: list[float] = []
        self.writer = None

    def meta(self, run) -> dict[str, Any]:
        sim, case, opts = run.sim, run.case, run.case.solver
        return {
            "soilshock_version": __version__, "created": run.created, "title": case.title,
            "scheme": opts.scheme, "predictor": opts.predictor if opts.scheme == "godunov" else "none",
            "geometry": getattr(sim, "geometry", "planar"), "cells": int(sim.cells),
            "cfl": float(getattr(sim, "cfl", math.nan)), "motion": opts.motion, "order": int(opts.order),
            "end_time": float(run.t_end), "end_time_units": "s", "problem": case.problem.type,
            "simulation": type(sim).__name__,
            "materials": [m.name for m in getattr(sim, "materials", [])], "run_id": run.run_id,
        }

    @staticmethod
    def gauges_meta(case) -> dict[str, Any] | None:
        from ..io.gauges import GAUGES_NAME

        gs = case.output.gauges
        if not gs:
            return None
        return {"csv": GAUGES_NAME, "names": [g.name for g in gs],
                "positions": np.array([g.position for g in gs], dtype=float), "positions_units": "m",
                "lagrangian": np.array([g.lagrangian for g in gs], dtype=bool),
                "every": int(case.output.gauge_every),
                "columns": "t [s], step, then per gauge NAME.x [m] (tracers only), NAME.rho [kg/m^3], "
                           "NAME.u [m/s], NAME.p [Pa], NAME.s [Pa], NAME.sigma [Pa]"}

    def _open(self, run) -> None:
        from ..io.hdf5 import ResultsWriter

        self.times = list(run.times)
        self.writer = ResultsWriter(run.out / self.patterns[0])
        self.paths = {"results": self.writer.path}

    def start(self, run) -> None:
        self._open(run)
        self.writer.create(case_text=run.case_text, meta=self.meta(run), planned_times=self.times,
                           gauges=self.gauges_meta(run.case))
        self.step(run.sim)  # a snapshot at t = 0 if one is asked for

    def verify(self, run, state) -> None:
        from ..io.checkpoint import CheckpointError
        from ..io.hdf5 import RESULTS_NAME, read_identity

        path = run.out / RESULTS_NAME
        if not path.is_file():
            raise CheckpointError(f"{path} is missing: a restart appends to the results of the interrupted run")
        try:
            run_id, case_text, snapshots = read_identity(path)
        except Exception as exc:
            raise CheckpointError(f"{path} cannot be read ({type(exc).__name__}: {exc}): the restart would "
                                  "append to a damaged file") from None
        if (run.run_id and run_id and run_id != run.run_id) or case_text != run.case_text:
            raise CheckpointError(f"the checkpoint is of another run than {path} (its case or its run differ): "
                                  "was it copied from another folder? Restart in the folder it was written in")
        done = int(state["snapshots_done"])
        if snapshots < done:
            raise CheckpointError(f"{path} holds {snapshots} snapshots, the checkpoint counts {done}: the "
                                  "results were changed after it was written")

    def resume(self, run, state) -> None:
        from ..io.hdf5 import now_iso

        self._open(run)
        self.done = int(state["snapshots_done"])
        self.writer.keep_snapshots(range(self.done))
        self.writer.drop_attrs("failure_")
        self.writer.set_attrs(status="running", message="", restarts=run.restarts,
                              last_restart=f"{now_iso()} from step {run.sim.step}, t = {run.sim.t!r} s")

    def stop_times(self, run) -> list[float]:
        return self.times[self.done:]

    def step(self, sim) -> None:
        from ..io.space import ensure_space, guard

        while _due(self.times, self.done, sim.t):
            need = 8 * 24 * int(sim.cells) + 64 * 1024  # the snapshot's arrays, and room for its metadata
            ensure_space(self.writer.path.parent, need, f"snapshot {self.done} of results.h5")
            with guard(self.writer.path.parent, f"snapshot {self.done} of results.h5"):
                self.writer.write_snapshot(sim, index=self.done, requested_time=self.times[self.done],
                                           profile=sim.profile(), geometry=getattr(sim, "geometry", "planar"))
            self.done += 1

    def state(self) -> dict:
        return {"snapshots_done": self.done}

    def failed(self, run, exc) -> None:
        self.writer.set_attrs(status="failed", message=str(exc), snapshots_written=self.done,
                              failure_step=getattr(exc, "step", run.sim.step),
                              failure_time=getattr(exc, "time", run.sim.t), failure_index=getattr(exc, "index", -1))

    def interrupted(self, run, exc) -> None:
        self.writer.set_attrs(status="interrupted", message=f"{type(exc).__name__}: {exc}",
                              snapshots_written=self.done, failure_step=run.sim.step, failure_time=run.sim.t)

    def finish(self, run, end: RunEnd) -> None:
        if end.completed:
            self.writer.set_attrs(status="completed", message="", snapshots_written=self.done,
                                  final_step=run.sim.step, wall_time=run.wall_time())
        else:
            self.writer.set_attrs(status="stopped", message=end.message, snapshots_written=self.done)

    @property
    def snapshot_times(self) -> list[float]:
        return self.times[: self.done]


class FieldsSnapshots(Tracker):
    """fields_NNNN.h5 + fields_NNNN.xmf of a 2D run (io/fields2d.py, ParaView).

    Written at t = 0, at each snapshot time, and of the last state when the
    run fails, stops at ``solver.max_steps`` or ends before its end time at the
    problem's own end (a rod come to rest); the attributes add the
    resolved case, title, version, problem type, predictor and index.
    """

    name = "fields"
    patterns = ("fields_*.h5", "fields_*.xmf")

    def __init__(self):
        super().__init__()
        self.written: list[float] = []   # times of fields_0000 ...
        self.done = 0                    # snapshot times reached
        self.times: list[float] = []
        self.run = None

    def _open(self, run) -> None:
        self.run = run
        self.times = list(run.times)

    def write(self, sim) -> None:
        from ..io.fields2d import write_fields2d

        k = len(self.written)
        run = self.run
        from ..io.space import ensure_space, guard

        what = f"the fields file {fields_name(k)}"
        ensure_space(run.out, 8 * 16 * int(sim.cells) + 64 * 1024, what)
        with guard(run.out, what):
            _, xmf = write_fields2d(sim, run.out / fields_name(k), attrs={
                "case": run.case_text, "title": run.case.title, "soilshock": __version__,
                "problem": run.case.problem.type, "predictor": sim.predictor, "snapshot": k,
                "run_id": run.run_id or ""})
        self.written.append(float(sim.t))
        self.paths.setdefault("fields", xmf)
        self.paths["last fields"] = xmf

    def start(self, run) -> None:
        self._open(run)
        self.write(run.sim)  # t = 0, always; a snapshot time at 0 is that one
        while _due(self.times, self.done, run.sim.t):
            self.done += 1

    def verify(self, run, state) -> None:
        import h5py

        from ..io.checkpoint import CheckpointError

        written = [float(t) for t in state["written"]]
        int(state["done"])
        for k in range(len(written)):
            path = run.out / fields_name(k)
            if not path.is_file():
                raise CheckpointError(f"{path} is missing: the checkpoint was written after it (a restart "
                                      "continues the fields files of the interrupted run)")
        if not written:
            return
        path = run.out / fields_name(0)
        try:
            with h5py.File(path, "r") as h:
                case_text = h.attrs.get("case", "")
                run_id = h.attrs.get("run_id", "")
            case_text = case_text.decode() if isinstance(case_text, bytes) else str(case_text)
            run_id = run_id.decode() if isinstance(run_id, bytes) else str(run_id)
        except Exception as exc:
            raise CheckpointError(f"{path} cannot be read ({type(exc).__name__}: {exc})") from None
        if (run.run_id and run_id and run_id != run.run_id) or case_text != run.case_text:
            raise CheckpointError(f"the checkpoint is of another run than {path} (its case or its run differ): "
                                  "was it copied from another folder? Restart in the folder it was written in")

    def resume(self, run, state) -> None:
        self._open(run)
        self.written = [float(t) for t in state["written"]]
        self.done = int(state["done"])
        for old in list(run.out.glob("fields_*.h5")) + list(run.out.glob("fields_*.xmf")):
            try:  # fields written after the checkpoint are written again
                k = int(old.stem.split("_")[1])
            except (IndexError, ValueError):
                continue
            if k >= len(self.written):
                old.unlink()
        if self.written:
            self.paths["fields"] = run.out / fields_name(0).replace(".h5", ".xmf")
            self.paths["last fields"] = run.out / fields_name(len(self.written) - 1).replace(".h5", ".xmf")

    def stop_times(self, run) -> list[float]:
        return self.times[self.done:]

    def step(self, sim) -> None:
        while _due(self.times, self.done, sim.t):
            self.write(sim)
            self.done += 1

    def state(self) -> dict:
        return {"written": list(self.written), "done": self.done}

    def failed(self, run, exc) -> None:
        from ..io.space import is_disk_full

        if not is_disk_full(exc):  # (no fields of the last state on a full disk)
            self.write(run.sim)

    def finish(self, run, end: RunEnd) -> None:
        # (the end time is a snapshot time; a run that ends before it keeps its last state too: a rod come
        # to rest, its crater)
        if end.reason in ("max_steps", "problem_end") and self.written[-1:] != [float(run.sim.t)]:
            self.write(run.sim)

    @property
    def snapshot_times(self) -> list[float]:
        return list(self.written)


# --------------------------------------------------------------------------
# gauges and histories
# --------------------------------------------------------------------------
class Gauges(Tracker):
    """gauges.csv (io/gauges.py): fixed gauges and tracers, a row every ``output.gauge_every`` steps.

    ``sampler``: :class:`soilshock.io.gauges.Sampler1D` or ``Sampler2D``.
    Rows are appended as they come and flushed to the file at once (a killed
    run keeps every row recorded); the free space of the disk is checked every
    FLUSH_INTERVAL seconds of wall time.
    """

    name = "gauges"

    def __init__(self, sampler):
        super().__init__()
        from ..io.gauges import FLUSH_INTERVAL, GAUGES_NAME

        self.patterns = (GAUGES_NAME,)
        self.sampler = sampler
        self.flush_cadence = Cadence(seconds=FLUSH_INTERVAL)
        self.recorder = None

    def _open(self, run) -> None:
        from ..io.gauges import Gauge, GaugeRecorder, units_line

        case = run.case
        header = {"title": case.title, "soilshock": __version__, "units": units_line(self.sampler),
                  "case": json.dumps(json.loads(run.case_text), separators=(",", ":"))}
        self.recorder = GaugeRecorder([Gauge.from_spec(g) for g in case.output.gauges], run.out / self.patterns[0],
                                      case.output.gauge_every, self.sampler, header=header)
        if self.recorder:
            self.paths = {"gauges": self.recorder.path}
        self.flush_cadence.reset()

    def start(self, run) -> None:
        self._open(run)
        self.recorder.start(run.sim)

    def verify(self, run, state) -> None:
        from ..io.checkpoint import CheckpointError
        from ..io.gauges import GAUGES_NAME

        if not run.case.output.gauges:
            return
        path = run.out / GAUGES_NAME
        offset = int(state["offset"])
        if not path.is_file() or path.stat().st_size < offset:
            size = path.stat().st_size if path.is_file() else None
            raise CheckpointError(f"{path} is {'missing' if size is None else f'shorter ({size} bytes)'} than at "
                                  f"the checkpoint ({offset} bytes): a restart cannot continue it")
        case_line = "# case: " + json.dumps(json.loads(run.case_text), separators=(",", ":"))
        with open(path, encoding="utf-8", errors="replace") as f:
            head = [f.readline().rstrip("\n") for _ in range(8)]
        if case_line not in head:
            raise CheckpointError(f"the checkpoint is of another run than {path} (its '# case:' line differs): "
                                  "was it copied from another folder? Restart in the folder it was written in")

    def resume(self, run, state) -> None:
        self._open(run)
        self.recorder.resume(state)

    def step(self, sim) -> None:
        rec = self.recorder
        if not rec:
            return
        rec.advect(sim)
        if rec.due(sim.step):
            rec.record(sim)
            # every row goes to the file at once (a kill keeps it); the free space checked now and then
            self.flush(check_space=self.flush_cadence.take(sim.step))

    def flush(self, check_space: bool = True) -> int:
        from ..io.space import ensure_space, guard

        rec = self.recorder
        if check_space:
            ensure_space(rec.path.parent, rec.pending(), "the rows of gauges.csv")
        with guard(rec.path.parent, "gauges.csv"):
            return rec.flush()

    def state(self) -> dict:
        return self.recorder.state()

    def failed(self, run, exc) -> None:
        try:
            self.recorder.flush()
        except OSError:  # a full disk: what was flushed before stays
            pass

    interrupted = failed

    def close(self) -> None:
        if self.recorder is not None:
            self.recorder.close()


class History(Tracker):
    """A history CSV (io/history.py): '#' lines saying what the run is, then one row per step.

    ``recorder`` is the problem's (e.g. the rod impact's forces, the grid's
    totals): ``file_name``, ``columns``, ``rows`` (a dict of lists, one per
    column, in order), ``record(sim)`` (appends a row), ``header()`` (the
    problem's '#' items), ``notes()`` and ``plot(path, title)``.  Rows are
    appended to the file as they come (``# status: running`` at the top) and
    flushed at once, so a killed run keeps them; when the run ends, stops, fails
    or is interrupted the file is written again whole, atomically, with its
    status.  The rows are also kept in memory and in the checkpoints: a
    restart writes the file as it was at the checkpoint and appends.
    """

    name = "history"

    def __init__(self, recorder):
        super().__init__()
        from ..io.gauges import FLUSH_INTERVAL

        self.recorder = recorder
        self.patterns = (recorder.file_name,)
        self.run = None
        self.file = None
        self.written = 0          # rows in the file
        self.flush_cadence = Cadence(seconds=FLUSH_INTERVAL)

    def header(self, status: str) -> dict:
        run, rec = self.run, self.recorder
        return {"title": run.case.title, "soilshock": __version__, "created": run.created, **rec.header(),
                "restarts": run.restarts, "case": json.dumps(json.loads(run.case_text), separators=(",", ":")),
                "status": status}

    def _append_open(self) -> None:
        """Write the file with the rows so far (status running) and keep it open to append."""
        from ..io.history import open_history

        rec = self.recorder
        self.file = open_history(self.run.out / rec.file_name, rec.columns, rec.rows, self.header("running"))
        self.written = len(next(iter(rec.rows.values()), []))
        self.paths["history"] = self.run.out / rec.file_name
        self.flush_cadence.reset()

    def start(self, run) -> None:
        self.run = run
        self._append_open()

    def resume(self, run, state) -> None:
        self.run = run
        n = len(next(iter(state.values()), []))
        for key, column in self.recorder.rows.items():
            # (a column the run's checkpoint was written without, by an older version: not a number)
            column[:] = [float(v) for v in state[key]] if key in state else [math.nan] * n
        self._append_open()

    def step(self, sim) -> None:
        from ..io.history import append_rows

        rec = self.recorder
        rec.record(sim)
        n = len(next(iter(rec.rows.values()), []))
        if self.file is not None and n > self.written:
            append_rows(self.file, rec.rows, self.written, n)
            self.written = n
            # every row goes to the file at once (a kill keeps it); the free space checked now and then
            self.flush(check_space=self.flush_cadence.take(sim.step))
        # the problem's own end of the run (optional ``run_over()`` of the recorder: why, or None)
        over = getattr(rec, "run_over", None)
        reason = over() if over is not None else None
        if reason:
            raise EndOfRun(reason)

    def flush(self, check_space: bool = True) -> None:
        from ..io.space import ensure_space, guard

        if self.file is not None:
            out = self.run.out
            if check_space:
                ensure_space(out, 0, f"the rows of {self.recorder.file_name}")
            with guard(out, self.recorder.file_name):
                self.file.flush()

    def state(self) -> dict:
        self.flush()
        return {k: list(v) for k, v in self.recorder.rows.items()}

    def _close_file(self) -> None:
        if self.file is not None:
            try:
                self.file.close()
            except OSError:
                pass
            self.file = None

    def write(self, status: str) -> Path:
        from ..io.history import write_history

        self._close_file()
        run, rec = self.run, self.recorder
        path = write_history(run.out / rec.file_name, rec.columns, rec.rows, self.header(status))
        self.paths["history"] = path
        return path

    def _ended_badly(self, status: str, exc) -> None:
        from ..io.space import is_disk_full

        if self.run is None:
            return
        if is_disk_full(exc):  # no room for a second copy: the appended rows stay, with a last line
            try:
                if self.file is not None:
                    text = str(exc).replace("\n", " ")
                    self.file.write(f"# status: {status}: {text}\n")
                    self.file.flush()
            except OSError:
                pass
            self._close_file()
            return
        self.write(status)

    def failed(self, run, exc) -> None:
        self._ended_badly("failed", exc)

    def interrupted(self, run, exc) -> None:
        self._ended_badly("interrupted", exc)

    def finish(self, run, end: RunEnd) -> None:
        self.write(end.status)
        self.notes = list(self.recorder.notes())

    def close(self) -> None:
        self._close_file()


class HistoryFigure(Tracker):
    """The figure of a :class:`History` (e.g. forces.png) when the run completes."""

    def __init__(self, history: History):
        super().__init__()
        self.history = history
        self.patterns = (self.figure_name,)

    @property
    def figure_name(self) -> str:
        return self.history.recorder.file_name.replace(".csv", ".png")

    def finish(self, run, end: RunEnd) -> None:
        rec = self.history.recorder
        if run.figure and end.completed and len(rec.rows["t"]) > 1:
            path = rec.plot(run.out / self.figure_name, run.case.title)
            if path is not None:
                self.paths["figure"] = path


# --------------------------------------------------------------------------
# the end of a 1D run
# --------------------------------------------------------------------------
def _scheme_label(case) -> str:
    return "godunov" if case.solver.scheme == "godunov" else case.solver.scheme


class ExactReference(Tracker):
    """The exact solution of a Riemann problem at the end: /reference/exact in results.h5, the L1 errors.

    ``errors`` are the mean absolute errors over the cells,
    sum |q - q_exact| dx / sum dx (u, sigma, p, rho); ``curves`` the exact
    profile on ``riemann.points`` points over the domain, for the figure.  A
    problem without a solution here gives a note, and the run stays good.
    """

    def __init__(self):
        super().__init__()
        self.curves: dict[str, Mapping[str, np.ndarray]] = {}

    def finish(self, run, end: RunEnd) -> None:
        if not end.completed:
            return
        from ..io.hdf5 import RESULTS_NAME, ResultsWriter
        from ..problems.riemann_problem import solve_case

        sim, case = run.sim, run.case
        try:
            prof = sim.profile()
            exact = solve_case(case, ("exact",), time=sim.t, points=prof["x"])["exact"].profile
            dx = np.diff(sim.rf)
            self.errors = {q: float(np.sum(np.abs(prof[q] - exact[q]) * dx) / np.sum(dx))
                           for q in ("u", "sigma", "p", "rho")}
            ResultsWriter(run.out / RESULTS_NAME).write_reference("exact", exact, time=sim.t, attrs={
                "description": "exact solution of the decay at the cell centres at the end time",
                **{f"l1_error_{q}": v for q, v in self.errors.items()}})
            if run.figure:
                a, b = case.problem.domain
                dense = np.linspace(min(a, sim.rf[0]), max(b, sim.rf[-1]), case.riemann.points)
                self.curves["exact"] = solve_case(case, ("exact",), time=sim.t, points=dense)["exact"].profile
        except Exception as exc:  # the run is good even if its reference is not available
            self.notes.append(f"no exact solution for comparison ({type(exc).__name__}: {exc})")


class ProfilesFigure(Tracker):
    """profiles.png: p, sigma, u at the end, with the curves of ``references`` (e.g. the exact solution)."""

    patterns = (FIGURE_NAME,)

    def __init__(self, *references: ExactReference):
        super().__init__()
        self.references = references

    def finish(self, run, end: RunEnd) -> None:
        if not (end.completed and run.figure):
            return
        from ..plot import plot_profiles

        sim = run.sim
        curves = {_scheme_label(run.case): sim.profile()}
        for ref in self.references:
            curves.update(ref.curves)
        self.paths["figure"] = plot_profiles(curves, run.out / FIGURE_NAME,
                                             title=f"{run.case.title} -- t = {format_time(sim.t)}")
