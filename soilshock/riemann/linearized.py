"""Linearized (acoustic) decay of refs [6, 7] of the paper.

Each side is replaced by its acoustic approximation about the initial state:
longitudinal impedance Z = rho a, a^2 = c^2 + 4 mu/(3 rho) (2.3), so that
across the left wave  Sigma - sigma1 =  Z1 (U - u1)
across the right wave Sigma - sigma2 = -Z2 (U - u2)
(the left-rectangle approximation of the integral in (2.13)).  Densities next
to the contact from d rho = -d sigma / a^2 taken in ln rho (always positive).
Rarefaction and
shock do not differ: both are jumps at u1 - a1 and u2 + a2.  Shear by (2.14)
with the initial densities.

Tension cut-off: where a side cannot carry tension (``p_cut``), the contact
normal stress is at most -p_cut; if the sides would need more, they separate.
"""

from __future__ import annotations

import math

from ..kernel import inline_kernel, unmanaged, unmanaged_apart

from ..materials import layout as L
from ..materials.eos import pressure_c2
from ..materials.strength import longitudinal_speed2
from . import state as Q
from .shear import shear_decay, shear_impedance


@unmanaged
def tension_limit(pcut_l, pcut_r):
    """Largest normal stress a contact carries: -p_cut of the weaker side (no cut-off: +inf)."""
    lim = L.NO_BOUND
    if pcut_l > -L.NO_BOUND and -pcut_l < lim:
        lim = -pcut_l
    if pcut_r > -L.NO_BOUND and -pcut_r < lim:
        lim = -pcut_r
    return lim


@unmanaged
def contact_tension_limit(matl, matr):
    """Largest normal stress the contact of two materials carries (the tension cut-off), Pa."""
    return tension_limit(matl[L.P_CUT], matr[L.P_CUT])


@inline_kernel
def acoustic_contact(ul, sigl, zl, ur, sigr, zr, lim):
    """Contact of the acoustic decay: (U, Sigma, U_R, flag) from velocities, stresses, impedances.

    Across the left wave Sigma - sigma1 = Z1 (U - u1), across the right one
    Sigma - sigma2 = -Z2 (U - u2); beyond the tension limit ``lim`` the sides
    separate (U_R > U, Sigma = lim).
    """
    z = zl + zr
    if z > 0.0:
        # (zl sigr + zr sigl + zl zr (ur - ul)) / z and (zl ul + zr ur + sigr - sigl) / z as means
        # plus jump terms: a uniform state is its own decay to the last bit (as a rigid wall's
        # mirror decay gives it; else a state at rest between walls gets round-off forces), and
        # mirrored states give mirrored answers bit for bit
        dsig = sigr - sigl
        du = ur - ul
        dz = 0.5 * (zl - zr)
        sig = 0.5 * (sigl + sigr) + (zl * zr * du + dz * dsig) / z
        U = 0.5 * (ul + ur) + (dsig - dz * du) / z
    else:  # two media without stiffness: nothing propagates
        sig = 0.5 * (sigl + sigr)
        U = 0.5 * (ul + ur)
    if sig > lim:
        sig = lim
        U = ul + (sig - sigl) / zl if zl > 0.0 else ul
        UR = ur - (sig - sigr) / zr if zr > 0.0 else ur
        return U, sig, UR, Q.FLAG_SEPARATED
    return U, sig, U, Q.FLAG_OK


@inline_kernel
def acoustic_density(rho, a2, sig_side, sig, rho_max):
    """Density next to the contact: d rho = -d sigma / a^2 integrated as d ln rho.

    The log form keeps a strong rarefaction from giving a negative density;
    the result stays below the material's limit density ``rho_max`` (for sand
    at rest, a = 275 m/s, a strong load would otherwise give densities far
    beyond any the soil can reach).
    """
    if a2 <= 0.0:
        return rho
    x = (sig_side - sig) / (rho * a2)
    if abs(x) < 1e-3:
        # the exponential's series to x^4: its remainder x^5/120 < 1e-17 is below
        # round-off, and most faces of a run see jumps this small (a call of exp
        # costs as much as the rest of the acoustic decay)
        R = rho * (1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0)))))
    else:
        R = rho * math.exp(min(x, 700.0))
    if rho_max > rho:
        R = min(R, rho + (rho_max - rho) * (1.0 - 1e-6))
    return R


@inline_kernel
def acoustic(rl, ul, vl, sigl, taul, a2l, mul, rr, ur, vr, sigr, taur, a2r, mur, lim, rmax_l, rmax_r):
    """The acoustic decay from scalars: (U, Sigma, V, T, R_L, R_R, U_R, flag).

    ``a2`` are the squared longitudinal speeds at the initial states, ``mu``
    the shear moduli, ``lim`` the tension limit of the contact, ``rmax`` the
    limit densities of the two materials.  :func:`linearized` calls it; the 1D
    kernel calls its two parts (it needs neither the shear nor, at a face, more
    than one of the two densities).
    """
    zl = rl * math.sqrt(a2l)
    zr = rr * math.sqrt(a2r)
    U, sig, UR, flag = acoustic_contact(ul, sigl, zl, ur, sigr, zr, lim)
    # a side much softer than the other (a near vacuum) is compressed by many times its own
    # rho a^2, where e^x means nothing: at most 1e6 times the denser side, as the nonlinear
    # decay searches (else 1e300 kg/m^3, whose pressure overflows)
    big = 1e6 * (rl if rl > rr else rr)
    RL = acoustic_density(rl, a2l, sigl, sig, rmax_l if rmax_l < big else big)
    RR = acoustic_density(rr, a2r, sigr, sig, rmax_r if rmax_r < big else big)
    if flag == Q.FLAG_SEPARATED:
        V = vl
        T = 0.0
    else:
        V, T = shear_decay(shear_impedance(mul, rl), shear_impedance(mur, rr), vl, vr, taul, taur)
    return U, sig, V, T, RL, RR, UR, flag


@unmanaged_apart
def linearized(ql, qr, matl, matr, out):
    """Acoustic decay of the discontinuity between states ``ql`` and ``qr``.

    Parameters
    ----------
    ql, qr : float64[NQ]
        Side states (layout :mod:`soilshock.riemann.state`).
    matl, matr : float64[:]
        Material parameter vectors.
    out : float64[NOUT]
        Result (written).
    """
    rl = ql[Q.RHO]
    rr = qr[Q.RHO]
    pl, c2l = pressure_c2(matl, rl, ql[Q.RHO_STAR])
    pr, c2r = pressure_c2(matr, rr, qr[Q.RHO_STAR])
    a2l = longitudinal_speed2(matl, rl, c2l)
    a2r = longitudinal_speed2(matr, rr, c2r)
    U, sig, V, T, RL, RR, UR, flag = acoustic(
        rl, ql[Q.U], ql[Q.V], ql[Q.S] - pl, ql[Q.TAU], a2l, matl[L.SHEAR_MODULUS],
        rr, qr[Q.U], qr[Q.V], qr[Q.S] - pr, qr[Q.TAU], a2r, matr[L.SHEAR_MODULUS],
        contact_tension_limit(matl, matr), matl[L.RHO_MAX], matr[L.RHO_MAX])
    wl = ql[Q.U] - math.sqrt(a2l)
    wr = qr[Q.U] + math.sqrt(a2r)
    Q.store_result(out, U, sig, V, T, RL, RR, UR, wl, wl, wr, wr, flag, 0)
