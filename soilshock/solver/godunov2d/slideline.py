"""The slide line: two blocks of one grid whose nodes along one grid row need not match.

A slide line runs along a grid line j = const between two blocks: the node
row js is the top of the lower block, the node row js + 1 the bottom of the
upper block, and the cell row js between them is empty (void, of no area).
The upper row's nodes are kept on the lower row's polyline (the simulation
snaps them there) and slide along it.  The faces of the two rows (code
FACE_SLIDE) get their decays here, one for each pair of a lower and an upper
face that overlap, in the lower face's frame; each pair's fluxes enter both
faces' records, so the exchange is conservative.  A pair of the same
material is an interior face of the flow (face_flux: mass crosses it, shear
included): the soil ahead of a rod flows out across the line around the
rod's corner.  A pair of two materials is a contact that slips (no mass
crosses): freely (T = 0, each side keeps its tangential velocity: a rod
sliding in soil without friction), or with Coulomb friction of coefficient
prm.friction (|T| <= mu |Sigma| on a compressed contact, limited by the shear
strength Y/sqrt(3) of the softer side; sticking, with the welded decay's V and
T of (2.14), where that T can be carried).  Against void, or where a face has no partner, a
free surface.  (docs/models.md, section 15.)
"""

from __future__ import annotations

import math

from ...kernel import unmanaged, unmanaged_apart
from ...mesh.ghosts import NG
from ...mesh.grid2d import FACE_FLOW
from ...riemann import state as Q
from ...riemann.boundary import boundary_decay
from ...riemann.dispatch import decay
from ..core.boundaries import BC_FREE
from ...materials.strength import yield_stress
from ..core.predictor import decay_solver
from .data import (F_AREA, F_LEN, F_MASS, F_NX, F_NY, F_PX, F_PY, F_SIGMA, F_TAU, F_TRANSPORT, F_ULX, F_ULY,
                   F_URX, F_URY)
from .faces import Face, face_geometry, _face_frame, _load, face_flux, radial_shift, radial_velocity_increment


@unmanaged_apart
def _slide_pair(prm, mats, nodes, cells, faces, states, work, moving, pair):
    """One overlapping pair (a, b, fa, fb): lower face a (fraction fa of it), upper face b (fraction fb).

    Returns False if its decay failed.
    a < 0: an upper face without partner, b < 0: a lower one (free surfaces).
    The pair's mass flux is added to F_MASS and its transport fluxes (mass
    flux times the donor's s_xx, s_yy, s_xy, s_tt, rho*) to F_TRANSPORT of
    both records (slide_line rounds their sums at the end).  At second
    order the sides are the cells' face states at the line (data.FaceStates:
    the lower cell's top face, the upper cell's bottom face), without the
    equilibrium shift and the divergence-free increments.
    """
    a, b, fa, fb = pair
    nk = decay_solver(prm.kind)
    nu = prm.nu
    js = prm.js
    X = nodes.X
    Y = nodes.Y
    VX = nodes.VX
    VY = nodes.VY
    mid = cells.mid
    W = cells.W
    aux = cells.aux
    FJ = faces.FJ
    scratch = work.scratch
    ql = scratch[0, :Q.NQ]
    qr = scratch[1, :Q.NQ]
    out = scratch[2]
    if a >= 0:  # the pair's frame: the lower face's (an upper face's own without a partner)
        nx_ = FJ[a, js, F_NX]
        ny_ = FJ[a, js, F_NY]
    else:
        nx_ = FJ[b, js + 1, F_NX]
        ny_ = FJ[b, js + 1, F_NY]
    tx = -ny_
    ty = nx_
    ma = mid[a, js - 1] if a >= 0 else -1
    mb = mid[b, js + 1] if b >= 0 else -1
    if ma < 0 and mb < 0:
        return True
    if a >= 0:
        ya = 0.5 * (Y[a, js] + Y[a + 1, js])
        area = fa * FJ[a, js, F_AREA]
        ln = fa * FJ[a, js, F_LEN]
    else:
        ya = 0.5 * (Y[b, js + 1] + Y[b + 1, js + 1])
        area = fb * FJ[b, js + 1, F_AREA]
        ln = fb * FJ[b, js + 1, F_LEN]
    # each side's u_y along the divergence-free radial flow (faces.radial_velocity_increment)
    first = prm.order == 1
    if first:
        src = (W, aux, a, js - 1, W, aux, b, js + 1)
    else:
        src = (states.JL, states.AJL, a, js, states.JR, states.AJR, b, js + 1)
    Wl, Al, sil, sjl, Wr, Ar, sir, sjr = src
    dul = 0.0
    dur = 0.0
    if first and nu == 1 and prm.divergence_free != 0:
        if ma >= 0:
            dul = radial_velocity_increment(Y, cells, (a, js - 1), (b, js + 1), (a, js - 2), ya)
        if mb >= 0:
            dur = radial_velocity_increment(Y, cells, (b, js + 1), (a, js - 1), (b, js + 2), ya)
    if ma >= 0 and ma == mb:
        # the same material: an interior face of the flow, moving with the lower face's nodes
        w = 0.0
        if moving:
            w = 0.5 * ((VX[a, js] + VX[a + 1, js]) * nx_ + (VY[a, js] + VY[a + 1, js]) * ny_)
        dsl = radial_shift(nu, X, Y, W, a, js - 1, ny_, ya) if first else 0.0
        dsr = radial_shift(nu, X, Y, W, b, js + 1, ny_, ya) if first else 0.0
        frec = work.frec[0, 0]
        frec[F_NX] = nx_
        frec[F_NY] = ny_
        if not face_flux(prm, mats, cells, Face(FACE_FLOW, 0, 0.0, a, js - 1, b, js + 1, nx_, ny_, ln, area, w,
                                                dsl, dsr, dul, dur, moving), src, frec, scratch):
            return False
        fm = frec[F_MASS]
        for fi, fj, wgt, lo in ((a, js, fa, True), (b, js + 1, fb, False)):
            FJ[fi, fj, F_MASS] += fm
            FJ[fi, fj, F_PX] += frec[F_PX]
            FJ[fi, fj, F_PY] += frec[F_PY]
            for k in range(5):
                FJ[fi, fj, F_TRANSPORT + k] += frec[F_TRANSPORT + k]
            FJ[fi, fj, F_ULX if lo else F_URX] += wgt * frec[F_ULX if lo else F_URX]
            FJ[fi, fj, F_ULY if lo else F_URY] += wgt * frec[F_ULY if lo else F_URY]
            FJ[fi, fj, F_SIGMA] += wgt * frec[F_SIGMA]
            FJ[fi, fj, F_TAU] += wgt * frec[F_TAU]
        return True
    pl = 0.0
    pr = 0.0
    if ma >= 0:
        rl, unl, utl, snl, stl, rsl, pl, al = _face_frame(Wl, Al, sil, sjl, nx_, ny_, tx, ty, dul)
        _load(ql, rl, unl, utl, snl + (radial_shift(nu, X, Y, W, a, js - 1, ny_, ya) if first else 0.0), stl, rsl)
    if mb >= 0:
        rr, unr, utr, snr, str_, rsr, pr, ar = _face_frame(Wr, Ar, sir, sjr, nx_, ny_, tx, ty, dur)
        _load(qr, rr, unr, utr, snr + (radial_shift(nu, X, Y, W, b, js + 1, ny_, ya) if first else 0.0), str_,
              rsr)
    if ma >= 0 and mb >= 0:
        decay(nk, ql, qr, mats[ma], mats[mb], out)
    elif ma >= 0:
        boundary_decay(nk, BC_FREE, ql, qr, mats[ma], 1, 0.0, out)
    else:
        boundary_decay(nk, BC_FREE, qr, ql, mats[mb], -1, 0.0, out)
    if int(out[Q.OUT_FLAG]) == Q.FLAG_FAILED or not math.isfinite(out[Q.OUT_SIGMA]):
        return False
    U = out[Q.OUT_U]
    UR = out[Q.OUT_UR]
    sig = out[Q.OUT_SIGMA]
    v_lo = out[Q.OUT_V]
    v_up = v_lo
    T = out[Q.OUT_T]
    if ma >= 0 and mb >= 0:  # slip between two materials: free, or Coulomb friction
        mu_f = prm.friction
        T_lim = 0.0
        if mu_f > 0.0 and sig < 0.0:
            # |T| <= mu |Sigma| on a compressed contact, and no more than the softer side can carry
            # in shear (Mises: Y(p) / sqrt(3), each side at its own pressure)
            T_lim = mu_f * (-sig)
            for Ys in (yield_stress(mats[ma], pl), yield_stress(mats[mb], pr)):
                if Ys / math.sqrt(3.0) < T_lim:
                    T_lim = Ys / math.sqrt(3.0)
        if mu_f > 0.0 and abs(T) <= T_lim:
            # sticking: the welded decay's shear stress (2.14) stops the relative sliding and the
            # friction can carry it; both sides move with its V
            v_lo = v_up = out[Q.OUT_V]
        else:
            # sliding: the friction opposes the relative slip (the sign of the welded T), each side
            # keeps its tangential velocity (mu = 0: free slip, T = 0)
            T = math.copysign(T_lim, T) if T_lim > 0.0 else 0.0
            v_lo = ql[Q.V]
            v_up = qr[Q.V]
    px = -area * (sig * nx_ + T * tx)
    py = -area * (sig * ny_ + T * ty)
    if ma >= 0:
        FJ[a, js, F_PX] += px
        FJ[a, js, F_PY] += py
        FJ[a, js, F_ULX] += fa * (U * nx_ + v_lo * tx)
        FJ[a, js, F_ULY] += fa * (U * ny_ + v_lo * ty)
        FJ[a, js, F_SIGMA] += fa * sig
        FJ[a, js, F_TAU] += fa * T
    if mb >= 0:
        FJ[b, js + 1, F_PX] += px
        FJ[b, js + 1, F_PY] += py
        FJ[b, js + 1, F_URX] += fb * (UR * nx_ + v_up * tx)
        FJ[b, js + 1, F_URY] += fb * (UR * ny_ + v_up * ty)
        FJ[b, js + 1, F_SIGMA] += fb * sig
        FJ[b, js + 1, F_TAU] += fb * T
    return True


@unmanaged
def _to_grid_normal(prm, nodes, FJ, i, j, kx, ky):
    """Replace the normal part of the velocity (FJ[i, j, kx], FJ[i, j, ky]) by the j-face's own normal speed.

    The velocity its cell sees at a face of the line that no mass crosses: its density follows the
    face's motion, so its deviator must take the same normal strain (faces.face_flux, docs/models.md 15).
    """
    X = nodes.X
    Y = nodes.Y
    VX = nodes.VX
    VY = nodes.VY
    nx_ = FJ[i, j, F_NX]
    ny_ = FJ[i, j, F_NY]
    # face_geometry's normal runs to -j along a j-face (faces.j_face): the record's is its opposite
    w = -face_geometry(prm.nu, prm.dt, X[i, j], Y[i, j], X[i + 1, j], Y[i + 1, j], VX[i, j], VY[i, j], VX[i + 1, j],
                       VY[i + 1, j])[4]
    dn = w - (FJ[i, j, kx] * nx_ + FJ[i, j, ky] * ny_)
    FJ[i, j, kx] += dn * nx_
    FJ[i, j, ky] += dn * ny_


@unmanaged_apart
def slide_line(prm, mats, nodes, cells, faces, states, work, moving):
    """The decays and fluxes of the slide line between node rows prm.js and prm.js + 1 into FJ.

    The records of the two face rows hold their geometry already (faces._face);
    work.cover (4, nx + 2 NG) receives the fraction of each lower and upper
    face the pairs cover, and of each lower and upper face the pairs of one
    material cover (where mass crosses); work.frec (1, 1, NF) is a work record.
    ``moving`` False: on the current grid (the decays the node velocities come
    from).  ``states``: the face states of the second order.  Returns False if a decay failed.
    In the step (``moving``), a face no mass crosses anywhere is a material surface of its cell, whose
    velocity normal to it is then the face's own motion (:func:`_to_grid_normal`, as faces.face_flux).
    """
    js = prm.js
    X = nodes.X
    VX = nodes.VX
    mid = cells.mid
    FJ = faces.FJ
    cover = work.cover
    nx = cells.W.shape[0] - 2 * NG
    i0 = NG
    i1 = NG + nx
    h = 0.5 * prm.dt if moving else 0.0
    for jr in (js, js + 1):
        for i in range(i0, i1):
            for k in range(F_NX):
                FJ[i, jr, k] = 0.0
    for i in range(i0, i1):
        for k in range(4):
            cover[k, i] = 0.0
    b = i0
    for a in range(i0, i1):
        xa0 = X[a, js] + h * VX[a, js]
        xa1 = X[a + 1, js] + h * VX[a + 1, js]
        la = xa1 - xa0
        if not la > 0.0:
            continue
        while b < i1:
            xb0 = X[b, js + 1] + h * VX[b, js + 1]
            xb1 = X[b + 1, js + 1] + h * VX[b + 1, js + 1]
            ov = min(xa1, xb1) - max(xa0, xb0)
            if ov > 0.0 and xb1 > xb0:
                fa = ov / la
                fb = ov / (xb1 - xb0)
                if not _slide_pair(prm, mats, nodes, cells, faces, states, work, moving, (a, b, fa, fb)):
                    return False
                cover[0, a] += fa
                cover[1, b] += fb
                if mid[a, js - 1] >= 0 and mid[a, js - 1] == mid[b, js + 1]:
                    cover[2, a] += fa  # soil flows across here
                    cover[3, b] += fb
            if xb1 >= xa1:
                break
            b += 1
    # what no partner covers (beyond the other row's ends) is a free surface
    for a in range(i0, i1):
        rest = 1.0 - cover[0, a]
        if rest > 1e-12 and mid[a, js - 1] >= 0:
            if not _slide_pair(prm, mats, nodes, cells, faces, states, work, moving, (a, -1, rest, 0.0)):
                return False
    for b in range(i0, i1):
        rest = 1.0 - cover[1, b]
        if rest > 1e-12 and mid[b, js + 1] >= 0:
            if not _slide_pair(prm, mats, nodes, cells, faces, states, work, moving, (-1, b, 0.0, rest)):
                return False
    for i in range(i0, i1):
        for jr in (js, js + 1):
            fm = FJ[i, jr, F_MASS]
            for k in range(5):
                # the pairs' transport fluxes summed, rounded as fm times their mean donor value (the
                # record held that mean until speed2d: the same bits; the sum itself would change the
                # slide line's cells in their last bits)
                FJ[i, jr, F_TRANSPORT + k] = fm * (FJ[i, jr, F_TRANSPORT + k] / fm) if fm != 0.0 else 0.0
        if moving:
            # a face no soil flows across is a material surface of its cell: its normal velocity is
            # the face's own motion, as in faces.face_flux
            if cover[2, i] == 0.0 and mid[i, js - 1] >= 0:
                _to_grid_normal(prm, nodes, FJ, i, js, F_ULX, F_ULY)
            if cover[3, i] == 0.0 and mid[i, js + 1] >= 0:
                _to_grid_normal(prm, nodes, FJ, i, js + 1, F_URX, F_URY)
        FJ[i, js, F_URX] = FJ[i, js, F_ULX]  # each record serves one cell: the other side is the empty row
        FJ[i, js, F_URY] = FJ[i, js, F_ULY]
        FJ[i, js + 1, F_ULX] = FJ[i, js + 1, F_URX]
        FJ[i, js + 1, F_ULY] = FJ[i, js + 1, F_URY]
    return True
