"""Problem type ``riemann``: the decay of a discontinuity between two uniform states, run in 1D.

The case's ``[problem]`` table (:class:`RiemannProblem`) gives the two states
(``[problem.left]``, ``[problem.right]``, :class:`~soilshock.io.sections.StateSpec`),
the interface and the domain.  The run is planar: one block of cells over the
domain when both sides are of one material (the discontinuity is then an
ordinary face), or two blocks joined by a Lagrangian interface; cells are
spread over the domain in proportion to length.  Its outputs are those of a
1D run (results.h5 snapshots, gauges.csv) and, at the end, the exact decay
at the cell centres with the L1 errors of the run (``/reference/exact``) and
``profiles.png`` against it.  ``soilshock riemann`` solves the decay alone
(:mod:`soilshock.problems.riemann_problem`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field, model_validator

from ..io.sections import Length, Section, StateSpec, Time, err, raise_errors
from .common import auto_motion, motion_errors, moving_faces, simulation_1d, state_motion, state_speed
from .registry import DocTable, ProblemType, RunSize

if TYPE_CHECKING:  # pragma: no cover
    from ..io.case import Case

__all__ = ["RiemannProblem", "PROBLEM_TYPE", "blocks", "build"]


class RiemannProblem(Section):
    """Decay of a discontinuity at ``interface`` between two uniform states."""

    type: Literal["riemann"] = Field(..., description="problem type")
    interface: Length = Field(0.0, description="position x0 of the initial discontinuity")
    domain: tuple[Length, Length] = Field(
        ..., description="[left end, right end] of the profiles and runs",
        json_schema_extra={"check": "left end < interface < right end"})
    time: Time = Field(..., gt=0, description="time t of the solution")
    left: StateSpec = Field(..., description="state for x < interface ([problem.left])")
    right: StateSpec = Field(..., description="state for x > interface ([problem.right])")

    @model_validator(mode="after")
    def _check(self):
        a, b = self.domain
        if not a < b:
            raise_errors([err(("domain",), "the left end must be below the right end", list(self.domain))])
        if not a < self.interface < b:
            raise_errors([err(("interface",), f"must lie inside the domain [{a:g}, {b:g}] m", self.interface)])
        return self


def check(case: "Case", errors: list) -> None:
    """Each side's state within the range and the yield limit of its material; fixed faces refused where
    the interface between two materials moves."""
    mats = [case.checked_state(getattr(case.problem, side), ("problem", side), errors) for side in ("left", "right")]
    if errors or None in mats:
        return
    states = [(("problem", side), state_motion(case, getattr(case.problem, side), ("problem", side)))
              for side in ("left", "right")]
    errors += motion_errors(case, moving_faces(case, states, [0] if _two_blocks(case) else []))


def _two_blocks(case: "Case") -> bool:
    """The two sides are of different materials: two blocks joined by a Lagrangian interface."""
    mat_l, mat_r = case.state_material("left"), case.state_material("right")
    return not (mat_l is mat_r or mat_l.spec == mat_r.spec)


def motion(case: "Case") -> str:
    """``solver.motion = "auto"``: redistributed faces for two materials (their interface moves) or a
    Lagrangian end; fixed faces for one material between fixed ends (Table 1, as in the paper)."""
    return auto_motion(case, 1 if _two_blocks(case) else 0)


def domain(case: "Case") -> tuple:
    return (tuple(case.problem.domain),)


def size(case: "Case") -> RunSize:
    prob: RiemannProblem = case.problem
    a, b = prob.domain
    n = case.solver.cells
    smallest = (b - a) / n
    if _two_blocks(case):
        n_left = max(1, round(n * (prob.interface - a) / (b - a)))
        smallest = min((prob.interface - a) / n_left, (b - prob.interface) / max(1, n - n_left))
    speed = max(state_speed(case, getattr(prob, side), ("problem", side)) for side in ("left", "right"))
    return RunSize(n, ("solver", "cells"), smallest, ("solver", "cells"), speed, 1)


def blocks(case: "Case") -> list:
    """The blocks of cells (:class:`soilshock.solver.Block`) of the case's domain."""
    from ..solver import Block, Region

    prob: RiemannProblem = case.problem
    left, mat_l = case.side_state("left")
    right, mat_r = case.side_state("right")
    a, b = prob.domain
    x0 = prob.interface
    n = case.solver.cells
    motion = case.solver.motion
    if mat_l is mat_r or mat_l.spec == mat_r.spec:
        return [Block(mat_l, a, b, n, [Region(a, x0, left), Region(x0, b, right)], motion=motion, name="medium")]
    n_left = max(1, round(n * (x0 - a) / (b - a)))
    return [Block(mat_l, a, x0, n_left, [Region(a, x0, left)], motion=motion, name="left"),
            Block(mat_r, x0, b, max(1, n - n_left), [Region(x0, b, right)], motion=motion, name="right")]


def build(case: "Case"):
    """The 1D simulation of the case at t = 0 (Godunov's or the cross scheme, by solver.scheme)."""
    return simulation_1d(case, blocks(case), "planar")


def outputs(case: "Case") -> list:
    """results.h5, gauges.csv, the exact reference and profiles.png."""
    from ..io.gauges import Sampler1D
    from ..runner.trackers import ExactReference, Gauges, ProfilesFigure, ResultsSnapshots

    exact = ExactReference()
    return [ResultsSnapshots(), Gauges(Sampler1D()), exact, ProfilesFigure(exact)]


def resolve(problem: RiemannProblem, state_dict) -> dict:
    """The resolved [problem] table: the domain as a list, each side's state resolved."""
    pd = problem.model_dump(exclude={"left", "right"})
    pd["domain"] = list(problem.domain)
    for side in ("left", "right"):
        pd[side] = state_dict(getattr(problem, side))
    return pd


PROBLEM_TYPE = ProblemType(
    name="riemann", schema=RiemannProblem, dimension=1, build=build, outputs=outputs, check=check,
    resolve=resolve, domain=domain, size=size, motion=motion, order=10,
    doc_tables=(DocTable("`[problem.left]`, `[problem.right]`", StateSpec,
                         text=("Give at most one of `stress` and `deviator`; with neither, the deviator is 0.",)),))
