"""Godunov's scheme in Euler variables on a moving 1D grid (numba kernels).

One step from t^n to t^n + dt (the paper's "predictor" and "corrector"):

1. **Predictor.**  At every face the decay of the discontinuity between the
   two neighbouring cells (or a boundary form) gives the contact velocity U,
   the normal stress Sigma and the wave speeds (riemann/).
2. **Face motion.**  Fixed faces w = 0, Lagrangian faces (material
   interfaces, free and loaded surfaces) w = U, redistributed faces move in
   proportion between the non-redistributed faces of their block (the
   combined Lagrange-Euler grid of the paper).
3. **Fluxes.**  The decay is sampled on the face's ray x/t = w; through a
   face swept from r^n to r^(n+1) with mean area A (mesh/geometry1d.py)

       mass      F_m = A rho_f (u_f - w)
       momentum  F_p = A (rho_f u_f (u_f - w) - sigma_f)

   (a Lagrangian face carries only -A Sigma).
4. **Corrector.**  Conservative update of mass and momentum with the hoop
   source -sigma_thth (A_{i+1/2} - A_{i-1/2}) (eq. 1.1 with erratum 4),
   transport of rho s and rho rho* with the mass flux (donor cell), the
   deviator rate of (1.2) from the face velocities U (no rotation in 1D: the
   Jaumann rate is the material rate), return to Y(p), the principal tension
   cut-off (core.plasticity.principal_tension_cutoff_1d), compaction memory
   rho* = max(rho*, rho).

The kernels take their data as the named containers of :mod:`.data`
(``StepParams``, the material table, ``Faces``, ``Cells``, ``FaceStates``,
``Work``); arrays are ghosted (mesh/ghosts.py): the sweep runs over the
interior faces and cells and reads the neighbours of the end cells from the
ghost layer, which the step fills first from the boundaries.  The cell state
``W[i]`` has the layout of a decay side state (riemann/state.py), so faces
read it without copying.
"""

from __future__ import annotations

import math

from numba import prange

from ...kernel import inline_kernel, unmanaged, unmanaged_apart, unmanaged_apart_entry, unmanaged_parallel
from ...kernel import specialised, unmanaged_entry
from ...materials import layout as L
from ...mesh.geometry1d import cell_volume, swept_area
from ...mesh.ghosts import NG
from ...mesh.grid1d import FIXED, INTERIOR, LAGRANGE, REDISTRIBUTE, fill_ghosts
from ...riemann import state as Q
from ...riemann.boundary import boundary_decay
from ...riemann.dispatch import decay
from ...riemann.linearized import acoustic_contact, tension_limit
from ...riemann.sample import FACE_RHO, FACE_SIGMA, FACE_U, NFACE, acoustic_sample, sample_decay
from ..core.boundaries import BC_FREE, BC_STRESS, BC_TRANSMIT
from ..core.cellstate import AUX_A, AUX_P, VOID_FRACTION, compacted_state, eos_state, separated
from ..core.plasticity import principal_tension_cutoff_1d, radial_return_1d
from ..core.predictor import acoustic_is_taken, decay_solver
from ..core.radial import divergence_free_velocity
from ..core.status import ERR_DECAY, ERR_NAN, ERR_TANGLED, OK
from .data import (DT_NEXT, FR_MASS, FR_MOMENTUM, FR_SIGMA, FR_U, FR_UR)


@unmanaged
def refresh_aux(bc_kind, bc_value, faces, cells, mats):
    """p and a of every interior cell from its state, then the ghosts (after set-up or a restart)."""
    mid = cells.mid
    W = cells.W
    aux = cells.aux
    n = W.shape[0] - 2 * NG
    cur = -1
    mat = mats[0]
    for i in range(NG, NG + n):
        if mid[i] != cur:
            cur = mid[i]
            mat = mats[cur]
        p, a2, _ = eos_state(mat, W[i, Q.RHO], W[i, Q.RHO_STAR])
        aux[i, AUX_P] = p
        aux[i, AUX_A] = math.sqrt(a2)
    fill_ghosts(bc_kind, bc_value, faces.r, mid, W, cells.stt, aux)


@unmanaged
def stable_dt(cfl, faces, cells):
    """CFL time step: cfl * min dr / (|u - w| + a), a^2 = c^2 + 4 mu/(3 rho)."""
    rf = faces.r
    wf = faces.w
    W = cells.W
    aux = cells.aux
    n = W.shape[0] - 2 * NG
    dt = 1e300
    for i in range(NG, NG + n):
        a = aux[i, AUX_A]
        u = W[i, Q.U]
        v = max(abs(u - wf[i]), abs(u - wf[i + 1]))
        d = cfl * (rf[i + 1] - rf[i]) / (v + a) if v + a > 0.0 else 1e300
        if d < dt:
            dt = d
    return dt


@unmanaged
def equilibrium_shift(nu, r0, r1, s_rr, s_tt, r_face):
    """Change of sigma_rr from the centre of cell i to the face at r_face in static equilibrium.

    At rest, d sigma_rr / dr = nu (sigma_thth - sigma_rr) / r (the momentum
    equation of (1.1) with erratum 4).  A decay that saw the raw cell values
    would turn this equilibrium jump between neighbours into a face velocity
    Delta sigma / (Z_l + Z_r) that never stops: the faces creep and the
    deviators drift.  Extrapolating sigma_rr to the face along the
    equilibrium gradient removes that (exactly for a piecewise-constant
    gradient); in planar geometry the shift is zero.  (r0, r1) are the
    cell's faces, s_rr, s_tt its deviator.
    """
    if nu == 0:
        return 0.0
    rc = 0.5 * (r0 + r1)
    return nu * (s_tt - s_rr) / rc * (r_face - rc)


@inline_kernel
def _face_velocities(prm, rf, mid, W, f, u_back):
    """(u_l, u_r) at interior face f at first order: each cell's u along the divergence-free flow.

    ``u_back`` is the velocity of cell f - 2 at the start of the step: in the
    sweep that cell has been corrected already (godunov_step).

    The one-sided differences that limit the increment (see
    :func:`divergence_free_velocity`) are taken between interior cells of
    one material (the two media of an interface are not one flow, and a
    ghost cell repeats or mirrors the end cell): where one of them is not
    available the other one stands for both, and a cell with neither keeps
    its value.
    """
    nu = prm.nu
    cl = f - 1
    cr = f
    ul = W[cl, Q.U]
    ur = W[cr, Q.U]
    if nu == 0 or prm.divergence_free == 0:
        return ul, ur
    n = W.shape[0] - 2 * NG
    same = mid[cl] == mid[cr]
    across_l = ur - ul if same else 0.0
    across_r = ul - ur if same else 0.0
    away_l = ul - u_back if cl - 1 >= NG and mid[cl - 1] == mid[cl] else across_l
    away_r = ur - W[cr + 1, Q.U] if cr + 1 < NG + n and mid[cr + 1] == mid[cr] else across_r
    if not same:
        across_l = away_l
        across_r = away_r
    return (divergence_free_velocity(nu, 0.5 * (rf[cl] + rf[f]), rf[f], ul, across_l, away_l),
            divergence_free_velocity(nu, 0.5 * (rf[f] + rf[f + 1]), rf[f], ur, across_r, away_r))


@inline_kernel
def _minmod(a, b):
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


#: a cell whose neighbours' normal stresses differ by more than this strain (times its rho a^2)
#: in compression lies in a strong shock: its reconstruction is flat (see _in_strong_shock)
SHOCK_STRAIN = 0.1


@inline_kernel
def _in_strong_shock(W, aux, i):
    """Does cell i lie in a strong compressive shock (its reconstruction then flat, order 1)?

    Compression (u_{i+1} < u_{i-1}) with a jump of the normal stress between
    the neighbours above SHOCK_STRAIN rho_i a_i^2.  Why: a second-order
    reconstruction inside a captured shock overshoots, and a shock moving
    slowly through the grid sheds the overshoot behind it as acoustic noise
    (its wavelength is the distance the waves run while the shock crosses a
    cell).  The deviator is path-dependent: material that yielded in the
    shock and is then unloaded by the noise leaves the yield surface by
    (4 mu/3) ln(rho_max/rho) for good, an error that does not fall under
    refinement (two table1 media at 800 m/s: s behind the left shock
    -9.48 .. -10 MPa at order 2 against -10 exact; docs/verification.md).
    Inside the shock the first-order face states (the paper's scheme, whose
    shock profile is nearly monotone) are used, as Colella and Woodward's
    flattening does; smooth flow and weak waves keep the second order.
    """
    if not W[i + 1, Q.U] < W[i - 1, Q.U]:
        return False
    jump = (W[i + 1, Q.S] - aux[i + 1, AUX_P]) - (W[i - 1, Q.S] - aux[i - 1, AUX_P])
    a = aux[i, AUX_A]
    return abs(jump) > SHOCK_STRAIN * W[i, Q.RHO] * a * a


@unmanaged_apart
def muscl_hancock(prm, mats, faces, cells, states):
    """Second-order face states: limited linear reconstruction and a half-step (Hancock).

    Density, velocity and the normal deviator are reconstructed with minmod
    slopes from the two neighbours (at the ends, the ghost cells: zero slope
    at a free, loaded or transmitting end, the mirror image at a wall or the
    centre; zero next to another material); each cell's two face values are
    advanced by dt/2 with the primitive form of (1.1), (1.2) in 1D, evaluated
    with the slopes, and moved with their face (w dt/2).  Inside a strong
    compressive shock the slopes are zero (:func:`_in_strong_shock`).  SL[f] is the
    right-face state of the cell left of face f, SR[f] the left-face state of
    the cell right of it.  A cell whose face states would leave the
    admissible densities falls back to first order.  The compaction memory,
    shear components and hoop deviator stay piecewise constant.
    """
    dt = prm.dt
    nu = prm.nu
    rf = faces.r
    wf = faces.w
    mid = cells.mid
    W = cells.W
    stt = cells.stt
    aux = cells.aux
    SL = states.SL
    AL = states.AL
    SR = states.SR
    AR = states.AR
    n = W.shape[0] - 2 * NG
    cur = -1
    mat = mats[0]
    for i in range(NG, NG + n):
        if mid[i] != cur:
            cur = mid[i]
            mat = mats[cur]
        rc = 0.5 * (rf[i] + rf[i + 1])
        dr = rf[i + 1] - rf[i]
        rho = W[i, Q.RHO]
        u = W[i, Q.U]
        sv = W[i, Q.S]
        g_rho = 0.0
        g_u = 0.0
        g_s = 0.0
        if mid[i - 1] == cur and mid[i + 1] == cur and not _in_strong_shock(W, aux, i):
            rl = 0.5 * (rf[i - 1] + rf[i])
            rr = 0.5 * (rf[i + 1] + rf[i + 2])
            g_rho = _minmod((rho - W[i - 1, Q.RHO]) / (rc - rl), (W[i + 1, Q.RHO] - rho) / (rr - rc))
            g_u = _minmod((u - W[i - 1, Q.U]) / (rc - rl), (W[i + 1, Q.U] - u) / (rr - rc))
            g_s = _minmod((sv - W[i - 1, Q.S]) / (rc - rl), (W[i + 1, Q.S] - sv) / (rr - rc))
        if separated(mat, aux[i, AUX_P], rho, W[i, Q.RHO_STAR]):
            # come apart: no pressure beyond the cut-off and no shear stiffness, whatever its
            # density (its cached a is the reloading speed, which is no slope of p here: taken
            # as one, a near-empty cell next to a void was flung out at 4x the exact speed)
            mu = 0.0
            c2 = 0.0
        else:
            mu = mat[L.SHEAR_MODULUS]
            c2 = aux[i, AUX_A] ** 2 - 4.0 * mu / (3.0 * rho)
            if c2 < 0.0:
                c2 = 0.0
        theta = g_u + (nu * u / rc if nu > 0 else 0.0)
        rho_t = -u * g_rho - rho * theta
        u_t = -u * g_u + (g_s - c2 * g_rho + (nu * (sv - stt[i]) / rc if nu > 0 else 0.0)) / rho
        s_t = -u * g_s + 2.0 * mu * (g_u - theta / 3.0)
        ok = True
        for side in (0, 1):
            f = i if side == 0 else i + 1
            x = (-0.5 * dr if side == 0 else 0.5 * dr) + 0.5 * dt * wf[f]
            rf_ = rho + g_rho * x + 0.5 * dt * rho_t
            if not (rf_ > 0.0 and rf_ < mat[L.RHO_MAX]):
                ok = False
        for side in (0, 1):
            f = i if side == 0 else i + 1
            tgt = SR if side == 0 else SL
            atg = AR if side == 0 else AL
            for k in range(Q.NQ):
                tgt[f, k] = W[i, k]
            if ok:
                x = (-0.5 * dr if side == 0 else 0.5 * dr) + 0.5 * dt * wf[f]
                tgt[f, Q.RHO] = rho + g_rho * x + 0.5 * dt * rho_t
                tgt[f, Q.U] = u + g_u * x + 0.5 * dt * u_t
                tgt[f, Q.S] = sv + g_s * x + 0.5 * dt * s_t
            rs = W[i, Q.RHO_STAR]
            rho_f = tgt[f, Q.RHO]
            if rho_f > rs:
                rs = rho_f
            tgt[f, Q.RHO_STAR] = rs
            p, a2f, sep = eos_state(mat, rho_f, rs)
            tgt[f, Q.S] = 0.0 if sep else radial_return_1d(mat, nu, p, tgt[f, Q.S], stt[i])[0]
            atg[f, AUX_A] = math.sqrt(a2f)
            atg[f, AUX_P] = p


@unmanaged
def _load_side(Wc, i, ds, q):
    """Copy the state Wc[i] into q, its normal deviator shifted by ds."""
    for k in range(Q.NQ):
        q[k] = Wc[i, k]
    q[Q.S] = Wc[i, Q.S] + ds


@inline_kernel
def _interior_decay(f, nk, prm, mats, faces, cells, states, vectors, u_back):
    """Decay at interior face f by the solver nk into out (vectors = (ql, qr, out)).

    ql, qr receive the side states the decay saw: order 1 the cells (sigma
    shifted to the face in equilibrium, u along the divergence-free flow),
    order 2 the face states SL, SR.  ``u_back``: the velocity of cell f - 2
    at the start of the step (_face_velocities).  Inlined into the sweep, the
    decay itself a call (riemann/dispatch.py): as a kernel apart its call
    passed every word of the containers, some 190 a face, and the nonlinear
    1D step was 15-20 % slower (verification.md 7).
    """
    ql, qr, out = vectors
    rf = faces.r
    mid = cells.mid
    W = cells.W
    stt = cells.stt
    if prm.order == 2:
        _load_side(states.SL, f, 0.0, ql)
        _load_side(states.SR, f, 0.0, qr)
    else:
        nu = prm.nu
        _load_side(W, f - 1, equilibrium_shift(nu, rf[f - 1], rf[f], W[f - 1, Q.S], stt[f - 1], rf[f]), ql)
        _load_side(W, f, equilibrium_shift(nu, rf[f], rf[f + 1], W[f, Q.S], stt[f], rf[f]), qr)
        ql[Q.U], qr[Q.U] = _face_velocities(prm, rf, mid, W, f, u_back)
    decay(nk, ql, qr, mats[mid[f - 1]], mats[mid[f]], out)


@unmanaged_apart
def _end_decay(f, b, nk, prm, mats, faces, cells, states, vectors, u_back):
    """The boundary form at end face f (boundary slot b: 0 left, 1 right) by the solver nk into out.

    ``vectors`` = (ql, qr, out): ql receives the medium's state, qr is the
    boundary form's work vector (at a transmitting end, a copy of ql).
    ``u_back``: the velocity of cell f - 2 at the start of the step.  Apart:
    two faces a step, and the boundary forms' code stays out of the sweep's loop.
    """
    ql, qr, out = vectors
    nu = prm.nu
    rf = faces.r
    mid = cells.mid
    W = cells.W
    c = f if b == 0 else f - 1
    side = -1 if b == 0 else 1
    mat = mats[mid[c]]
    if prm.order == 2:
        _load_side(states.SR if b == 0 else states.SL, f, 0.0, ql)
    else:
        _load_side(W, c, equilibrium_shift(nu, rf[c], rf[c + 1], W[c, Q.S], cells.stt[c], rf[f]), ql)
        kind = prm.bc_kind[b]
        if prm.divergence_free != 0 and nu > 0 and (kind == BC_FREE or kind == BC_STRESS) and rf[f] > 0.0:
            # a material surface, like an interface: the end cell's u at it along the divergence-free
            # flow, limited by the difference to its interior neighbour (divergence_free_velocity)
            o = c + 1 if b == 0 else c - 1
            if mid[o] == mid[c]:
                d = W[c, Q.U] - (W[o, Q.U] if b == 0 else u_back)  # (the right end's neighbour: corrected)
                ql[Q.U] = divergence_free_velocity(nu, 0.5 * (rf[c] + rf[c + 1]), rf[f], W[c, Q.U], d, d)
    boundary_decay(nk, prm.bc_kind[b], ql, qr, mat, side, prm.bc_value[b], out)


@inline_kernel
def _side(Wc, auxc, i):
    """(rho, u, sigma, rho*, a) of the state Wc[i] with its cached p and a in auxc[i]."""
    return Wc[i, Q.RHO], Wc[i, Q.U], Wc[i, Q.S] - auxc[i, AUX_P], Wc[i, Q.RHO_STAR], auxc[i, AUX_A]


@inline_kernel
def _face_decay(f, prm, mats, faces, cells, states, vectors, u_back):
    """Decay at face f: (acoustic, U, U_R, Sigma, flag) and the acoustic side scalars.

    Interior faces where the predictor takes the acoustic decay
    (core.predictor.acoustic_is_taken) get it from the cells' cached p and a
    (``acoustic`` True; the side scalars rho, u, sigma at the cell, sigma at
    the face, a follow, for sampling).  Every other face (the nonlinear
    decay, boundary forms) fills out, ql and qr.  Order 1 reads the cells
    (sigma shifted to the face in equilibrium), order 2 the face states SL, SR.
    ``vectors`` = (ql, qr, out); ``u_back``: the velocity of cell f - 2 at the
    start of the step (the sweep has corrected it already).
    """
    out = vectors[2]
    nu = prm.nu
    rf = faces.r
    mid = cells.mid
    W = cells.W
    stt = cells.stt
    aux = cells.aux
    rl = ul = sl_face = sl = al = rr = ur = sr_face = sr = ar = 0.0
    b = faces.bc[f]
    if b == INTERIOR:
        cl = f - 1
        cr = f
        if prm.order == 2:
            rl, ul, sl_face, rsl, al = _side(states.SL, states.AL, f)
            rr, ur, sr_face, rsr, ar = _side(states.SR, states.AR, f)
            sl = sl_face
            sr = sr_face
        else:
            rl, ul, sl_face, rsl, al = _side(W, aux, cl)
            rr, ur, sr_face, rsr, ar = _side(W, aux, cr)
            sl = sl_face + equilibrium_shift(nu, rf[cl], rf[f], W[cl, Q.S], stt[cl], rf[f])
            sr = sr_face + equilibrium_shift(nu, rf[f], rf[f + 1], W[cr, Q.S], stt[cr], rf[f])
            ul, ur = _face_velocities(prm, rf, mid, W, f, u_back)
        U, sig, UR, flag = acoustic_contact(ul, sl, rl * al, ur, sr, rr * ar,
                                            tension_limit(mats[mid[cl], L.P_CUT], mats[mid[cr], L.P_CUT]))
        if acoustic_is_taken(prm.kind, prm.tol, (rl, ul, sl_face, rsl, al), (rr, ur, sr_face, rsr, ar), sl, sr,
                             sig, flag):
            return True, U, UR, sig, flag, rl, ul, sl_face, sl, al, rr, ur, sr_face, sr, ar
        _interior_decay(f, decay_solver(prm.kind), prm, mats, faces, cells, states, vectors, u_back)
    else:
        _end_decay(f, b, decay_solver(prm.kind), prm, mats, faces, cells, states, vectors, u_back)
    return (False, out[Q.OUT_U], out[Q.OUT_UR], out[Q.OUT_SIGMA], int(out[Q.OUT_FLAG]),
            rl, ul, sl_face, sl, al, rr, ur, sr_face, sr, ar)


@inline_kernel
def _face_step(f, prm, mats, faces, cells, states, vectors, u_back):
    """The decay at face f, its motion and its fluxes; writes the face's velocity and record.

    Returns (ok, U, U_R, F_m, F_p, A, s_d, t_d, rho*_d, r_old, r_new, w): the
    contact velocities, the mass and momentum fluxes through the swept area A,
    the donor's s_rr, s_tt and rho*, the face's old and new positions and its
    velocity -- what the correctors of its two cells need.  ``u_back``: the
    velocity of cell f - 2 at the start of the step (_face_velocities).
    """
    dt = prm.dt
    nu = prm.nu
    bc_kind = prm.bc_kind
    rf = faces.r
    wf = faces.w
    fmode = faces.motion
    FR = faces.record
    mid = cells.mid
    W = cells.W
    stt = cells.stt
    ql, qr, out, res = vectors
    cl = f - 1
    cr = f
    # ---- predictor: the decay at face f
    acoustic, U, UR, sig, flag, rl, ul, sl_face, sl, al, rr, ur, sr_face, sr, ar = _face_decay(
        f, prm, mats, faces, cells, states, (ql, qr, out), u_back)
    if flag == Q.FLAG_FAILED or not math.isfinite(sig):
        return False, U, UR, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    # ---- motion and fluxes
    w = 0.5 * (U + UR) if fmode[f] == LAGRANGE else wf[f]
    wf[f] = w
    r_old = rf[f]
    r_new = r_old + dt * w
    A = swept_area(nu, r_old, r_new)
    b = faces.bc[f]
    if fmode[f] == LAGRANGE or (b != INTERIOR and bc_kind[b] != BC_TRANSMIT):
        # a material surface: no mass crosses it, only the stress acts
        fm = 0.0
        fp = -A * sig
        s_d = 0.0
        t_d = 0.0
        rs_d = 0.0
    else:
        if acoustic:
            rho_f, u_f, sig_f = acoustic_sample(w, U, UR, sig, rl, ul, sl_face, sl, al,
                                                 mats[mid[cl], L.RHO_MAX], rr, ur, sr_face, sr, ar,
                                                 mats[mid[cr], L.RHO_MAX])
        else:
            sample_decay(ql, qr, mats[mid[cl]], mats[mid[cr]], out, w, res)
            rho_f = res[FACE_RHO]
            u_f = res[FACE_U]
            sig_f = res[FACE_SIGMA]
        fm = A * rho_f * (u_f - w)
        fp = fm * u_f - A * sig_f
        # the donor cell; beyond a transmitting end, its ghost (the edge cell repeated)
        d = cl if fm > 0.0 else cr
        s_d = W[d, Q.S]
        t_d = stt[d]
        rs_d = W[d, Q.RHO_STAR]
    FR[f, FR_U] = U
    FR[f, FR_UR] = UR
    FR[f, FR_SIGMA] = sig
    FR[f, FR_MASS] = fm
    FR[f, FR_MOMENTUM] = fp
    return True, U, UR, fm, fp, A, s_d, t_d, rs_d, r_old, r_new, w


@inline_kernel
def _cell_step(i, prm, mat, cells, left, right):
    """The corrector of cell i between its faces ``left`` and ``right`` (the tuples of _face_step).

    Mass and momentum with the hoop source -sigma_thth (A_r - A_l) (1.1,
    erratum 4); donor-cell transport of M s_rr, M s_tt, M rho*; the deviator
    rate (1.2) from the contact velocities the cell sees (U_R of its left face,
    U of its right one); return to Y(p); the principal tension cut-off if
    prm.principal_cutoff; compaction memory rho* >= rho.
    Returns (status, the stable step of the new state, and the new cell:
    rho, u, s_rr, rho*, s_tt, p, a, M, P); writes nothing (:func:`_store_cell`).
    """
    dt = prm.dt
    cfl = prm.cfl
    nu = prm.nu
    W = cells.W
    stt = cells.stt
    cons = cells.cons
    aux = cells.aux
    _, U_l, _, fm_l, fp_l, A_l, s_l, t_l, rs_l, r_old_l, r_new_l, w_l = left
    _, U, _, fm, fp, A, s_d, t_d, rs_d, r_old, r_new, w = right
    # (the cell sees the right contact velocity of its left face, U_R)
    U_l = left[2]
    if not r_new > r_new_l:
        return ERR_TANGLED, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    v_old = cell_volume(nu, r_old_l, r_old)
    v_new = cell_volume(nu, r_new_l, r_new)
    M0 = cons[i, 0]
    M1 = M0 - dt * (fm - fm_l)
    P1 = cons[i, 1] - dt * (fp - fp_l) - dt * (stt[i] - aux[i, AUX_P]) * (A - A_l)
    vh = 0.5 * (v_old + v_new)
    drh = 0.5 * ((r_new - r_new_l) + (r_old - r_old_l))
    theta = (A * U - A_l * U_l) / vh
    err = (U - U_l) / drh
    ett = (theta - err) / nu if nu > 0 else 0.0
    mu2dt = 2.0 * mat[L.SHEAR_MODULUS] * dt * M0
    MS = cons[i, 2] - dt * (fm * s_d - fm_l * s_l) + mu2dt * (err - theta / 3.0)
    MT = cons[i, 3] - dt * (fm * t_d - fm_l * t_l) + mu2dt * (ett - theta / 3.0)
    MR = cons[i, 4] - dt * (fm * rs_d - fm_l * rs_l)
    st, inv_M, rho, rs, p, a2, sep = compacted_state(mat, M1, v_new, MR)
    if st != OK:
        return st, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if sep:  # fractured: no shear strength, no shear stiffness
        srr = 0.0
        s_tt = 0.0
    else:
        srr, s_tt, _ = radial_return_1d(mat, nu, p, MS * inv_M, MT * inv_M)
        if prm.principal_cutoff != 0:  # no principal tension beyond the cut-off (models.md 6)
            srr, s_tt, _ = principal_tension_cutoff_1d(nu, p, mat[L.P_CUT], srr, s_tt)
    u = P1 * inv_M
    if rho < VOID_FRACTION * mat[L.RHO0]:
        # a nearly empty cell (a void opening in an Euler grid): its velocity is the
        # ratio of two vanishing numbers; give it the mean of its faces' (the momentum
        # so changed is of the order of its vanishing mass)
        u = 0.5 * (U_l + U)
        P1 = M1 * u
    if not (math.isfinite(u) and math.isfinite(srr) and math.isfinite(s_tt) and math.isfinite(p)):
        return ERR_NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    a = math.sqrt(a2)
    # the stable step of the new state, as stable_dt computes it
    v = max(abs(u - w_l), abs(u - w))
    d = cfl * (r_new - r_new_l) / (v + a) if v + a > 0.0 else 1e300
    return OK, d, rho, u, srr, rs, s_tt, p, a, M1, P1


@inline_kernel
def _store_cell(i, cells, new):
    """Write the new state of cell i (the tail of :func:`_cell_step`'s result)."""
    _, _, rho, u, srr, rs, s_tt, p, a, M1, P1 = new
    W = cells.W
    cons = cells.cons
    W[i, Q.RHO] = rho
    W[i, Q.U] = u
    W[i, Q.S] = srr
    W[i, Q.RHO_STAR] = rs
    cells.stt[i] = s_tt
    cells.aux[i, AUX_P] = p
    cells.aux[i, AUX_A] = a
    cons[i, 0] = M1
    cons[i, 1] = P1
    cons[i, 2] = M1 * srr
    cons[i, 3] = M1 * s_tt
    cons[i, 4] = M1 * rs


@unmanaged
def reconstruct(prm, mats, faces, cells, states):
    """What a step at second order does first: the ghosts, then the face states (muscl_hancock).

    Apart from the step (:func:`godunov_step_order2`, or a call before :func:`godunov_step_chunks`)
    so that a first-order run does not compile the reconstruction.
    """
    fill_ghosts(prm.bc_kind, prm.bc_value, faces.r, cells.mid, cells.W, cells.stt, cells.aux)
    muscl_hancock(prm, mats, faces, cells, states)


@inline_kernel
def _prepare_step(prm, mats, faces, cells, states, work):
    """What comes before the sweep: the ghosts, the face velocities of the faces that do not follow
    their own contact (fixed ones, and redistributed ones, which move in proportion between their
    block's end faces: the combined Lagrange-Euler grid; the ends' decays come first, and the sweep
    computes them again, by the same function, with the same result).  At second order the face
    states are made before (:func:`reconstruct`; the ghosts filled again here are the same)."""
    rf = faces.r
    wf = faces.w
    fmode = faces.motion
    flo = faces.lo
    fhi = faces.hi
    anchor = faces.anchor
    W = cells.W
    scratch = work.scratch
    n = W.shape[0] - 2 * NG
    f0 = NG
    f1 = NG + n
    fill_ghosts(prm.bc_kind, prm.bc_value, rf, cells.mid, W, cells.stt, cells.aux)
    vectors = (scratch[0, :Q.NQ], scratch[1, :Q.NQ], scratch[2])
    for f in range(f0, f1 + 1):
        if anchor[f] == 1 and fmode[f] == LAGRANGE:
            # (before the sweep: every cell holds the state at the start of the step)
            U, UR = _face_decay(f, prm, mats, faces, cells, states, vectors, W[f - 2, Q.U])[1:3]
            wf[f] = 0.5 * (U + UR)
    for f in range(f0, f1 + 1):
        if fmode[f] == FIXED:
            wf[f] = 0.0
        elif fmode[f] == REDISTRIBUTE:
            a = flo[f]
            b = fhi[f]
            x = (rf[f] - rf[a]) / (rf[b] - rf[a])
            wf[f] = wf[a] + x * (wf[b] - wf[a])


@unmanaged_apart_entry
def godunov_step(prm, mats, faces, cells, states, work):
    """Advance the state by one first-order step of length prm.dt (arrays updated in place).

    (At second order: :func:`godunov_step_order2`, which makes the face states first.)

    ``cells.cons[i]`` = (M, P, M s_rr, M s_tt, M rho*) per cell; ``cells.aux[i]``
    = (p, a) is kept current; ``faces.record[f]`` receives the contact and the
    fluxes of every face; ``work.scratch`` is a work array of shape (4, NOUT)
    whose slot DT_NEXT receives the stable step of the new state
    (:func:`stable_dt` with ``prm.cfl``, fused into the sweep).  Returns the
    status code (also in diag[0]) and the offending ghosted index in diag[1].

    First the ghost cells are filled from the boundaries (and, at second
    order, the face states reconstructed).  Then one sweep over the faces:
    the decay at face f, its motion and fluxes, then the corrector of cell
    f - 1, whose two faces are then known.  Cell f - 1 is written only after
    face f has read it, and face positions one face behind, so every decay
    sees the old state.  (:func:`godunov_step_chunks` is the same sweep in
    chunks on several threads.)

    Compiled without reference counting (kernel.py): array views made in the
    loop (a material's row) would otherwise cost atomic operations per cell,
    which were most of the time of a step.
    """
    rf = faces.r
    mid = cells.mid
    W = cells.W
    scratch = work.scratch
    diag = work.diag
    n = W.shape[0] - 2 * NG
    f0 = NG          # the left end face
    f1 = NG + n      # the right end face
    _prepare_step(prm, mats, faces, cells, states, work)
    vectors = (scratch[0, :Q.NQ], scratch[1, :Q.NQ], scratch[2], scratch[3, :NFACE])
    left = (True, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    cur = -1
    mat = mats[0]
    dt_next = 1e300
    # the velocity of cell f - 2 at the start of the step: the first-order face velocities of a
    # radial flow limit by it (_face_velocities), and the sweep corrects that cell before face f
    u_back = W[f0 - 2, Q.U]
    for f in range(f0, f1 + 1):
        u_left = W[f - 1, Q.U]  # (cell f - 1 before its corrector below: the next face's u_back)
        right = _face_step(f, prm, mats, faces, cells, states, vectors, u_back)
        if not right[0]:
            diag[0] = ERR_DECAY
            diag[1] = f
            return ERR_DECAY
        if f > f0:
            i = f - 1
            if mid[i] != cur:
                cur = mid[i]
                mat = mats[cur]
            new = _cell_step(i, prm, mat, cells, left, right)
            if new[0] != OK:
                diag[0] = new[0]
                diag[1] = i
                return new[0]
            _store_cell(i, cells, new)
            if new[1] < dt_next:
                dt_next = new[1]
            rf[i] = left[10]
        u_back = u_left
        left = right
    rf[f1] = left[10]
    scratch[DT_NEXT] = dt_next
    diag[0] = OK
    return OK


@unmanaged_entry
def godunov_step_order2(prm, mats, faces, cells, states, work):
    """:func:`godunov_step` at second order: the face states (:func:`reconstruct`), then the step.

    Two kernels, so that a first-order run compiles no reconstruction (and the step is called by
    its address, its code not generated again here).
    """
    reconstruct(prm, mats, faces, cells, states)
    return godunov_step(prm, mats, faces, cells, states, work)


def for_case(step, bc_kind, kind):
    """``step`` (:func:`godunov_step`, :func:`godunov_step_order2`) compiled for one simulation's boundary
    kinds ``bc_kind`` and predictor ``kind`` (kernel.specialised): the boundary forms and the decay solver
    it does not use are not compiled (docs/verification.md 7: the default run's compile)."""
    return specialised(step, BOUNDARY_FORMS=tuple(sorted({int(b) for b in bc_kind})),
                       DECAY_KINDS=(int(decay_solver.py_func(kind)),))


#: where the chunked sweep records a failure: the sweep position of face f's decay is 2 f, of cell i's
#: corrector 2 i + 3 (after the decay at its right face), so the first failure of a serial sweep is the
#: smallest position
NO_FAILURE = 1 << 62


@unmanaged_apart
def _sweep_chunk(prm, mats, faces, cells, states, chunks, k):
    """Chunk k of :func:`godunov_step_chunks`: its faces' decays and its cells' correctors."""
    rf = faces.r
    mid = cells.mid
    W = cells.W
    bounds = chunks.bounds
    nch = bounds.shape[0] - 1
    cs = chunks.scratch
    start = chunks.start
    first = chunks.first
    fail = chunks.fail
    code = chunks.code
    dtc = chunks.dt
    rlast = chunks.rlast
    lo = bounds[k]
    hi = bounds[k + 1]
    vectors = (cs[k, 0, :Q.NQ], cs[k, 1, :Q.NQ], cs[k, 2], cs[k, 3, :NFACE])
    fail[k] = NO_FAILURE
    code[k] = OK
    dt_next = 1e300
    left = (start[k, 0] != 0.0, start[k, 1], start[k, 2], start[k, 3], start[k, 4], start[k, 5],
            start[k, 6], start[k, 7], start[k, 8], start[k, 9], start[k, 10], start[k, 11])
    u_back = chunks.u_before[k]
    if not left[0]:
        fail[k] = 2 * lo
        code[k] = ERR_DECAY
    cur = -1
    mat = mats[0]
    f = lo + 1
    while f <= hi and code[k] == OK:
        u_left = W[f - 1, Q.U]
        if f == hi and k < nch - 1:
            right = (start[k + 1, 0] != 0.0, start[k + 1, 1], start[k + 1, 2], start[k + 1, 3],
                     start[k + 1, 4], start[k + 1, 5], start[k + 1, 6], start[k + 1, 7], start[k + 1, 8],
                     start[k + 1, 9], start[k + 1, 10], start[k + 1, 11])
        else:
            right = _face_step(f, prm, mats, faces, cells, states, vectors, u_back)
        if not right[0]:
            fail[k] = 2 * f
            code[k] = ERR_DECAY
            break
        i = f - 1
        if mid[i] != cur:
            cur = mid[i]
            mat = mats[cur]
        new = _cell_step(i, prm, mat, cells, left, right)
        if new[0] != OK:
            fail[k] = 2 * i + 3
            code[k] = new[0]
            break
        if new[1] < dt_next:
            dt_next = new[1]
        if i == lo and k > 0:   # written after every chunk is done (the previous one reads it)
            _, first[k, 1], first[k, 2], first[k, 3], first[k, 4], first[k, 5], first[k, 6], first[k, 7], \
                first[k, 8], first[k, 9], first[k, 10] = new
        else:
            _store_cell(i, cells, new)
            rf[i] = left[10]
        u_back = u_left
        left = right
        f += 1
    dtc[k] = dt_next
    rlast[k] = left[10]


@unmanaged_parallel
def godunov_step_chunks(prm, mats, faces, cells, states, work, chunks):
    """:func:`godunov_step` with the sweep in chunks of faces on several threads (the same result, bit for bit).

    ``chunks`` (data.Chunks) holds the chunks' first faces ``bounds`` (the
    last entry the right end face) and their work arrays.  Before the
    parallel sweeps, the decay at each chunk's first face is taken (from the
    state at the start of the step, as the serial sweep sees it) and the
    velocity of the cell before it kept; then each chunk sweeps its faces
    and corrects its cells, taking its last face's decay from the next
    chunk's (the first chunk's first face too, with the others); the new state of each
    later chunk's first cell (and its left face's
    position) is written after all chunks are done, since the previous
    chunk's last decays read them as they were.  Every face and cell is the
    same computation as in the serial sweep; a failure is the one the serial
    sweep meets first (the smallest sweep position, :data:`NO_FAILURE`).  At second order the face
    states are made before (:func:`reconstruct`).
    """
    rf = faces.r
    mid = cells.mid
    W = cells.W
    scratch = work.scratch
    diag = work.diag
    bounds = chunks.bounds
    nch = bounds.shape[0] - 1
    cs = chunks.scratch
    start = chunks.start        # (nch, 12): the decay at each chunk's first face
    first = chunks.first        # (nch, 11): the new state of each chunk's first cell
    fail = chunks.fail          # (nch,): the sweep position of the chunk's first failure
    code = chunks.code          # (nch,): its status
    dtc = chunks.dt             # (nch,): the chunk's stable step
    rlast = chunks.rlast        # (nch,): the new position of the chunk's last face
    u_before = chunks.u_before  # (nch,): the velocity of the cell before each chunk's first face
    _prepare_step(prm, mats, faces, cells, states, work)
    for k in range(nch):
        lo = bounds[k]
        u_before[k] = W[lo - 1, Q.U]
        vectors = (cs[k, 0, :Q.NQ], cs[k, 1, :Q.NQ], cs[k, 2], cs[k, 3, :NFACE])
        ok, U, UR, fm, fp, A, s_d, t_d, rs_d, r_old, r_new, w = _face_step(lo, prm, mats, faces, cells, states,
                                                                           vectors, W[lo - 2, Q.U])
        start[k, 0] = 1.0 if ok else 0.0
        start[k, 1] = U
        start[k, 2] = UR
        start[k, 3] = fm
        start[k, 4] = fp
        start[k, 5] = A
        start[k, 6] = s_d
        start[k, 7] = t_d
        start[k, 8] = rs_d
        start[k, 9] = r_old
        start[k, 10] = r_new
        start[k, 11] = w
    for k in prange(nch):
        # (a call, not the body itself: numba's parallel loops lose the writes made through a
        # container's fields in their own body, but not those of a function they call)
        _sweep_chunk(prm, mats, faces, cells, states, chunks, k)
    # the first failure in sweep order
    best = NO_FAILURE
    status = OK
    for k in range(nch):
        if fail[k] < best:
            best = fail[k]
            status = code[k]
    if status != OK:
        diag[0] = status
        diag[1] = best // 2 if status == ERR_DECAY else (best - 3) // 2
        return status
    dt_next = 1e300
    for k in range(nch):
        if k > 0:
            lo = bounds[k]
            _store_cell(lo, cells, (OK, first[k, 1], first[k, 2], first[k, 3], first[k, 4], first[k, 5],
                                    first[k, 6], first[k, 7], first[k, 8], first[k, 9], first[k, 10]))
            rf[lo] = start[k, 10]
        if dtc[k] < dt_next:
            dt_next = dtc[k]
    rf[bounds[nch]] = rlast[nch - 1]
    scratch[DT_NEXT] = dt_next
    diag[0] = OK
    return OK


@unmanaged
def conservative_from_primitive(nu, faces, cells):
    """cons = (M, M u, M s_rr, M s_tt, M rho*) of every interior cell from W, stt and the face positions."""
    rf = faces.r
    W = cells.W
    stt = cells.stt
    cons = cells.cons
    n = W.shape[0] - 2 * NG
    for i in range(NG, NG + n):
        V = cell_volume(nu, rf[i], rf[i + 1])
        M = W[i, Q.RHO] * V
        cons[i, 0] = M
        cons[i, 1] = M * W[i, Q.U]
        cons[i, 2] = M * W[i, Q.S]
        cons[i, 3] = M * stt[i]
        cons[i, 4] = M * W[i, Q.RHO_STAR]
