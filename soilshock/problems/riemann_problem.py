"""A decay (Riemann) problem from a case: solve it with each solver and sample it.

``soilshock riemann`` prints and writes these profiles; ``soilshock run`` on a
Riemann case compares its Godunov result with the exact one from here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
