"""An independent exact Riemann solver for a polytropic barotropic gas.

p = kappa rho^gamma, c^2 = gamma p / rho.  Written from the textbook relations,
not from soilshock: the rarefaction integral is analytic,
int c/rho drho = 2 (c - c_k)/(gamma - 1), the shock branch is Rankine-Hugoniot
[u]^2 = [p][1/rho].  Used to check the fluid limit (mu = 0) of the solvers.
"""

from __future__ import annotations

import math

from scipy.optimize import brentq


def _rho_of_p(kappa, gamma, p):
    return (p / kappa) ** (1.0 / gamma)


def _f(kappa, gamma, rho_k, p):
    """Velocity drop across the wave of a side taken from rho_k to pressure p."""
    p_k = kappa * rho_k**gamma
    c_k = math.sqrt(gamma * p_k / rho_k)
    R = _rho_of_p(kappa, gamma, p)
    if p <= p_k:
        c = math.sqrt(gamma * p / R)
        return 2.0 * (c - c_k) / (gamma - 1.0)
    return math.sqrt((p - p_k) * (1.0 / rho_k - 1.0 / R))


def gas_riemann(kappa, gamma, rho_l, u_l, rho_r, u_r):
    """Contact pressure P, velocity U and densities (R_l, R_r)."""
    F = lambda p: u_r - u_l + _f(kappa, gamma, rho_l, p) + _f(kappa, gamma, rho_r, p)
    hi = kappa * max(rho_l, rho_r) ** gamma
    while F(hi) < 0:
        hi *= 2.0
    P = brentq(F, 1e-12 * hi, hi, xtol=1e-14 * hi, rtol=1e-15, maxiter=500)
    U = 0.5 * (u_l - _f(kappa, gamma, rho_l, P) + u_r + _f(kappa, gamma, rho_r, P))
    return P, U, _rho_of_p(kappa, gamma, P), _rho_of_p(kappa, gamma, P)
