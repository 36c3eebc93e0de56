"""Set-up pieces shared by the problem types: a case's [solver] and [boundaries] as solver objects.

Data in, solver objects out; the solver is imported when a simulation is
built, not when this module is (validating a case imports its problem
module, which imports this one).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from ..io.case import BoundarySpec, Case

__all__ = ["DEFAULT_CFL", "SIDES_2D", "boundary_from_spec", "cfl_of", "simulation_1d"]

#: the Courant number of each scheme when solver.cfl is not given (the paper's)
DEFAULT_CFL = {"godunov": 0.5, "cross": 1.0}

#: the sides of a 2D grid, as [boundaries] names them
SIDES_2D = ("left", "right", "bottom", "top")


def boundary_from_spec(spec: "BoundarySpec"):
    """The :class:`soilshock.solver.Boundary` of a ``[boundaries]`` entry."""
    from ..solver import Boundary

    return Boundary(kind=spec.kind, times=tuple(spec.times), pressures=tuple(spec.pressures),
                    velocities=tuple(spec.velocities))


def cfl_of(case: "Case") -> float:
    """solver.cfl, or the default of the scheme."""
    return case.solver.cfl if case.solver.cfl is not None else DEFAULT_CFL[case.solver.scheme]


def simulation_1d(case: "Case", blocks: list, geometry: str):
    """The 1D simulation of ``blocks`` with the case's [solver] and [boundaries] left and right.

    Godunov's scheme (:class:`soilshock.solver.Simulation1D`) or the cross
    scheme (:class:`soilshock.solver.CrossSimulation1D`) by ``solver.scheme``.
    """
    from ..solver import CrossSimulation1D, Simulation1D

    opts = case.solver
    cfl = cfl_of(case)
    left = boundary_from_spec(case.boundaries.left)
    right = boundary_from_spec(case.boundaries.right)
    if opts.scheme == "cross":
        return CrossSimulation1D(geometry, blocks, left, right, cfl=cfl, viscosity=opts.viscosity,
                                 linear_viscosity=opts.linear_viscosity)
    return Simulation1D(geometry, blocks, left, right, predictor=opts.predictor, cfl=cfl,
                        adaptive_tolerance=opts.adaptive_tolerance, order=opts.order,
                        tension_cutoff=opts.tension_cutoff)


# --------------------------------------------------------------------------
# the size and cost of a run, known before it is built
# --------------------------------------------------------------------------
from .size import BYTES_PER_CELL, available_memory, size_errors  # noqa: E402,F401  (re-exported)

__all__ += ["BYTES_PER_CELL", "available_memory", "size_errors", "RATE", "LONG_RUN", "estimate", "cost_note",
            "state_speed", "end_errors", "auto_motion", "motion_errors", "moving_faces", "state_motion"]

#: cell-updates per second of wall time this estimate assumes (measured 1.5e6 .. 9e6 in 1D and, whole
#: runs on one core, 0.9e6 .. 2.2e6 in 2D: the rod in sand 1.0e6 .. 1.4e6, Fig. 4 2.15e6)
RATE = {1: 2e6, 2: 1e6}
#: a run estimated to take longer than this [s] of wall time is announced before it starts
LONG_RUN = 3600.0


def estimate(case) -> dict | None:
    """The estimated cost of running ``case``: steps, cell-updates and wall time (None: not estimated).

    The step is taken as the CFL step of the smallest cell at the fastest initial signal
    (``cfl * smallest / (dimension * speed)``: in 2D the step is cfl 2 A / sum over the faces of
    L (|u.n| + a), h / 2a for a square cell): a shock or a squeezed cell makes it smaller, so this
    is a lower bound of the steps, good to an order of magnitude.
    """
    from ..io.case import end_time
    from .registry import problem_type

    ptype = problem_type(case)
    if ptype.size is None:
        return None
    size = ptype.size(case)
    if not (size.speed > 0 and size.smallest > 0):
        return None
    t_end = end_time(case)
    dt = cfl_of(case) * size.smallest / (size.dimension * size.speed)
    steps = t_end / dt
    updates = steps * size.cells
    rate = RATE.get(size.dimension, RATE[2])
    return {"steps": steps, "dt": dt, "cells": size.cells, "cell_updates": updates, "rate": rate,
            "seconds": updates / rate, "size": size, "t_end": t_end}


def _duration(seconds: float) -> str:
    for unit, n in (("years", 365.25 * 86400), ("days", 86400), ("hours", 3600), ("minutes", 60)):
        if seconds >= n:
            return f"{seconds / n:.3g} {unit}"
    return f"{seconds:.3g} s"


def cost_note(case) -> str | None:
    """A sentence announcing a run estimated to be enormous (more than LONG_RUN of wall time, or more
    steps than solver.max_steps allows), naming the keys that set it; None for a run of ordinary cost."""
    from ..io.sections import format_path

    est = estimate(case)
    if est is None:
        return None
    max_steps = case.solver.max_steps
    if est["seconds"] <= LONG_RUN and est["steps"] <= max_steps:
        return None
    size = est["size"]
    text = (f"this run is estimated at {est['steps']:.3g} steps of {est['cells']:.4g} cells (dt about "
            f"{est['dt']:.3g} s: cfl x the smallest cell, {size.smallest:.3g} m ({format_path(size.smallest_key)}), "
            f"over {'' if size.dimension == 1 else f'{size.dimension} x '}the fastest wave, {size.speed:.4g} m/s), "
            f"about {_duration(est['seconds'])} at "
            f"{est['rate']:.2g} cell-updates/s")
    if est["steps"] > max_steps:
        text += f"; it would stop at solver.max_steps = {max_steps}"
    return text


def state_speed(case, spec, loc: tuple) -> float:
    """|u| + the longitudinal wave speed of the state ``spec`` (at ``loc``), 0 if it cannot be evaluated."""
    import math

    try:
        st, mat = case.state_at(spec, loc)
        rho_star = mat.initial_max_density(st.rho) if st.rho_star is None else st.rho_star
        c = float(mat.longitudinal_speed(st.rho, rho_star))
        v = abs(float(st.u)) + abs(float(getattr(st, "v", 0.0) or 0.0)) + c
        return v if math.isfinite(v) else 0.0
    except Exception:  # an estimate: never an error of its own
        return 0.0


# --------------------------------------------------------------------------
# boundaries of a 1D domain and the motion of its faces
# --------------------------------------------------------------------------
#: boundary kinds whose face moves with the material (solver/core/boundaries.py LAGRANGIAN_KINDS)
MOVING_ENDS = ("free", "pressure", "velocity")


def end_errors(case, geometry: str, inner: float) -> list:
    """Ends a 1D domain in ``geometry`` from ``inner`` cannot have: at the centre r = 0 of a cylinder or a
    sphere only a symmetry (or wall) end holds; a symmetry end is the centre, nowhere else."""
    from ..io.sections import err

    errors = []
    left, right = case.boundaries.left.kind, case.boundaries.right.kind
    if geometry != "planar":
        if inner == 0 and left not in ("symmetry", "wall"):
            errors.append(err(("boundaries", "left"), f"the left end of this {geometry} domain is its centre "
                              "r = 0 (problem.inner = 0): it must be 'symmetry' (or 'wall')", left))
        if inner > 0 and left == "symmetry":
            errors.append(err(("boundaries", "left"), f"a symmetry end is the centre r = 0, but this {geometry} "
                              f"domain starts at problem.inner = {inner:g} m: use 'wall', 'free', 'pressure', "
                              "'velocity' or 'transmitting'", left))
        if right == "symmetry":
            errors.append(err(("boundaries", "right"), f"a symmetry end is the centre r = 0 of a {geometry} "
                              "domain, never its outer end", right))
    return errors


def auto_motion(case, interfaces: int) -> str:
    """``solver.motion = "auto"``: moving faces ("redistribute") where a block has a Lagrangian end -- an
    interface between materials, a free, pressure or velocity end -- and fixed ones ("euler") otherwise.
    The cross scheme is Lagrangian whatever this says ("euler", as before)."""
    if case.solver.scheme != "godunov":
        return "euler"
    ends = (case.boundaries.left.kind, case.boundaries.right.kind)
    return "redistribute" if interfaces > 0 or any(k in MOVING_ENDS for k in ends) else "euler"


def motion_errors(case, moving: list[tuple[tuple, str]]) -> list:
    """An explicit ``solver.motion = "euler"`` refused where a Lagrangian face will move (``moving``: the
    key and a description of each such face): the cell beside it would be squeezed to nothing."""
    from ..io.sections import err

    if case.solver.motion != "euler" or case.solver.scheme != "godunov" or not moving:
        return []
    where = "; ".join(f"{text} ({'.'.join(str(k) for k in key)})" for key, text in moving[:3])
    return [err(("solver", "motion"), "'euler' keeps the faces inside a block fixed, but a block end moves with "
                f"the material here ({where}): the cell beside it is squeezed until the step collapses; use "
                "'redistribute' (the default 'auto' picks it) or 'lagrange'", "euler")]


def state_motion(case, spec, loc: tuple) -> tuple[float, float] | None:
    """``(u, sigma)`` of the state ``spec`` at ``loc`` (normal velocity and stress), None if not evaluable."""
    try:
        st, mat = case.state_at(spec, loc)
        pt = st.point(mat)
        return float(pt.u), float(pt.sigma)
    except Exception:
        return None


def _differ(a: float, b: float) -> bool:
    return abs(a - b) > 1e-12 * max(abs(a), abs(b), 1.0)


def moving_faces(case, states: list[tuple[tuple, tuple[float, float] | None]], interfaces: list[int]) -> list:
    """The Lagrangian faces of a chain of 1D blocks that will move: ``states`` are the (key, (u, sigma)) of
    the blocks' states from the left, ``interfaces`` the indices k whose interface (between states k and
    k + 1) is a block end.  An interface moves when the velocity or the normal stress jumps across it, a
    free end under stress or in motion, a pressure end whose pressure is not the medium's, a velocity end
    that moves."""
    out = []
    for k in interfaces:
        (_, a), (key_b, b) = states[k], states[k + 1]
        if a is not None and b is not None and (_differ(a[0], b[0]) or _differ(a[1], b[1])):
            out.append((key_b, "an interface between materials across which the velocity or the stress jumps"))
    for side, (key, st) in (("left", states[0]), ("right", states[-1])):
        spec = getattr(case.boundaries, side)
        if st is None:
            continue
        u, sigma = st
        if spec.kind == "velocity" and any(v != 0 for v in spec.velocities):
            out.append((("boundaries", side), "a velocity end that moves"))
        elif spec.kind == "pressure" and any(_differ(-p, sigma) for p in spec.pressures) or \
                spec.kind in ("free", "pressure") and u != 0:
            out.append((("boundaries", side), f"a {spec.kind} end the medium pushes or pulls"))
        elif spec.kind == "free" and sigma != 0:
            out.append((("boundaries", side), "a free end under stress"))
    return out
