"""The paper's Fig. 2: the elastoplastic decay at t = 1 ms by four methods.

    python examples/riemann/fig2.py [--cells 400] [--out fig2]

Exact solution (the verification oracle), Godunov's scheme with the
linearized and with the nonlinear predictor, and the Lagrangian "cross"
(Wilkins) scheme with Courant number 1 and no artificial viscosity, as in the
paper.  Writes one figure per quantity (p, sigma, u) and prints the L1 errors
against the exact solution.  The case is examples/riemann/table1.toml.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from soilshock.io.case import end_time, load_case
from soilshock.plot import plot_profiles
from soilshock.problems.registry import simulation_from_case
from soilshock.riemann import solve

HERE = Path(__file__).resolve().parent


def compute(cells: int = 400, case_path: Path = HERE / "table1.toml") -> dict:
    """Profiles of the four methods and their L1 errors (SI)."""
    runs = {}
    variants = {"linearized": ["solver.predictor=linearized"], "nonlinear": ["solver.predictor=nonlinear"],
                "cross": ["solver.scheme=cross"]}
    exact_case = load_case(case_path, [f"solver.cells={cells}"])
    left, ml = exact_case.side_state("left")
    right, mr = exact_case.side_state("right")
    exact = solve(left, right, ml, mr, "exact")
    t = end_time(exact_case)
    errors = {}
    for name, sets in variants.items():
        case = load_case(case_path, [f"solver.cells={cells}", *sets])
        sim = simulation_from_case(case)
        sim.run(t)
        pr = sim.profile()
        runs[name] = pr
        ex = exact.profile(pr["x"], t, x0=case.problem.interface)
        dx = np.diff(sim.rf)
        errors[name] = {q: float(np.sum(np.abs(pr[q] - ex[q]) * dx)) for q in ("u", "sigma", "p")}
    a, b = exact_case.problem.domain
    runs = {"exact": exact.profile(np.linspace(a, b, 4001), t, x0=exact_case.problem.interface), **runs}
    return {"profiles": runs, "errors": errors, "time": t, "cells": cells}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=400)
    ap.add_argument("--out", default="fig2")
    args = ap.parse_args(argv)
    res = compute(args.cells)
    out = Path(args.out)
    for q in ("p", "sigma", "u"):
        plot_profiles(res["profiles"], out / f"fig2_{q}.png", quantities=(q,),
                      title=f"Fig. 2: decay at t = {res['time'] * 1e3:g} ms, {res['cells']} cells")
    print(f"L1 errors against the exact solution ({res['cells']} cells):")
    for name, e in res["errors"].items():
        print(f"  {name:10s} u {e['u']:.4g} m^2/s   sigma {e['sigma'] / 1e6:.4g} MPa m   p {e['p'] / 1e6:.4g} MPa m")
    print(f"wrote {out}/fig2_p.png, fig2_sigma.png, fig2_u.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
