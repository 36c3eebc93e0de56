"""Discontinuity-decay (Riemann) solvers.

All solvers share one signature, ``(q_left, q_right, mat_left, mat_right, out)``
for the kernels and ``solve(left, right, mat_left, mat_right, solver)`` in
Python; each kernel has a slow twin in :mod:`.reference`.
"""

from .api import SOLVERS, RiemannError, boundary_vector, decay_vector, solve
from .solution import Point, RiemannSolution, SideState, Wave

__all__ = ["SOLVERS", "RiemannError", "boundary_vector", "decay_vector", "solve",
           "Point", "RiemannSolution", "SideState", "Wave"]
