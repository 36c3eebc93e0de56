"""Running a 1D case: the simulation, its output plugins and checkpoints.

Pipeline::

    Case --simulation_from_case--> Simulation1D --run(stop_times, on_step)--> arrays
                                                      |
              every step: tracers advect, snapshot writer (at the snapshot times),
              gauge recorder (every output.gauge_every steps), progress bar (<= 10 Hz),
              checkpointer (every N steps / T seconds of wall time)

Outputs in the output folder (``docs/outputs.md``): ``results.h5`` (snapshots,
resolved case, metadata), ``gauges.csv``, ``checkpoint.h5``, ``profiles.png``.

>>> from soilshock.problems.table1 import default_case
>>> from soilshock.runner import run_case
>>> res = run_case(default_case(["solver.cells=200"]), "out", progress=False)  # doctest: +SKIP
>>> res.status, res.step, res.paths["results"]  # doctest: +SKIP
('completed', 146, PosixPath('out/results.h5'))

A run that goes bad raises :class:`~soilshock.errors.SimulationError`
(naming the cell, the step and the time) after marking ``results.h5`` as
failed; every snapshot written before stays readable.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from . import __version__
from .io.case import PROBLEM_TYPES_2D, Case, RiemannProblem, load_case
from .io.checkpoint import CHECKPOINT_NAME, CheckpointError, read_checkpoint, restore_simulation, write_checkpoint
from .io.gauges import GAUGES_NAME, Gauge, GaugeRecorder
from .io.hdf5 import RESULTS_NAME, ResultsWriter, case_json, now_iso, results_path
from .problems.setup1d import end_time, simulation_from_case
from .solver import SimulationError

__all__ = ["RunResult", "run_case", "restart", "snapshot_plan", "format_time", "FIGURE_NAME",
           "PROGRESS_INTERVAL"]

FIGURE_NAME = "profiles.png"
#: seconds between two updates of the progress bar
PROGRESS_INTERVAL = 0.1
#: seconds between two flushes of the gauges CSV
FLUSH_INTERVAL = 2.0
#: relative tolerance of "the run has reached a time" (as Simulation1D.run)
_TIME_RTOL = 1e-14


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


def snapshot_plan(case: Case, t_end: float | None = None) -> list[float]:
    """Sorted snapshot times: output.times, output.snapshots evenly spaced ones, and the end.

    Times closer than 1e-12 of the end time are merged (the earlier value is
    kept unless one of them is the end).  Raises ValueError for a time outside
    [0, end].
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
    snapshot_times: list[float]      # times of every snapshot in results.h5
    errors: dict[str, float] | None = None   # L1 error against the exact solution (Riemann problems)
    restarted_from: int | None = None        # step of the checkpoint this call started from
    notes: list[str] = field(default_factory=list)

    @property
    def cell_updates_per_second(self) -> float:
        return self.simulation.cells * self.steps / self.wall_time if self.wall_time > 0 else math.nan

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
        lines.append(f"  {state} t = {format_time(self.t)} (end {format_time(self.t_end)}), step {self.step}: "
                     f"{self.steps} steps in {self.wall_time:.3g} s (set-up {self.setup_time:.3g} s), "
                     f"{self.cell_updates_per_second:.3g} cell-updates/s")
        if self.errors:
            lines.append(f"  L1 error against the exact solution (mean |error| over the cells): "
                         f"u {self.errors['u']:.4g} m/s, sigma {self.errors['sigma'] * 1e-6:.4g} MPa")
        lines += [f"  note: {n}" for n in self.notes]
        files = []
        for key, p in self.paths.items():
            if key == "results":
                k = len(self.snapshot_times)
                files.append(f"{p} ({k} snapshot{'s' if k != 1 else ''})")
            else:
                files.append(str(p))
        lines.append("  wrote " + ", ".join(files))
        return "\n".join(lines)


# --------------------------------------------------------------------------
# plugins that are not files
# --------------------------------------------------------------------------
class _Progress:
    """tqdm bar of simulated time, updated at most every PROGRESS_INTERVAL seconds."""

    def __init__(self, t0: float, t_end: float, enabled: bool):
        self.t_end = t_end
        self.bar = None
        self.last = -math.inf
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=t_end, initial=t0, bar_format="{percentage:3.0f}%|{bar}| {desc} "
                            "[{elapsed}<{remaining}]", dynamic_ncols=True, leave=True)
        self.dt = math.nan

    def update(self, sim, dt: float, now: float, force: bool = False) -> None:
        if dt > 0:
            self.dt = dt
        if self.bar is None or (not force and now - self.last < PROGRESS_INTERVAL):
            return
        self.last = now
        self.bar.n = min(float(sim.t), self.t_end)
        dt_text = f", dt = {self.dt:.3g} s" if math.isfinite(self.dt) else ""
        self.bar.set_description_str(f"t = {format_time(sim.t)}, step {sim.step}{dt_text}", refresh=False)
        self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _limiting_cell(sim) -> tuple[int, float] | None:
    """The cell that sets the CFL step (index, centre), for messages; None if unknown."""
    try:
        from .materials.eos import pressure_c2
        from .materials.strength import longitudinal_speed2
        from .riemann import state as Q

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


# --------------------------------------------------------------------------
# one invocation (a fresh run or a restart)
# --------------------------------------------------------------------------
class _Run:
    def __init__(self, case: Case, out_dir: Path, sim, *, progress: bool, callbacks: Sequence[Callable]):
        self.case = case
        self.out = out_dir
        self.sim = sim
        self.case_text = case_json(case)
        self.t_end = end_time(case)
        self.times = snapshot_plan(case, self.t_end)
        self.next = 0  # snapshots 0 .. next-1 are written
        self.results = ResultsWriter(out_dir / RESULTS_NAME)
        self.gauges = GaugeRecorder([Gauge.from_spec(g) for g in case.output.gauges], out_dir / GAUGES_NAME,
                                    case.output.gauge_every)
        self.ckpt_path = out_dir / CHECKPOINT_NAME
        self.every_steps = case.output.checkpoint_every_steps
        self.every_seconds = case.output.checkpoint_every_seconds
        self.progress_enabled = progress
        self.callbacks = list(callbacks)
        self.wall_before = 0.0  # wall time of earlier invocations
        self.restarts = 0
        self.created = now_iso()
        self.notes: list[str] = []

    # ---- metadata ----
    def meta(self) -> dict[str, Any]:
        sim, opts = self.sim, self.case.solver
        return {
            "soilshock_version": __version__, "created": self.created, "title": self.case.title,
            "scheme": opts.scheme, "predictor": opts.predictor if opts.scheme == "godunov" else "none",
            "geometry": getattr(sim, "geometry", "planar"), "cells": int(sim.cells),
            "cfl": float(getattr(sim, "cfl", math.nan)), "motion": opts.motion, "order": int(opts.order),
            "end_time": float(self.t_end), "end_time_units": "s", "problem": self.case.problem.type,
            "simulation": type(sim).__name__,
            "materials": [m.name for m in getattr(sim, "materials", [])],
        }

    def gauges_meta(self) -> dict[str, Any] | None:
        gs = self.gauges.gauges
        if not gs:
            return None
        return {"csv": GAUGES_NAME, "names": [g.name for g in gs],
                "positions": np.array([g.position for g in gs], dtype=float), "positions_units": "m",
                "lagrangian": np.array([g.lagrangian for g in gs], dtype=bool),
                "every": int(self.gauges.every),
                "columns": "t [s], step, then per gauge NAME.x [m] (tracers only), NAME.rho [kg/m^3], "
                           "NAME.u [m/s], NAME.p [Pa], NAME.s [Pa], NAME.sigma [Pa]"}

    def bookkeeping(self, wall_now: float) -> dict[str, Any]:
        return {"planned_times": self.times, "snapshots_done": self.next, "t_end": self.t_end,
                "gauges": self.gauges.state(), "wall_time": self.wall_before + wall_now,
                "restarts": self.restarts, "created": self.created}

    # ---- fresh start / resume ----
    def start_fresh(self) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        for name in (CHECKPOINT_NAME, GAUGES_NAME, FIGURE_NAME):
            (self.out / name).unlink(missing_ok=True)
        self.results.create(case_text=self.case_text, meta=self.meta(), planned_times=self.times,
                            gauges=self.gauges_meta())
        self.gauges.start(self.sim)
        self._snapshots_due()

    def resume(self, book: dict[str, Any]) -> None:
        if [float(t) for t in book["planned_times"]] != self.times:
            raise CheckpointError("the checkpoint's snapshot times differ from the case's")
        self.next = int(book["snapshots_done"])
        self.wall_before = float(book.get("wall_time", 0.0))
        self.restarts = int(book.get("restarts", 0)) + 1
        self.created = str(book.get("created", self.created))
        try:
            results_path(self.results.path)
        except FileNotFoundError:
            raise FileNotFoundError(f"{self.results.path} is missing: a restart appends to the results "
                                    "of the interrupted run") from None
        self.results.keep_snapshots(range(self.next))
        self.results.drop_attrs("failure_")
        self.results.set_attrs(status="running", message="", restarts=self.restarts,
                               last_restart=f"{now_iso()} from step {self.sim.step}, t = {self.sim.t!r} s")
        self.gauges.resume(book["gauges"])

    # ---- plugins ----
    def _snapshots_due(self) -> None:
        sim = self.sim
        while self.next < len(self.times) and sim.t >= self.times[self.next] * (1 - _TIME_RTOL):
            self.results.write_snapshot(sim, index=self.next, requested_time=self.times[self.next],
                                        profile=sim.profile(), geometry=getattr(sim, "geometry", "planar"))
            self.next += 1
            self.gauges.flush()

    def checkpoint(self, wall_now: float, complete: bool = False) -> Path:
        return write_checkpoint(self.ckpt_path, self.sim, case_text=self.case_text,
                                bookkeeping=self.bookkeeping(wall_now), complete=complete, version=__version__)

    # ---- the loop ----
    def execute(self, stop_after_steps: int | None) -> tuple[float, int]:
        sim = self.sim
        limit = self.case.solver.max_steps
        if stop_after_steps is not None:
            limit = min(limit, sim.step + int(stop_after_steps))
        step0 = sim.step
        progress = _Progress(sim.t, self.t_end, self.progress_enabled)
        gauges, every_steps, every_seconds = self.gauges, self.every_steps, self.every_seconds
        callbacks = self.callbacks
        w0 = time.perf_counter()
        clock = {"ckpt": time.monotonic(), "flush": time.monotonic(), "t": sim.t}

        def on_step(s):
            dt = s.t - clock["t"]
            clock["t"] = s.t
            gauges.advect(s)
            if self.next < len(self.times) and s.t >= self.times[self.next] * (1 - _TIME_RTOL):
                self._snapshots_due()
            if gauges.due(s.step):
                gauges.record(s)
            now = time.monotonic()
            progress.update(s, dt, now)
            if now - clock["flush"] >= FLUSH_INTERVAL:
                gauges.flush()
                clock["flush"] = now
            if (every_steps and s.step % every_steps == 0) or \
                    (every_seconds and now - clock["ckpt"] >= every_seconds):
                self.checkpoint(time.perf_counter() - w0)
                clock["ckpt"] = time.monotonic()
            for cb in callbacks:
                cb(s)

        pending = self.times[self.next:]
        try:
            if sim.step < limit:
                sim.run(self.t_end, stop_times=pending, on_step=on_step, max_steps=limit)
            progress.update(sim, 0.0, time.monotonic(), force=True)
        except SimulationError as exc:
            exc = self._explain(exc)
            self._stopped_by_error("failed", str(exc), step=exc.step, time=exc.time, index=exc.index)
            raise exc from None
        except BaseException as exc:
            self._stopped_by_error("interrupted", f"{type(exc).__name__}: {exc}", step=sim.step, time=sim.t)
            raise
        finally:
            progress.close()
            gauges.close()
        return time.perf_counter() - w0, sim.step - step0

    def _explain(self, exc: SimulationError) -> SimulationError:
        if exc.index >= 0:
            return exc
        where = _limiting_cell(self.sim)
        if where is None:
            return exc
        cell, r = where
        return SimulationError(f"{exc}; the step is limited by cell {cell} (r = {r:.6g} m)",
                               step=exc.step, time=exc.time, index=cell)

    def _stopped_by_error(self, status: str, message: str, **where) -> None:
        try:
            self.gauges.flush()
            self.results.set_attrs(status=status, message=message, snapshots_written=self.next,
                                   **{f"failure_{k}": v for k, v in where.items()})
        except Exception:  # keep the original error
            pass

    def finish(self, wall: float, steps: int, setup: float, figure: bool, restarted_from) -> RunResult:
        sim = self.sim
        completed = sim.t >= self.t_end * (1 - _TIME_RTOL)
        paths: dict[str, Path] = {"results": self.results.path}
        if self.gauges:
            paths["gauges"] = self.gauges.path
        errors = None
        if completed:
            errors = self._reference(figure, paths)
            if self.every_steps or self.every_seconds or self.ckpt_path.exists():
                paths["checkpoint"] = self.checkpoint(wall, complete=True)
            self.results.set_attrs(status="completed", message="", snapshots_written=self.next, final_step=sim.step,
                                   wall_time=self.wall_before + wall)
        else:
            paths["checkpoint"] = self.checkpoint(wall)
            msg = f"stopped at step {sim.step}, t = {sim.t!r} s, before the end {self.t_end!r} s: "
            if sim.step >= self.case.solver.max_steps:
                msg += (f"solver.max_steps = {self.case.solver.max_steps} reached (a restart would stop "
                        "again: run the case with a larger solver.max_steps)")
            else:
                msg += "stop requested; continue with `soilshock restart`"
            self.notes.append(msg)
            self.results.set_attrs(status="stopped", message=msg, snapshots_written=self.next)
        return RunResult(case=self.case, simulation=sim, out_dir=self.out, paths=paths,
                         status="completed" if completed else "stopped", t=float(sim.t), t_end=self.t_end,
                         step=int(sim.step), steps=steps, wall_time=wall, setup_time=setup,
                         snapshot_times=self.times[: self.next], errors=errors, restarted_from=restarted_from,
                         notes=self.notes)

    def _reference(self, figure: bool, paths: dict[str, Path]) -> dict[str, float] | None:
        """Exact solution at the end (Riemann problems): L1 errors, /reference/exact, the figure."""
        from .plot import plot_profiles

        sim, case = self.sim, self.case
        prof = sim.profile()
        curves = {"godunov" if case.solver.scheme == "godunov" else case.solver.scheme: prof}
        errors = None
        if isinstance(case.problem, RiemannProblem):
            try:
                from .problems.riemann_problem import solve_case

                exact = solve_case(case, ("exact",), time=sim.t, points=prof["x"])["exact"].profile
                dx = np.diff(sim.rf)
                errors = {q: float(np.sum(np.abs(prof[q] - exact[q]) * dx) / np.sum(dx))
                          for q in ("u", "sigma", "p", "rho")}
                self.results.write_reference("exact", exact, time=sim.t, attrs={
                    "description": "exact solution of the decay at the cell centres at the end time",
                    **{f"l1_error_{q}": v for q, v in errors.items()}})
                if figure:
                    a, b = case.problem.domain
                    dense = np.linspace(min(a, sim.rf[0]), max(b, sim.rf[-1]), case.riemann.points)
                    curves["exact"] = solve_case(case, ("exact",), time=sim.t, points=dense)["exact"].profile
            except Exception as exc:  # the run is good even if its reference is not available
                self.notes.append(f"no exact solution for comparison ({type(exc).__name__}: {exc})")
        if figure:
            paths["figure"] = plot_profiles(curves, self.out / FIGURE_NAME,
                                            title=f"{case.title} -- t = {format_time(sim.t)}")
        return errors


# --------------------------------------------------------------------------
# the API
# --------------------------------------------------------------------------
def run_case(case: Case, out_dir: str | Path, *, progress: bool = True, stop_after_steps: int | None = None,
             figure: bool = True, simulation=None, callbacks: Sequence[Callable] = ()) -> RunResult:
    """Run a case from its start, writing its outputs into ``out_dir``.

    1D problems here; a 2D one (``rod_impact``, ``grid2d``) by :mod:`soilshock.runner2d`.

    Parameters
    ----------
    case
        A validated case (:func:`soilshock.io.case.load_case`).
    out_dir
        Output folder (created); results.h5, gauges.csv, checkpoint.h5 and
        profiles.png of an earlier run there are replaced.
    progress
        Show a tqdm progress bar (stderr).
    stop_after_steps
        Stop after this many steps and write a checkpoint (continue with
        :func:`restart`).
    figure
        Draw ``profiles.png`` at the end (against the exact solution for a
        Riemann problem).
    simulation
        A simulation already built from ``case`` (at t = 0) to use instead of
        ``simulation_from_case(case)``.
    callbacks
        Functions ``f(sim)`` called after every step, after the outputs.

    Raises
    ------
    SimulationError
        The run went bad (the message names the cell, the step and the time);
        results.h5 is marked ``status = "failed"`` and stays readable.
    ValueError
        Input that passed validation but cannot be run (e.g. a snapshot time
        after the end).
    """
    if case.problem.type in PROBLEM_TYPES_2D:
        from .runner2d import run_case_2d

        if simulation is not None or callbacks:
            raise ValueError("a 2D run builds its own simulation and takes no callbacks")
        return run_case_2d(case, out_dir, progress=progress, figure=figure, stop_after_steps=stop_after_steps)
    out = Path(out_dir)
    t0 = time.perf_counter()
    sim = simulation_from_case(case) if simulation is None else simulation
    if sim.step != 0 or sim.t != 0:
        raise ValueError("run_case needs a simulation at its start (t = 0, step 0); continue with restart()")
    run = _Run(case, out, sim, progress=progress, callbacks=callbacks)
    run.start_fresh()
    setup = time.perf_counter() - t0
    wall, steps = run.execute(stop_after_steps)
    return run.finish(wall, steps, setup, figure, None)


def restart(out_dir: str | Path, *, progress: bool = True, stop_after_steps: int | None = None,
            figure: bool = True, callbacks: Sequence[Callable] = ()) -> RunResult:
    """Continue the run of ``out_dir`` from its checkpoint.

    The case is the one stored in the checkpoint; every array is restored, so
    the result is bit-identical to an uninterrupted run.  Snapshots and gauge
    rows written after the checkpoint are dropped, then written again.
    """
    out = Path(out_dir)
    if out.suffix == ".h5" and out.is_file():
        out = out.parent
    t0 = time.perf_counter()
    ckpt = read_checkpoint(out)
    if ckpt.bookkeeping.get("kind") in PROBLEM_TYPES_2D:
        from .runner2d import restart_2d

        if callbacks:
            raise ValueError("a 2D run takes no callbacks")
        return restart_2d(ckpt, out, progress=progress, figure=figure, stop_after_steps=stop_after_steps)
    case = load_case(ckpt.case_dict)
    sim = simulation_from_case(case)
    restore_simulation(sim, ckpt)
    run = _Run(case, out, sim, progress=progress, callbacks=callbacks)
    if ckpt.complete:
        run.next = int(ckpt.bookkeeping["snapshots_done"])
        run.notes.append(f"the run was already complete (t = {sim.t!r} s, step {sim.step}); nothing done")
        return RunResult(case=case, simulation=sim, out_dir=out, paths={"checkpoint": ckpt.path},
                         status="completed", t=float(sim.t), t_end=run.t_end, step=int(sim.step), steps=0,
                         wall_time=0.0, setup_time=time.perf_counter() - t0,
                         snapshot_times=run.times[: run.next], restarted_from=int(sim.step), notes=run.notes)
    run.resume(ckpt.bookkeeping)
    setup = time.perf_counter() - t0
    step0 = sim.step
    wall, steps = run.execute(stop_after_steps)
    return run.finish(wall, steps, setup, figure, step0)
