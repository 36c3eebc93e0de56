"""Ground-shock tables of explosion runs: peak values, arrival, positive phase and impulse against range.

For an explosion run (1D ``layers`` in spherical or cylindrical geometry, or a 2D ``grid2d``
run) with fixed gauges in the soil, :func:`ground_shock` reads ``gauges.csv`` and gives, at
each gauge's range R from the charge's centre:

* the **peak particle velocity**: the largest radial (outward) velocity u_r;
* the **peak radial stress**: the largest compressive radial stress -sigma_rr (compression
  positive), counted from the gauge's initial stress;
* the **arrival time** t_a: when the radial stress first reaches ``arrival_fraction`` (default
  5 %) of its peak, interpolated linearly between the recorded steps;
* the **positive-phase duration** t_e - t_a: until the radial stress falls back to its initial
  value after the peak (interpolated); when it has not by the end of the run the duration is
  up to the end and ``positive_phase_ended`` is 0 (a lower bound: a compacted sand keeps part of
  its stress);
* the **impulse**: the integral of the radial stress over the positive phase, trapezoidal over
  the recorded samples between t_a and t_e [Pa s].

Ranges are given in metres and scaled by the charge: Z = R / W^(1/3) [m/kg^(1/3)] for a
spherical or an axisymmetric charge (W its TNT-equivalent mass), and R / (W/L)^(1/2)
[m/(kg/m)^(1/2)] for a cylindrical (line) charge or a planar 2D one, W/L its TNT-equivalent
mass per metre of length.  The charge is every layer (1D) or every cell at t = 0 (2D) of a
material whose EOS is that of detonation products (``polytropic`` or ``jwl``); its mass is
rho V from the case's geometry (1D: 4/3 pi (r1^3 - r0^3) rho per layer, pi (r1^2 - r0^2) rho per
metre in a cylinder; 2D axisymmetric: the volume of revolution of each cell, by Pappus).
**TNT equivalence**: W = F m.  F = 1 when the products are those of the TNT presets
(``tnt-products``, ``tnt-products-jwl``: the charge *is* TNT); for another explosive give its
TNT equivalence F (by mass, as the design manuals tabulate it, e.g. from the ratio of heats of
detonation) -- without one F = 1 is taken and the table says so.

These are the quantities of the empirical ground-shock design curves of protective design
(peak stress and particle velocity against scaled range, log-log), to compare with them.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

import numpy as np

__all__ = ["Charge", "GroundShockError", "charge_of_case", "ground_shock", "gauge_ground_shock",
           "range_gauges", "write_report", "REPORT_NAME", "PRODUCTS_EOS", "TNT_PRESETS"]

REPORT_NAME = "ground_shock"
#: EOS kinds of detonation products: the materials of the charge
PRODUCTS_EOS = ("polytropic", "jwl")
#: presets whose products are TNT's (TNT equivalence 1)
TNT_PRESETS = ("tnt-products", "tnt-products-jwl")
DEFAULT_ARRIVAL_FRACTION = 0.05


class GroundShockError(ValueError):
    """The run is not an explosion that a ground-shock table can be made of (the message says why)."""


@dataclass
class Charge:
    """The explosive charge of a case.

    Attributes
    ----------
    mass : float
        Mass of the detonation products at t = 0: kg (spherical, axisymmetric), kg/m (per metre of
        a cylindrical or a planar 2D charge).
    tnt_equivalence : float
        F in W = F m.
    materials : list of str
        The charge's materials.
    geometry : str
        ``spherical``, ``cylindrical``, ``axisymmetric`` or ``planar`` (2D plane strain).
    centre : tuple of float
        The charge's centre: (0,) in 1D; its centroid (x, y) in 2D.
    tnt_note : str
        Where F comes from.
    """

    mass: float
    tnt_equivalence: float
    materials: list[str]
    geometry: str
    centre: tuple[float, ...]
    tnt_note: str

    @property
    def tnt_mass(self) -> float:
        """W = F m: the TNT-equivalent mass (kg, or kg/m for a line charge)."""
        return self.tnt_equivalence * self.mass

    @property
    def line(self) -> bool:
        """A line charge (cylindrical, or a planar 2D one): mass per metre, scaling by the square root."""
        return self.geometry in ("cylindrical", "planar")

    @property
    def mass_units(self) -> str:
        return "kg/m" if self.line else "kg"

    @property
    def scaled_range_units(self) -> str:
        return "m/(kg/m)^(1/2)" if self.line else "m/kg^(1/3)"

    def scaled(self, r):
        """Scaled range of ranges ``r`` [m]: R / W^(1/3), or R / (W/L)^(1/2) for a line charge."""
        w = self.tnt_mass
        return np.asarray(r, dtype=float) / (w ** 0.5 if self.line else w ** (1.0 / 3.0))


def _is_products(mat) -> bool:
    return getattr(mat.spec, "eos", None) in PRODUCTS_EOS


def _tnt_factor(mats: Iterable, given: float | None) -> tuple[float, str]:
    from .materials.model import MaterialSpec
    from .materials.presets import PRESETS

    mats = list(mats)
    if given is not None:
        if not (given > 0 and math.isfinite(given)):
            raise GroundShockError(f"tnt_equivalence must be a positive number, got {given!r}")
        return float(given), f"TNT equivalence {given:g} as given"
    tnt = [MaterialSpec.model_validate(PRESETS[n]) for n in TNT_PRESETS]

    def same(spec) -> bool:
        plain = spec.model_dump(exclude={"description"})
        return any(plain == t.model_dump(exclude={"description"}) for t in tnt)

    if all(same(m.spec) for m in mats):
        return 1.0, "the charge is TNT (the products of a TNT preset): TNT equivalence 1"
    return 1.0, ("the charge is not a TNT preset and no TNT equivalence was given: 1 assumed "
                 "(give tnt_equivalence / --tnt-equivalence)")


def charge_of_case(case, fields0: Path | None = None, tnt_equivalence: float | None = None) -> Charge:
    """The charge of an explosion case: its products' mass, TNT equivalence and centre.

    Parameters
    ----------
    case
        The validated case (``layers`` in spherical or cylindrical geometry, or ``grid2d``).
    fields0
        2D runs: the fields file at t = 0 (``fields_0000.h5``), whose cells give the charge as
        gridded.
    tnt_equivalence
        F in W = F m (default: 1 for the TNT presets, else 1 with a note).

    Raises
    ------
    GroundShockError
        The case has no charge (no material with a products EOS), or its geometry has no ranges.
    """
    pb = case.problem
    if pb.type == "layers":
        if pb.geometry == "planar":
            raise GroundShockError("a planar layered case has no range from a charge: ground-shock tables are "
                                   "for spherical and cylindrical layers and for 2D grids")
        mass, mats, names = 0.0, [], []
        r0 = pb.inner
        for k, layer in enumerate(pb.layers):
            _, mat = case.state_at(layer, ("problem", "layers", k))
            if _is_products(mat):
                if pb.geometry == "spherical":
                    mass += layer.density * 4.0 / 3.0 * math.pi * (layer.outer ** 3 - r0 ** 3)
                else:
                    mass += layer.density * math.pi * (layer.outer ** 2 - r0 ** 2)
                mats.append(mat)
                names.append(mat.name)
            r0 = layer.outer
        geometry, centre = pb.geometry, (0.0,)
    elif pb.type == "grid2d":
        if fields0 is None:
            raise GroundShockError("a 2D charge is read from the fields at t = 0 (fields_0000.h5): none given")
        by_name = {}
        for k, reg in enumerate(pb.regions):
            if not reg.void:
                _, mat = case.state_at(reg, ("problem", "regions", k))
                by_name[mat.name] = mat
        mass, mats, names, centre, geometry = _charge_2d(fields0, by_name)
    else:
        raise GroundShockError(f"problem type {pb.type!r} is not an explosion: ground-shock tables are for "
                               "layers (spherical, cylindrical) and grid2d cases with a charge")
    if not mats:
        raise GroundShockError("the case has no charge: no layer or region of a material with a detonation-products "
                               f"EOS ({', '.join(PRODUCTS_EOS)})")
    factor, note = _tnt_factor(mats, tnt_equivalence)
    return Charge(mass=mass, tnt_equivalence=factor, materials=sorted(set(names)), geometry=geometry,
                  centre=centre, tnt_note=note)


def _charge_2d(path: Path, by_name: dict):
    """Mass, materials, names, centroid and geometry of the products cells of a 2D fields file."""
    import h5py

    with h5py.File(path, "r") as h:
        geometry = h.attrs["geometry"]
        geometry = geometry.decode() if isinstance(geometry, bytes) else str(geometry)
        names = [n.decode() if isinstance(n, bytes) else str(n) for n in h.attrs["materials"]]
        X, Y = h["nodes/x"][()], h["nodes/y"][()]
        rho, mid = h["cells/density"][()], h["cells/material"][()]
    charge_ids = [k for k, n in enumerate(names) if n in by_name and _is_products(by_name[n])]
    mats = [by_name[names[k]] for k in charge_ids]
    if not charge_ids:
        return 0.0, [], [], (0.0, 0.0), geometry
    # quadrilateral cells (nodes counter-clockwise): area and centroid by the shoelace formula
    xs = [X[:-1, :-1], X[1:, :-1], X[1:, 1:], X[:-1, 1:]]
    ys = [Y[:-1, :-1], Y[1:, :-1], Y[1:, 1:], Y[:-1, 1:]]
    area = np.zeros(rho.shape)
    cx = np.zeros(rho.shape)
    cy = np.zeros(rho.shape)
    for k in range(4):
        x0, y0, x1, y1 = xs[k], ys[k], xs[(k + 1) % 4], ys[(k + 1) % 4]
        cross = x0 * y1 - x1 * y0
        area += cross
        cx += (x0 + x1) * cross
        cy += (y0 + y1) * cross
    area *= 0.5
    cx /= 6.0 * area
    cy /= 6.0 * area
    area = np.abs(area)
    sel = np.isin(mid, charge_ids)
    vol = 2.0 * math.pi * cy * area if geometry == "axisymmetric" else area   # Pappus; planar: per metre
    m = rho * vol
    mass = float(np.sum(m[sel]))
    centre = (float(np.sum((m * cx)[sel]) / mass),
              0.0 if geometry == "axisymmetric" else float(np.sum((m * cy)[sel]) / mass))
    return mass, mats, [m_.name for m_ in mats], centre, geometry


# --------------------------------------------------------------------------
# one gauge
# --------------------------------------------------------------------------
def _crossing(t0: float, s0: float, t1: float, s1: float, level: float) -> float:
    """Time where the line through (t0, s0), (t1, s1) takes the value ``level``."""
    if s1 == s0:
        return t1
    return t0 + (level - s0) / (s1 - s0) * (t1 - t0)


def gauge_ground_shock(t, stress, velocity, arrival_fraction: float = DEFAULT_ARRIVAL_FRACTION) -> dict[str, float]:
    """Peak values, arrival, positive phase and impulse of one gauge's histories.

    Parameters
    ----------
    t
        Times [s] of the samples.
    stress
        Compressive radial stress (compression positive) [Pa], counted from the initial state.
    velocity
        Radial (outward) particle velocity [m/s].
    arrival_fraction
        The arrival is when the stress first reaches this fraction of its peak.

    Returns
    -------
    dict
        ``peak_particle_velocity``, ``peak_radial_stress``, ``time_of_peak``, ``arrival_time``,
        ``positive_phase_duration``, ``impulse``, ``positive_phase_ended`` (1/0), ``arrived`` (1/0);
        NaN for what a gauge that no wave reached does not have.
    """
    t = np.asarray(t, dtype=float)
    s = np.asarray(stress, dtype=float)
    u = np.asarray(velocity, dtype=float)
    ok = np.isfinite(s) & np.isfinite(t)
    t, s, u = t[ok], s[ok], np.where(np.isfinite(u[ok]), u[ok], -np.inf)
    nan = math.nan
    out = {"peak_particle_velocity": nan, "peak_radial_stress": nan, "time_of_peak": nan, "arrival_time": nan,
           "positive_phase_duration": nan, "impulse": nan, "positive_phase_ended": 0, "arrived": 0}
    if s.size == 0:
        return out
    if u.size and np.isfinite(u).any():
        out["peak_particle_velocity"] = float(np.max(u))
    kp = int(np.argmax(s))
    peak = float(s[kp])
    out["peak_radial_stress"] = peak
    out["time_of_peak"] = float(t[kp])
    if not peak > 0:
        return out
    level = arrival_fraction * peak
    ka = int(np.argmax(s >= level))
    ta = float(t[0]) if ka == 0 else _crossing(t[ka - 1], s[ka - 1], t[ka], s[ka], level)
    after = np.nonzero(s[kp:] <= 0.0)[0]
    if after.size:
        ke = kp + int(after[0])
        te = _crossing(t[ke - 1], s[ke - 1], t[ke], s[ke], 0.0)
        ended = 1
    else:
        ke, te, ended = len(t), float(t[-1]), 0
    # the positive phase: (ta, level), the samples strictly inside, (te, 0 or the last value)
    inner_t, inner_s = t[ka:ke], s[ka:ke]
    keep = (inner_t > ta) & (inner_t < te)
    pts_t = np.concatenate(([ta], inner_t[keep], [te]))
    pts_s = np.concatenate(([level if ka > 0 else s[0]], inner_s[keep], [0.0 if ended else s[-1]]))
    out.update(arrival_time=ta, positive_phase_duration=te - ta,
               impulse=float(np.sum(0.5 * (pts_s[1:] + pts_s[:-1]) * np.diff(pts_t))),
               positive_phase_ended=ended, arrived=1)
    return out


# --------------------------------------------------------------------------
# a run
# --------------------------------------------------------------------------
def ground_shock(path: str | Path, *, arrival_fraction: float = DEFAULT_ARRIVAL_FRACTION,
                 tnt_equivalence: float | None = None, charge_mass: float | None = None):
    """The ground-shock table of an explosion run at its fixed gauges.

    Parameters
    ----------
    path
        The run's output folder (1D ``layers`` spherical or cylindrical, or ``grid2d``), with a
        ``gauges.csv`` of fixed gauges in the soil.
    arrival_fraction
        Arrival when the radial stress first reaches this fraction of its peak (0 < f < 1).
    tnt_equivalence
        F in W = F m (see the module docstring); default 1 for the TNT presets.
    charge_mass
        The products' mass m instead of the one computed from the case (kg; kg/m for a line charge).

    Returns
    -------
    xarray.Dataset
        Dimension ``gauge`` sorted by range; coordinates ``range`` [m] and ``scaled_range``; variables
        ``peak_particle_velocity`` [m/s], ``peak_radial_stress`` [Pa], ``time_of_peak``,
        ``arrival_time``, ``positive_phase_duration`` [s], ``impulse`` [Pa s],
        ``positive_phase_ended`` and ``arrived`` (1/0); attributes: the charge (``charge_mass``,
        ``tnt_equivalence``, ``tnt_mass``, ``tnt_note``, ``charge_materials``, ``geometry``), the
        case (JSON) and the version.

    Raises
    ------
    GroundShockError
        Not an explosion run, no fixed gauges, or a bad parameter (the message says which).
    """
    import xarray as xr

    from ._version import __version__
    from .io.case import load_case
    from .io.dataset import open_run

    if not (0.0 < arrival_fraction < 1.0):
        raise GroundShockError(f"arrival_fraction must be between 0 and 1 (exclusive), got {arrival_fraction!r}")
    tree = open_run(path)
    folder = Path(str(tree.attrs.get("source", path)))
    if "case" not in tree.attrs:
        raise GroundShockError(f"{path}: the run's files hold no resolved case")
    case = load_case(json.loads(tree.attrs["case"]), [])
    fields0 = None
    if "fields" in tree.children:
        fields0 = sorted(folder.glob("fields_[0-9][0-9][0-9][0-9].h5"))[0]
    charge = charge_of_case(case, fields0, tnt_equivalence)
    if charge_mass is not None:
        if not (charge_mass > 0 and math.isfinite(charge_mass)):
            raise GroundShockError(f"charge_mass must be a positive number, got {charge_mass!r}")
        charge.mass = float(charge_mass)
    if "gauges" not in tree.children:
        raise GroundShockError(f"{folder} has no gauges.csv: give the case fixed gauges at the ranges of the table, "
                               "e.g. --set 'output.gauges=[{name=\"r500mm\", position=\"0.5 m\"}, ...]' "
                               "(soilshock.groundshock.range_gauges makes the list)")
    g = tree["gauges"].to_dataset()
    fixed = [k for k, lag in enumerate(g.lagrangian.values) if not lag]
    if not fixed:
        raise GroundShockError(f"{folder}: every gauge is a tracer; the table needs fixed gauges at fixed ranges")
    two_d = "u_x" in g
    rows, names, ranges = [], [], []
    t = g.time.values
    for k in fixed:
        name = str(g.gauge.values[k])
        if two_d:
            dx = float(g.position_x.values[k]) - charge.centre[0]
            dy = float(g.position_y.values[k]) - charge.centre[1]
            r = math.hypot(dx, dy)
            nx, ny = (dx / r, dy / r) if r > 0 else (1.0, 0.0)
            u = g.u_x.values[k] * nx + g.u_y.values[k] * ny
            srr = g.sigma_xx.values[k] * nx * nx + 2.0 * g.sigma_xy.values[k] * nx * ny + g.sigma_yy.values[k] * ny * ny
        else:
            r = abs(float(g.position.values[k]))
            u = g.u.values[k]
            srr = g.sigma.values[k]
        stress = -(srr - srr[0]) if srr.size and np.isfinite(srr[0]) else -srr
        rows.append(gauge_ground_shock(t, stress, u, arrival_fraction))
        names.append(name)
        ranges.append(r)
    order = np.argsort(ranges, kind="stable")
    ranges = np.asarray(ranges)[order]
    names = [names[k] for k in order]
    rows = [rows[k] for k in order]
    spec = {"peak_particle_velocity": ("m/s", "peak particle velocity (radial, outward)"),
            "peak_radial_stress": ("Pa", "peak radial stress (compression positive, from the initial state)"),
            "time_of_peak": ("s", "time of the peak radial stress"),
            "arrival_time": ("s", f"arrival: the radial stress first at {arrival_fraction:g} of its peak"),
            "positive_phase_duration": ("s", "positive phase: from the arrival until the radial stress is back at "
                                        "its initial value (to the end of the run if it is not)"),
            "impulse": ("Pa s", "integral of the radial stress over the positive phase"),
            "positive_phase_ended": ("1", "1: the positive phase ended within the run; 0: duration and impulse "
                                     "are up to the end (lower bounds)"),
            "arrived": ("1", "1: the wave reached the gauge")}
    data = {}
    for key, (units, desc) in spec.items():
        dtype = np.int8 if key in ("positive_phase_ended", "arrived") else float
        data[key] = ("gauge", np.array([r[key] for r in rows], dtype=dtype),
                     {"units": units, "long_name": key.replace("_", " "), "description": desc})
    coords = {"gauge": ("gauge", names, {"description": "gauge name ([[output.gauges]])"}),
              "range": ("gauge", ranges, {"units": "m", "long_name": "range",
                                          "description": "distance of the gauge from the charge's centre"}),
              "scaled_range": ("gauge", charge.scaled(ranges),
                               {"units": charge.scaled_range_units, "long_name": "scaled range",
                                "description": ("R / (W/L)^(1/2), W/L the TNT-equivalent mass per metre"
                                                if charge.line else "R / W^(1/3), W the TNT-equivalent mass")})}
    attrs = {"what": "ground-shock table of an explosion run at its fixed gauges",
             "title": str(tree.attrs.get("title", case.title)), "geometry": charge.geometry,
             "charge_mass": charge.mass, "charge_mass_units": charge.mass_units,
             "tnt_equivalence": charge.tnt_equivalence, "tnt_mass": charge.tnt_mass,
             "tnt_note": charge.tnt_note, "charge_materials": ",".join(charge.materials),
             # (one number in 1D: netCDF gives a one-element array back as a number)
             "charge_centre": (float(charge.centre[0]) if len(charge.centre) == 1
                               else np.asarray(charge.centre, dtype=float)),
             "arrival_fraction": arrival_fraction,
             "source": str(folder), "soilshock_version": __version__, "case": tree.attrs["case"]}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def range_gauges(ranges: Iterable[float], *, y: float | None = None) -> list[dict[str, Any]]:
    """``[[output.gauges]]`` entries of fixed gauges at ranges [m] (named ``r500mm`` ...): 1D, or 2D at ``y``."""
    out = []
    for r in ranges:
        g: dict[str, Any] = {"name": f"r{round(r * 1000):d}mm", "position": float(r)}
        if y is not None:
            g["y"] = float(y)
        out.append(g)
    return out


# --------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------
def table_text(ds) -> str:
    """The table as fixed-width text (MPa, m/s, ms, kPa s)."""
    z_units = ds.scaled_range.attrs["units"]
    lines = [f"{ds.attrs['title']}: charge {ds.attrs['charge_mass']:.4g} {ds.attrs['charge_mass_units']} of "
             f"{ds.attrs['charge_materials']}, W = {ds.attrs['tnt_mass']:.4g} {ds.attrs['charge_mass_units']} TNT "
             f"({ds.attrs['tnt_note']})",
             f"{'gauge':>10s} {'R [m]':>8s} {'Z [' + z_units + ']':>18s} {'PPV [m/s]':>10s} {'stress [MPa]':>12s} "
             f"{'arrival [ms]':>12s} {'t+ [ms]':>9s} {'impulse [kPa s]':>15s}"]
    for k in range(ds.sizes["gauge"]):
        ended = "" if ds.positive_phase_ended.values[k] else " >="
        lines.append(f"{str(ds.gauge.values[k]):>10s} {ds.range.values[k]:8.4g} {ds.scaled_range.values[k]:18.4g} "
                     f"{ds.peak_particle_velocity.values[k]:10.4g} {ds.peak_radial_stress.values[k] / 1e6:12.4g} "
                     f"{ds.arrival_time.values[k] * 1e3:12.4g} {ds.positive_phase_duration.values[k] * 1e3:9.4g}"
                     f"{ended:3s}{ds.impulse.values[k] / 1e3:12.4g}")
    if not all(ds.positive_phase_ended.values):
        lines.append(">= the positive phase had not ended by the end of the run: duration and impulse up to it")
    return "\n".join(lines)


def write_report(ds, out_dir: str | Path) -> dict[str, Path]:
    """``ground_shock.csv`` (``#`` header: version, charge, case), ``ground_shock.nc`` and ``ground_shock.png``."""
    import csv

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"csv": out / f"{REPORT_NAME}.csv", "netcdf": out / f"{REPORT_NAME}.nc", "plot": out / f"{REPORT_NAME}.png"}
    tmp = paths["csv"].with_suffix(".csv.tmp")
    cols = ["peak_particle_velocity", "peak_radial_stress", "time_of_peak", "arrival_time", "positive_phase_duration",
            "impulse", "positive_phase_ended"]
    with open(tmp, "w", newline="", encoding="utf-8") as fh:
        for key in ("title", "soilshock_version", "geometry", "charge_materials", "charge_mass", "charge_mass_units",
                    "tnt_equivalence", "tnt_mass", "tnt_note", "arrival_fraction", "source"):
            fh.write(f"# {key}: {ds.attrs[key]}\n")
        fh.write(f"# case: {json.dumps(json.loads(ds.attrs['case']), separators=(',', ':'))}\n")
        w = csv.writer(fh)
        w.writerow(["gauge", "range [m]", f"scaled range [{ds.scaled_range.attrs['units']}]"]
                   + [f"{c} [{ds[c].attrs['units']}]" for c in cols])
        for k in range(ds.sizes["gauge"]):
            w.writerow([str(ds.gauge.values[k]), repr(float(ds.range.values[k])),
                        repr(float(ds.scaled_range.values[k]))]
                       + [repr(ds[c].values[k].item()) for c in cols])
    tmp.replace(paths["csv"])
    tmp = paths["netcdf"].with_suffix(".nc.tmp")
    ds.to_netcdf(tmp, engine="h5netcdf")
    tmp.replace(paths["netcdf"])
    _plot(ds, paths["plot"])
    return paths


def _plot(ds, path: Path) -> Path:
    """Log-log: peak radial stress, peak particle velocity, impulse, arrival time against scaled range."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    z = ds.scaled_range.values
    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5))
    panels = (("peak_radial_stress", 1e-6, "peak radial stress [MPa]"),
              ("peak_particle_velocity", 1.0, "peak particle velocity [m/s]"),
              ("impulse", 1e-3, "impulse [kPa s]"), ("arrival_time", 1e3, "arrival time [ms]"))
    for ax, (key, scale, label) in zip(axes.ravel(), panels):
        v = ds[key].values * scale
        ok = np.isfinite(v) & (v > 0) & np.isfinite(z) & (z > 0)
        ax.loglog(z[ok], v[ok], "ko-", ms=4)
        if key == "impulse":
            open_ = ok & (ds.positive_phase_ended.values == 0)
            ax.loglog(z[open_], v[open_], "o", mfc="w", mec="k", ms=6, label="phase not ended (lower bound)")
            if open_.any():
                ax.legend(fontsize=7)
        for k in np.nonzero(ok)[0]:
            ax.annotate(f"{ds.range.values[k]:.3g} m", (z[k], v[k]), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")
        ax.set_xlabel(f"scaled range [{ds.scaled_range.attrs['units']}]")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, which="both")
    fig.suptitle(f"{ds.attrs['title']}\nW = {ds.attrs['tnt_mass']:.3g} {ds.attrs['charge_mass_units']} TNT",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
