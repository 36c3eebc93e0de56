"""The Lagrangian "cross" (Wilkins) scheme in 1D: kernels (:mod:`.kernels`, with the scheme's
description), named data (:mod:`.data`), the simulation (:mod:`.simulation`)."""

from ..core.status import NODE_GRID_TEXT as STATUS_TEXT, OK
from .data import BCV_SIGMA0, BCV_SIGMA_N, BCV_SIGMA_N1, BCV_U0, NBCV
from .kernels import internal_forces
from .simulation import CrossSimulation1D

__all__ = ["BCV_SIGMA0", "BCV_SIGMA_N", "BCV_SIGMA_N1", "BCV_U0", "CrossSimulation1D", "NBCV", "OK",
           "STATUS_TEXT", "internal_forces"]
