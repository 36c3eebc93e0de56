"""Python entry points: solve a decay problem by name and get its waves.

``solve(left, right, mat_left, mat_right, solver)`` runs the kernel of that
solver (or the exact oracle) and returns a :class:`~.solution.RiemannSolution`
that can be sampled at any xi = (x - x0)/t.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from . import state as Q
from .boundary import stress_boundary, wall_boundary
from .dispatch import KERNEL_SOLVERS, decay
from .nonlinear import path_stress, wave_function
from .solution import Point, RiemannSolution, SideState, Wave

SOLVERS = ("exact", "nonlinear", "linearized")


class RiemannError(RuntimeError):
    """The decay could not be solved (the kernel reported a failure)."""


def _check_state(name: str, st: SideState, mat) -> None:
    if not (st.rho > 0 and math.isfinite(st.rho)):
        raise ValueError(f"{name}.rho must be a positive density, got {st.rho!r}")
    if st.rho >= mat.max_density:
        raise ValueError(f"{name}.rho = {st.rho:g} kg/m^3 is beyond the largest density of material "
                         f"{mat.name!r} ({mat.max_density:g} kg/m^3)")
    for f in ("u", "s", "v", "tau"):
        if not math.isfinite(getattr(st, f)):
            raise ValueError(f"{name}.{f} must be finite, got {getattr(st, f)!r}")
    if st.rho_star is not None and st.rho_star < st.rho:
        raise ValueError(f"{name}.rho_star = {st.rho_star:g} must not be below rho = {st.rho:g}")


def decay_vector(left: SideState, right: SideState, mat_left, mat_right, solver: str) -> np.ndarray:
    """The raw kernel result (layout :mod:`.state`) of ``solver`` for two states."""
    if solver not in KERNEL_SOLVERS:
        raise ValueError(f"solver must be one of {', '.join(KERNEL_SOLVERS)}, got {solver!r}")
    _check_state("left", left, mat_left)
    _check_state("right", right, mat_right)
    out = np.zeros(Q.NOUT)
    decay(KERNEL_SOLVERS[solver], left.vector(mat_left), right.vector(mat_right),
          mat_left.params, mat_right.params, out)
    if int(out[Q.OUT_FLAG]) == Q.FLAG_FAILED or not np.all(np.isfinite(out)):
        raise RiemannError(f"{solver} decay did not converge for left={left}, right={right}: {out}")
    return out


def _star(mat, st: SideState, R, U, Sigma, V, T) -> Point:
    p = mat.pressure(R, max(st.memory(mat), R) if mat.has_memory else R)
    return Point(R, U, p, Sigma + p, Sigma, V, T)


def _fan_profile(mat, st: SideState, sign: float, R_end: float):
    """Interior of a centred fan of side ``sign`` (-1 left, +1 right), (2.5)."""
    rs = st.memory(mat)

    def speed(R):
        f = wave_function(mat.params, st.rho, st.s, rs, R)[0]
        u = st.u - f if sign < 0 else st.u + f  # (2.10): left U = u1 - f, right U = u2 + f
        a = math.sqrt(path_stress(mat.params, st.rho, st.s, rs, R)[1])
        return u, u + sign * a

    def profile(xi: float) -> Point:
        g = lambda R: speed(R)[1] - xi
        lo, hi = min(R_end, st.rho), max(R_end, st.rho)
        ga, gb = g(lo), g(hi)
        if ga * gb > 0:
            R = lo if abs(ga) < abs(gb) else hi
        else:
            R = brentq(g, lo, hi, xtol=1e-13 * hi, rtol=1e-14)
        u, _ = speed(R)
        sig = path_stress(mat.params, st.rho, st.s, rs, R)[0]
        p = mat.pressure(R, rs)
        return Point(R, u, p, sig + p, sig, st.v, st.tau)

    return profile


def solution_from_vector(out, left: SideState, right: SideState, mat_left, mat_right,
                         solver: str) -> RiemannSolution:
    """Waves and plateaus of a kernel result."""
    U, Sig, V, T = out[Q.OUT_U], out[Q.OUT_SIGMA], out[Q.OUT_V], out[Q.OUT_T]
    RL, RR, UR = out[Q.OUT_RL], out[Q.OUT_RR], out[Q.OUT_UR]
    separated = int(out[Q.OUT_FLAG]) == Q.FLAG_SEPARATED
    star_l = _star(mat_left, left, RL, U, Sig, V, T)
    star_r = _star(mat_right, right, RR, UR, Sig, V, T)
    waves = []
    for sign, st, mat, R, head, tail in ((-1.0, left, mat_left, RL, out[Q.OUT_WL_HEAD], out[Q.OUT_WL_TAIL]),
                                         (1.0, right, mat_right, RR, out[Q.OUT_WR_HEAD], out[Q.OUT_WR_TAIL])):
        side = "left" if sign < 0 else "right"
        lo, hi = (head, tail) if sign < 0 else (tail, head)
        if solver == "linearized":
            w = Wave("shock", side, head, head, "acoustic jump")
        elif R > st.rho or head == tail:
            w = Wave("shock", side, lo, hi, "shock")
        else:
            w = Wave("fan", side, lo, hi, "rarefaction fan", _fan_profile(mat, st, sign, R))
        waves.append(w)
    middle = Wave("gap", "contact", U, UR, "media separate") if separated else Wave("contact", "contact", U, U, "contact")
    waves.insert(1, middle)
    plateaus = [left.point(mat_left), star_l, star_r, right.point(mat_right)]
    return RiemannSolution(solver=solver, U=U, Sigma=Sig, V=V, T=T, R_left=RL, R_right=RR, U_right=UR,
                           waves=waves, plateaus=plateaus, separated=separated,
                           iterations=int(out[Q.OUT_ITER]))


def solve(left: SideState, right: SideState, mat_left, mat_right=None, solver: str = "nonlinear") -> RiemannSolution:
    """Solve the decay of the discontinuity between ``left`` and ``right``.

    Parameters
    ----------
    left, right : SideState
        Initial states (face frame; normal from left to right).
    mat_left, mat_right : Material
        Their materials (``mat_right`` defaults to ``mat_left``).
    solver : {"exact", "nonlinear", "linearized"}
    """
    mat_right = mat_left if mat_right is None else mat_right
    if solver == "exact":
        from .exact import solve_exact

        return solve_exact(left, right, mat_left, mat_right)
    if solver not in KERNEL_SOLVERS:
        raise ValueError(f"solver must be one of {', '.join(SOLVERS)}, got {solver!r}")
    out = decay_vector(left, right, mat_left, mat_right, solver)
    return solution_from_vector(out, left, right, mat_left, mat_right, solver)


def boundary_vector(state: SideState, mat, side: str, boundary: str, solver: str,
                    stress: float = 0.0) -> np.ndarray:
    """Kernel result of a boundary decay.

    side: "left" (the medium lies to the right of the boundary face) or "right".
    boundary: "wall" (rigid, free slip), "free" (Sigma = 0) or "stress" (Sigma = stress).
    """
    if solver not in KERNEL_SOLVERS:
        raise ValueError(f"solver must be one of {', '.join(KERNEL_SOLVERS)}, got {solver!r}")
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right', got {side!r}")
    _check_state("state", state, mat)
    sgn = -1 if side == "left" else 1
    out = np.zeros(Q.NOUT)
    q = state.vector(mat)
    if boundary == "wall":
        wall_boundary(KERNEL_SOLVERS[solver], q, np.empty_like(q), mat.params, sgn, out)
    elif boundary in ("free", "stress"):
        stress_boundary(KERNEL_SOLVERS[solver], q, mat.params, sgn, 0.0 if boundary == "free" else stress, out)
    else:
        raise ValueError(f"boundary must be 'wall', 'free' or 'stress', got {boundary!r}")
    return out
