"""One face of the 2D grid: its half-step geometry, its decay in its own frame, its fluxes.

At every face, in its frame (normal n from the lower/left cell to the
upper/right one, tangent t), the states of its two cells are the decay
problem's sides (rho, u_n, u_t, s_nn, s_nt, rho*): the same decay kernels as
in 1D give the contact U, Sigma, the shear V, T of (2.14) and the waves; the
face moving with normal speed w sees the decay sampled on the ray xi = w
(riemann/sample.py), the tangential velocity and shear stress beyond or
inside the shear waves u -/+ b.  In the axisymmetric problem the normal
stresses are first carried to the face along the radial equilibrium
gradient (:func:`radial_shift`).  Through a face of mean area A moving with w:
mass F_m = A rho_f (u_nf - w), momentum F_m u_f - A (sigma_f n + tau_f t).

A face is described to :func:`face_flux` by a :class:`Face` (its code, the
medium's side at a boundary, its cells, its frame and motion) and the
sources of its two side states (the cells at first order, their face states
of muscl.py at second order); the record it fills is the face's row of FI or
FJ (layout data.F_*).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from ...kernel import compile_in_background, inline_kernel, unmanaged_apart
from ...materials import layout as L
from ...mesh.ghosts import NG
from ...mesh.grid2d import FACE_INTERFACE, FACE_NONE, FACE_SLIDE, polygon_volume
from ...riemann import state as Q
from ...riemann.boundary import boundary_decay
from ...riemann.dispatch import decay, decay_targets
from ...riemann.linearized import acoustic_contact, tension_limit
from ...riemann.sample import FACE_RHO, FACE_SIGMA, FACE_U, acoustic_sample, sample_decay
from ...riemann.shear import shear_decay, shear_impedance
from ..core.boundaries import BC_FREE, BC_STRESS, BC_TRANSMIT, BC_VELOCITY
from ..core.cellstate import AUX_A, AUX_P
from ..core.predictor import acoustic_is_taken, decay_solver
from ..core.radial import divergence_free_velocity
from .data import (F_AREA, F_LEN, F_MASS, F_NX, F_NY, F_PX, F_PY, F_SIGMA, F_TAU, F_TRANSPORT, F_ULX,
                   F_ULY, F_URX, F_URY, RHO, RHO_STAR, STT, SXX, SXY, SYY, UX, UY)


class Face(NamedTuple):
    """One face as face_flux sees it (built in the kernels; ghosted cell indices)."""

    code: int        # FACE_FLOW, FACE_INTERFACE or a boundary kind (a free surface against void too)
    side: int        # at a boundary: +1 the medium lies below/left of the face, -1 above/right
    bvalue: float    # at a boundary: the prescribed normal stress [Pa]
    il: int          # the cell below/left of the face
    jl: int
    ir: int          # the cell above/right
    jr: int
    nx: float        # half-step unit normal (from the lower/left cell to the upper/right one)
    ny: float
    length: float    # half-step length [m]
    area: float      # mean area (length, times the mean radius axisymmetric) [m^2 per rad]
    w: float         # normal speed of the face over the step [m/s]
    dsl: float       # shift of the sides' normal stresses to the face (radial_shift) [Pa]
    dsr: float
    dul: float       # increment of the sides' radial velocity u_y at the face (radial_velocity_increment)
    dur: float
    moving: bool     # the step's face (w its grid motion), not the node motion's decay at rest


@inline_kernel
def _face_frame(W, aux, i, j, nx_, ny_, tx, ty, duy):
    """State of cell (i, j) in a face's frame, its u_y increased by duy: (rho, u_n, u_t, s_nn, s_nt, rho*, p, a)."""
    ux = W[i, j, UX]
    uy = W[i, j, UY] + duy
    sxx = W[i, j, SXX]
    syy = W[i, j, SYY]
    sxy = W[i, j, SXY]
    tn_x = sxx * nx_ + sxy * ny_   # deviator times n
    tn_y = sxy * nx_ + syy * ny_
    return (W[i, j, RHO], ux * nx_ + uy * ny_, ux * tx + uy * ty, tn_x * nx_ + tn_y * ny_,
            tn_x * tx + tn_y * ty, W[i, j, RHO_STAR], aux[i, j, AUX_P], aux[i, j, AUX_A])


@inline_kernel
def _load(q, rho, un, ut, snn, snt, rs):
    q[Q.RHO] = rho
    q[Q.U] = un
    q[Q.V] = ut
    q[Q.S] = snn
    q[Q.TAU] = snt
    q[Q.RHO_STAR] = rs


@inline_kernel
def face_flux(prm, mats, cells, face, src, rec, scratch):
    """Decay, fluxes and contact at one face into its record ``rec`` (a row of FI or FJ).

    At a boundary (face.code >= 0) ``face.side`` says where the medium lies
    (+1 below/left of the face, -1 above/right, as in riemann/boundary.py) and
    the other cell is not read.  face.dsl, face.dsr shift the sides' normal
    stresses to the face (the equilibrium reconstruction, :func:`radial_shift`).
    ``src`` = (W_l, A_l, i_l, j_l, W_r, A_r, i_r, j_r): where the two side
    states are read (a state in the layout of a cell and its p and a): the
    cells themselves at first order, their face states at second order
    (muscl.py).  The materials and the donor of the transported deviator and
    memory are the cells'.  ``scratch`` rows: ql, qr, out, sampled face
    values.  Returns False if the decay failed.
    """
    kind = prm.kind
    bkind = face.code
    side = face.side
    il = face.il
    jl = face.jl
    ir = face.ir
    jr = face.jr
    nx_ = face.nx
    ny_ = face.ny
    area = face.area
    w = face.w
    mid = cells.mid
    W = cells.W
    aux = cells.aux
    ql = scratch[0, :Q.NQ]
    qr = scratch[1, :Q.NQ]
    out = scratch[2]
    res = scratch[3]
    Wl, Al, sil, sjl, Wr, Ar, sir, sjr = src
    if bkind >= 0:
        if side > 0:
            ir = il
            jr = jl
            Wr = Wl
            Ar = Al
            sir = sil
            sjr = sjl
        else:
            il = ir
            jl = jr
            Wl = Wr
            Al = Ar
            sil = sir
            sjl = sjr
    tx = -ny_
    ty = nx_
    rl, unl, utl, snl, stl, rsl, pl, al = _face_frame(Wl, Al, sil, sjl, nx_, ny_, tx, ty, face.dul)
    rr, unr, utr, snr, str_, rsr, pr, ar = _face_frame(Wr, Ar, sir, sjr, nx_, ny_, tx, ty, face.dur)
    ml = mid[il, jl]
    mr = mid[ir, jr]
    sigl_cell = snl - pl
    sigr_cell = snr - pr
    snl += face.dsl
    snr += face.dsr
    sigl = sigl_cell + face.dsl
    sigr = sigr_cell + face.dsr
    material_surface = (bkind >= 0 and bkind != BC_TRANSMIT) or bkind == FACE_INTERFACE
    fast = False
    if bkind < 0:
        # the acoustic decay (riemann.linearized.acoustic) from the cached speeds: its densities next to
        # the contact are not needed here (acoustic_sample gives the one on the face's ray), and
        # rho sqrt(a^2) is rho a to the last bit (sqrt(x^2) = |x| in binary floating point)
        U, sig, UR, flag = acoustic_contact(unl, sigl, rl * al, unr, sigr, rr * ar,
                                            tension_limit(mats[ml, L.P_CUT], mats[mr, L.P_CUT]))
        if flag == Q.FLAG_SEPARATED:
            V = utl
            T = 0.0
        else:
            V, T = shear_decay(shear_impedance(mats[ml, L.SHEAR_MODULUS], rl),
                               shear_impedance(mats[mr, L.SHEAR_MODULUS], rr), utl, utr, stl, str_)
        fast = acoustic_is_taken(kind, prm.tol, (rl, unl, sigl_cell, rsl, al), (rr, unr, sigr_cell, rsr, ar),
                                 sigl, sigr, sig, flag)
    if not fast:
        nk = decay_solver(kind)
        if side > 0 or bkind < 0:
            _load(ql, rl, unl, utl, snl, stl, rsl)
        if side < 0 or bkind < 0:
            _load(qr, rr, unr, utr, snr, str_, rsr)
        if bkind < 0:
            decay(nk, ql, qr, mats[ml], mats[mr], out)
        else:
            q = ql if side > 0 else qr
            other = qr if side > 0 else ql
            boundary_decay(nk, bkind, q, other, mats[ml], side, face.bvalue, out)  # transmitting: other = q
        U = out[Q.OUT_U]
        sig = out[Q.OUT_SIGMA]
        V = out[Q.OUT_V]
        T = out[Q.OUT_T]
        UR = out[Q.OUT_UR]
        flag = int(out[Q.OUT_FLAG])
    if flag == Q.FLAG_FAILED or not (math.isfinite(sig) and math.isfinite(T)):
        return False
    # the tangential velocity at the contact on its right side: V, but where the media separated each
    # side keeps its own (the decays give V = the left's, T = 0).  With V on the right too, the soil
    # that a face sweeping through it moves out of a cell carried its left neighbour's velocity along
    # the face: the difference fed back and grew tenfold every 0.04 ms in fractured sand ahead of a
    # rod, where the redistributed faces sweep through the soil at 100 m/s (verification.md 8.7)
    VR = utr if flag == Q.FLAG_SEPARATED else V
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
        # the shear waves (2.14) run at u -/+ b about the contact (b of the side the ray is on)
        if w <= U:
            ut_f, tau_f = (utl, stl) if w < U - math.sqrt(mats[ml, L.SHEAR_MODULUS] / rl) else (V, T)
        else:
            ut_f, tau_f = (utr, str_) if w > UR + math.sqrt(mats[mr, L.SHEAR_MODULUS] / rr) else (VR, T)
        fm = area * rho_f * (un_f - w)
    uxf = un_f * nx_ + ut_f * tx
    uyf = un_f * ny_ + ut_f * ty
    rec[F_MASS] = fm
    rec[F_PX] = fm * uxf - area * (sig_f * nx_ + tau_f * tx)
    rec[F_PY] = fm * uyf - area * (sig_f * ny_ + tau_f * ty)
    di = il if fm > 0.0 else ir
    dj = jl if fm > 0.0 else jr
    rec[F_TRANSPORT + 0] = fm * W[di, dj, SXX]
    rec[F_TRANSPORT + 1] = fm * W[di, dj, SYY]
    rec[F_TRANSPORT + 2] = fm * W[di, dj, SXY]
    rec[F_TRANSPORT + 3] = fm * W[di, dj, STT]
    rec[F_TRANSPORT + 4] = fm * W[di, dj, RHO_STAR]
    # the velocities the cells see at this face (the corrector's strain, the node motion's mean)
    if material_surface and face.moving:
        # no mass crosses a material surface, so its cells' densities follow the face's own motion w:
        # their deviators must take the same normal strain.  The nodes move with the mean of their
        # faces' U, so w is not U (by a quarter of U_0 - U_1 at a surface's ends): with U here a steel
        # rod's end cells parted in density and deviator by hundreds of MPa (docs/models.md 15)
        U = w
        UR = w
    elif flag == Q.FLAG_SEPARATED and bkind == FACE_INTERFACE:
        # the decay at rest for the node motion, the contact separated: the nodes follow the side of
        # the larger impedance (its cells stay whole; the softer side's take the gap)
        if rl * al >= rr * ar:
            UR = U
        else:
            U = UR
    rec[F_ULX] = U * nx_ + V * tx
    rec[F_ULY] = U * ny_ + V * ty
    rec[F_URX] = UR * nx_ + VR * tx
    rec[F_URY] = UR * ny_ + VR * ty
    rec[F_SIGMA] = sig
    rec[F_TAU] = T
    return True


@inline_kernel
def radial_shift(nu, X, Y, W, i, j, ny_, y_face):
    """Change of the normal stress from the centre of cell (i, j) to a face at radius y_face.

    The 2D form of godunov1d.kernels.equilibrium_shift: at rest a radial
    equilibrium has d sigma_yy / dy = (s_thth - s_yy) / y ((1.1), erratum 4);
    extrapolating sigma_yy along it to the face (the face's normal stress
    takes the part n_y^2) keeps such a state from creeping.  Planar: zero.
    """
    if nu == 0 or ny_ == 0.0:
        return 0.0
    yc = 0.25 * (Y[i, j] + Y[i + 1, j] + Y[i + 1, j + 1] + Y[i, j + 1])
    return ny_ * ny_ * (W[i, j, STT] - W[i, j, SYY]) / yc * (y_face - yc)


@inline_kernel
def radial_velocity_increment(Y, cells, cell, across, away, y_face):
    """The limited increment of a cell's u_y at its face at radius y_face, along the divergence-free flow.

    The 2D form of godunov1d.kernels.divergence_free_velocity (nu = 1, y the
    radius): u_y (y_c / y_face - 1), y_c the cell's centre as radial_shift
    takes it, limited by minmod with the one-sided differences of u_y to the
    cell ``across`` the face and from the cell ``away`` on the other side,
    each taken only if it is an interior cell of the same material (where one
    is missing the other stands for both; with neither: no increment).
    Without it the decay reads the velocity jump of a radial flow between
    piecewise-constant cells as a collision and leaves the cells less
    compressed than their faces (docs/models.md 13.2a; the soil beside an
    expanding cavity comes apart).  ``cell``, ``across``, ``away``: (i, j).
    """
    mid = cells.mid
    W = cells.W
    i, j = cell
    m = mid[i, j]
    if m < 0:
        return 0.0
    nx = W.shape[0] - 2 * NG
    ny = W.shape[1] - 2 * NG
    oi, oj = across
    ai, aj = away
    has_across = NG <= oi < NG + nx and NG <= oj < NG + ny and mid[oi, oj] == m
    has_away = NG <= ai < NG + nx and NG <= aj < NG + ny and mid[ai, aj] == m
    if not (has_across or has_away):
        return 0.0
    u = W[i, j, UY]
    d_across = W[oi, oj, UY] - u if has_across else u - W[ai, aj, UY]
    d_away = u - W[ai, aj, UY] if has_away else d_across
    yc = 0.25 * (Y[i, j] + Y[i + 1, j] + Y[i + 1, j + 1] + Y[i, j + 1])
    return divergence_free_velocity(1, yc, y_face, u, d_across, d_away) - u


@inline_kernel
def _face(prm, mats, nodes, cells, codes, rec, pair, geom, src, scratch):
    """One face by its code: geometry into its record, then the decay and fluxes (none between voids).

    ``codes`` = (code, side, value index) of the face (data.Faces), ``pair`` =
    (il, jl, ir, jr) its cells, ``geom`` = (n_x, n_y, length, area, w) of
    :func:`face_geometry` and the radius of the face's middle, ``src`` the
    sources of its side states (:func:`face_flux`).  At second order the
    equilibrium shift and the divergence-free increments are not applied:
    the face states' slopes carry both (as in 1D, models.md 13.10).
    """
    code, side, vi = codes
    il, jl, ir, jr = pair
    nx_, ny_, ln, area, w, y_face, moving = geom
    rec[F_NX] = nx_
    rec[F_NY] = ny_
    rec[F_LEN] = ln
    rec[F_AREA] = area
    if code == FACE_NONE or code == FACE_SLIDE:  # a slide face: slide_line fills it
        for k in range(F_NX):
            rec[k] = 0.0
        return True
    bvalue = prm.bc_value[vi] if vi >= 0 else 0.0
    nu = prm.nu
    W = cells.W
    first = prm.order == 1
    dsl = radial_shift(nu, nodes.X, nodes.Y, W, il, jl, ny_, y_face) if first and (code < 0 or side > 0) else 0.0
    dsr = radial_shift(nu, nodes.X, nodes.Y, W, ir, jr, ny_, y_face) if first and (code < 0 or side < 0) else 0.0
    dul = 0.0
    dur = 0.0
    if first and nu == 1 and prm.divergence_free != 0 and (code < 0 or code == BC_FREE or code == BC_STRESS):
        # interior faces, contacts and free or loaded surfaces (not walls, the axis, transmitting or
        # velocity sides): each side's u_y along the divergence-free radial flow
        if code < 0 or side > 0:
            dul = radial_velocity_increment(nodes.Y, cells, (il, jl), (ir, jr), (2 * il - ir, 2 * jl - jr), y_face)
        if code < 0 or side < 0:
            dur = radial_velocity_increment(nodes.Y, cells, (ir, jr), (il, jl), (2 * ir - il, 2 * jr - jl), y_face)
    return face_flux(prm, mats, cells, Face(code, side, bvalue, il, jl, ir, jr, nx_, ny_, ln, area, w, dsl, dsr,
                                            dul, dur, moving), src, rec, scratch)


@inline_kernel
def i_face(prm, mats, nodes, cells, faces, states, i, j, moving, scratch):
    """The i-face (i, j), from node (i, j) to (i, j+1), n towards +i: its half-step geometry, then _face.

    ``moving`` False: the face on the current grid, at rest (the decays the
    node velocities come from).  Ghosted indices; at a side of the grid the
    ghost cell beyond it is named but not read (the face's boundary form).
    ``states``: the face states of the second order (data.FaceStates; read at order 2 only).
    """
    X = nodes.X
    Y = nodes.Y
    if moving:
        vxa, vya, vxb, vyb = nodes.VX[i, j], nodes.VY[i, j], nodes.VX[i, j + 1], nodes.VY[i, j + 1]
    else:
        vxa, vya, vxb, vyb = 0.0, 0.0, 0.0, 0.0
    nx_, ny_, ln, area, w = face_geometry(prm.nu, prm.dt, X[i, j], Y[i, j], X[i, j + 1], Y[i, j + 1], vxa, vya,
                                          vxb, vyb)
    if prm.order == 2:
        src = (states.IL, states.AIL, i, j, states.IR, states.AIR, i, j)
    else:
        src = (cells.W, cells.aux, i - 1, j, cells.W, cells.aux, i, j)
    return _face(prm, mats, nodes, cells, (int(faces.CI[i, j]), int(faces.SI[i, j]), int(faces.VI[i, j])), faces.FI[i, j],
                 (i - 1, j, i, j), (nx_, ny_, ln, area, w, 0.5 * (Y[i, j] + Y[i, j + 1]), moving), src, scratch)


@inline_kernel
def j_face(prm, mats, nodes, cells, faces, states, i, j, moving, scratch):
    """The j-face (i, j), from node (i, j) to (i+1, j), n towards +j (see i_face)."""
    X = nodes.X
    Y = nodes.Y
    if moving:
        vxa, vya, vxb, vyb = nodes.VX[i, j], nodes.VY[i, j], nodes.VX[i + 1, j], nodes.VY[i + 1, j]
    else:
        vxa, vya, vxb, vyb = 0.0, 0.0, 0.0, 0.0
    nx_, ny_, ln, area, w = face_geometry(prm.nu, prm.dt, X[i, j], Y[i, j], X[i + 1, j], Y[i + 1, j], vxa, vya,
                                          vxb, vyb)
    if prm.order == 2:
        src = (states.JL, states.AJL, i, j, states.JR, states.AJR, i, j)
    else:
        src = (cells.W, cells.aux, i, j - 1, cells.W, cells.aux, i, j)
    # a -> b runs along +i: its clockwise normal points to -j
    return _face(prm, mats, nodes, cells, (int(faces.CJ[i, j]), int(faces.SJ[i, j]), int(faces.VJ[i, j])), faces.FJ[i, j],
                 (i, j - 1, i, j), (-nx_, -ny_, ln, area, -w, 0.5 * (Y[i, j] + Y[i + 1, j]), moving), src, scratch)


@inline_kernel
def face_geometry(nu, dt, xa, ya, xb, yb, vxa, vya, vxb, vyb):
    """Half-step normal (left of a -> b turned clockwise), length, mean area, normal speed.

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


@unmanaged_apart
def i_face_line(prm, mats, nodes, cells, faces, states, i, moving, lagrangian_only, scratch):
    """The i-faces (i, j) of one grid line, j = 0 .. ny - 1 (i_face): the first failing j, or -1.

    ``lagrangian_only``: only the material surfaces' faces (interfaces, free, loaded and driven
    sides: the decays the node motion takes, motion.py).  One function for the step and the node
    motion, so that the face's code is compiled into one kernel less (kernel.py).
    """
    CI = faces.CI
    ny = cells.W.shape[1] - 2 * NG
    for j in range(NG, NG + ny):
        if lagrangian_only and not moves_with_material(CI[i, j]):
            continue
        if not i_face(prm, mats, nodes, cells, faces, states, i, j, moving, scratch):
            return j
    return -1


@unmanaged_apart
def j_face_line(prm, mats, nodes, cells, faces, states, i, moving, lagrangian_only, scratch):
    """The j-faces (i, j) of one grid column, j = 0 .. ny (j_face): the first failing j, or -1.

    ``lagrangian_only``: the material surfaces' faces and the slide faces (their geometry, which
    the slide line reads) only (see i_face_line).
    """
    CJ = faces.CJ
    ny = cells.W.shape[1] - 2 * NG
    for j in range(NG, NG + ny + 1):
        if lagrangian_only and not (moves_with_material(CJ[i, j]) or CJ[i, j] == FACE_SLIDE):
            continue
        if not j_face(prm, mats, nodes, cells, faces, states, i, j, moving, scratch):
            return j
    return -1


@inline_kernel
def moves_through(kind):
    """Do the nodes of a side of this kind move along its normal (a free, loaded or driven side)?"""
    return kind == BC_FREE or kind == BC_STRESS or kind == BC_VELOCITY


@inline_kernel
def moves_with_material(code):
    """Is a face of this code a material surface (an interface, a free, loaded or driven side)?"""
    return code == FACE_INTERFACE or moves_through(code)


def compile_face_lines_in_background(prm, mats, nodes, cells, faces, states, work, decay_kinds,
                                     slide_line=None) -> int:
    """Start compiling the face lines, the decays they call (riemann.dispatch.decay_targets) and the
    kernel ``slide_line`` if one is given (it inlines the face's flux as they do) in one background
    process (kernel.compile_in_background), for the containers of one simulation: a first 2D run
    compiles its other kernels meanwhile.  The signatures are those the step and the node motion
    call them with (the containers as they are, a grid line's index, two flags, a scratch of decay
    vectors; the slide line: the work arrays and a flag); a face line returns the first failing
    face of the line or -1, the slide line whether it succeeded.  Returns the processes started."""
    from numba import typeof
    from numba.core import types

    common = (typeof(prm), typeof(mats), typeof(nodes), typeof(cells), typeof(faces), typeof(states))
    line = common + (types.int64, types.boolean, types.boolean, typeof(work.scratch))
    group = decay_targets(decay_kinds) + [(i_face_line, line, types.int64), (j_face_line, line, types.int64)]
    if slide_line is not None:
        group.append((slide_line, common + (typeof(work), types.boolean), types.boolean))
    return compile_in_background([group])
