"""The paper's nonlinear decay: rarefaction or shock on each side, (2.10)-(2.14).

Longitudinal waves (rho, u, sigma) as in barotropic gas dynamics with the
longitudinal speed a^2 = c^2 + 4 mu/(3 rho) (2.3); the decay is elastic
(lambda = 0), plasticity is left to the corrector of the scheme.  Along the
wave of side k the normal stress is (2.7), (2.10)

    Sigma_k(R) = s_k - P_k(R) - (4 mu_k / 3) ln(R / rho_k),

with P_k(R) = p(R; rho*_k) (compaction memory: unloading branch below rho*_k,
loading beyond).  The contact velocity from the left side is

    U = u1 + int_R^rho1 a(z)/z dz                 (R < rho1, rarefaction)
    U = u1 - sqrt((sigma1 - Sigma)(1/rho1 - 1/R))  (R > rho1, shock)

-- the shock branch corrected as in seed-notes erratum 1 (the printed
formula has the units of a mass flux) -- and likewise from the right with the
signs turned.  The contact condition (2.13), U_left(Sigma) = U_right(Sigma),
is one monotone equation in Sigma, solved by Newton's method safeguarded by
bisection inside a bracket, so it cannot diverge; the inner inversions
R_k(Sigma) are safeguarded the same way.  Shear by (2.14) with the contact
densities R^I, R^V.

::

          left wave            contact             right wave
     (RW fan or SW)       U, Sigma, V, T        (RW fan or SW)
        \\ \\ \\                  |                     /
         \\ \\ \\   R_left         |    R_right         /
   rho1,u1 \\\\\\                  |                   /   rho2,u2
   ---------------------------- x0 --------------------------------
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..materials import layout as L
from ..materials.eos import pressure_c2, separation_density
from . import state as Q
from .linearized import contact_tension_limit, linearized
from .shear import shear_decay, shear_impedance

# 4-point Gauss-Legendre on [-1, 1]
_GL_X = np.array([-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526])
_GL_W = np.array([0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538])

MAX_OUTER = 200
MAX_INNER = 200
REL_TOL = 1e-13


@njit(cache=True)
def path_stress(mat, rho_k, s_k, rs_k, R):
    """Sigma_k(R) along the elastic wave path (2.10) and a^2(R) there."""
    p, c2 = pressure_c2(mat, R, rs_k)
    mu = mat[L.SHEAR_MODULUS]
    sig = s_k - p - (4.0 * mu / 3.0) * math.log(R / rho_k)
    return sig, c2 + 4.0 * mu / (3.0 * R)


@njit(cache=True)
def fan_integral(mat, rho_k, rs_k, R):
    """int_R^rho_k a(z)/z dz for R < rho_k.

    Composite Gauss-Legendre in ln z on the smooth part of the branch; below
    the separation density (tension cut-off: c = 0, a^2 = 4 mu/(3 z)) the
    integral is closed: 2 sqrt(4 mu/3) (R^-1/2 - z_sep^-1/2).  Splitting
    there keeps the integral, and so the contact equation, smooth in R.
    """
    total = 0.0
    if mat[L.P_CUT] > -L.NO_BOUND:
        z_sep = separation_density(mat, rs_k)
        if z_sep > R:
            top = z_sep if z_sep < rho_k else rho_k
            k = math.sqrt(4.0 * mat[L.SHEAR_MODULUS] / 3.0)
            total += 2.0 * k * (1.0 / math.sqrt(R) - 1.0 / math.sqrt(top))
            if top >= rho_k:
                return total
            R = top
    return total + _smooth_fan_integral(mat, rho_k, rs_k, R)


@njit(cache=True)
def _smooth_fan_integral(mat, rho_k, rs_k, R):
    x0 = math.log(R)
    x1 = math.log(rho_k)
    span = x1 - x0
    n = 1 + int(span * 16.0)
    if n > 64:
        n = 64
    h = span / n
    mu43 = 4.0 * mat[L.SHEAR_MODULUS] / 3.0
    total = 0.0
    for j in range(n):
        mid = x0 + (j + 0.5) * h
        for g in range(4):
            z = math.exp(mid + 0.5 * h * _GL_X[g])
            c2 = pressure_c2(mat, z, rs_k)[1]
            total += _GL_W[g] * math.sqrt(c2 + mu43 / z)
    return 0.5 * h * total


@njit(cache=True)
def wave_function(mat, rho_k, s_k, rs_k, R):
    """f_k(R) and df/dR: the velocity drop across the wave of side k, (2.10).

    f < 0 for a rarefaction (R < rho_k), f > 0 for a shock (R > rho_k); the
    left contact velocity is u1 - f_1, the right one u2 + f_2.
    """
    sig, a2 = path_stress(mat, rho_k, s_k, rs_k, R)
    if R < rho_k:
        return -fan_integral(mat, rho_k, rs_k, R), math.sqrt(a2) / R
    sig_k = s_k - pressure_c2(mat, rho_k, rs_k)[0]
    dsig = sig_k - sig
    dv = 1.0 / rho_k - 1.0 / R
    prod = dsig * dv
    if prod <= 0.0:
        return 0.0, math.sqrt(a2) / rho_k
    f = math.sqrt(prod)
    return f, (a2 * dv + dsig / (R * R)) / (2.0 * f)


@njit(cache=True)
def density_at_stress(mat, rho_k, s_k, rs_k, target, rmax):
    """Invert Sigma_k(R) = target on the wave path of side k (safeguarded Newton).

    Returns (R, reached): reached is False when the path cannot attain that
    tension (it saturates, e.g. a fluid at its cut-off); R is then the
    smallest density tried.
    """
    sig0, a20 = path_stress(mat, rho_k, s_k, rs_k, rho_k)
    if target == sig0:
        return rho_k, True
    scale = abs(sig0) + rho_k * a20
    if target < sig0:  # compression: R in (rho_k, rmax)
        lo = rho_k
        hi = rho_k * (1.0 + (sig0 - target) / (rho_k * a20)) * 1.5
        if hi > rmax:
            hi = rmax
        for _ in range(200):
            if path_stress(mat, rho_k, s_k, rs_k, hi)[0] <= target or hi >= rmax:
                break
            hi = lo + 2.0 * (hi - lo)
            if hi > rmax:
                hi = rmax
    else:  # expansion: R in (rmin, rho_k)
        hi = rho_k
        rmin = 1e-12 * rho_k
        lo = rho_k * math.exp(-(target - sig0) / (rho_k * a20)) * 0.5
        if lo < rmin:
            lo = rmin
        for _ in range(200):
            if path_stress(mat, rho_k, s_k, rs_k, lo)[0] >= target or lo <= rmin:
                break
            lo = max(rmin, 0.25 * lo)
        if path_stress(mat, rho_k, s_k, rs_k, lo)[0] < target:
            return lo, False
    # Newton inside [lo, hi]; Sigma_k decreases with R (dSigma/dR = -a^2)
    R = rho_k * (1.0 + (sig0 - target) / (rho_k * a20))
    if not (lo < R < hi):
        R = 0.5 * (lo + hi)
    for _ in range(MAX_INNER):
        sig, a2 = path_stress(mat, rho_k, s_k, rs_k, R)
        g = sig - target
        if abs(g) <= REL_TOL * scale:
            return R, True
        if g > 0.0:
            lo = R
        else:
            hi = R
        if hi - lo <= 1e-15 * hi:
            return R, True
        Rn = R + g / a2 if a2 > 0.0 else -1.0
        if not (lo < Rn < hi):
            Rn = 0.5 * (lo + hi)
        R = Rn
    return R, True


@njit(cache=True)
def _max_density(mat, rho_k):
    r = mat[L.RHO_MAX]
    if r >= L.NO_BOUND:
        return 1e6 * rho_k
    return rho_k + (r - rho_k) * (1.0 - 1e-12)


@njit(cache=True)
def _contact_mismatch(ql, qr, matl, matr, sig):
    """F(Sigma) = u2 - u1 + f1(R1(Sigma)) + f2(R2(Sigma)) (2.13) and dF/dSigma."""
    rl = ql[Q.RHO]
    rr = qr[Q.RHO]
    RL, okl = density_at_stress(matl, rl, ql[Q.S], ql[Q.RHO_STAR], sig, _max_density(matl, rl))
    RR, okr = density_at_stress(matr, rr, qr[Q.S], qr[Q.RHO_STAR], sig, _max_density(matr, rr))
    fl, dfl = wave_function(matl, rl, ql[Q.S], ql[Q.RHO_STAR], RL)
    fr, dfr = wave_function(matr, rr, qr[Q.S], qr[Q.RHO_STAR], RR)
    a2l = path_stress(matl, rl, ql[Q.S], ql[Q.RHO_STAR], RL)[1]
    a2r = path_stress(matr, rr, qr[Q.S], qr[Q.RHO_STAR], RR)[1]
    F = qr[Q.U] - ql[Q.U] + fl + fr
    dF = 0.0
    if a2l > 0.0:
        dF -= dfl / a2l
    if a2r > 0.0:
        dF -= dfr / a2r
    return F, dF, RL, RR, fl, fr


@njit(cache=True)
def _wave_speeds(mat, q, R, U, side):
    """Front and back speeds of the wave of one side (side -1 left, +1 right)."""
    rho = q[Q.RHO]
    sk = q[Q.S]
    rs = q[Q.RHO_STAR]
    sig0, a20 = path_stress(mat, rho, sk, rs, rho)
    a0 = math.sqrt(a20)
    if R > rho:  # shock: D = u -/+ m / rho, m^2 = [sigma]/[1/rho]
        sig, a2 = path_stress(mat, rho, sk, rs, R)
        dv = 1.0 / rho - 1.0 / R
        m = math.sqrt((sig0 - sig) / dv) if dv > 0.0 and sig0 > sig else rho * a0
        d = q[Q.U] + side * m / rho
        return d, d
    a = math.sqrt(path_stress(mat, rho, sk, rs, R)[1])
    return q[Q.U] + side * a0, U + side * a


@njit(cache=True)
def nonlinear(ql, qr, matl, matr, out):
    """Nonlinear decay (2.10)-(2.14) of the discontinuity between ``ql`` and ``qr``.

    Same signature and result layout as :func:`~.linearized.linearized`.
    """
    # start from the acoustic solution: second-order close for small jumps
    linearized(ql, qr, matl, matr, out)
    sig = out[Q.OUT_SIGMA]
    rl = ql[Q.RHO]
    rr = qr[Q.RHO]
    sig_l0, a2l = path_stress(matl, rl, ql[Q.S], ql[Q.RHO_STAR], rl)
    sig_r0, a2r = path_stress(matr, rr, qr[Q.S], qr[Q.RHO_STAR], rr)
    zsum = rl * math.sqrt(a2l) + rr * math.sqrt(a2r)
    pscale = abs(sig_l0) + abs(sig_r0) + rl * a2l + rr * a2r
    uscale = abs(ql[Q.U]) + abs(qr[Q.U]) + math.sqrt(a2l) + math.sqrt(a2r)
    # largest tension: the cut-off, or what the paths can reach at all
    top = contact_tension_limit(matl, matr)
    t_l = path_stress(matl, rl, ql[Q.S], ql[Q.RHO_STAR], 1e-12 * rl)[0]
    t_r = path_stress(matr, rr, qr[Q.S], qr[Q.RHO_STAR], 1e-12 * rr)[0]
    if t_l < top:
        top = t_l
    if t_r < top:
        top = t_r
    if sig > top:
        sig = top
    F, dF, RL, RR, fl, fr = _contact_mismatch(ql, qr, matl, matr, sig)
    # bracket the root: F decreases with Sigma
    step = abs(F) * zsum + 1e-9 * pscale
    if F > 0.0:
        lo = sig
        hi = sig
        Fhi = F
        separated = False
        for _ in range(MAX_OUTER):
            if hi >= top:
                separated = True
                break
            hi = hi + step
            if hi > top:
                hi = top
            Fhi = _contact_mismatch(ql, qr, matl, matr, hi)[0]
            if Fhi <= 0.0:
                break
            lo = hi
            step *= 2.0
        if separated and Fhi > 0.0:
            Fs, dFs, RL, RR, fl, fr = _contact_mismatch(ql, qr, matl, matr, top)
            _finish(ql, qr, matl, matr, top, RL, RR, ql[Q.U] - fl, qr[Q.U] + fr, Q.FLAG_SEPARATED, 0, out)
            return
    else:
        hi = sig
        lo = sig
        for _ in range(MAX_OUTER):
            lo = lo - step
            if _contact_mismatch(ql, qr, matl, matr, lo)[0] >= 0.0:
                break
            hi = lo
            step *= 2.0
    # safeguarded Newton in [lo, hi] (F(lo) >= 0 >= F(hi))
    if not (lo <= sig <= hi):
        sig = 0.5 * (lo + hi)
    flag = Q.FLAG_FAILED
    it = 0
    for it in range(1, MAX_OUTER + 1):
        F, dF, RL, RR, fl, fr = _contact_mismatch(ql, qr, matl, matr, sig)
        if abs(F) <= REL_TOL * uscale:
            flag = Q.FLAG_OK
            break
        if F > 0.0:
            lo = sig
        else:
            hi = sig
        if hi - lo <= REL_TOL * pscale:
            flag = Q.FLAG_OK
            break
        sn = sig - F / dF if dF < 0.0 else lo - 1.0
        if not (lo < sn < hi):
            sn = 0.5 * (lo + hi)
        sig = sn
    U = 0.5 * ((ql[Q.U] - fl) + (qr[Q.U] + fr))
    _finish(ql, qr, matl, matr, sig, RL, RR, U, U, flag, it, out)


@njit(cache=True)
def _finish(ql, qr, matl, matr, sig, RL, RR, U, UR, flag, it, out):
    if flag == Q.FLAG_SEPARATED:
        V = ql[Q.V]
        T = 0.0
    else:
        V, T = shear_decay(shear_impedance(matl[L.SHEAR_MODULUS], RL),
                           shear_impedance(matr[L.SHEAR_MODULUS], RR),
                           ql[Q.V], qr[Q.V], ql[Q.TAU], qr[Q.TAU])
    lh, lt = _wave_speeds(matl, ql, RL, U, -1.0)
    rh, rt = _wave_speeds(matr, qr, RR, UR, 1.0)
    Q.store_result(out, U, sig, V, T, RL, RR, UR, lh, lt, rh, rt, flag, it)
