"""Godunov's scheme in Euler variables on a moving 2D grid, planar or axisymmetric (numba kernels).

The grid is one structured block of quadrilateral cells: nodes X[i, j],
Y[i, j] (i = 0..nx along the first index, j = 0..ny), cell (i, j) between
nodes (i, j), (i+1, j), (i+1, j+1), (i, j+1) (counter-clockwise); each
cell holds a material or void, and the face codes (FACE_FLOW ...) say which
faces carry mass, which are contacts, free surfaces or boundaries.  In the
axisymmetric problem (nu = 1) y is the radius and x the axis, as in (1.1);
volumes and face areas are per radian: V = int y dA, a face of length L at
mean radius y_f has area L y_f.  In the planar problem (nu = 0) the
out-of-plane direction is in plane strain (its deviator component is kept
in the hoop slot).

One step from t^n to t^n + dt (the 1D scheme of godunov1d.py face by face):

1. **Predictor.**  At every face, in its own frame (normal n from the
   lower/left cell to the upper/right one, tangent t), the states of its two
   cells are the decay-problem sides (rho, u_n, u_t, s_nn, s_nt, rho*): the
   same decay kernels as in 1D give the contact U, Sigma, the shear V, T of
   (2.14) and the waves; the face moving with normal speed w sees the decay
   sampled on the ray xi = w (riemann/sample.py), the tangential velocity
   and shear stress beyond or inside the shear waves u -/+ b.  In the
   axisymmetric problem the normal stresses are first carried to the face
   along the radial equilibrium gradient (radial_shift).
2. **Fluxes.**  Through a face of mean area A moving with w: mass
   F_m = A rho_f (u_nf - w), momentum F_m u_f - A (sigma_f n + tau_f t);
   the swept volume is exact for nodes moving linearly in time, so a
   uniform state stays uniform (geometric conservation).
3. **Corrector.**  Conservative update of mass and momentum with the hoop
   source -sigma_thth A_xy (axisymmetric: (1.1), the planar cell area A_xy
   makes it balance the face areas exactly); donor-cell transport of
   M s_ij and M rho*; the deviator rate (1.2) with the Jaumann rotation,
   the velocity gradients from the contact velocities by Green's theorem;
   return to Y(p) (plasticity.radial_return, the 1D one); compaction
   memory rho* = max(rho*, rho).

Node velocities are given to the step: zero (a fixed grid), a prescribed
field, or from surface_node_velocities (the nodes of contacts and free
surfaces follow the material, the others are redistributed).  A slide line
(slide_line) joins two blocks whose nodes along one grid row need not match.
Compiled without reference counting (kernel.py), like the 1D step.
"""

from __future__ import annotations

import math

from numba import njit

from ..kernel import unmanaged
from ..materials import layout as L
from ..riemann import state as Q
from ..riemann.boundary import boundary_decay
from ..riemann.dispatch import NONLINEAR, decay
from ..riemann.linearized import acoustic, tension_limit
from ..riemann.sample import FACE_RHO, FACE_SIGMA, FACE_U, acoustic_sample, sample_decay
from .core.boundaries import BC_FREE, BC_STRESS, BC_TRANSMIT
from .core.cellstate import VOID_FRACTION, compacted_state, eos_state
from .core.plasticity import radial_return
from .core.predictor import ADAPTIVE, acoustic_is_taken
from .core.status import ERR_DECAY, ERR_NAN, ERR_TANGLED, OK

# cell state W[i, j, k]
RHO = 0
UX = 1
UY = 2
SXX = 3
SYY = 4
SXY = 5
STT = 6       # hoop (axisymmetric) or out-of-plane (planar) deviator
RHO_STAR = 7
NW = 8

# conserved per cell cons[i, j, k]: M, M u_x, M u_y, M s_xx, M s_yy, M s_xy, M s_tt, M rho*
NCONS = 8

# per-cell derived quantities aux[i, j, k]
AUX_P = 0
AUX_A = 1
NAUX = 2

# face record F[i, j, k] (i-faces: (nx+1, ny); j-faces: (nx, ny+1))
F_MASS = 0       # mass flux along +n per unit time
F_PX = 1         # momentum flux, x and y
F_PY = 2
F_DONOR = 3      # 3..7: s_xx, s_yy, s_xy, s_tt, rho* of the donor cell
F_ULX = 8        # contact velocity seen by the lower/left cell (U n + V t)
F_ULY = 9
F_URX = 10       # ... by the upper/right cell (U_R n + V t)
F_URY = 11
F_SIGMA = 12     # contact normal stress Sigma
F_TAU = 13       # contact shear stress T
F_NX = 14        # half-step geometry: unit normal, length, mean area
F_NY = 15
F_LEN = 16
F_AREA = 17
NF = 18

# face codes (CI[i, j] for i-faces, CJ for j-faces; run2d.face_codes sets them): a
# boundary kind of godunov1d (BC_WALL ... BC_SYMMETRY, with the side of the medium in
# SI/SJ, +1 below/left of the face, and the index of its value in bc_value in VI/VJ, -1
# for none) for the domain's sides and for faces between a material and void (free
# surfaces); or one of
FACE_FLOW = -1        # the same material on both sides: mass crosses it
FACE_INTERFACE = -2   # two materials: a Lagrangian contact (no mass crosses it)
FACE_NONE = -3        # void on both sides
FACE_SLIDE = -4       # a face of a slide line: its decays are taken by slide_line (non-matching nodes)

# boundary sides (bc_kind[side], bc_value[side])
LEFT = 0     # i = 0
RIGHT = 1    # i = nx
BOTTOM = 2   # j = 0 (the axis in the axisymmetric problem)
TOP = 3      # j = ny


@unmanaged
def polygon_volume(nu, x0, y0, x1, y1, x2, y2, x3, y3):
    """Area (nu = 0) or volume per radian int y dA (nu = 1) of a quadrilateral.

    Vertices counter-clockwise for a positive result; exact for straight
    edges.  Taken about the first vertex: a small cell far from the origin
    would otherwise lose digits to cancellation in the shoelace sums.
    """
    dx1 = x1 - x0
    dy1 = y1 - y0
    dx2 = x2 - x0
    dy2 = y2 - y0
    dx3 = x3 - x0
    dy3 = y3 - y0
    c12 = dx1 * dy2 - dx2 * dy1
    c23 = dx2 * dy3 - dx3 * dy2
    area = 0.5 * (c12 + c23)
    if nu == 0:
        return area
    return area * y0 + (c12 * (dy1 + dy2) + c23 * (dy2 + dy3)) / 6.0


@unmanaged
def cell_volumes(nu, X, Y, V):
    nx = X.shape[0] - 1
    ny = X.shape[1] - 1
    for i in range(nx):
        for j in range(ny):
            V[i, j] = polygon_volume(nu, X[i, j], Y[i, j], X[i + 1, j], Y[i + 1, j], X[i + 1, j + 1],
                                     Y[i + 1, j + 1], X[i, j + 1], Y[i, j + 1])


@njit(cache=True, inline="always")
def _face_frame(W, aux, i, j, nx_, ny_, tx, ty):
    """State of cell (i, j) in a face's frame: (rho, u_n, u_t, s_nn, s_nt, rho*, p, a)."""
    ux = W[i, j, UX]
    uy = W[i, j, UY]
    sxx = W[i, j, SXX]
    syy = W[i, j, SYY]
    sxy = W[i, j, SXY]
    tn_x = sxx * nx_ + sxy * ny_   # deviator times n
    tn_y = sxy * nx_ + syy * ny_
    return (W[i, j, RHO], ux * nx_ + uy * ny_, ux * tx + uy * ty, tn_x * nx_ + tn_y * ny_,
            tn_x * tx + tn_y * ty, W[i, j, RHO_STAR], aux[i, j, AUX_P], aux[i, j, AUX_A])


@njit(cache=True, inline="always")
def _load(q, rho, un, ut, snn, snt, rs):
    q[Q.RHO] = rho
    q[Q.U] = un
    q[Q.V] = ut
    q[Q.S] = snn
    q[Q.TAU] = snt
    q[Q.RHO_STAR] = rs


@unmanaged
def face_flux(kind, tol, bkind, side, bvalue, mats, mid, W, aux, il, jl, ir, jr, nx_, ny_, length, area, w,
              dsl, dsr, F, fi, fj, ql, qr, out, res):
    """Decay, fluxes and contact at one face into F[fi, fj].

    (il, jl) is the cell below/left of the face, (ir, jr) the one above/right;
    ``bkind`` is the face code (see FACE_FLOW); at a boundary (bkind >= 0)
    ``side`` says where the medium lies (+1 below/left of the face, -1
    above/right, as in riemann/boundary.py) and the other cell is not read.
    dsl, dsr shift the sides' normal stresses to the face (the equilibrium
    reconstruction, :func:`radial_shift`).  Returns False if the decay failed.
    """
    if bkind >= 0:
        if side > 0:
            ir = il
            jr = jl
        else:
            il = ir
            jl = jr
    tx = -ny_
    ty = nx_
    rl, unl, utl, snl, stl, rsl, pl, al = _face_frame(W, aux, il, jl, nx_, ny_, tx, ty)
    rr, unr, utr, snr, str_, rsr, pr, ar = _face_frame(W, aux, ir, jr, nx_, ny_, tx, ty)
    ml = mid[il, jl]
    mr = mid[ir, jr]
    sigl_cell = snl - pl
    sigr_cell = snr - pr
    snl += dsl
    snr += dsr
    sigl = sigl_cell + dsl
    sigr = sigr_cell + dsr
    material_surface = (bkind >= 0 and bkind != BC_TRANSMIT) or bkind == FACE_INTERFACE
    fast = False
    if bkind < 0:
        U, sig, V, T, RL, RR, UR, flag = acoustic(
            rl, unl, utl, sigl, stl, al * al, mats[ml, L.SHEAR_MODULUS],
            rr, unr, utr, sigr, str_, ar * ar, mats[mr, L.SHEAR_MODULUS],
            tension_limit(mats[ml, L.P_CUT], mats[mr, L.P_CUT]), mats[ml, L.RHO_MAX], mats[mr, L.RHO_MAX])
        fast = acoustic_is_taken(kind, tol, rl, unl, sigl_cell, rsl, al, rr, unr, sigr_cell, rsr, ar, sigl, sigr,
                                 sig, flag)
    if not fast:
        nk = kind if kind != ADAPTIVE else NONLINEAR
        if side > 0 or bkind < 0:
            _load(ql, rl, unl, utl, snl, stl, rsl)
        if side < 0 or bkind < 0:
            _load(qr, rr, unr, utr, snr, str_, rsr)
        if bkind < 0:
            decay(nk, ql, qr, mats[ml], mats[mr], out)
        else:
            q = ql if side > 0 else qr
            other = qr if side > 0 else ql
            boundary_decay(nk, bkind, q, other, mats[ml], side, bvalue, out)  # transmitting: other = q
        U = out[Q.OUT_U]
        sig = out[Q.OUT_SIGMA]
        V = out[Q.OUT_V]
        T = out[Q.OUT_T]
        UR = out[Q.OUT_UR]
        flag = int(out[Q.OUT_FLAG])
    if flag == Q.FLAG_FAILED or not (math.isfinite(sig) and math.isfinite(T)):
        return False
    if material_surface:
        fm = 0.0
        un_f = U
        ut_f = V
        sig_f = sig
        tau_f = T
    else:
        if fast:
            rho_f, un_f, sig_f = acoustic_sample(w, U, UR, sig, rl, unl, sigl_cell, sigl, al, mats[ml, L.RHO_MAX],
                                                 rr, unr, sigr_cell, sigr, ar, mats[mr, L.RHO_MAX])
        else:
            sample_decay(ql, qr, mats[ml], mats[mr], out, w, res)
            rho_f = res[FACE_RHO]
            un_f = res[FACE_U]
            sig_f = res[FACE_SIGMA]
        # the shear waves (2.14) run at u -/+ b about the contact
        bl = math.sqrt(mats[ml, L.SHEAR_MODULUS] / rl)
        br = math.sqrt(mats[mr, L.SHEAR_MODULUS] / rr)
        if w <= U:
            ut_f, tau_f = (utl, stl) if w < U - bl else (V, T)
        else:
            ut_f, tau_f = (utr, str_) if w > UR + br else (V, T)
        fm = area * rho_f * (un_f - w)
    uxf = un_f * nx_ + ut_f * tx
    uyf = un_f * ny_ + ut_f * ty
    F[fi, fj, F_MASS] = fm
    F[fi, fj, F_PX] = fm * uxf - area * (sig_f * nx_ + tau_f * tx)
    F[fi, fj, F_PY] = fm * uyf - area * (sig_f * ny_ + tau_f * ty)
    di = il if fm > 0.0 else ir
    dj = jl if fm > 0.0 else jr
    F[fi, fj, F_DONOR + 0] = W[di, dj, SXX]
    F[fi, fj, F_DONOR + 1] = W[di, dj, SYY]
    F[fi, fj, F_DONOR + 2] = W[di, dj, SXY]
    F[fi, fj, F_DONOR + 3] = W[di, dj, STT]
    F[fi, fj, F_DONOR + 4] = W[di, dj, RHO_STAR]
    F[fi, fj, F_ULX] = U * nx_ + V * tx
    F[fi, fj, F_ULY] = U * ny_ + V * ty
    F[fi, fj, F_URX] = UR * nx_ + V * tx
    F[fi, fj, F_URY] = UR * ny_ + V * ty
    F[fi, fj, F_SIGMA] = sig
    F[fi, fj, F_TAU] = T
    return True


# --------------------------------------------------------------------------
# Slide line
#
# A slide line runs along a grid line j = const between two blocks whose
# nodes need not match: the node row js is the top of the lower block, the
# node row js + 1 the bottom of the upper block, and the cell row js between
# them is empty (void, of no area).  The upper row's nodes are kept on the
# lower row's polyline (run2d snaps them there) and slide along it.  The
# faces of the two rows (code FACE_SLIDE) get their decays here, one for
# each pair of a lower and an upper face that overlap, in the lower face's
# frame; each pair's fluxes enter both faces' records, so the exchange is
# conservative.  A pair of the same material is an interior face of the
# flow (face_flux: mass crosses it, shear included): the soil ahead of a rod
# flows out across the line around the rod's corner.  A pair of two
# materials is a contact that slips freely (no mass crosses; T = 0, each
# side keeps its tangential velocity: a rod sliding in soil without
# friction).  Against void, or where a face has no partner, a free surface.
# --------------------------------------------------------------------------
@unmanaged
def _slide_pair(kind, tol, nu, dt, moving, X, Y, VX, VY, mid, mats, W, aux, FJ, js, a, b, fa, fb, nx_, ny_,
                frec, ql, qr, out, res):
    """One overlapping pair: lower face a (fraction fa of it), upper face b (fraction fb). False: failed.

    The pair's mass flux is added to F_MASS and its donor terms (mass flux
    times the donor's s_xx, s_yy, s_xy, s_tt, rho*) to F_DONOR of both
    records; slide_line turns those into donor values at the end.
    """
    nk = kind if kind != ADAPTIVE else NONLINEAR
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
    if ma >= 0 and ma == mb:
        # the same material: an interior face of the flow, moving with the lower face's nodes
        w = 0.0
        if moving:
            w = 0.5 * ((VX[a, js] + VX[a + 1, js]) * nx_ + (VY[a, js] + VY[a + 1, js]) * ny_)
        dsl = radial_shift(nu, X, Y, W, a, js - 1, ny_, ya)
        dsr = radial_shift(nu, X, Y, W, b, js + 1, ny_, ya)
        frec[0, 0, F_NX] = nx_
        frec[0, 0, F_NY] = ny_
        if not face_flux(kind, tol, FACE_FLOW, 0, 0.0, mats, mid, W, aux, a, js - 1, b, js + 1, nx_, ny_, ln, area,
                         w, dsl, dsr, frec, 0, 0, ql, qr, out, res):
            return False
        fm = frec[0, 0, F_MASS]
        for fi, fj, wgt, lo in ((a, js, fa, True), (b, js + 1, fb, False)):
            FJ[fi, fj, F_MASS] += fm
            FJ[fi, fj, F_PX] += frec[0, 0, F_PX]
            FJ[fi, fj, F_PY] += frec[0, 0, F_PY]
            for k in range(5):
                FJ[fi, fj, F_DONOR + k] += fm * frec[0, 0, F_DONOR + k]
            FJ[fi, fj, F_ULX if lo else F_URX] += wgt * frec[0, 0, F_ULX if lo else F_URX]
            FJ[fi, fj, F_ULY if lo else F_URY] += wgt * frec[0, 0, F_ULY if lo else F_URY]
            FJ[fi, fj, F_SIGMA] += wgt * frec[0, 0, F_SIGMA]
            FJ[fi, fj, F_TAU] += wgt * frec[0, 0, F_TAU]
        return True
    if ma >= 0:
        rl, unl, utl, snl, stl, rsl, pl, al = _face_frame(W, aux, a, js - 1, nx_, ny_, tx, ty)
        _load(ql, rl, unl, utl, snl + radial_shift(nu, X, Y, W, a, js - 1, ny_, ya), stl, rsl)
    if mb >= 0:
        rr, unr, utr, snr, str_, rsr, pr, ar = _face_frame(W, aux, b, js + 1, nx_, ny_, tx, ty)
        _load(qr, rr, unr, utr, snr + radial_shift(nu, X, Y, W, b, js + 1, ny_, ya), str_, rsr)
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
    if ma >= 0 and mb >= 0:  # free slip between two materials
        T = 0.0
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
def slide_line(kind, tol, nu, dt, moving, X, Y, VX, VY, mid, mats, W, aux, FJ, js, cover, frec, ql, qr, out, res):
    """The decays and fluxes of the slide line between node rows js and js + 1 (see above) into FJ.

    The records of the two face rows hold their geometry already (_face);
    cover (3, nx) receives the fraction of each lower and upper face the
    pairs cover, and of each lower face the pairs of one material cover
    (where mass crosses); frec (1, 1, NF) is a work record.  ``moving`` False: on the current
    grid (the decays the node velocities come from).  Returns False if a
    decay failed.
    """
    nx = W.shape[0]
    h = 0.5 * dt if moving else 0.0
    for jr in (js, js + 1):
        for i in range(nx):
            for k in range(F_NX):
                FJ[i, jr, k] = 0.0
    for i in range(nx):
        cover[0, i] = 0.0
        cover[1, i] = 0.0
        cover[2, i] = 0.0
    b = 0
    for a in range(nx):
        xa0 = X[a, js] + h * VX[a, js]
        xa1 = X[a + 1, js] + h * VX[a + 1, js]
        la = xa1 - xa0
        if not la > 0.0:
            continue
        while b < nx:
            xb0 = X[b, js + 1] + h * VX[b, js + 1]
            xb1 = X[b + 1, js + 1] + h * VX[b + 1, js + 1]
            ov = min(xa1, xb1) - max(xa0, xb0)
            if ov > 0.0 and xb1 > xb0:
                fa = ov / la
                fb = ov / (xb1 - xb0)
                if not _slide_pair(kind, tol, nu, dt, moving, X, Y, VX, VY, mid, mats, W, aux, FJ, js, a, b, fa,
                                   fb, FJ[a, js, F_NX], FJ[a, js, F_NY], frec, ql, qr, out, res):
                    return False
                cover[0, a] += fa
                cover[1, b] += fb
                if mid[a, js - 1] >= 0 and mid[a, js - 1] == mid[b, js + 1]:
                    cover[2, a] += fa  # soil flows across here
            if xb1 >= xa1:
                break
            b += 1
    # what no partner covers (beyond the other row's ends) is a free surface
    for a in range(nx):
        rest = 1.0 - cover[0, a]
        if rest > 1e-12 and mid[a, js - 1] >= 0:
            if not _slide_pair(kind, tol, nu, dt, moving, X, Y, VX, VY, mid, mats, W, aux, FJ, js, a, -1, rest,
                               0.0, FJ[a, js, F_NX], FJ[a, js, F_NY], frec, ql, qr, out, res):
                return False
    for b in range(nx):
        rest = 1.0 - cover[1, b]
        if rest > 1e-12 and mid[b, js + 1] >= 0:
            if not _slide_pair(kind, tol, nu, dt, moving, X, Y, VX, VY, mid, mats, W, aux, FJ, js, -1, b, 0.0,
                               rest, FJ[b, js + 1, F_NX], FJ[b, js + 1, F_NY], frec, ql, qr, out, res):
                return False
    for i in range(nx):
        for jr in (js, js + 1):
            fm = FJ[i, jr, F_MASS]
            for k in range(5):  # the pairs' donor terms as the face's donor values (fm * donor = their sum)
                FJ[i, jr, F_DONOR + k] = FJ[i, jr, F_DONOR + k] / fm if fm != 0.0 else 0.0
        FJ[i, js, F_URX] = FJ[i, js, F_ULX]  # each record serves one cell: the other side is the empty row
        FJ[i, js, F_URY] = FJ[i, js, F_ULY]
        FJ[i, js + 1, F_ULX] = FJ[i, js + 1, F_URX]
        FJ[i, js + 1, F_ULY] = FJ[i, js + 1, F_URY]
    return True


@njit(cache=True, inline="always")
def radial_shift(nu, X, Y, W, i, j, ny_, y_face):
    """Change of the normal stress from the centre of cell (i, j) to a face at radius y_face.

    The 2D form of godunov1d.equilibrium_shift: at rest a radial
    equilibrium has d sigma_yy / dy = (s_thth - s_yy) / y ((1.1), erratum 4);
    extrapolating sigma_yy along it to the face (the face's normal stress
    takes the part n_y^2) keeps such a state from creeping.  Planar: zero.
    """
    if nu == 0 or ny_ == 0.0:
        return 0.0
    yc = 0.25 * (Y[i, j] + Y[i + 1, j] + Y[i + 1, j + 1] + Y[i, j + 1])
    return ny_ * ny_ * (W[i, j, STT] - W[i, j, SYY]) / yc * (y_face - yc)


@njit(cache=True, inline="always")
def _face(kind, tol, nu, X, Y, C, S, Vi, bc_value, mats, mid, W, aux, il, jl, ir, jr, nx_, ny_, ln, area, w,
          y_face, F, fi, fj, ql, qr, out, res):
    """One face by its code: geometry into F[fi, fj], then the decay and fluxes (none between voids)."""
    F[fi, fj, F_NX] = nx_
    F[fi, fj, F_NY] = ny_
    F[fi, fj, F_LEN] = ln
    F[fi, fj, F_AREA] = area
    code = C[fi, fj]
    if code == FACE_NONE or code == FACE_SLIDE:  # a slide face: slide_line fills it
        for k in range(F_NX):
            F[fi, fj, k] = 0.0
        return True
    bvalue = bc_value[Vi[fi, fj]] if Vi[fi, fj] >= 0 else 0.0
    side = S[fi, fj]
    dsl = radial_shift(nu, X, Y, W, il, jl, ny_, y_face) if code < 0 or side > 0 else 0.0
    dsr = radial_shift(nu, X, Y, W, ir, jr, ny_, y_face) if code < 0 or side < 0 else 0.0
    return face_flux(kind, tol, code, side, bvalue, mats, mid, W, aux, il, jl, ir, jr, nx_, ny_, ln, area,
                     w, dsl, dsr, F, fi, fj, ql, qr, out, res)


@njit(cache=True, inline="always")
def _i_face(kind, tol, nu, dt, moving, X, Y, VX, VY, C, S, Vi, bc_value, mats, mid, W, aux, F, i, j,
            ql, qr, out, res):
    """The i-face (i, j), from node (i, j) to (i, j+1), n towards +i: its half-step geometry, then _face.

    ``moving`` False: the face on the current grid, at rest (the decays the
    node velocities come from).
    """
    nx = W.shape[0]
    vxa, vya, vxb, vyb = (VX[i, j], VY[i, j], VX[i, j + 1], VY[i, j + 1]) if moving else (0.0, 0.0, 0.0, 0.0)
    nx_, ny_, ln, area, w = _geometry(nu, dt, X[i, j], Y[i, j], X[i, j + 1], Y[i, j + 1], vxa, vya, vxb, vyb)
    return _face(kind, tol, nu, X, Y, C, S, Vi, bc_value, mats, mid, W, aux, i - 1 if i > 0 else 0, j,
                 i if i < nx else nx - 1, j, nx_, ny_, ln, area, w, 0.5 * (Y[i, j] + Y[i, j + 1]), F, i, j,
                 ql, qr, out, res)


@njit(cache=True, inline="always")
def _j_face(kind, tol, nu, dt, moving, X, Y, VX, VY, C, S, Vi, bc_value, mats, mid, W, aux, F, i, j,
            ql, qr, out, res):
    """The j-face (i, j), from node (i, j) to (i+1, j), n towards +j (see _i_face)."""
    ny = W.shape[1]
    vxa, vya, vxb, vyb = (VX[i, j], VY[i, j], VX[i + 1, j], VY[i + 1, j]) if moving else (0.0, 0.0, 0.0, 0.0)
    nx_, ny_, ln, area, w = _geometry(nu, dt, X[i, j], Y[i, j], X[i + 1, j], Y[i + 1, j], vxa, vya, vxb, vyb)
    # a -> b runs along +i: its clockwise normal points to -j
    return _face(kind, tol, nu, X, Y, C, S, Vi, bc_value, mats, mid, W, aux, i, j - 1 if j > 0 else 0,
                 i, j if j < ny else ny - 1, -nx_, -ny_, ln, area, -w, 0.5 * (Y[i, j] + Y[i + 1, j]), F, i, j,
                 ql, qr, out, res)


@njit(cache=True, inline="always")
def _geometry(nu, dt, xa, ya, xb, yb, vxa, vya, vxb, vyb):
    """Half-step normal (left of a -> b turned clockwise), length, mean area, swept volume, normal speed.

    The face from node a to node b moves with the node velocities over dt;
    its swept volume (positive along n) is exact for that motion.
    """
    xa1 = xa + dt * vxa
    ya1 = ya + dt * vya
    xb1 = xb + dt * vxb
    yb1 = yb + dt * vyb
    hx = 0.5 * (xa + xa1) - 0.5 * (xb + xb1)
    hy = 0.5 * (ya + ya1) - 0.5 * (yb + yb1)
    length = math.sqrt(hx * hx + hy * hy)
    if not length > 0.0:  # the side of an empty cell of a slide line's row
        return 0.0, 0.0, 0.0, 0.0, 0.0
    tx = -hx / length
    ty = -hy / length
    nx_ = ty
    ny_ = -tx
    rbar = 0.25 * (ya + ya1 + yb + yb1) if nu == 1 else 1.0
    area = length * rbar
    swept = polygon_volume(nu, xa, ya, xa1, ya1, xb1, yb1, xb, yb)
    w = swept / (dt * area) if area > 0.0 else 0.0
    return nx_, ny_, length, area, w


@unmanaged
def stable_dt(cfl, nu, X, Y, VX, VY, mid, W, aux):
    """CFL step: cfl * 2 A / sum over the faces of L (|u.n - w| + a), per cell (planar cell area A).

    For a rectangle dx * dy this is cfl / ((|u_x| + a)/dx + (|u_y| + a)/dy)
    when u is along an axis: the limit of the unsplit first-order scheme.
    """
    nx = W.shape[0]
    ny = W.shape[1]
    dt = 1e300
    for i in range(nx):
        for j in range(ny):
            if mid[i, j] < 0:
                continue
            ux = W[i, j, UX]
            uy = W[i, j, UY]
            a = aux[i, j, AUX_A]
            xs = (X[i, j], X[i + 1, j], X[i + 1, j + 1], X[i, j + 1])
            ys = (Y[i, j], Y[i + 1, j], Y[i + 1, j + 1], Y[i, j + 1])
            vx = (VX[i, j], VX[i + 1, j], VX[i + 1, j + 1], VX[i, j + 1])
            vy = (VY[i, j], VY[i + 1, j], VY[i + 1, j + 1], VY[i, j + 1])
            s = 0.0
            for k in range(4):
                k1 = (k + 1) % 4
                ex = xs[k1] - xs[k]
                ey = ys[k1] - ys[k]
                ln = math.sqrt(ex * ex + ey * ey)
                if ln > 0.0:
                    nxk = ey / ln
                    nyk = -ex / ln
                    wn = 0.5 * ((vx[k] + vx[k1]) * nxk + (vy[k] + vy[k1]) * nyk)
                    s += ln * (abs(ux * nxk + uy * nyk - wn) + a)
            A = polygon_volume(0, xs[0], ys[0], xs[1], ys[1], xs[2], ys[2], xs[3], ys[3])
            d = cfl * 2.0 * A / s if s > 0.0 else 1e300
            if d < dt:
                dt = d
    return dt


@unmanaged
def godunov2d_step(dt, nu, kind, tol, X, Y, VX, VY, mid, mats, W, cons, aux, CI, SI, VI, CJ, SJ, VJ, bc_value,
                   FI, FJ, js, cover, frec, scratch, diag):
    """Advance the 2D state by one step of length dt (arrays updated in place).

    X, Y nodes (moved by dt VX, dt VY); W, cons, aux cell arrays (mid < 0:
    void, not updated); CI, SI, VI and CJ, SJ, VJ the face codes (FACE_FLOW);
    FI (nx+1, ny, NF) and FJ (nx, ny+1, NF) receive the faces' records;
    js >= 0: a slide line between node rows js and js + 1 (slide_line; -1: none);
    scratch is a work array (4, NOUT).  Returns the status code (godunov1d's codes, also
    in diag[0]) and the offending cell or face as diag[1], diag[2].
    """
    nx = W.shape[0]
    ny = W.shape[1]
    ql = scratch[0, :Q.NQ]
    qr = scratch[1, :Q.NQ]
    out = scratch[2]
    res = scratch[3]
    # i-faces: from node (i, j) to (i, j+1); n points to +i
    for i in range(nx + 1):
        for j in range(ny):
            if not _i_face(kind, tol, nu, dt, True, X, Y, VX, VY, CI, SI, VI, bc_value, mats, mid, W, aux, FI, i, j,
                           ql, qr, out, res):
                diag[0] = ERR_DECAY
                diag[1] = i
                diag[2] = j
                return ERR_DECAY
    # j-faces: from node (i, j) to (i+1, j); n points to +j
    for i in range(nx):
        for j in range(ny + 1):
            if not _j_face(kind, tol, nu, dt, True, X, Y, VX, VY, CJ, SJ, VJ, bc_value, mats, mid, W, aux, FJ, i, j,
                           ql, qr, out, res):
                diag[0] = ERR_DECAY
                diag[1] = nx + 1 + i
                diag[2] = j
                return ERR_DECAY
    if js >= 0 and not slide_line(kind, tol, nu, dt, True, X, Y, VX, VY, mid, mats, W, aux, FJ, js, cover, frec,
                                  ql, qr, out, res):
        diag[0] = ERR_DECAY
        diag[1] = nx + 1
        diag[2] = js
        return ERR_DECAY
    # corrector
    cur = -1
    mat = mats[0]
    for i in range(nx):
        for j in range(ny):
            if mid[i, j] < 0:  # void
                continue
            if mid[i, j] != cur:
                cur = mid[i, j]
                mat = mats[cur]
            h = 0.5 * dt
            xs0 = (X[i, j], X[i + 1, j], X[i + 1, j + 1], X[i, j + 1])
            ys0 = (Y[i, j], Y[i + 1, j], Y[i + 1, j + 1], Y[i, j + 1])
            vxs = (VX[i, j], VX[i + 1, j], VX[i + 1, j + 1], VX[i, j + 1])
            vys = (VY[i, j], VY[i + 1, j], VY[i + 1, j + 1], VY[i, j + 1])
            xh0 = xs0[0] + h * vxs[0]
            xh1 = xs0[1] + h * vxs[1]
            xh2 = xs0[2] + h * vxs[2]
            xh3 = xs0[3] + h * vxs[3]
            yh0 = ys0[0] + h * vys[0]
            yh1 = ys0[1] + h * vys[1]
            yh2 = ys0[2] + h * vys[2]
            yh3 = ys0[3] + h * vys[3]
            A_h = polygon_volume(0, xh0, yh0, xh1, yh1, xh2, yh2, xh3, yh3)
            V0 = polygon_volume(nu, xs0[0], ys0[0], xs0[1], ys0[1], xs0[2], ys0[2], xs0[3], ys0[3])
            V1 = polygon_volume(nu, xs0[0] + dt * vxs[0], ys0[0] + dt * vys[0], xs0[1] + dt * vxs[1],
                                ys0[1] + dt * vys[1], xs0[2] + dt * vxs[2], ys0[2] + dt * vys[2],
                                xs0[3] + dt * vxs[3], ys0[3] + dt * vys[3])
            # the four faces: (record array, index, sign of its normal out of this cell, this cell above/right)
            M0 = cons[i, j, 0]
            dM = 0.0
            dPx = 0.0
            dPy = 0.0
            dS0 = 0.0
            dS1 = 0.0
            dS2 = 0.0
            dS3 = 0.0
            dR = 0.0
            gxx = 0.0
            gxy = 0.0
            gyx = 0.0
            gyy = 0.0
            div = 0.0
            u_mean_x = 0.0
            u_mean_y = 0.0
            for k in range(4):
                if k == 0:
                    Fa, fi, fj, sgn = FI, i, j, -1.0
                elif k == 1:
                    Fa, fi, fj, sgn = FI, i + 1, j, 1.0
                elif k == 2:
                    Fa, fi, fj, sgn = FJ, i, j, -1.0
                else:
                    Fa, fi, fj, sgn = FJ, i, j + 1, 1.0
                fm = Fa[fi, fj, F_MASS]
                dM -= sgn * fm
                dPx -= sgn * Fa[fi, fj, F_PX]
                dPy -= sgn * Fa[fi, fj, F_PY]
                dS0 -= sgn * fm * Fa[fi, fj, F_DONOR + 0]
                dS1 -= sgn * fm * Fa[fi, fj, F_DONOR + 1]
                dS2 -= sgn * fm * Fa[fi, fj, F_DONOR + 2]
                dS3 -= sgn * fm * Fa[fi, fj, F_DONOR + 3]
                dR -= sgn * fm * Fa[fi, fj, F_DONOR + 4]
                if sgn > 0.0:  # this cell is below/left of the face
                    ufx = Fa[fi, fj, F_ULX]
                    ufy = Fa[fi, fj, F_ULY]
                else:
                    ufx = Fa[fi, fj, F_URX]
                    ufy = Fa[fi, fj, F_URY]
                onx = sgn * Fa[fi, fj, F_NX]
                ony = sgn * Fa[fi, fj, F_NY]
                ln = Fa[fi, fj, F_LEN]
                gxx += ufx * onx * ln
                gxy += ufx * ony * ln
                gyx += ufy * onx * ln
                gyy += ufy * ony * ln
                div += (ufx * onx + ufy * ony) * Fa[fi, fj, F_AREA]
                u_mean_x += 0.25 * ufx
                u_mean_y += 0.25 * ufy
            p_old = aux[i, j, AUX_P]
            M1 = M0 + dt * dM
            Px = cons[i, j, 1] + dt * dPx
            Py = cons[i, j, 2] + dt * dPy
            if nu == 1:  # hoop source of (1.1), balanced by the face areas
                Py -= dt * (W[i, j, STT] - p_old) * A_h
            exx = gxx / A_h
            eyy = gyy / A_h
            exy = 0.5 * (gxy + gyx) / A_h
            wxy = 0.5 * (gxy - gyx) / A_h   # spin: Jaumann rotation of the deviator
            theta = div / (0.5 * (V0 + V1)) if nu == 1 else exx + eyy   # the mean volume, as in 1D
            ett = theta - exx - eyy if nu == 1 else 0.0
            sxx = W[i, j, SXX]
            syy = W[i, j, SYY]
            sxy = W[i, j, SXY]
            mu2 = 2.0 * mat[L.SHEAR_MODULUS]
            dtM0 = dt * M0
            MSxx = cons[i, j, 3] + dt * dS0 + dtM0 * (mu2 * (exx - theta / 3.0) + 2.0 * wxy * sxy)
            MSyy = cons[i, j, 4] + dt * dS1 + dtM0 * (mu2 * (eyy - theta / 3.0) - 2.0 * wxy * sxy)
            MSxy = cons[i, j, 5] + dt * dS2 + dtM0 * (mu2 * exy + wxy * (syy - sxx))
            MStt = cons[i, j, 6] + dt * dS3 + dtM0 * mu2 * (ett - theta / 3.0)
            MR = cons[i, j, 7] + dt * dR
            if not (V1 > 0.0):
                diag[0] = ERR_TANGLED
                diag[1] = i
                diag[2] = j
                return ERR_TANGLED
            st, inv_M, rho, rs, p, a2, sep = compacted_state(mat, M1, V1, MR)
            if st != OK:
                diag[0] = st
                diag[1] = i
                diag[2] = j
                return st
            if sep:  # fractured: no shear strength
                nsxx = nsyy = nstt = nsxy = 0.0
            else:
                nsxx, nsyy, nstt, nsxy, _ = radial_return(mat, p, MSxx * inv_M, MSyy * inv_M, MStt * inv_M,
                                                         MSxy * inv_M)
            ux = Px * inv_M
            uy = Py * inv_M
            if rho < VOID_FRACTION * mat[L.RHO0]:  # a nearly empty cell: see godunov1d
                ux = u_mean_x
                uy = u_mean_y
                Px = M1 * ux
                Py = M1 * uy
            if not (math.isfinite(ux) and math.isfinite(uy) and math.isfinite(nsxx) and math.isfinite(nsyy)
                    and math.isfinite(nsxy) and math.isfinite(p)):
                diag[0] = ERR_NAN
                diag[1] = i
                diag[2] = j
                return ERR_NAN
            W[i, j, RHO] = rho
            W[i, j, UX] = ux
            W[i, j, UY] = uy
            W[i, j, SXX] = nsxx
            W[i, j, SYY] = nsyy
            W[i, j, SXY] = nsxy
            W[i, j, STT] = nstt
            W[i, j, RHO_STAR] = rs
            aux[i, j, AUX_P] = p
            aux[i, j, AUX_A] = math.sqrt(a2)
            cons[i, j, 0] = M1
            cons[i, j, 1] = Px
            cons[i, j, 2] = Py
            cons[i, j, 3] = M1 * nsxx
            cons[i, j, 4] = M1 * nsyy
            cons[i, j, 5] = M1 * nsxy
            cons[i, j, 6] = M1 * nstt
            cons[i, j, 7] = M1 * rs
    for i in range(nx + 1):
        for j in range(ny + 1):
            X[i, j] += dt * VX[i, j]
            Y[i, j] += dt * VY[i, j]
    diag[0] = OK
    return OK


@unmanaged
def _lagrangian(code):
    return code == FACE_INTERFACE or code == BC_FREE or code == BC_STRESS


@unmanaged
def surface_node_velocities(kind, tol, nu, X, Y, mid, mats, W, aux, CI, SI, VI, CJ, SJ, VJ, bc_kind, bc_value,
                            FI, FJ, js, cover, frec, VX, VY, cnt, cnty, scratch):
    """Node velocities of a grid whose material surfaces move with the material.

    Nodes on an interface or a free or loaded surface (Lagrangian faces)
    take the mean contact velocity (U n + V t, the gap's middle if the media
    separate) of those faces, from their decays on the current grid; the
    velocity normal to a wall, symmetry or transmitting side is zero.  Every
    other node is redistributed, as the 1D grid's interior faces are: its x
    velocity interpolated along its grid row between the nearest nodes that
    are Lagrangian or on the left/right side, its y velocity along its column
    likewise (the combined Lagrange-Euler grid of the paper).  A slide line
    (js >= 0): the nodes of both its rows are redistributed along their rows
    (unless another Lagrangian face holds them); the lower row's move
    normally with their faces' contact velocities, the upper row's with the
    lower row's polyline (run2d keeps them on it).  cnt and
    cnty are work arrays (the anchors of the rows and of the columns).
    """
    nx = W.shape[0]
    ny = W.shape[1]
    ql = scratch[0, :Q.NQ]
    qr = scratch[1, :Q.NQ]
    out = scratch[2]
    res = scratch[3]
    for i in range(nx + 1):
        for j in range(ny + 1):
            VX[i, j] = 0.0
            VY[i, j] = 0.0
            cnt[i, j] = 0.0
    for i in range(nx + 1):
        for j in range(ny):
            if not _lagrangian(CI[i, j]):
                continue
            if not _i_face(kind, tol, nu, 1.0, False, X, Y, VX, VY, CI, SI, VI, bc_value, mats, mid, W, aux, FI, i,
                           j, ql, qr, out, res):
                return False
            vx = 0.5 * (FI[i, j, F_ULX] + FI[i, j, F_URX])
            vy = 0.5 * (FI[i, j, F_ULY] + FI[i, j, F_URY])
            for jj in (j, j + 1):
                VX[i, jj] += vx
                VY[i, jj] += vy
                cnt[i, jj] += 1.0
    for i in range(nx):
        for j in range(ny + 1):
            slide = CJ[i, j] == FACE_SLIDE
            if not (_lagrangian(CJ[i, j]) or slide):
                continue
            if not _j_face(kind, tol, nu, 1.0, False, X, Y, VX, VY, CJ, SJ, VJ, bc_value, mats, mid, W, aux, FJ, i,
                           j, ql, qr, out, res):
                return False
            if slide:  # its geometry, for slide_line below
                continue
            vx = 0.5 * (FJ[i, j, F_ULX] + FJ[i, j, F_URX])
            vy = 0.5 * (FJ[i, j, F_ULY] + FJ[i, j, F_URY])
            for ii in (i, i + 1):
                VX[ii, j] += vx
                VY[ii, j] += vy
                cnt[ii, j] += 1.0
    if js >= 0 and not slide_line(kind, tol, nu, 1.0, False, X, Y, VX, VY, mid, mats, W, aux, FJ, js, cover, frec,
                                  ql, qr, out, res):
        return False
    for i in range(nx + 1):
        for j in range(ny + 1):
            if cnt[i, j] > 0.0:
                VX[i, j] /= cnt[i, j]
                VY[i, j] /= cnt[i, j]
            cnty[i, j] = cnt[i, j]
    if js >= 0:
        # the slide line's lower row moves normally with its material surfaces (y: the mean of
        # their contact velocities; where the soil flows across, the nodes are redistributed as
        # interior ones); along the line its nodes are redistributed like interior ones.
        # A node another Lagrangian face holds (the rod's corner, on its end face) moves with
        # that face: the mean with the slide faces would carry the corner out with the soil
        # that flows around it.  Along the line, a node that
        # followed the rod's side would shear the rod's top row of cells against the rows below,
        # which are redistributed between the rear and the end face
        for i in range(nx + 1):
            vy = 0.0
            n = 0.0
            for a in (i - 1, i):
                if 0 <= a < nx and mid[a, js - 1] >= 0 and cover[2, a] == 0.0:  # a material surface
                    vy += FJ[a, js, F_ULY]
                    n += 1.0
            if n > 0.0 and cnt[i, js] == 0.0:  # (a node another Lagrangian face holds keeps its motion)
                VY[i, js] = vy / n
                cnty[i, js] = 1.0
    # no motion through the fixed sides
    for j in range(ny + 1):
        if bc_kind[LEFT] != BC_FREE and bc_kind[LEFT] != BC_STRESS:
            VX[0, j] = 0.0
        if bc_kind[RIGHT] != BC_FREE and bc_kind[RIGHT] != BC_STRESS:
            VX[nx, j] = 0.0
    for i in range(nx + 1):
        if bc_kind[BOTTOM] != BC_FREE and bc_kind[BOTTOM] != BC_STRESS:
            VY[i, 0] = 0.0
        if bc_kind[TOP] != BC_FREE and bc_kind[TOP] != BC_STRESS:
            VY[i, ny] = 0.0
    if js >= 0:
        # the upper row slides: its x velocity is redistributed along it, its y velocity follows
        # the lower row's polyline (at the node's x, with the slope of the line)
        for i in range(nx + 1):
            cnty[i, js + 1] = 1.0
    # redistribution along rows (x velocity) and columns (y velocity)
    for j in range(ny + 1):
        _redistribute(X[:, j], VX[:, j], cnt[:, j])
    if js >= 0:
        k = 0
        for i in range(nx + 1):
            x = X[i, js + 1]
            while k < nx - 1 and X[k + 1, js] < x:
                k += 1
            dx = X[k + 1, js] - X[k, js]
            w = (x - X[k, js]) / dx if dx > 0.0 else 0.0
            w = min(max(w, 0.0), 1.0)
            slope = (Y[k + 1, js] - Y[k, js]) / dx if dx > 0.0 else 0.0
            vy_line = VY[k, js] + w * (VY[k + 1, js] - VY[k, js])
            vx_line = VX[k, js] + w * (VX[k + 1, js] - VX[k, js])
            VY[i, js + 1] = vy_line + slope * (VX[i, js + 1] - vx_line)
    for i in range(nx + 1):
        _redistribute(Y[i, :], VY[i, :], cnty[i, :])
    return True


@unmanaged
def _redistribute(pos, vel, anchored):
    """Along one grid line: velocities between anchors (anchored > 0, and both ends) in proportion to position."""
    n = pos.shape[0] - 1
    a = 0
    for b in range(1, n + 1):
        if anchored[b] > 0.0 or b == n:
            span = pos[b] - pos[a]
            for k in range(a + 1, b):
                x = (pos[k] - pos[a]) / span if span != 0.0 else (k - a) / (b - a)
                vel[k] = vel[a] + x * (vel[b] - vel[a])
            a = b


@unmanaged
def refresh_aux(mid, mats, W, aux):
    """p and a of every cell from its state (after set-up or a restart)."""
    nx = W.shape[0]
    ny = W.shape[1]
    for i in range(nx):
        for j in range(ny):
            if mid[i, j] < 0:
                continue
            p, a2, _ = eos_state(mats[mid[i, j]], W[i, j, RHO], W[i, j, RHO_STAR])
            aux[i, j, AUX_P] = p
            aux[i, j, AUX_A] = math.sqrt(a2)


@unmanaged
def conservative_from_primitive(nu, X, Y, W, cons):
    nx = W.shape[0]
    ny = W.shape[1]
    for i in range(nx):
        for j in range(ny):
            V = polygon_volume(nu, X[i, j], Y[i, j], X[i + 1, j], Y[i + 1, j], X[i + 1, j + 1], Y[i + 1, j + 1],
                               X[i, j + 1], Y[i, j + 1])
            M = W[i, j, RHO] * V
            cons[i, j, 0] = M
            cons[i, j, 1] = M * W[i, j, UX]
            cons[i, j, 2] = M * W[i, j, UY]
            for k in range(4):
                cons[i, j, 3 + k] = M * W[i, j, SXX + k]
            cons[i, j, 7] = M * W[i, j, RHO_STAR]
