"""Running a 2D case (problem type ``rod_impact``): fields snapshots and force histories.

Pipeline::

    Case --rod_impact_from_case--> RodImpact --rod_impact_simulation--> Simulation2D
         --run(snapshot times, on_step)--> every step: forces appended, progress bar;
                                           at each snapshot time: fields_NNNN.h5 + .xmf

Outputs in the output folder (``docs/outputs.md``): ``forces.csv`` (time, the
contact force on the rod's end, the force across the rod's section, the
penetration), ``fields_NNNN.h5`` with ``fields_NNNN.xmf`` for ParaView at
every snapshot time (the resolved case embedded as JSON), ``forces.png``.

A run that goes bad (without the slide line, the grid folds at the rod's
edge after about four cells of penetration: docs/models.md, section 15)
ends with a
:class:`~soilshock.solver.run1d.SimulationError` naming the cell, the step and
the time, after writing the forces recorded so far and the fields of the last
state.  Checkpoints (``checkpoint.h5``, every ``output.checkpoint_every_steps``
or ``_seconds``, and at ``--stop-after``) hold the whole simulation and the
force history; ``soilshock restart`` continues bit for bit.
"""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

from . import __version__
from .io.case import Case
from .io.checkpoint import CHECKPOINT_NAME, CheckpointError, restore_simulation, write_checkpoint
from .io.fields2d import write_fields2d
from .io.hdf5 import case_json, now_iso
from .problems.rod_impact import ForceHistory, force_recorder, rod_impact_from_case, rod_impact_simulation
from .problems.setup1d import end_time
from .runner import RunResult, _Progress, format_time, snapshot_plan
from .solver.run1d import SimulationError

FORCES_NAME = "forces.csv"
FORCE_COLUMNS = ("t [s]", "contact force [N]", "section force [N]", "penetration [m]")


def fields_name(k: int) -> str:
    return f"fields_{k:04d}.h5"


def write_forces(path: Path, hist: ForceHistory, header: dict) -> Path:
    """forces.csv: '#' lines with what the run was, then the columns of FORCE_COLUMNS (SI)."""
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as fh:
        for key, value in header.items():
            fh.write(f"# {key}: {value}\n")
        w = csv.writer(fh)
        w.writerow(FORCE_COLUMNS)
        for row in zip(hist.t, hist.contact, hist.section, hist.penetration):
            w.writerow([repr(float(v)) for v in row])
    tmp.replace(path)  # a killed run never leaves a half-written file
    return path


def read_forces(path: str | Path) -> dict[str, list[float]]:
    """The columns of a forces.csv by name (t, contact, section, penetration)."""
    with open(path) as fh:
        rows = [r for r in csv.reader(line for line in fh if not line.startswith("#"))]
    keys = ("t", "contact", "section", "penetration")
    return {k: [float(r[i]) for r in rows[1:]] for i, k in enumerate(keys)}


def plot_forces(path: Path, hist: ForceHistory, title: str, section_mm: float) -> Path:
    from .plot import save_figure
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    t_us = [t * 1e6 for t in hist.t]
    ax.plot(t_us, [f / 1e3 for f in hist.contact], "k-", label="contact, rod's end")
    ax.plot(t_us, [f / 1e3 for f in hist.section], "k-.", label=f"section {section_mm:g} mm up the rod")
    ax.set_xlabel("t [us]")
    ax.set_ylabel("force [kN]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)
    return path


class _Run2D:
    """One rod_impact run (fresh or restarted): its simulation, force history and output plugins."""

    def __init__(self, case: Case, out: Path, progress: bool):
        self.case = case
        self.out = out
        self.problem = rod_impact_from_case(case)
        self.sim = rod_impact_simulation(self.problem)
        self.t_end = end_time(case)
        self.times = snapshot_plan(case, self.t_end)
        self.hist = ForceHistory(simulation=self.sim)
        self.record = force_recorder(self.problem, self.hist)
        self.resolved = case_json(case)
        self.progress = progress
        self.written: list[float] = []   # times of the fields snapshots fields_0000 ...
        self.paths: dict[str, Path] = {}
        self.wall_before = 0.0
        self.restarts = 0
        self.created = now_iso()

    # ---- outputs ----
    def header(self, status: str) -> dict:
        pb = self.problem
        return {"title": self.case.title, "soilshock": __version__, "created": self.created,
                "velocity [m/s]": pb.velocity, "predictor": pb.predictor, "cell [m]": pb.cell,
                "section [m from the rod's end]": pb.section_distance, "restarts": self.restarts,
                "case": json.dumps(json.loads(self.resolved), separators=(",", ":")), "status": status}

    def snapshot(self, s) -> None:
        k = len(self.written)
        _, xmf = write_fields2d(s, self.out / fields_name(k), attrs={
            "case": self.resolved, "title": self.case.title, "soilshock": __version__, "problem": "rod_impact",
            "predictor": self.problem.predictor, "snapshot": k})
        self.written.append(float(s.t))
        self.paths.setdefault("fields", xmf)
        self.paths["last fields"] = xmf

    def bookkeeping(self, wall_now: float) -> dict:
        h = self.hist
        return {"kind": "rod_impact", "planned_times": self.times, "snapshots": self.written, "t_end": self.t_end,
                "forces": {"t": h.t, "contact": h.contact, "section": h.section, "penetration": h.penetration},
                "wall_time": self.wall_before + wall_now, "restarts": self.restarts, "created": self.created}

    def checkpoint(self, wall_now: float, complete: bool = False) -> Path:
        path = write_checkpoint(self.out / CHECKPOINT_NAME, self.sim, case_text=self.resolved,
                                bookkeeping=self.bookkeeping(wall_now), complete=complete, version=__version__)
        self.paths["checkpoint"] = path
        return path

    def resume(self, ckpt) -> None:
        book = ckpt.bookkeeping
        if book.get("kind") != "rod_impact":
            raise CheckpointError(f"{ckpt.path} is not the checkpoint of a rod_impact run")
        if [float(t) for t in book["planned_times"]] != self.times:
            raise CheckpointError("the checkpoint's snapshot times differ from the case's")
        restore_simulation(self.sim, ckpt)
        f = book["forces"]
        self.hist.t[:], self.hist.contact[:] = f["t"], f["contact"]
        self.hist.section[:], self.hist.penetration[:] = f["section"], f["penetration"]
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
            self.record(s)
            dt = s.t - clock["t"]
            clock["t"] = s.t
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
            self.paths["forces"] = write_forces(self.out / FORCES_NAME, self.hist, self.header("failed"))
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
        self.paths["forces"] = write_forces(self.out / FORCES_NAME, self.hist, self.header(status))
        if figure and done and len(self.hist.t) > 1:
            self.paths["figure"] = plot_forces(self.out / "forces.png", self.hist, case.title,
                                               self.problem.section_distance * 1e3)
        h = self.hist
        if h.contact:
            k = max(range(len(h.contact)), key=lambda i: h.contact[i])
            notes.append(f"contact force: first {h.contact[0] / 1e3:.4g} kN, largest {h.contact[k] / 1e3:.4g} kN "
                         f"at {format_time(h.t[k])}, last {h.contact[-1] / 1e3:.4g} kN; penetration "
                         f"{h.penetration[-1] * 1e3:.3g} mm")
        return status, wall, sim.step - step0, notes

    def result(self, status, wall, steps, setup, notes, restarted_from=None) -> RunResult:
        return RunResult(case=self.case, simulation=self.sim, out_dir=self.out, paths=self.paths, status=status,
                         t=float(self.sim.t), t_end=self.t_end, step=int(self.sim.step), steps=steps, wall_time=wall,
                         setup_time=setup, snapshot_times=list(self.written), restarted_from=restarted_from,
                         notes=notes)


def run_rod_impact_case(case: Case, out_dir: str | Path, *, progress: bool = True, figure: bool = True,
                        stop_after_steps: int | None = None) -> RunResult:
    """Run a ``rod_impact`` case from its start, writing its outputs into ``out_dir``.

    ``stop_after_steps``: stop after that many steps and write a checkpoint
    (continue with :func:`restart_rod_impact`).  Raises SimulationError when
    the run goes bad, after writing what was recorded (forces.csv with
    ``status: failed`` and the fields of the last state).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for old in list(out.glob("fields_*.h5")) + list(out.glob("fields_*.xmf")) + [out / CHECKPOINT_NAME]:
        old.unlink(missing_ok=True)
    t0 = time.perf_counter()
    run = _Run2D(case, out, progress)
    run.snapshot(run.sim)  # t = 0
    setup = time.perf_counter() - t0
    status, wall, steps, notes = run.execute(stop_after_steps, figure)
    return run.result(status, wall, steps, setup, notes)


def restart_rod_impact(ckpt, out_dir: str | Path, *, progress: bool = True, figure: bool = True,
                       stop_after_steps: int | None = None) -> RunResult:
    """Continue a rod_impact run from its checkpoint (read by the caller): bit for bit the uninterrupted run."""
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


def is_2d(case: Case) -> bool:
    return getattr(case.problem, "type", None) == "rod_impact"


__all__ = ["FORCES_NAME", "FORCE_COLUMNS", "fields_name", "is_2d", "read_forces", "restart_rod_impact",
           "run_rod_impact_case", "write_forces"]
