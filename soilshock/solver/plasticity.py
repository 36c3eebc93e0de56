"""Deviator update by (1.2) and return to the yield surface.

Shared by the 1D and 2D solvers.  Prandtl-Reuss flow, perfectly plastic with
the pressure-dependent limit Y(p): after the elastic (trial) update, if the
Mises intensity J = sqrt(3/2 S:S) exceeds Y(p), the deviator is scaled back
radially to J = Y (the lambda > 0 branch of (1.2)).
"""

from __future__ import annotations

import math

from numba import njit

from ..materials.strength import yield_stress


@njit(cache=True)
def intensity_1d(nu, srr, stt):
    """J = sqrt(3/2 S:S) of the 1D deviator (s_rr, s_tt).

    Planar: s_tt stands for both transverse components (s_yy = s_zz);
    spherical: s_tt = s_thth = s_phph; cylindrical: s_zz = -(s_rr + s_tt).
    """
    if nu == 1:
        szz = -(srr + stt)
        ss = srr * srr + stt * stt + szz * szz
    else:
        ss = srr * srr + 2.0 * stt * stt
    return math.sqrt(1.5 * ss)


@njit(cache=True)
def radial_return_1d(mat, nu, p, srr, stt):
    """Deviator on or inside the yield surface; returns (srr, stt, yielded)."""
    Y = yield_stress(mat, p)
    J = intensity_1d(nu, srr, stt)
    if J > Y:
        k = Y / J if J > 0.0 else 0.0
        return srr * k, stt * k, True
    return srr, stt, False
