"""Boundary forms of the decay problem: prescribed normal stress, rigid wall.

A boundary face has the medium on one side only.  ``side = +1``: the medium
lies to the left of the face (a right boundary) and the wave into it is a
left-moving one; ``side = -1``: the medium lies to the right (left boundary).

* prescribed normal stress Sigma_b (free surface: Sigma_b = 0): the wave of
  the medium's side is taken to Sigma = Sigma_b, eqs. (2.10) for the
  nonlinear decay, Sigma - sigma = +/- Z (U - u) for the linearized one; the
  boundary carries no shear (T = 0, V from the shear wave).
* rigid wall (free slip): the decay against the mirror state
  (rho, -u, s, v, -tau), so that U = 0 and T = 0.
"""

from __future__ import annotations

import math


from ..kernel import unmanaged

from ..materials import layout as L
from ..materials.eos import pressure_c2
from ..materials.strength import longitudinal_speed2
from . import state as Q
from .dispatch import decay, LINEARIZED
from .linearized import acoustic_density, linearized

# boundary kinds (kernel codes; the names are those of case files)
WALL = 0
FREE = 1
STRESS = 2      # prescribed normal stress (a pressure history: sigma = -p(t))
TRANSMIT = 3
SYMMETRY = 4    # r = 0 of a cylinder or sphere, the axis in 2D: a wall
BOUNDARY_KINDS = {"wall": WALL, "free": FREE, "pressure": STRESS, "transmitting": TRANSMIT,
                  "symmetry": SYMMETRY}
from .nonlinear import _max_density, _wave_speeds, density_at_stress, wave_function
from .shear import shear_impedance


@unmanaged
def stress_boundary(kind, q, mat, side, sigma_b, out):
    """Decay at a face where the normal stress is prescribed (Sigma = sigma_b)."""
    rho = q[Q.RHO]
    rs = q[Q.RHO_STAR]
    p, c2 = pressure_c2(mat, rho, rs)
    a2 = longitudinal_speed2(mat, rho, c2)
    sig0 = q[Q.S] - p
    flag = Q.FLAG_OK
    pc = mat[L.P_CUT]
    if pc > -L.NO_BOUND and sigma_b > -pc:
        sigma_b = -pc  # the medium cannot be pulled: it leaves the boundary
        flag = Q.FLAG_SEPARATED
    if kind == LINEARIZED:
        z = rho * math.sqrt(a2)
        U = q[Q.U] + side * (sigma_b - sig0) / z if z > 0.0 else q[Q.U]
        R = acoustic_density(rho, a2, sig0, sigma_b, mat[L.RHO_MAX])
        head = q[Q.U] - side * math.sqrt(a2)
        tail = head
    else:
        R, ok = density_at_stress(mat, rho, q[Q.S], rs, sigma_b, _max_density(mat, rho))
        f = wave_function(mat, rho, q[Q.S], rs, R)[0]
        U = q[Q.U] - side * f
        head, tail = _wave_speeds(mat, q, R, U, -side)
    zs = shear_impedance(mat[L.SHEAR_MODULUS], R)
    V = q[Q.V] - side * q[Q.TAU] / zs if zs > 0.0 else q[Q.V]
    Q.store_result(out, U, sigma_b, V, 0.0, R, R, U, head, tail, head, tail, flag, 0)


@unmanaged
def wall_boundary(kind, q, m, mat, side, out):
    """Decay at a rigid free-slip wall, by the mirror state (built in the work vector m)."""
    for k in range(Q.NQ):
        m[k] = q[k]
    m[Q.U] = -q[Q.U]
    m[Q.TAU] = -q[Q.TAU]
    if side > 0:
        decay(kind, q, m, mat, mat, out)
    else:
        decay(kind, m, q, mat, mat, out)
    out[Q.OUT_U] = 0.0
    out[Q.OUT_UR] = 0.0
    out[Q.OUT_T] = 0.0


@unmanaged
def boundary_decay(kind, bkind, q, work, mat, side, sigma_b, out):
    """Decay at a boundary face of kind ``bkind`` (WALL ... SYMMETRY) for the medium's state q.

    ``work`` is a state vector the wall's mirror (or, transmitting, the copy)
    is built in; sigma_b the prescribed normal stress of a STRESS face.  The
    1D and 2D schemes both call this.
    """
    if bkind == WALL or bkind == SYMMETRY:
        wall_boundary(kind, q, work, mat, side, out)
    elif bkind == FREE:
        stress_boundary(kind, q, mat, side, 0.0, out)
    elif bkind == STRESS:
        stress_boundary(kind, q, mat, side, sigma_b, out)
    else:  # transmitting: the acoustic decay with a copy of the state
        for k in range(Q.NQ):
            work[k] = q[k]
        linearized(q, work, mat, mat, out)
