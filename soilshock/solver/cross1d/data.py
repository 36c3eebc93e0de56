"""The named data of a 1D cross-scheme run: what its kernels take, what a checkpoint stores.

The scheme is Lagrangian and node based (kernels.py): it has no ghost cells
(no stencil reaches beyond a cell's own two nodes; the boundaries act on the
end nodes).

* :class:`CrossParams` -- the step's scalars;
* :class:`Nodes`       -- per node: position (now and at the step's start), velocity, force, mass;
* :class:`CrossCells`  -- per cell: material, mass, state, hoop deviator, p, q, a;
* :class:`Ends`        -- the two boundaries: kinds, their data columns (BCV_*), impulse sums.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..core.fields import FieldSpec

# columns of the boundary data bc[b, :] (b = 0 left, 1 right)
BCV_SIGMA_N = 0    # sigma_out at t^n (pressure / free boundaries); velocity end: u_b at t^{n+1/2}
BCV_SIGMA_N1 = 1   # sigma_out at t^{n+1}; velocity end: u_b at t^{n+1}
BCV_SIGMA0 = 2     # transmitting: far-field stress sigma_0
BCV_U0 = 3         # transmitting: far-field velocity u_0
NBCV = 4


class CrossParams(NamedTuple):
    dt: float   # step length [s]
    nu: int     # geometry: 0 planar, 1 cylindrical, 2 spherical
    cq: float   # quadratic viscosity coefficient c_q
    cl: float   # linear viscosity coefficient c_l


class Nodes(NamedTuple):
    r: np.ndarray       # positions at t [m]
    r_old: np.ndarray   # positions at the start of the last step
    u: np.ndarray       # velocities [m/s]
    F: np.ndarray       # internal forces of the cells on the nodes
    mnode: np.ndarray   # node masses


class CrossCells(NamedTuple):
    mid: np.ndarray     # int64 material index
    mass: np.ndarray    # cell masses (constant: Lagrangian cells)
    W: np.ndarray       # (n, NQ) state (riemann/state.py)
    stt: np.ndarray     # hoop deviator
    p: np.ndarray       # pressure
    q: np.ndarray       # artificial viscosity
    acell: np.ndarray   # longitudinal speed a (2.3)


class Ends(NamedTuple):
    bc_kind: np.ndarray  # (2,) int64
    bc: np.ndarray       # (2, NBCV)
    impulse: np.ndarray  # (2,) time integral of the boundary forces


FIELDS_VERSION = 3  # 3: the sand's row of mats holds packed values (materials/eos/sand.py PACKED)
FIELDS = (
    FieldSpec("rf", "state", "m", "node positions"),
    FieldSpec("r_old", "state", "m", "node positions at the start of the last step"),
    FieldSpec("u", "state", "m/s", "node velocities"),
    FieldSpec("F", "state", "N per unit area/rad/sr", "internal node forces of the state"),
    FieldSpec("W", "state", "kg/m^3, m/s, m/s, Pa, Pa, kg/m^3", "cell state (u: the mean of the nodes')"),
    FieldSpec("stt", "state", "Pa", "hoop deviator s_thth"),
    FieldSpec("p", "state", "Pa", "pressure"),
    FieldSpec("q", "state", "Pa", "artificial viscosity"),
    FieldSpec("acell", "state", "m/s", "longitudinal speed"),
    FieldSpec("bc", "state", "Pa, Pa, Pa, m/s", "boundary data (stress at t^n, t^n+1, far-field stress, velocity)"),
    FieldSpec("boundary_impulse", "state", "N s per unit area/rad/sr", "impulse of the boundary forces"),
    FieldSpec("mass", "constant", "kg per unit area/rad/sr", "cell masses"),
    FieldSpec("mnode", "constant", "kg per unit area/rad/sr", "node masses"),
    FieldSpec("mid", "constant", "-", "material index of each cell"),
    FieldSpec("mats", "constant", "-", "the material table"),
    FieldSpec("bc_kind", "constant", "-", "boundary kinds, left and right"),
)
