"""The named data of a 1D Godunov run: what the kernels take, and what a checkpoint stores.

The kernels take a handful of containers instead of dozens of arrays (numba
passes a NamedTuple of arrays as one argument; adding a field changes the
container, not every signature):

* :class:`StepParams` -- the step's scalars and the boundaries' kinds and values;
* the material table ``mats`` (rows of materials/layout.py);
* :class:`Faces`      -- per face: position, velocity, motion, anchors, boundary slot, record;
* :class:`Cells`      -- per cell: material, state W, hoop deviator, conserved sums, cached p and a;
* :class:`FaceStates` -- the face states of the second-order predictor (one dummy row at order 1);
* :class:`Work`       -- the decay's work vectors and the status of the last step.

Every per-face and per-cell array is ghosted (mesh/ghosts.py); the simulation
shows the interior as views (``sim.W``, ``sim.rf``, ...), which are also the
declared fields of its checkpoint (:data:`FIELDS`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ...riemann import state as Q
from ..core.fields import FieldSpec

# compact per-face record kept after a step (record[f, k]): what outputs and tests read
FR_U = 0          # contact velocity (the left medium's, if the media separate)
FR_UR = 1         # contact velocity of the right medium
FR_SIGMA = 2      # normal stress on the contact [Pa]
FR_MASS = 3       # mass flux through the face, per unit time [kg/s per m^2, rad or sr]
FR_MOMENTUM = 4   # momentum flux through the face (the stress included), per unit time
NFR = 5

#: conserved per cell cons[i, k]: M, M u, M s_rr, M s_tt, M rho*
NCONS = 5

#: the slot of Work.scratch that receives the next stable time step
DT_NEXT = (3, Q.NOUT - 1)


class StepParams(NamedTuple):
    """The scalars of one step and the boundaries (index 0 the left end, 1 the right)."""

    dt: float            # step length [s]
    cfl: float           # Courant number of the next step's estimate
    nu: int              # geometry: 0 planar, 1 cylindrical, 2 spherical
    kind: int            # predictor (core.predictor)
    tol: float           # adaptive predictor's tolerance
    order: int           # 1 or 2
    bc_kind: np.ndarray  # (2,) int64 boundary kinds
    bc_value: np.ndarray  # (2,) value of each end: normal stress [Pa] (pressure: -p(t)) or velocity [m/s]
    divergence_free: int = 1  # order 1: the faces see u along the divergence-free flow (kernels.py); 0: the cell u
    principal_cutoff: int = 0  # 1: no principal stress above -p_cut in the corrector; 0: the cut-off at faces only (as before issue 11)


class Faces(NamedTuple):
    """Per face (n + 1 + 2 NG, ghosted)."""

    r: np.ndarray        # position [m]
    w: np.ndarray        # velocity over the last step [m/s]
    motion: np.ndarray   # int64: FIXED, LAGRANGE, REDISTRIBUTE (mesh/grid1d.py)
    lo: np.ndarray       # int64: the faces a redistributed face moves between (ghosted indices)
    hi: np.ndarray
    anchor: np.ndarray   # int64: 1 where redistributed faces are anchored
    bc: np.ndarray       # int64: INTERIOR, or the boundary slot (0 left, 1 right) of an end face
    record: np.ndarray   # (., NFR) contact and fluxes of the last step


class Cells(NamedTuple):
    """Per cell (n + 2 NG, ghosted)."""

    mid: np.ndarray      # int64 material index
    W: np.ndarray        # (., NQ) state: rho, u, v, s_rr, tau, rho* (riemann/state.py)
    stt: np.ndarray      # hoop deviator s_thth [Pa]
    cons: np.ndarray     # (., NCONS) conserved sums
    aux: np.ndarray      # (., NAUX) cached p and a (core/cellstate.py)


class FaceStates(NamedTuple):
    """Second-order face states (n + 1 + 2 NG rows at order 2, one row at order 1)."""

    SL: np.ndarray
    AL: np.ndarray
    SR: np.ndarray
    AR: np.ndarray


class Chunks(NamedTuple):
    """The chunks of faces of a sweep on several threads (kernels.godunov_step_chunks)."""

    bounds: np.ndarray    # (nch + 1,) int64: each chunk's first face (ghosted), then the right end face
    scratch: np.ndarray   # (nch, 4, NOUT): each chunk's decay work vectors
    start: np.ndarray     # (nch, 12): the decay at each chunk's first face (kernels._face_step)
    first: np.ndarray     # (nch, 11): the new state of each chunk's first cell (kernels._cell_step)
    u_before: np.ndarray  # (nch,): the velocity of the cell before each chunk's first face
    fail: np.ndarray      # (nch,) int64: sweep position of the chunk's first failure
    code: np.ndarray      # (nch,) int64: its status
    dt: np.ndarray        # (nch,): the chunk's stable step
    rlast: np.ndarray     # (nch,): the new position of the chunk's last face


class Work(NamedTuple):
    scratch: np.ndarray  # (4, NOUT): ql, qr, out, sampled face values (+ DT_NEXT)
    diag: np.ndarray     # (2,) int64: status, offending ghosted index


#: what a checkpoint of a Simulation1D stores (core/fields.py); version 2: the declared list
FIELDS_VERSION = 3  # 3: the sand's row of mats holds packed values (materials/eos/sand.py PACKED)
FIELDS = (
    FieldSpec("rf", "state", "m", "face positions"),
    FieldSpec("wf", "state", "m/s", "face velocities of the last step (the next step's CFL estimate uses them)"),
    FieldSpec("W", "state", "kg/m^3, m/s, m/s, Pa, Pa, kg/m^3",
              "cell state: density, velocity, tangential velocity, deviator s_rr, shear stress, memory rho*"),
    FieldSpec("stt", "state", "Pa", "hoop deviator s_thth"),
    FieldSpec("cons", "state", "per unit area/rad/sr: kg, kg m/s, kg Pa, kg Pa, kg^2/m^3",
              "conserved sums M, M u, M s_rr, M s_tt, M rho*"),
    FieldSpec("FR", "state", "m/s, m/s, Pa, kg/s, N", "face records of the last step: U, U_R, Sigma, mass and "
              "momentum flux"),
    FieldSpec("aux", "derived", "Pa, m/s", "cached pressure and longitudinal speed"),
    FieldSpec("mid", "constant", "-", "material index of each cell"),
    FieldSpec("fmode", "constant", "-", "face motion (0 fixed, 1 Lagrangian, 2 redistributed)"),
    FieldSpec("mats", "constant", "-", "the material table (materials/layout.py)"),
    FieldSpec("bc_kind", "constant", "-", "boundary kinds, left and right"),
)
