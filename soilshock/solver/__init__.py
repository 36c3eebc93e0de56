"""The solvers: Godunov's scheme in 1D and 2D, the Lagrangian cross scheme.

* :mod:`.core`       -- what every scheme shares (status codes, predictors, cell state,
  plasticity, boundaries, the step loop, declared fields);
* :mod:`.godunov1d`  -- Godunov's scheme on a moving 1D grid;
* :mod:`.godunov2d`  -- Godunov's scheme on a moving 2D grid (planar, axisymmetric), the slide line;
* :mod:`.cross1d`    -- the Lagrangian "cross" scheme of the paper's comparison.

The public names live here; code outside ``soilshock.solver`` imports them
from this package (``from soilshock.solver import Simulation1D``), so the
modules behind them can be rearranged without touching it.
"""

from ..errors import SimulationError
from ..mesh.grid1d import Block, Region
from .core.boundaries import Boundary
from .core.steploop import StepLoop
from .cross1d import CrossSimulation1D
from .godunov1d import Simulation1D
from .godunov2d import Region2D, Simulation2D

__all__ = ["Block", "Boundary", "CrossSimulation1D", "Region", "Region2D", "Simulation1D", "Simulation2D",
           "SimulationError", "StepLoop"]
