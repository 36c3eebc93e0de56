"""The solvers: Godunov's scheme in 1D and 2D, the Lagrangian cross scheme.

The public names live here; code outside ``soilshock.solver`` imports them
from this package (``from soilshock.solver import Simulation1D``), so the
modules behind them can be rearranged without touching it.
"""

from ..errors import SimulationError
from .cross1d import CrossSimulation1D
from .run1d import Block, Boundary, Region, Simulation1D, StepLoop
from .run2d import Region2D, Simulation2D

__all__ = ["Block", "Boundary", "CrossSimulation1D", "Region", "Region2D", "Simulation1D", "Simulation2D",
           "SimulationError", "StepLoop"]
