"""
A sweep: convergence of the two predictors
==========================================

:func:`soilshock.sweep` runs the Table 1 case over a product of values and returns an xarray
dataset indexed by them: here the L1 error against the exact solution for two predictors and
several grids.  On the command line the same is ``soilshock sweep examples/riemann/table1.toml
--set solver.cells=50,100,200 --set solver.predictor=linearized,nonlinear``; add ``--scheduler
tcp://host:8786`` to run it on a Dask cluster.
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt

sys.path.insert(0, str(Path(__file__).resolve().parent) if "__file__" in globals() else ".")
from _common import EXAMPLES, pick, scratch  # noqa: E402

import soilshock  # noqa: E402

cells = pick("50,100,200", "100,200,400,800,1600")
ds = soilshock.sweep(EXAMPLES / "riemann" / "table1.toml",
                     [f"solver.cells={cells}", "solver.predictor=linearized,nonlinear"],
                     out=scratch("sweep"), workers=1)  # one process here: a docs build is no place for a pool
print(ds[["l1_error_u", "l1_error_sigma", "status"]].to_dataframe())

fig, ax = plt.subplots(figsize=(6, 4))
ds.l1_error_u.plot.line(x="cells", hue="predictor", marker="o", xscale="log", yscale="log", ax=ax)
ax.grid(alpha=0.3, which="both")
