"""Godunov's scheme on a moving 2D grid, planar or axisymmetric.

* :mod:`.data`       -- the cell, conserved and face-record layouts, the named containers, the
  checkpoint fields;
* :mod:`.faces`      -- one face: geometry, decay in its frame, fluxes;
* :mod:`.muscl`      -- the second-order face states (MUSCL-Hancock, ``order = 2``);
* :mod:`.slideline`  -- the slide line (non-matching nodes along a grid row);
* :mod:`.motion`     -- the node motion of a grid whose material surfaces follow the material;
* :mod:`.kernels`    -- the step (faces, corrector, nodes), the time step, set-up helpers;
* :mod:`.simulation` -- :class:`Simulation2D` and :class:`Region2D`.

The grid itself (volumes, face codes, ghost layers) is :mod:`soilshock.mesh.grid2d`.  The names
other layers use are exported here.
"""

from ...mesh.grid2d import (BOTTOM, FACE_FLOW, FACE_INTERFACE, FACE_NONE, FACE_SLIDE, LEFT, RIGHT, SIDES,
                            TOP, cell_volumes, face_codes, polygon_volume)
from ..core.cellstate import AUX_A, AUX_P, NAUX
from ..core.status import OK, STATUS_TEXT
from .data import (F_AREA, F_LEN, F_MASS, F_NX, F_NY, F_PX, F_PY, F_SIGMA, F_TAU, F_TRANSPORT, F_ULX, F_ULY,
                   F_URX, F_URY, NCONS, NF, NW, RHO, RHO_STAR, STT, SXX, SXY, SYY, UX, UY)
from .simulation import GEOMETRIES_2D, Region2D, Simulation2D

__all__ = ["AUX_A", "AUX_P", "BOTTOM", "FACE_FLOW", "FACE_INTERFACE", "FACE_NONE", "FACE_SLIDE", "F_AREA",
           "F_LEN", "F_MASS", "F_NX", "F_NY", "F_PX", "F_PY", "F_SIGMA", "F_TAU", "F_TRANSPORT", "F_ULX", "F_ULY",
           "F_URX", "F_URY", "GEOMETRIES_2D", "LEFT", "NAUX", "NCONS", "NF", "NW", "OK", "RHO", "RHO_STAR",
           "RIGHT", "SIDES", "STATUS_TEXT", "STT", "SXX", "SXY", "SYY", "Simulation2D", "Region2D", "TOP", "UX",
           "UY", "cell_volumes", "face_codes", "polygon_volume"]
