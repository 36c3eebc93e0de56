"""See a material before running it: its curves in a figure and its parameters in text.

``soilshock material NAME --plot FILE.png`` draws, for a preset (or a
material of a case), the loading curve with several unloading branches from
different largest densities rho*, the yield limit Y(p), and the wave speeds
(bulk c and longitudinal a on loading, C_u at the top of each unloading
branch).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .materials import Material
from .materials import eos
from .plot import save_figure
from .units import SI_UNITS


def describe(mat: Material) -> str:
    """The material's parameters, one per line, with units."""
    from .materials.spec import FAMILIES, parameter_field
    from .units import dimension_of

    lines = [f"material {mat.name}", mat.spec.description, ""]
    for name, value in mat.spec.model_dump(exclude_none=True).items():  # the flat form
        if name == "description":
            continue
        dim = None if name in FAMILIES else dimension_of(parameter_field(name))
        unit = SI_UNITS.get(dim or "", "")
        lines.append(f"  {name:26s} {value!s:>14s} {unit}")
    rho0 = mat.reference_density
    lines += ["", f"  at rest (rho0 = {rho0:g} kg/m^3): c = {mat.sound_speed(rho0):.6g} m/s, "
              f"a = {mat.longitudinal_speed(rho0):.6g} m/s"]
    if mat.max_density < np.inf:
        lines.append(f"  limit density of the shock adiabat: {mat.max_density:.6g} kg/m^3")
    return "\n".join(lines)


def density_range(mat: Material) -> tuple[float, float]:
    rho0 = mat.reference_density
    hi = min(mat.max_density * 0.97, rho0 * 1.5) if mat.max_density < np.inf else rho0 * 1.3
    if mat.spec.eos.expands_to_vacuum:  # products isentropes
        return 0.05 * rho0, rho0
    lo = 0.9 * rho0 if not mat.has_memory else rho0
    return lo, hi


def plot_material(mat: Material, path: str | Path, *, branches: int = 4) -> Path:
    """Loading/unloading curves, yield limit and wave speeds of ``mat`` in one figure."""
    from .plot import _pyplot

    plt = _pyplot()
    lo, hi = density_range(mat)
    rho = np.linspace(lo, hi, 400)
    p_load = np.array([eos.loading(mat.params, r)[0] for r in rho])
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    ax = axes[0]
    ax.plot(rho, p_load / 1e6, "k-", lw=1.6, label="loading")
    stars = []
    if mat.has_memory:
        stars = np.linspace(lo + 0.15 * (hi - lo), hi, branches)
        for rs in stars:
            r = np.linspace(lo, rs, 200)
            ax.plot(r, [eos.pressure(mat.params, x, rs) / 1e6 for x in r], lw=1.0,
                    label=f"unloading from rho* = {rs:.0f}")
    ax.set_xlabel("density rho [kg/m^3]")
    ax.set_ylabel("pressure p [MPa]")
    ax.set_title("volumetric curve")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)

    ax = axes[1]
    p = np.linspace(min(0.0, p_load.min()), max(p_load.max(), 1.0), 300)
    y = mat.yield_stress(p)
    if np.all(y >= 1e299):
        ax.text(0.5, 0.5, "elastic: no yield", ha="center", transform=ax.transAxes)
    elif np.all(y == 0):
        ax.text(0.5, 0.5, "fluid: no shear strength", ha="center", transform=ax.transAxes)
    else:
        ax.plot(p / 1e6, np.minimum(y, 1e299) / 1e6, "k-")
    ax.set_xlabel("pressure p [MPa]")
    ax.set_ylabel("yield limit Y [MPa] (Mises intensity)")
    ax.set_title("strength")
    ax.grid(alpha=0.3)

    ax = axes[2]
    rs_load = rho if not mat.has_memory else np.maximum(rho, mat.reference_density)
    ax.plot(rho, [mat.sound_speed(r, s) for r, s in zip(rho, rs_load)], "k-", label="bulk c (loading)")
    ax.plot(rho, [mat.longitudinal_speed(r, s) for r, s in zip(rho, rs_load)], "k--",
            label="longitudinal a = sqrt(c^2 + 4 mu/3 rho)")
    if mat.has_memory:
        ax.plot(rho, np.sqrt([eos.unloading_speed2(mat.params, r) for r in rho]), "r-",
                label="unloading C_u(rho*)")
    ax.set_xlabel("density rho [kg/m^3]")
    ax.set_ylabel("speed [m/s]")
    ax.set_title("wave speeds")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.suptitle(f"material {mat.name}", fontsize=10)
    return save_figure(fig, path)
