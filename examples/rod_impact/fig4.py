"""The paper's Fig. 4: the resistance to a steel rod penetrating sand, both predictors.

    python examples/rod_impact/fig4.py [--velocity 200m/s] [--cell 1mm] [--time 100us] [--out fig4]

Runs soilshock.problems.rod_impact (axisymmetric 2D, with the slide line
along the rod's radius) with the nonlinear and the linearized predictor and
draws the contact force on the rod's end and the force across the rod five
diameters from its end (the paper's "inverse experiment" reading, dash-dot)
against time, with the first decay's force of the exact elastoplastic
solution at t = 0, and a close-up of the first 3 us. Writes
forces_<predictor>.csv and the last fields as fields_<predictor>.h5 with
fields_<predictor>.xmf (open that in ParaView). Prints the forces and their
ratio at chosen times (the paper: more than 3x apart at t = 0, equal by
2 us), the section force against the contact force one bar-wave transit
earlier, and the wall times. The same run from a case file:
``soilshock run examples/rod_impact/fig4.toml``.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from soilshock.materials import preset
from soilshock.io.fields2d import write_fields2d
from soilshock.plot import save_figure
from soilshock.problems.rod_impact import RodImpact, run_rod_impact
from soilshock.riemann import SideState, solve
from soilshock.units import to_si

STYLE = {"nonlinear": dict(color="k", ls="-"), "linearized": dict(color="k", ls="--")}


def compute(velocity: float = 200.0, cell: float = 1e-3, t_end: float = 15e-6) -> dict:
    runs, walls, stops = {}, {}, {}
    for pred in ("nonlinear", "linearized"):
        t0 = time.perf_counter()
        hist = run_rod_impact(RodImpact(velocity=velocity, cell=cell, predictor=pred), t_end)
        stops[pred] = hist.stopped
        runs[pred] = hist
        walls[pred] = time.perf_counter() - t0
    steel, sand = preset("steel"), preset("sand")
    area = math.pi * RodImpact().rod_radius ** 2
    exact = -solve(SideState(steel.reference_density, u=velocity), SideState(sand.reference_density), steel, sand,
                   "exact").Sigma * area
    return {"runs": runs, "walls": walls, "stops": stops, "exact_first_force": exact}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--velocity", default="200 m/s")
    ap.add_argument("--cell", default="1 mm")
    ap.add_argument("--time", default="100 us")
    ap.add_argument("--out", default="fig4")
    args = ap.parse_args(argv)
    v, h, t_end = (to_si(args.velocity, "velocity"), to_si(args.cell, "length"), to_si(args.time, "time"))
    res = compute(v, h, t_end)
    runs = res["runs"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"impact at {v:g} m/s, cells {h * 1e3:g} mm; first force of the exact decay "
          f"{res['exact_first_force'] / 1e3:.2f} kN")
    for pred, hist in runs.items():
        note = f" (stopped: {res['stops'][pred]})" if res["stops"][pred] else ""
        print(f"{pred}: {len(hist.t)} steps to {hist.t[-1] * 1e6:.2f} us, wall {res['walls'][pred]:.1f} s{note}")
    a, b = runs["nonlinear"], runs["linearized"]
    for tt in (0.0, 0.5e-6, 1e-6, 2e-6, 5e-6, 10e-6, 20e-6, 50e-6, 100e-6):
        if tt > min(a.t[-1], b.t[-1]):
            break
        fa, fb = np.interp(tt, a.t, a.contact), np.interp(tt, b.t, b.contact)
        print(f"t = {tt * 1e6:5.1f} us: nonlinear {fa / 1e3:8.2f} kN, linearized {fb / 1e3:8.2f} kN, "
              f"ratio {fa / fb:.3f}")
    delay = RodImpact().section_distance / math.sqrt(200e9 / 7800.0)  # one bar-wave transit
    for tt in (40e-6, 60e-6, 80e-6, 100e-6):
        if tt > a.t[-1]:
            break
        print(f"t = {tt * 1e6:5.1f} us: nonlinear section force {np.interp(tt, a.t, a.section) / 1e3:8.2f} kN, "
              f"contact force {delay * 1e6:.1f} us earlier {np.interp(tt - delay, a.t, a.contact) / 1e3:8.2f} kN, "
              f"penetration {np.interp(tt, a.t, a.penetration) * 1e3:.2f} mm")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, tmax in zip(axes, (None, 3e-6)):
        for pred, hist in runs.items():
            t = np.array(hist.t)
            sel = slice(None) if tmax is None else t <= tmax
            ax.plot(t[sel] * 1e6, np.array(hist.contact)[sel] / 1e3, label=f"contact, {pred}", **STYLE[pred])
            if tmax is None:
                ax.plot(t * 1e6, np.array(hist.section) / 1e3, color=STYLE[pred]["color"], ls="-.",
                        lw=0.8 if pred == "linearized" else 1.4, label=f"section 5 D up the rod, {pred}")
        ax.plot([0.0], [res["exact_first_force"] / 1e3], "o", color="k", mfc="none",
                label="first decay, exact solution")
        ax.set_xlabel("t [us]")
        ax.set_ylabel("force [kN]")
        ax.grid(alpha=0.3)
    axes[0].set_title(f"steel rod into sand at {v:g} m/s, {h * 1e3:g} mm cells")
    axes[1].set_title("the first 3 us")
    axes[0].legend(fontsize=8)
    save_figure(fig, out / "fig4_contact_force.png")
    print(f"wrote {out / 'fig4_contact_force.png'}")
    for pred, hist in runs.items():
        csv = out / f"forces_{pred}.csv"
        np.savetxt(csv, np.column_stack([hist.t, hist.contact, hist.section, hist.penetration]), delimiter=",",
                   header="t [s],contact force [N],section force [N],penetration [m]", comments="")
        _, xmf = write_fields2d(hist.simulation, out / f"fields_{pred}.h5",
                                attrs={"problem": "rod impact", "predictor": pred, "velocity_m_per_s": v})
        print(f"wrote {csv} and {xmf}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
