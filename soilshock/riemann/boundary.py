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
* prescribed normal velocity u_b (a piston, free slip): the wave of the
  medium's side taken to U = u_b, eqs. (2.10) for the nonlinear decay (f(R) =
  side (u - u_b) solved for the contact density R), Sigma - sigma = side Z
  (u_b - u) for the linearized one; T = 0.  A piston that withdraws faster
  than the medium can follow (beyond its tension limit) leaves it: the face
  is then a free surface at the tension limit (FLAG_SEPARATED).
"""

from __future__ import annotations

import math


from ..kernel import unmanaged_apart, unmanaged_inline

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
VELOCITY = 5    # prescribed normal velocity (a piston: constant or a history)
BOUNDARY_KINDS = {"wall": WALL, "free": FREE, "pressure": STRESS, "transmitting": TRANSMIT,
                  "symmetry": SYMMETRY, "velocity": VELOCITY}
#: the kinds :func:`boundary_decay` is compiled for: every one, except in a step compiled for the kinds of
#: one case (``kernel.specialised``: the forms it does not use are not compiled; a face of another kind fails)
BOUNDARY_FORMS = (WALL, FREE, STRESS, TRANSMIT, SYMMETRY, VELOCITY)
from .nonlinear import _max_density, _wave_speeds, density_at_stress, path_stress, wave_function
from .shear import shear_impedance


@unmanaged_apart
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
        R, ok = density_at_stress(mat, rho, q[Q.S], rs, sigma_b, _max_density(mat, rho, 0.0))
        f = wave_function(mat, rho, q[Q.S], rs, R)[0]
        U = q[Q.U] - side * f
        head, tail = _wave_speeds(mat, q, R, U, -side)
    zs = shear_impedance(mat[L.SHEAR_MODULUS], R)
    V = q[Q.V] - side * q[Q.TAU] / zs if zs > 0.0 else q[Q.V]
    Q.store_result(out, U, sigma_b, V, 0.0, R, R, U, head, tail, head, tail, flag, 0)


@unmanaged_apart
def velocity_boundary(kind, q, mat, side, u_b, out):
    """Decay at a face moving with the prescribed normal velocity u_b (a piston, free slip).

    The wave into the medium takes its velocity to U = u_b: across it
    U = u - side f(R) (2.10), so the contact density R solves f(R) = side (u -
    u_b) (f increases with R: a shock for a piston pushing in, a fan for one
    withdrawing), found by Newton's method safeguarded by bisection; Sigma
    is the path stress (2.7), (2.10) at R.  Linearized: Sigma = sigma + side
    Z (u_b - u).  Where that Sigma would exceed the tension limit (the
    piston withdraws faster than the medium follows), the medium leaves the
    piston: the stress boundary at the limit (FLAG_SEPARATED, U the medium's).
    """
    rho = q[Q.RHO]
    rs = q[Q.RHO_STAR]
    p, c2 = pressure_c2(mat, rho, rs)
    a2 = longitudinal_speed2(mat, rho, c2)
    sig0 = q[Q.S] - p
    lim = L.NO_BOUND
    pc = mat[L.P_CUT]
    if pc > -L.NO_BOUND:
        lim = -pc
    target = side * (q[Q.U] - u_b)  # the velocity drop f the wave must carry
    if kind == LINEARIZED:
        z = rho * math.sqrt(a2)
        sig = sig0 + side * z * (u_b - q[Q.U])
        if sig > lim:
            stress_boundary(kind, q, mat, side, lim, out)
            return
        R = acoustic_density(rho, a2, sig0, sig, mat[L.RHO_MAX])
        head = q[Q.U] - side * math.sqrt(a2)
        tail = head
    else:
        if target == 0.0:
            R = rho
        else:
            if target > 0.0:  # compression: R in (rho, rmax)
                lo = rho
                hi = _max_density(mat, rho, 0.0)
                d = rho * target / math.sqrt(a2)  # the acoustic compression (at least a few ulp)
                R = rho + (d if d > 1e-14 * rho else 1e-14 * rho)
                for _ in range(200):  # an upper bracket
                    if R >= hi or wave_function(mat, rho, q[Q.S], rs, R)[0] >= target:
                        break
                    lo = R
                    R = rho + 2.0 * (R - rho)
                if R > hi:
                    R = hi
            else:  # expansion: R in (1e-12 rho, rho); beyond the tension limit the medium separates
                lo = 1e-12 * rho
                hi = rho
                R_lim = density_at_stress(mat, rho, q[Q.S], rs, lim, rho)[0] if lim < L.NO_BOUND else lo
                if R_lim > lo:
                    lo = R_lim
                if wave_function(mat, rho, q[Q.S], rs, lo)[0] > target:
                    stress_boundary(kind, q, mat, side, lim if lim < L.NO_BOUND else 0.0, out)
                    return
                R = rho * math.exp(target / math.sqrt(a2))
            scale = abs(q[Q.U]) + abs(u_b) + math.sqrt(a2)
            for _ in range(200):
                if not (lo < R < hi):
                    R = 0.5 * (lo + hi)
                f, df = wave_function(mat, rho, q[Q.S], rs, R)
                g = f - target
                if abs(g) <= 1e-13 * scale:
                    break
                if g > 0.0:
                    hi = R
                else:
                    lo = R
                if hi - lo <= 1e-15 * hi:
                    break
                R = R - g / df if df > 0.0 else 0.5 * (lo + hi)
        sig = path_stress(mat, rho, q[Q.S], rs, R)[0]
        head, tail = _wave_speeds(mat, q, R, u_b, -side)
    zs = shear_impedance(mat[L.SHEAR_MODULUS], R)
    V = q[Q.V] - side * q[Q.TAU] / zs if zs > 0.0 else q[Q.V]
    Q.store_result(out, u_b, sig, V, 0.0, R, R, u_b, head, tail, head, tail, Q.FLAG_OK, 0)


@unmanaged_apart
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


@unmanaged_inline
def boundary_decay(kind, bkind, q, work, mat, side, sigma_b, out):
    """Decay at a boundary face of kind ``bkind`` (WALL ... SYMMETRY) for the medium's state q.

    ``work`` is a state vector the wall's mirror (or, transmitting, the copy)
    is built in; ``sigma_b`` the prescribed value: the normal stress of a
    STRESS face, the normal velocity (along +r, +x or +y) of a VELOCITY face.
    The 1D and 2D schemes both call this.
    """
    # (each ``X in BOUNDARY_FORMS`` is a constant: numba keeps only one of its branches, kernel.specialised)
    if bkind == WALL or bkind == SYMMETRY:
        if WALL in BOUNDARY_FORMS or SYMMETRY in BOUNDARY_FORMS:
            wall_boundary(kind, q, work, mat, side, out)
        else:
            out[Q.OUT_FLAG] = Q.FLAG_FAILED
    elif bkind == FREE:
        if FREE in BOUNDARY_FORMS:
            stress_boundary(kind, q, mat, side, 0.0, out)
        else:
            out[Q.OUT_FLAG] = Q.FLAG_FAILED
    elif bkind == STRESS:
        if STRESS in BOUNDARY_FORMS:
            stress_boundary(kind, q, mat, side, sigma_b, out)
        else:
            out[Q.OUT_FLAG] = Q.FLAG_FAILED
    elif bkind == VELOCITY:
        if VELOCITY in BOUNDARY_FORMS:
            velocity_boundary(kind, q, mat, side, sigma_b, out)
        else:
            out[Q.OUT_FLAG] = Q.FLAG_FAILED
    else:  # transmitting: the acoustic decay with a copy of the state
        if TRANSMIT in BOUNDARY_FORMS:
            for k in range(Q.NQ):
                work[k] = q[k]
            linearized(q, work, mat, mat, out)
        else:
            out[Q.OUT_FLAG] = Q.FLAG_FAILED
