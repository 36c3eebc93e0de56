"""
Fig. 2: the elastoplastic decay by four methods
===============================================

The exact solution of the Table 1 problem at 1 ms against Godunov's scheme with the linearized
and the nonlinear predictor and the Lagrangian cross scheme (``examples/riemann/fig2.py``).
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt

sys.path.insert(0, str(Path(__file__).resolve().parent) if "__file__" in globals() else ".")
from _common import example_module, pick  # noqa: E402

fig2 = example_module("riemann/fig2.py")
res = fig2.compute(pick(100, 400))
for name, err in res["errors"].items():
    print(f"{name:>10s}: L1 error of u {err['u']:.4g} m/s m, of sigma {err['sigma'] / 1e6:.4g} MPa m")

fig, axes = plt.subplots(1, 2, figsize=(10, 4))
for ax, (q, scale, label) in zip(axes, (("sigma", 1e-6, "sigma [MPa]"), ("u", 1.0, "u [m/s]"))):
    for name, prof in res["profiles"].items():
        style = {"color": "k", "lw": 1.0} if name == "exact" else {"lw": 1.2, "alpha": 0.8}
        ax.plot(prof["x"], prof[q] * scale, label=name, **style)
    ax.set_xlabel("x [m]")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
axes[0].legend()
fig.suptitle(f"Table 1 decay at t = {res['time'] * 1e3:g} ms, {res['cells']} cells")
fig.tight_layout()
