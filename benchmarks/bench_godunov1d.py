"""Cell-update rate and memory of the 1D Godunov solver.

    python benchmarks/bench_godunov1d.py [--sizes 1000,10000,100000,1000000] [--predictors linearized,nonlinear,adaptive]
                                         [--updates 4e6] [--whole]

For each predictor and grid size it runs the Table 1 problem (planar, one
core) for a fixed number of cell-updates after a warm-up (numba
compilation), or with --whole the whole run from 0 to 1 ms (the same stages
of the flow for every size: a fixed number of updates is mostly the early,
uniform flow on a large grid and the developed one on a small grid), and
prints cell-updates per second and the bytes of state per cell.  Nothing
here is run by the test suite.
"""

from __future__ import annotations

import argparse
import time


from soilshock.materials import preset
from soilshock.riemann import SideState
from soilshock.solver import Block, Region, Simulation1D


def state_bytes(sim) -> int:
    """Bytes of every array of the simulation (its whole numerical state and work arrays)."""
    return sim.memory_bytes()


def run(n: int, predictor: str, updates: float = 4e6, whole: bool = False,
        threads: int | None = None) -> tuple[float, float]:
    """(cell-updates/s, bytes/cell): a fixed number of updates, or (whole) the run from 0 to 1 ms.

    ``threads``: the sweep's threads (None: every core; a grid below 20000 cells a thread sweeps on one).
    """
    m = preset("table1")
    left, right = SideState.from_stress(m, 1360.0, -100e6), SideState(1000.0)

    def make():
        kw = {} if threads is None else {"threads": threads}
        return Simulation1D("planar", [Block(m, -1.0, 1.0, n, [Region(-1, 0, left), Region(0, 1, right)])],
                            predictor=predictor, **kw)
    sim = make()
    sim.run(1e-3, max_steps=2)  # compile / warm up
    if whole:
        sim = make()
    steps = 10**9 if whole else max(10, int(updates / n))
    s0 = sim.step
    t0 = time.perf_counter()
    sim.run(1e-3, max_steps=s0 + steps)
    el = time.perf_counter() - t0
    return n * (sim.step - s0) / el, state_bytes(sim) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1000,10000,100000,1000000")
    ap.add_argument("--predictors", default="linearized,adaptive,nonlinear")
    ap.add_argument("--updates", type=float, default=4e6, help="cell-updates per measurement")
    ap.add_argument("--threads", type=int, default=None, help="threads of the sweep (default: every core)")
    ap.add_argument("--whole", action="store_true",
                    help="time the whole run from 0 to 1 ms instead (every stage of the flow, for every size)")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    print(f"{'predictor':10s} {'cells':>9s} {'cell-updates/s':>15s} {'bytes/cell':>11s}")
    base = {}
    for pred in args.predictors.split(","):
        for n in sizes:
            rate, mem = run(n, pred, args.updates, args.whole, args.threads)
            base.setdefault(n, {})[pred] = rate
            print(f"{pred:10s} {n:9d} {rate:15.3e} {mem:11.0f}")
    for n in sizes:
        r = base[n]
        if "linearized" in r:
            ratios = ", ".join(f"{k} {r['linearized'] / v:.2f}x" for k, v in r.items() if k != "linearized")
            print(f"cost relative to linearized at {n} cells: {ratios}")


if __name__ == "__main__":
    main()
