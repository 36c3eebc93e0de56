"""Godunov's scheme on a moving 2D grid, planar or axisymmetric: the step (numba kernels).

One step from t^n to t^n + dt (the 1D scheme of godunov1d, face by face):

1. **Predictor and fluxes** at every face (faces.py: the decay in the face's
   frame, sampled on the ray of its motion; a slide line's faces in
   slideline.py); the swept volume is exact for nodes moving linearly in
   time, so a uniform state stays uniform (geometric conservation).
2. **Corrector.**  Conservative update of mass and momentum with the hoop
   source -sigma_thth A_xy (axisymmetric: (1.1), the planar cell area A_xy
   makes it balance the face areas exactly); donor-cell transport of
   M s_ij and M rho*; the deviator rate (1.2) with the Jaumann rotation,
   the velocity gradients from the contact velocities by Green's theorem;
   return to Y(p) (core.plasticity.radial_return, the 1D one); compaction
   memory rho* = max(rho*, rho).

Node velocities are given to the step: zero (a fixed grid), a prescribed
field, or from motion.surface_node_velocities.  The kernels take the named
containers of data.py; arrays are ghosted (mesh/ghosts.py) and the step
fills the ghost layers from the sides first.  Compiled without reference
counting (kernel.py), like the 1D step.
"""

from __future__ import annotations

import math

from numba import prange

from ...kernel import inline_kernel, unmanaged, unmanaged_apart, unmanaged_entry, unmanaged_parallel
from ...materials import layout as L
from ...mesh.ghosts import NG
from ...mesh.grid2d import fill_ghost_cells, fill_ghost_nodes, polygon_volume
from ..core.cellstate import AUX_A, AUX_P, VOID_FRACTION, compacted_state, eos_state
from ..core.plasticity import principal_tension_cutoff, radial_return
from ..core.status import ERR_DECAY, ERR_NAN, ERR_TANGLED, OK
from .data import (F_AREA, F_LEN, F_MASS, F_NX, F_NY, F_PX, F_PY, F_TRANSPORT, F_ULX, F_ULY, F_URX, F_URY, RHO,
                   RHO_STAR, STT, SXX, SXY, SYY, UX, UY)
from .faces import i_face_line, j_face_line
from .muscl import reconstruct_column
from .slideline import slide_line


@unmanaged_apart
def fill_ghosts(prm, nodes, cells, work):
    """The ghost layers of the nodes and the cells from the sides' kinds (mesh/grid2d.py)."""
    fill_ghost_nodes(nodes.X, nodes.Y)
    fill_ghost_cells(prm.bc_kind, prm.bc_value, cells.mid, cells.W, cells.aux, work.flips)


@inline_kernel
def _edge(xa, ya, xb, yb, vxa, vya, vxb, vyb):
    """One edge a -> b of a cell for its CFL step: (length, outward normal x, y, the normal speed of the edge).

    The edge b -> a gives the same length and the other three negated, to the last bit (a - b is
    -(b - a) in binary floating point, and so is every product and sum of negated terms): the
    corrector takes a cell's bottom edge from the top edge of the cell below it so.
    """
    ex = xb - xa
    ey = yb - ya
    ln = math.sqrt(ex * ex + ey * ey)
    if not ln > 0.0:
        return 0.0, 0.0, 0.0, 0.0
    nxk = ey / ln
    nyk = -ex / ln
    return ln, nxk, nyk, 0.5 * ((vxa + vxb) * nxk + (vya + vyb) * nyk)


@inline_kernel
def _edge_term(edge, ux, uy, a):
    """An edge's part of the CFL sum: L (|u.n - w| + a) (none for an edge of no length)."""
    ln, nxk, nyk, wn = edge
    return ln * (abs(ux * nxk + uy * nyk - wn) + a)


@inline_kernel
def _dt_of_edges(cfl, A, e0, e1, e2, e3, ux, uy, a):
    """The CFL step of one cell from its planar area and its four edges (:func:`_edge`) in order."""
    s = 0.0
    for e in (e0, e1, e2, e3):
        if e[0] > 0.0:
            s += _edge_term(e, ux, uy, a)
    return cfl * 2.0 * A / s if s > 0.0 else 1e300


@inline_kernel
def _cell_edges(xs, ys, vx, vy):
    """The four edges (:func:`_edge`) of a cell with corners xs, ys moving with vx, vy, counter-clockwise."""
    return (_edge(xs[0], ys[0], xs[1], ys[1], vx[0], vy[0], vx[1], vy[1]),
            _edge(xs[1], ys[1], xs[2], ys[2], vx[1], vy[1], vx[2], vy[2]),
            _edge(xs[2], ys[2], xs[3], ys[3], vx[2], vy[2], vx[3], vy[3]),
            _edge(xs[3], ys[3], xs[0], ys[0], vx[3], vy[3], vx[0], vy[0]))


@inline_kernel
def _cell_dt(cfl, xs, ys, vx, vy, ux, uy, a):
    """The CFL step of one cell: its corners xs, ys, their velocities vx, vy, its u and a (stable_dt)."""
    e0, e1, e2, e3 = _cell_edges(xs, ys, vx, vy)
    A = polygon_volume(0, xs[0], ys[0], xs[1], ys[1], xs[2], ys[2], xs[3], ys[3])
    return _dt_of_edges(cfl, A, e0, e1, e2, e3, ux, uy, a)


@unmanaged_apart
def _column_dt(cfl, nu, nodes, cells, i):
    """The CFL step of the cells (i, j) of one grid column (see :func:`stable_dt`)."""
    X = nodes.X
    Y = nodes.Y
    VX = nodes.VX
    VY = nodes.VY
    mid = cells.mid
    W = cells.W
    aux = cells.aux
    ny = W.shape[1] - 2 * NG
    dt = 1e300
    for j in range(NG, NG + ny):
        if mid[i, j] < 0:
            continue
        d = _cell_dt(cfl, (X[i, j], X[i + 1, j], X[i + 1, j + 1], X[i, j + 1]),
                     (Y[i, j], Y[i + 1, j], Y[i + 1, j + 1], Y[i, j + 1]),
                     (VX[i, j], VX[i + 1, j], VX[i + 1, j + 1], VX[i, j + 1]),
                     (VY[i, j], VY[i + 1, j], VY[i + 1, j + 1], VY[i, j + 1]), W[i, j, UX], W[i, j, UY],
                     aux[i, j, AUX_A])
        if d < dt:
            dt = d
    return dt


@unmanaged_entry
def smallest_column_dt(dts, nx):
    """The smallest of the columns' CFL steps dts[NG .. NG + nx - 1] (in order: the same for any threads)."""
    dt = 1e300
    for i in range(NG, NG + nx):
        if dts[i] < dt:
            dt = dts[i]
    return dt


@unmanaged_parallel
def stable_dt(cfl, nu, nodes, cells, work):
    """CFL step: cfl * 2 A / sum over the faces of L (|u.n - w| + a), per cell (planar cell area A).

    For a rectangle dx * dy this is cfl / ((|u_x| + a)/dx + (|u_y| + a)/dy)
    when u is along an axis: the limit of the unsplit first-order scheme.
    The columns in parallel (work.rows_dt), then their minimum (exact, so
    the same for any number of threads).
    """
    nx = cells.W.shape[0] - 2 * NG
    dts = work.rows_dt
    for i in prange(NG, NG + nx):
        dts[i] = _column_dt(cfl, nu, nodes, cells, i)
    return smallest_column_dt(dts, nx)


@inline_kernel
def _mean_contact_velocity(FI, FJ, i, j):
    """The mean of the contact velocities that cell (i, j) sees at its four faces (a nearly empty cell's
    velocity), summed in the order of the corrector's faces: left, right, bottom, top."""
    ux = 0.0
    uy = 0.0
    ux += 0.25 * FI[i, j, F_URX]
    uy += 0.25 * FI[i, j, F_URY]
    ux += 0.25 * FI[i + 1, j, F_ULX]
    uy += 0.25 * FI[i + 1, j, F_ULY]
    ux += 0.25 * FJ[i, j, F_URX]
    uy += 0.25 * FJ[i, j, F_URY]
    ux += 0.25 * FJ[i, j + 1, F_ULX]
    uy += 0.25 * FJ[i, j + 1, F_ULY]
    return ux, uy


@unmanaged_apart
def _correct_row(prm, mats, nodes, cells, faces, states, i):
    """The corrector of the cells (i, j) of one grid column: (status, the failing j or -1, the column's next dt).

    Conservative update of mass and momentum with the hoop source -sigma_thth
    A_xy (axisymmetric: (1.1), balanced by the face areas); donor-cell
    transport of M s_ij and M rho*; the deviator rate (1.2) with the Jaumann
    rotation, the velocity gradients from the contact velocities by Green's
    theorem; return to Y(p) and the principal tension cut-off
    (prm.principal_cutoff); compaction memory rho* = max(rho*, rho).  Reads
    only the face records and the column's own cells (at order 2 also their
    face states, for the hoop source at the half step): the columns are
    independent (and corrected in parallel).  With prm.cfl > 0 it also
    gives the column's CFL step for the next step, from the new state and
    node positions and the node velocities of this step: what stable_dt
    would find before the next step, to the last bit (a pass over the
    grid less: 14 % of a linearized planar step); else 1e300.
    """
    dt = prm.dt
    nu = prm.nu
    X = nodes.X
    Y = nodes.Y
    VX = nodes.VX
    VY = nodes.VY
    mid = cells.mid
    W = cells.W
    cons = cells.cons
    aux = cells.aux
    FI = faces.FI
    FJ = faces.FJ
    ny = W.shape[1] - 2 * NG
    cfl = prm.cfl
    dt_next = 1e300
    cur = -1
    mat = mats[0]
    below = -1   # the cell whose top edge (for the CFL step) is in top
    top = (0.0, 0.0, 0.0, 0.0)
    for j in range(NG, NG + ny):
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
            # (sgn fm) D as before speed2d is sgn (fm D) to the last bit: sgn is +-1
            dS0 -= sgn * Fa[fi, fj, F_TRANSPORT + 0]
            dS1 -= sgn * Fa[fi, fj, F_TRANSPORT + 1]
            dS2 -= sgn * Fa[fi, fj, F_TRANSPORT + 2]
            dS3 -= sgn * Fa[fi, fj, F_TRANSPORT + 3]
            dR -= sgn * Fa[fi, fj, F_TRANSPORT + 4]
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
        p_old = aux[i, j, AUX_P]
        M1 = M0 + dt * dM
        Px = cons[i, j, 1] + dt * dPx
        Py = cons[i, j, 2] + dt * dPy
        if nu == 1:  # hoop source of (1.1), balanced by the face areas
            if prm.order == 2:  # at the half step: the mean of the bottom and top face states' (muscl.py)
                sig_tt = 0.5 * ((states.JR[i, j, STT] - states.AJR[i, j, AUX_P])
                                + (states.JL[i, j + 1, STT] - states.AJL[i, j + 1, AUX_P]))
            else:
                sig_tt = W[i, j, STT] - p_old
            Py -= dt * sig_tt * A_h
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
        # M s_ij and M rho* at t^n: M0 times the cell's values, as the last corrector (or
        # conservative_from_primitive) formed them (data.NCONS: not stored)
        MSxx = M0 * sxx + dt * dS0 + dtM0 * (mu2 * (exx - theta / 3.0) + 2.0 * wxy * sxy)
        MSyy = M0 * syy + dt * dS1 + dtM0 * (mu2 * (eyy - theta / 3.0) - 2.0 * wxy * sxy)
        MSxy = M0 * sxy + dt * dS2 + dtM0 * (mu2 * exy + wxy * (syy - sxx))
        MStt = M0 * W[i, j, STT] + dt * dS3 + dtM0 * mu2 * (ett - theta / 3.0)
        MR = M0 * W[i, j, RHO_STAR] + dt * dR
        if not (V1 > 0.0):
            return ERR_TANGLED, j, dt_next
        st, inv_M, rho, rs, p, a2, sep = compacted_state(mat, M1, V1, MR)
        if st != OK:
            return st, j, dt_next
        if sep:  # fractured: no shear strength
            nsxx = nsyy = nstt = nsxy = 0.0
        else:
            nsxx, nsyy, nstt, nsxy, _ = radial_return(mat, p, MSxx * inv_M, MSyy * inv_M, MStt * inv_M,
                                                     MSxy * inv_M)
            if prm.principal_cutoff != 0:  # no principal tension beyond the cut-off (models.md 6)
                nsxx, nsyy, nstt, nsxy, _ = principal_tension_cutoff(p, mat[L.P_CUT], nsxx, nsyy, nstt, nsxy)
        ux = Px * inv_M
        uy = Py * inv_M
        if rho < VOID_FRACTION * mat[L.RHO0]:  # a nearly empty cell: see godunov1d
            ux, uy = _mean_contact_velocity(FI, FJ, i, j)
            Px = M1 * ux
            Py = M1 * uy
        if not (math.isfinite(ux) and math.isfinite(uy) and math.isfinite(nsxx) and math.isfinite(nsyy)
                and math.isfinite(nsxy) and math.isfinite(p)):
            return ERR_NAN, j, dt_next
        W[i, j, RHO] = rho
        W[i, j, UX] = ux
        W[i, j, UY] = uy
        W[i, j, SXX] = nsxx
        W[i, j, SYY] = nsyy
        W[i, j, SXY] = nsxy
        W[i, j, STT] = nstt
        W[i, j, RHO_STAR] = rs
        aux[i, j, AUX_P] = p
        a_new = math.sqrt(a2)
        aux[i, j, AUX_A] = a_new
        if cfl > 0.0:  # the nodes where the step moves them (X += dt VX, below), with the same velocities
            xn = (xs0[0] + dt * vxs[0], xs0[1] + dt * vxs[1], xs0[2] + dt * vxs[2], xs0[3] + dt * vxs[3])
            yn = (ys0[0] + dt * vys[0], ys0[1] + dt * vys[1], ys0[2] + dt * vys[2], ys0[3] + dt * vys[3])
            if below == j - 1:  # the bottom edge: the top edge of the cell below, reversed (_edge)
                ln_b, nx_b, ny_b, wn_b = top
                e0 = (ln_b, -nx_b, -ny_b, -wn_b)
            else:
                e0 = _edge(xn[0], yn[0], xn[1], yn[1], vxs[0], vys[0], vxs[1], vys[1])
            e1 = _edge(xn[1], yn[1], xn[2], yn[2], vxs[1], vys[1], vxs[2], vys[2])
            e2 = _edge(xn[2], yn[2], xn[3], yn[3], vxs[2], vys[2], vxs[3], vys[3])
            e3 = _edge(xn[3], yn[3], xn[0], yn[0], vxs[3], vys[3], vxs[0], vys[0])
            top = e2
            below = j
            A1 = polygon_volume(0, xn[0], yn[0], xn[1], yn[1], xn[2], yn[2], xn[3], yn[3])
            d = _dt_of_edges(cfl, A1, e0, e1, e2, e3, ux, uy, a_new)   # what _cell_dt gives, to the last bit
            if d < dt_next:
                dt_next = d
        cons[i, j, 0] = M1
        cons[i, j, 1] = Px
        cons[i, j, 2] = Py
    return OK, -1, dt_next


@unmanaged_parallel
def godunov2d_step(prm, mats, nodes, cells, faces, states, work):
    """Advance the 2D state by one step of length prm.dt (arrays updated in place).

    Nodes move by dt (VX, VY); the cells' W, cons, aux are updated (mid < 0:
    void, not updated); faces.FI and faces.FJ receive the faces' records;
    prm.js >= 0: a slide line between node rows js and js + 1 (slideline.py;
    -1: none).  Returns the status code (core.status, also in work.diag[0])
    and the offending cell or face as diag[1], diag[2] (interior indices; a
    j-face's i is offset by nx + 1).

    The face passes and the corrector run over the grid's columns i in
    parallel (numba's prange; the threads as set by numba.set_num_threads):
    each column's faces write only their own records, with the column's own
    work vectors (work.rows_scratch[i]), and each column's cells read only
    the face records, so the result is the same bit for bit for any number
    of threads.  A failure is the one of the lowest column (as in a serial
    sweep); the columns are all done before it is reported.

    ``states``: at order 2 (prm.order) the face states of muscl.py, which the
    simulation fills before the node motion (:func:`reconstruct`); the faces
    read them instead of the cells.
    """
    dt = prm.dt
    X = nodes.X
    Y = nodes.Y
    VX = nodes.VX
    VY = nodes.VY
    diag = work.diag
    rows = work.rows
    jfail = work.rows_j
    rs = work.rows_scratch
    nx = cells.W.shape[0] - 2 * NG
    ny = cells.W.shape[1] - 2 * NG
    fill_ghosts(prm, nodes, cells, work)
    # i-faces: from node (i, j) to (i, j+1); n points to +i
    for i in prange(NG, NG + nx + 1):
        jfail[i] = i_face_line(prm, mats, nodes, cells, faces, states, i, True, False, rs[i])
    for i in range(NG, NG + nx + 1):
        if jfail[i] >= 0:
            diag[0] = ERR_DECAY
            diag[1] = i - NG
            diag[2] = jfail[i] - NG
            return ERR_DECAY
    # j-faces: from node (i, j) to (i+1, j); n points to +j
    for i in prange(NG, NG + nx):
        jfail[i] = j_face_line(prm, mats, nodes, cells, faces, states, i, True, False, rs[i])
    for i in range(NG, NG + nx):
        if jfail[i] >= 0:
            diag[0] = ERR_DECAY
            diag[1] = nx + 1 + i - NG
            diag[2] = jfail[i] - NG
            return ERR_DECAY
    if prm.js >= 0 and not slide_line(prm, mats, nodes, cells, faces, states, work, True):
        diag[0] = ERR_DECAY
        diag[1] = nx + 1
        diag[2] = prm.js - NG
        return ERR_DECAY
    # corrector
    dts = work.rows_dt
    for i in prange(NG, NG + nx):
        rows[i], jfail[i], dts[i] = _correct_row(prm, mats, nodes, cells, faces, states, i)
    for i in range(NG, NG + nx):
        if rows[i] != OK:
            diag[0] = rows[i]
            diag[1] = i - NG
            diag[2] = jfail[i] - NG
            return rows[i]
    for i in prange(NG, NG + nx + 1):
        for j in range(NG, NG + ny + 1):
            X[i, j] += dt * VX[i, j]
            Y[i, j] += dt * VY[i, j]
    diag[0] = OK
    return OK


@unmanaged_parallel
def reconstruct(prm, mats, nodes, cells, states, work):
    """Order 2: the ghost layers, then the face states of every cell for a step of prm.dt (muscl.py).

    The columns in parallel (each writes only its own cells' face states).
    """
    fill_ghosts(prm, nodes, cells, work)
    nx = cells.W.shape[0] - 2 * NG
    for i in prange(NG, NG + nx):
        reconstruct_column(prm, mats, nodes, cells, states, i)


@unmanaged
def refresh_aux(prm, mats, nodes, cells, work):
    """p and a of every interior cell from its state, then the ghost layers (after set-up or a restart)."""
    mid = cells.mid
    W = cells.W
    aux = cells.aux
    nx = W.shape[0] - 2 * NG
    ny = W.shape[1] - 2 * NG
    for i in range(NG, NG + nx):
        for j in range(NG, NG + ny):
            if mid[i, j] < 0:
                continue
            p, a2, _ = eos_state(mats[mid[i, j]], W[i, j, RHO], W[i, j, RHO_STAR])
            aux[i, j, AUX_P] = p
            aux[i, j, AUX_A] = math.sqrt(a2)
    fill_ghosts(prm, nodes, cells, work)


@unmanaged
def conservative_from_primitive(nu, nodes, cells):
    """cons of every interior cell from W and the node positions (M s_ij and M rho*: M times W, data.NCONS)."""
    X = nodes.X
    Y = nodes.Y
    W = cells.W
    cons = cells.cons
    nx = W.shape[0] - 2 * NG
    ny = W.shape[1] - 2 * NG
    for i in range(NG, NG + nx):
        for j in range(NG, NG + ny):
            V = polygon_volume(nu, X[i, j], Y[i, j], X[i + 1, j], Y[i + 1, j], X[i + 1, j + 1], Y[i + 1, j + 1],
                               X[i, j + 1], Y[i, j + 1])
            M = W[i, j, RHO] * V
            cons[i, j, 0] = M
            cons[i, j, 1] = M * W[i, j, UX]
            cons[i, j, 2] = M * W[i, j, UY]
