"""The "cross" scheme: Lagrangian staggered grid (Wilkins / von Neumann-Richtmyer).

The paper (section 3, Fig. 2) checks its Godunov predictor against a solution
of the same decay problem by the "cross" scheme, "which approximates the
equations of flow theory in Lagrange variables ... without introducing
artificial viscosity with Courant number equal to unity (relative to the rate
of propagation of elastic longitudinal waves)".  This module is that scheme
for the 1D equations of scheme-notes.md (planar, cylindrical, spherical;
nu = 0, 1, 2), with the same materials, plasticity and boundary kinds as the
Godunov run (:mod:`soilshock.solver.godunov1d`).

Grid and unknowns (the "cross" of the stencil: velocities and stresses
staggered in space and time)::

    node   0        1        2             n-1       n
           o--------o--------o--- ... ---o---------o      r_j, u_j  (nodes)
               0        1                    n-1           rho, s_rr, s_tt,
                                                            rho*, p, q (cells)

Cell masses M_i = rho_i V_i (per unit area / radian / steradian, V from
:func:`.geometry.cell_volume`) never change (Lagrangian cells: mass is
conserved exactly); node masses are m_j = (M_{j-1} + M_j)/2, one half cell at
the ends.

One step t^n -> t^{n+1} = t^n + dt is the leapfrog in its velocity-Verlet
("kick-drift-kick") form, algebraically the classical leapfrog
u^{n+1/2} = u^{n-1/2} + (dt^{n-1/2} + dt^{n+1/2})/2 * F^n/m with variable
steps, but holding velocities at whole time levels so that outputs, momentum
totals and the landing on stop times need no interpolation:

1. half kick   u^{n+1/2} = u^n + (dt/2) F^n / m   (boundary forces at t^n),
2. drift       r^{n+1} = r^n + dt u^{n+1/2},
3. cells       rho^{n+1} = M / V^{n+1} (continuity, (1.1) first line); the
               deviator by (1.2) with lambda = 0 (no rotation in 1D: the
               Jaumann rate is the material rate), then the return to Y(p)
               (:func:`.plasticity.radial_return_1d`, the lambda > 0 branch);
               rho* = max(rho*, rho); p = f(rho; rho*);
4. forces      F^{n+1} from the new stresses (below),
5. half kick   u^{n+1} = u^{n+1/2} + (dt/2) F^{n+1} / m (boundary at t^{n+1}).

Strain increments (step 3) are logarithmic, exact for the piecewise-linear
velocity of a cell held constant over the step (u^{n+1/2}):
``de_rr = ln(dr^{n+1}/dr^n)``, ``dtheta = ln(V^{n+1}/V^n)`` and
``de_thth = (dtheta - de_rr)/nu`` (nu > 0; zero in planar).  Then
``ds_rr = 2 mu (de_rr - dtheta/3)``, ``ds_thth = 2 mu (de_thth - dtheta/3)``
(scheme-notes, "Deviator in 1D"); in planar this integrates exactly to the
paper's (2.7), s = s_ref - (4 mu/3) ln(rho/rho_ref), as the exact oracle does.

Forces (step 4).  The momentum equation rho Du/Dt = d sigma_rr/dr +
nu (sigma_rr - sigma_thth)/r ((1.1) with erratum 4 of seed-notes.md) is
discretized *compatibly*: the force on a node is minus the derivative of the
cell's stress power ``V (sigma_rr e_rr + nu sigma_thth e_thth)`` with respect
to the node velocity, with ``V e_rr = Abar (u_{j+1} - u_j)`` (Abar = V/dr,
the mean area of the cell) and ``V theta = A_{j+1} u_{j+1} - A_j u_j``
(A = r^nu).  Cell i pushes its nodes with

    left node  j = i     : +[(sigma_rr - sigma_thth) Abar + sigma_thth A_i]
    right node j = i + 1 : -[(sigma_rr - sigma_thth) Abar + sigma_thth A_{i+1}]

In planar geometry this is F_j = sigma_i - sigma_{i-1}; in every geometry a
hydrostatic state (sigma_rr = sigma_thth = const) gives F = 0 exactly
(well-balanced: a state at rest stays bitwise at rest), the internal forces
sum to zero (planar momentum changes only by the boundary impulses), and the
work of the node forces is the stress work of the cells (to the accuracy of
the time integration).

Artificial viscosity (``viscosity`` = c_q, default 0 as in the paper).  In a
compressing cell (du = u_{j+1} - u_j < 0, velocities u^{n+1/2})

    q = c_q^2 rho du^2 + c_l rho a |du|        (q = 0 in expansion)

is subtracted from the radial stress only, sigma_rr -> sigma_rr - q (a
"tensor" viscosity along r: its work q |e_rr| V is always dissipative, and a
hoop compression alone, e.g. homologous spherical convergence, is not
viscous).  c_q is the von Neumann-Richtmyer quadratic coefficient (1 to 2
are usual, Wilkins uses 2); the optional linear (Landshoff) term c_l
(``linear_viscosity``, default 0) damps the post-shock ringing.  a is the
elastic longitudinal speed.  q is a numerical stress: it enters the forces
and the time step, never the profile's p or sigma.

Time step (Wilkins' condition).  ``dt = cfl * min_i dr_i / (Q + sqrt(Q^2 + a_i^2))``
with ``a^2 = c^2 + 4 mu/(3 rho)`` (2.3) on the branch in use and
``Q = c_l a + 2 c_q^2 |du|`` in compressing cells, 0 otherwise; without
viscosity this is ``cfl * min dr / a``.  cfl = 1 is the default (the paper's
Courant number 1).  :meth:`CrossSimulation1D.run` takes equal steps up to
each stop time (dt = remaining / ceil(remaining / dt_stable)) instead of one
short step at the end: the leapfrog without viscosity has undamped grid
modes, and an abrupt change of dt near Courant 1 pumps them (seen as a
tangled grid after a few stop times).

Without viscosity (as in the paper) the scheme is non-dissipative: it rings
behind every shock.  On Table 1 the L1 error falls from 200 to 800 cells and
then levels off near 1 m/s*m (u) and 1 MPa*m (sigma): the elastic precursor
becomes a dispersive shock whose ringing drives the material past the yield
point, and its plateau settles ~2 % above the Rankine-Hugoniot state.  With
c_q = 1 to 2 the scheme converges (order ~0.9 in L1 on Table 1).  Strong
shocks without viscosity overshoot until cells turn inside out (a 16 %
elastic compression at 6400 cells does): use ``viscosity`` for anything but
the paper's comparison.

Boundaries (end nodes; the outside acts on the end node with the stress
``sigma_out`` through the area A of that node):

* wall, symmetry : u = 0 at the node (the reaction is recorded as impulse);
* free           : sigma_out = 0;
* pressure       : sigma_out = -p(t) (at t^n for the first half kick, at
  t^{n+1} for the second);
* transmitting   : the viscous ("quiet", Lysmer-Kuhlemeyer) dashpot
  ``sigma_out = sigma_0 + Z (u_b - u_0)`` at the left end and
  ``sigma_out = sigma_0 - Z (u_b - u_0)`` at the right end, where
  (sigma_0, u_0) is the initial state of the end cell (the undisturbed far
  field) and Z = rho a the elastic impedance of the end cell now.  It imposes
  that the Riemann invariant entering from outside, sigma -+ Z u, keeps its
  far-field value: exact (non-reflecting) for plane acoustic waves leaving at
  normal incidence, approximate for plastic waves (speed c < a) and for the
  near field of cylindrical and spherical waves; a uniform initial state is
  held exactly.  The dashpot is integrated implicitly in u_b in each half
  kick (unconditionally stable at cfl = 1).  Measured reflection of a plane
  elastic pulse 27 cells long: 1.7 % at 400 cells, first order in dr; of a
  spherical one ~4 % (the near field is not absorbed).

The impulse of the boundary forces is summed in ``boundary_impulse`` (left,
right; per unit area / radian / steradian), so that in planar geometry
``totals()[1] - P(0) == boundary_impulse.sum()`` to round-off.

Initial node velocities come from the cell states: an interior node takes the
mass-weighted mean of its two cells (at the initial discontinuity of a
Riemann problem the node sits on the interface), which conserves the initial
momentum; end nodes take their cell's velocity (0 at a wall).  Nodes between
blocks are shared: a welded Lagrangian interface (fine in compression; no
separation or sliding).
"""

from __future__ import annotations

import math

from ...kernel import kernel
from ...materials import layout as L
from ...materials.eos import pressure_c2
from ...materials.strength import longitudinal_speed2
from ...mesh.geometry1d import cell_volume
from ...riemann import state as Q
from ..core.boundaries import BC_SYMMETRY, BC_TRANSMIT, BC_VELOCITY, BC_WALL
from ..core.plasticity import radial_return_1d
from ..core.status import ERR_AXIS, ERR_DENSITY, ERR_MAX_DENSITY, ERR_NAN, ERR_TANGLED, OK
from .data import BCV_SIGMA0, BCV_SIGMA_N, BCV_SIGMA_N1, BCV_U0

# --------------------------------------------------------------------------
# kernels
# --------------------------------------------------------------------------
@kernel
def _area(nu, r):
    """Face area per unit angle, A = r^nu."""
    if nu == 0:
        return 1.0
    if nu == 1:
        return r
    return r * r


@kernel
def internal_forces(nu, r, srr, stt, p, q, F):
    """Node forces of the cell stresses (compatible form; module docstring).

    Parameters
    ----------
    nu : int
        Geometry index (0 planar, 1 cylindrical, 2 spherical).
    r : ndarray, shape (n + 1,)
        Node positions.
    srr, stt, p, q : ndarray, shape (n,)
        Cell deviator components, pressure and artificial viscosity.
    F : ndarray, shape (n + 1,)
        Output: force on each node from the cells (no boundary forces).
    """
    n = srr.shape[0]
    for j in range(n + 1):
        F[j] = 0.0
    for i in range(n):
        r0 = r[i]
        r1 = r[i + 1]
        sig_rr = srr[i] - p[i] - q[i]
        sig_tt = stt[i] - p[i]
        if nu == 0:
            F[i] += sig_rr
            F[i + 1] -= sig_rr
        else:
            abar = cell_volume(nu, r0, r1) / (r1 - r0)
            d = (sig_rr - sig_tt) * abar
            F[i] += d + sig_tt * _area(nu, r0)
            F[i + 1] -= d + sig_tt * _area(nu, r1)


@kernel
def half_kick(h, nu, nodes, cells, ends, col):
    """u += h (F + F_boundary)/m on all nodes; the boundary impulses are summed.

    ``col`` selects the boundary stress of this half kick (BCV_SIGMA_N or
    BCV_SIGMA_N1).  At a wall the node is held (u = 0), at a velocity end it
    moves with the piston (u = u_b, held in the same columns), and the
    reaction is recorded; at a transmitting end the dashpot is implicit in
    the node velocity, with the impedance Z = rho a of the end cell.
    """
    r = nodes.r
    u = nodes.u
    F = nodes.F
    mnode = nodes.mnode
    rho = cells.W[:, Q.RHO]
    acell = cells.acell
    bc_kind = ends.bc_kind
    bc = ends.bc
    impulse = ends.impulse
    n = r.shape[0] - 1
    for j in range(1, n):
        u[j] += h * F[j] / mnode[j]
    for b in range(2):
        j = 0 if b == 0 else n
        c = 0 if b == 0 else n - 1
        sgn = -1.0 if b == 0 else 1.0  # outside stress acts as -sigma A (left), +sigma A (right)
        A = _area(nu, r[j])
        k = bc_kind[b]
        if k == BC_WALL or k == BC_SYMMETRY:
            impulse[b] += -(mnode[j] * u[j] + h * F[j])  # reaction bringing the node to rest
            u[j] = 0.0
        elif k == BC_VELOCITY:  # a piston: the node moves with it (bc[b, col]: u_b at this half kick's end)
            ub = bc[b, col]
            impulse[b] += mnode[j] * ub - (mnode[j] * u[j] + h * F[j])
            u[j] = ub
        elif k == BC_TRANSMIT:
            Z = rho[c] * acell[c]
            s0 = bc[b, BCV_SIGMA0]
            u0 = bc[b, BCV_U0]
            # left:  sigma_out = s0 + Z (u - u0), force -A sigma_out
            # right: sigma_out = s0 - Z (u - u0), force +A sigma_out
            # both:  force = sgn A s0 - A Z (u - u0)
            g = h * A * Z / mnode[j]
            un = (u[j] + h * (F[j] + sgn * A * s0 + A * Z * u0) / mnode[j]) / (1.0 + g)
            impulse[b] += h * (sgn * A * s0 - A * Z * (un - u0))
            u[j] = un
        else:  # free, pressure
            fb = sgn * A * bc[b, col]
            impulse[b] += h * fb
            u[j] += h * (F[j] + fb) / mnode[j]


@kernel
def cell_update(prm, mats, nodes, cells, diag):
    """Continuity, deviator (1.2), return to Y(p), memory, pressure, viscosity.

    ``r_old``/``r``: node positions at t^n and t^{n+1}; ``u``: node
    velocities u^{n+1/2}.  Fills ``acell`` with the elastic longitudinal
    speed a (2.3) of the new state (the only place the kernels evaluate the
    equation of state).  Returns the status (also in diag[0]); diag[1] is the
    offending cell.
    """
    nu = prm.nu
    cq = prm.cq
    cl = prm.cl
    r_old = nodes.r_old
    r = nodes.r
    u = nodes.u
    mid = cells.mid
    mass = cells.mass
    W = cells.W
    stt = cells.stt
    p = cells.p
    q = cells.q
    acell = cells.acell
    n = mass.shape[0]
    for i in range(n):
        mat = mats[mid[i]]
        dr_new = r[i + 1] - r[i]
        if not (dr_new > 0.0):
            diag[0] = ERR_TANGLED if math.isfinite(dr_new) else ERR_NAN
            diag[1] = i
            return diag[0]
        if nu > 0 and r[i] < 0.0:
            diag[0] = ERR_AXIS
            diag[1] = i
            return ERR_AXIS
        dr_old = r_old[i + 1] - r_old[i]
        v_old = cell_volume(nu, r_old[i], r_old[i + 1])
        v_new = cell_volume(nu, r[i], r[i + 1])
        if not (v_new > 0.0):
            diag[0] = ERR_DENSITY
            diag[1] = i
            return ERR_DENSITY
        # continuity: rho = M / V; a cell that did not change keeps its density
        # to the last bit (M / V may differ from the initial rho by an ulp),
        # so that a state at rest stays bitwise at rest
        rho = W[i, Q.RHO] if v_new == v_old else mass[i] / v_new
        if not math.isfinite(rho):
            diag[0] = ERR_NAN
            diag[1] = i
            return ERR_NAN
        if rho >= mat[L.RHO_MAX]:
            diag[0] = ERR_MAX_DENSITY
            diag[1] = i
            return ERR_MAX_DENSITY
        # logarithmic strain increments of the step (exact for u^{n+1/2} fixed)
        de_rr = math.log(dr_new / dr_old)
        dth = math.log(v_new / v_old)
        de_tt = (dth - de_rr) / nu if nu > 0 else 0.0
        mu2 = 2.0 * mat[L.SHEAR_MODULUS]
        srr = W[i, Q.S] + mu2 * (de_rr - dth / 3.0)       # (1.2), lambda = 0
        s_tt = stt[i] + mu2 * (de_tt - dth / 3.0)
        rs = W[i, Q.RHO_STAR]
        if rho > rs:
            rs = rho                                     # compaction memory
        pi, c2 = pressure_c2(mat, rho, rs)
        srr, s_tt, _ = radial_return_1d(mat, nu, pi, srr, s_tt)  # lambda > 0 branch
        a = math.sqrt(longitudinal_speed2(mat, rho, c2))
        du = u[i + 1] - u[i]
        qi = 0.0
        if du < 0.0:
            qi = cq * cq * rho * du * du + cl * rho * a * (-du)
        if not (math.isfinite(srr) and math.isfinite(s_tt) and math.isfinite(pi) and math.isfinite(a)
                and math.isfinite(qi)):
            diag[0] = ERR_NAN
            diag[1] = i
            return ERR_NAN
        W[i, Q.RHO] = rho
        W[i, Q.S] = srr
        W[i, Q.RHO_STAR] = rs
        W[i, Q.U] = 0.5 * (u[i] + u[i + 1])
        stt[i] = s_tt
        p[i] = pi
        q[i] = qi
        acell[i] = a
    diag[0] = OK
    return OK


@kernel
def cross_step(prm, mats, nodes, cells, ends, diag):
    """Advance nodes and cells by one leapfrog step of length dt (in place).

    Expects ``F`` to hold the internal node forces of the state at t^n and
    leaves those of t^{n+1} in it.  Returns the status code (diag[0]) with
    the offending cell in diag[1]; on failure the arrays hold a partial step.
    """
    dt = prm.dt
    r = nodes.r
    r_old = nodes.r_old
    u = nodes.u
    W = cells.W
    n = cells.mass.shape[0]
    h = 0.5 * dt
    half_kick(h, prm.nu, nodes, cells, ends, BCV_SIGMA_N)
    for j in range(n + 1):
        if not math.isfinite(u[j]):
            diag[0] = ERR_NAN
            diag[1] = min(j, n - 1)
            return ERR_NAN
        r_old[j] = r[j]
        r[j] = r[j] + dt * u[j]
    status = cell_update(prm, mats, nodes, cells, diag)
    if status != OK:
        return status
    internal_forces(prm.nu, r, W[:, Q.S], cells.stt, cells.p, cells.q, nodes.F)
    half_kick(h, prm.nu, nodes, cells, ends, BCV_SIGMA_N1)
    for j in range(n + 1):
        if not math.isfinite(u[j]):
            diag[0] = ERR_NAN
            diag[1] = min(j, n - 1)
            return ERR_NAN
    for i in range(n):
        W[i, Q.U] = 0.5 * (u[i] + u[i + 1])
    diag[0] = OK
    return OK


@kernel
def stable_dt_kernel(cfl, cq, cl, r, u, acell):
    """Wilkins' condition: cfl * min dr / (Q + sqrt(Q^2 + a^2)).

    ``acell`` is the elastic longitudinal speed a of (2.3) on the branch in
    use (from :func:`cell_update`); Q = c_l a + 2 c_q^2 |du| in compressing
    cells (du = u_{j+1} - u_j < 0), 0 otherwise.
    """
    n = acell.shape[0]
    dt = 1e300
    for i in range(n):
        a = acell[i]
        du = u[i + 1] - u[i]
        Qv = cl * a + 2.0 * cq * cq * (-du) if du < 0.0 else 0.0
        speed = Qv + math.sqrt(Qv * Qv + a * a)
        dr = r[i + 1] - r[i]
        d = cfl * dr / speed if speed > 0.0 else 1e300
        if d < dt:
            dt = d
    return dt


