"""Figures with matplotlib (Agg backend: no screen needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

#: quantity -> (axis label, factor from SI)
QUANTITIES = {
    "p": ("pressure p [MPa]", 1e-6),
    "sigma": ("normal stress sigma [MPa]", 1e-6),
    "u": ("velocity u [m/s]", 1.0),
    "rho": ("density rho [kg/m^3]", 1.0),
    "s": ("deviator s [MPa]", 1e-6),
}

STYLES = {
    "exact": dict(color="k", lw=1.6, ls="-"),
    "nonlinear": dict(color="tab:red", lw=1.2, ls="-."),
    "linearized": dict(color="tab:blue", lw=1.2, ls="--"),
    "cross": dict(color="tab:green", lw=1.2, ls=":"),
    "godunov": dict(color="tab:orange", lw=1.4, ls="-"),
}


def save_figure(fig, path: str | Path, dpi: int = 110) -> Path:
    """Lay out, write (creating the folder) and close a figure; returns its path."""
    plt = _pyplot()
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_profiles(profiles: Mapping[str, Mapping[str, np.ndarray]], path: str | Path, *,
                  quantities=("p", "sigma", "u"), title: str = "", x_scale: float = 1.0,
                  x_label: str = "x [m]") -> Path:
    """One panel per quantity, one curve per entry of ``profiles`` (columns x, rho, u, p, s, sigma)."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(quantities), 1, figsize=(7, 2.6 * len(quantities)), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, q in zip(axes, quantities):
        label, k = QUANTITIES[q]
        for name, cols in profiles.items():
            ax.plot(np.asarray(cols["x"]) * x_scale, np.asarray(cols[q]) * k, label=name,
                    **STYLES.get(name, {}))
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel(x_label)
    if title:
        axes[0].set_title(title, fontsize=10)
    return save_figure(fig, path, dpi=120)


def plot_run(snapshots, path: str | Path, *, histories=None, quantities=("p", "sigma", "u", "rho"),
             title: str = "") -> Path:
    """Profiles of a run's snapshots and, beside them, its gauge histories.

    ``snapshots``: ``[(t, columns)]`` (columns x, rho, u, p, s, sigma, SI);
    ``histories``: ``(t, {gauge: {quantity: values}})`` (io/gauges.py) or None.
    One row per quantity; the left column over x (one curve per snapshot,
    coloured by time), the right one over t (one curve per gauge).
    """
    plt = _pyplot()
    ncol = 2 if histories else 1
    fig, axes = plt.subplots(len(quantities), ncol, figsize=(6.5 * ncol, 2.4 * len(quantities)),
                             squeeze=False, sharex="col")
    cmap = plt.get_cmap("viridis")
    n = len(snapshots)
    t_max = max((t for t, _ in snapshots), default=1.0) or 1.0
    for row, q in enumerate(quantities):
        label, k = QUANTITIES[q]
        ax = axes[row, 0]
        for j, (t, cols) in enumerate(snapshots):
            color = "k" if n == 1 else cmap(0.9 * j / max(n - 1, 1))
            ax.plot(np.asarray(cols["x"]), np.asarray(cols[q]) * k, color=color, lw=1.2,
                    label=f"t = {t * 1e3:.4g} ms")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if histories:
            t_g, gauges = histories
            ax = axes[row, 1]
            for name, cols in gauges.items():
                if q in cols:
                    ax.plot(np.asarray(t_g) * 1e3, np.asarray(cols[q]) * k, lw=1.2, label=name)
            ax.grid(alpha=0.3)
    if n <= 12:
        axes[0, 0].legend(loc="best", fontsize=7)
    axes[-1, 0].set_xlabel("x [m]")
    axes[0, 0].set_title("profiles" + (f" ({n} snapshots, last t = {t_max * 1e3:.4g} ms)" if n > 1 else ""),
                         fontsize=9)
    if histories:
        axes[0, 1].legend(loc="best", fontsize=7)
        axes[-1, 1].set_xlabel("t [ms]")
        axes[0, 1].set_title("gauges", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)


def plot_fields2d(h5_path, out_path, quantity: str = "pressure", title: str = ""):
    """A map of one cell field of a 2D snapshot (fields_NNNN.h5) on its grid; void left blank."""
    import h5py
    import matplotlib.pyplot as plt

    with h5py.File(h5_path, "r") as h:
        X, Y = h["nodes/x"][...], h["nodes/y"][...]
        if f"cells/{quantity}" not in h:
            raise KeyError(f"{h5_path} has no cell field {quantity!r}; it has {', '.join(sorted(h['cells']))}")
        field = h[f"cells/{quantity}"][...]
        unit = h[f"cells/{quantity}"].attrs.get("unit", "")
        t = float(h.attrs["time"])
    scale, unit = (1e-6, "MPa") if unit == "Pa" else (1.0, unit)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    mesh = ax.pcolormesh(X * 1e3, Y * 1e3, np.ma.masked_invalid(field) * scale, shading="flat", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=f"{quantity} [{unit}]")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    import textwrap

    ax.set_title("\n".join(textwrap.wrap(f"{title} -- t = {t * 1e6:.4g} us" if title else f"t = {t * 1e6:.4g} us",
                                          70)), fontsize=9)
    return save_figure(fig, out_path)


def plot_force_histories(path, t, curves, title: str = "", ylabel: str = "force [kN]"):
    """Force histories against time in microseconds: ``curves`` of (label, values [N], matplotlib style)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    t_us = [v * 1e6 for v in t]
    for label, values, style in curves:
        ax.plot(t_us, [v / 1e3 for v in values], label=label, **style)
    ax.set_xlabel("t [us]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)
