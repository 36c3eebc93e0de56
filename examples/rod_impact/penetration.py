"""The whole rod penetrating sand until it stops: the histories of one or more runs of penetration.toml.

    soilshock run examples/rod_impact/penetration.toml --out pen100
    soilshock run examples/rod_impact/penetration.toml --set 'problem.velocity="200 m/s"' \\
        --set 'problem.soil_depth="2500 mm"' --out pen200
    python examples/rod_impact/penetration.py pen100 pen200 [--out penetration.png]

Reads each run folder's forces.csv and draws, against time, the contact force on the rod's end,
the rod's mean velocity and the penetration, one line per run (its impact velocity and cell in
the legend); prints per run the impact velocity, the cell, the final depth, the time the rod
came to rest (or where the run ended), the largest contact force and its quasi-steady mean
over the middle half of the penetration.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from soilshock.io.dataset import read_history_csv
from soilshock.plot import save_figure


def summary(folder: Path) -> dict:
    """The numbers of one run: velocity [m/s], cell [m], depth [m], end time [s], peak and mean force [N]."""
    d = read_history_csv(folder / "forces.csv")
    t, F, p = d.time.values, d.contact_force.values, d.penetration.values
    v = d.rod_velocity.values if "rod_velocity" in d else np.full_like(t, np.nan)
    middle = (p >= 0.25 * p[-1]) & (p <= 0.75 * p[-1])
    problem = json.loads(d.attrs["case"])["problem"] if "case" in d.attrs else {}
    return {"velocity": float(d.attrs["velocity"]), "cell": float(d.attrs["cell"]),
            "sides": str(d.attrs.get("soil_sides", "transmitting")), "depth": float(p[-1]),
            "rod": problem.get("rod_length"), "target": (problem.get("soil_depth"), problem.get("soil_radius")),
            "t_end": float(t[-1]), "at_rest": bool(v[-1] <= 0.0), "peak": float(F.max()),
            "mean": float(np.mean(F[middle])) if middle.any() else float("nan"), "t": t, "F": F, "v": v, "p": p}


def draw(runs: list[dict], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    for r in runs:
        label = f"{r['velocity']:g} m/s, {r['cell'] * 1e3:.3g} mm cells"
        if r["rod"] is not None and None not in r["target"]:
            label += (f", {r['rod'] * 1e3:g} mm rod, target {r['target'][0] * 1e3:g} x {r['target'][1] * 1e3:g} mm"
                      + (" in a rigid container" if r["sides"] == "wall" else ""))
        axes[0].plot(r["t"] * 1e3, r["F"] / 1e3, lw=0.8, label=label)
        axes[1].plot(r["t"] * 1e3, r["v"], lw=0.8, label=label)
        axes[2].plot(r["t"] * 1e3, r["p"] * 1e3, lw=0.8, label=label)
    axes[0].set_ylabel("contact force [kN]")
    axes[1].set_ylabel("rod velocity [m/s]")
    axes[2].set_ylabel("penetration [mm]")
    axes[2].set_xlabel("t [ms]")
    axes[0].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("A steel rod penetrating sand until it stops")
    return save_figure(fig, out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="run folders of penetration.toml (each with its forces.csv)")
    ap.add_argument("--out", default="penetration.png", help="the figure's file")
    args = ap.parse_args(argv)
    runs = [summary(Path(f)) for f in args.runs]
    print(f"{'velocity':>9} {'cell':>6} {'sides':>12} {'depth':>9} {'ended at':>9} {'at rest':>8} {'peak F':>8} "
          f"{'mean F':>8}")
    for r in runs:
        print(f"{r['velocity']:>5g} m/s {r['cell'] * 1e3:>4.3g} mm {r['sides']:>12} {r['depth'] * 1e3:>6.1f} mm "
              f"{r['t_end'] * 1e3:>6.2f} ms {str(r['at_rest']):>8} {r['peak'] / 1e3:>5.1f} kN {r['mean'] / 1e3:>5.1f} kN")
    print("wrote", draw(runs, Path(args.out)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
