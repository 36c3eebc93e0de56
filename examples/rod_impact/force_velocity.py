"""The rod's force against impact velocity, direct and inverse, from the sweeps' summaries.

    python examples/rod_impact/force_velocity.py --sweep 2mm=rod-sweep-2mm --sweep 1mm=rod-sweep-1mm \
        [--figure docs/figures/rod_force_velocity.png]

Reads the summary.csv of each sweep of examples/rod_impact/sweep_velocity.toml (over
problem.velocity and problem.inverse; docs/verification.md 8.6 has the commands), prints in
Markdown: the forces of the direct impact by velocity and grid, the inverse experiment's
differences from them, the spread between successive grids, and least-squares fits of the quasi-steady
force to Poncelet's form F = A + B V^2 and to F = B V + C V^2 on each grid; draws the forces and the
differences against V. ``--sweep LABEL=FOLDER`` (or a summary.csv) is repeatable (the cases of sweeps
given the same label are merged); the first label is the coarsest grid, the last the finest.

The quantities (soilshock.sweeps and soilshock.problems.rod_impact):
- impact peak: ``peak_contact_force``, the largest contact force, the first one (the 1D decay's);
- 2D peak: ``peak_contact_force_2d``, the largest after the release from the rod's edge has
  reached its axis (R / c_L = 1.7 us);
- section peak: ``peak_section_force``, the largest force across the rod five diameters up, what
  a gauge on the rod reads (the inverse experiment's measurement);
- quasi-steady: ``late_mean_contact_force`` (and of the section), the time mean over the second
  half of the run, 50-100 us for the 100 us runs: after the transient, before the reflection
  from the rod's free rear (138 us at the section);
- contact at the end: ``final_contact_force``, at 100 us (against the quasi-steady mean: how much
  the force still falls through the window);
- penetration: ``final_penetration`` at the end (100 us).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

from soilshock.materials import preset
from soilshock.plot import save_figure
from soilshock.units import to_si

#: (column of summary.csv, short name, scale to the printed unit, unit)
QUANTITIES = (("peak_contact_force [N]", "impact peak", 1e-3, "kN"),
              ("peak_contact_force_2d [N]", "2D peak", 1e-3, "kN"),
              ("peak_section_force [N]", "section peak", 1e-3, "kN"),
              ("late_mean_contact_force [N]", "quasi-steady", 1e-3, "kN"),
              ("final_contact_force [N]", "contact at the end", 1e-3, "kN"),
              ("late_mean_section_force [N]", "section quasi-steady", 1e-3, "kN"),
              ("final_penetration [m]", "penetration", 1e3, "mm"))
QUASI_STEADY = "late_mean_contact_force [N]"


def read_summary(path: str | Path) -> dict:
    """{(velocity [m/s], inverse): {column: value}} of a sweep's summary.csv (its folder or the file).

    The velocity and the frame come from the columns when they were swept, else from the fixed
    overrides of the ``# fixed:`` line, else from the base case of the ``# case:`` line.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "summary.csv"
    with open(path, newline="", encoding="utf-8") as fh:
        text = fh.read().splitlines()
    header = dict(line[2:].split(": ", 1) for line in text if line.startswith("# ") and ": " in line)
    base = json.loads(header.get("case", "{}")).get("problem", {})
    given = {"problem.velocity": str(base.get("velocity", "200 m/s")),
             "problem.inverse": str(base.get("inverse", False))}
    for item in header.get("fixed", "").split("; "):
        key, sep, value = item.partition("=")
        if sep and key.strip() in given:
            given[key.strip()] = value.strip()
    out = {}
    for row in csv.DictReader(line for line in text if not line.startswith("#")):
        if row["status"] != "completed":
            continue
        velocity = to_si(row.get("problem.velocity", given["problem.velocity"]), "velocity")
        inverse = row.get("problem.inverse", given["problem.inverse"]).strip().lower() == "true"
        out[velocity, inverse] = {k: float(v) for k, v in row.items() if k.endswith("]") and v not in ("", "nan")}
    return out


def least_squares(velocity: np.ndarray, force: np.ndarray, powers: tuple[int, ...]) -> tuple[list[float], float]:
    """Least-squares coefficients of F = sum_k c_k V^powers[k], and the largest relative residual."""
    basis = np.column_stack([velocity ** n for n in powers])
    coef, *_ = np.linalg.lstsq(basis, force, rcond=None)
    residual = float(np.max(np.abs(basis @ coef / force - 1.0)))
    return [float(c) for c in coef], residual


#: the fitted forms: Poncelet's A + B V^2 (a static resistance and a dynamic one), and B V + C V^2,
#: the form of the 1D decay's stress rho0 D u with a shock speed D = c0 + s u
FORMS = {"A + B V^2": (0, 2), "B V + C V^2": (1, 2)}


def tables(sweeps: dict[str, dict], rod_radius: float = 0.010) -> str:
    """The Markdown tables of docs/verification.md 8.6."""
    labels = list(sweeps)
    lines = ["Direct impact:", "",
             "| V [m/s] | cell | " + " | ".join(f"{name} [{unit}]" for _, name, _, unit in QUANTITIES)
             + " | wall time [s] |",
             "|---|---|" + "---|" * (len(QUANTITIES) + 1)]
    velocities = sorted({v for s in sweeps.values() for v, _ in s})
    for v in velocities:
        for label in labels:
            row = sweeps[label].get((v, False))
            if row is None:
                continue
            lines.append(f"| {v:g} | {label} | " + " | ".join(f"{row[c] * k:.4g}" for c, _, k, _ in QUANTITIES)
                         + f" | {row['wall_time [s]']:.3g} |")
    lines += ["", "Inverse experiment, (inverse - direct) / direct [%]:", "",
              "| V [m/s] | cell | " + " | ".join(name for _, name, _, _ in QUANTITIES) + " |",
              "|---|---|" + "---|" * len(QUANTITIES)]
    for v in velocities:
        for label in labels:
            d, i = sweeps[label].get((v, False)), sweeps[label].get((v, True))
            if d is None or i is None:
                continue
            lines.append(f"| {v:g} | {label} | "
                         + " | ".join(f"{100 * (i[c] / d[c] - 1):+.2f}" for c, _, _, _ in QUANTITIES) + " |")
    if len(labels) > 1:
        lines += ["", "Grid spread of the direct impact, (finer - coarser) / finer [%], each grid against the "
                      "next coarser one:", "",
                  "| V [m/s] | cells | " + " | ".join(name for _, name, _, _ in QUANTITIES) + " |",
                  "|---|---|" + "---|" * len(QUANTITIES)]
        for v in velocities:
            for coarse, fine in zip(labels[:-1], labels[1:]):
                a, b = sweeps[coarse].get((v, False)), sweeps[fine].get((v, False))
                if a is None or b is None:
                    continue
                lines.append(f"| {v:g} | {coarse} -> {fine} | "
                             + " | ".join(f"{100 * (b[c] - a[c]) / b[c]:+.2f}" for c, _, _, _ in QUANTITIES) + " |")
    area = math.pi * rod_radius ** 2
    rho_sand = preset("sand").reference_density
    lines += ["", f"Least-squares fits of the direct impact's quasi-steady force over V (per area pi R^2 and "
                  f"sand density rho = {rho_sand:g} kg/m^3):", "",
              "| cell | form | coefficients | per area | largest residual |", "|---|---|---|---|---|"]
    units = {0: "N", 1: "N s/m", 2: "N s^2/m^2"}
    for label in labels:
        pts = sorted((v, row[QUASI_STEADY]) for (v, inv), row in sweeps[label].items() if not inv)
        if len(pts) < 3:
            continue
        vel, force = (np.array(x) for x in zip(*pts))
        for form, powers in FORMS.items():
            coef, res = least_squares(vel, force, powers)
            letters = form.replace(" ", "").replace("V^2", "").replace("V", "").split("+")
            text = ", ".join(f"{k} = {c:.4g} {units[n]}" for k, c, n in zip(letters, coef, powers))
            per_area = ", ".join(f"{k}/(pi R^2) = {c / area / 1e6:.3g} MPa" if n == 0 else
                                 f"{k}/(pi R^2 rho) = {c / area / rho_sand:.3g}" + (" m/s" if n == 1 else "")
                                 for k, c, n in zip(letters, coef, powers))
            lines.append(f"| {label} | {form} | {text} | {per_area} | {100 * res:.1f} % |")
    return "\n".join(lines)


def figure(sweeps: dict[str, dict], path: str | Path) -> Path:
    """The forces against V (direct: lines and filled markers, inverse: open markers), and the
    inverse's differences from the direct impact."""
    import matplotlib.pyplot as plt

    fig, (ax, ax_diff) = plt.subplots(1, 2, figsize=(11, 4.4), gridspec_kw={"width_ratios": [1.5, 1]})
    shown = (("peak_contact_force [N]", "impact peak (first decay)", "D", "C0"),
             ("peak_contact_force_2d [N]", "peak after the edge release", "s", "C1"),
             ("peak_section_force [N]", "section peak, 5 diameters up", "^", "C2"),
             ("late_mean_contact_force [N]", "quasi-steady (mean 50-100 us)", "o", "C3"))
    styles = ["--", "-", ":", "-."]   # by grid, coarsest first
    for (label, sweep), ls in zip(sweeps.items(), styles):
        for col, name, marker, color in shown:
            d = sorted((v, r[col]) for (v, inv), r in sweep.items() if not inv)
            i = sorted((v, r[col]) for (v, inv), r in sweep.items() if inv)
            if d:
                vd, fd = zip(*d)
                ax.plot(vd, np.array(fd) / 1e3, ls=ls, marker=marker, ms=4, color=color, label=f"{name}, {label}")
            if i:
                vi, fi = zip(*i)
                ax.plot(vi, np.array(fi) / 1e3, ls="none", marker=marker, ms=8, mfc="none", color=color)
        d = {v: r for (v, inv), r in sweep.items() if not inv}
        i = {v: r for (v, inv), r in sweep.items() if inv}
        common = sorted(set(d) & set(i))
        for col, name, marker, color in shown[2:]:
            if common:
                ax_diff.plot(common, [100 * (i[v][col] / d[v][col] - 1) for v in common], ls=ls, marker=marker,
                             color=color, label=f"{name}, {label}")
    # the fits of the quasi-steady force on the finest grid that has three velocities or more
    fitted = [(label, sorted((v, r[QUASI_STEADY]) for (v, inv), r in sweep.items() if not inv))
              for label, sweep in sweeps.items()]
    fitted = [(label, pts) for label, pts in fitted if len(pts) >= 3]
    fit_handles = []
    if fitted:
        label, pts = fitted[-1]
        vel, force = (np.array(x) for x in zip(*pts))
        vv = np.linspace(0.0, vel.max(), 100)
        for (form, powers), color in zip(FORMS.items(), ("0.6", "0.3")):
            coef, res = least_squares(vel, force, powers)
            fit_handles += ax.plot(vv, sum(c * vv ** n for c, n in zip(coef, powers)) / 1e3, color=color, lw=0.8,
                                   label=f"quasi-steady fit {form.replace('^2', '²')}, {label} "
                                         f"(residual up to {100 * res:.0f} %)")
    from matplotlib.lines import Line2D

    # the legend: a colour per quantity, a line style per grid, the fits
    handles = [Line2D([], [], color=color, marker=marker, ls="none", label=name) for _, name, marker, color in shown]
    handles += [Line2D([], [], color="k", ls=ls, label=f"{label}, direct") for label, ls in zip(sweeps, styles)]
    handles += [Line2D([], [], color="k", marker="o", mfc="none", ms=8, ls="none", label="inverse experiment")]
    ax.set_xlabel("impact velocity V [m/s]")
    ax.set_ylabel("force [kN]")
    ax.set_title("Steel rod (R = 10 mm) into sand, 100 us", fontsize=9)
    ax.legend(handles=handles + fit_handles, fontsize=6.5)
    ax.grid(alpha=0.3)
    ax_diff.axhline(0.0, color="k", lw=0.5)
    ax_diff.set_xlabel("V [m/s]")
    ax_diff.set_ylabel("(inverse - direct) / direct [%]")
    ax_diff.set_title("Galilean invariance: the inverse experiment's difference", fontsize=9)
    ax_diff.legend(fontsize=6.5)
    ax_diff.grid(alpha=0.3)
    return save_figure(fig, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", action="append", required=True, metavar="LABEL=FOLDER",
                    help="a sweep's folder or summary.csv, labelled (the cell size); coarsest first")
    ap.add_argument("--figure", default="rod_force_velocity.png")
    args = ap.parse_args(argv)
    sweeps = {}
    for item in args.sweep:
        label, sep, folder = item.partition("=")
        if not sep:
            ap.error(f"--sweep {item!r}: expected LABEL=FOLDER")
        sweeps.setdefault(label, {}).update(read_summary(folder))  # a label given twice: its cases merged
    print(tables(sweeps))
    print(f"wrote {figure(sweeps, args.figure)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
