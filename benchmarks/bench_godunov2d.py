"""Cell-update rate and memory of the 2D Godunov solver (planar and axisymmetric), on threads.

    python benchmarks/bench_godunov2d.py [--sizes 100x20,400x100,400x400] [--predictors linearized,nonlinear]
                                         [--flow band|pulse] [--threads 1,2] [--updates 4e6]

``--flow band`` (the default): the Table 1 problem along x on an nx x ny grid
(walls around; axisymmetric: the same with y as the radius) -- most of the
grid is uniform for most of the run.  ``--flow pulse``: a developed flow, a
compressed disc of radius 0.3 in the middle of a 2 x 2 square of the Table 1
medium (axisymmetric: a sphere on the axis), run until its wave has crossed
half the grid before the measurement, so that most cells carry waves.  A
fixed number of steps after a warm-up (numba compilation), on each number of
threads of ``--threads``; prints cell-updates per second and bytes of state
per cell.  Nothing here is run by the test suite.
"""

from __future__ import annotations

import argparse
import time

from soilshock.materials import preset
from soilshock.riemann import SideState
from soilshock.solver import Region2D, Simulation2D


def build(nx: int, ny: int, geometry: str, predictor: str, flow: str, threads: int | None) -> Simulation2D:
    m = preset("table1")
    hi, lo = SideState.from_stress(m, 1360.0, -100e6), SideState(1000.0)
    if flow == "band":
        return Simulation2D(geometry, m, (-1.0, 1.0, nx), (0.0, 2.0 * ny / nx, ny),
                            [Region2D(-9, 0, -9, 9, hi), Region2D(0, 9, -9, 9, lo)], predictor=predictor,
                            threads=threads)
    y0 = 0.0 if geometry == "axisymmetric" else -1.0
    sim = Simulation2D(geometry, m, (-1.0, 1.0, nx), (y0, 1.0, ny), [Region2D(-9, 9, -9, 9, lo)],
                       predictor=predictor, threads=threads)
    xc, yc = sim.centres()
    inside = xc ** 2 + yc ** 2 < 0.3 ** 2
    sim.W[inside] = Region2D(0, 0, 0, 0, hi).cell_state(m)
    sim.from_primitive()
    return sim


def run(nx: int, ny: int, geometry: str, predictor: str, updates: float, flow: str = "band",
        threads: int | None = None) -> tuple[float, float]:
    sim = build(nx, ny, geometry, predictor, flow, threads)
    if flow == "pulse":   # until the wave has crossed about half the way to the sides (a ~ 640 m/s)
        sim.run(0.35 / 640.0)
    else:
        sim.run(1.0, max_steps=2)
    steps = max(5, int(updates / (nx * ny)))
    s0 = sim.step
    t0 = time.perf_counter()
    sim.run(1.0, max_steps=s0 + steps)
    el = time.perf_counter() - t0
    return nx * ny * (sim.step - s0) / el, sim.memory_bytes() / (nx * ny)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="100x20,400x100,1000x400")
    ap.add_argument("--geometries", default="planar,axisymmetric")
    ap.add_argument("--predictors", default="linearized,adaptive,nonlinear")
    ap.add_argument("--flow", default="band", choices=("band", "pulse"))
    ap.add_argument("--threads", default="", help="comma-separated thread counts (default: every core)")
    ap.add_argument("--updates", type=float, default=4e6, help="cell-updates per measurement")
    args = ap.parse_args()
    threads = [int(t) for t in args.threads.split(",") if t] or [None]
    print(f"{'geometry':12s} {'predictor':10s} {'grid':>10s} {'threads':>7s} {'cell-updates/s':>15s} "
          f"{'bytes/cell':>11s}")
    for geo in args.geometries.split(","):
        for pred in args.predictors.split(","):
            for size in args.sizes.split(","):
                nx, ny = (int(v) for v in size.split("x"))
                for th in threads:
                    rate, mem = run(nx, ny, geo, pred, args.updates, args.flow, th)
                    print(f"{geo:12s} {pred:10s} {size:>10s} {str(th or 'all'):>7s} {rate:15.3e} {mem:11.0f}",
                          flush=True)


if __name__ == "__main__":
    main()
