"""From a validated grid2d case to a Simulation2D (data in, arrays out).

The regions become Region2D rectangles in their order (a cell belongs to the
first region that holds its centre); the sides are [boundaries] left, right,
bottom and top.  The default medium of the grid is the first region's
material.
"""

from __future__ import annotations

from ..io.case import Case, Grid2DProblem
from ..solver import Region2D, Simulation2D
from .setup1d import DEFAULT_CFL, boundary_from_spec

SIDES_2D = ("left", "right", "bottom", "top")


def grid2d_simulation(case: Case) -> Simulation2D:
    """The Simulation2D of a grid2d case, at t = 0."""
    prob: Grid2DProblem = case.problem
    regions, first = [], None
    for k, spec in enumerate(prob.regions):
        state, mat = case.region_state(k)
        if mat is not None and first is None:
            first = mat
        regions.append(Region2D(spec.x[0], spec.x[1], spec.y[0], spec.y[1], state, spec.direction, material=mat,
                                void=spec.void))
    sides = {s: boundary_from_spec(getattr(case.boundaries, s)) for s in SIDES_2D}
    (x0, x1), (y0, y1), (nx, ny) = prob.x, prob.y, prob.cells
    cfl = DEFAULT_CFL["godunov"] if case.solver.cfl is None else case.solver.cfl
    return Simulation2D(prob.geometry, first, (x0, x1, nx), (y0, y1, ny), regions, boundaries=sides,
                        predictor=case.solver.predictor, cfl=cfl, adaptive_tolerance=case.solver.adaptive_tolerance,
                        motion=prob.motion, slide_y=prob.slide_y)
