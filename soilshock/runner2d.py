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
state.  2D runs write no checkpoints yet.
"""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

from . import __version__
from .io.case import Case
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


def run_rod_impact_case(case: Case, out_dir: str | Path, *, progress: bool = True, figure: bool = True,
                        stop_after_steps: int | None = None) -> RunResult:
    """Run a ``rod_impact`` case from its start, writing its outputs into ``out_dir``.

    Raises SimulationError when the run goes bad, after writing what was
    recorded (forces.csv and the fields of the last state); ValueError for
    a stop request (2D runs have no checkpoints to continue from).
    """
    if stop_after_steps is not None:
        raise ValueError("--stop-after needs a checkpoint to continue from; 2D runs write none yet")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for old in list(out.glob("fields_*.h5")) + list(out.glob("fields_*.xmf")):
        old.unlink()
    t0 = time.perf_counter()
    problem = rod_impact_from_case(case)
    sim = rod_impact_simulation(problem)
    t_end = end_time(case)
    times = snapshot_plan(case, t_end)
    hist = ForceHistory(simulation=sim)
    record = force_recorder(problem, hist)
    resolved = case_json(case)
    header = {"title": case.title, "soilshock": __version__, "created": now_iso(),
              "velocity [m/s]": problem.velocity, "predictor": problem.predictor, "cell [m]": problem.cell,
              "section [m from the rod's end]": problem.section_distance,
              "case": json.dumps(json.loads(resolved), separators=(",", ":"))}
    paths: dict[str, Path] = {}
    written: list[float] = []

    def snapshot(s) -> None:
        k = len(written)
        h5, xmf = write_fields2d(s, out / fields_name(k), attrs={
            "case": resolved, "title": case.title, "soilshock": __version__, "problem": "rod_impact",
            "predictor": problem.predictor, "snapshot": k})
        written.append(float(s.t))
        paths.setdefault("fields", xmf)
        paths["last fields"] = xmf

    bar = _Progress(0.0, t_end, progress)

    def on_step(s) -> None:
        record(s)
        bar.update(s, hist.t[-1] - hist.t[-2] if len(hist.t) > 1 else s.t, time.perf_counter())

    snapshot(sim)  # t = 0
    setup = time.perf_counter() - t0
    w0 = time.perf_counter()
    notes: list[str] = []
    try:
        sim.run(t_end, stop_times=times, on_step=on_step, on_stop_time=snapshot,
                max_steps=case.solver.max_steps)
    except SimulationError:
        bar.close()
        snapshot(sim)
        paths["forces"] = write_forces(out / FORCES_NAME, hist, {**header, "status": "failed"})
        raise
    finally:
        bar.close()
    wall = time.perf_counter() - w0
    status = "completed" if sim.t >= t_end * (1 - 1e-12) else "stopped"
    if status == "stopped":
        notes.append(f"stopped after solver.max_steps = {case.solver.max_steps} steps")
        snapshot(sim)
    paths["forces"] = write_forces(out / FORCES_NAME, hist, {**header, "status": status})
    if figure and len(hist.t) > 1:
        paths["figure"] = plot_forces(out / "forces.png", hist, case.title, problem.section_distance * 1e3)
    peak = max(range(len(hist.contact)), key=lambda k: hist.contact[k]) if hist.contact else None
    if peak is not None:
        notes.append(f"contact force: first {hist.contact[0] / 1e3:.4g} kN, largest {hist.contact[peak] / 1e3:.4g} kN "
                     f"at {format_time(hist.t[peak])}; penetration {hist.penetration[-1] * 1e3:.3g} mm")
    return RunResult(case=case, simulation=sim, out_dir=out, paths=paths, status=status, t=float(sim.t),
                     t_end=t_end, step=int(sim.step), steps=int(sim.step), wall_time=wall, setup_time=setup,
                     snapshot_times=written, notes=notes)


def is_2d(case: Case) -> bool:
    return getattr(case.problem, "type", None) == "rod_impact"


__all__ = ["FORCES_NAME", "FORCE_COLUMNS", "fields_name", "is_2d", "read_forces", "run_rod_impact_case",
           "write_forces"]
