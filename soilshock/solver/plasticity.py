"""Deviator update by (1.2) and return to the yield surface.

Shared by the 1D and 2D solvers.  Prandtl-Reuss flow, perfectly plastic with
the pressure-dependent limit Y(p): after the elastic (trial) update, if the
Mises intensity J = sqrt(3/2 S:S) exceeds Y(p), the deviator is scaled back
radially to J = Y (the lambda > 0 branch of (1.2)).
"""

from __future__ import annotations

import math

from ..kernel import unmanaged

from ..materials.strength import yield_stress


@unmanaged
def _intensity2_1d(nu, srr, stt):
    """J^2 = 3/2 S:S of the 1D deviator (see :func:`intensity_1d`)."""
    if nu == 1:
        szz = -(srr + stt)
        return 1.5 * (srr * srr + stt * stt + szz * szz)
    return 1.5 * (srr * srr + 2.0 * stt * stt)


@unmanaged
def intensity_1d(nu, srr, stt):
    """J = sqrt(3/2 S:S) of the 1D deviator (s_rr, s_tt).

    Planar: s_tt stands for both transverse components (s_yy = s_zz);
    spherical: s_tt = s_thth = s_phph; cylindrical: s_zz = -(s_rr + s_tt).
    """
    return math.sqrt(_intensity2_1d(nu, srr, stt))


@unmanaged
def radial_return_1d(mat, nu, p, srr, stt):
    """Deviator on or inside the yield surface; returns (srr, stt, yielded)."""
    Y = yield_stress(mat, p)
    if _intensity2_1d(nu, srr, stt) <= Y * Y:  # inside: no square root needed
        return srr, stt, False
    J = intensity_1d(nu, srr, stt)
    k = Y / J if J > 0.0 else 0.0
    return srr * k, stt * k, True
