"""Cell-update rate and memory of the 2D Godunov solver (planar and axisymmetric).

    python benchmarks/bench_godunov2d.py [--sizes 100x20,400x100,1000x400] [--predictors linearized,nonlinear]

The Table 1 problem along x on an nx x ny grid (walls around; axisymmetric:
the same with y as the radius), one core, a fixed number of steps after a
warm-up (numba compilation).  Prints cell-updates per second and bytes of
state per cell.  Nothing here is run by the test suite.
"""

from __future__ import annotations

import argparse
import time

from soilshock.materials import preset
from soilshock.riemann import SideState
from soilshock.solver import Region2D, Simulation2D


def run(nx: int, ny: int, geometry: str, predictor: str, updates: float) -> tuple[float, float]:
    m = preset("table1")
    left, right = SideState.from_stress(m, 1360.0, -100e6), SideState(1000.0)
    sim = Simulation2D(geometry, m, (-1.0, 1.0, nx), (0.0, 2.0 * ny / nx, ny),
                       [Region2D(-9, 0, -9, 9, left), Region2D(0, 9, -9, 9, right)], predictor=predictor)
    sim.run(1.0, max_steps=2)
    steps = max(5, int(updates / (nx * ny)))
    s0 = sim.step
    t0 = time.perf_counter()
    sim.run(1.0, max_steps=s0 + steps)
    el = time.perf_counter() - t0
    mem = sim.memory_bytes()
    return nx * ny * (sim.step - s0) / el, mem / (nx * ny)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="100x20,400x100,1000x400")
    ap.add_argument("--geometries", default="planar,axisymmetric")
    ap.add_argument("--predictors", default="linearized,adaptive,nonlinear")
    ap.add_argument("--updates", type=float, default=4e6, help="cell-updates per measurement")
    args = ap.parse_args()
    print(f"{'geometry':12s} {'predictor':10s} {'grid':>10s} {'cell-updates/s':>15s} {'bytes/cell':>11s}")
    for geo in args.geometries.split(","):
        for pred in args.predictors.split(","):
            for size in args.sizes.split(","):
                nx, ny = (int(v) for v in size.split("x"))
                rate, mem = run(nx, ny, geo, pred, args.updates)
                print(f"{geo:12s} {pred:10s} {size:>10s} {rate:15.3e} {mem:11.0f}")


if __name__ == "__main__":
    main()
