"""The 1D cross-scheme simulation: set-up, stepping, outputs (the scheme: :mod:`.kernels`)."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from ...errors import SimulationError, StrongShockWarning
from ...materials import material_table
from ...materials.eos import pressure_c2
from ...materials.strength import longitudinal_speed2
from ...mesh.geometry1d import cell_volume
from ...mesh.grid1d import Block, initial_cell_states, lay_out_blocks
from ...riemann import state as Q
from ..core.boundaries import BC_SYMMETRY, BC_VELOCITY, BC_WALL, BOUNDARIES, Boundary
from ..core.fields import DeclaredFields
from ..core.status import NODE_GRID_TEXT, OK
from ..core.steploop import StepLoop
from ..godunov1d.simulation import Profile1D, check_run_options
from . import data as D
from .kernels import cross_step, internal_forces, stable_dt_kernel


#: the strain of an initial jump (|d sigma| / (rho a^2), |d u| / a) above which a run without artificial
#: viscosity is warned (StrongShockWarning): Table 1, the paper's own test, has 0.22
STRONG_SHOCK_STRAIN = 0.3


def initial_shock_strain(W, p, acell, bc_sigma, bc_u) -> float:
    """The largest strain of the jumps a run starts with: between neighbouring cells and at the ends.

    A jump of normal stress d sigma or of velocity d u between two states
    becomes waves of strain about |d sigma| / (rho a^2) or |d u| / a (the
    softer side's); ``bc_sigma``, ``bc_u``: per end, the normal stress or
    velocity the boundary imposes (NaN: none), compared with its end cell.
    """
    rho = W[:, Q.RHO]
    sigma = W[:, Q.S] - p
    stiff = rho * acell**2
    strain = 0.0
    if len(rho) > 1:
        soft = np.minimum(stiff[:-1], stiff[1:])
        a = np.minimum(acell[:-1], acell[1:])
        with np.errstate(divide="ignore", invalid="ignore"):
            js = np.where(soft > 0, np.abs(np.diff(sigma)) / soft, 0.0)
            ju = np.where(a > 0, np.abs(np.diff(W[:, Q.U])) / a, 0.0)
        strain = max(float(js.max()), float(ju.max()))
    for end, c in ((0, 0), (1, len(rho) - 1)):
        if math.isfinite(bc_sigma[end]) and stiff[c] > 0:
            strain = max(strain, abs(bc_sigma[end] - sigma[c]) / stiff[c])
        if math.isfinite(bc_u[end]) and acell[c] > 0:
            strain = max(strain, abs(bc_u[end] - W[c, Q.U]) / acell[c])
    return strain


@dataclass
class CrossSimulation1D(Profile1D, DeclaredFields, StepLoop):
    """State and driver of a 1D run by the Lagrangian "cross" scheme.

    The same public interface as :class:`~soilshock.solver.Simulation1D`
    (``t``, ``step``, ``cells``, ``rf``, ``W``, ``stt``, ``materials``,
    ``mid``, ``stable_dt``, ``advance``, ``run``, ``profile``, ``totals``),
    with ``rf`` the node positions and ``W[:, U]`` the mean of a cell's two
    node velocities.  The scheme is described in the module docstring.

    Parameters
    ----------
    geometry : {"planar", "cylindrical", "spherical"}
    blocks : list of Block
        Materials in contact, left to right; every block is Lagrangian here
        (``Block.motion`` is ignored) and the nodes between blocks are shared.
    left, right : Boundary
        Domain ends: wall, symmetry, free, pressure, transmitting or velocity (a piston).
    cfl : float
        Courant number relative to the elastic longitudinal speed, in (0, 1]
        (1 as in the paper).
    viscosity : float
        Quadratic (von Neumann-Richtmyer) artificial viscosity coefficient
        c_q; 0 (default, as in the paper) switches it off.
    linear_viscosity : float
        Linear (Landshoff) coefficient c_l of q = c_l rho a |du|; default 0.

    Attributes
    ----------
    u : ndarray
        Node velocities at time ``t``.
    mass, mnode : ndarray
        Cell and node masses (per unit area / radian / steradian).
    p, q : ndarray
        Cell pressure and artificial viscosity.
    boundary_impulse : ndarray, shape (2,)
        Time integral of the force the left and right boundaries exerted on
        the medium.
    """

    geometry: str
    blocks: list[Block]
    left: Boundary = field(default_factory=Boundary)
    right: Boundary = field(default_factory=Boundary)
    cfl: float = 1.0
    viscosity: float = 0.0
    linear_viscosity: float = 0.0

    FIELDS = D.FIELDS
    FIELDS_VERSION = D.FIELDS_VERSION

    def __post_init__(self):
        for name in ("viscosity", "linear_viscosity"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        self.nu = check_run_options(self.geometry, self.cfl, self.left, self.right)
        self._build()

    # ------------------------------------------------------------------ set-up
    def _build(self):
        blocks = self.blocks
        self.materials, self.rf, self.mid = lay_out_blocks(blocks, self.geometry)
        if self.nu > 0 and self.rf[0] == 0.0 and self.left.kind not in ("wall", "symmetry"):
            raise ValueError(f"a {self.geometry} domain starting at r = 0 needs a 'symmetry' (or 'wall') "
                             f"left boundary, got {self.left.kind!r}")
        n = len(self.mid)
        self.mats = np.ascontiguousarray(material_table(self.materials), dtype=np.float64)
        self.W, self.stt = initial_cell_states(blocks, self.rf)
        # the cross scheme carries no tangential motion in 1D
        self.W[:, Q.V] = 0.0
        self.W[:, Q.TAU] = 0.0
        vol = np.array([cell_volume(self.nu, a, b) for a, b in zip(self.rf[:-1], self.rf[1:])])
        self.mass = self.W[:, Q.RHO] * vol
        self.mnode = np.zeros(n + 1)
        self.mnode[:-1] += 0.5 * self.mass
        self.mnode[1:] += 0.5 * self.mass
        # node velocities: mass-weighted mean of the neighbouring cells
        mom = np.zeros(n + 1)
        mom[:-1] += 0.5 * self.mass * self.W[:, Q.U]
        mom[1:] += 0.5 * self.mass * self.W[:, Q.U]
        self.u = mom / self.mnode
        self.bc_kind = np.array([BOUNDARIES[self.left.kind], BOUNDARIES[self.right.kind]], dtype=np.int64)
        for b, j in ((0, 0), (1, n)):
            if self.bc_kind[b] in (BC_WALL, BC_SYMMETRY):
                self.u[j] = 0.0
            elif self.bc_kind[b] == BC_VELOCITY:
                self.u[j] = (self.left if b == 0 else self.right).velocity(0.0)
        self.W[:, Q.U] = 0.5 * (self.u[:-1] + self.u[1:])
        # pressure and elastic longitudinal speed of the initial state
        self.p = np.zeros(n)
        self.acell = np.zeros(n)
        for i in range(n):
            row = self.mats[self.mid[i]]
            rho = self.W[i, Q.RHO]
            pi, c2 = pressure_c2(row, rho, self.W[i, Q.RHO_STAR])
            self.p[i] = pi
            self.acell[i] = math.sqrt(longitudinal_speed2(row, rho, c2))
        self.q = np.zeros(n)
        self.bc = np.zeros((2, D.NBCV))
        for b, c in ((0, 0), (1, n - 1)):
            self.bc[b, D.BCV_SIGMA0] = self.W[c, Q.S] - self.p[c]
            self.bc[b, D.BCV_U0] = self.u[0 if b == 0 else n]
        self.F = np.zeros(n + 1)
        internal_forces(self.nu, self.rf, self.W[:, Q.S], self.stt, self.p, self.q, self.F)
        self.r_old = self.rf.copy()
        self._warn_strong_shocks()
        self.boundary_impulse = np.zeros(2)
        self.diag = np.zeros(2, dtype=np.int64)
        self.nodes = D.Nodes(r=self.rf, r_old=self.r_old, u=self.u, F=self.F, mnode=self.mnode)
        self.cell_data = D.CrossCells(mid=self.mid, mass=self.mass, W=self.W, stt=self.stt, p=self.p, q=self.q,
                                      acell=self.acell)
        self.ends = D.Ends(bc_kind=self.bc_kind, bc=self.bc, impulse=self.boundary_impulse)
        self.t = 0.0
        self.step = 0
        self.dt_first: float | None = None

    def _warn_strong_shocks(self) -> None:
        """StrongShockWarning if the run starts with strong jumps and has no artificial viscosity.

        The paper's setting (no viscosity, Courant 1) stays the default: its
        leapfrog is non-dissipative, and behind a strong shock the stress
        overshoots far and does not converge (a 10 GPa decay in sand: peak
        stress 2.2 GPa at 400 cells and 4.5 GPa at 1600 against 0.86 GPa
        exact; with c_q = 2, c_l = 0.1: 0.90 and 0.91).  docs/models.md.
        """
        bc_sigma = [-b.pressure(0.0) if b.kind in ("pressure", "free") else math.nan for b in (self.left, self.right)]
        bc_u = [self.left.velocity(0.0) if self.left.kind == "velocity" else math.nan,
                self.right.velocity(0.0) if self.right.kind == "velocity" else math.nan]
        self.shock_strain = initial_shock_strain(self.W, self.p, self.acell, bc_sigma, bc_u)
        if self.viscosity == 0.0 and self.linear_viscosity == 0.0 and self.shock_strain > STRONG_SHOCK_STRAIN:
            warnings.warn(
                f"the cross scheme without artificial viscosity (the paper's setting) meets strong shocks here "
                f"(initial jumps of strain {self.shock_strain:.3g}, above {STRONG_SHOCK_STRAIN}): behind them its "
                f"stress overshoots and does not converge (a 10 GPa decay in sand peaks at 2.2-4.5 GPa against "
                f"0.86 GPa exact). Set viscosity = 2 and linear_viscosity = 0.1 (solver.viscosity, "
                f"solver.linear_viscosity), or use the Godunov scheme", StrongShockWarning, stacklevel=4)

    # ----------------------------------------------------------------- running

    def stable_dt(self) -> float:
        """Wilkins' time step for the current state (see the module docstring)."""
        return stable_dt_kernel(self.cfl, self.viscosity, self.linear_viscosity, self.rf, self.u, self.acell)

    def advance(self, dt: float) -> None:
        """One leapfrog step of length dt.

        Raises
        ------
        SimulationError
            If a value becomes NaN, a density non-positive or beyond the
            material's limit, or two nodes cross; the message names the cell,
            the step and the time.
        """
        for b, end in enumerate((self.left, self.right)):
            if end.kind == "velocity":  # the node's velocity at the ends of the two half kicks
                self.bc[b, D.BCV_SIGMA_N] = end.velocity(self.t + 0.5 * dt)
                self.bc[b, D.BCV_SIGMA_N1] = end.velocity(self.t + dt)
            else:
                self.bc[b, D.BCV_SIGMA_N] = -end.pressure(self.t)
                self.bc[b, D.BCV_SIGMA_N1] = -end.pressure(self.t + dt)
        prm = D.CrossParams(dt, self.nu, self.viscosity, self.linear_viscosity)
        status = cross_step(prm, self.mats, self.nodes, self.cell_data, self.ends, self.diag)
        self.t += dt
        self.step += 1
        if status != OK:
            idx = int(self.diag[1])
            where = 0.5 * (self.r_old[idx] + self.r_old[idx + 1])
            raise SimulationError(f"{NODE_GRID_TEXT[status]} at cell {idx} (r = {where:.6g} m), step "
                                  f"{self.step}, t = {self.t:.6g} s", step=self.step, time=self.t, index=idx)

    def _landing_dt(self, dt: float, target: float) -> tuple[float, bool]:
        """Equal steps up to the target: dt changes gradually, never abruptly.

        An abrupt change pumps the undamped grid modes of the leapfrog near
        Courant 1 (see the module docstring); the steps are
        ``remaining / ceil(remaining / stable_dt())``, re-evaluated every step,
        so never above the stable step and with no short last step.
        """
        remaining = target - self.t
        nsteps = max(1, math.ceil(remaining / dt * (1.0 - 1e-12)))
        return remaining / nsteps, nsteps == 1

    # ------------------------------------------------------------------ output
    def pressures(self) -> np.ndarray:
        """Cell pressures p(rho, rho*) (without the artificial viscosity)."""
        return self.p.copy()


    def totals(self) -> tuple[float, float]:
        """Total mass (cells) and momentum (nodes), per unit area / radian / steradian."""
        return float(self.mass.sum()), float(np.dot(self.mnode, self.u))

