"""The output folder of any run as xarray objects, and as one netCDF file.

:func:`open_run` reads what a run wrote (``docs/outputs.md``) into an
:class:`xarray.DataTree` whose nodes are datasets with units and descriptions
in their attributes (``units``, ``long_name``, ``description``)::

    /                 attributes: the run's metadata, the resolved case (JSON) as ``case``
    /snapshots        1D runs: (time, cell) and (time, face), x and rf as coordinates
    /reference        1D Riemann runs: the exact solution at the cell centres at the end (cell)
    /fields           2D runs: (time, i, j) cells, (time, i_node, j_node) nodes; centres x, y
    /history          2D runs: forces.csv or history.csv, (time,) one variable per column
    /gauges           gauges.csv: (gauge, time) one variable per quantity

Only the files are read (h5py and csv), never the simulation, so a folder
of a failed or interrupted run opens as far as it was written.  A gauges
CSV with or without leading ``#`` comment lines reads the same; its comments
go into the attributes.  :func:`write_netcdf` writes the tree with h5netcdf
(one netCDF-4 group per node) and ``open_run`` of that file gives it back.
"""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path
from typing import Any, Iterable

import numpy as np

__all__ = ["open_run", "read_snapshots", "read_fields2d", "read_history_csv", "read_gauges",
           "write_netcdf", "RunFolderError", "FIELDS_PATTERN"]

#: file names of a run's outputs (docs/outputs.md)
RESULTS_NAME = "results.h5"
GAUGES_NAME = "gauges.csv"
HISTORY_NAMES = ("forces.csv", "history.csv")
FIELDS_PATTERN = "fields_[0-9][0-9][0-9][0-9].h5"

#: quantities of a 1D gauge: units, description
GAUGE_1D = {"rho": ("kg/m^3", "density"), "u": ("m/s", "normal (radial) velocity"),
            "p": ("Pa", "pressure"), "s": ("Pa", "normal stress deviator s_rr"),
            "sigma": ("Pa", "normal stress sigma_rr = s - p (compression < 0)")}
#: quantities of a 2D gauge
GAUGE_2D = {"rho": ("kg/m^3", "density"), "u_x": ("m/s", "velocity along x"),
            "u_y": ("m/s", "velocity along y"), "p": ("Pa", "pressure"),
            "sigma_xx": ("Pa", "stress sigma_xx (tension positive)"), "sigma_yy": ("Pa", "stress sigma_yy"),
            "sigma_xy": ("Pa", "shear stress sigma_xy")}
#: short names of the 1D quantities for plot labels (long_name); the description says more
SHORT_NAMES = {"x": "x", "rho": "density", "u": "velocity u", "p": "pressure", "s": "deviator s_rr",
               "sigma": "stress sigma_rr", "stt": "deviator s_thth", "rf": "face position",
               "wf": "face velocity", "mid": "material index", "v": "tangential velocity",
               "tau": "shear stress", "rho_star": "compaction memory rho*", "cons": "conserved quantities",
               "un": "node velocity", "mass": "cell mass"}
#: columns of the W array of a 1D snapshot that are not already profile columns
_W_EXTRA = {"v": 2, "tau": 4, "rho_star": 5}
_PROFILE = ("rho", "u", "p", "s", "sigma")


class RunFolderError(FileNotFoundError):
    """The path is not a run's output folder, nor a file of one."""


# --------------------------------------------------------------------------
# small helpers
# --------------------------------------------------------------------------
def _plain(v: Any) -> Any:
    """An HDF5 attribute value as a netCDF-safe one (str, int, float, numeric arrays).

    A list of strings (the material names) becomes one comma-separated string: netCDF gives a
    one-element string array back as a plain string, so a list would not survive the round trip.
    """
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray):
        if v.dtype.kind in "OSU":
            return ",".join(x.decode() if isinstance(x, bytes) else str(x) for x in v.tolist())
        if v.dtype.kind == "b":
            return v.astype(np.int8)
        return v
    if isinstance(v, (bool, np.bool_)):
        return int(v)
    if isinstance(v, np.generic):
        return v.item()
    return v


def _attrs(attrs: Any, skip: Iterable[str] = ()) -> dict[str, Any]:
    skip = set(skip)
    return {k: _plain(v) for k, v in attrs.items() if k not in skip}


def _var_attrs(units: str, description: str, long_name: str | None = None) -> dict[str, str]:
    return {"units": units, "long_name": long_name or description, "description": description}


def _name(text: str) -> str:
    """``contact force [N]`` -> ``contact_force``; ``section [m from the rod's end]`` -> ``section``."""
    base = text.split("[")[0].strip()
    return re.sub(r"[^A-Za-z0-9_]+", "_", base).strip("_") or "column"


def _unit_of(text: str) -> str:
    m = re.search(r"\[([^\]]*)\]", text)
    return m.group(1).strip() if m else ""


def _comment_header(path: Path) -> tuple[dict[str, str], list[str]]:
    """``# key: value`` lines at the top of a CSV (as a dict) and the remaining lines."""
    header: dict[str, str] = {}
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    k = 0
    while k < len(lines) and lines[k].startswith("#"):
        key, sep, value = lines[k][1:].partition(":")
        if sep:
            header[key.strip()] = value.strip()
        k += 1
    return header, lines[k:]


def _header_attrs(header: dict[str, str]) -> dict[str, str]:
    """The comment lines as attributes: keys made netCDF-safe (units in the key dropped)."""
    out = {}
    for key, value in header.items():
        name = _name(key)
        if name == "soilshock":
            name = "soilshock_version"
        out[name] = value
    return out


def _case_text(case: Any) -> str:
    """The resolved case as JSON text (from a JSON string or a dict)."""
    if isinstance(case, bytes):
        case = case.decode()
    if isinstance(case, str):
        return json.dumps(json.loads(case), indent=1)
    return json.dumps(case, indent=1)


def _xr():
    import xarray as xr

    return xr


# --------------------------------------------------------------------------
# 1D: results.h5
# --------------------------------------------------------------------------
def read_snapshots(results: str | Path):
    """The snapshots of a 1D ``results.h5`` as one dataset, and the root attributes and exact reference.

    Returns
    -------
    (snapshots, reference, attrs)
        ``snapshots``: an :class:`xarray.Dataset` with dimensions ``time``, ``cell``, ``face``
        (and ``conserved`` for ``cons``); coordinates ``time`` [s], ``step``, ``requested_time``,
        ``x`` (time, cell) and ``rf`` (time, face); every dataset of the snapshot groups (the
        extra columns of ``W`` as ``v``, ``tau``, ``rho_star``).  ``reference``: the exact
        solution of a Riemann run at the cell centres (``cell``), or None.  ``attrs``: the root
        attributes with the resolved case as ``case`` (JSON text).
    """
    import h5py

    xr = _xr()
    path = Path(results)
    with h5py.File(path, "r") as f:
        attrs = _attrs(f.attrs)
        if "case" in f:
            attrs["case"] = _case_text(f["case"][()])
        groups = sorted(f["snapshots"].values(), key=lambda g: float(g.attrs["time"])) if "snapshots" in f else []
        times = np.array([float(g.attrs["time"]) for g in groups])
        data: dict[str, Any] = {}
        coords: dict[str, Any] = {
            "time": ("time", times, _var_attrs("s", "time of the snapshot")),
            "step": ("time", np.array([int(g.attrs["step"]) for g in groups], dtype=np.int64),
                     _var_attrs("1", "step number of the snapshot")),
            "requested_time": ("time", np.array([float(g.attrs.get("requested_time", np.nan)) for g in groups]),
                               _var_attrs("s", "snapshot time asked for (output.times / output.snapshots)")),
        }
        if groups:
            names = list(groups[0].keys())
            for name in names:
                stack = np.stack([np.asarray(g[name][()]) for g in groups])
                a = groups[0][name].attrs
                units, desc = str(_plain(a.get("units", ""))), str(_plain(a.get("description", name)))
                if name == "W":
                    units_w = [u.strip() for u in units.split(",")]
                    for col, k in _W_EXTRA.items():
                        if k < stack.shape[2]:
                            data[col] = (("time", "cell"), stack[:, :, k],
                                         _var_attrs(units_w[k] if k < len(units_w) else "",
                                                    {"v": "tangential velocity", "tau": "shear stress",
                                                     "rho_star": "compaction memory rho*, the largest density "
                                                                 "reached"}[col], SHORT_NAMES[col]))
                    continue
                if stack.ndim == 3:  # cons: (time, cell, conserved)
                    cols = str(_plain(a.get("columns", ""))).split(",")
                    coords.setdefault("conserved", ("conserved", cols))
                    data[name] = (("time", "cell", "conserved"), stack, _var_attrs(units, desc, SHORT_NAMES.get(name)))
                    continue
                n = stack.shape[1]
                dim = "face" if n == groups[0]["x"].shape[0] + 1 else "cell"
                entry = ((("time", dim)), stack, _var_attrs(units, desc, SHORT_NAMES.get(name)))
                if name in ("x", "rf"):
                    coords[name] = entry
                else:
                    data[name] = entry
        reference = None
        if "reference/exact" in f:
            g = f["reference/exact"]
            ref_vars = {k: ("cell", np.asarray(g[k][()]),
                            _var_attrs(str(_plain(g[k].attrs.get("units", ""))),
                                       f"exact solution: {_plain(g[k].attrs.get('description', k))}",
                                       f"exact {SHORT_NAMES.get(k, k)}"))
                        for k in g if k != "x"}
            reference = xr.Dataset(ref_vars, coords={"x": ("cell", np.asarray(g["x"][()]),
                                                          _var_attrs("m", "cell centre", "x"))},
                                   attrs=_attrs(g.attrs))
    ds = xr.Dataset(data, coords=coords, attrs=_child_attrs(attrs, "snapshots of the 1D run (results.h5)"))
    if reference is not None:
        reference.attrs = {**_child_attrs(attrs, "exact solution at the end (results.h5 /reference/exact)"),
                           **reference.attrs}
    return ds, reference, attrs


def _child_attrs(root: dict[str, Any], what: str) -> dict[str, Any]:
    """Attributes every node carries, so that a dataset taken out of the tree still says what it is."""
    out = {"what": what}
    for key in ("title", "problem", "soilshock_version", "case"):
        if key in root:
            out[key] = root[key]
    return out


# --------------------------------------------------------------------------
# 2D: fields_NNNN.h5
# --------------------------------------------------------------------------
def read_fields2d(files: Iterable[str | Path]):
    """2D fields snapshots (``fields_NNNN.h5``, in time order) as one dataset, and their attributes.

    Returns
    -------
    (fields, attrs)
        ``fields``: dimensions ``time``, ``i``, ``j`` (cells) and ``i_node``, ``j_node``
        (nodes); node coordinates ``x_node``, ``y_node`` (time, i_node, j_node) and cell centres
        ``x``, ``y`` (time, i, j; the mean of the four nodes); coordinate ``step`` (time); one
        variable per cell field (``density``, ``pressure``, ``velocity_x`` ...; ``material`` the
        index into the attribute ``materials``, -1 for void).  ``attrs``: those of the first file
        (the resolved case as ``case``).
    """
    import h5py

    xr = _xr()
    files = [Path(p) for p in files]
    attrs: dict[str, Any] = {}
    times, steps, nodes_x, nodes_y = [], [], [], []
    cells: dict[str, list[np.ndarray]] = {}
    meta: dict[str, tuple[str, str]] = {}
    for k, path in enumerate(files):
        with h5py.File(path, "r") as h:
            if k == 0:
                attrs = _attrs(h.attrs, skip=("time", "time_unit", "step", "snapshot"))
                if "case" in attrs:
                    attrs["case"] = _case_text(attrs["case"])
            times.append(float(h.attrs["time"]))
            steps.append(int(h.attrs["step"]))
            nodes_x.append(np.asarray(h["nodes/x"][()]))
            nodes_y.append(np.asarray(h["nodes/y"][()]))
            for name, d in h["cells"].items():
                cells.setdefault(name, []).append(np.asarray(d[()]))
                if name not in meta:
                    meta[name] = (str(_plain(d.attrs.get("unit", d.attrs.get("units", "")))) or "1",
                                  str(_plain(d.attrs.get("description", name))))
    X, Y = np.stack(nodes_x), np.stack(nodes_y)
    xc = 0.25 * (X[:, :-1, :-1] + X[:, 1:, :-1] + X[:, 1:, 1:] + X[:, :-1, 1:])
    yc = 0.25 * (Y[:, :-1, :-1] + Y[:, 1:, :-1] + Y[:, 1:, 1:] + Y[:, :-1, 1:])
    axis = attrs.get("geometry") == "axisymmetric"
    coords = {
        "time": ("time", np.array(times), _var_attrs("s", "time of the fields snapshot")),
        "step": ("time", np.array(steps, dtype=np.int64), _var_attrs("1", "step number of the snapshot")),
        "x_node": (("time", "i_node", "j_node"), X, _var_attrs("m", "node x" + (" (the axis)" if axis else ""))),
        "y_node": (("time", "i_node", "j_node"), Y, _var_attrs("m", "node y" + (" (the radius)" if axis else ""))),
        "x": (("time", "i", "j"), xc, _var_attrs("m", "cell centre x (mean of its four nodes)")),
        "y": (("time", "i", "j"), yc, _var_attrs("m", "cell centre y (mean of its four nodes)")),
    }
    data = {name: (("time", "i", "j"), np.stack(arrs), _var_attrs(*meta[name])) for name, arrs in cells.items()}
    ds = xr.Dataset(data, coords=coords, attrs=_child_attrs(attrs, "2D fields snapshots (fields_NNNN.h5)"))
    for key in ("geometry", "materials"):
        if key in attrs:
            ds.attrs[key] = attrs[key]
    return ds, attrs


# --------------------------------------------------------------------------
# CSV files
# --------------------------------------------------------------------------
def read_history_csv(path: str | Path):
    """A 2D run's history CSV (``forces.csv``, ``history.csv``) as a dataset over ``time``.

    One variable per column, named from its header (``contact force [N]`` ->
    ``contact_force``, units ``N``); the ``#`` lines become attributes
    (``case`` the resolved case, ``status`` ...).
    """
    xr = _xr()
    path = Path(path)
    header, lines = _comment_header(path)
    rows = list(csv.reader(lines))
    if not rows:
        raise ValueError(f"{path}: no header row")
    names = rows[0]
    values = np.array([[float(v) for v in r] for r in rows[1:] if r], dtype=float).reshape(-1, len(names))
    attrs = _header_attrs(header)
    if "case" in attrs:
        attrs["case"] = _case_text(attrs["case"])
    attrs["what"] = f"history of the 2D run ({path.name})"
    tcol = next((k for k, n in enumerate(names) if _name(n) == "t"), 0)
    data = {}
    for k, col in enumerate(names):
        if k == tcol:
            continue
        data[_name(col)] = ("time", values[:, k], _var_attrs(_unit_of(col), col.split("[")[0].strip()))
    coords = {"time": ("time", values[:, tcol], _var_attrs(_unit_of(names[tcol]) or "s", "time"))}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _gauge_specs(case: dict | None) -> dict[str, dict]:
    if not case:
        return {}
    return {str(g["name"]): g for g in case.get("output", {}).get("gauges", [])}


def read_gauges(path: str | Path, case: dict | str | None = None):
    """A gauges CSV (1D or 2D; with or without leading ``#`` lines) as a dataset over (gauge, time).

    Parameters
    ----------
    path
        The CSV: columns ``t``, ``step``, then ``NAME.QUANTITY`` per gauge.
    case
        The resolved case (dict or JSON) of the run, for the positions of the fixed gauges; if
        None, the ``case`` comment line of the CSV when it has one.

    Returns
    -------
    xarray.Dataset
        Dimensions ``gauge`` and ``time``; coordinates ``gauge`` (names), ``step`` (time),
        ``lagrangian`` (gauge), the initial positions ``position`` (1D) or ``position_x``,
        ``position_y`` (2D); one variable per quantity (``rho``, ``u``, ``p``, ``s``, ``sigma`` in
        1D; ``rho``, ``u_x``, ``u_y``, ``p``, ``sigma_xx``, ``sigma_yy``, ``sigma_xy`` in 2D) and
        the gauge's position over time, ``x`` (and ``y`` in 2D): a tracer's as it moved, a fixed
        gauge's where it stands.
    """
    xr = _xr()
    path = Path(path)
    header, lines = _comment_header(path)
    lines = [ln for ln in lines if ln.strip()]
    if not lines:
        raise ValueError(f"{path}: no header row")
    names = lines[0].strip().split(",")
    values = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]], dtype=float).reshape(-1, len(names))
    cols = {n: values[:, k] for k, n in enumerate(names)}
    if "t" not in cols:
        raise ValueError(f"{path}: no column 't' (columns: {', '.join(names[:6])} ...)")
    gauges: list[str] = []
    for n in names:
        g, dot, _ = n.rpartition(".")
        if dot and g not in gauges:
            gauges.append(g)
    two_d = any(n.endswith(".u_x") for n in names)
    table = GAUGE_2D if two_d else GAUGE_1D
    attrs = _header_attrs(header)
    if case is None and "case" in attrs:
        case = attrs["case"]
    if isinstance(case, (str, bytes)):
        case = json.loads(case)
    if case is not None:
        attrs["case"] = _case_text(case)
    specs = _gauge_specs(case)
    nt = values.shape[0]
    data: dict[str, Any] = {}
    for q, (units, desc) in table.items():
        arr = np.full((len(gauges), nt), np.nan)
        for k, g in enumerate(gauges):
            if f"{g}.{q}" in cols:
                arr[k] = cols[f"{g}.{q}"]
        data[q] = (("gauge", "time"), arr, _var_attrs(units, desc, SHORT_NAMES.get(q, q.replace("_", " "))))
    lag = np.array([f"{g}.x" in cols for g in gauges], dtype=bool)
    axes = ("x", "y") if two_d else ("x",)
    pos0 = {}
    for a in axes:
        arr = np.full((len(gauges), nt), np.nan)
        start = np.full(len(gauges), np.nan)
        for k, g in enumerate(gauges):
            spec = specs.get(g, {})
            fixed = spec.get("position" if a == "x" else "y")
            if f"{g}.{a}" in cols:
                arr[k] = cols[f"{g}.{a}"]
                start[k] = arr[k, 0] if nt else (np.nan if fixed is None else float(fixed))
            elif fixed is not None:
                arr[k] = float(fixed)
                start[k] = float(fixed)
        data[a] = (("gauge", "time"), arr, _var_attrs("m", f"gauge position {a} (a tracer's as it moves)"))
        pos0[a] = start
    coords = {"gauge": ("gauge", gauges, {"long_name": "gauge", "description": "gauge name ([[output.gauges]])"}),
              "time": ("time", cols["t"], _var_attrs("s", "time")),
              "step": ("time", cols["step"].astype(np.int64) if "step" in cols else np.arange(nt),
                       _var_attrs("1", "step number")),
              "lagrangian": ("gauge", lag.astype(np.int8),
                             _var_attrs("1", "1: a tracer that follows the material, 0: a fixed point"))}
    if two_d:
        coords["position_x"] = ("gauge", pos0["x"], _var_attrs("m", "initial gauge position x"))
        coords["position_y"] = ("gauge", pos0["y"], _var_attrs("m", "initial gauge position y"))
    else:
        coords["position"] = ("gauge", pos0["x"], _var_attrs("m", "initial gauge position"))
    attrs["what"] = f"gauge histories ({path.name})"
    return xr.Dataset(data, coords=coords, attrs=attrs)


# --------------------------------------------------------------------------
# the whole folder
# --------------------------------------------------------------------------
def _fields_files(folder: Path) -> list[Path]:
    return sorted(folder.glob(FIELDS_PATTERN))


def run_folder(path: str | Path) -> Path:
    """The output folder of ``path`` (a folder, or a file in it); RunFolderError if it holds no run."""
    p = Path(path)
    folder = p if p.is_dir() else p.parent
    if not p.exists():
        raise RunFolderError(f"no such file or folder: {p}")
    if not ((folder / RESULTS_NAME).is_file() or any((folder / n).is_file() for n in HISTORY_NAMES)
            or _fields_files(folder)):
        raise RunFolderError(f"{folder} holds no run's output (results.h5 of a 1D run, or forces.csv / "
                             "history.csv and fields_NNNN.h5 of a 2D run)")
    return folder


def open_run(path: str | Path):
    """The results of a run as an :class:`xarray.DataTree` (see the module docstring).

    Parameters
    ----------
    path
        A run's output folder, a file in it (``results.h5``), a single 2D fields file, or a
        netCDF file written by :func:`write_netcdf` / ``soilshock export --netcdf``.

    Returns
    -------
    xarray.DataTree
        Root attributes: the run's metadata and the resolved case as ``case`` (JSON text);
        children ``snapshots`` and ``reference`` (1D), ``fields`` and ``history`` (2D),
        ``gauges`` (when the run had gauges).

    Raises
    ------
    RunFolderError
        ``path`` is not a run's output.
    """
    xr = _xr()
    p = Path(path)
    if p.is_file() and p.suffix == ".nc":
        tree = xr.open_datatree(p, engine="h5netcdf")
        tree.load()
        tree.close()
        return tree
    if p.is_file() and p.suffix == ".h5" and p.name != RESULTS_NAME:
        import h5py

        with h5py.File(p, "r") as h:
            kind = _plain(h.attrs.get("format", ""))
        if kind == "soilshock-fields2d":
            fields, attrs = read_fields2d([p])
            return xr.DataTree.from_dict({"/": xr.Dataset(attrs=_root_attrs(attrs, p)), "fields": fields})
    folder = run_folder(p)
    nodes: dict[str, Any] = {}
    root: dict[str, Any] = {}
    if (folder / RESULTS_NAME).is_file():
        snaps, ref, root = read_snapshots(folder / RESULTS_NAME)
        nodes["snapshots"] = snaps
        if ref is not None:
            nodes["reference"] = ref
    else:
        files = _fields_files(folder)
        if files:
            nodes["fields"], root = read_fields2d(files)
        for name in HISTORY_NAMES:
            if (folder / name).is_file():
                hist = read_history_csv(folder / name)
                nodes["history"] = hist
                # the history is written last: its status and restarts are the run's
                root = {**root, **{k: v for k, v in hist.attrs.items() if k != "what"}}
                break
    if (folder / GAUGES_NAME).is_file():
        case = root.get("case")
        nodes["gauges"] = read_gauges(folder / GAUGES_NAME, case=case)
        if "case" not in root and "case" in nodes["gauges"].attrs:
            root["case"] = nodes["gauges"].attrs["case"]
    for ds in nodes.values():
        for key in ("title", "soilshock_version", "case"):
            if key in root and key not in ds.attrs:
                ds.attrs[key] = root[key]
    return xr.DataTree.from_dict({"/": xr.Dataset(attrs=_root_attrs(root, folder)), **nodes})


def _root_attrs(attrs: dict[str, Any], source: Path) -> dict[str, Any]:
    out = dict(attrs)
    if "soilshock" in out and "soilshock_version" not in out:
        out["soilshock_version"] = out.pop("soilshock")
    from .._version import __version__

    out["source"] = str(source)
    out["opened_with"] = f"soilshock {__version__}"
    return out


def write_netcdf(tree, path: str | Path) -> Path:
    """Write a tree of :func:`open_run` (or a run's folder) as one netCDF-4 file (h5netcdf).

    Each node is a netCDF group; attributes (units, descriptions, the resolved case) go with
    it.  ``open_run(path)`` reads it back equal.
    """
    xr = _xr()
    if not isinstance(tree, xr.DataTree):
        tree = open_run(tree)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tree.to_netcdf(tmp, engine="h5netcdf")
    tmp.replace(path)  # a killed export never leaves half a file under the name asked for
    return path
