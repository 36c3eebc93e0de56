"""Checkpoints: everything needed to continue a run bit for bit, written atomically.

A checkpoint is one HDF5 file, ``checkpoint.h5`` in the output folder::

    /               attrs: format = "soilshock-checkpoint", format_version, soilshock_version,
                    written (date), simulation (class name), t [s], step, dt_first [s] (NaN: none
                    yet), complete (the run reached its end)
    /case           the resolved case (JSON), as in results.h5
    /state/NAME     the declared fields of the simulation (its class's ``FIELDS``,
                    solver/core/fields.py), each with attributes role (state, constant,
                    derived), units and description; root attribute fields_version.  State
                    fields are restored, constants compared (a checkpoint of another grid,
                    other materials or boundaries is refused), derived ones recomputed.
                    Format version 1 (every array attribute of the simulation object) loads
                    when its arrays carry the declared names and shapes.
    /bookkeeping    JSON: the outputs' state (snapshots done, tracer positions, bytes of
                    the gauges CSV at this point, wall time used, ...) and the run's identity
                    (``run_id``, ``created``)

Checksums: each ``/state`` dataset carries the SHA-256 of its bytes (attribute ``sha256``),
the root the SHA-256 of the case, of the bookkeeping and of the root attributes that say where
the run is (``t``, ``step``, ``dt_first``, ``complete``, ...: ``attrs_sha256``).
:func:`read_checkpoint` verifies every one and refuses a checkpoint that does not match (a
flipped byte, a file cut short, garbage written into it) with :class:`CheckpointError`.  (A
checkpoint written before soilshock wrote checksums, without ``attrs_sha256``, is read as
before.)

It is written to a temporary file in the same folder, fsync'ed and renamed
over the previous one (``os.replace``), so a run killed at any moment leaves
either the old or the new checkpoint, never a broken one.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import h5py
import numpy as np

from ..materials.eos import without_packed
from .hdf5 import now_iso

__all__ = ["CHECKPOINT_NAME", "FORMAT", "Checkpoint", "CheckpointError", "simulation_arrays",
           "write_checkpoint", "read_checkpoint", "restore_simulation", "atomic_replace"]

CHECKPOINT_NAME = "checkpoint.h5"
FORMAT = "soilshock-checkpoint"
FORMAT_VERSION = 2
#: the format versions this code reads
READABLE_VERSIONS = (1, 2)
#: root attributes covered by the checksum ``attrs_sha256``
CHECKED_ATTRS = ("format_version", "simulation", "t", "step", "dt_first", "complete", "fields_version")


class CheckpointError(ValueError):
    """A checkpoint that cannot be read or does not fit the simulation."""


@dataclass
class Checkpoint:
    path: Path
    case_text: str
    t: float
    step: int
    dt_first: float | None
    arrays: dict[str, np.ndarray]
    bookkeeping: dict[str, Any]
    attrs: dict[str, Any]

    @property
    def case_dict(self) -> dict[str, Any]:
        return json.loads(self.case_text)

    @property
    def complete(self) -> bool:
        return bool(self.attrs.get("complete", False))


def simulation_arrays(sim) -> dict[str, np.ndarray]:
    """The arrays a checkpoint stores: the declared fields (or, for a simulation that declares none,
    every numpy array attribute of the object)."""
    if getattr(sim, "FIELDS", ()):
        return sim.declared_fields()
    return {k: v for k, v in vars(sim).items() if isinstance(v, np.ndarray)}


def simulation_kind(sim) -> str:
    """The kind of simulation a checkpoint records: its class, or the one it stands for (``checkpoint_kind``:
    a distributed 2D run writes the global Simulation2D's fields)."""
    return getattr(sim, "checkpoint_kind", None) or type(sim).__name__


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_replace(tmp: Path, path: Path) -> None:
    """fsync ``tmp``, rename it over ``path`` and fsync the folder."""
    with open(tmp, "rb+") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def write_checkpoint(path: str | Path, sim, *, case_text: str, bookkeeping: Mapping[str, Any],
                     complete: bool = False, version: str = "") -> Path:
    """Write the checkpoint of ``sim`` atomically; returns its path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["format_version"] = FORMAT_VERSION
            f.attrs["soilshock_version"] = version
            f.attrs["written"] = now_iso()
            f.attrs["simulation"] = simulation_kind(sim)
            f.attrs["t"] = float(sim.t)
            f.attrs["step"] = int(sim.step)
            f.attrs["dt_first"] = math.nan if sim.dt_first is None else float(sim.dt_first)
            f.attrs["complete"] = bool(complete)
            f.attrs["fields_version"] = int(getattr(sim, "FIELDS_VERSION", 0)) if getattr(sim, "FIELDS", ()) else 0
            f.attrs["attrs_sha256"] = _attrs_digest({k: f.attrs[k] for k in CHECKED_ATTRS})
            f.create_dataset("case", data=case_text, dtype=h5py.string_dtype())
            f.attrs["case_sha256"] = _digest(case_text.encode())
            g = f.create_group("state")
            specs = {fs.name: fs for fs in getattr(sim, "FIELDS", ())}
            for name, arr in simulation_arrays(sim).items():
                d = g.create_dataset(name, data=arr)
                d.attrs["sha256"] = _array_digest(arr)
                if name in specs:
                    d.attrs["role"] = specs[name].role
                    d.attrs["units"] = specs[name].units
                    d.attrs["description"] = specs[name].description
            book_text = json.dumps(dict(bookkeeping))
            f.create_dataset("bookkeeping", data=book_text, dtype=h5py.string_dtype())
            f.attrs["bookkeeping_sha256"] = _digest(book_text.encode())
        atomic_replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def _text(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _array_digest(arr: np.ndarray) -> str:
    """SHA-256 of an array's dtype, shape and bytes (C order)."""
    a = np.ascontiguousarray(arr)
    h = hashlib.sha256(f"{a.dtype.str}{list(a.shape)}".encode())
    h.update(a.tobytes())
    return h.hexdigest()


def _attrs_digest(attrs: Mapping[str, Any]) -> str:
    def plain(v):
        if isinstance(v, bytes):
            return v.decode()
        if isinstance(v, np.generic):
            v = v.item()
        return repr(v) if isinstance(v, float) else v

    return _digest(json.dumps({k: plain(v) for k, v in sorted(attrs.items())}, sort_keys=True).encode())


def _verify(path: Path, f, arrays: Mapping[str, np.ndarray], case_text: str, book_text: str) -> None:
    """Check the checksums of a checkpoint; CheckpointError naming what does not match."""
    def damaged(what: str) -> CheckpointError:
        return CheckpointError(f"{path} is damaged: the checksum of {what} does not match what was written "
                               "(the file was changed or corrupted after it was written): it cannot be trusted; "
                               "run the case again, or restart from a good copy of the checkpoint")

    for key in ("attrs_sha256", "case_sha256", "bookkeeping_sha256"):
        if key not in f.attrs:
            raise damaged(f"the root attributes (no {key})")
    if _text(f.attrs["attrs_sha256"]) != _attrs_digest({k: f.attrs[k] for k in CHECKED_ATTRS if k in f.attrs}):
        raise damaged("its root attributes (t, step, dt_first, complete, ...)")
    if _text(f.attrs["case_sha256"]) != _digest(case_text.encode()):
        raise damaged("/case")
    if _text(f.attrs["bookkeeping_sha256"]) != _digest(book_text.encode()):
        raise damaged("/bookkeeping")
    for name, arr in arrays.items():
        want = f["state"][name].attrs.get("sha256")
        if want is None or _text(want) != _array_digest(arr):
            raise damaged(f"state/{name}")


def read_checkpoint(path: str | Path) -> Checkpoint:
    """Read a checkpoint file (``path`` may be the output folder)."""
    path = Path(path)
    if path.is_dir():
        path = path / CHECKPOINT_NAME
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint at {path}: write one with output.checkpoint_every_steps, "
                                "output.checkpoint_every_seconds or --stop-after")
    try:
        with h5py.File(path, "r") as f:
            if _text(f.attrs.get("format", "")) != FORMAT:
                raise CheckpointError(f"{path} is not a soilshock checkpoint")
            version = int(f.attrs.get("format_version", 0))
            if version not in READABLE_VERSIONS:
                raise CheckpointError(f"{path} is a checkpoint of format version {version}; this soilshock "
                                      f"reads versions {', '.join(map(str, READABLE_VERSIONS))}")
            attrs = {k: (_text(v) if isinstance(v, (bytes, str)) else v) for k, v in f.attrs.items()}
            arrays = {k: np.array(v) for k, v in f["state"].items()}
            case_text = _text(f["case"][()])
            book_text = _text(f["bookkeeping"][()])
            if version >= 2 and "attrs_sha256" in f.attrs:
                _verify(path, f, arrays, case_text, book_text)
            book = json.loads(book_text)
            dt_first = float(attrs["dt_first"])
            t, step = float(attrs["t"]), int(attrs["step"])
            if not isinstance(book, dict):
                raise ValueError("its bookkeeping is not a table")
    except CheckpointError:
        raise
    except Exception as exc:  # h5py raises OSError, KeyError, ValueError, RuntimeError, TypeError on a broken file
        raise CheckpointError(f"cannot read checkpoint {path} (damaged or not a checkpoint: {type(exc).__name__}: "
                              f"{exc})") from None
    return Checkpoint(path, case_text, t, step, None if math.isnan(dt_first) else dt_first, arrays, book, attrs)


def restore_simulation(sim, ckpt: Checkpoint) -> None:
    """Put the state of ``ckpt`` into ``sim`` (built from the same case).

    For a simulation with declared fields: state fields are copied in place,
    constants compared (CheckpointError naming the field if they differ: the
    checkpoint is of another grid, other materials or other boundaries),
    derived fields recomputed by ``sim.refresh()``.
    """
    if ckpt.attrs.get("simulation") not in (None, simulation_kind(sim)):
        raise CheckpointError(f"checkpoint of a {ckpt.attrs['simulation']}, not a {simulation_kind(sim)}")
    try:
        _restore(sim, ckpt)
    except CheckpointError:
        raise
    except Exception as exc:  # e.g. material indices out of range in an old checkpoint: never a traceback
        raise CheckpointError(f"checkpoint {ckpt.path} does not restore ({type(exc).__name__}: {exc}): it is "
                              "damaged or of another case") from None


def _restore(sim, ckpt: Checkpoint) -> None:
    if getattr(sim, "FIELDS", ()):
        _restore_declared(sim, ckpt)
        return
    current = simulation_arrays(sim)
    missing = sorted(set(current) - set(ckpt.arrays))
    if missing:
        raise CheckpointError(f"checkpoint {ckpt.path} lacks the arrays {', '.join(missing)}")
    for name, arr in current.items():
        saved = ckpt.arrays[name]
        if saved.shape != arr.shape or saved.dtype != arr.dtype:
            raise CheckpointError(f"checkpoint {ckpt.path}: array {name} is {saved.dtype}{list(saved.shape)}, "
                                  f"the simulation has {arr.dtype}{list(arr.shape)}")
        arr[...] = saved  # in place: views and kernels keep pointing at the same memory
    sim.t = ckpt.t
    sim.step = ckpt.step
    sim.dt_first = ckpt.dt_first
    if hasattr(sim, "refresh"):  # derived quantities and cached steps follow the restored state
        sim.refresh()


def _restore_declared(sim, ckpt: Checkpoint) -> None:
    version = int(ckpt.attrs.get("format_version", 1))
    fields = sim.FIELDS
    missing = [f.name for f in fields if f.name not in ckpt.arrays]
    if missing:
        raise CheckpointError(f"checkpoint {ckpt.path} (format version {version}) lacks the fields "
                              f"{', '.join(missing)} of a {type(sim).__name__} (fields version "
                              f"{sim.FIELDS_VERSION}): it was written by another version of soilshock")
    fields_version = int(ckpt.attrs.get("fields_version", 0))
    saved_arrays = {f.name: sim.saved_field(f.name, ckpt.arrays[f.name], fields_version) for f in fields}
    for f in fields:
        arr = sim.field_array(f.name)
        saved = saved_arrays[f.name]
        if saved.shape != arr.shape or saved.dtype != arr.dtype:
            raise CheckpointError(f"checkpoint {ckpt.path}: field {f.name} is {saved.dtype}{list(saved.shape)}, "
                                  f"the simulation has {arr.dtype}{list(arr.shape)} (another grid or case)")
        if f.role == "constant":
            if f.name == "mats" and fields_version < 3:
                # before fields version 3 an EOS kind's packed slots were zero (eos.without_packed):
                # the table matches its case if its parameters do
                saved, arr = without_packed(saved), without_packed(arr)
            if not np.array_equal(saved, arr):
                raise CheckpointError(f"checkpoint {ckpt.path}: field {f.name} ({f.description}) differs from "
                                      f"the one this case builds: the checkpoint is of another case")
    for f in fields:
        if f.role != "constant":
            sim.field_array(f.name)[...] = saved_arrays[f.name]  # in place: the containers share the memory
    sim.t = ckpt.t
    sim.step = ckpt.step
    sim.dt_first = ckpt.dt_first
    sim.refresh()  # derived quantities, ghosts and cached steps follow the restored state
