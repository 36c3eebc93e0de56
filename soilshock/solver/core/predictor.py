"""The predictors of Godunov's scheme: which decay solver a face uses.

``linearized`` (the acoustic decay of refs [6, 7]), ``nonlinear`` (the
paper's decay (2.10)-(2.14)) or ``adaptive`` (the nonlinear decay only where
the jump between the two cells is large).  The nonlinear and adaptive
predictors take the acoustic decay where it equals the nonlinear one to the
solver's tolerance (both waves linear): the faces of uniform and nearly
uniform flow then cost what the linearized predictor costs.
"""

from __future__ import annotations

from ...kernel import inline_kernel, unmanaged
from ...riemann import state as Q
from ...riemann.dispatch import KERNEL_SOLVERS, LINEARIZED, NONLINEAR, compile_decays_in_background
from ...riemann.nonlinear import linear_waves_suffice

ADAPTIVE = 2  # nonlinear decay only where the jump is large

#: name in case files -> kernel code
PREDICTORS = {**KERNEL_SOLVERS, "adaptive": ADAPTIVE}

__all__ = ["ADAPTIVE", "LINEARIZED", "NONLINEAR", "PREDICTORS", "acoustic_is_taken",
           "compile_predictor_in_background", "decay_kinds", "decay_solver", "jump_is_small"]


@unmanaged
def jump_is_small(left, right, tol):
    """Adaptive predictor: is the acoustic decay good enough between these two states?

    ``left``, ``right``: (rho, u, sigma, rho*, a) of the two sides.  The jumps
    of normal stress, velocity and compaction memory, each relative to the
    acoustic scale of the softer side, all below ``tol``.
    """
    rl, ul, sl, rsl, al = left
    rr, ur, sr, rsr, ar = right
    a = min(al, ar)
    rho = min(rl, rr)
    if a <= 0.0:
        return False
    return abs(sr - sl) / (rho * a * a) < tol and abs(ur - ul) / a < tol and abs(rsr - rsl) / rho < tol


@inline_kernel
def acoustic_is_taken(kind, tol, left, right, sl, sr, sig, flag):
    """Does predictor ``kind`` take the acoustic decay (contact stress sig, flag) at an interior face?

    ``left``, ``right`` are the sides of :func:`jump_is_small` (sigma at the
    cells) and sl, sr the stresses the decay saw.  Linearized: always;
    adaptive: where the jump is small; nonlinear (and adaptive): where the
    acoustic decay is the nonlinear one to that solver's tolerance, both
    waves being linear to it.
    """
    if kind == LINEARIZED:
        return True
    if kind == ADAPTIVE and jump_is_small(left, right, tol):
        return True
    return flag == Q.FLAG_OK and linear_waves_suffice(sl, left[0], left[4], sr, right[0], right[4], sig)


@inline_kernel
def decay_solver(kind):
    """The decay kernel (riemann.dispatch code) of predictor ``kind`` where the acoustic one is not taken."""
    return kind if kind != ADAPTIVE else NONLINEAR


def decay_kinds(predictor: str) -> tuple:
    """The decay solvers (riemann.dispatch codes) a step of ``predictor`` (a name of PREDICTORS) calls
    where the acoustic decay is not taken."""
    return (int(decay_solver.py_func(PREDICTORS[predictor])),)


def compile_predictor_in_background(predictor: str) -> int:
    """Start compiling the decay kernels of ``predictor`` in background processes, if they are neither
    compiled nor cached (a first run; riemann.dispatch.compile_decays_in_background).  The 1D
    simulations call it as they are built, a 1D run before its case is (its set-up compiles too);
    a 2D simulation compiles its face lines with them (godunov2d.faces)."""
    return compile_decays_in_background(decay_kinds(predictor))
