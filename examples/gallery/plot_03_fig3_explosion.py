"""
Fig. 3: a spherical charge in sand
==================================

The contact pressure of the detonation products on the sand, and the peak soil pressure against
distance, with the linearized and the nonlinear predictor (``examples/explosion/fig3.py``).
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent) if "__file__" in globals() else ".")
from _common import example_module, pick  # noqa: E402

fig3 = example_module("explosion/fig3.py")
runs = fig3.compute(scale=pick(0.2, 1.0), time=pick("0.3 ms", None))
print(fig3.report(runs))

fig, axes = plt.subplots(1, 2, figsize=(10, 4))
for pred, h in runs.items():
    axes[0].plot(h.t * 1e3, h.contact_pressure / 1e6, label=pred, **fig3.STYLE[pred])
    axes[1].loglog(h.peak_radius / h.R0, np.maximum(h.peak_pressure, 1.0) / 1e6, label=pred, **fig3.STYLE[pred])
axes[0].set_xscale("log")
axes[0].set_xlabel("t [ms]")
axes[0].set_ylabel("contact pressure [MPa]")
axes[1].set_xlabel("r / R0")
axes[1].set_ylabel("peak soil pressure [MPa]")
for ax in axes:
    ax.grid(alpha=0.3, which="both")
    ax.legend()
fig.tight_layout()
