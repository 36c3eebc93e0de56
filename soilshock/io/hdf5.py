"""The results file of a run: one self-describing HDF5 file, written as the run goes.

Layout (``docs/outputs.md`` has the full table)::

    /                       attrs: format, format_version, soilshock_version, title, scheme,
                            predictor, geometry, cells, cfl, motion, end_time, created (start
                            date), status, message, restarts, ...
    /case                   the resolved case as JSON (load_case(json.loads(...)) re-creates it)
    /snapshots              attrs: planned_times [s]
    /snapshots/0000 ...     attrs: time, requested_time, step, index
        x rho u p s sigma   cell-centre profile (the columns of ``soilshock export``)
        rf wf               face positions and velocities (N + 1)
        W                   cell states (N x 6, columns rho,u,v,s,tau,rho_star)
        stt cons mid        hoop deviator, conserved quantities (N x 5), material index
    /reference/exact        the exact solution at the cell centres at the end (Riemann problems)
    /gauges                 attrs: csv (file name beside this one), names, positions, lagrangian, every

Every dataset carries a ``units`` attribute (a unit string; one per column,
comma-separated, for 2D arrays) and a ``description``.

The file is opened, written and closed for each snapshot (no SWMR, no file
left open during the steps), so a run that dies keeps every snapshot written
before it readable.
"""

from __future__ import annotations

import datetime as _dt
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

import h5py
import numpy as np

from .profiles import PROFILE_COLUMNS

__all__ = ["RESULTS_NAME", "FORMAT", "FORMAT_VERSION", "STATE_COLUMNS", "resolved_case", "case_json",
           "ResultsWriter", "Snapshot", "results_path", "read_meta", "read_case_dict", "snapshot_index",
           "read_snapshot", "nearest_snapshot", "read_reference", "now_iso", "read_identity"]

RESULTS_NAME = "results.h5"
FORMAT = "soilshock-results"
FORMAT_VERSION = 1

#: columns of a cell state W (riemann/state.py) and their units
STATE_COLUMNS = {"rho": "kg/m^3", "u": "m/s", "v": "m/s", "s": "Pa", "tau": "Pa", "rho_star": "kg/m^3"}

PROFILE_DESCRIPTIONS = {
    "x": "cell centre", "rho": "density", "u": "normal (radial) velocity", "p": "pressure",
    "s": "normal stress deviator s_rr", "sigma": "normal stress sigma_rr = s - p (compression < 0)",
}

_GEOMETRY_NU = {"planar": 0, "cylindrical": 1, "spherical": 2}


def now_iso() -> str:
    return _dt.datetime.now(_dt.timezone.utc).astimezone().isoformat(timespec="seconds")


# --------------------------------------------------------------------------
# the resolved case
# --------------------------------------------------------------------------
def resolved_case(case) -> dict[str, Any]:
    """The resolved case as a plain dict, every section included.

    :func:`soilshock.io.case.case_to_dict` plus the run sections ([solver],
    [boundaries], [output]) if it does not give them; ``load_case`` of the
    result gives an equal case.
    """
    from .case import case_to_dict

    out = case_to_dict(case)
    for name in ("riemann", "solver", "boundaries", "output"):
        section = getattr(case, name, None)
        if name not in out and section is not None:
            out[name] = section.model_dump(mode="json")
    return out


def case_json(case) -> str:
    return json.dumps(resolved_case(case), indent=1)


# --------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------
def _mass_unit(geometry: str) -> str:
    nu = _GEOMETRY_NU.get(geometry, 0)
    return {0: "kg/m^2", 1: "kg/m", 2: "kg"}[nu]


def _array_specs(geometry: str) -> dict[str, tuple[str, str]]:
    """Simulation array name -> (units, description)."""
    m = _mass_unit(geometry)
    per = {"planar": "per unit area", "cylindrical": "per unit length and radian",
           "spherical": "per steradian"}.get(geometry, "")
    return {
        "rf": ("m", "face positions (N + 1)"),
        "wf": ("m/s", "face velocities of the last step (N + 1)"),
        "W": (", ".join(STATE_COLUMNS.values()), "cell states, columns " + ",".join(STATE_COLUMNS)),
        "stt": ("Pa", "hoop stress deviator s_thth"),
        "cons": (f"{m}, {m}*m/s, {m}*Pa, {m}*Pa, {m}*kg/m^3",
                 f"conserved quantities of each cell {per}: M, M u, M s_rr, M s_thth, M rho*"),
        "mid": ("1", "material index of each cell (order of the 'materials' attribute)"),
        "un": ("m/s", "node velocities (N + 1) of a Lagrangian staggered grid (cross scheme)"),
        "mass": (m, f"cell masses {per} (cross scheme)"),
    }


def _put(group: h5py.Group, name: str, data, units: str, description: str, **attrs) -> h5py.Dataset:
    ds = group.create_dataset(name, data=data)
    ds.attrs["units"] = units
    ds.attrs["description"] = description
    for k, v in attrs.items():
        ds.attrs[k] = v
    return ds


def _attr(v: Any) -> Any:
    if v is None:
        return "none"
    if isinstance(v, (list, tuple)) and v and all(isinstance(x, str) for x in v):
        return np.array(v, dtype=h5py.string_dtype())
    return v


class ResultsWriter:
    """Writes ``results.h5`` piece by piece; the file is closed between writes."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    def create(self, *, case_text: str, meta: Mapping[str, Any], planned_times: Iterable[float],
               gauges: Mapping[str, Any] | None = None) -> None:
        """A new file (an existing one is replaced) with the run's description."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with h5py.File(self.path, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["format_version"] = FORMAT_VERSION
            for k, v in meta.items():
                f.attrs[k] = _attr(v)
            f.attrs["status"] = "running"
            f.attrs["message"] = ""
            f.attrs["restarts"] = 0
            ds = f.create_dataset("case", data=case_text, dtype=h5py.string_dtype())
            ds.attrs["format"] = "json"
            ds.attrs["description"] = ("the resolved case (SI numbers, presets expanded): "
                                       "soilshock.io.case.load_case(json.loads(text)) re-creates it")
            snaps = f.create_group("snapshots")
            snaps.attrs["planned_times"] = np.asarray(list(planned_times), dtype=float)
            snaps.attrs["planned_times_units"] = "s"
            if gauges is not None:
                g = f.create_group("gauges")
                for k, v in gauges.items():
                    g.attrs[k] = _attr(v)

    def write_snapshot(self, sim, *, index: int, requested_time: float, profile: Mapping[str, np.ndarray],
                       geometry: str) -> str:
        """Store the current state of ``sim`` as snapshot ``index``; returns the group name."""
        name = f"snapshots/{index:04d}"
        with h5py.File(self.path, "a") as f:
            if name in f:
                del f[name]
            try:
                self._snapshot(f, name, sim, index, requested_time, profile, geometry)
            except BaseException:
                try:  # a snapshot cut short (a full disk, an interrupt) is not left behind
                    if name in f:
                        del f[name]
                except Exception:
                    pass
                raise
        return name

    def _snapshot(self, f, name, sim, index, requested_time, profile, geometry) -> None:
        g = f.create_group(name)
        g.attrs["time"] = float(sim.t)
        g.attrs["time_units"] = "s"
        g.attrs["requested_time"] = float(requested_time)
        g.attrs["step"] = int(sim.step)
        g.attrs["index"] = int(index)
        g.attrs["written"] = now_iso()
        for col, unit in PROFILE_COLUMNS.items():
            _put(g, col, np.asarray(profile[col], dtype=float), unit, PROFILE_DESCRIPTIONS[col])
        for arr, (unit, desc) in _array_specs(geometry).items():
            src = "u" if arr == "un" else arr
            value = getattr(sim, src, None)
            if arr == "un" and not (isinstance(value, np.ndarray) and value.shape == (sim.cells + 1,)):
                value = None
            if isinstance(value, np.ndarray):
                extra = {"columns": ",".join(STATE_COLUMNS)} if arr == "W" else {}
                if arr == "cons":
                    extra = {"columns": "M,Mu,Ms_rr,Ms_thth,Mrho_star"}
                _put(g, arr, value, unit, desc, **extra)

    def write_reference(self, name: str, profile: Mapping[str, np.ndarray], *, time: float,
                        attrs: Mapping[str, Any] = ()) -> None:
        """A reference solution at the cell centres (``/reference/NAME``)."""
        with h5py.File(self.path, "a") as f:
            key = f"reference/{name}"
            if key in f:
                del f[key]
            g = f.create_group(key)
            g.attrs["time"] = float(time)
            for k, v in dict(attrs).items():
                g.attrs[k] = _attr(v)
            for col, unit in PROFILE_COLUMNS.items():
                _put(g, col, np.asarray(profile[col], dtype=float), unit, PROFILE_DESCRIPTIONS[col])

    def set_attrs(self, **attrs) -> None:
        with h5py.File(self.path, "a") as f:
            for k, v in attrs.items():
                f.attrs[k] = _attr(v)

    def drop_attrs(self, prefix: str) -> None:
        """Delete the root attributes whose name starts with ``prefix``."""
        with h5py.File(self.path, "a") as f:
            for k in [k for k in f.attrs if k.startswith(prefix)]:
                del f.attrs[k]

    def keep_snapshots(self, keep: Iterable[int]) -> list[str]:
        """Delete the snapshots whose index is not in ``keep`` (those written after a checkpoint)."""
        keep = set(int(k) for k in keep)
        dropped = []
        with h5py.File(self.path, "a") as f:
            for name in list(f["snapshots"]):
                if int(f["snapshots"][name].attrs["index"]) not in keep:
                    del f["snapshots"][name]
                    dropped.append(name)
            if "reference" in f:
                del f["reference"]
        return dropped


# --------------------------------------------------------------------------
# reading
# --------------------------------------------------------------------------
@dataclass
class Snapshot:
    """One stored snapshot: its profile columns (SI) and the raw arrays."""

    name: str
    time: float
    step: int
    profile: dict[str, np.ndarray]
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    attrs: dict[str, Any] = field(default_factory=dict)


def results_path(out: str | Path) -> Path:
    """``out`` is an output folder (its results.h5) or the .h5 file itself."""
    p = Path(out)
    if p.is_dir():
        p = p / RESULTS_NAME
    if not p.is_file():
        raise FileNotFoundError(f"no results file at {p}" + ("" if p.suffix else f" (nor {p}/{RESULTS_NAME})"))
    return p


def _plain(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray):
        if v.dtype.kind in "OS":
            return [x.decode() if isinstance(x, bytes) else x for x in v.tolist()]
        return v
    if isinstance(v, np.generic):
        return v.item()
    return v


def read_meta(path: str | Path) -> dict[str, Any]:
    """Root attributes of a results file (plain Python values)."""
    with h5py.File(results_path(path), "r") as f:
        return {k: _plain(v) for k, v in f.attrs.items()}


def read_case_dict(path: str | Path) -> dict[str, Any]:
    """The resolved case stored in a results file (``load_case`` re-creates it)."""
    with h5py.File(results_path(path), "r") as f:
        text = f["case"][()]
    return json.loads(text.decode() if isinstance(text, bytes) else text)


def read_identity(path: str | Path) -> tuple[str, str, int]:
    """``(run_id, case text, number of snapshots)`` of a results file (run_id "" if it has none)."""
    with h5py.File(results_path(path), "r") as f:
        run_id = _plain(f.attrs.get("run_id", ""))
        text = f["case"][()]
        n = len(f["snapshots"]) if "snapshots" in f else 0
    return str(run_id or ""), text.decode() if isinstance(text, bytes) else str(text), n


def _whole(g) -> bool:
    """A snapshot group with its attributes and profile columns (one cut short by a failed write is not)."""
    try:
        return "time" in g.attrs and "step" in g.attrs and all(c in g for c in PROFILE_COLUMNS)
    except Exception:
        return False


def snapshot_index(path: str | Path) -> list[tuple[str, float, int]]:
    """``(group name, time, step)`` of every stored snapshot, in time order (a snapshot a failed write left
    incomplete is skipped)."""
    with h5py.File(results_path(path), "r") as f:
        out = [(f"snapshots/{n}", float(g.attrs["time"]), int(g.attrs["step"])) for n, g in f["snapshots"].items()
               if _whole(g)]
    return sorted(out, key=lambda r: r[1])


def read_snapshot(path: str | Path, name: str) -> Snapshot:
    """Snapshot ``name`` (``snapshots/0003`` or ``0003``)."""
    key = name if name.startswith("snapshots/") else f"snapshots/{name}"
    with h5py.File(results_path(path), "r") as f:
        g = f[key]
        prof = {c: np.array(g[c]) for c in PROFILE_COLUMNS}
        arrays = {k: np.array(g[k]) for k in g if k not in PROFILE_COLUMNS}
        attrs = {k: _plain(v) for k, v in g.attrs.items()}
    return Snapshot(key, float(attrs["time"]), int(attrs["step"]), prof, arrays, attrs)


def nearest_snapshot(path: str | Path, time: float | None = None) -> Snapshot:
    """The snapshot nearest to ``time`` (the last one if time is None)."""
    index = snapshot_index(path)
    if not index:
        raise ValueError(f"{results_path(path)} holds no snapshots")
    if time is None:
        return read_snapshot(path, index[-1][0])
    k = int(np.argmin([abs(t - time) for _, t, _ in index]))
    return read_snapshot(path, index[k][0])


def read_reference(path: str | Path, name: str = "exact") -> dict[str, np.ndarray] | None:
    """The reference profile ``/reference/NAME`` if the file has one."""
    with h5py.File(results_path(path), "r") as f:
        key = f"reference/{name}"
        if key not in f:
            return None
        return {c: np.array(f[key][c]) for c in PROFILE_COLUMNS}
