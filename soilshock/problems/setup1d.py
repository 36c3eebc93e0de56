"""From a validated case to a 1D simulation (data in, arrays out).

A Riemann case becomes one block (same material on both sides: the initial
discontinuity is an ordinary face) or two blocks joined by a Lagrangian
interface (two materials).  Cells are spread over the domain in proportion to
length.
"""

from __future__ import annotations

from ..io.case import BoundarySpec, Case, LayersProblem, RiemannProblem
from ..solver import Block, Boundary, Region, Simulation1D

DEFAULT_CFL = {"godunov": 0.5, "cross": 1.0}


def boundary_from_spec(spec: BoundarySpec) -> Boundary:
    return Boundary(kind=spec.kind, times=tuple(spec.times), pressures=tuple(spec.pressures),
                    velocities=tuple(spec.velocities))


def blocks_from_riemann(case: Case) -> list[Block]:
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


def blocks_from_layers(case: Case) -> list[Block]:
    prob: LayersProblem = case.problem
    blocks = []
    r0 = prob.inner
    for k, layer in enumerate(prob.layers):
        st, mat = case.layer_state(k)
        blocks.append(Block(mat, r0, layer.outer, layer.cells, [Region(r0, layer.outer, st)],
                            motion=case.solver.motion, name=f"layer {k} ({mat.name})"))
        r0 = layer.outer
    return blocks


def simulation_from_case(case: Case):
    """The simulation object for ``case`` (Godunov or cross scheme)."""
    if isinstance(case.problem, RiemannProblem):
        blocks, geometry = blocks_from_riemann(case), "planar"
    elif isinstance(case.problem, LayersProblem):
        blocks, geometry = blocks_from_layers(case), case.problem.geometry
    else:
        raise ValueError(f"problem type {case.problem.type!r} has no 1D set-up")
    opts = case.solver
    cfl = opts.cfl if opts.cfl is not None else DEFAULT_CFL[opts.scheme]
    left = boundary_from_spec(case.boundaries.left)
    right = boundary_from_spec(case.boundaries.right)
    if opts.scheme == "cross":
        from ..solver.cross1d import CrossSimulation1D

        return CrossSimulation1D(geometry, blocks, left, right, cfl=cfl, viscosity=opts.viscosity,
                                 linear_viscosity=opts.linear_viscosity)
    return Simulation1D(geometry, blocks, left, right, predictor=opts.predictor, cfl=cfl,
                        adaptive_tolerance=opts.adaptive_tolerance, order=opts.order)


def end_time(case: Case) -> float:
    return case.solver.end_time if case.solver.end_time is not None else case.problem.time
