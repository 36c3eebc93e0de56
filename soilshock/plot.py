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
}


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
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
