"""The state a face moving at speed w sees: the decay solution at xi = w.

Godunov's flux through a face that moves with velocity w is built from the
self-similar decay solution sampled on the face's own ray x/t = w: left or
right of the contact by the sign of U - w, inside or beyond a wave by the wave
speeds (scheme-notes, "Moving faces").  A fan that straddles the face
(transonic) is sampled by bisection on its density, which is monotone along
the fan.
"""

from __future__ import annotations

import math

from ..kernel import inline_kernel, unmanaged, unmanaged_apart

from ..materials.eos import pressure_c2
from . import state as Q
from .linearized import acoustic_density
from .nonlinear import path_stress, wave_function

FACE_RHO = 0
FACE_U = 1
FACE_SIGMA = 2
NFACE = 3


@unmanaged
def _fan(mat, q, R_end, side, xi, res):
    """Point of the fan of side (-1 left, +1 right) whose characteristic is xi."""
    rho = q[Q.RHO]
    sk = q[Q.S]
    rs = q[Q.RHO_STAR]
    lo = R_end if R_end < rho else rho
    hi = rho if R_end < rho else R_end
    # characteristic speed u -/+ a decreases (left) / increases (right) with R
    R = 0.5 * (lo + hi)
    for _ in range(60):
        R = 0.5 * (lo + hi)
        f = wave_function(mat, rho, sk, rs, R)[0]
        a = math.sqrt(path_stress(mat, rho, sk, rs, R)[1])
        u = q[Q.U] + side * f
        lam = u + side * a
        if side < 0:
            if lam > xi:
                lo = R
            else:
                hi = R
        else:
            if lam < xi:
                lo = R
            else:
                hi = R
        if hi - lo <= 1e-13 * hi:
            break
    f = wave_function(mat, rho, sk, rs, R)[0]
    res[FACE_RHO] = R
    res[FACE_U] = q[Q.U] + side * f
    res[FACE_SIGMA] = path_stress(mat, rho, sk, rs, R)[0]


@unmanaged_apart
def sample_decay(ql, qr, matl, matr, out, xi, res):
    """Write (rho, u, sigma) of the decay ``out`` at xi into ``res``.

    A ray inside a gap (the media separate) sees void: rho = 0.
    """
    U = out[Q.OUT_U]
    UR = out[Q.OUT_UR]
    if xi <= U:
        if xi < out[Q.OUT_WL_HEAD]:
            res[FACE_RHO] = ql[Q.RHO]
            res[FACE_U] = ql[Q.U]
            res[FACE_SIGMA] = ql[Q.S] - _pressure(matl, ql)
        elif xi < out[Q.OUT_WL_TAIL] and out[Q.OUT_RL] < ql[Q.RHO]:
            _fan(matl, ql, out[Q.OUT_RL], -1.0, xi, res)
        else:
            res[FACE_RHO] = out[Q.OUT_RL]
            res[FACE_U] = U
            res[FACE_SIGMA] = out[Q.OUT_SIGMA]
        return
    if xi < UR:
        res[FACE_RHO] = 0.0
        res[FACE_U] = xi
        res[FACE_SIGMA] = out[Q.OUT_SIGMA]
        return
    if xi > out[Q.OUT_WR_HEAD]:
        res[FACE_RHO] = qr[Q.RHO]
        res[FACE_U] = qr[Q.U]
        res[FACE_SIGMA] = qr[Q.S] - _pressure(matr, qr)
    elif xi > out[Q.OUT_WR_TAIL] and out[Q.OUT_RR] < qr[Q.RHO]:
        _fan(matr, qr, out[Q.OUT_RR], 1.0, xi, res)
    else:
        res[FACE_RHO] = out[Q.OUT_RR]
        res[FACE_U] = UR
        res[FACE_SIGMA] = out[Q.OUT_SIGMA]


@unmanaged
def _pressure(mat, q):
    return pressure_c2(mat, q[Q.RHO], q[Q.RHO_STAR])[0]


@inline_kernel
def acoustic_sample(w, U, UR, sig, rl, ul, sl_cell, sl, al, rmax_l, rr, ur, sr_cell, sr, ar, rmax_r):
    """(rho, u, sigma) on the ray x/t = w of an acoustic decay (waves at u1 - a1, u2 + a2).

    U, UR, sig: the decay's contact; per side the density, velocity, normal
    stress of the state itself (returned beyond the wave) and as the decay
    saw it (``sl``, ``sr``: the 1D scheme shifts it to the face), the
    longitudinal speed and the limit density.
    """
    if w <= U:
        if w < ul - al:
            return rl, ul, sl_cell
        return acoustic_density(rl, al * al, sl, sig, rmax_l), U, sig
    if w < UR:  # inside a gap: void
        return 0.0, w, sig
    if w > ur + ar:
        return rr, ur, sr_cell
    return acoustic_density(rr, ar * ar, sr, sig, rmax_r), UR, sig
