"""Godunov's scheme on a moving 1D grid: kernels (:mod:`.kernels`), named data (:mod:`.data`),
the simulation (:mod:`.simulation`).

The names other layers use (the record slots, the simulation) are exported here.
"""

from ...mesh.grid1d import FIXED, LAGRANGE, REDISTRIBUTE
from ..core.cellstate import AUX_A, AUX_P, NAUX, VOID_FRACTION
from ..core.predictor import ADAPTIVE
from ..core.status import (ERR_DECAY, ERR_DENSITY, ERR_MAX_DENSITY, ERR_NAN, ERR_TANGLED, OK,
                           STATUS_TEXT)
from .data import DT_NEXT, FR_MASS, FR_MOMENTUM, FR_SIGMA, FR_U, FR_UR, NFR
from .kernels import conservative_from_primitive, equilibrium_shift
from .simulation import Simulation1D, check_run_options

__all__ = ["ADAPTIVE", "AUX_A", "AUX_P", "DT_NEXT", "ERR_DECAY", "ERR_DENSITY", "ERR_MAX_DENSITY", "ERR_NAN",
           "ERR_TANGLED", "FIXED", "FR_MASS", "FR_MOMENTUM", "FR_SIGMA", "FR_U", "FR_UR", "LAGRANGE", "NAUX",
           "NFR", "OK", "REDISTRIBUTE", "STATUS_TEXT", "Simulation1D", "VOID_FRACTION",
           "check_run_options", "conservative_from_primitive", "equilibrium_shift"]
