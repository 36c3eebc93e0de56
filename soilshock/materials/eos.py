"""Barotropic equations of state p(rho; rho*) with compaction memory.

Every function here is a numba kernel of scalars and a parameter vector
``mat`` (layout in :mod:`soilshock.materials.layout`); the same functions are
called from Python with scalars for tests and plots.

Model (paper, section 1: "barotropic equation p = f(rho)"; Grigoryan soil):

* ``rho >= rho*`` (rho* = largest density reached): the *loading* curve
  p = p_L(rho), sound speed c^2 = dp_L/drho.
* ``rho < rho*``: the *unloading* branch through (rho*, p_L(rho*)), stiffer
  than loading, with sound speed C_u(rho*):

  - reversible:  p = p_L(rho)                             (no memory)
  - linear:      p = p* + C_u^2 (rho - rho*)
  - murnaghan:   p = p* + rho* C_u^2/g ((rho/rho*)^g - 1)

  with C_u(rho*)^2 = C0^2 + c_L(rho*)^2 (C0 the unloading speed at the
  initial state, seed-notes "the sand"), or C_u from a table of (rho*, C_u)
  (linear in between, never below c_L(rho*)).
* tension cut-off: p is never below ``p_cut`` (soil separates, c^2 = 0).

Detonation products: the polytropic isentrope p_H (rho/rho0)^gamma, or the
JWL isentrope through the same initial state (stiffer at low density).
"""

from __future__ import annotations

import math

from ..kernel import unmanaged

from . import layout as L


# --------------------------------------------------------------------------
# loading curves
# --------------------------------------------------------------------------
@unmanaged
def _hugoniot(rho0, A, B, rho):
    """p and dp/drho on the shock adiabat D = A + B u (from rho0, p0 = 0).

    With eps = 1 - rho0/rho the Rankine-Hugoniot relations give
    p = rho0 A^2 eps / (1 - B eps)^2.
    """
    eps = 1.0 - rho0 / rho
    if eps < 0.0:
        # in tension the adiabat has no meaning and the formula turns back
        # (a minimum at eps = -1/B): continue it by its tangent at rho0
        K = rho0 * A * A
        return K * eps, K * rho0 / (rho * rho)
    lim = (1.0 - 1e-9) / B if B > 0.0 else 1e300
    if eps > lim:
        eps = lim
    d = 1.0 - B * eps
    p = rho0 * A * A * eps / (d * d)
    dp_deps = rho0 * A * A * (1.0 + B * eps) / (d * d * d)
    return p, dp_deps * rho0 / (rho * rho)


@unmanaged
def _power_eps(M, n, rho0, rho):
    """p = M eps^n, eps = 1 - rho0/rho (sand compaction, low pressures)."""
    eps = 1.0 - rho0 / rho
    if eps <= 0.0:
        return 0.0, 0.0
    en1 = eps ** (n - 1.0)  # one power: eps^n = eps * eps^(n-1)
    return M * eps * en1, M * n * en1 * rho0 / (rho * rho)


@unmanaged
def _hermite(x0, x1, y0, m0, y1, m1, x):
    h = x1 - x0
    t = (x - x0) / h
    t2 = t * t
    t3 = t2 * t
    h00 = 2 * t3 - 3 * t2 + 1
    h10 = t3 - 2 * t2 + t
    h01 = -2 * t3 + 3 * t2
    h11 = t3 - t2
    y = h00 * y0 + h10 * h * m0 + h01 * y1 + h11 * h * m1
    dh00 = (6 * t2 - 6 * t) / h
    dh10 = (3 * t2 - 4 * t + 1)
    dh01 = (-6 * t2 + 6 * t) / h
    dh11 = (3 * t2 - 2 * t)
    dy = dh00 * y0 + dh10 * m0 + dh01 * y1 + dh11 * m1
    return y, dy


@unmanaged
def _table_hermite(mat, off, n, rho):
    """Piecewise cubic Hermite (PCHIP slopes stored) with linear extension."""
    # table stored as rho_0..rho_{n-1}, p_0.., slope_0..
    r0 = mat[off]
    rn = mat[off + n - 1]
    if rho <= r0:
        m = mat[off + 2 * n]
        return mat[off + n] + m * (rho - r0), m
    if rho >= rn:
        m = mat[off + 3 * n - 1]
        return mat[off + 2 * n - 1] + m * (rho - rn), m
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if mat[off + mid] <= rho:
            lo = mid
        else:
            hi = mid
    return _hermite(mat[off + lo], mat[off + hi], mat[off + n + lo], mat[off + 2 * n + lo],
                    mat[off + n + hi], mat[off + 2 * n + hi], rho)


@unmanaged
def loading(mat, rho):
    """Loading (virgin compression) curve: returns (p_L, c_L^2) at density rho."""
    # The linear curve is taken here, the others in a separate function: a
    # small function is inlined into the kernels that call it, and a numba
    # call that is not inlined costs more than the linear EOS itself.
    if mat[L.EOS_KIND] == L.EOS_LINEAR:
        K = mat[L.P1]
        rho0 = mat[L.RHO0]
        return K * (rho / rho0 - 1.0), K / rho0
    return _loading_curve(mat, rho)


@unmanaged
def _loading_curve(mat, rho):
    kind = int(mat[L.EOS_KIND])
    rho0 = mat[L.RHO0]
    if kind == L.EOS_POWER:
        K = mat[L.P1]
        n = mat[L.P2]
        x = rho / rho0
        return K * (x**n - 1.0), K * n * x ** (n - 1.0) / rho0
    if kind == L.EOS_HUGONIOT:
        return _hugoniot(rho0, mat[L.P1], mat[L.P2], rho)
    if kind == L.EOS_POLYTROPIC:
        pH = mat[L.P1]
        g = mat[L.P2]
        p = pH * (rho / rho0) ** g
        return p, g * p / rho
    if kind == L.EOS_TABLE:
        return _table_hermite(mat, int(mat[L.TAB_LOAD_OFF]), int(mat[L.TAB_LOAD_N]), rho)
    if kind == L.EOS_JWL:
        # JWL isentrope p = A e^(-R1 V) + B e^(-R2 V) + C V^-(omega+1), V = rho0/rho
        A = mat[L.P1]
        B = mat[L.P2]
        R1 = mat[L.P3]
        R2 = mat[L.P4]
        w1 = mat[L.P5] + 1.0
        C = mat[L.P6]
        V = rho0 / rho
        e1 = A * math.exp(-R1 * V)
        e2 = B * math.exp(-R2 * V)
        e3 = C * V ** (-w1)
        dp_dV = -R1 * e1 - R2 * e2 - w1 * e3 / V
        return e1 + e2 + e3, -dp_dV * V / rho
    # EOS_SAND: power law to rho1, C1 cubic bridge, shock adiabat from rho4
    M = mat[L.P1]
    n = mat[L.P2]
    A = mat[L.P3]
    B = mat[L.P4]
    rho1 = mat[L.P5]
    rho4 = mat[L.P6]
    if rho <= rho1:
        return _power_eps(M, n, rho0, rho)
    if rho >= rho4:
        return _hugoniot(rho0, A, B, rho)
    p1, m1 = _power_eps(M, n, rho0, rho1)
    p4, m4 = _hugoniot(rho0, A, B, rho4)
    return _hermite(rho1, rho4, p1, m1, p4, m4, rho)


@unmanaged
def unloading_speed2(mat, rho_star):
    """C_u(rho*)^2, the sound speed squared at the top of an unloading branch."""
    return _unloading_speed2(mat, rho_star, loading(mat, rho_star)[1])


@unmanaged
def _unloading_speed2(mat, rho_star, cl2):
    """C_u(rho*)^2 given c_L(rho*)^2 = cl2 (the loading curve's, evaluated once by the caller)."""
    n = int(mat[L.TAB_UNLOAD_N])
    if n > 0:
        off = int(mat[L.TAB_UNLOAD_OFF])
        if rho_star <= mat[off]:
            c = mat[off + n]
        elif rho_star >= mat[off + n - 1]:
            c = mat[off + 2 * n - 1]
        else:
            i = 0
            while mat[off + i + 1] < rho_star:
                i += 1
            w = (rho_star - mat[off + i]) / (mat[off + i + 1] - mat[off + i])
            c = (1.0 - w) * mat[off + n + i] + w * mat[off + n + i + 1]
        # beyond the table the loading curve may stiffen past it: unloading is
        # never softer than loading (inside the table this is checked at build)
        return max(c * c, cl2)
    C0 = mat[L.UNLOAD_C0]
    return C0 * C0 + cl2


@unmanaged
def pressure_c2(mat, rho, rho_star):
    """Pressure and sound speed squared c^2 = dp/drho on the branch in use.

    ``rho_star`` is the largest density the material point has reached; for
    rho >= rho_star the loading curve is in use (and on that branch the point
    will raise rho_star), otherwise the unloading branch from rho_star.
    """
    ukind = int(mat[L.UNLOAD_KIND])
    if ukind == L.UNLOAD_REVERSIBLE or rho >= rho_star:
        p, c2 = loading(mat, rho)
        pc = mat[L.P_CUT]
        if p < pc:
            return pc, 0.0
        return p, c2
    return _unloading(mat, rho, rho_star, ukind)


@unmanaged
def _unloading(mat, rho, rho_star, ukind):
    """The unloading branch below rho* (with the cut-off)."""
    ps, cl2 = loading(mat, rho_star)  # once: p_L(rho*) and, for C_u, c_L(rho*)^2
    cu2 = _unloading_speed2(mat, rho_star, cl2)
    if ukind == L.UNLOAD_LINEAR:
        p = ps + cu2 * (rho - rho_star)
        c2 = cu2
    else:
        g = mat[L.UNLOAD_GAMMA]
        x = rho / rho_star
        xg1 = x ** (g - 1.0)  # one power: x^g = x * x^(g-1)
        p = ps + rho_star * cu2 / g * (x * xg1 - 1.0)
        c2 = cu2 * xg1
    pc = mat[L.P_CUT]
    if p < pc:
        return pc, 0.0
    return p, c2


@unmanaged
def pressure(mat, rho, rho_star):
    return pressure_c2(mat, rho, rho_star)[0]


@unmanaged
def sound_speed2(mat, rho, rho_star):
    return pressure_c2(mat, rho, rho_star)[1]


@unmanaged
def separation_density(mat, rho_star):
    """Density at which the branch from rho_star reaches the tension cut-off.

    Below it the material has separated (p = p_cut, c = 0).  Returns 0.0 when
    the cut-off is not reached for rho > 0, rho_star when it is reached there.
    Closed form on the linear and Murnaghan unloading branches; bisection on
    a reversible loading curve.
    """
    pc = mat[L.P_CUT]
    if pc <= -L.NO_BOUND:
        return 0.0
    ps = pressure_c2(mat, rho_star, rho_star)[0]
    if ps <= pc:
        return rho_star
    ukind = int(mat[L.UNLOAD_KIND])
    if ukind == L.UNLOAD_LINEAR:
        r = rho_star + (pc - ps) / unloading_speed2(mat, rho_star)
        return r if r > 0.0 else 0.0
    if ukind == L.UNLOAD_MURNAGHAN:
        g = mat[L.UNLOAD_GAMMA]
        x = 1.0 + g * (pc - ps) / (rho_star * unloading_speed2(mat, rho_star))
        return rho_star * x ** (1.0 / g) if x > 0.0 else 0.0
    lo = 1e-12 * rho_star
    if pressure_c2(mat, lo, rho_star)[0] > pc:
        return 0.0
    hi = rho_star
    for _ in range(100):  # p is monotone on the branch: bisection cannot fail
        mid = 0.5 * (lo + hi)
        if pressure_c2(mat, mid, rho_star)[0] > pc:
            hi = mid
        else:
            lo = mid
    return hi
