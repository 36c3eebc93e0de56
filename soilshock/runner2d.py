"""Running a 2D case (problem types ``rod_impact`` and ``grid2d``): fields snapshots and histories.

Pipeline::

    Case --setup--> Simulation2D --run(snapshot times, on_step)--> every step: a history row, progress bar;
                                                                   at each snapshot time: fields_NNNN.h5 + .xmf

Outputs in the output folder (``docs/outputs.md``): the history CSV --
``forces.csv`` for a rod impact (time, the contact force on the rod's end,
the force across the rod's section, the penetration), ``history.csv`` for a
grid (time, the totals of mass and momentum, the force on each side) -- and
``fields_NNNN.h5`` with ``fields_NNNN.xmf`` for ParaView at every snapshot
time (the resolved case embedded as JSON), and a figure of the history.

A run that goes bad (for a rod impact without the slide line, the grid folds
at the rod's edge after about four cells of penetration: docs/models.md,
section 15) ends with a :class:`~soilshock.errors.SimulationError`
naming the cell, the step and the time, after writing the history recorded
so far and the fields of the last state.  Checkpoints (``checkpoint.h5``,
every ``output.checkpoint_every_steps`` or ``_seconds``, and at
``--stop-after``) hold the whole simulation and the history; ``soilshock
restart`` continues bit for bit.
"""

from __future__ import annotations

import csv
import json
import math
import time
from pathlib import Path

import numpy as np

from . import __version__
from .io.case import Case
from .io.checkpoint import CHECKPOINT_NAME, CheckpointError, restore_simulation, write_checkpoint
from .io.fields2d import write_fields2d
from .io.history import FORCES_NAME, HISTORY_NAME, HISTORY_NAMES, read_history, write_history
from .io.hdf5 import case_json, now_iso
from .problems.rod_impact import (ForceHistory, RodImpact, force_recorder, rod_impact_from_case,
                                  rod_impact_simulation)
from .problems.setup2d import grid2d_simulation
from .solver import godunov2d as G2
from .problems.setup1d import end_time
from .runner import RunResult, _Progress, format_time, snapshot_plan
from .solver import SimulationError

FORCE_COLUMNS = ("t [s]", "contact force [N]", "section force [N]", "penetration [m]")


def fields_name(k: int) -> str:
    return f"fields_{k:04d}.h5"


class _RodHistory:
    """forces.csv of a rod impact: the contact and section forces and the penetration."""

    name = FORCES_NAME
    columns = FORCE_COLUMNS

    def __init__(self, problem: RodImpact, sim):
        self.problem = problem
        self.hist = ForceHistory(simulation=sim)
        self.record = force_recorder(problem, self.hist)

    @property
    def rows(self) -> dict[str, list]:
        h = self.hist
        return {"t": h.t, "contact": h.contact, "section": h.section, "penetration": h.penetration}

    def header(self) -> dict:
        pb = self.problem
        return {"velocity [m/s]": pb.velocity, "predictor": pb.predictor, "cell [m]": pb.cell,
                "section [m from the rod's end]": pb.section_distance}

    def notes(self) -> list[str]:
        h = self.hist
        if not h.contact:
            return []
        k = max(range(len(h.contact)), key=lambda i: h.contact[i])
        return [f"contact force: first {h.contact[0] / 1e3:.4g} kN, largest {h.contact[k] / 1e3:.4g} kN at "
                f"{format_time(h.t[k])}, last {h.contact[-1] / 1e3:.4g} kN; penetration "
                f"{h.penetration[-1] * 1e3:.3g} mm"]

    def plot(self, path: Path, title: str) -> Path:
        return plot_forces(path, self.hist, title, self.problem.section_distance * 1e3)


GRID_COLUMNS = ("t [s]", "mass [kg]", "momentum x [kg m/s]", "momentum y [kg m/s]", "force left [N]",
                "force right [N]", "force bottom [N]", "force top [N]")


class _GridHistory:
    """history.csv of a grid2d run: totals of mass and momentum, and the force of the medium on each side.

    A side's force is the integral of -Sigma over its faces that hold material (compression positive);
    in the axisymmetric geometry the totals and forces are over the whole circle (2 pi per radian).
    """

    name = HISTORY_NAME
    columns = GRID_COLUMNS
    keys = ("t", "mass", "momentum_x", "momentum_y", "force_left", "force_right", "force_bottom", "force_top")

    def __init__(self, sim):
        self.sim = sim
        self.rows = {k: [] for k in self.keys}
        self.scale = 2.0 * math.pi if sim.nu == 1 else 1.0

    def record(self, s) -> None:
        m, px, py = s.totals()
        faces = ((s.FI[0], s.CI[0]), (s.FI[-1], s.CI[-1]), (s.FJ[:, 0], s.CJ[:, 0]), (s.FJ[:, -1], s.CJ[:, -1]))
        forces = [float(np.sum(-F[:, G2.F_SIGMA] * F[:, G2.F_AREA] * (C >= 0))) for F, C in faces]
        for k, v in zip(self.keys, [s.t, m, px, py] + forces):
            self.rows[k].append(float(v) * (1.0 if k == "t" else self.scale))

    def header(self) -> dict:
        return {"geometry": self.sim.geometry, "predictor": self.sim.predictor}

    def notes(self) -> list[str]:
        r = self.rows
        if not r["t"]:
            return []
        return [f"mass {r['mass'][0]:.6g} kg at the start, {r['mass'][-1]:.6g} kg at the end"]

    def plot(self, path: Path, title: str) -> Path | None:
        from .plot import plot_force_histories

        r = self.rows
        curves = [(f"force on the {side} side", r[f"force_{side}"], {}) for side in ("left", "right", "bottom", "top")
                  if any(v != 0.0 for v in r[f"force_{side}"])]
        return plot_force_histories(path, r["t"], curves, title)


def read_forces(path: str | Path) -> dict[str, list[float]]:
    """The columns of a rod impact's forces.csv by short name (t, contact, section, penetration)."""
    cols = read_history(path)
    return dict(zip(("t", "contact", "section", "penetration"), (cols[c] for c in FORCE_COLUMNS)))


def plot_forces(path: Path, hist: ForceHistory, title: str, section_mm: float) -> Path:
    from .plot import plot_force_histories

    return plot_force_histories(path, hist.t, [("contact, rod's end", hist.contact, {"color": "k", "ls": "-"}),
                                               (f"section {section_mm:g} mm up the rod", hist.section,
                                                {"color": "k", "ls": "-."})], title)


GAUGE2D_QUANTITIES = {"rho": "kg/m^3", "u_x": "m/s", "u_y": "m/s", "p": "Pa", "sigma_xx": "Pa",
                      "sigma_yy": "Pa", "sigma_xy": "Pa"}


def _inside_quad(xs, ys, x, y) -> bool:
    """Point (x, y) in the convex quadrilateral of nodes (xs, ys) taken counter-clockwise (edges included)."""
    for k in range(4):
        k1 = (k + 1) % 4
        if (xs[k1] - xs[k]) * (y - ys[k]) - (ys[k1] - ys[k]) * (x - xs[k]) < -1e-14 * (abs(x) + abs(y) + 1.0):
            return False
    return True


def locate_cell_2d(sim, x: float, y: float) -> tuple[int, int] | None:
    """The cell of the grid that holds (x, y): nearest centre, then the containing one among it and its
    neighbours; None outside the grid."""
    xc, yc = sim.centres()
    k = int(np.argmin((xc - x) ** 2 + (yc - y) ** 2))
    i0, j0 = np.unravel_index(k, xc.shape)
    nx, ny = xc.shape
    X, Y = sim.X, sim.Y
    for i in range(max(0, i0 - 1), min(nx, i0 + 2)):
        for j in range(max(0, j0 - 1), min(ny, j0 + 2)):
            xs = (X[i, j], X[i + 1, j], X[i + 1, j + 1], X[i, j + 1])
            ys = (Y[i, j], Y[i + 1, j], Y[i + 1, j + 1], Y[i, j + 1])
            if _inside_quad(xs, ys, x, y):
                return int(i), int(j)
    return None


class _Gauges2D:
    """gauges.csv of a 2D run: the state of the cell holding each gauge (fixed, or a tracer that moves
    with its cell's velocity), every output.gauge_every steps and at step 0; NaN in void or outside."""

    name = "gauges.csv"

    def __init__(self, specs, every: int):
        self.specs = [(g.name, float(g.position), float(g.y), bool(g.lagrangian)) for g in specs]
        self.every = every
        self.points = [(x, y) for _, x, y, _ in self.specs]
        self.columns = ["t", "step"]
        for name, _, _, lag in self.specs:
            self.columns += ([f"{name}.x", f"{name}.y"] if lag else []) + [f"{name}.{q}" for q in GAUGE2D_QUANTITIES]
        self.rows: list[list[float]] = []

    def _values(self, sim, x, y) -> list[float]:
        cell = locate_cell_2d(sim, x, y)
        if cell is None or sim.mid[cell] < 0:
            return [float("nan")] * len(GAUGE2D_QUANTITIES)
        w = sim.W[cell]
        p = sim.aux[cell][G2.AUX_P]
        return [w[G2.RHO], w[G2.UX], w[G2.UY], p, w[G2.SXX] - p, w[G2.SYY] - p, w[G2.SXY]]

    def record(self, sim, dt: float) -> None:
        for k, (name, _, _, lag) in enumerate(self.specs):  # tracers move with their cell
            if lag and dt > 0.0:
                x, y = self.points[k]
                cell = locate_cell_2d(sim, x, y)
                if cell is not None and sim.mid[cell] >= 0:
                    self.points[k] = (x + dt * sim.W[cell][G2.UX], y + dt * sim.W[cell][G2.UY])
        if sim.step % self.every != 0:
            return
        row = [float(sim.t), float(sim.step)]
        for k, (_, _, _, lag) in enumerate(self.specs):
            x, y = self.points[k]
            row += ([x, y] if lag else []) + [float(v) for v in self._values(sim, x, y)]
        self.rows.append(row)

    def write(self, path: Path) -> Path:
        tmp = path.with_suffix(".csv.tmp")
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.columns)
            for row in self.rows:
                w.writerow([int(v) if c == "step" else repr(float(v)) for c, v in zip(self.columns, row)])
        tmp.replace(path)
        return path

    def state(self) -> dict:
        return {"rows": self.rows, "points": self.points}

    def resume(self, book: dict) -> None:
        self.rows = [[float(v) for v in r] for r in book["rows"]]
        self.points = [(float(a), float(b)) for a, b in book["points"]]


class _Run2D:
    """One 2D run (fresh or restarted): its simulation, history and output plugins."""

    def __init__(self, case: Case, out: Path, progress: bool):
        self.case = case
        self.out = out
        self.kind = case.problem.type
        if self.kind == "rod_impact":
            problem = rod_impact_from_case(case)
            self.sim = rod_impact_simulation(problem)
            self.history = _RodHistory(problem, self.sim)
        else:
            self.sim = grid2d_simulation(case)
            self.history = _GridHistory(self.sim)
        self.gauges = _Gauges2D(case.output.gauges, case.output.gauge_every) if case.output.gauges else None
        self.t_end = end_time(case)
        self.times = snapshot_plan(case, self.t_end)
        self.resolved = case_json(case)
        self.progress = progress
        self.written: list[float] = []   # times of the fields snapshots fields_0000 ...
        self.paths: dict[str, Path] = {}
        self.wall_before = 0.0
        self.restarts = 0
        self.created = now_iso()

    # ---- outputs ----
    def header(self, status: str) -> dict:
        return {"title": self.case.title, "soilshock": __version__, "created": self.created,
                **self.history.header(), "restarts": self.restarts,
                "case": json.dumps(json.loads(self.resolved), separators=(",", ":")), "status": status}

    def write_history(self, status: str) -> Path:
        h = self.history
        path = write_history(self.out / h.name, h.columns, h.rows, self.header(status))
        self.paths["history"] = path
        if self.gauges is not None:
            self.paths["gauges"] = self.gauges.write(self.out / self.gauges.name)
        return path

    def snapshot(self, s) -> None:
        k = len(self.written)
        _, xmf = write_fields2d(s, self.out / fields_name(k), attrs={
            "case": self.resolved, "title": self.case.title, "soilshock": __version__, "problem": self.kind,
            "predictor": self.sim.predictor, "snapshot": k})
        self.written.append(float(s.t))
        self.paths.setdefault("fields", xmf)
        self.paths["last fields"] = xmf

    def bookkeeping(self, wall_now: float) -> dict:
        return {"kind": self.kind, "planned_times": self.times, "snapshots": self.written, "t_end": self.t_end,
                "history": {k: list(v) for k, v in self.history.rows.items()},
                "gauges": self.gauges.state() if self.gauges is not None else None,
                "wall_time": self.wall_before + wall_now, "restarts": self.restarts, "created": self.created}

    def checkpoint(self, wall_now: float, complete: bool = False) -> Path:
        path = write_checkpoint(self.out / CHECKPOINT_NAME, self.sim, case_text=self.resolved,
                                bookkeeping=self.bookkeeping(wall_now), complete=complete, version=__version__)
        self.paths["checkpoint"] = path
        return path

    def resume(self, ckpt) -> None:
        book = ckpt.bookkeeping
        if book.get("kind") != self.kind:
            raise CheckpointError(f"{ckpt.path} is not the checkpoint of a {self.kind} run")
        if [float(t) for t in book["planned_times"]] != self.times:
            raise CheckpointError("the checkpoint's snapshot times differ from the case's")
        restore_simulation(self.sim, ckpt)
        for key, column in self.history.rows.items():
            column[:] = [float(v) for v in book["history"][key]]
        if self.gauges is not None:
            self.gauges.resume(book["gauges"])
        self.written = [float(t) for t in book["snapshots"]]
        self.wall_before = float(book.get("wall_time", 0.0))
        self.restarts = int(book.get("restarts", 0)) + 1
        self.created = str(book.get("created", self.created))
        for old in self.out.glob("fields_*.*"):  # fields written after the checkpoint are written again
            try:
                k = int(old.stem.split("_")[1])
            except (IndexError, ValueError):
                continue
            if k >= len(self.written):
                old.unlink()
        if self.written:
            self.paths["fields"] = self.out / fields_name(0).replace(".h5", ".xmf")
            self.paths["last fields"] = self.out / fields_name(len(self.written) - 1).replace(".h5", ".xmf")

    # ---- the loop ----
    def execute(self, stop_after_steps: int | None, figure: bool) -> tuple[str, float, int, list[str]]:
        sim, case = self.sim, self.case
        limit = case.solver.max_steps
        if stop_after_steps is not None:
            limit = min(limit, sim.step + int(stop_after_steps))
        every_steps = case.output.checkpoint_every_steps
        every_seconds = case.output.checkpoint_every_seconds
        bar = _Progress(sim.t, self.t_end, self.progress)
        step0 = sim.step
        w0 = time.perf_counter()
        clock = {"ckpt": time.monotonic(), "t": sim.t}

        def on_step(s) -> None:
            self.history.record(s)
            dt = s.t - clock["t"]
            clock["t"] = s.t
            if self.gauges is not None:
                self.gauges.record(s, dt)
            now = time.monotonic()
            bar.update(s, dt, now)
            if (every_steps and s.step % every_steps == 0) or (every_seconds and now - clock["ckpt"] >= every_seconds):
                self.checkpoint(time.perf_counter() - w0)
                clock["ckpt"] = time.monotonic()

        pending = [t for t in self.times if t > sim.t]  # (one landed on was written when it was)
        notes: list[str] = []
        try:
            if sim.step < limit:
                sim.run(self.t_end, stop_times=pending, on_step=on_step, on_stop_time=self.snapshot, max_steps=limit)
        except SimulationError:
            bar.close()
            self.snapshot(sim)
            self.write_history("failed")
            raise
        except BaseException:  # interrupted (Ctrl-C): what was recorded stays readable
            bar.close()
            self.write_history("interrupted")
            raise
        finally:
            bar.close()
        wall = time.perf_counter() - w0
        done = sim.t >= self.t_end * (1 - 1e-12)
        if done:
            status = "completed"
        elif stop_after_steps is not None and sim.step >= limit:
            status = "stopped"
            notes.append(f"stopped after {sim.step - step0} steps as asked; continue with soilshock restart "
                         f"{self.out}")
        else:
            status = "stopped"
            notes.append(f"stopped after solver.max_steps = {case.solver.max_steps} steps")
        if status == "stopped" or every_steps or every_seconds or (self.out / CHECKPOINT_NAME).exists():
            self.checkpoint(wall, complete=done)
        if status == "stopped" and not (stop_after_steps is not None and sim.step >= limit):
            self.snapshot(sim)
        self.write_history(status)
        if figure and done and len(self.history.rows["t"]) > 1:
            self.paths["figure"] = self.history.plot(self.out / self.history.name.replace(".csv", ".png"),
                                                     case.title)
        notes += self.history.notes()
        return status, wall, sim.step - step0, notes

    def result(self, status, wall, steps, setup, notes, restarted_from=None) -> RunResult:
        return RunResult(case=self.case, simulation=self.sim, out_dir=self.out, paths=self.paths, status=status,
                         t=float(self.sim.t), t_end=self.t_end, step=int(self.sim.step), steps=steps, wall_time=wall,
                         setup_time=setup, snapshot_times=list(self.written), restarted_from=restarted_from,
                         notes=notes)


def run_case_2d(case: Case, out_dir: str | Path, *, progress: bool = True, figure: bool = True,
                stop_after_steps: int | None = None) -> RunResult:
    """Run a 2D case (``rod_impact`` or ``grid2d``) from its start, writing its outputs into ``out_dir``.

    ``stop_after_steps``: stop after that many steps and write a checkpoint
    (continue with :func:`restart_2d`).  Raises SimulationError when the run
    goes bad, after writing what was recorded (the history with ``status:
    failed`` and the fields of the last state).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for old in (list(out.glob("fields_*.h5")) + list(out.glob("fields_*.xmf"))
                + [out / CHECKPOINT_NAME, out / _Gauges2D.name] + [out / n for n in HISTORY_NAMES]):
        old.unlink(missing_ok=True)
    t0 = time.perf_counter()
    run = _Run2D(case, out, progress)
    run.snapshot(run.sim)  # t = 0
    if run.gauges is not None:
        run.gauges.record(run.sim, 0.0)
    setup = time.perf_counter() - t0
    status, wall, steps, notes = run.execute(stop_after_steps, figure)
    return run.result(status, wall, steps, setup, notes)


def restart_2d(ckpt, out_dir: str | Path, *, progress: bool = True, figure: bool = True,
               stop_after_steps: int | None = None) -> RunResult:
    """Continue a 2D run from its checkpoint (read by the caller): bit for bit the uninterrupted run."""
    from .io.case import load_case

    out = Path(out_dir)
    t0 = time.perf_counter()
    run = _Run2D(load_case(ckpt.case_dict), out, progress)
    run.resume(ckpt)
    step0 = run.sim.step
    if ckpt.complete:
        note = f"the run was already complete (t = {run.sim.t!r} s, step {run.sim.step}); nothing done"
        return run.result("completed", 0.0, 0, time.perf_counter() - t0, [note], restarted_from=step0)
    setup = time.perf_counter() - t0
    status, wall, steps, notes = run.execute(stop_after_steps, figure)
    return run.result(status, wall, steps, setup, notes, restarted_from=step0)



__all__ = ["FORCES_NAME", "FORCE_COLUMNS", "GAUGE2D_QUANTITIES", "GRID_COLUMNS", "HISTORY_NAME", "HISTORY_NAMES",
           "fields_name", "locate_cell_2d", "read_forces", "read_history", "restart_2d", "run_case_2d",
           "write_history"]
