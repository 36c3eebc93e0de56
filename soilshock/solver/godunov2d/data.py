"""The named data of a 2D Godunov run: layouts, the containers the kernels take, the checkpoint fields.

The grid is one structured block of quadrilateral cells (mesh/grid2d.py):
nodes X[i, j], Y[i, j], cell (i, j) between nodes (i, j), (i+1, j),
(i+1, j+1), (i, j+1); i-faces (i, j) from node (i, j) to (i, j+1) between
cells (i-1, j) and (i, j); j-faces (i, j) from node (i, j) to (i+1, j) between
cells (i, j-1) and (i, j).  Every array is ghosted (mesh/ghosts.py): NG
layers beyond each side, the interior cell (i, j) at (i + NG, j + NG), nodes
and faces with the same offset.

Containers (numba passes each NamedTuple of arrays as one argument):

* :class:`StepParams` -- the step's scalars, the slide line's row, the sides' kinds and values;
* the material table ``mats``;
* :class:`Nodes`  -- positions and velocities of the nodes;
* :class:`Cells`  -- material, state W, conserved sums, cached p and a;
* :class:`Faces`  -- the codes of the i- and j-faces and their records;
* :class:`FaceStates` -- the second-order face states of each cell at each of its four faces
  (muscl.py; allocated at order 2 only);
* :class:`Work`   -- decay work vectors, status, the slide line's and the node motion's work arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..core.fields import FieldSpec

# cell state W[i, j, k]
RHO = 0
UX = 1
UY = 2
SXX = 3
SYY = 4
SXY = 5
STT = 6       # hoop (axisymmetric) or out-of-plane (planar) deviator
RHO_STAR = 7
NW = 8

# conserved per cell cons[i, j, k]: M, M u_x, M u_y.  The transported M s_xx, M s_yy, M s_xy, M s_tt,
# M rho* are M times the cell's W (the corrector forms them so, M W to the last bit): the corrector
# takes them from cons[.., 0] and W instead of five more slots (fields version 4; 40 bytes per cell)
NCONS = 3

# face record F[i, j, k] (i-faces: FI; j-faces: FJ)
F_MASS = 0       # mass flux along +n per unit time
F_PX = 1         # momentum flux, x and y
F_PY = 2
F_TRANSPORT = 3  # 3..7: the mass flux times the donor cell's s_xx, s_yy, s_xy, s_tt, rho* (formed once a face,
                 # not again by each of its two cells' correctors)
F_ULX = 8        # contact velocity seen by the lower/left cell (U n + V t)
F_ULY = 9
F_URX = 10       # ... by the upper/right cell (U_R n + V t)
F_URY = 11
F_SIGMA = 12     # contact normal stress Sigma
F_TAU = 13       # contact shear stress T
F_NX = 14        # half-step geometry: unit normal, length, mean area
F_NY = 15
F_LEN = 16
F_AREA = 17
NF = 18


class StepParams(NamedTuple):
    dt: float              # step length [s] (1.0 with moving False: the decays on the current grid)
    nu: int                # 0 planar, 1 axisymmetric (y the radius)
    kind: int              # predictor (core.predictor)
    tol: float             # adaptive predictor's tolerance
    js: int                # ghosted node row of the slide line's lower block top (-1: none)
    bc_kind: np.ndarray    # (4,) int64 kinds of the sides LEFT, RIGHT, BOTTOM, TOP
    bc_value: np.ndarray   # (4,) value of each side: normal stress [Pa] (pressure: -p(t)) or velocity [m/s]
    divergence_free: int = 1  # axisymmetric: the faces see u_y along the divergence-free radial flow; 0: the cell u
    order: int = 1         # 1: the faces see the cells (the paper); 2: the face states of muscl.py (MUSCL-Hancock)
    principal_cutoff: int = 0  # 1: no principal stress above -p_cut in the corrector; 0: the cut-off at faces only (as before issue 11)
    friction: float = 0.0  # Coulomb friction coefficient of the slide line between two materials (0: free slip)
    cfl: float = 0.0       # > 0: the corrector also finds each column's CFL step of the next step (kernels.stable_dt)


class Nodes(NamedTuple):
    X: np.ndarray   # (nx + 1 + 2 NG, ny + 1 + 2 NG) positions [m]
    Y: np.ndarray
    VX: np.ndarray  # velocities over the step [m/s]
    VY: np.ndarray


class Cells(NamedTuple):
    mid: np.ndarray   # (nx + 2 NG, ny + 2 NG) int64 material index, -1 void
    W: np.ndarray     # (., ., NW) state
    cons: np.ndarray  # (., ., NCONS) conserved sums
    aux: np.ndarray   # (., ., NAUX) cached p and a


class Faces(NamedTuple):
    CI: np.ndarray   # i-face codes (mesh/grid2d.py FACE_*, or a boundary kind); CI .. VJ: int8 (FACE_CODE_DTYPE)
    SI: np.ndarray   # side of the medium at a boundary (+1 below/left of the face)
    VI: np.ndarray   # index of the face's value in bc_value (-1: none)
    FI: np.ndarray   # (nx + 1 + 2 NG, ny + 2 NG, NF) records
    CJ: np.ndarray
    SJ: np.ndarray
    VJ: np.ndarray
    FJ: np.ndarray   # (nx + 2 NG, ny + 1 + 2 NG, NF)


class FaceStates(NamedTuple):
    """The second-order face states (muscl.py), in the layout of a cell (W: NW slots, A: p and a).

    ``IL[i, j]`` is the state of cell (i - 1, j) at the i-face (i, j) (its right face), ``IR[i, j]``
    that of cell (i, j) at the same face (its left face); ``JL[i, j]`` the state of cell
    (i, j - 1) at the j-face (i, j) (its top face), ``JR[i, j]`` that of cell (i, j) (its bottom
    face).  Shaped like FI and FJ at order 2; one dummy row at order 1.
    """

    IL: np.ndarray
    AIL: np.ndarray
    IR: np.ndarray
    AIR: np.ndarray
    JL: np.ndarray
    AJL: np.ndarray
    JR: np.ndarray
    AJR: np.ndarray


class Work(NamedTuple):
    scratch: np.ndarray  # (4, NOUT): ql, qr, out, sampled face values
    diag: np.ndarray     # (3,) int64: status, interior i and j of the offending cell or face
    cover: np.ndarray    # (4, nx + 2 NG): the slide line's covered fractions
    frec: np.ndarray     # (1, 1, NF): a work face record of the slide line
    cnt: np.ndarray      # node anchors along rows (node motion; shaped like X with motion "surfaces", else (1, 1))
    cnty: np.ndarray     # ... along columns
    flips: np.ndarray    # (2, 2) int64: the W components a mirror ghost negates across i-sides, j-sides
    rows: np.ndarray     # (nx + 1 + 2 NG,) int64: each column's status (the parallel passes)
    rows_j: np.ndarray   # (nx + 1 + 2 NG,) int64: each column's first failing j (-1: none)
    rows_scratch: np.ndarray  # (nx + 1 + 2 NG, 4, NOUT): each column's decay work vectors
    rows_dt: np.ndarray  # (nx + 2 NG,) each column's CFL step


#: the velocity and shear components a wall's or the axis's mirror image reverses (mesh/ghosts.py)
MIRROR_FLIPS = ((UX, SXY), (UY, SXY))


FIELDS_VERSION = 4  # 3: the sand's row of mats holds packed values (materials/eos/sand.py PACKED); 4: cons
                    # holds M, M u_x, M u_y only (NCONS), the face codes are int8 (mesh/grid2d.FACE_CODE_DTYPE)
FIELDS = (
    FieldSpec("X", "state", "m", "node x (the axis, axisymmetric)"),
    FieldSpec("Y", "state", "m", "node y (the radius, axisymmetric)"),
    FieldSpec("VX", "state", "m/s", "node velocity x of the last step"),
    FieldSpec("VY", "state", "m/s", "node velocity y of the last step"),
    FieldSpec("W", "state", "kg/m^3, m/s, m/s, Pa, Pa, Pa, Pa, kg/m^3",
              "cell state: rho, u_x, u_y, s_xx, s_yy, s_xy, s_tt, rho*"),
    FieldSpec("cons", "state", "per rad (axisymmetric) or m (planar): kg, kg m/s (2)",
              "conserved sums M, M u_x, M u_y (fields version < 4: also M s_xx, M s_yy, M s_xy, M s_tt, M rho*)"),
    FieldSpec("FI", "state", "see godunov2d/data.py F_*", "i-face records of the last step"),
    FieldSpec("FJ", "state", "see godunov2d/data.py F_*", "j-face records of the last step"),
    FieldSpec("aux", "derived", "Pa, m/s", "cached pressure and longitudinal speed"),
    FieldSpec("mid", "constant", "-", "material index of each cell (-1 void)"),
    FieldSpec("CI", "constant", "-", "i-face codes"),
    FieldSpec("CJ", "constant", "-", "j-face codes"),
    FieldSpec("mats", "constant", "-", "the material table"),
    FieldSpec("bc_kind", "constant", "-", "side kinds: left, right, bottom, top"),
)
