"""Problem type ``layers``: concentric (or stacked) layers of materials, run in 1D (e.g. Fig. 3).

The case's ``[problem]`` table (:class:`LayersProblem`) gives the geometry
(planar, cylindrical, spherical), the inner end and the layers from the
inside out (``[[problem.layers]]``, :class:`LayerSpec`: a state, its outer
coordinate and its cells).  Each layer is one block of cells; the blocks
touch.  Outputs: those of a 1D run (results.h5 snapshots, gauges.csv,
profiles.png).  :mod:`soilshock.problems.explosion` records the Fig. 3
histories of a charge in soil on top of this set-up.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field, model_validator

from ..io.sections import Length, Section, StateSpec, Time, err, raise_errors
from .common import auto_motion, end_errors, motion_errors, moving_faces, simulation_1d, state_motion, state_speed
from .registry import DocTable, ProblemType, RunSize

if TYPE_CHECKING:  # pragma: no cover
    from ..io.case import Case

__all__ = ["LayerSpec", "LayersProblem", "PROBLEM_TYPE", "blocks", "build"]


class LayerSpec(StateSpec):
    """One layer of a layered (1D) problem: a material state from the previous layer's outer radius."""

    outer: Length = Field(..., description="outer coordinate of the layer (its inner one is the previous "
                          "layer's outer, or problem.inner)")
    cells: int = Field(..., ge=1, le=100_000_000, strict=True, description="number of cells of the layer")


class LayersProblem(Section):
    """Concentric (or stacked) layers of materials, e.g. a charge inside soil (Fig. 3)."""

    type: Literal["layers"] = Field(..., description="problem type")
    geometry: Literal["planar", "cylindrical", "spherical"] = Field("spherical", description="1D geometry")
    inner: Length = Field(0.0, description="inner end of the first layer (0: the centre)")
    time: Time = Field(..., gt=0, description="end time of the run")
    layers: list[LayerSpec] = Field(..., min_length=1, description="layers from the inside out: [[problem.layers]]")

    @model_validator(mode="after")
    def _check(self):
        if self.geometry != "planar" and self.inner < 0:
            raise_errors([err(("inner",), f"must be >= 0 in {self.geometry} geometry", self.inner)])
        prev = self.inner
        for k, layer in enumerate(self.layers):
            if not layer.outer > prev:
                raise_errors([err(("layers", k, "outer"), f"must exceed the inner end of the layer ({prev:g} m)",
                                  layer.outer)])
            prev = layer.outer
        return self


def check(case: "Case", errors: list) -> None:
    """Each layer's state in its material; the ends the geometry allows (a centre r = 0 is a symmetry or
    wall end, a symmetry end is the centre); fixed faces refused where an interface or an end moves."""
    prob: LayersProblem = case.problem
    mats = [case.checked_state(layer, ("problem", "layers", k), errors) for k, layer in enumerate(prob.layers)]
    left = case.boundaries.left.kind
    if case.solver.scheme == "cross" and prob.geometry != "planar" and prob.inner == 0 and \
            left not in ("wall", "symmetry"):
        errors.append(err(("boundaries", "left"), f"a {prob.geometry} domain from the centre (problem.inner = 0) "
                          "run by the cross scheme needs a 'symmetry' (or 'wall') left end", left))
    else:
        errors += end_errors(case, prob.geometry, prob.inner)
    if errors or None in mats:
        return
    states = [(("problem", "layers", k), state_motion(case, layer, ("problem", "layers", k)))
              for k, layer in enumerate(prob.layers)]
    errors += motion_errors(case, moving_faces(case, states, list(range(len(prob.layers) - 1))))


def motion(case: "Case") -> str:
    """``solver.motion = "auto"``: redistributed faces when there are interfaces (two layers or more) or a
    Lagrangian end, fixed ones otherwise."""
    return auto_motion(case, len(case.problem.layers) - 1)


def domain(case: "Case") -> tuple:
    return ((case.problem.inner, case.problem.layers[-1].outer),)


def size(case: "Case") -> RunSize:
    prob: LayersProblem = case.problem
    cells = sum(layer.cells for layer in prob.layers)
    r0, smallest, key, biggest = prob.inner, float("inf"), (), 0
    for k, layer in enumerate(prob.layers):
        h = (layer.outer - r0) / layer.cells
        if h < smallest:
            smallest, key = h, ("problem", "layers", k, "cells")
        if layer.cells > prob.layers[biggest].cells:
            biggest = k
        r0 = layer.outer
    speed = max(state_speed(case, layer, ("problem", "layers", k)) for k, layer in enumerate(prob.layers))
    cells_key = ("problem", "layers", biggest, "cells") if len(prob.layers) > 1 else ("problem", "layers", 0, "cells")
    return RunSize(cells, cells_key, smallest, key, speed, 1)


def blocks(case: "Case") -> list:
    """One block of cells (:class:`soilshock.solver.Block`) per layer."""
    from ..solver import Block, Region

    prob: LayersProblem = case.problem
    out = []
    r0 = prob.inner
    for k, layer in enumerate(prob.layers):
        st, mat = case.state_at(layer, ("problem", "layers", k))
        out.append(Block(mat, r0, layer.outer, layer.cells, [Region(r0, layer.outer, st)],
                         motion=case.solver.motion, name=f"layer {k} ({mat.name})"))
        r0 = layer.outer
    return out


def build(case: "Case"):
    """The 1D simulation of the case at t = 0 in its geometry."""
    return simulation_1d(case, blocks(case), case.problem.geometry)


def outputs(case: "Case") -> list:
    """results.h5, gauges.csv and profiles.png."""
    from ..io.gauges import Sampler1D
    from ..runner.trackers import Gauges, ProfilesFigure, ResultsSnapshots

    return [ResultsSnapshots(), Gauges(Sampler1D()), ProfilesFigure()]


def resolve(problem: LayersProblem, state_dict) -> dict:
    """The resolved [problem] table: each layer's state resolved."""
    pd = problem.model_dump(exclude={"layers"})
    pd["layers"] = [state_dict(layer) for layer in problem.layers]
    return pd


PROBLEM_TYPE = ProblemType(
    name="layers", schema=LayersProblem, dimension=1, build=build, outputs=outputs, check=check, resolve=resolve,
    domain=domain, size=size, motion=motion, order=20,
    doc_tables=(DocTable("`[[problem.layers]]`", LayerSpec,
                         text=("The state keys are those of `[problem.left]` above, plus:",),
                         rows=("outer", "cells")),))
