"""Set-up pieces shared by the problem types: a case's [solver] and [boundaries] as solver objects.

Data in, solver objects out; the solver is imported when a simulation is
built, not when this module is (validating a case imports its problem
module, which imports this one).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from ..io.case import BoundarySpec, Case

__all__ = ["DEFAULT_CFL", "SIDES_2D", "boundary_from_spec", "cfl_of", "simulation_1d"]

#: the Courant number of each scheme when solver.cfl is not given (the paper's)
DEFAULT_CFL = {"godunov": 0.5, "cross": 1.0}

#: the sides of a 2D grid, as [boundaries] names them
SIDES_2D = ("left", "right", "bottom", "top")


def boundary_from_spec(spec: "BoundarySpec"):
    """The :class:`soilshock.solver.Boundary` of a ``[boundaries]`` entry."""
    from ..solver import Boundary

    return Boundary(kind=spec.kind, times=tuple(spec.times), pressures=tuple(spec.pressures),
                    velocities=tuple(spec.velocities))


def cfl_of(case: "Case") -> float:
    """solver.cfl, or the default of the scheme."""
    return case.solver.cfl if case.solver.cfl is not None else DEFAULT_CFL[case.solver.scheme]


def simulation_1d(case: "Case", blocks: list, geometry: str):
    """The 1D simulation of ``blocks`` with the case's [solver] and [boundaries] left and right.

    Godunov's scheme (:class:`soilshock.solver.Simulation1D`) or the cross
    scheme (:class:`soilshock.solver.CrossSimulation1D`) by ``solver.scheme``.
    """
    from ..solver import CrossSimulation1D, Simulation1D

    opts = case.solver
    cfl = cfl_of(case)
    left = boundary_from_spec(case.boundaries.left)
    right = boundary_from_spec(case.boundaries.right)
    if opts.scheme == "cross":
        return CrossSimulation1D(geometry, blocks, left, right, cfl=cfl, viscosity=opts.viscosity,
                                 linear_viscosity=opts.linear_viscosity)
    return Simulation1D(geometry, blocks, left, right, predictor=opts.predictor, cfl=cfl,
                        adaptive_tolerance=opts.adaptive_tolerance, order=opts.order)
