"""Deviator update by (1.2) and return to the yield surface.

Shared by the 1D and 2D solvers (:func:`radial_return`).  Prandtl-Reuss
flow, perfectly plastic with the pressure-dependent limit Y(p): after the
elastic (trial) update, if the Mises intensity J = sqrt(3/2 S:S) exceeds
Y(p), the deviator is scaled back radially to J = Y (the lambda > 0 branch
of (1.2)).
"""

from __future__ import annotations

import math

from ...kernel import unmanaged

from ...materials.strength import yield_stress


@unmanaged
def radial_return(mat, p, s1, s2, s3, s12):
    """Deviator (s1, s2, s3, s12) on or inside the yield surface: (s1, s2, s3, s12, yielded).

    s1, s2, s3 are the normal components along three orthogonal directions
    (2D: xx, yy and the out-of-plane zz or hoop thth), s12 the one shear
    component; J = sqrt(3/2 S:S) = sqrt(3/2 (s1^2 + s2^2 + s3^2 + 2 s12^2)).
    The 1D and 2D schemes both return through this function.
    """
    Y = yield_stress(mat, p)
    j2 = 1.5 * (s1 * s1 + s2 * s2 + s3 * s3 + 2.0 * s12 * s12)
    if j2 <= Y * Y:  # inside: no square root needed
        return s1, s2, s3, s12, False
    J = math.sqrt(j2)
    k = Y / J if J > 0.0 else 0.0
    return s1 * k, s2 * k, s3 * k, s12 * k, True


@unmanaged
def _third_1d(nu, srr, stt):
    """The third normal deviator of the 1D state (s_rr, s_tt).

    Planar: s_tt stands for both transverse components (s_yy = s_zz);
    spherical: s_phph = s_thth; cylindrical (plane strain): s_zz = -(s_rr + s_tt).
    """
    return -(srr + stt) if nu == 1 else stt


@unmanaged
def intensity_1d(nu, srr, stt):
    """J = sqrt(3/2 S:S) of the 1D deviator (s_rr, s_tt)."""
    s3 = _third_1d(nu, srr, stt)
    return math.sqrt(1.5 * (srr * srr + stt * stt + s3 * s3))


@unmanaged
def radial_return_1d(mat, nu, p, srr, stt):
    """Deviator on or inside the yield surface; returns (srr, stt, yielded)."""
    srr, stt, _, _, yielded = radial_return(mat, p, srr, stt, _third_1d(nu, srr, stt), 0.0)
    return srr, stt, yielded
