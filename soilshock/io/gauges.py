"""Gauges: histories at fixed points and along Lagrangian tracers, written as CSV (1D and 2D).

A **fixed gauge** reads the cell that contains its position (the Godunov
state is constant in a cell: no interpolation that would smear a jump).  A
**tracer** (``lagrangian = true``) starts at its position and moves with the
material; it then reads the cell that contains it, like a fixed gauge.  What
a gauge reads and how a tracer moves depends on the dimension, and is the
job of a *sampler*:

* :class:`Sampler1D` -- the cell [rf[i], rf[i+1]) holding x; a tracer
  advances by ``dt * u`` after every step, u interpolated linearly between
  the cell centres around it; per gauge ``rho, u, p, s, sigma``.
* :class:`Sampler2D` -- the cell of the (moving) grid holding (x, y), found
  by its nodes; a tracer advances by ``dt * (u_x, u_y)`` of its cell; per
  gauge ``rho, u_x, u_y, p, sigma_xx, sigma_yy, sigma_xy``; NaN in void.

One :class:`GaugeRecorder` writes one CSV for all gauges (``gauges.csv``)::

    # title: ...
    # soilshock: 0.1.0
    # units: t [s], step [-], then per gauge NAME.x [m] (tracers only), NAME.rho [kg/m^3], ...
    # case: {"title": ..., the resolved case as one line of JSON}
    t,step,A.rho,A.u,A.p,A.s,A.sigma,B.x,B.rho,B.u,B.p,B.s,B.sigma

A row every ``output.gauge_every`` steps (step 0 included), appended and
flushed as the run goes (each row as it is written; the free space of the disk
is checked every ``FLUSH_INTERVAL`` seconds), so a killed run keeps its rows; a restart cuts the file
at the length the checkpoint recorded and appends, bit for bit.  Numbers are
written with ``repr`` (shortest round-trip form), so a value read back is
the float that was computed.  A gauge outside the domain (a free surface
moved past it) reads NaN.  The ``#`` lines hold nothing that changes during
a run (no date, no status), so the file of a restarted run is byte for byte
the file of the uninterrupted one.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np

__all__ = ["GAUGES_NAME", "GAUGE_QUANTITIES", "GAUGE2D_QUANTITIES", "FLUSH_INTERVAL", "Gauge", "GaugeRecorder",
           "Sampler1D", "Sampler2D", "gauge_columns", "gauge_name_problem", "locate_cell", "locate_cell_2d",
           "cell_values", "read_gauges_csv", "gauge_histories"]

GAUGES_NAME = "gauges.csv"

#: per-gauge quantities of a 1D run and their SI units (tracers add x [m] in front)
GAUGE_QUANTITIES = {"rho": "kg/m^3", "u": "m/s", "p": "Pa", "s": "Pa", "sigma": "Pa"}

#: per-gauge quantities of a 2D run and their SI units (tracers add x, y [m] in front)
GAUGE2D_QUANTITIES = {"rho": "kg/m^3", "u_x": "m/s", "u_y": "m/s", "p": "Pa", "sigma_xx": "Pa",
                      "sigma_yy": "Pa", "sigma_xy": "Pa"}

#: seconds of wall time between two checks of the free space while rows are appended
FLUSH_INTERVAL = 2.0


@dataclass(frozen=True)
class Gauge:
    """A gauge: its name, initial point (x, or (x, y) in 2D) and whether it follows the material."""

    name: str
    position: float
    lagrangian: bool = False
    y: float | None = None

    @classmethod
    def from_spec(cls, spec) -> "Gauge":
        """The gauge of an ``[[output.gauges]]`` entry (:class:`soilshock.io.case.GaugeSpec`)."""
        y = getattr(spec, "y", None)
        return cls(str(spec.name), float(spec.position), bool(spec.lagrangian), None if y is None else float(y))

    @property
    def point(self) -> tuple[float, ...]:
        return (self.position,) if self.y is None else (self.position, self.y)


def gauge_name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a gauge's CSV column prefix, or None if it can."""
    if any(c in name for c in ",\n\r\"") or name in ("t", "step"):
        return "cannot be a CSV column prefix (no commas, quotes or line breaks; not 't' or 'step')"
    return None


# --------------------------------------------------------------------------
# 1D
# --------------------------------------------------------------------------
def locate_cell(rf: np.ndarray, x: float) -> int:
    """Index of the cell [rf[i], rf[i+1]) holding x; the last cell holds the right end; -1 outside."""
    if not (rf[0] <= x <= rf[-1]):
        return -1
    i = int(np.searchsorted(rf, x, side="right")) - 1
    return min(i, rf.shape[0] - 2)


def _velocity_at(sim, x: float, i: int) -> float:
    """u at x, linear between the centres of cell i and its neighbour on x's side."""
    from ..riemann import state as Q

    rf, u = sim.rf, sim.W[:, Q.U]
    n = u.shape[0]
    c = 0.5 * (rf[i] + rf[i + 1])
    j = i + 1 if x > c else i - 1
    if j < 0 or j >= n:
        return float(u[i])
    cj = 0.5 * (rf[j] + rf[j + 1])
    w = (x - c) / (cj - c)
    return float(u[i] + w * (u[j] - u[i]))


def cell_values(sim, cells: Iterable[int]) -> dict[str, np.ndarray]:
    """rho, u, p, s, sigma (SI) of some cells of a 1D run (``-1``: NaN), without computing the whole profile."""
    from ..materials.eos import pressure
    from ..riemann import state as Q

    cells = list(cells)
    out = {q: np.full(len(cells), np.nan) for q in GAUGE_QUANTITIES}
    for k, i in enumerate(cells):
        if i < 0:
            continue
        w = sim.W[i]
        p = float(pressure(sim.materials[int(sim.mid[i])].params, float(w[Q.RHO]), float(w[Q.RHO_STAR])))
        s = float(w[Q.S])
        out["rho"][k], out["u"][k], out["p"][k], out["s"][k], out["sigma"][k] = w[Q.RHO], w[Q.U], p, s, s - p
    return out


class Sampler1D:
    """What a gauge of a 1D run reads, and how a tracer moves (see the module docstring)."""

    quantities = GAUGE_QUANTITIES
    coordinates = ("x",)

    def advect(self, sim, point: np.ndarray, dt: float) -> None:
        """Move a tracer (in place) over the step just taken, ``dt`` long."""
        x = point[0]
        i = locate_cell(sim.rf, x)
        if i >= 0:
            point[0] = x + dt * _velocity_at(sim, x, i)

    def values(self, sim, points: np.ndarray) -> list[list[float]]:
        """The quantities at each point (rows in the order of ``quantities``)."""
        vals = cell_values(sim, [locate_cell(sim.rf, p[0]) for p in points])
        return [[float(vals[q][k]) for q in GAUGE_QUANTITIES] for k in range(len(points))]


# --------------------------------------------------------------------------
# 2D
# --------------------------------------------------------------------------
def _inside_quad(xs, ys, x, y) -> bool:
    """Point (x, y) in the convex quadrilateral of nodes (xs, ys) taken counter-clockwise (edges included)."""
    for k in range(4):
        k1 = (k + 1) % 4
        if (xs[k1] - xs[k]) * (y - ys[k]) - (ys[k1] - ys[k]) * (x - xs[k]) < -1e-14 * (abs(x) + abs(y) + 1.0):
            return False
    return True


def locate_cell_2d(sim, x: float, y: float) -> tuple[int, int] | None:
    """The cell of the grid that holds (x, y): nearest centre, then the containing one among it and its
    neighbours; None outside the grid."""
    xc, yc = sim.centres()
    k = int(np.argmin((xc - x) ** 2 + (yc - y) ** 2))
    i0, j0 = np.unravel_index(k, xc.shape)
    nx, ny = xc.shape
    X, Y = sim.X, sim.Y
    for i in range(max(0, i0 - 1), min(nx, i0 + 2)):
        for j in range(max(0, j0 - 1), min(ny, j0 + 2)):
            xs = (X[i, j], X[i + 1, j], X[i + 1, j + 1], X[i, j + 1])
            ys = (Y[i, j], Y[i + 1, j], Y[i + 1, j + 1], Y[i, j + 1])
            if _inside_quad(xs, ys, x, y):
                return int(i), int(j)
    return None


class Sampler2D:
    """What a gauge of a 2D run reads, and how a tracer moves (see the module docstring)."""

    quantities = GAUGE2D_QUANTITIES
    coordinates = ("x", "y")

    def advect(self, sim, point: np.ndarray, dt: float) -> None:
        """Move a tracer (in place) with its cell's velocity over the step just taken, ``dt`` long."""
        from ..solver import godunov2d as G2

        if not dt > 0.0:
            return
        x, y = point[0], point[1]
        cell = locate_cell_2d(sim, x, y)
        if cell is not None and sim.mid[cell] >= 0:
            point[0] = x + dt * sim.W[cell][G2.UX]
            point[1] = y + dt * sim.W[cell][G2.UY]

    def values(self, sim, points: np.ndarray) -> list[list[float]]:
        """The quantities at each point (rows in the order of ``quantities``); NaN in void or outside."""
        from ..solver import godunov2d as G2

        out = []
        for x, y in points:
            cell = locate_cell_2d(sim, x, y)
            if cell is None or sim.mid[cell] < 0:
                out.append([float("nan")] * len(GAUGE2D_QUANTITIES))
                continue
            w = sim.W[cell]
            p = sim.aux[cell][G2.AUX_P]
            out.append([float(v) for v in (w[G2.RHO], w[G2.UX], w[G2.UY], p, w[G2.SXX] - p, w[G2.SYY] - p,
                                           w[G2.SXY])])
        return out


# --------------------------------------------------------------------------
# the recorder
# --------------------------------------------------------------------------
def gauge_columns(gauges: Iterable[Gauge], sampler=None) -> list[str]:
    """``t, step``, then per gauge its coordinates (tracers only) and the sampler's quantities."""
    sampler = Sampler1D() if sampler is None else sampler
    cols = ["t", "step"]
    for g in gauges:
        cols += ([f"{g.name}.{c}" for c in sampler.coordinates] if g.lagrangian else []) \
            + [f"{g.name}.{q}" for q in sampler.quantities]
    return cols


def units_line(sampler) -> str:
    """The units of the columns, as the CSV's ``# units:`` line says them."""
    coords = ", ".join(f"NAME.{c} [m]" for c in sampler.coordinates)
    quantities = ", ".join(f"NAME.{q} [{u}]" for q, u in sampler.quantities.items())
    return f"t [s], step [-], then per gauge {coords} (tracers only), {quantities}"


class GaugeRecorder:
    """Locates, advects and records the gauges of a run into one CSV file, appended as the run goes.

    Parameters
    ----------
    gauges
        The gauges (:meth:`Gauge.from_spec` of ``output.gauges``).
    path
        The CSV file (``gauges.csv`` in the output folder).
    every
        A row every this many steps (step 0 included); tracers move after every step.
    sampler
        :class:`Sampler1D` (default) or :class:`Sampler2D`.
    header
        ``#`` lines written above the column names of a new file (key: value).
    """

    def __init__(self, gauges: Iterable[Gauge], path: str | Path, every: int = 1, sampler=None,
                 header: Mapping[str, str] | None = None):
        self.gauges = list(gauges)
        for g in self.gauges:
            why = gauge_name_problem(g.name)
            if why:
                raise ValueError(f"output.gauges: the name {g.name!r} {why}")
        self.sampler = Sampler1D() if sampler is None else sampler
        self.path = Path(path)
        self.every = max(1, int(every))
        self.header = dict(header or {})
        self.positions = np.array([g.point for g in self.gauges], dtype=float).reshape(
            len(self.gauges), len(self.sampler.coordinates))
        self.tracers = [k for k, g in enumerate(self.gauges) if g.lagrangian]
        self.t_last = 0.0
        self.rows = 0
        self._file = None

    def __bool__(self) -> bool:
        return bool(self.gauges)

    @property
    def columns(self) -> list[str]:
        return gauge_columns(self.gauges, self.sampler)

    # ---- life cycle ----
    def start(self, sim) -> None:
        """A new file: the ``#`` lines, the column names and the row of the initial state."""
        if not self.gauges:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "w", encoding="utf-8", newline="")
        for key, value in self.header.items():  # one line each, whatever the value holds
            text = str(value).replace("\r", " ").replace("\n", " ")
            self._file.write(f"# {key}: {text}\n")
        self._file.write(",".join(self.columns) + "\n")
        self.t_last = float(sim.t)
        self.record(sim)
        self.flush()

    def resume(self, state: Mapping) -> None:
        """Continue a file from a checkpoint: rows written after it are cut off."""
        self.positions = np.array(state["positions"], dtype=float).reshape(self.positions.shape)
        self.t_last = float(state["t_last"])
        self.rows = int(state["rows"])
        if not self.gauges:
            return
        offset = int(state["offset"])
        size = self.path.stat().st_size if self.path.is_file() else -1
        if size < offset:
            raise ValueError(f"{self.path} is shorter ({size} bytes) than at the checkpoint ({offset} bytes): "
                             "cannot append to it")
        with open(self.path, "r+b") as f:
            f.truncate(offset)
        self._file = open(self.path, "a", encoding="utf-8", newline="")

    def state(self) -> dict:
        """Bookkeeping for a checkpoint (flushes the file)."""
        positions = [float(p[0]) for p in self.positions] if self.positions.shape[1] == 1 else \
            [[float(v) for v in p] for p in self.positions]
        return {"positions": positions, "t_last": self.t_last, "rows": self.rows, "offset": self.flush()}

    def pending(self) -> int:
        """About the bytes not flushed yet (what a flush will write)."""
        if self._file is None:
            return 0
        return 64 * 1024  # the text layer's buffer holds at most about this much

    def flush(self) -> int:
        """Flush to the OS; returns the file's length in bytes."""
        if self._file is None:
            return self.path.stat().st_size if self.gauges and self.path.is_file() else 0
        self._file.flush()
        return self._file.tell()

    def close(self) -> None:
        if self._file is not None:
            self._file.flush()
            try:
                os.fsync(self._file.fileno())
            except OSError:
                pass
            self._file.close()
            self._file = None

    # ---- every step ----
    def advect(self, sim) -> None:
        """Move the tracers over the step just taken (call after every step)."""
        dt = float(sim.t) - self.t_last
        self.t_last = float(sim.t)
        for k in self.tracers:
            self.sampler.advect(sim, self.positions[k], dt)

    def due(self, step: int) -> bool:
        return bool(self.gauges) and step % self.every == 0

    def record(self, sim) -> None:
        """Write one row for the current state."""
        values = self.sampler.values(sim, self.positions)
        row = [repr(float(sim.t)), str(int(sim.step))]
        for k, g in enumerate(self.gauges):
            if g.lagrangian:
                row += [repr(float(c)) for c in self.positions[k]]
            row += [repr(float(v)) for v in values[k]]
        self._file.write(",".join(row) + "\n")
        self.rows += 1


# --------------------------------------------------------------------------
# reading
# --------------------------------------------------------------------------
def read_gauges_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Every column of a gauges CSV by its header name (``t``, ``step``, ``NAME.QUANTITY``); ``#`` lines skipped."""
    path = Path(path)
    with open(path, encoding="utf-8") as f:
        lines = [line for line in f if not line.startswith("#")]
    if len(lines) > 1 and not lines[-1].endswith("\n"):
        lines = lines[:-1]  # a row cut short by a kill or a full disk
    header = lines[0].strip().split(",") if lines else []
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2, comments=None) if len(lines) > 1 else np.zeros((0, 0))
    if data.size == 0:
        data = np.zeros((0, len(header)))
    return {name: data[:, k] for k, name in enumerate(header)}


def gauge_histories(path: str | Path) -> tuple[np.ndarray, dict[str, dict[str, np.ndarray]]]:
    """``(t, {gauge name: {quantity: values}})`` from a gauges CSV."""
    cols = read_gauges_csv(path)
    out: dict[str, dict[str, np.ndarray]] = {}
    for name, values in cols.items():
        if name in ("t", "step"):
            continue
        gauge, _, q = name.rpartition(".")
        out.setdefault(gauge, {})[q] = values
    return cols["t"], out
