"""The paper's Fig. 3: a spherical charge in sand, linearized against nonlinear predictor.

    python examples/explosion/fig3.py [--scale 1.0] [--products tnt-products|tnt-products-jwl] [--out fig3]

Runs examples/explosion/sand_sphere.toml with both predictors and draws
(a) the contact pressure (curves 1) and the pressure of the soil cell next to
the contact (curves 2) against time, (b) the same for the velocity, and the
peak soil pressure against distance r/R0.  ``--scale`` multiplies the number
of cells.  Prints the figures the issue asks for: pressures when the shock
front passes 1, 2, 3, 4 R0, the difference of the predictors, what the soil cell next
to the contact carries then (its pressure and radial stress), wall times.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from soilshock.io.case import load_case
from soilshock.problems.explosion import run_explosion

HERE = Path(__file__).resolve().parent
STYLE = {"nonlinear": dict(color="k", ls="-"), "linearized": dict(color="k", ls="--")}


def compute(scale: float = 1.0, products: str = "tnt-products", time: str | None = None,
            case_path: Path = HERE / "sand_sphere.toml") -> dict:
    base = load_case(case_path)
    cells = [max(4, round(layer.cells * scale)) for layer in base.problem.layers]
    sets = [f"problem.layers.{k}.cells={n}" for k, n in enumerate(cells)]
    sets.append(f'materials.products.preset="{products}"')
    if time is not None:
        sets.append(f"problem.time={time}")
    runs = {}
    for pred in ("linearized", "nonlinear"):
        case = load_case(case_path, [*sets, f"solver.predictor={pred}"])
        runs[pred] = run_explosion(case)
    return runs


def report(runs: dict) -> str:
    lin, nl = runs["linearized"], runs["nonlinear"]
    R0 = nl.R0
    lines = [f"{'front at':>9s} {'t nl [ms]':>9s} {'p_contact nl':>13s} {'lin':>9s} {'diff':>7s} "
             f"{'U nl':>8s} {'lin':>8s} {'diff':>7s} {'peak p nl':>10s} {'lin':>9s}  [MPa, m/s]"]
    fronts = []   # (k, the time the nonlinear run's front reaches k R0), for both tables
    for k in (1, 2, 3, 4, 6, 10):
        try:
            fronts.append((k, nl.at_front(k * R0, "t")))
        except ValueError:
            continue
    for k, t in fronts:
        r = k * R0
        pn, un = nl.at_front(r), nl.at_front(r, "contact_velocity")
        pl = float(np.interp(t, lin.t, lin.contact_pressure))
        ul = float(np.interp(t, lin.t, lin.contact_velocity))
        lines.append(f"{k:7d}R0 {t * 1e3:9.4f} {pn / 1e6:13.2f} {pl / 1e6:9.2f} {100 * (pl - pn) / pn:+6.1f}% "
                     f"{un:8.1f} {ul:8.1f} {100 * (ul - un) / un:+6.1f}% {nl.peak_at(r) / 1e6:10.2f} "
                     f"{lin.peak_at(r) / 1e6:9.2f}")
    lines.append(f"{'front at':>9s} {'soil cell next to the contact: p nl':>36s} {'lin':>9s} {'-sigma_rr nl':>13s} "
                 f"{'lin':>9s} {'contact nl':>11s} {'lin':>9s}  [MPa]")
    for k, t in fronts:
        at = [float(np.interp(t, h.t, getattr(h, q))) for q in ("cell_pressure", "cell_stress", "contact_pressure")
              for h in (nl, lin)]
        lines.append(f"{k:7d}R0 {at[0] / 1e6:36.2f} {at[1] / 1e6:9.2f} {-at[2] / 1e6:13.2f} {-at[3] / 1e6:9.2f} "
                     f"{at[4] / 1e6:11.2f} {at[5] / 1e6:9.2f}")
    for name, h in runs.items():
        lines.append(f"{name}: {h.steps} steps, {h.cells} cells, wall {h.wall_time:.1f} s, final cavity "
                     f"{h.contact_radius[-1] / R0:.3f} R0 moving at {h.contact_velocity[-1]:.1f} m/s, front "
                     f"{h.front_radius[-1] / R0:.2f} R0")
    return "\n".join(lines)


def draw(runs: dict, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for key, cell_key, label, k, name in (("contact_pressure", "cell_pressure", "pressure [MPa]", 1e-6, "fig3a"),
                                           ("contact_velocity", "cell_velocity", "velocity [m/s]", 1.0, "fig3b")):
        fig, ax = plt.subplots(figsize=(7, 4))
        for pred, h in runs.items():
            ax.plot(h.t * 1e3, getattr(h, key) * k, lw=1.3, label=f"1: contact, {pred}", **STYLE[pred])
            ax.plot(h.t * 1e3, getattr(h, cell_key) * k, lw=0.8, alpha=0.6, label=f"2: soil cell, {pred}",
                    color="tab:red", ls=STYLE[pred]["ls"])
        ax.set_xscale("log")
        if key == "contact_pressure":
            ax.set_yscale("symlog", linthresh=1.0)
        ax.set_xlabel("t [ms]")
        ax.set_ylabel(label)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        p = out / f"{name}.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)
    fig, ax = plt.subplots(figsize=(7, 4))
    for pred, h in runs.items():
        ax.loglog(h.peak_radius / h.R0, np.maximum(h.peak_pressure, 1.0) / 1e6, label=pred, **STYLE[pred])
    ax.set_xlabel("r / R0")
    ax.set_ylabel("peak soil pressure [MPa]")
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    p = out / "peak_pressure.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", type=float, default=1.0, help="multiply the number of cells")
    ap.add_argument("--products", default="tnt-products", choices=["tnt-products", "tnt-products-jwl"])
    ap.add_argument("--time", default=None, help="end time, e.g. 2ms (default: the case's)")
    ap.add_argument("--out", default="fig3")
    args = ap.parse_args(argv)
    runs = compute(args.scale, args.products, args.time)
    print(report(runs))
    for p in draw(runs, Path(args.out)):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
