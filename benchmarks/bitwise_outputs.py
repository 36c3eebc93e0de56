"""Bit-for-bit comparison of the outputs of a set of reference runs (for refactors).

    python benchmarks/bitwise_outputs.py record DIR [--only NAME,...] [--quick]
    python benchmarks/bitwise_outputs.py compare DIR_A DIR_B

``record`` runs the reference cases with the installed soilshock (``soilshock
run ... --quiet``) into ``DIR/NAME``; ``compare`` walks two such folders and
compares every numeric array of every output file -- the datasets of the HDF5
files (results.h5, fields_NNNN.h5, checkpoint.h5 is not written) and the
numeric columns of the CSV files (gauges.csv, history.csv, forces.csv) -- bit
for bit (NaN equal to NaN).  Strings (the resolved case, dates, versions) and
attributes are reported when they differ but do not fail the comparison: a
refactor may change how a case is resolved, not what is computed.

The reference set is the one of the issue "One solver core for 1D and 2D":
Table 1 at 400 and 1600 cells, order 1 and 2, each predictor; Fig. 3 with both
predictors; Fig. 4 to 100 us; the plate example.  Nothing here runs in the
test suite (Fig. 4 and the plate take minutes).
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

EX = Path(__file__).resolve().parent.parent / "examples"


def cases(quick: bool = False) -> dict[str, tuple[str | None, list[str]]]:
    out: dict[str, tuple[str | None, list[str]]] = {}
    for n in (400, 1600):
        for order in (1, 2):
            for pred in ("linearized", "nonlinear", "adaptive"):
                out[f"table1_{n}_o{order}_{pred}"] = (None, [f"solver.cells={n}", f"solver.order={order}",
                                                              f"solver.predictor={pred}"])
    out["table1_cross_400"] = (None, ["solver.scheme=cross", "solver.cells=400"])
    for pred in ("linearized", "nonlinear"):
        out[f"fig3_{pred}"] = (str(EX / "explosion" / "sand_sphere.toml"), [f"solver.predictor={pred}"])
    out["fig4_100us"] = (str(EX / "rod_impact" / "fig4.toml"), ['problem.time="100 us"'] if not quick else
                         ['problem.time="10 us"', 'output.times=["2 us", "10 us"]'])
    out["plate"] = (str(EX / "plate" / "plate_on_sand.toml"), [] if not quick else
                    ['problem.time="30 us"', 'output.times=["25 us"]'])
    return out


def record(folder: Path, only: set[str] | None, quick: bool) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for name, (path, sets) in cases(quick).items():
        if only and name not in only:
            continue
        cmd = ["soilshock", "run"] + ([path] if path else []) + ["--out", str(folder / name), "--quiet"]
        for s in sets:
            cmd += ["--set", s]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        print(f"{name:28s} exit {proc.returncode} {time.perf_counter() - t0:7.1f} s", flush=True)
        if proc.returncode != 0:
            print(proc.stdout[-2000:], proc.stderr[-2000:], file=sys.stderr)


def _h5_arrays(path: Path) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    import h5py

    arrays: dict[str, np.ndarray] = {}
    strings: dict[str, str] = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            v = obj[()]
            if isinstance(v, (bytes, str)) or obj.dtype.kind in "OSU":
                strings[name] = v.decode() if isinstance(v, bytes) else str(v)
            else:
                arrays[name] = np.asarray(v)
        for k, a in obj.attrs.items():
            strings[f"{name}@{k}"] = repr(a)

    with h5py.File(path, "r") as f:
        for k, a in f.attrs.items():
            strings[f"@{k}"] = repr(a)
        f.visititems(visit)
    return arrays, strings


def _csv_arrays(path: Path) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    lines = [ln for ln in path.read_text().splitlines()]
    header = [ln for ln in lines if ln.startswith("#")]
    rows = list(csv.reader(ln for ln in lines if not ln.startswith("#")))
    if not rows:
        return {}, {"#": "\n".join(header)}
    cols = rows[0]
    data = rows[1:]
    arrays = {}
    for k, c in enumerate(cols):
        try:
            arrays[c] = np.array([float(r[k]) for r in data])
        except (ValueError, IndexError):
            pass
    return arrays, {"#": "\n".join(header)}


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind == "f":
        return bool(np.array_equal(a.view(np.uint8) if a.size else a, b.view(np.uint8) if b.size else b)
                    or np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a, b))


def compare(a: Path, b: Path) -> int:
    bad = 0
    for run in sorted(p for p in a.iterdir() if p.is_dir()):
        other = b / run.name
        if not other.is_dir():
            print(f"{run.name}: missing in {b}")
            bad += 1
            continue
        files = sorted(f.name for f in run.iterdir() if f.suffix in (".h5", ".csv") and f.name != "checkpoint.h5")
        files_b = sorted(f.name for f in other.iterdir() if f.suffix in (".h5", ".csv") and f.name != "checkpoint.h5")
        notes = []
        if files != files_b:
            notes.append(f"files differ: {sorted(set(files) ^ set(files_b))}")
            bad += 1
        n_arrays = 0
        for fname in files:
            if fname not in files_b:
                continue
            reader = _h5_arrays if fname.endswith(".h5") else _csv_arrays
            xa, sa = reader(run / fname)
            xb, sb = reader(other / fname)
            for k in sorted(set(xa) | set(xb)):
                n_arrays += 1
                if k not in xa or k not in xb:
                    notes.append(f"{fname}:{k} only in one")
                    bad += 1
                elif not _same(xa[k], xb[k]):
                    d = (np.nanmax(np.abs(xa[k] - xb[k])) if xa[k].shape == xb[k].shape else "shape")
                    notes.append(f"{fname}:{k} DIFFERS (max |diff| {d})")
                    bad += 1
            soft = [k for k in sorted(set(sa) | set(sb)) if sa.get(k) != sb.get(k)
                    and not any(s in k for s in ("created", "written", "wall_time", "last_restart", "soilshock"))]
            if soft:
                notes.append(f"{fname}: strings/attrs differ (not fatal): {', '.join(soft[:6])}"
                             + (" ..." if len(soft) > 6 else ""))
        status = "bit for bit" if not any("DIFFERS" in n or "only in one" in n or "files differ" in n
                                          for n in notes) else "DIFFERENT"
        print(f"{run.name:28s} {n_arrays:5d} arrays: {status}")
        for n in notes:
            print(f"    {n}")
    print("all bit for bit" if bad == 0 else f"{bad} differences")
    return 1 if bad else 0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("folder", type=Path)
    r.add_argument("--only", default="")
    r.add_argument("--quick", action="store_true", help="Fig. 4 to 10 us and the plate to 30 us")
    c = sub.add_parser("compare")
    c.add_argument("a", type=Path)
    c.add_argument("b", type=Path)
    args = ap.parse_args()
    if args.cmd == "record":
        record(args.folder, set(filter(None, args.only.split(","))) or None, args.quick)
    else:
        sys.exit(compare(args.a, args.b))


if __name__ == "__main__":
    main()
