"""
Fig. 4: a steel rod striking sand
=================================

The contact force on the rod's end with both predictors, and the first force of the exact 1D
decay (``examples/rod_impact/fig4.py``; axisymmetric 2D with a slide line).
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt

sys.path.insert(0, str(Path(__file__).resolve().parent) if "__file__" in globals() else ".")
from _common import example_module, pick  # noqa: E402

fig4 = example_module("rod_impact/fig4.py")
res = fig4.compute(velocity=200.0, cell=pick(2e-3, 1e-3), t_end=pick(5e-6, 100e-6))

fig, ax = plt.subplots(figsize=(7, 4))
for pred, hist in res["runs"].items():
    ax.plot([t * 1e6 for t in hist.t], [f / 1e3 for f in hist.contact], label=pred, **fig4.STYLE[pred])
ax.axhline(res["exact_first_force"] / 1e3, color="tab:red", lw=0.8, label="exact decay at t = 0")
ax.set_xlabel("t [us]")
ax.set_ylabel("contact force [kN]")
ax.grid(alpha=0.3)
ax.legend()
