"""L1 errors of the 1D solvers against the exact Table 1 solution, and observed orders.

    python benchmarks/convergence_table1.py [--cells 200,400,800,1600]

Godunov with the linearized, nonlinear and adaptive predictors (and the cross
scheme when it is available), at t = 1 ms on [-1, 1] m.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from soilshock.materials import preset
from soilshock.riemann import SideState, solve
from soilshock.solver.cross1d import CrossSimulation1D
from soilshock.solver import Block, Region, Simulation1D


def l1(sim, exact, t):
    pr = sim.profile()
    ex = exact.profile(pr["x"], t)
    dx = np.diff(sim.rf)
    return {q: float(np.sum(np.abs(pr[q] - ex[q]) * dx)) for q in ("u", "sigma", "p")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", default="200,400,800,1600")
    args = ap.parse_args()
    cells = [int(c) for c in args.cells.split(",")]
    m = preset("table1")
    left, right = SideState.from_stress(m, 1360.0, -100e6), SideState(1000.0)
    exact = solve(left, right, m, m, "exact")
    schemes = [("godunov", p) for p in ("linearized", "nonlinear", "adaptive")]
    schemes += [("godunov2", p) for p in ("linearized", "nonlinear")]  # MUSCL-Hancock, order 2
    schemes.append(("cross", "-"))
    print(f"{'scheme':8s} {'predictor':10s} {'cells':>6s} {'L1 u [m2/s]':>12s} {'L1 sigma [Pa m]':>16s} "
          f"{'order u':>8s} {'order sigma':>11s} {'wall s':>7s}")
    for scheme, pred in schemes:
        prev = None
        for n in cells:
            blocks = [Block(m, -1.0, 1.0, n, [Region(-1, 0, left), Region(0, 1, right)])]
            if scheme == "cross":
                sim = CrossSimulation1D("planar", blocks)
            else:
                sim = Simulation1D("planar", blocks, predictor=pred, order=2 if scheme == "godunov2" else 1)
            t0 = time.perf_counter()
            sim.run(1e-3)
            el = time.perf_counter() - t0
            e = l1(sim, exact, 1e-3)
            ou = os_ = float("nan")
            if prev is not None:
                ou = math.log2(prev["u"] / e["u"])
                os_ = math.log2(prev["sigma"] / e["sigma"])
            print(f"{scheme:8s} {pred:10s} {n:6d} {e['u']:12.4g} {e['sigma']:16.4g} {ou:8.2f} {os_:11.2f} {el:7.2f}")
            prev = e


if __name__ == "__main__":
    main()
