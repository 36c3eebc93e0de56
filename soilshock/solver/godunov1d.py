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
   face swept from r^n to r^(n+1) with mean area A (geometry.py)

       mass      F_m = A rho_f (u_f - w)
       momentum  F_p = A (rho_f u_f (u_f - w) - sigma_f)

   (a Lagrangian face carries only -A Sigma).
4. **Corrector.**  Conservative update of mass and momentum with the hoop
   source -sigma_thth (A_{i+1/2} - A_{i-1/2}) (eq. 1.1 with erratum 4),
   transport of rho s and rho rho* with the mass flux (donor cell), the
   deviator rate of (1.2) from the face velocities U (no rotation in 1D: the
   Jaumann rate is the material rate), return to Y(p), compaction memory
   rho* = max(rho*, rho).

Data are contiguous float64 arrays; the cell state ``W[i]`` has the layout of
a decay side state (riemann/state.py), so faces read it without copying.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..materials import layout as L
from ..materials.eos import pressure_c2, unloading_speed2
from ..materials.strength import longitudinal_speed2
from ..riemann import state as Q
from ..riemann.boundary import stress_boundary, wall_boundary
from ..riemann.dispatch import LINEARIZED, NONLINEAR
from ..riemann.linearized import acoustic, tension_limit
from ..riemann.nonlinear import nonlinear
from ..riemann.sample import FACE_RHO, FACE_SIGMA, FACE_U, NFACE, sample_decay
from .geometry import cell_volume, swept_area
from .plasticity import radial_return_1d

ADAPTIVE = 2  # predictor: nonlinear decay only where the jump is large

# face motion
FIXED = 0
LAGRANGE = 1
REDISTRIBUTE = 2

# boundary kinds
BC_WALL = 0
BC_FREE = 1
BC_STRESS = 2     # prescribed normal stress (a pressure history: sigma = -p(t))
BC_TRANSMIT = 3
BC_SYMMETRY = 4   # r = 0 of a cylinder or sphere: a wall

# status codes (diag[0]); diag[1] cell or face index
OK = 0
ERR_NAN = 1
ERR_DENSITY = 2
ERR_TANGLED = 3
ERR_DECAY = 4
ERR_MAX_DENSITY = 5

STATUS_TEXT = {
    OK: "ok",
    ERR_NAN: "a value became NaN or infinite",
    ERR_DENSITY: "the density became zero or negative",
    ERR_TANGLED: "two faces crossed (the grid tangled)",
    ERR_DECAY: "the decay problem at a face could not be solved",
    ERR_MAX_DENSITY: "the density reached the limit of the material's shock adiabat",
}


#: below this fraction of its reference density a cell counts as void (see the corrector)
VOID_FRACTION = 1e-3

# per-cell derived quantities kept between steps (aux[i, k])
AUX_P = 0    # pressure
AUX_A2 = 1   # longitudinal speed squared a^2 = c^2 + 4 mu/(3 rho)
NAUX = 2


@njit(cache=True, inline="always")
def separated(mat, p, rho, rho_star):
    """Has the material come apart (tension cut-off reached below its largest density)?

    Soil unloaded below the density at which its branch reaches the cut-off
    is a loose aggregate: no pressure beyond p_cut and no shear strength.  Its
    wave speed (time step, impedance) is the speed it regains when it is
    pushed together again, C_u(rho*) at the top of its unloading branch, not
    sqrt(4 mu/(3 rho)), which would grow without bound as a void opens.
    Soil at rest on its loading curve (rho = rho*) is not separated.
    """
    return p <= mat[L.P_CUT] and rho < rho_star


@njit(cache=True, inline="always")
def eos_state(mat, rho, rho_star):
    """(p, a^2, separated) of a material point: the one place the scheme asks its EOS.

    a^2 is the longitudinal speed squared, or for separated soil the
    reloading speed C_u(rho*)^2 (see :func:`separated`).
    """
    p, c2 = pressure_c2(mat, rho, rho_star)
    if separated(mat, p, rho, rho_star):
        return p, unloading_speed2(mat, rho_star), True
    return p, longitudinal_speed2(mat, rho, c2), False


@njit(cache=True)
def refresh_aux(mid, mats, W, aux):
    """p and a^2 of every cell from its state (after set-up or a restart)."""
    n = W.shape[0]
    cur = -1
    mat = mats[0]
    for i in range(n):
        if mid[i] != cur:
            cur = mid[i]
            mat = mats[cur]
        aux[i, AUX_P], aux[i, AUX_A2], _ = eos_state(mat, W[i, Q.RHO], W[i, Q.RHO_STAR])


@njit(cache=True)
def stable_dt(cfl, rf, wf, W, aux):
    """CFL time step: cfl * min dr / (|u - w| + a), a^2 = c^2 + 4 mu/(3 rho)."""
    n = W.shape[0]
    dt = 1e300
    for i in range(n):
        a = math.sqrt(aux[i, AUX_A2])
        u = W[i, Q.U]
        v = max(abs(u - wf[i]), abs(u - wf[i + 1]))
        d = cfl * (rf[i + 1] - rf[i]) / (v + a) if v + a > 0.0 else 1e300
        if d < dt:
            dt = d
    return dt


@njit(cache=True, inline="always")
def _jump_is_small(Wa, auxa, ia, Wb, auxb, ib, tol):
    """Adaptive predictor: is the acoustic decay good enough between states Wa[ia] and Wb[ib]?"""
    a2 = min(auxa[ia, AUX_A2], auxb[ib, AUX_A2])
    rho = min(Wa[ia, Q.RHO], Wb[ib, Q.RHO])
    if a2 <= 0.0:
        return False
    dsig = abs((Wb[ib, Q.S] - auxb[ib, AUX_P]) - (Wa[ia, Q.S] - auxa[ia, AUX_P])) / (rho * a2)
    du = abs(Wb[ib, Q.U] - Wa[ia, Q.U]) / math.sqrt(a2)
    drs = abs(Wb[ib, Q.RHO_STAR] - Wa[ia, Q.RHO_STAR]) / rho
    return dsig < tol and du < tol and drs < tol


@njit(cache=True, inline="always")
def _acoustic_face(Wa, auxa, ia, Wb, auxb, ib, ml, mr, mats, dsl, dsr, FO, f):
    """Linearized decay between the states Wa[ia] (left) and Wb[ib] (right) into FO[f].

    The states carry their p and a^2 in auxa, auxb (cells, or with order 2
    the reconstructed face states); ml, mr are the material rows; dsl, dsr
    shift the two normal stresses to the face (equilibrium reconstruction, see
    :func:`equilibrium_shift`).
    """
    a2l = auxa[ia, AUX_A2]
    a2r = auxb[ib, AUX_A2]
    U, sig, V, T, RL, RR, UR, flag = acoustic(
        Wa[ia, Q.RHO], Wa[ia, Q.U], Wa[ia, Q.V], Wa[ia, Q.S] - auxa[ia, AUX_P] + dsl, Wa[ia, Q.TAU], a2l,
        mats[ml, L.SHEAR_MODULUS],
        Wb[ib, Q.RHO], Wb[ib, Q.U], Wb[ib, Q.V], Wb[ib, Q.S] - auxb[ib, AUX_P] + dsr, Wb[ib, Q.TAU], a2r,
        mats[mr, L.SHEAR_MODULUS], tension_limit(mats[ml, L.P_CUT], mats[mr, L.P_CUT]),
        mats[ml, L.RHO_MAX], mats[mr, L.RHO_MAX])
    al = math.sqrt(a2l)
    ar = math.sqrt(a2r)
    FO[f, Q.OUT_U] = U
    FO[f, Q.OUT_SIGMA] = sig
    FO[f, Q.OUT_V] = V
    FO[f, Q.OUT_T] = T
    FO[f, Q.OUT_RL] = RL
    FO[f, Q.OUT_RR] = RR
    FO[f, Q.OUT_UR] = UR
    FO[f, Q.OUT_WL_HEAD] = Wa[ia, Q.U] - al
    FO[f, Q.OUT_WL_TAIL] = Wa[ia, Q.U] - al
    FO[f, Q.OUT_WR_HEAD] = Wb[ib, Q.U] + ar
    FO[f, Q.OUT_WR_TAIL] = Wb[ib, Q.U] + ar
    FO[f, Q.OUT_FLAG] = flag
    FO[f, Q.OUT_ITER] = 0


@njit(cache=True, inline="always")
def equilibrium_shift(nu, rf, W, stt, i, r_face):
    """Change of sigma_rr from the centre of cell i to the face at r_face in static equilibrium.

    At rest, d sigma_rr / dr = nu (sigma_thth - sigma_rr) / r (the momentum
    equation of (1.1) with erratum 4).  A decay that saw the raw cell values
    would turn this equilibrium jump between neighbours into a face velocity
    Delta sigma / (Z_l + Z_r) that never stops: the faces creep and the
    deviators drift.  Extrapolating sigma_rr to the face along the
    equilibrium gradient removes that (exactly for a piecewise-constant
    gradient); in planar geometry the shift is zero.
    """
    if nu == 0:
        return 0.0
    rc = 0.5 * (rf[i] + rf[i + 1])
    return nu * (stt[i] - W[i, Q.S]) / rc * (r_face - rc)


@njit(cache=True)
def _shifted(q, ds, work):
    for k in range(Q.NQ):
        work[k] = q[k]
    work[Q.S] = q[Q.S] + ds
    return work


@njit(cache=True)
def predictor(kind, tol, nu, rf, mid, mats, W, stt, aux, SL, AL, SR, AR, order, bc_kind, bc_value, FO):
    """Decay at every face (FO[f] has the layout of riemann/state.py).

    Order 1: the states of the two neighbouring cells (with the equilibrium
    shift in curvilinear geometry).  Order 2: the reconstructed and
    half-step evolved face states SL[f] (left of face f), SR[f] (right).
    """
    n = W.shape[0]
    nk = kind if kind != ADAPTIVE else NONLINEAR  # boundary faces: few, take the nonlinear form
    wl = np.empty(Q.NQ)
    wr = np.empty(Q.NQ)
    for f in (0, n):
        side = -1 if f == 0 else 1
        c = 0 if f == 0 else n - 1
        b = 0 if f == 0 else 1
        mat = mats[mid[c]]
        out = FO[f]
        k = bc_kind[b]
        if order == 2:
            q = SR[0] if f == 0 else SL[n]
        else:
            q = _shifted(W[c], equilibrium_shift(nu, rf, W, stt, c, rf[f]), wl)
        if k == BC_WALL or k == BC_SYMMETRY:
            wall_boundary(nk, q, mat, side, out)
        elif k == BC_FREE:
            stress_boundary(nk, q, mat, side, 0.0, out)
        elif k == BC_STRESS:
            stress_boundary(nk, q, mat, side, bc_value[b], out)
        elif order == 2:  # transmitting: the decay with a copy of the face state
            if f == 0:
                _acoustic_face(SR, AR, 0, SR, AR, 0, mid[c], mid[c], mats, 0.0, 0.0, FO, f)
            else:
                _acoustic_face(SL, AL, n, SL, AL, n, mid[c], mid[c], mats, 0.0, 0.0, FO, f)
        else:
            _acoustic_face(W, aux, c, W, aux, c, mid[c], mid[c], mats, 0.0, 0.0, FO, f)
    for f in range(1, n):
        ml = mid[f - 1]
        mr = mid[f]
        if order == 2:
            small = kind == LINEARIZED or (kind == ADAPTIVE and _jump_is_small(SL, AL, f, SR, AR, f, tol))
            if small:
                _acoustic_face(SL, AL, f, SR, AR, f, ml, mr, mats, 0.0, 0.0, FO, f)
            else:
                nonlinear(SL[f], SR[f], mats[ml], mats[mr], FO[f])
            continue
        dsl = equilibrium_shift(nu, rf, W, stt, f - 1, rf[f])
        dsr = equilibrium_shift(nu, rf, W, stt, f, rf[f])
        if kind == LINEARIZED or (kind == ADAPTIVE and _jump_is_small(W, aux, f - 1, W, aux, f, tol)):
            _acoustic_face(W, aux, f - 1, W, aux, f, ml, mr, mats, dsl, dsr, FO, f)
        else:
            nonlinear(_shifted(W[f - 1], dsl, wl), _shifted(W[f], dsr, wr), mats[ml], mats[mr], FO[f])


@njit(cache=True, inline="always")
def _minmod(a, b):
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@njit(cache=True)
def muscl_hancock(dt, nu, rf, wf, mid, mats, W, stt, aux, SL, AL, SR, AR):
    """Second-order face states: limited linear reconstruction and a half-step (Hancock).

    Density, velocity and the normal deviator are reconstructed with minmod
    slopes (zero at domain ends and next to another material); each cell's
    two face values are advanced by dt/2 with the primitive form of (1.1),
    (1.2) in 1D, evaluated with the slopes, and moved with their face
    (w dt/2).  SL[i + 1] is the right-face state of cell i, SR[i] its left.
    A cell whose face states would leave the admissible densities falls back
    to first order.  The compaction memory, shear components and hoop
    deviator stay piecewise constant.
    """
    n = W.shape[0]
    cur = -1
    mat = mats[0]
    for i in range(n):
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
        if 0 < i < n - 1 and mid[i - 1] == cur and mid[i + 1] == cur:
            rl = 0.5 * (rf[i - 1] + rf[i])
            rr = 0.5 * (rf[i + 1] + rf[i + 2])
            g_rho = _minmod((rho - W[i - 1, Q.RHO]) / (rc - rl), (W[i + 1, Q.RHO] - rho) / (rr - rc))
            g_u = _minmod((u - W[i - 1, Q.U]) / (rc - rl), (W[i + 1, Q.U] - u) / (rr - rc))
            g_s = _minmod((sv - W[i - 1, Q.S]) / (rc - rl), (W[i + 1, Q.S] - sv) / (rr - rc))
        mu = mat[L.SHEAR_MODULUS]
        c2 = aux[i, AUX_A2] - 4.0 * mu / (3.0 * rho)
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
            atg[f, AUX_A2] = a2f
            atg[f, AUX_P] = p


@njit(cache=True)
def face_velocities(rf, fmode, flo, fhi, FO, wf):
    """Velocities of the faces from their motion mode and the decay results."""
    nf = rf.shape[0]
    for f in range(nf):
        if fmode[f] == LAGRANGE:
            wf[f] = 0.5 * (FO[f, Q.OUT_U] + FO[f, Q.OUT_UR])
        elif fmode[f] == FIXED:
            wf[f] = 0.0
    for f in range(nf):
        if fmode[f] == REDISTRIBUTE:
            a = flo[f]
            b = fhi[f]
            x = (rf[f] - rf[a]) / (rf[b] - rf[a])
            wf[f] = wf[a] + x * (wf[b] - wf[a])


@njit(cache=True, inline="always")
def _face_state(Wa, auxa, ia, Wb, auxb, ib, mats, ml, mr, FO, f, w, res):
    """(rho, u, sigma) seen by face f moving at w: the decay sampled at xi = w."""
    U = FO[f, Q.OUT_U]
    if w <= U:
        if w < FO[f, Q.OUT_WL_HEAD]:
            return Wa[ia, Q.RHO], Wa[ia, Q.U], Wa[ia, Q.S] - auxa[ia, AUX_P]
        if w < FO[f, Q.OUT_WL_TAIL] and FO[f, Q.OUT_RL] < Wa[ia, Q.RHO]:
            sample_decay(Wa[ia], Wb[ib], mats[ml], mats[mr], FO[f], w, res)
            return res[FACE_RHO], res[FACE_U], res[FACE_SIGMA]
        return FO[f, Q.OUT_RL], U, FO[f, Q.OUT_SIGMA]
    UR = FO[f, Q.OUT_UR]
    if w < UR:  # inside a gap: void
        return 0.0, w, FO[f, Q.OUT_SIGMA]
    if w > FO[f, Q.OUT_WR_HEAD]:
        return Wb[ib, Q.RHO], Wb[ib, Q.U], Wb[ib, Q.S] - auxb[ib, AUX_P]
    if w > FO[f, Q.OUT_WR_TAIL] and FO[f, Q.OUT_RR] < Wb[ib, Q.RHO]:
        sample_decay(Wa[ia], Wb[ib], mats[ml], mats[mr], FO[f], w, res)
        return res[FACE_RHO], res[FACE_U], res[FACE_SIGMA]
    return FO[f, Q.OUT_RR], UR, FO[f, Q.OUT_SIGMA]


@njit(cache=True)
def godunov_step(dt, nu, kind, tol, order, rf, wf, fmode, flo, fhi, mid, mats, W, stt, cons, aux,
                 SL, AL, SR, AR, bc_kind, bc_value, FO, flux, diag):
    """Advance the state by one step of length dt (arrays updated in place).

    cons[i] = (M, P, M s_rr, M s_tt, M rho*) per cell; aux[i] = (p, a^2) is
    kept current; flux[f] = (F_m, F_p, donor s_rr, donor s_tt, donor rho*,
    A_swept).  Returns the status code (also in diag[0]) and the offending
    index in diag[1].
    """
    n = W.shape[0]
    nf = n + 1
    if order == 2:
        muscl_hancock(dt, nu, rf, wf, mid, mats, W, stt, aux, SL, AL, SR, AR)
    predictor(kind, tol, nu, rf, mid, mats, W, stt, aux, SL, AL, SR, AR, order, bc_kind, bc_value, FO)
    for f in range(nf):
        if FO[f, Q.OUT_FLAG] == Q.FLAG_FAILED or not math.isfinite(FO[f, Q.OUT_SIGMA]):
            diag[0] = ERR_DECAY
            diag[1] = f
            return ERR_DECAY
    face_velocities(rf, fmode, flo, fhi, FO, wf)
    res = np.empty(NFACE)
    wall_l = bc_kind[0] != BC_TRANSMIT
    wall_r = bc_kind[1] != BC_TRANSMIT
    for f in range(nf):
        w = wf[f]
        A = swept_area(nu, rf[f], rf[f] + dt * w)
        flux[f, 5] = A
        if fmode[f] == LAGRANGE or (f == 0 and wall_l) or (f == n and wall_r):
            # a material surface: no mass crosses it, only the stress acts
            flux[f, 0] = 0.0
            flux[f, 1] = -A * FO[f, Q.OUT_SIGMA]
            continue
        cl = f - 1 if f > 0 else 0
        cr = f if f < n else n - 1
        if order == 2:
            rho_f, u_f, sig_f = _face_state(SL, AL, f, SR, AR, f, mats, mid[cl], mid[cr], FO, f, w, res)
        else:
            rho_f, u_f, sig_f = _face_state(W, aux, cl, W, aux, cr, mats, mid[cl], mid[cr], FO, f, w, res)
        fm = A * rho_f * (u_f - w)
        flux[f, 0] = fm
        flux[f, 1] = fm * u_f - A * sig_f
        d = cl if fm > 0.0 else cr
        flux[f, 2] = W[d, Q.S]
        flux[f, 3] = stt[d]
        flux[f, 4] = W[d, Q.RHO_STAR]
    # new face positions; faces must stay ordered
    for f in range(nf):
        rf[f] = rf[f] + dt * wf[f]
    for f in range(n):
        if not rf[f + 1] > rf[f]:
            diag[0] = ERR_TANGLED
            diag[1] = f
            return ERR_TANGLED
    cur = -1
    mat = mats[0]
    for i in range(n):
        if mid[i] != cur:
            cur = mid[i]
            mat = mats[cur]
        r0o = rf[i] - dt * wf[i]
        r1o = rf[i + 1] - dt * wf[i + 1]
        v_old = cell_volume(nu, r0o, r1o)
        v_new = cell_volume(nu, rf[i], rf[i + 1])
        M0 = cons[i, 0]
        fl0 = flux[i, 0]
        fr0 = flux[i + 1, 0]
        Al = flux[i, 5]
        Ar = flux[i + 1, 5]
        M1 = M0 - dt * (fr0 - fl0)
        P1 = cons[i, 1] - dt * (flux[i + 1, 1] - flux[i, 1]) - dt * (stt[i] - aux[i, AUX_P]) * (Ar - Al)
        # deviator rate (1.2) from the face velocities seen by this cell
        Ul = FO[i, Q.OUT_UR]
        Ur = FO[i + 1, Q.OUT_U]
        vh = 0.5 * (v_old + v_new)
        drh = 0.5 * ((rf[i + 1] - rf[i]) + (r1o - r0o))
        theta = (Ar * Ur - Al * Ul) / vh
        err = (Ur - Ul) / drh
        ett = (theta - err) / nu if nu > 0 else 0.0
        mu2dt = 2.0 * mat[L.SHEAR_MODULUS] * dt * M0
        MS = cons[i, 2] - dt * (fr0 * flux[i + 1, 2] - fl0 * flux[i, 2]) + mu2dt * (err - theta / 3.0)
        MT = cons[i, 3] - dt * (fr0 * flux[i + 1, 3] - fl0 * flux[i, 3]) + mu2dt * (ett - theta / 3.0)
        MR = cons[i, 4] - dt * (fr0 * flux[i + 1, 4] - fl0 * flux[i, 4])
        if not (M1 > 0.0):
            diag[0] = ERR_DENSITY if math.isfinite(M1) else ERR_NAN
            diag[1] = i
            return diag[0]
        rho = M1 / v_new
        if rho >= mat[L.RHO_MAX]:
            diag[0] = ERR_MAX_DENSITY
            diag[1] = i
            return ERR_MAX_DENSITY
        rs = MR / M1
        if rs < rho:
            rs = rho
        p, a2, sep = eos_state(mat, rho, rs)
        if sep:  # fractured: no shear strength, no shear stiffness
            srr = 0.0
            s_tt = 0.0
        else:
            srr, s_tt, _ = radial_return_1d(mat, nu, p, MS / M1, MT / M1)
        u = P1 / M1
        if rho < VOID_FRACTION * mat[L.RHO0]:
            # a nearly empty cell (a void opening in an Euler grid): its velocity is the
            # ratio of two vanishing numbers; give it the mean of its faces' (the momentum
            # so changed is of the order of its vanishing mass)
            u = 0.5 * (Ul + Ur)
            P1 = M1 * u
        if not (math.isfinite(u) and math.isfinite(srr) and math.isfinite(s_tt) and math.isfinite(p)):
            diag[0] = ERR_NAN
            diag[1] = i
            return ERR_NAN
        W[i, Q.RHO] = rho
        W[i, Q.U] = u
        W[i, Q.S] = srr
        W[i, Q.RHO_STAR] = rs
        stt[i] = s_tt
        aux[i, AUX_P] = p
        aux[i, AUX_A2] = a2
        cons[i, 0] = M1
        cons[i, 1] = P1
        cons[i, 2] = M1 * srr
        cons[i, 3] = M1 * s_tt
        cons[i, 4] = M1 * rs
    diag[0] = OK
    return OK


@njit(cache=True)
def conservative_from_primitive(nu, rf, W, stt, cons):
    n = W.shape[0]
    for i in range(n):
        V = cell_volume(nu, rf[i], rf[i + 1])
        M = W[i, Q.RHO] * V
        cons[i, 0] = M
        cons[i, 1] = M * W[i, Q.U]
        cons[i, 2] = M * W[i, Q.S]
        cons[i, 3] = M * stt[i]
        cons[i, 4] = M * W[i, Q.RHO_STAR]
