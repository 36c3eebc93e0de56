"""MPI scaling of the 2D scheme: measured on this machine (strong scaling), modelled to 1000 ranks (weak).

    python benchmarks/mpi_scaling.py measure [--cells 248x320] [--steps 20]
    python benchmarks/mpi_scaling.py model --cost SECONDS_PER_CELL_UPDATE [--tile 100] [--latency 2e-6]
                                           [--bandwidth 1e10]
    python benchmarks/mpi_scaling.py halo NX NY RANKS

``measure`` runs the plate example (examples/plate, axisymmetric, motion "surfaces", its slide line:
whole-row tiles) at the given cells for the given steps: serially on 1 and 2 threads, on 2 ranks
(mpiexec -n 2) of 1 and of 2 threads, and prints the cell updates per second of each (the run's own
summary: stepping, the history every step, the t = 0 snapshot).  ``halo`` prints what one rank sends
per step (bytes, messages) for a grid and a number of ranks, from the exchange plans the run uses.
``model`` is the weak-scaling model of docs/parallel.md: a tile of TILE x TILE cells per rank, the
step's work at the measured cost per cell update, the halo messages and bytes, the reductions in
log2(P) latencies, and the history's side forces and totals reduced per tile (before: gathered to
rank 0).  Nothing here runs in the test suite.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PLATE = ROOT / "examples" / "plate" / "plate_on_sand.toml"

#: doubles per cell and per node in the exchange at the start of a step (W 8, cons 8, aux 2; X, Y, VX, VY)
CELL_DOUBLES, NODE_DOUBLES, MOTION_DOUBLES = 18, 4, 2


def halo_plan(nx: int, ny: int, ranks: int, slide_j: int = -1) -> list[dict]:
    """Per rank: bytes and messages of the step's exchange and of the node velocities' exchange."""
    from soilshock.parallel.exchange import Halo
    from soilshock.parallel.tiling import make_tiling

    t = make_tiling(nx, ny, ranks, slide_j=slide_j)
    out = []
    for r in range(t.size):
        h = Halo(None, t, r)
        step = motion = 0
        for _, regions in h.sends:
            for kind, (i0, i1, j0, j1) in regions.items():
                n = (i1 - i0) * (j1 - j0)
                step += 8 * n * (CELL_DOUBLES if kind == "cells" else NODE_DOUBLES)
                motion += 8 * n * MOTION_DOUBLES if kind == "nodes" else 0
        i0, i1, j0, j1 = t.owned(r)
        out.append({"rank": r, "cells": (i1 - i0) * (j1 - j0), "messages": 2 * len(h.sends), "step_bytes": step,
                    "motion_bytes": motion, "tiles": (t.tx, t.ty)})
    return out


def cmd_halo(args) -> None:
    for row in halo_plan(args.nx, args.ny, args.ranks):
        print(f"rank {row['rank']}: {row['cells']} cells, tiles {row['tiles'][0]}x{row['tiles'][1]}, "
              f"{row['messages']} messages/step, {row['step_bytes'] + row['motion_bytes']} bytes/step "
              f"({row['step_bytes']} at the step's start, {row['motion_bytes']} after the node motion)")


def _rate(cmd: list[str], env: dict) -> float:
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{res.stderr}")
    m = re.search(r"([0-9.e+]+) cell-updates/s", res.stdout)
    return float(m.group(1))


def cmd_measure(args) -> None:
    nx, ny = (int(v) for v in args.cells.lower().split("x"))
    soil = [sys.executable, "-m", "soilshock.cli"]
    mpiexec = shutil.which("mpiexec", path=str(Path(sys.executable).parent)) or "mpiexec"
    env = dict(os.environ)
    sets = ["--set", f"problem.cells=[{nx}, {ny}]", "--set", "output.times=[]", "--set", "output.gauges=[]"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for label, ranks, threads in (("1 rank x 1 thread", 1, 1), ("1 rank x 2 threads", 1, 2),
                                      ("2 ranks x 1 thread", 2, 1), ("2 ranks x 2 threads", 2, 2)):
            cmd = ([mpiexec, "-n", str(ranks)] if ranks > 1 else []) + soil + [
                "run", str(PLATE), "--out", f"{tmp}/{ranks}{threads}", "--stop-after", str(args.steps),
                "--threads", str(threads)] + sets
            best = max(_rate(cmd, env) for _ in range(args.repeat))
            rows.append((label, best))
            print(f"{label:22s} {best:10.4g} cell-updates/s", flush=True)
    base = rows[0][1]
    for label, r in rows:
        print(f"{label:22s} speed-up {r / base:5.2f}")


#: the exact sums of a cell's mass and momentum for the history (3 values, core/exactsum.py): seconds a
#: cell, measured on the developed 2D pulse of 400 x 400 cells (1.5 ms a step, one thread; numpy's
#: sums of the same took 1.15 ms)
SUM_COST = 9.4e-9
#: the bytes of the totals' reduce: 3 sums of 68 limbs of 8 bytes
TOTALS_BYTES = 3 * 68 * 8
#: the bytes of the side forces' reduce: 4 sums of 68 limbs
FORCES_BYTES = 4 * 68 * 8


def cmd_model(args) -> None:
    c, n, a, b = args.cost, args.tile, args.latency, args.bandwidth
    print(f"weak scaling: {n} x {n} cells per rank, {c:.3g} s per cell update, latency {a:g} s, "
          f"bandwidth {b:.3g} B/s; seconds per step")
    print(f"{'ranks':>6} {'cells':>9} {'work':>8} {'halo':>9} {'collect.':>9} {'forces':>9} {'totals':>9} "
          f"{'step':>8} {'eff.':>5} {'eff. (history gathered)':>24}")
    work = n * n * c
    for p in (1, 4, 16, 64, 256, 1024):
        q = math.isqrt(p)
        tx = max(d for d in range(1, q + 1) if p % d == 0)
        ty = p // tx
        nb = (2 if tx > 1 else 0) + (2 if ty > 1 else 0) + (4 if tx > 1 and ty > 1 else 0)   # neighbours
        sides = (2 if tx > 1 else 0) + (2 if ty > 1 else 0)
        # two exchanges a step (cells and nodes at the end of a step, node velocities after the motion),
        # each one message each way per neighbour, 2 layers deep along each cut side
        halo = 2 * nb * a + sides * 2 * n * 8 * (CELL_DOUBLES + NODE_DOUBLES + MOTION_DOUBLES) / b if p > 1 else 0.0
        # the anchors' allgathers along the lines of tiles (6 doubles per grid line per tile)
        halo += sum(math.log2(k) * a + 48 * (n + 1) * k / b for k in (tx, ty) if k > 1)
        # rank 0's command header (a broadcast), the motion's status and the step's status and length
        # (allreduce), rank 0's gather command: 4 collectives of log2(P) latencies
        coll = 4 * a * math.log2(p) if p > 1 else 0.0
        # the history's side forces: each tile's exact sums of the side faces it owns, one reduce of
        # 4 x 68 int64 limbs and its command header (before: the sides' face records gathered to rank 0)
        forces = (2 * a + FORCES_BYTES / b) * math.log2(p) if p > 1 else 0.0
        forces_gathered = (2 * (tx + ty) * a + 4 * 8 * 18 * n * (tx + ty) / b) if p > 1 else 0.0
        # the totals of mass and momentum, bit for bit: each tile's exact sums of its own cells
        # (solver/core/exactsum.py, SUM_COST a cell), one reduce of 3 x 68 int64 limbs and its command
        # header: 2 collectives of log2(P) latencies
        totals = n * n * SUM_COST + ((2 * a + TOTALS_BYTES / b) * math.log2(p) if p > 1 else 0.0)
        step = work + halo + coll + forces + totals
        # before: 3 doubles of every cell gathered to rank 0 and summed there in the serial order
        gathered = (work + halo + coll + forces_gathered + p * n * n * SUM_COST
                    + ((24 * n * n * p / b + p * a) if p > 1 else 0.0))
        print(f"{p:6d} {p * n * n:9.3g} {work:8.3g} {halo:9.3g} {coll:9.3g} {forces:9.3g} {totals:9.3g} "
              f"{step:8.3g} {work / step:5.2f} {work / gathered:24.2f}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("measure")
    m.add_argument("--cells", default="248x320")
    m.add_argument("--steps", type=int, default=20)
    m.add_argument("--repeat", type=int, default=1)
    m.set_defaults(func=cmd_measure)
    mo = sub.add_parser("model")
    mo.add_argument("--cost", type=float, required=True, help="seconds per cell update on one core (measured)")
    mo.add_argument("--tile", type=int, default=100, help="cells along each side of a rank's tile")
    mo.add_argument("--latency", type=float, default=2e-6)
    mo.add_argument("--bandwidth", type=float, default=1e10)
    mo.set_defaults(func=cmd_model)
    h = sub.add_parser("halo")
    h.add_argument("nx", type=int)
    h.add_argument("ny", type=int)
    h.add_argument("ranks", type=int)
    h.set_defaults(func=cmd_halo)
    args = p.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
