"""
Ground shock of a buried charge
===============================

The spherical TNT charge of ``examples/explosion/sand_sphere.toml`` with its gauges in the sand:
:func:`soilshock.report` gives, at each range, the peak particle velocity, the peak radial stress,
the arrival time, the positive-phase duration and the impulse, against range and scaled range
R/W^(1/3) (W the charge's TNT mass, from the case).  ``soilshock report OUT`` prints the same table
and writes it as CSV, netCDF and a log-log figure.
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt

sys.path.insert(0, str(Path(__file__).resolve().parent) if "__file__" in globals() else ".")
from _common import EXAMPLES, pick, scratch  # noqa: E402

import soilshock  # noqa: E402
from soilshock.groundshock import table_text  # noqa: E402

short = ["problem.layers.0.cells=8", "problem.layers.1.cells=150", "problem.time='1.5 ms'"]
out = scratch("ground-shock")
soilshock.run(EXAMPLES / "explosion" / "sand_sphere.toml", out=out, set=pick(short, []), figure=False)
table = soilshock.report(out)
print(table_text(table))

fig, axes = plt.subplots(1, 2, figsize=(10, 4))
arrived = table.where(table.arrived == 1, drop=True)
axes[0].loglog(arrived.scaled_range, arrived.peak_radial_stress / 1e6, "ko-")
axes[0].set_ylabel("peak radial stress [MPa]")
axes[1].loglog(arrived.scaled_range, arrived.peak_particle_velocity, "ko-")
axes[1].set_ylabel("peak particle velocity [m/s]")
for ax in axes:
    ax.set_xlabel(f"scaled range [{table.scaled_range.attrs['units']}]")
    ax.grid(alpha=0.3, which="both")
fig.suptitle(f"W = {table.attrs['tnt_mass']:.3g} kg TNT in sand")
fig.tight_layout()
