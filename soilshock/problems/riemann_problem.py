"""A decay (Riemann) problem from a case: solve it with each solver and sample it.

Until the Godunov solver exists, ``soilshock run`` on a Riemann case computes
the exact solution and the two predictor (decay) solutions, writes them as
profile CSVs and draws them together.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io.profiles import write_profile_csv
from ..riemann import RiemannSolution, solve


@dataclass
class RiemannRun:
    solver: str
    solution: RiemannSolution
    profile: dict[str, np.ndarray]


def solve_case(case, solvers=("exact", "nonlinear", "linearized"), *, time: float | None = None,
               points: np.ndarray | None = None) -> dict[str, RiemannRun]:
    """Solve the case's decay problem with each solver and sample it at ``time``."""
    left, mat_l = case.side_state("left")
    right, mat_r = case.side_state("right")
    prob = case.problem
    t = prob.time if time is None else time
    if points is None:
        n = case.riemann.points if case.riemann is not None else 2001
        points = np.linspace(prob.domain[0], prob.domain[1], n)
    runs = {}
    for name in solvers:
        sol = solve(left, right, mat_l, mat_r, solver=name)
        runs[name] = RiemannRun(name, sol, sol.profile(points, t, x0=prob.interface))
    return runs


def write_runs(runs: dict[str, RiemannRun], out: Path, *, case_dict: dict, title: str, time: float) -> list[Path]:
    """Profile CSVs, the figure, the wave lists and the resolved case into ``out``."""
    from ..plot import plot_profiles

    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, run in runs.items():
        written.append(write_profile_csv(out / f"{name}.csv", run.profile))
    written.append(plot_profiles({k: r.profile for k, r in runs.items()}, out / "profiles.png",
                                 title=f"{title} -- t = {time * 1e3:g} ms"))
    summary = "\n\n".join(r.solution.describe() for r in runs.values())
    (out / "summary.txt").write_text(summary + "\n")
    written.append(out / "summary.txt")
    (out / "case.json").write_text(json.dumps(case_dict, indent=2, default=float) + "\n")
    written.append(out / "case.json")
    return written
