"""Second-order face states of the 2D scheme: MUSCL-Hancock (``solver.order = 2``).

The 2D form of godunov1d.kernels.muscl_hancock (docs/models.md 13.10 and
15.1).  Before the face passes, every cell (i, j):

1. **Reconstructs** rho, u_x, u_y, s_xx, s_yy, s_xy linearly.  Along each
   grid direction the derivative is the minmod of the two one-sided
   differences to the neighbours' centres (divided by the distances between
   the centres, as in 1D), read from the ghosted neighbours: at a free,
   loaded or transmitting side the edge cell repeated (zero slope), at a wall,
   the axis or a piston the mirror image.  The slope along a direction is
   zero next to another material, void (a free surface) or the empty row of
   a slide line, and every slope is zero inside a strong compressive shock
   along either direction (the flattening of 1D, ``_in_strong_shock``).  The
   two directional derivatives give the Cartesian gradient (a 2 x 2 solve
   with the unit vectors between the neighbours' centres; on a grid of
   rectangles this is the pair of directional derivatives, exactly).
2. **Advances** the state half a step with the primitive form of (1.1),
   (1.2) (erratum 4, y the radius when nu = 1):

       rho_t  = -u.grad rho - rho theta,      theta = d_x u_x + d_y u_y + nu u_y / y
       u_x,t  = -u.grad u_x + (d_x s_xx + d_y s_xy - c^2 d_x rho + nu s_xy / y) / rho
       u_y,t  = -u.grad u_y + (d_x s_xy + d_y s_yy - c^2 d_y rho + nu (s_yy - s_thth) / y) / rho
       s_xx,t = -u.grad s_xx + 2 mu (d_x u_x - theta/3) + 2 W s_xy
       s_yy,t = -u.grad s_yy + 2 mu (d_y u_y - theta/3) - 2 W s_xy
       s_xy,t = -u.grad s_xy + mu (d_y u_x + d_x u_y) + W (s_yy - s_xx)

   with W = (d_y u_x - d_x u_y)/2 the spin (the corrector's Jaumann
   rotation), c^2 = a^2 - 4 mu/(3 rho) the slope of the pressure; a
   separated cell has c^2 = 0 and mu = 0 (13.7, as in 1D).
3. **Evaluates** the reconstruction at each of its four faces' midpoints at
   the half step (the nodes moved by dt/2 with their velocities: the face's
   motion w dt/2 along the slope, as in 1D), plus dt/2 times the rates.
   Each face state gets rho* = max(rho*, rho_f), its p and a from the EOS
   and its deviator returned to Y(p); separated, it has no deviator.  The
   return takes the normal component across the face (s_xx at an i-face,
   s_yy at a j-face) and the shear as reconstructed, and the transverse and
   out-of-plane (hoop) normal components as the cell's, which stay piecewise
   constant as in the 1D predictor, so that a plane problem along x or y is
   the 1D order-2 scheme to round-off.
4. **Falls back** to first order (all four face states the cell's) if a face
   density would leave (0, rho_max).

The compaction memory rho* is piecewise constant, as in 1D, and so is the
hoop deviator s_thth in what the faces see (the return); the face states
also carry s_thth reconstructed and advanced like s_yy, for the hoop source
of the corrector.  The faces then take their decays between these
states (faces.py) without the equilibrium shift and the divergence-free
velocity increments of first order (the slopes carry both).  The corrector
takes the axisymmetric hoop source -sigma_thth A_xy at the half step too:
sigma_thth the mean of the cell's bottom and top face states' (the j-faces'
normal stresses are the ones it balances, so that a plane wave along the
axis stays the 1D one); otherwise it is unchanged.
"""

from __future__ import annotations

import math

from ...kernel import inline_kernel, unmanaged_apart
from ...materials import layout as L
from ...materials.strength import yield_stress
from ...mesh.ghosts import NG
from ..core.cellstate import AUX_A, AUX_P, eos_state, separated
from .data import RHO, RHO_STAR, STT, SXX, SXY, SYY, UX, UY

#: a cell whose neighbours' normal stresses along a grid direction differ by more than this strain
#: (times its rho a^2) in compression lies in a strong shock: its reconstruction is flat (godunov1d's value)
SHOCK_STRAIN = 0.1


@inline_kernel
def _minmod(a, b):
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@inline_kernel
def _centre(X, Y, i, j):
    return (0.25 * (X[i, j] + X[i + 1, j] + X[i + 1, j + 1] + X[i, j + 1]),
            0.25 * (Y[i, j] + Y[i + 1, j] + Y[i + 1, j + 1] + Y[i, j + 1]))


@inline_kernel
def _line(X, Y, xc, yc, im, jm, ip, jp):
    """The line through the centres of cells (im, jm) and (ip, jp) past the centre (xc, yc) of the
    cell between them: the distances to the two centres and the line's unit vector."""
    xm, ym = _centre(X, Y, im, jm)
    xp, yp = _centre(X, Y, ip, jp)
    lm = math.sqrt((xc - xm) ** 2 + (yc - ym) ** 2)
    lp = math.sqrt((xp - xc) ** 2 + (yp - yc) ** 2)
    ex = xp - xm
    ey = yp - ym
    ln = math.sqrt(ex * ex + ey * ey)
    return lm, lp, ex / ln, ey / ln


@inline_kernel
def _strong_shock(W, aux, i, j, im, jm, ip, jp, ex, ey):
    """Is cell (i, j) inside a strong compressive shock along the unit direction (ex, ey)?

    The normal velocity falls from the neighbour (im, jm) to (ip, jp) and their
    normal stresses differ by more than SHOCK_STRAIN rho a^2 (godunov1d._in_strong_shock).
    """
    un_m = W[im, jm, UX] * ex + W[im, jm, UY] * ey
    un_p = W[ip, jp, UX] * ex + W[ip, jp, UY] * ey
    if not un_p < un_m:
        return False
    sig_m = (W[im, jm, SXX] * ex * ex + 2.0 * W[im, jm, SXY] * ex * ey + W[im, jm, SYY] * ey * ey
             - aux[im, jm, AUX_P])
    sig_p = (W[ip, jp, SXX] * ex * ex + 2.0 * W[ip, jp, SXY] * ex * ey + W[ip, jp, SYY] * ey * ey
             - aux[ip, jp, AUX_P])
    a = aux[i, j, AUX_A]
    return abs(sig_p - sig_m) > SHOCK_STRAIN * W[i, j, RHO] * a * a


@inline_kernel
def _slope(W, q, i, j, im, jm, ip, jp, lm, lp):
    """minmod of the one-sided differences of W[..., q] along a grid line, per unit length."""
    c = W[i, j, q]
    return _minmod((c - W[im, jm, q]) / lm, (W[ip, jp, q] - c) / lp)


@inline_kernel
def _return_factor(mat, p, s1, s2, s3, s12):
    """The factor that brings the deviator (s1, s2, s3, s12) onto Y(p), or 1 inside (plasticity.radial_return)."""
    Y = yield_stress(mat, p)
    j2 = 1.5 * (s1 * s1 + s2 * s2 + s3 * s3 + 2.0 * s12 * s12)
    if j2 <= Y * Y:
        return 1.0
    J = math.sqrt(j2)
    return Y / J if J > 0.0 else 0.0


@inline_kernel
def _store(S, A, at, mat, state, cell, normal_x):
    """One face state into S[at], A[at]: rho* = max(rho*, rho), p and a from the EOS, the deviator returned.

    ``state`` = (rho, u_x, u_y, s_xx, s_yy, s_xy, s_thth) at the face, ``cell`` = (s_xx, s_yy,
    s_thth, rho*) of the cell; ``normal_x``: an i-face (its normal deviator s_xx; else s_yy).
    The return to Y(p) takes the face's normal component and the shear as
    reconstructed and the transverse and hoop normal components as the cell's
    (piecewise constant, as the 1D predictor keeps them).
    """
    fi, fj = at
    rho, ux, uy, sxx, syy, sxy, stt_f = state
    sxx_c, syy_c, stt, rs = cell
    if rho > rs:
        rs = rho
    p, a2, sep = eos_state(mat, rho, rs)
    if sep:
        k = 0.0
    elif normal_x:
        k = _return_factor(mat, p, sxx, syy_c, stt, sxy)
    else:
        k = _return_factor(mat, p, sxx_c, syy, stt, sxy)
    S[fi, fj, RHO] = rho
    S[fi, fj, UX] = ux
    S[fi, fj, UY] = uy
    S[fi, fj, SXX] = sxx * k
    S[fi, fj, SYY] = syy * k
    S[fi, fj, SXY] = sxy * k
    S[fi, fj, STT] = stt_f * k
    S[fi, fj, RHO_STAR] = rs
    A[fi, fj, AUX_P] = p
    A[fi, fj, AUX_A] = math.sqrt(a2)


@unmanaged_apart
def reconstruct_column(prm, mats, nodes, cells, states, i):
    """The four face states of the cells (i, j) of one grid column for a step of prm.dt (the module's text).

    The ghost layers must be filled.  The nodes' half-step positions use
    nodes.VX, VY as they are (the step's own velocities on a fixed or
    prescribed grid; with ``motion = "surfaces"`` those of the last step, as
    the 1D predictor uses the faces' last velocities).  Column i writes only
    IR[i], IL[i + 1], JR[i] and JL[i]: the columns are independent.
    """
    dt = prm.dt
    nu = prm.nu
    h = 0.5 * dt
    X = nodes.X
    Y = nodes.Y
    VX = nodes.VX
    VY = nodes.VY
    mid = cells.mid
    W = cells.W
    aux = cells.aux
    IL = states.IL
    IR = states.IR
    JL = states.JL
    JR = states.JR
    AIL = states.AIL
    AIR = states.AIR
    AJL = states.AJL
    AJR = states.AJR
    ny = W.shape[1] - 2 * NG
    for j in range(NG, NG + ny):
        m = mid[i, j]
        if m < 0:
            continue
        mat = mats[m]
        xc, yc = _centre(X, Y, i, j)
        rho = W[i, j, RHO]
        ux = W[i, j, UX]
        uy = W[i, j, UY]
        sxx = W[i, j, SXX]
        syy = W[i, j, SYY]
        sxy = W[i, j, SXY]
        stt = W[i, j, STT]
        # directional derivatives (per unit length along the line of the neighbours' centres)
        di_rho = di_ux = di_uy = di_sxx = di_syy = di_sxy = di_stt = 0.0
        dj_rho = dj_ux = dj_uy = dj_sxx = dj_syy = dj_sxy = dj_stt = 0.0
        lim, lip, eix, eiy = _line(X, Y, xc, yc, i - 1, j, i + 1, j)
        ljm, ljp, ejx, ejy = _line(X, Y, xc, yc, i, j - 1, i, j + 1)
        along_i = mid[i - 1, j] == m and mid[i + 1, j] == m
        along_j = mid[i, j - 1] == m and mid[i, j + 1] == m
        flat = ((along_i and _strong_shock(W, aux, i, j, i - 1, j, i + 1, j, eix, eiy))
                or (along_j and _strong_shock(W, aux, i, j, i, j - 1, i, j + 1, ejx, ejy)))
        if along_i and not flat:
            di_rho = _slope(W, RHO, i, j, i - 1, j, i + 1, j, lim, lip)
            di_ux = _slope(W, UX, i, j, i - 1, j, i + 1, j, lim, lip)
            di_uy = _slope(W, UY, i, j, i - 1, j, i + 1, j, lim, lip)
            di_sxx = _slope(W, SXX, i, j, i - 1, j, i + 1, j, lim, lip)
            di_syy = _slope(W, SYY, i, j, i - 1, j, i + 1, j, lim, lip)
            di_sxy = _slope(W, SXY, i, j, i - 1, j, i + 1, j, lim, lip)
            di_stt = _slope(W, STT, i, j, i - 1, j, i + 1, j, lim, lip)
        if along_j and not flat:
            dj_rho = _slope(W, RHO, i, j, i, j - 1, i, j + 1, ljm, ljp)
            dj_ux = _slope(W, UX, i, j, i, j - 1, i, j + 1, ljm, ljp)
            dj_uy = _slope(W, UY, i, j, i, j - 1, i, j + 1, ljm, ljp)
            dj_sxx = _slope(W, SXX, i, j, i, j - 1, i, j + 1, ljm, ljp)
            dj_syy = _slope(W, SYY, i, j, i, j - 1, i, j + 1, ljm, ljp)
            dj_sxy = _slope(W, SXY, i, j, i, j - 1, i, j + 1, ljm, ljp)
            dj_stt = _slope(W, STT, i, j, i, j - 1, i, j + 1, ljm, ljp)
        # the Cartesian gradient: g . e_i = d_i, g . e_j = d_j
        det = eix * ejy - eiy * ejx
        gx_rho = (di_rho * ejy - dj_rho * eiy) / det
        gy_rho = (eix * dj_rho - ejx * di_rho) / det
        gx_ux = (di_ux * ejy - dj_ux * eiy) / det
        gy_ux = (eix * dj_ux - ejx * di_ux) / det
        gx_uy = (di_uy * ejy - dj_uy * eiy) / det
        gy_uy = (eix * dj_uy - ejx * di_uy) / det
        gx_sxx = (di_sxx * ejy - dj_sxx * eiy) / det
        gy_sxx = (eix * dj_sxx - ejx * di_sxx) / det
        gx_syy = (di_syy * ejy - dj_syy * eiy) / det
        gy_syy = (eix * dj_syy - ejx * di_syy) / det
        gx_sxy = (di_sxy * ejy - dj_sxy * eiy) / det
        gy_sxy = (eix * dj_sxy - ejx * di_sxy) / det
        gx_stt = (di_stt * ejy - dj_stt * eiy) / det
        gy_stt = (eix * dj_stt - ejx * di_stt) / det
        if separated(mat, aux[i, j, AUX_P], rho, W[i, j, RHO_STAR]):
            mu = 0.0
            c2 = 0.0
        else:
            mu = mat[L.SHEAR_MODULUS]
            c2 = aux[i, j, AUX_A] ** 2 - 4.0 * mu / (3.0 * rho)
            if c2 < 0.0:
                c2 = 0.0
        # the half step: the primitive form of (1.1), (1.2)
        theta = gx_ux + gy_uy + (nu * uy / yc if nu > 0 else 0.0)
        spin = 0.5 * (gy_ux - gx_uy)
        rho_t = -(ux * gx_rho + uy * gy_rho) - rho * theta
        ux_t = -(ux * gx_ux + uy * gy_ux) + (gx_sxx + gy_sxy - c2 * gx_rho
                                             + (nu * sxy / yc if nu > 0 else 0.0)) / rho
        uy_t = -(ux * gx_uy + uy * gy_uy) + (gx_sxy + gy_syy - c2 * gy_rho
                                             + (nu * (syy - stt) / yc if nu > 0 else 0.0)) / rho
        sxx_t = -(ux * gx_sxx + uy * gy_sxx) + 2.0 * mu * (gx_ux - theta / 3.0) + 2.0 * spin * sxy
        syy_t = -(ux * gx_syy + uy * gy_syy) + 2.0 * mu * (gy_uy - theta / 3.0) - 2.0 * spin * sxy
        sxy_t = -(ux * gx_sxy + uy * gy_sxy) + mu * (gy_ux + gx_uy) + spin * (syy - sxx)
        stt_t = -(ux * gx_stt + uy * gy_stt) + 2.0 * mu * ((nu * uy / yc if nu > 0 else 0.0) - theta / 3.0)
        # the four faces' midpoints at the half step, from the centre: left, right, bottom, top
        xa = X[i, j] + h * VX[i, j]
        ya = Y[i, j] + h * VY[i, j]
        xb = X[i + 1, j] + h * VX[i + 1, j]
        yb = Y[i + 1, j] + h * VY[i + 1, j]
        xcc = X[i + 1, j + 1] + h * VX[i + 1, j + 1]
        ycc = Y[i + 1, j + 1] + h * VY[i + 1, j + 1]
        xd = X[i, j + 1] + h * VX[i, j + 1]
        yd = Y[i, j + 1] + h * VY[i, j + 1]
        ok = True
        for f in range(4):
            if f == 0:
                dx = 0.5 * (xa + xd) - xc
                dy = 0.5 * (ya + yd) - yc
            elif f == 1:
                dx = 0.5 * (xb + xcc) - xc
                dy = 0.5 * (yb + ycc) - yc
            elif f == 2:
                dx = 0.5 * (xa + xb) - xc
                dy = 0.5 * (ya + yb) - yc
            else:
                dx = 0.5 * (xd + xcc) - xc
                dy = 0.5 * (yd + ycc) - yc
            rf = rho + gx_rho * dx + gy_rho * dy + h * rho_t
            if not (rf > 0.0 and rf < mat[L.RHO_MAX]):
                ok = False
        cell = (sxx, syy, stt, W[i, j, RHO_STAR])
        for f in range(4):
            if f == 0:
                S, A, fi, fj, nx_ = IR, AIR, i, j, True
                dx = 0.5 * (xa + xd) - xc
                dy = 0.5 * (ya + yd) - yc
            elif f == 1:
                S, A, fi, fj, nx_ = IL, AIL, i + 1, j, True
                dx = 0.5 * (xb + xcc) - xc
                dy = 0.5 * (yb + ycc) - yc
            elif f == 2:
                S, A, fi, fj, nx_ = JR, AJR, i, j, False
                dx = 0.5 * (xa + xb) - xc
                dy = 0.5 * (ya + yb) - yc
            else:
                S, A, fi, fj, nx_ = JL, AJL, i, j + 1, False
                dx = 0.5 * (xd + xcc) - xc
                dy = 0.5 * (yd + ycc) - yc
            if ok:
                state = (rho + gx_rho * dx + gy_rho * dy + h * rho_t, ux + gx_ux * dx + gy_ux * dy + h * ux_t,
                         uy + gx_uy * dx + gy_uy * dy + h * uy_t, sxx + gx_sxx * dx + gy_sxx * dy + h * sxx_t,
                         syy + gx_syy * dx + gy_syy * dy + h * syy_t, sxy + gx_sxy * dx + gy_sxy * dy + h * sxy_t,
                         stt + gx_stt * dx + gy_stt * dy + h * stt_t)
            else:
                state = (rho, ux, uy, sxx, syy, sxy, stt)
            _store(S, A, (fi, fj), mat, state, cell, nx_)

