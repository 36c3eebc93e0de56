"""Problem type ``grid2d``: a 2D problem on one structured grid, planar or axisymmetric.

The case's ``[problem]`` table (:class:`Grid2DProblem`) gives the grid (x
and y extents, cells, geometry, node motion, an optional slide line) and the
initial state as rectangles of material or void (``[[problem.regions]]``,
:class:`RegionSpec`): a cell belongs to the first region that holds its
centre.  The sides are ``[boundaries]`` left, right, bottom and top; the
default medium of the grid is the first region's material.  Outputs:
fields snapshots, gauges, ``history.csv`` (:class:`GridTotals`: the totals
of mass and momentum and the force on each side) and ``history.png``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import Field, model_validator

from ..io.history import HISTORY_NAME
from ..io.sections import (NO_VALUE, Density, Length, MaterialRef, Pressure, Section, Time, Velocity, err,
                           raise_errors, range_errors)
from .common import SIDES_2D, boundary_from_spec, cfl_of, state_speed
from .registry import DocTable, ProblemType, RunSize

if TYPE_CHECKING:  # pragma: no cover
    from ..io.case import Case
    from ..solver import Simulation2D

__all__ = ["RegionSpec", "Grid2DProblem", "GridTotals", "GRID_COLUMNS", "PROBLEM_TYPE", "build"]

#: the columns of history.csv
GRID_COLUMNS = ("t [s]", "mass [kg]", "momentum x [kg m/s]", "momentum y [kg m/s]", "force left [N]",
                "force right [N]", "force bottom [N]", "force top [N]")


class RegionSpec(Section):
    """A rectangle of the initial state of a 2D grid (a cell belongs to the first region holding its centre).

    Either ``void = true``, or a material state as in `[problem.left]`: its velocity, stress and
    deviator along ``direction``, the tangential velocity and shear stress across it.
    """

    x: tuple[Length, Length] = Field(..., description="x range [x0, x1) of the rectangle")
    y: tuple[Length, Length] = Field(..., description="y range [y0, y1) of the rectangle (the radius, "
                                     "axisymmetric)")
    void: bool = Field(False, strict=True, description="empty: no material (its faces against material are "
                       "free surfaces)")
    material: MaterialRef | None = Field(None, description="a name defined in [materials], a preset name, or an "
                                         "inline material table (not with void)",
                                         json_schema_extra={"kind": "material"})
    density: Density | None = Field(None, gt=0, description="density rho (required unless void)")
    direction: Literal["x", "y"] = Field("x", description="the normal of the state: velocity, stress and "
                                          "deviator along it (uniaxial strain)")
    velocity: Velocity = Field(0.0, description="velocity along direction")
    tangential_velocity: Velocity = Field(0.0, description="velocity across direction")
    stress: Pressure | None = Field(None, description="normal stress sigma = s - p along direction (tension "
                                    "positive); the deviator follows as s = sigma + p")
    deviator: Pressure | None = Field(None, description="normal stress deviator s along direction")
    shear_stress: Pressure = Field(0.0, description="shear stress tau")
    max_density: Density | None = Field(None, gt=0, description="compaction memory rho* (absent: the "
                                        "material's default)")

    @model_validator(mode="after")
    def _check(self):
        errors = range_errors(self, ("x", "y"))
        if self.void:
            for name in ("material", "density", "stress", "deviator", "max_density"):
                if getattr(self, name) is not None:
                    errors.append(err((name,), "not with void = true", getattr(self, name)))
        else:
            for name in ("material", "density"):
                if getattr(self, name) is None:
                    errors.append(err((name,), "required unless void = true", NO_VALUE))
        if self.stress is not None and self.deviator is not None:
            errors.append(err(("deviator",), "give at most one of stress and deviator", self.deviator))
        if errors:
            raise_errors(errors)
        return self


class Grid2DProblem(Section):
    """A 2D problem on one structured grid, planar or axisymmetric: rectangles of material or void.

    The sides' boundaries are `[boundaries]` left, right, bottom and top (an axisymmetric grid
    from y = 0 has the axis at its bottom). Written: fields at the snapshot times, and every
    step history.csv (the totals of mass and momentum and the force on each side).
    """

    type: Literal["grid2d"] = Field(..., description="problem type")
    geometry: Literal["planar", "axisymmetric"] = Field("planar", description="plane strain, or axisymmetric "
                                                       "(x the axis, y the radius)")
    x: tuple[Length, Length] = Field(..., description="x extent of the grid")
    y: tuple[Length, Length] = Field(..., description="y extent of the grid (the radius, axisymmetric)")
    cells: tuple[int, int] = Field(..., description="cells along x and along y")
    time: Time = Field(..., gt=0, description="end time of the run")
    motion: Literal["euler", "surfaces"] = Field(
        "surfaces", description="node motion: fixed (no material surfaces allowed), or following contacts "
        "and free surfaces with the other nodes redistributed along rows and columns")
    slide_y: Length | None = Field(None, description="a slide line along the grid row at this y (free slip "
                                   "between materials, flow across it in one material)")
    slide_friction: float = Field(0.0, ge=0, description="Coulomb friction coefficient of the slide line between "
                                  "two materials: |T| <= mu |Sigma|, limited by the softer side's shear strength "
                                  "(0: free slip)")
    regions: list[RegionSpec] = Field(..., min_length=1, description="the initial state: [[problem.regions]]")

    @model_validator(mode="after")
    def _check(self):
        errors = range_errors(self, ("x", "y"))
        for k, n in enumerate(self.cells):
            if not (isinstance(n, int) and 1 <= n <= 100_000_000):
                errors.append(err(("cells", k), "must be a whole number of cells, 1 .. 1e8", n))
        if self.geometry == "axisymmetric" and self.y[0] < 0:
            errors.append(err(("y",), "the radius must be >= 0 in the axisymmetric geometry", list(self.y)))
        if all(r.void for r in self.regions):
            errors.append(err(("regions",), "at least one region must hold a material", NO_VALUE))
        if self.slide_y is not None and not errors:
            (y0, y1), ny = self.y, self.cells[1]
            near = [j for j in {math.floor((self.slide_y - y0) / (y1 - y0) * ny),
                                math.ceil((self.slide_y - y0) / (y1 - y0) * ny)} if 0 < j < ny]
            rows = [y0 + (y1 - y0) * j / ny for j in near]  # the inner rows nearest to slide_y
            if not any(abs(r - self.slide_y) <= 1e-9 * max(1.0, abs(r)) for r in rows):
                errors.append(err(("slide_y",), f"must be an inner grid row: y0 + k (y1 - y0) / {self.cells[1]}",
                                   self.slide_y))
        if self.slide_friction > 0 and self.slide_y is None:
            errors.append(err(("slide_friction",), "acts on the slide line: needs slide_y", self.slide_friction))
        if errors:
            raise_errors(errors)
        return self




def _runs(centres: np.ndarray, ranges: list[tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """Runs of consecutive cells along one axis that lie in the same ranges: (first cell of each run,
    membership [run, range])."""
    inside = np.array([(a <= centres) & (centres < b) for a, b in ranges]).T  # [cell, range]
    change = np.ones(len(centres), dtype=bool)
    change[1:] = np.any(inside[1:] != inside[:-1], axis=1)
    first = np.flatnonzero(change)
    return first, inside[first]


def _centres(a: float, b: float, n: int) -> np.ndarray:
    """The cell centres along one axis of the uniform grid, as the simulation computes them from its nodes."""
    nodes = np.linspace(a, b, n + 1)
    return 0.25 * (nodes[:-1] + nodes[1:] + nodes[1:] + nodes[:-1])


def _holds_a_centre(reg, xc: np.ndarray, yc: np.ndarray) -> bool:
    return bool(np.any((reg.x[0] <= xc) & (xc < reg.x[1])) and np.any((reg.y[0] <= yc) & (yc < reg.y[1])))


def _layout_errors(case: "Case", prob: "Grid2DProblem", materials: list) -> list:
    """What the set-up of the grid would refuse: a cell in no region, fixed nodes on a material surface."""
    xc, yc = _centres(prob.x[0], prob.x[1], prob.cells[0]), _centres(prob.y[0], prob.y[1], prob.cells[1])
    fx, in_x = _runs(xc, [r.x for r in prob.regions])
    fy, in_y = _runs(yc, [r.y for r in prob.regions])
    # the region of each (x run, y run): the first that holds both
    both = in_x[:, None, :] & in_y[None, :, :]
    region = np.where(both.any(axis=2), both.argmax(axis=2), -1)
    if (region < 0).any():
        a, b = np.argwhere(region < 0)[0]
        return [err(("problem", "regions"), f"do not cover the grid: the cell ({fx[a]}, {fy[b]}) at "
                    f"({xc[fx[a]]:.6g}, {yc[fy[b]]:.6g}) m lies in no region", NO_VALUE)]
    errors = []
    held = set(np.unique(region).tolist())
    for k, reg in enumerate(prob.regions):
        if k not in held:
            errors.append(err(("problem", "regions", k), "covers no cell: no cell centre of the grid lies in its "
                              "rectangle" + (" that an earlier region does not take" if _holds_a_centre(reg, xc, yc)
                                             else f" (cells {prob.cells[0]} x {prob.cells[1]} over x {list(prob.x)} m, "
                                                  f"y {list(prob.y)} m)"), {"x": list(reg.x), "y": list(reg.y)}))
    if prob.slide_y is not None and prob.motion != "surfaces":
        errors.append(err(("problem", "slide_y"), "needs problem.motion = 'surfaces' (the nodes below the line "
                          "follow the contact)", prob.slide_y))
    if prob.motion != "euler":
        return errors
    # a material index per run pair (-1: void), materials told apart as the simulation does (==)
    kinds: list = []
    mid = np.full(region.shape, -1)
    for (a, b), k in np.ndenumerate(region):
        mat = materials[k]
        if mat is not None:
            if mat not in kinds:
                kinds.append(mat)
            mid[a, b] = kinds.index(mat)
    surfaces = []
    for m0, m1 in ((mid[:-1, :], mid[1:, :]), (mid[:, :-1], mid[:, 1:])):
        if np.any((m0 >= 0) & (m1 >= 0) & (m0 != m1)):
            surfaces.append("a contact between two materials")
        if np.any((m0 < 0) != (m1 < 0)):
            surfaces.append("a face against void")
    axis = prob.geometry == "axisymmetric" and prob.y[0] <= 1e-14 * max(1.0, prob.y[1])
    edge = {"left": mid[0, :], "right": mid[-1, :], "bottom": mid[:, 0], "top": mid[:, -1]}
    for side in SIDES_2D:
        kind = getattr(case.boundaries, side).kind
        if kind in ("free", "pressure") and not (side == "bottom" and axis) and np.any(edge[side] >= 0):
            surfaces.append(f"a {kind} side (boundaries.{side})")
    if surfaces:
        errors.append(err(("problem", "motion"), "'euler' keeps every node fixed, but the grid has material "
                          f"surfaces that must move with the material ({', '.join(dict.fromkeys(surfaces))}): "
                          "use motion = 'surfaces'", prob.motion))
    return errors


def check(case: "Case", errors: list) -> None:
    """Each region's state in its material; the grid covered; Godunov's scheme (order 1 or 2) on it."""
    prob: Grid2DProblem = case.problem
    materials = []
    for k, reg in enumerate(prob.regions):
        materials.append(None if reg.void else case.checked_state(reg, ("problem", "regions", k), errors))
    solver = case.solver
    for key in ("scheme", "cells", "motion"):
        if getattr(solver, key) != type(solver).model_fields[key].default:
            errors.append(err(("solver", key), "not used by a grid2d problem (the scheme is Godunov's; "
                              "the grid and its motion are problem.cells and problem.motion)",
                              getattr(solver, key)))
    if not errors:
        errors += _layout_errors(case, prob, materials)


def domain(case: "Case") -> tuple:
    return (tuple(case.problem.x), tuple(case.problem.y))


def size(case: "Case") -> RunSize:
    prob: Grid2DProblem = case.problem
    (x0, x1), (y0, y1), (nx, ny) = prob.x, prob.y, prob.cells
    hx, hy = (x1 - x0) / nx, (y1 - y0) / ny
    speed = max([state_speed(case, reg, ("problem", "regions", k)) for k, reg in enumerate(prob.regions)
                 if not reg.void] or [0.0])
    return RunSize(nx * ny, ("problem", "cells"), min(hx, hy), ("problem", "cells"), speed, 2)


def build(case: "Case") -> "Simulation2D":
    """The Simulation2D of a grid2d case at t = 0."""
    from ..solver import Region2D, Simulation2D

    prob: Grid2DProblem = case.problem
    regions, first = [], None
    for k, spec in enumerate(prob.regions):
        state, mat = (None, None) if spec.void else case.state_at(spec, ("problem", "regions", k))
        if mat is not None and first is None:
            first = mat
        regions.append(Region2D(spec.x[0], spec.x[1], spec.y[0], spec.y[1], state, spec.direction, material=mat,
                                void=spec.void))
    sides = {s: boundary_from_spec(getattr(case.boundaries, s)) for s in SIDES_2D}
    (x0, x1), (y0, y1), (nx, ny) = prob.x, prob.y, prob.cells
    return Simulation2D(prob.geometry, first, (x0, x1, nx), (y0, y1, ny), regions, boundaries=sides,
                        predictor=case.solver.predictor, cfl=cfl_of(case),
                        adaptive_tolerance=case.solver.adaptive_tolerance, motion=prob.motion, slide_y=prob.slide_y,
                        slide_friction=prob.slide_friction, order=case.solver.order,
                        tension_cutoff=case.solver.tension_cutoff, threads=case.solver.threads)


class GridTotals:
    """history.csv of a grid2d run: totals of mass and momentum, and the force of the medium on each side
    (the recorder of a :class:`soilshock.runner.trackers.History`).

    A side's force is the integral of -Sigma over its faces that hold material (compression positive);
    in the axisymmetric geometry the totals and forces are over the whole circle (2 pi per radian).
    """

    file_name = HISTORY_NAME
    columns = GRID_COLUMNS
    keys = ("t", "mass", "momentum_x", "momentum_y", "force_left", "force_right", "force_bottom", "force_top")

    def __init__(self, case: "Case"):
        self.geometry = case.problem.geometry
        self.predictor = case.solver.predictor
        self.rows = {k: [] for k in self.keys}
        self.scale = 2.0 * math.pi if self.geometry == "axisymmetric" else 1.0

    def record(self, s) -> None:
        m, px, py = s.totals()
        forces = list(s.side_forces())
        for k, v in zip(self.keys, [s.t, m, px, py] + forces):
            self.rows[k].append(float(v) * (1.0 if k == "t" else self.scale))

    def header(self) -> dict:
        return {"geometry": self.geometry, "predictor": self.predictor}

    def notes(self) -> list[str]:
        r = self.rows
        if not r["t"]:
            return []
        return [f"mass {r['mass'][0]:.6g} kg at the start, {r['mass'][-1]:.6g} kg at the end"]

    def plot(self, path: Path, title: str) -> Path | None:
        from ..plot import plot_force_histories

        r = self.rows
        curves = [(f"force on the {side} side", r[f"force_{side}"], {}) for side in ("left", "right", "bottom", "top")
                  if any(v != 0.0 for v in r[f"force_{side}"])]
        return plot_force_histories(path, r["t"], curves, title)


def outputs(case: "Case") -> list:
    """fields_NNNN.h5/.xmf, history.csv, gauges.csv and history.png."""
    from ..io.gauges import Sampler2D
    from ..runner.trackers import FieldsSnapshots, Gauges, History, HistoryFigure

    history = History(GridTotals(case))
    return [FieldsSnapshots(), history, Gauges(Sampler2D()), HistoryFigure(history)]


PROBLEM_TYPE = ProblemType(name="grid2d", schema=Grid2DProblem, dimension=2, build=build, outputs=outputs,
                           check=check, domain=domain, size=size, order=40,
                           doc_tables=(DocTable("`[[problem.regions]]`", RegionSpec),))
