"""Slow reference twins of the decay kernels, in plain Python and scipy.

Written independently of the kernels (scipy's brentq and quad instead of the
kernels' safeguarded Newton and Gauss-Legendre), so that a test comparing the
two checks the kernels' numerics.  Material curves are taken from the
:class:`~soilshock.materials.Material` methods.
"""

from __future__ import annotations

import math

from scipy.integrate import quad
from scipy.optimize import brentq

from .solution import SideState


def _side(state: SideState, mat):
    rs = state.memory(mat)
    p = mat.pressure(state.rho, rs)
    return rs, p, state.s - p


def _tension_limit(mat_left, mat_right) -> float:
    lims = [-m.tension_cutoff for m in (mat_left, mat_right) if m.tension_cutoff is not None]
    return min(lims) if lims else math.inf


def _shear(zl, zr, vl, vr, taul, taur):
    if zl + zr <= 0:
        return 0.5 * (vl + vr), 0.0
    V = (zl * vl + zr * vr + taur - taul) / (zl + zr)
    T = (zl * zr * (vr - vl) + taur * zl + taul * zr) / (zl + zr)
    return V, T


def linearized_ref(left: SideState, right: SideState, mat_left, mat_right) -> dict:
    """Acoustic decay: impedances at the initial states (refs [6, 7])."""
    out = {}
    sides = []
    for st, m in ((left, mat_left), (right, mat_right)):
        rs, p, sig = _side(st, m)
        a = m.longitudinal_speed(st.rho, rs)
        sides.append((st, m, sig, a, st.rho * a))
    (sl, ml, sigl, al, zl), (sr, mr, sigr, ar, zr) = sides
    Sigma = (zl * sigr + zr * sigl + zl * zr * (sr.u - sl.u)) / (zl + zr)
    U = (zl * sl.u + zr * sr.u + sigr - sigl) / (zl + zr)
    UR = U
    lim = _tension_limit(mat_left, mat_right)
    separated = Sigma > lim
    if separated:
        Sigma = lim
        U = sl.u + (Sigma - sigl) / zl
        UR = sr.u - (Sigma - sigr) / zr
    def density(st, m, sig0, a):
        R = st.rho * math.exp(min((sig0 - Sigma) / (st.rho * a**2), 700.0))
        return min(R, st.rho + (m.max_density - st.rho) * (1 - 1e-6)) if m.max_density < math.inf else R

    out.update(U=U, Sigma=Sigma, U_right=UR, separated=separated,
               R_left=density(sl, ml, sigl, al), R_right=density(sr, mr, sigr, ar))
    if separated:
        out.update(V=sl.v, T=0.0)
    else:
        V, T = _shear(math.sqrt(ml.shear_modulus * sl.rho), math.sqrt(mr.shear_modulus * sr.rho),
                      sl.v, sr.v, sl.tau, sr.tau)
        out.update(V=V, T=T)
    return out


class _WavePath:
    """Sigma(R) and the velocity drop f(R) on the elastic path of one side (2.10)."""

    def __init__(self, state: SideState, mat):
        self.st, self.m = state, mat
        self.rs, self.p0, self.sig0 = _side(state, mat)
        self.mu43 = 4.0 * mat.shear_modulus / 3.0

    def sigma(self, R):
        return self.st.s - self.m.pressure(R, self.rs) - self.mu43 * math.log(R / self.st.rho)

    def a(self, R):
        c = self.m.sound_speed(R, self.rs)
        return math.sqrt(c * c + self.mu43 / R)

    def f(self, R):
        rho = self.st.rho
        if R < rho:
            # int a(z)/z dz = int a(e^x) dx, x = ln z: smooth even as R -> 0
            val, _ = quad(lambda x: self.a(math.exp(x)), math.log(R), math.log(rho),
                          epsabs=0, epsrel=1e-12, limit=400)
            return -val
        prod = (self.sig0 - self.sigma(R)) * (1 / rho - 1 / R)
        return math.sqrt(max(prod, 0.0))

    def density(self, Sigma):
        """R with sigma(R) = Sigma (None when the tension cannot be reached)."""
        rho = self.st.rho
        g = lambda R: self.sigma(R) - Sigma
        if g(rho) == 0:
            return rho
        if Sigma < self.sig0:
            hi = 2 * rho
            rmax = self.m.max_density
            while g(hi) > 0:
                hi = rho + 2 * (hi - rho)
                if hi >= rmax:
                    hi = rho + (rmax - rho) * (1 - 1e-12)
                    break
            return brentq(g, rho, hi, xtol=1e-14 * rho, rtol=1e-15, maxiter=500)
        lo = 1e-12 * rho
        if g(lo) < 0:
            return None
        return brentq(g, lo, rho, xtol=1e-16 * rho, rtol=1e-15, maxiter=500)


def nonlinear_ref(left: SideState, right: SideState, mat_left, mat_right) -> dict:
    """Paper's nonlinear decay (2.10)-(2.14) by brentq on (2.13)."""
    wl, wr = _WavePath(left, mat_left), _WavePath(right, mat_right)
    top = min(_tension_limit(mat_left, mat_right), wl.sigma(1e-12 * left.rho), wr.sigma(1e-12 * right.rho))

    def F(Sigma):
        return right.u - left.u + wl.f(wl.density(Sigma)) + wr.f(wr.density(Sigma))

    if F(top) > 0:
        RL, RR = wl.density(top), wr.density(top)
        return dict(U=left.u - wl.f(RL), U_right=right.u + wr.f(RR), Sigma=top, R_left=RL, R_right=RR,
                    V=left.v, T=0.0, separated=True)
    lo = min(wl.sig0, wr.sig0) - 1.0
    step = abs(wl.sig0 - wr.sig0) + 1e6
    while F(lo) < 0:
        lo -= step
        step *= 2
    Sigma = brentq(F, lo, top, xtol=1e-9, rtol=1e-15, maxiter=1000)
    RL, RR = wl.density(Sigma), wr.density(Sigma)
    V, T = _shear(math.sqrt(mat_left.shear_modulus * RL), math.sqrt(mat_right.shear_modulus * RR),
                  left.v, right.v, left.tau, right.tau)
    U = 0.5 * (left.u - wl.f(RL) + right.u + wr.f(RR))
    return dict(U=U, U_right=U, Sigma=Sigma, R_left=RL, R_right=RR, V=V, T=T, separated=False)
