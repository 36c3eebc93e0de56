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
is one monotone equation F(Sigma) = 0, solved to REL_TOL (in F, and in each
inversion R_k(Sigma) of a wave path).  Shear by (2.14) with the contact
densities R^I, R^V.

Solution.  The 1D scheme calls this at every face, and most faces are
uniform or nearly so; the kernel is built for that:

* the same longitudinal state on both sides (and the same material) is its
  own decay, returned at once -- unless it is in tension beyond the cut-off;
* then the fast path (_contact_newton): Newton's method on the two contact
  densities at once, from the acoustic ones, with no inversion of a wave
  path, its steps accepted unevaluated where the paths' quadratic models
  put the residual well inside the tolerances; states that differ by
  round-off take linear waves.  It settles most faces of a flow in one
  evaluation, and declines (near separation, out of range, slow) to
* Newton's method in Sigma from the acoustic solution, which is
  second-order close: for round-off jumps its first evaluation meets the
  tolerance, for a smooth flow one step does.  Its iterates are put where the
  left wave path reaches (Sigma = Sigma_1(R1) after a step in R1), so only
  the right side needs an inversion (unless the left side is much the
  stiffer); inversions start from the previous iterate with a
  curvature-corrected Newton step; short fans are integrated with cheaper
  rules that are as accurate (the "Short fans" note below), from end values
  already at hand; the path values at rho_k and at R are computed once;
* when that does not settle within MAX_FAST steps -- or an inversion misses
  its tolerance (a path that saturates, the limit density), or the root lies
  beyond the largest tension the paths reach -- the robust solver takes
  over: bracket the root, then Newton safeguarded by bisection inside the
  bracket, so it cannot diverge; its inversions are safeguarded the same way
  (density_at_stress).

The media separate (FLAG_SEPARATED) when F > 0 at the largest tension the
contact carries: the cut-off, or what the wave paths reach at all.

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
from ..kernel import inline_kernel, unmanaged, unmanaged_apart

from ..materials import layout as L
from ..materials.eos import pressure_c2, separation_density, unloading_speed2
from . import state as Q
from .linearized import acoustic_contact, tension_limit
from .shear import shear_decay, shear_impedance

# 4-point Gauss-Legendre on [-1, 1]
_GL_X = np.array([-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526])
_GL_W = np.array([0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538])

MAX_OUTER = 200
MAX_INNER = 200
MAX_FAST = 10  # Newton steps (inversion, contact equation) before the safeguarded solvers
REL_TOL = 1e-13


# Every array handed to a kernel that is not inlined costs two atomic
# reference-count updates (~10 ns, as much as a linear EOS): the small kernels
# the decay calls per evaluation are inlined, and the others take scalars
# where they can.
@inline_kernel
def path_stress(mat, rho_k, s_k, rs_k, R):
    """Sigma_k(R) along the elastic wave path (2.10) and a^2(R) there."""
    p, c2 = pressure_c2(mat, R, rs_k)
    mu = mat[L.SHEAR_MODULUS]
    sig = s_k - p - (4.0 * mu / 3.0) * math.log(R / rho_k)
    return sig, c2 + 4.0 * mu / (3.0 * R)


@unmanaged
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


@unmanaged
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


@unmanaged
def wave_function(mat, rho_k, s_k, rs_k, R):
    """f_k(R) and df/dR: the velocity drop across the wave of side k, (2.10).

    f < 0 for a rarefaction (R < rho_k), f > 0 for a shock (R > rho_k); the
    left contact velocity is u1 - f_1, the right one u2 + f_2.
    """
    sig, a2 = path_stress(mat, rho_k, s_k, rs_k, R)
    if R < rho_k:
        return -fan_integral(mat, rho_k, rs_k, R), math.sqrt(a2) / R
    return _shock_function(rho_k, s_k - pressure_c2(mat, rho_k, rs_k)[0], R, sig, a2)


@inline_kernel
def _shock_function(rho_k, sig_k, R, sig, a2):
    """The shock branch of :func:`wave_function` (R >= rho_k), given sigma_k and the path values at R."""
    dsig = sig_k - sig
    dv = 1.0 / rho_k - 1.0 / R
    prod = dsig * dv
    if prod <= 0.0:
        return 0.0, math.sqrt(a2) / rho_k
    f = math.sqrt(prod)
    return f, (a2 * dv + dsig / (R * R)) / (2.0 * f)


@unmanaged_apart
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


@inline_kernel
def _max_density(mat, rho_k, rho_other=0.0):
    """Largest density a compression of side k is searched to: below the material's limit density.

    Without a limit density, 1e6 times the denser of the two sides
    (``rho_other`` the other side's density; 0 at a boundary): the contact
    density of a medium next to a near vacuum is many times the vacuum's
    own (TNT products at 1600 kg/m^3 against 1e-6 kg/m^3 of them compress the
    light side 2.5e6-fold; a bound of 1e6 times its own density made that
    decay fail), and in the vacuum limit it tends to zero, not to infinity.
    """
    r = mat[L.RHO_MAX]
    if r >= L.NO_BOUND:
        return 1e6 * (rho_k if rho_k > rho_other else rho_other)
    return rho_k + (r - rho_k) * (1.0 - 1e-12)


# --------------------------------------------------------------------------
# the decay
#
# A side of the decay is its material vector and the tuple (rho_k, s_k,
# rho*_k, sigma_k, a_k^2, rmax_k, a2x_k) of its constants: sigma_k and a_k^2
# the path values at rho_k, a2x_k the a^2 at rho_k on the branch an expansion
# from rho_k follows (see _side).  A point of its wave path is
# (R, Sigma_k(R), a^2(R), f_k(R)).  Carrying these spares the EOS calls the
# kernel used to repeat (the path at rho_k in every inversion, the path at R
# again for dF and for the wave speeds) and lets each evaluation start from
# the last one.  (The tuples hold no arrays: an array in a tuple passed
# between kernels costs atomic reference counting at every call.)
# --------------------------------------------------------------------------
_A2X_CLIPPED = -1.0  # the expansion from rho_k is at the tension cut-off from the start (c = 0)
_A2X_UNKNOWN = -2.0  # not computed (the acoustic guess has a shock on this side)


@inline_kernel
def _side(mat, q, p0, c20, expands, rho_other):
    """The side tuple of state ``q``, given p and c^2 there (an EOS call if it expands from rho_k = rho*_k)."""
    rho = q[Q.RHO]
    s = q[Q.S]
    rs = q[Q.RHO_STAR]
    mu = mat[L.SHEAR_MODULUS]
    # the numbers path_stress(mat, rho, s, rs, rho) gives (its log term is 0 there)
    sig0 = s - p0
    a20 = c20 + 4.0 * mu / (3.0 * rho)
    pc = mat[L.P_CUT]
    if int(mat[L.UNLOAD_KIND]) == L.UNLOAD_REVERSIBLE or rho < rs:
        # the expansion stays on the branch of rho_k; it is all at the cut-off if rho_k is
        # (p never falls below p_cut, and p decreases along the expansion)
        a2x = _A2X_CLIPPED if (c20 == 0.0 and p0 <= pc) else a20
    elif rho == rs:
        # rho_k = rho*_k: the path at rho_k is on the loading curve, an expansion on the
        # unloading branch from p_L(rho*), whose sound speed there is C_u(rho*)
        if p0 <= pc:
            a2x = _A2X_CLIPPED
        elif expands:
            a2x = unloading_speed2(mat, rs) + 4.0 * mu / (3.0 * rho)
        else:
            a2x = _A2X_UNKNOWN
    else:
        a2x = _A2X_UNKNOWN
    return (rho, s, rs, sig0, a20, _max_density(mat, rho, rho_other), a2x)


@inline_kernel
def _same_material(matl, matr):
    """The two parameter vectors are equal (the same material on both sides)."""
    n = matl.shape[0]
    if matr.shape[0] != n:
        return False
    for i in range(n):
        if matl[i] != matr[i]:
            return False
    return True


@inline_kernel
def _density_step(R, g, a2, Rq, a2q):
    """Newton step d for Sigma_k(R + d) = Sigma_k(R) - g, with the path's curvature.

    dSigma/dR = -a^2; the curvature -da^2/dR is taken from the secant of a^2
    through (Rq, a2q), another point of the same branch (Rq = R: none), so
    that Sigma(R + d) = Sigma(R) - a^2 d - (da^2/dR) d^2/2.  The correction is
    dropped when it is not small (a kink of the path between the points).
    nan when a^2 = 0 (no step).
    """
    if not a2 > 0.0:
        return math.nan
    d = g / a2
    if Rq != R:
        c = 0.5 * (a2 - a2q) / (R - Rq) * d * d / a2
        if abs(c) < 0.5 * abs(d):
            d -= c
    return d


@inline_kernel
def _newton_density(mat, side, target, Rp, sp, a2p, Rq, a2q):
    """Newton for Sigma_k(R) = target from a point (Rp, sp, a2p) of the path: (R, Sigma_k(R), a^2(R), ok).

    The tolerance is that of :func:`density_at_stress`.  The steps are those
    of :func:`_density_step` (curvature through the last two points, the first
    time through (Rq, a2q)): the start and the targets of the outer iteration
    are close, and this makes one path evaluation do where plain Newton takes
    two.  A step out of the bracket (from the signs of Sigma - target; at
    first (rho_k, rmax) in compression, (1e-12 rho_k, rho_k) in expansion)
    bisects it, and so does, inside a bracket, a step that is not half the one
    before the last (Newton creeping, e.g. toward the limit density of a
    shock adiabat; as rtsafe does).  Not ok when MAX_FAST steps do not
    converge (the target may be out of reach); the caller then takes the
    safeguarded inversion.
    """
    rho_k, s_k, rs_k, sig0, a20, rmax, a2x = side
    tol = REL_TOL * (abs(sig0) + rho_k * a20)
    compression = target < sig0
    if compression:
        lo = rho_k
        hi = rmax
    else:
        lo = 1e-12 * rho_k
        hi = rho_k
    bracketed = False  # both ends evaluated (rho_k is one)
    R = Rp
    g = sp - target
    a2 = a2p
    dx = hi - lo
    for _ in range(MAX_FAST):
        Rn = R + _density_step(R, g, a2, Rq, a2q)
        dx_old = dx
        if not (lo < Rn < hi) or (bracketed and 2.0 * abs(Rn - R) > abs(dx_old)):
            Rn = 0.5 * (lo + hi)
        dx = Rn - R
        Rq = R
        a2q = a2
        R = Rn
        sig, a2 = path_stress(mat, rho_k, s_k, rs_k, R)
        g = sig - target
        if abs(g) <= tol:
            return R, sig, a2, True
        if g > 0.0:  # Sigma decreases with R
            lo = R
            bracketed = bracketed or not compression
        else:
            hi = R
            bracketed = bracketed or compression
    return R, 0.0, 0.0, False


# Short fans.  fan_integral takes the integral of a(z)/z dz = a(e^x) dx over
# ln(rho_k/R) = H with the 4-point Gauss rule on panels of at most 1/16; that
# is accurate to 1e-14 only if the integrand varies on a scale lambda >= 1/4
# in x = ln z, i.e. |d^k a/dx^k| <= a lambda^-k (its error is then
# (H/lambda)^8 / 1.8e9).  Under the same bound these cheaper rules, over an
# interval of length h, are as accurate relative to the integral itself (the
# error in velocity is h times smaller still):
#
#   rule (new EOS calls)                  relative error        used for
#   trapezoid on the end values (0)       (h/lambda)^2 / 12     h^3 <= 7.5e-15 H  (1e-14 of the fan)
#   midpoint (1)                          (h/lambda)^2 / 24     h <= 1.2e-7       (7e-15)
#   Simpson on the end values (1)         (h/lambda)^4 / 2880   h <= 5e-4         (6e-15)
#   2-point Gauss (2)                     (h/lambda)^4 / 4320   h <= 5e-4         (4e-15)
#   4-point Lobatto on the end values (2) (h/lambda)^6 * 6.6e-7 h <= 1e-2         (3e-15)
#   3-point Gauss (3)                     (h/lambda)^6 * 5.0e-7 h <= 1e-2         (2e-15)
#
# The end values: a(R) is known (the inversion ends with the path at R), and
# so is a at the previous point R' of the iteration, which is on the same
# smooth branch: the fan to R is the fan to R' plus the integral over
# [R, R'] -- a short one once the iteration converges.  a(rho_k) is a2x of
# the side when that is on the fan's branch; the Gauss rules need no end values.
_FAN_TRAPEZOID = 7.5e-15
_FAN_MIDPOINT = 1.2e-7
_FAN_SHORT = 5e-4
_FAN_MEDIUM = 1e-2


@inline_kernel
def _fan_speed(mat, rs_k, mu43, z):
    """a(z) on the fan (unloading branch of rho*_k, or the loading curve)."""
    return math.sqrt(pressure_c2(mat, z, rs_k)[1] + mu43 / z)


@inline_kernel
def _lobatto(mat, rs_k, mu43, za, aa, ab, h, H):
    """int a dx over [ln za, ln za + h] (h > 0, within a fan of length H) from the end values aa, ab.

    -1.0 when h is too long for these rules.
    """
    if h * h * h <= _FAN_TRAPEZOID * H:
        return 0.5 * h * (aa + ab)
    if h <= _FAN_SHORT:
        return (h / 6.0) * (aa + ab + 4.0 * _fan_speed(mat, rs_k, mu43, za * math.exp(0.5 * h)))
    if h <= _FAN_MEDIUM:
        zm = za * math.exp(0.5 * h)
        e = math.exp(0.5 * h / math.sqrt(5.0))
        inner = _fan_speed(mat, rs_k, mu43, zm / e) + _fan_speed(mat, rs_k, mu43, zm * e)
        return (h / 12.0) * (aa + ab + 5.0 * inner)
    return -1.0


@unmanaged_apart
def _fan_value(mat, side, R, a2, last):
    """f_k(R) = -fan_integral(R) for R < rho_k, given a^2(R) and the previous point ``last``."""
    rho_k, s_k, rs_k, sig0, a20, rmax, a2x = side
    mu = mat[L.SHEAR_MODULUS]
    if a2x == _A2X_CLIPPED:  # all of the fan at the cut-off: the closed form of fan_integral
        k = math.sqrt(4.0 * mu / 3.0)
        return -2.0 * k * (1.0 / math.sqrt(R) - 1.0 / math.sqrt(rho_k))
    cutoff = mat[L.P_CUT] > -L.NO_BOUND
    if cutoff and not a2 > 4.0 * mu / (3.0 * R):
        # c = 0 at R: the fan may reach the cut-off, the general integral splits there
        return -fan_integral(mat, rho_k, rs_k, R)
    # c > 0 at R: p(R) >= p_cut, so the whole fan is above the separation density
    # (p increases along the branch) and the integrand is smooth
    H = math.log(rho_k / R)
    a = math.sqrt(a2)
    mu43 = 4.0 * mu / 3.0
    Rp, sp, a2p, fp = last
    if Rp < rho_k and Rp != R and fp == fp and (not cutoff or a2p > 4.0 * mu / (3.0 * Rp)):
        # from the previous fan point (fp = nan: a point without its f), if the step is
        # shorter than the fan (else f is the small difference of two larger numbers)
        ap = math.sqrt(a2p)
        if Rp > R:
            h = math.log(Rp / R)
            inc = _lobatto(mat, rs_k, mu43, R, a, ap, h, H) if h < H else -1.0
            if inc < 0.0 and h < 0.5 * H:  # a long step, still shorter than the fan
                inc = _smooth_fan_integral(mat, Rp, rs_k, R)
            if inc >= 0.0:
                return fp - inc
        else:
            h = math.log(R / Rp)
            inc = _lobatto(mat, rs_k, mu43, Rp, ap, a, h, H) if h < H else -1.0
            if inc < 0.0 and h < 0.5 * H:
                inc = _smooth_fan_integral(mat, R, rs_k, Rp)
            if inc >= 0.0:
                return fp + inc
    if H > _FAN_MEDIUM:
        return -_smooth_fan_integral(mat, rho_k, rs_k, R)
    if a2x >= 0.0:  # a(rho_k) on the fan's branch
        return -_lobatto(mat, rs_k, mu43, R, a, math.sqrt(a2x), H, H)
    zm = math.sqrt(R * rho_k)  # the midpoint in ln z
    if H <= _FAN_MIDPOINT:
        return -H * _fan_speed(mat, rs_k, mu43, zm)
    if H <= _FAN_SHORT:
        e = math.exp(0.5 * H / math.sqrt(3.0))
        return -0.5 * H * (_fan_speed(mat, rs_k, mu43, zm / e) + _fan_speed(mat, rs_k, mu43, zm * e))
    e = math.exp(0.5 * H * math.sqrt(0.6))
    outer = _fan_speed(mat, rs_k, mu43, zm / e) + _fan_speed(mat, rs_k, mu43, zm * e)
    return -0.5 * H * ((5.0 / 9.0) * outer + (8.0 / 9.0) * _fan_speed(mat, rs_k, mu43, zm))


@inline_kernel
def _branch_slope(mat, side, expands):
    """a^2 at rho_k on the branch the path leaves rho_k by (-1: not known)."""
    if not expands:
        return side[4]
    a2x = side[6]
    if a2x >= 0.0:
        return a2x
    if a2x == _A2X_CLIPPED:
        return 4.0 * mat[L.SHEAR_MODULUS] / (3.0 * side[0])
    return -1.0


@inline_kernel
def _wave_point(mat, side, R, sig, a2, last):
    """The point (R, Sigma_k(R), a^2(R), f_k(R)) of the wave of a side and df/dR, the path at R given."""
    rho_k = side[0]
    if R < rho_k:
        return (R, sig, a2, _fan_value(mat, side, R, a2, last)), math.sqrt(a2) / R
    f, df = _shock_function(rho_k, side[3], R, sig, a2)
    return (R, sig, a2, f), df


@inline_kernel
def _wave_at(mat, side, target, last):
    """The wave of a side taken to the contact stress ``target``: (point, df/dR, clean).

    Newton starts from the nearer (in stress) of the initial point and the
    point ``last`` of the previous evaluation: the outer iteration moves the
    target by less and less, so one or two path evaluations do.  clean: the
    inversion met its tolerance (False where the path saturates or R reaches
    the limit density -- there the safeguarded :func:`density_at_stress`
    gives the value).
    """
    rho_k, s_k, rs_k, sig0, a20, rmax, a2x = side
    tol = REL_TOL * (abs(sig0) + rho_k * a20)
    Rp, sp, a2p, fp = last
    if abs(target - sig0) <= tol:
        # the states differ by round-off: the linear wave meets the tolerance of the
        # inversion (its second-order error is far below it) and keeps the sign of f,
        # on which separation at the cut-off turns
        a2 = _branch_slope(mat, side, target > sig0)
        if not a2 > 0.0:
            a2 = a20
        if a2 > 0.0:
            a = math.sqrt(a2)
            return (rho_k + (sig0 - target) / a2, target, a2, (sig0 - target) / (rho_k * a)), a / rho_k, True
        R, sig, a2, clean = rho_k, sig0, a20, True
    else:
        expands = target > sig0
        a2b = _branch_slope(mat, side, expands)
        if Rp != rho_k and abs(target - sp) < abs(target - sig0) and a2p > 0.0:
            # from the previous point, with rho_k for the curvature if on the same side
            Rs, ss, a2s = Rp, sp, a2p
            Rq, a2q = (rho_k, a2b) if a2b > 0.0 and (Rp < rho_k) == expands else (Rp, a2p)
        else:
            Rs, ss, a2s = rho_k, sig0, (a2b if a2b > 0.0 else a20)
            Rq, a2q = rho_k, a20
        R, sig, a2, clean = _newton_density(mat, side, target, Rs, ss, a2s, Rq, a2q)
        if not clean:
            R, reached = density_at_stress(mat, rho_k, s_k, rs_k, target, rmax)
            sig, a2 = path_stress(mat, rho_k, s_k, rs_k, R)
            clean = reached and abs(sig - target) <= tol
    point, df = _wave_point(mat, side, R, sig, a2, last)
    return point, df, clean


@inline_kernel
def _mismatch_of(ul, ur, pl, dfl, pr, dfr):
    """F = u2 - u1 + f1 + f2 (2.13) and dF/dSigma from the two wave points (dR/dSigma = -1/a^2)."""
    F = ur - ul + pl[3] + pr[3]
    dF = 0.0
    if pl[2] > 0.0:
        dF -= dfl / pl[2]
    if pr[2] > 0.0:
        dF -= dfr / pr[2]
    return F, dF


@unmanaged_apart
def _mismatch(ul, ur, matl, matr, left, right, twin, sig, last_l, last_r):
    """F(Sigma) = u2 - u1 + f1(R1(Sigma)) + f2(R2(Sigma)) (2.13), dF/dSigma, and the two wave points.

    Returns (F, dF, point_l, point_r, clean).  twin: the two sides differ in
    their velocities only (same material, rho, s, rho*), so do their waves.
    """
    pl, dfl, okl = _wave_at(matl, left, sig, last_l)
    if twin:
        pr, dfr, okr = pl, dfl, okl
    else:
        pr, dfr, okr = _wave_at(matr, right, sig, last_r)
    F, dF = _mismatch_of(ul, ur, pl, dfl, pr, dfr)
    return F, dF, pl, pr, okl and okr


@unmanaged_apart
def _mismatch_left(ul, ur, matl, matr, left, right, twin, RL, sL, a2L, last_l, last_r):
    """F and dF at Sigma = Sigma_1(RL), the left path at RL given: no inversion on the left.

    Returns (F, dF, point_l, point_r, clean) like :func:`_mismatch`.
    """
    pl, dfl = _wave_point(matl, left, RL, sL, a2L, last_l)
    if twin:
        pr, dfr, okr = pl, dfl, True
    else:
        pr, dfr, okr = _wave_at(matr, right, sL, last_r)
    F, dF = _mismatch_of(ul, ur, pl, dfl, pr, dfr)
    return F, dF, pl, pr, okr


@inline_kernel
def _evaluate(ul, ur, matl, matr, left, right, twin, lim, sn, pl, pr, Rq, a2q, a2_step):
    """F near Sigma = sn, from the current left point pl: (Sigma, F, dF, point_l, point_r, clean).

    For a small step (a strain of the left side below 1e-2) the left density
    is moved by the curvature-corrected Newton step from pl (slope a2_step,
    curvature through (Rq, a2q)) and Sigma is the left path's stress there, if
    that is within a tenth of the step of sn (the path is that close to its
    quadratic model).  Otherwise -- or if that density leaves
    (1e-12 rho_1, rmax_1) or that stress exceeds the cut-off, or a2_step <= 0
    -- the two sides are inverted at sn itself, the left one from that
    evaluation if made.
    """
    last_l = pl
    if sn < lim and a2_step > 0.0 and abs(pl[1] - sn) <= 1e-2 * pl[0] * a2_step:
        R = pl[0]
        RL = R + _density_step(R, pl[1] - sn, a2_step, Rq, a2q)
        if 1e-12 * left[0] < RL < left[5]:
            sL, a2L = path_stress(matl, left[0], left[1], left[2], RL)
            if sL <= lim and abs(sL - sn) <= 0.1 * abs(pl[1] - sn):
                F, dF, pl, pr, clean = _mismatch_left(ul, ur, matl, matr, left, right, twin, RL, sL, a2L, pl, pr)
                return sL, F, dF, pl, pr, clean
            last_l = (RL, sL, a2L, math.nan)  # a start for the inversion, not for a fan increment
    F, dF, pl, pr, clean = _mismatch(ul, ur, matl, matr, left, right, twin, sn, last_l, pr)
    return sn, F, dF, pl, pr, clean


@inline_kernel
def _speeds(u, rho, sig0, a20, R, sig, a2, U, side):
    """Front and back speeds of the wave of one side (side -1 left, +1 right), path values given."""
    a0 = math.sqrt(a20)
    if R > rho:  # shock: D = u -/+ m / rho, m^2 = [sigma]/[1/rho]
        dv = 1.0 / rho - 1.0 / R
        m = math.sqrt((sig0 - sig) / dv) if dv > 0.0 and sig0 > sig else rho * a0
        d = u + side * m / rho
        return d, d
    return u + side * a0, U + side * math.sqrt(a2)


@unmanaged
def _wave_speeds(mat, q, R, U, side):
    """Front and back speeds of the wave of one side (side -1 left, +1 right)."""
    rho = q[Q.RHO]
    sig0, a20 = path_stress(mat, rho, q[Q.S], q[Q.RHO_STAR], rho)
    sig, a2 = path_stress(mat, rho, q[Q.S], q[Q.RHO_STAR], R)
    return _speeds(q[Q.U], rho, sig0, a20, R, sig, a2, U, float(side))  # (float: one specialisation)


@inline_kernel
def _result(ul, ur, vl, vr, taul, taur, mul, mur, left, right, pl, pr, flag):
    """(U, V, T, U_R, wave speeds) of the decay with wave points ``pl``, ``pr``."""
    RL = pl[0]
    RR = pr[0]
    if flag == Q.FLAG_SEPARATED:
        U = ul - pl[3]
        UR = ur + pr[3]
        V = vl
        T = 0.0
    else:
        U = 0.5 * ((ul - pl[3]) + (ur + pr[3]))
        UR = U
        V, T = shear_decay(shear_impedance(mul, RL), shear_impedance(mur, RR), vl, vr, taul, taur)
    lh, lt = _speeds(ul, left[0], left[3], left[4], RL, pl[1], pl[2], U, -1.0)
    rh, rt = _speeds(ur, right[0], right[3], right[4], RR, pr[1], pr[2], UR, 1.0)
    return U, V, T, UR, lh, lt, rh, rt


# --------------------------------------------------------------------------
# The fast path: Newton on the two contact densities.
#
# The contact equations are two in the densities R1, R2 next to the contact,
#
#     G(R1, R2) = Sigma_1(R1) - Sigma_2(R2) = 0        (the stress is continuous)
#     F(R1, R2) = u2 - u1 + f1(R1) + f2(R2) = 0        (2.13)
#
# and Newton's method on both at once needs no inversion of a wave path: an
# iteration is one evaluation of each path (independent, so the processor
# overlaps them) and its wave function.  From the acoustic densities it
# converges quadratically; most faces of a smooth flow are then done after
# one evaluation: the Newton step from it is accepted unevaluated when the
# quadratic terms of the paths' models there are well inside the tolerances
# (see ACCEPT).  It declines -- and the solver below starts afresh -- where
# the contact may carry the tension limit (separation), an iterate leaves the
# densities the paths allow, or it does not converge in MAX_CONTACT steps.
# Tolerances are those of the solver below: F to REL_TOL * uscale, each
# side's stress to its inversion tolerance REL_TOL (|sigma_k| + rho_k a_k^2)
# of Sigma, which is the softer side's stress (their mean for sides of like
# stiffness).
#
# Accepting a step unevaluated.  Each path is modelled to second order about
# its last point P, Sigma_k(R + d) = Sigma_k - a^2 d - (a^2)' d^2/2 and
# f_k(R + d) = f_k + f_k' d + f_k'' d^2/2, the second derivatives being the
# secants of a^2 and f_k' through an earlier point of the same smooth piece of
# the wave (the initial state at first, with the slope of its branch).  The
# end of the step is accepted when the quadratic terms of both sides are
# below ACCEPT times the tolerances, and its values are the linear model's
# (a^2 too, by its secant: it sets the speed of a fan's tail).
# The model is not trusted -- the step is evaluated -- where a wave may change
# its smooth piece between these points: it crosses its initial density
# (rarefaction/shock; loading/unloading at rho_k = rho*_k), the compaction
# memory rho*_k, or comes near the tension cut-off (p_cut, where c^2 jumps to
# 0).  A kink the model cannot see is a knot of a tabulated loading curve (a
# jump of dc^2/drho): there the secant averages the curvatures on both sides,
# which ACCEPT leaves room for.
# --------------------------------------------------------------------------
MAX_CONTACT = 6
ACCEPT = 0.25


@inline_kernel
def _model_terms(mat, side, R, a2, df, prev, d):
    """Quadratic terms (of Sigma_k, of f_k) of the path's model for the step d from R (inf: no model).

    prev = (R', a^2(R'), f_k'(R')) an earlier point; see the notes above.
    """
    rho_k, s_k, rs_k, sig0, a20, rmax, a2x = side
    Rp, a2p, dfp = prev
    Rn = R + d
    expands = R < rho_k
    if R == rho_k or R == Rp or (Rn < rho_k) != expands or (Rp != rho_k and (Rp < rho_k) != expands):
        return math.inf, math.inf  # rarefaction and shock, loading and unloading meet at rho_k
    if (Rp < rs_k) != (R < rs_k) or (Rn < rs_k) != (R < rs_k):
        return math.inf, math.inf  # the wave reaches the loading curve (or leaves it) in between
    if mat[L.P_CUT] > -L.NO_BOUND:
        mu43 = 4.0 * mat[L.SHEAR_MODULUS] / 3.0
        if not (a2 > mu43 / R and a2p > mu43 / Rp):
            return math.inf, math.inf  # at the cut-off
        if d < 0.0:  # expanding: p falls by c^2 |d| < a^2 |d|
            p = pressure_c2(mat, R, rs_k)[0]
            if p - mat[L.P_CUT] <= 2.0 * a2 * abs(d):
                return math.inf, math.inf
    h = 0.5 * d * d / (R - Rp)
    return abs((a2 - a2p) * h), abs((df - dfp) * h)


@inline_kernel
def _contact_newton(ul, ur, matl, matr, left, right, twin, lim, sig, a2bl, a2br, ftol):
    """The fast path (see the notes above): (ok, Sigma, point_l, point_r, evaluations).

    ``sig`` is the acoustic Sigma, a2bl and a2br the a^2 of the branches
    its waves leave the initial states by.
    """
    rl, sl, rsl, sig_l0, a2l0, rmaxl, _ = left
    rr, sr, rsr, sig_r0, a2r0, rmaxr, _ = right
    pl = (rl, sig_l0, a2l0, 0.0)
    pr = (rr, sig_r0, a2r0, 0.0)
    if not (sig < lim and a2bl > 0.0 and a2br > 0.0):
        return False, sig, pl, pr, 0
    tol_l = REL_TOL * (abs(sig_l0) + rl * a2l0)
    tol_r = REL_TOL * (abs(sig_r0) + rr * a2r0)
    stol = min(tol_l, tol_r)
    # Sigma: the softer side's, each point then within its tolerance of it if
    # |G| <= gtol; between sides of like stiffness their mean (a choice by the
    # smaller tolerance would flip with round-off there, and Sigma with it, by
    # up to the tolerance)
    if tol_l <= 0.5 * tol_r:
        wl = 1.0
        gtol = tol_r
    elif tol_r <= 0.5 * tol_l:
        wl = 0.0
        gtol = tol_l
    else:
        wl = 0.5
        gtol = 2.0 * stol
    if abs(sig - sig_l0) <= tol_l and abs(sig - sig_r0) <= tol_r:
        # the states differ by round-off: the linear waves of _wave_at (their
        # second-order error is far below the tolerance), with the slopes of their branches
        zl = rl * math.sqrt(a2bl)
        zr = rr * math.sqrt(a2br)
        sn = acoustic_contact(ul, sig_l0, zl, ur, sig_r0, zr, lim)[1]
        if ((sn > sig_l0) == (sig > sig_l0) and (sn > sig_r0) == (sig > sig_r0) and sn < lim
                and abs(sn - sig_l0) <= tol_l and abs(sn - sig_r0) <= tol_r):
            pl = (rl + (sig_l0 - sn) / a2bl, sn, a2bl, (sig_l0 - sn) / zl)
            pr = (rr + (sig_r0 - sn) / a2br, sn, a2br, (sig_r0 - sn) / zr)
            return True, sn, pl, pr, 1
    RL = rl + (sig_l0 - sig) / a2bl
    RR = rr + (sig_r0 - sig) / a2br
    prev_l = (rl, a2bl, math.sqrt(a2bl) / rl)
    prev_r = (rr, a2br, math.sqrt(a2br) / rr)
    for it in range(1, MAX_CONTACT + 1):
        if not (1e-12 * rl < RL < rmaxl and 1e-12 * rr < RR < rmaxr):
            break
        sL, a2L = path_stress(matl, rl, sl, rsl, RL)
        pl, dfl = _wave_point(matl, left, RL, sL, a2L, pl)
        if twin:
            sR, a2R, pr, dfr = sL, a2L, pl, dfl
        else:
            sR, a2R = path_stress(matr, rr, sr, rsr, RR)
            pr, dfr = _wave_point(matr, right, RR, sR, a2R, pr)
        sig = wl * sL + (1.0 - wl) * sR
        if not sig < lim:
            break
        F = ur - ul + pl[3] + pr[3]
        G = sL - sR
        if abs(F) <= ftol and abs(G) <= gtol:
            return True, sig, pl, pr, it
        if twin:
            if not dfl > 0.0:
                break
            dL = -0.5 * F / dfl
            dR = dL
        else:
            det = -a2L * dfr - a2R * dfl
            if not det < 0.0:
                break
            dL = (a2R * F - G * dfr) / det
            dR = (a2L * F + G * dfl) / det
        qsl, qfl = _model_terms(matl, left, RL, a2L, dfl, prev_l, dL)
        if twin:
            qsr, qfr = qsl, qfl
        else:
            qsr, qfr = _model_terms(matr, right, RR, a2R, dfr, prev_r, dR)
        if qsl + qsr <= ACCEPT * stol and qfl + qfr <= ACCEPT * ftol:
            sn = wl * (sL - a2L * dL) + (1.0 - wl) * (sR - a2R * dR)
            if sn < lim:
                # a^2 by its secant too (it sets the fan's tail speed): its error is second order
                pl = (RL + dL, sn, a2L + (a2L - prev_l[1]) / (RL - prev_l[0]) * dL, pl[3] + dfl * dL)
                if twin:
                    pr = pl
                else:
                    pr = (RR + dR, sn, a2R + (a2R - prev_r[1]) / (RR - prev_r[0]) * dR, pr[3] + dfr * dR)
                return True, sn, pl, pr, it
        prev_l = (RL, a2L, dfl)
        prev_r = (RR, a2R, dfr)
        RL += dL
        RR += dR
    return False, sig, pl, pr, 0


@inline_kernel
def linear_waves_suffice(sigl, rl, al, sigr, rr, ar, sig):
    """The contact stress sig is within the inversion tolerance of both sides' stresses (a = longitudinal speed).

    Then this decay takes both waves as linear (_wave_at): the acoustic
    decay with contact stress sig is this one to its tolerance, and a scheme
    may take it instead (from values it has at hand).  The branch a wave
    leaves its state by (loading or unloading at rho = rho*) then changes U
    and the densities by less than the tolerance too.
    """
    return (abs(sig - sigl) <= REL_TOL * (abs(sigl) + rl * al * al)
            and abs(sig - sigr) <= REL_TOL * (abs(sigr) + rr * ar * ar))


@unmanaged_apart
def nonlinear(ql, qr, matl, matr, out):
    """Nonlinear decay (2.10)-(2.14) of the discontinuity between ``ql`` and ``qr``.

    Same signature and result layout as :func:`~.linearized.linearized`
    (ITER: evaluations of the contact equation; 0 for a uniform state).
    """
    ul = ql[Q.U]
    ur = qr[Q.U]
    lim = tension_limit(matl[L.P_CUT], matr[L.P_CUT])
    twin = (ql[Q.RHO] == qr[Q.RHO] and ql[Q.S] == qr[Q.S] and ql[Q.RHO_STAR] == qr[Q.RHO_STAR]
            and _same_material(matl, matr))
    if twin and ul == ur:
        # the same longitudinal state on both sides: the exact decay is the state itself
        # (only a shear jump decays, by (2.14)) -- unless it is in tension beyond the
        # cut-off, where the media separate (the general path below gives that)
        sig0, a20 = path_stress(matl, ql[Q.RHO], ql[Q.S], ql[Q.RHO_STAR], ql[Q.RHO])
        if sig0 <= lim:
            rho = ql[Q.RHO]
            a0 = math.sqrt(a20)
            z = shear_impedance(matl[L.SHEAR_MODULUS], rho)
            V, T = shear_decay(z, z, ql[Q.V], qr[Q.V], ql[Q.TAU], qr[Q.TAU])
            Q.store_result(out, ul, sig0, V, T, rho, rho, ul, ul - a0, ul - a0, ul + a0, ul + a0, Q.FLAG_OK, 0)
            return
    rl = ql[Q.RHO]
    rr = qr[Q.RHO]
    # the acoustic solution, the Sigma of linearized.acoustic (same numbers): second-order
    # close for small jumps; its waves tell which side expands
    pl0, c2l = pressure_c2(matl, rl, ql[Q.RHO_STAR])
    pr0, c2r = pressure_c2(matr, rr, qr[Q.RHO_STAR])
    sig_l0 = ql[Q.S] - pl0
    sig_r0 = qr[Q.S] - pr0
    a2l = c2l + 4.0 * matl[L.SHEAR_MODULUS] / (3.0 * rl)
    a2r = c2r + 4.0 * matr[L.SHEAR_MODULUS] / (3.0 * rr)
    zl = rl * math.sqrt(a2l)
    zr = rr * math.sqrt(a2r)
    zsum = zl + zr
    sig = acoustic_contact(ul, sig_l0, zl, ur, sig_r0, zr, lim)[1]  # at most lim
    left = _side(matl, ql, pl0, c2l, sig > sig_l0, rr)
    right = _side(matr, qr, pr0, c2r, sig > sig_r0, rl)
    pscale = abs(sig_l0) + abs(sig_r0) + rl * a2l + rr * a2r
    uscale = abs(ul) + abs(ur) + math.sqrt(a2l) + math.sqrt(a2r)
    init_l = (rl, sig_l0, a2l, 0.0)
    init_r = (rr, sig_r0, a2r, 0.0)
    ok, fsig, fpl, fpr, fit = _contact_newton(ul, ur, matl, matr, left, right, twin, lim, sig,
                                              _branch_slope(matl, left, sig > sig_l0),
                                              _branch_slope(matr, right, sig > sig_r0), REL_TOL * uscale)
    if ok:
        U, V, T, UR, lh, lt, rh, rt = _result(ul, ur, ql[Q.V], qr[Q.V], ql[Q.TAU], qr[Q.TAU],
                                              matl[L.SHEAR_MODULUS], matr[L.SHEAR_MODULUS], left, right,
                                              fpl, fpr, Q.FLAG_OK)
        Q.store_result(out, U, fsig, V, T, fpl[0], fpr[0], UR, lh, lt, rh, rt, Q.FLAG_OK, fit)
        return
    # Newton from the acoustic guess, keeping the bracket the signs of F give
    # (F decreases with Sigma).  Each iterate is taken where the left path
    # puts it: the Newton step in Sigma is turned into one of the left density
    # (_density_step) and Sigma = Sigma_1(R1) there, so only the right side
    # needs an inversion; that iterate is within second order of the Newton
    # one, and the convergence stays quadratic (see _evaluate for when Sigma
    # is inverted on both sides instead).  The largest tension `top` of the
    # paths is not needed here: an inversion that meets its tolerance shows
    # its target is attainable (below the path's tension at 1e-12 rho_k), so
    # iterates that stay clean and below the cut-off are below `top`.
    # Anything else -- an unclean inversion, a step out of the bracket with no
    # bracket to bisect, no convergence in MAX_FAST steps -- goes to the
    # bracketing solver.
    a2b = _branch_slope(matl, left, sig > sig_l0)
    # the left density resolves Sigma to rho_1 a_1^2 * 1e-16, F needs it to
    # 1e-13 uscale times the smaller impedance: a much stiffer left side (steel
    # on gas) cannot set Sigma finely enough, and both sides are inverted
    left_steps = zl <= 30.0 * zr
    if not left_steps:
        a2b = -1.0
    # (no snapping of an acoustic Sigma within the inversion's tolerance of the left stress
    # to that stress: it made near-uniform faces noisier, by up to 1e-13 (|sigma| + rho a^2),
    # and a uniform stream on a Lagrangian grid drifted 25x more than with the inversion)
    sig, F, dF, pl, pr, clean = _evaluate(ul, ur, matl, matr, left, right, twin, lim, sig,
                                          init_l, init_r, rl, a2b, a2b)
    sig_1 = sig
    F_1 = F
    lo = -math.inf
    hi = lim
    lo_known = False
    hi_known = False
    Rq = rl  # a left point for the curvature of the next left step
    a2q = a2b
    flag = Q.FLAG_FAILED
    it = 1
    while clean and it <= MAX_FAST:
        if F > 0.0 and sig >= lim:
            # F(top) > 0, top = lim (both paths attain it): the media separate (tested
            # before convergence, as the bracketing solver does)
            flag = Q.FLAG_SEPARATED
            break
        if abs(F) <= REL_TOL * uscale:
            flag = Q.FLAG_OK
            break
        if F > 0.0:
            lo = max(lo, sig)
            lo_known = True
        else:
            hi = min(hi, sig)
            hi_known = True
        if lo_known and hi_known and hi - lo <= REL_TOL * pscale:
            flag = Q.FLAG_OK
            break
        sn = sig - F / dF if dF < 0.0 else math.nan
        if not (lo < sn < hi):
            if not hi_known and sn >= hi and lim < L.NO_BOUND:
                sn = lim  # try the cut-off itself: separation, or an upper bracket
            elif lo_known and hi_known:
                sn = 0.5 * (lo + hi)
            else:
                break
        R_now = pl[0]
        a2_now = pl[2]
        if Rq != rl and (Rq < rl) != (R_now < rl):
            Rq = R_now  # no curvature across rho_1 (the branch may change there)
        sig, F, dF, pl, pr, clean = _evaluate(ul, ur, matl, matr, left, right, twin, lim, sn,
                                              pl, pr, Rq, a2q, a2_now if left_steps else -1.0)
        Rq = R_now
        a2q = a2_now
        it += 1
    if flag == Q.FLAG_FAILED:
        sig, pl, pr, flag, it = _bracketed(ul, ur, matl, matr, left, right, twin, lim, sig_1, F_1,
                                           zsum, pscale, uscale)
    U, V, T, UR, lh, lt, rh, rt = _result(ul, ur, ql[Q.V], qr[Q.V], ql[Q.TAU], qr[Q.TAU],
                                          matl[L.SHEAR_MODULUS], matr[L.SHEAR_MODULUS], left, right,
                                          pl, pr, flag)
    Q.store_result(out, U, sig, V, T, pl[0], pr[0], UR, lh, lt, rh, rt, flag, it)


@unmanaged_apart
def _bracketed(ul, ur, matl, matr, left, right, twin, lim, sig, F, zsum, pscale, uscale):
    """The robust solver: bracket the root of F from the first iterate, then safeguarded Newton.

    ``sig`` is the first iterate (at most the cut-off ``lim``) and ``F`` the
    mismatch there.  Returns (Sigma, point_l, point_r, flag, iterations).
    """
    rl, sl, rsl, sig_l0, a2l = left[:5]
    rr, sr, rsr, sig_r0, a2r = right[:5]
    # largest tension: the cut-off, or what the paths can reach at all
    top = lim
    t_l = path_stress(matl, rl, sl, rsl, 1e-12 * rl)[0]
    t_r = path_stress(matr, rr, sr, rsr, 1e-12 * rr)[0]
    if t_l < top:
        top = t_l
    if t_r < top:
        top = t_r
    pl = (rl, sig_l0, a2l, 0.0)
    pr = (rr, sig_r0, a2r, 0.0)
    if sig > top:
        sig = top
        F = _mismatch(ul, ur, matl, matr, left, right, twin, sig, pl, pr)[0]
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
            Fhi, _, pl, pr, _ = _mismatch(ul, ur, matl, matr, left, right, twin, hi, pl, pr)
            if Fhi <= 0.0:
                break
            lo = hi
            step *= 2.0
        if separated and Fhi > 0.0:
            _, _, pl, pr, _ = _mismatch(ul, ur, matl, matr, left, right, twin, top, pl, pr)
            return top, pl, pr, Q.FLAG_SEPARATED, 0
    else:
        hi = sig
        lo = sig
        for _ in range(MAX_OUTER):
            lo = lo - step
            Flo, _, pl, pr, _ = _mismatch(ul, ur, matl, matr, left, right, twin, lo, pl, pr)
            if Flo >= 0.0:
                break
            hi = lo
            step *= 2.0
    # safeguarded Newton in [lo, hi] (F(lo) >= 0 >= F(hi))
    if not (lo <= sig <= hi):
        sig = 0.5 * (lo + hi)
    flag = Q.FLAG_FAILED
    it = 0
    for it in range(1, MAX_OUTER + 1):
        F, dF, pl, pr, _ = _mismatch(ul, ur, matl, matr, left, right, twin, sig, pl, pr)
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
    return sig, pl, pr, flag, it
