"""
Open a run in xarray
====================

Run the paper's Table 1 decay, then read everything it wrote with :func:`soilshock.open`: the
snapshots as ``(time, cell)`` arrays on the moving grid, the exact solution, and the gauges as
``(gauge, time)``, all with units, so that xarray labels the plots by itself.
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt

sys.path.insert(0, str(Path(__file__).resolve().parent) if "__file__" in globals() else ".")
from _common import EXAMPLES, pick, scratch  # noqa: E402

import soilshock  # noqa: E402

out = scratch("open")
res = soilshock.run(EXAMPLES / "riemann" / "table1.toml", out=out, set=[f"solver.cells={pick(100, 400)}"])
print(res.summary())
tree = soilshock.open(out)
print(tree)

# %%
# The stress at each snapshot against the exact solution at the end.
snaps = tree["snapshots"].to_dataset()
fig, ax = plt.subplots(figsize=(7, 4))
for t in snaps.time.values:
    snaps.sigma.sel(time=t).plot(x="x", ax=ax, label=f"t = {t * 1e3:g} ms")
tree["reference"].sigma.plot(x="x", ax=ax, color="k", ls="--", label="exact, end")
ax.legend()

# %%
# The gauges: the pressure at the two fixed points and on the tracer riding the contact.
fig, ax = plt.subplots(figsize=(7, 4))
tree["gauges"].p.plot.line(x="time", hue="gauge", ax=ax)
