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


@unmanaged
def _cut_eigenvalues(l1, l2, l3, c):
    """The three eigenvalues of a traceless deviator projected onto {l_k <= c} keeping the trace (c >= 0).

    The closest point (in the deviatoric plane) of the set: the eigenvalues above c are set to c,
    the excess shared equally by the others; repeated while one of those rises above c (at most
    twice; with c = 0 the deviator vanishes).
    """
    cut1 = l1 > c
    cut2 = l2 > c
    cut3 = l3 > c
    for _ in range(3):
        excess = 0.0
        n_free = 0
        if cut1:
            excess += l1 - c
        else:
            n_free += 1
        if cut2:
            excess += l2 - c
        else:
            n_free += 1
        if cut3:
            excess += l3 - c
        else:
            n_free += 1
        if n_free == 0:
            return 0.0, 0.0, 0.0
        d = excess / n_free
        m1 = c if cut1 else l1 + d
        m2 = c if cut2 else l2 + d
        m3 = c if cut3 else l3 + d
        if m1 <= c and m2 <= c and m3 <= c:
            return m1, m2, m3
        cut1 = cut1 or m1 > c
        cut2 = cut2 or m2 > c
        cut3 = cut3 or m3 > c
    return 0.0, 0.0, 0.0


@unmanaged
def principal_tension_cutoff(p, p_cut, s1, s2, s3, s12):
    """The deviator (s1, s2, s3, s12) with no principal stress above the tension cut-off: (s1, s2, s3, s12, cut).

    The stress is sigma = s - p I; the soil takes no principal tension beyond its cut-off,
    sigma_k <= -p_cut, i.e. the deviator's eigenvalues s_k <= p - p_cut (p >= p_cut by the EOS).
    (s1, s2, s12) is the in-plane part (2D: xx, yy, xy), s3 the out-of-plane or hoop component,
    a principal value itself.  The pressure is the EOS's (a barotropic medium: no plastic volume
    change), so the return is in the deviator only: its eigenvalues are projected onto
    s_k <= p - p_cut keeping the trace zero (:func:`_cut_eigenvalues`), the principal directions
    kept.  At p = p_cut no deviator remains (separated soil, models.md 13.7).  A material
    without a cut-off (p_cut = -1e300) is left alone.  (docs/models.md 6, open issue 0.)
    """
    c = p - p_cut
    if not c < 1e299:
        return s1, s2, s3, s12, False
    if c < 0.0:
        c = 0.0
    # the in-plane eigenvalues and the direction of the first
    mean = 0.5 * (s1 + s2)
    half = 0.5 * (s1 - s2)
    rad = math.sqrt(half * half + s12 * s12)
    la = mean + rad
    lb = mean - rad
    if la <= c and s3 <= c:
        return s1, s2, s3, s12, False
    ma, mb, m3 = _cut_eigenvalues(la, lb, s3, c)
    # rebuild the in-plane part on the same principal axes: s = mean' I + half' (cos 2a, sin 2a)
    mean2 = 0.5 * (ma + mb)
    rad2 = 0.5 * (ma - mb)
    if rad > 0.0:
        k = rad2 / rad
        return mean2 + k * half, mean2 - k * half, m3, k * s12, True
    return mean2 + rad2, mean2 - rad2, m3, 0.0, True


@unmanaged
def principal_tension_cutoff_1d(nu, p, p_cut, srr, stt):
    """The 1D deviator (s_rr, s_tt) with no principal stress above the cut-off (:func:`principal_tension_cutoff`).

    The principal values are s_rr, s_tt and the third of :func:`_third_1d` (planar: s_tt again).
    Returns (srr, stt, cut).
    """
    s3 = _third_1d(nu, srr, stt)
    a, b, c3, _, cut = principal_tension_cutoff(p, p_cut, srr, stt, s3, 0.0)
    if nu == 1 or not cut:
        return a, b, cut
    # planar and spherical: the two transverse components are one (equal by symmetry; the projection
    # keeps equal eigenvalues equal)
    return a, 0.5 * (b + c3), cut
