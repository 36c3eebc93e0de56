"""The history CSVs of 2D runs: '#' lines saying what the run was, then one row per step (SI).

``forces.csv`` of a rod impact, ``history.csv`` of a grid (the History tracker
of :mod:`soilshock.runner.trackers` writes them with the rows of the problem's
recorder; docs/outputs.md lists their columns).  Numbers are written with
``repr``, so a value read back is the float that was computed.  No numerical
modules are imported here: the command line reads these files to tell a 2D
run's folder.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Mapping, Sequence

__all__ = ["FORCES_NAME", "HISTORY_NAME", "HISTORY_NAMES", "history_files", "read_history", "write_history",
           "open_history", "append_rows"]

FORCES_NAME = "forces.csv"
HISTORY_NAME = "history.csv"
HISTORY_NAMES = (FORCES_NAME, HISTORY_NAME)   # a 2D run's history CSV: a rod impact's, a grid's


def write_history(path: Path, columns: Sequence[str], rows: Mapping[str, list], header: dict) -> Path:
    """A history CSV: '#' lines with what the run was, then ``columns`` (SI), one row per step."""
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as fh:
        for key, value in header.items():
            fh.write(f"# {key}: {value}\n")
        w = csv.writer(fh)
        w.writerow(columns)
        for row in zip(*rows.values()):
            w.writerow([repr(float(v)) for v in row])
    tmp.replace(path)  # a killed run never leaves a half-written file
    return path


def open_history(path: Path, columns: Sequence[str], rows: Mapping[str, list], header: dict):
    """Write a history CSV with the rows so far (atomically, as :func:`write_history`) and return it open
    for appending more (:func:`append_rows`); the caller closes it."""
    write_history(path, columns, rows, header)
    return open(path, "a", newline="")


def append_rows(fh, rows: Mapping[str, list], start: int, stop: int) -> None:
    """Append rows ``start`` .. ``stop - 1`` of ``rows`` to an open history CSV, as write_history writes them."""
    w = csv.writer(fh)
    columns = list(rows.values())
    for i in range(start, stop):
        w.writerow([repr(float(c[i])) for c in columns])


def history_files(folder: Path) -> list[Path]:
    """The history CSVs of a 2D run's output folder (none: not a 2D run's)."""
    return [folder / n for n in HISTORY_NAMES if (folder / n).is_file()]


def read_history(path: str | Path) -> dict[str, list[float]]:
    """The columns of a history CSV (forces.csv, history.csv) by their headers."""
    with open(path) as fh:
        lines = [line for line in fh if not line.startswith("#")]
    if lines and not lines[-1].endswith("\n") and len(lines) > 1:
        lines = lines[:-1]  # a row cut short by a kill or a full disk
    rows = [r for r in csv.reader(lines)]
    if not rows:
        raise ValueError(f"{path} has no column names")
    return {name: [float(r[i]) for r in rows[1:]] for i, name in enumerate(rows[0])}
