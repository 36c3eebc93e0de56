"""Gauges: histories at fixed points and along Lagrangian tracers, written as CSV.

A **fixed gauge** reads the cell that contains its position (the Godunov
state is constant in a cell: no interpolation that would smear a jump).  A
**tracer** (``lagrangian = true``) starts at its position and moves with the
material: after every step its position advances by ``dt * u``, with u
interpolated linearly between the cell centres around it; it then reads the
cell that contains it, like a fixed gauge.

One CSV for all gauges (``gauges.csv`` beside ``results.h5``)::

    t,step,A.rho,A.u,A.p,A.s,A.sigma,B.x,B.rho,B.u,B.p,B.s,B.sigma
    ^ SI: s, -, then kg/m^3, m/s, Pa, Pa, Pa; tracers (B) also their position x [m]

A row every ``output.gauge_every`` steps (step 0 included); numbers are
written with ``repr`` (shortest round-trip form), so a value read back is
the float that was computed, bit for bit.  A gauge outside the domain (a
free surface moved past it) reads NaN.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np

__all__ = ["GAUGES_NAME", "GAUGE_QUANTITIES", "Gauge", "GaugeRecorder", "gauge_columns", "locate_cell",
           "cell_values", "read_gauges_csv", "gauge_histories"]

GAUGES_NAME = "gauges.csv"

#: per-gauge quantities and their SI units (tracers add x [m] in front)
GAUGE_QUANTITIES = {"rho": "kg/m^3", "u": "m/s", "p": "Pa", "s": "Pa", "sigma": "Pa"}


@dataclass(frozen=True)
class Gauge:
    name: str
    position: float
    lagrangian: bool = False

    @classmethod
    def from_spec(cls, spec) -> "Gauge":
        return cls(str(spec.name), float(spec.position), bool(spec.lagrangian))


def gauge_columns(gauges: Iterable[Gauge]) -> list[str]:
    cols = ["t", "step"]
    for g in gauges:
        cols += ([f"{g.name}.x"] if g.lagrangian else []) + [f"{g.name}.{q}" for q in GAUGE_QUANTITIES]
    return cols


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
    """rho, u, p, s, sigma (SI) of some cells (``-1``: NaN), without computing the whole profile."""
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


class GaugeRecorder:
    """Locates, advects and records the gauges of a run into one CSV file."""

    def __init__(self, gauges: Iterable[Gauge], path: str | Path, every: int = 1):
        self.gauges = list(gauges)
        for g in self.gauges:
            if any(c in g.name for c in ",\n\r\"") or g.name in ("t", "step"):
                raise ValueError(f"output.gauges: the name {g.name!r} cannot be a CSV column prefix "
                                 "(no commas, quotes or line breaks; not 't' or 'step')")
        self.path = Path(path)
        self.every = max(1, int(every))
        self.positions = np.array([g.position for g in self.gauges], dtype=float)
        self.tracers = [k for k, g in enumerate(self.gauges) if g.lagrangian]
        self.t_last = 0.0
        self.rows = 0
        self._file = None

    def __bool__(self) -> bool:
        return bool(self.gauges)

    # ---- life cycle ----
    def start(self, sim) -> None:
        """A new file: the header and the row of the initial state."""
        if not self.gauges:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "w", encoding="ascii", newline="")
        self._file.write(",".join(gauge_columns(self.gauges)) + "\n")
        self.t_last = float(sim.t)
        self.record(sim)
        self.flush()

    def resume(self, state: Mapping) -> None:
        """Continue a file from a checkpoint: rows written after it are cut off."""
        self.positions = np.array(state["positions"], dtype=float)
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
        self._file = open(self.path, "a", encoding="ascii", newline="")

    def state(self) -> dict:
        """Bookkeeping for a checkpoint (flushes the file)."""
        return {"positions": [float(x) for x in self.positions], "t_last": self.t_last, "rows": self.rows,
                "offset": self.flush()}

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
            x = self.positions[k]
            i = locate_cell(sim.rf, x)
            if i >= 0:
                self.positions[k] = x + dt * _velocity_at(sim, x, i)

    def due(self, step: int) -> bool:
        return bool(self.gauges) and step % self.every == 0

    def record(self, sim) -> None:
        """Write one row for the current state."""
        cells = [locate_cell(sim.rf, x) for x in self.positions]
        vals = cell_values(sim, cells)
        row = [repr(float(sim.t)), str(int(sim.step))]
        for k, g in enumerate(self.gauges):
            if g.lagrangian:
                row.append(repr(float(self.positions[k])))
            row += [repr(float(vals[q][k])) for q in GAUGE_QUANTITIES]
        self._file.write(",".join(row) + "\n")
        self.rows += 1


# --------------------------------------------------------------------------
# reading
# --------------------------------------------------------------------------
def read_gauges_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Every column of a gauges CSV by its header name (``t``, ``step``, ``NAME.QUANTITY``)."""
    path = Path(path)
    with open(path, encoding="ascii") as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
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
