"""CPU time of each pass of the 2D step on the developed pulse, one thread: i-faces, j-faces, corrector.

    python benchmarks/bench_passes2d.py [--cases planar:linearized,planar:nonlinear,axisymmetric:linearized]
                                        [--n 400] [--reps 7]

The pulse of ``bench_godunov2d.py --flow pulse`` on an n x n grid, run until its wave has crossed
about half the grid; then --reps single steps (``sim.run``) and --reps calls of each pass alone
(the face lines and the corrector's rows in order, serial, on the same state: the cells are put
back after each corrector pass), each timed with ``process_time``.  Prints the least of the
repetitions in ns per cell (on a machine shared with other work the least is the one least
disturbed; a pass alone does not go through numba's thread pool, so it is steadier than a step),
and bytes of state per cell.  Nothing here runs in the tests.
"""

from __future__ import annotations

import argparse
import time

from bench_godunov2d import build

from soilshock.kernel import unmanaged_entry
from soilshock.mesh.ghosts import NG
from soilshock.solver.godunov2d.faces import i_face_line, j_face_line
from soilshock.solver.godunov2d.kernels import _correct_row


@unmanaged_entry
def face_lines(prm, mats, nodes, cells, faces, states, work, along_i):
    """The step's face lines of one direction: the i-faces (along_i), else the j-faces."""
    nx = cells.W.shape[0] - 2 * NG
    for i in range(NG, NG + nx + (1 if along_i else 0)):
        if along_i:
            work.rows_j[i] = i_face_line(prm, mats, nodes, cells, faces, states, i, True, False, work.rows_scratch[i])
        else:
            work.rows_j[i] = j_face_line(prm, mats, nodes, cells, faces, states, i, True, False, work.rows_scratch[i])
    return 0


@unmanaged_entry
def corrector(prm, mats, nodes, cells, faces, states, work):
    nx = cells.W.shape[0] - 2 * NG
    for i in range(NG, NG + nx):
        work.rows[i], work.rows_j[i], work.rows_dt[i] = _correct_row(prm, mats, nodes, cells, faces, states, i)
    return 0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="planar:linearized,planar:nonlinear,axisymmetric:linearized")
    ap.add_argument("--n", type=int, default=400)
    ap.add_argument("--reps", type=int, default=7)
    a = ap.parse_args()
    for case in a.cases.split(","):
        geo, pred = case.split(":")
        sim = build(a.n, a.n, geo, pred, "pulse", 1)
        sim.run(0.35 / 640.0)
        cells = a.n * a.n
        steps = []
        for _ in range(a.reps):
            s0 = sim.step
            t0 = time.process_time()
            sim.run(1.0, max_steps=s0 + 1)
            steps.append(1e9 * (time.process_time() - t0) / cells)
        prm = sim._params(sim.stable_dt(), sim.cfl)
        args = (prm, sim.mats, sim.nodes_data, sim.cell_data, sim.faces, sim.states, sim.work)
        saved = [a_.copy() for a_ in (sim.cell_data.W, sim.cell_data.cons, sim.cell_data.aux)]
        t = {"i-faces": [], "j-faces": [], "corrector": []}
        for r in range(a.reps + 1):   # the first round compiles
            for name, k, extra in (("i-faces", face_lines, (True,)), ("j-faces", face_lines, (False,)),
                                   ("corrector", corrector, ())):
                t0 = time.process_time()
                k(*args, *extra)
                if r:
                    t[name].append(1e9 * (time.process_time() - t0) / cells)
            for dst, src in zip((sim.cell_data.W, sim.cell_data.cons, sim.cell_data.aux), saved):
                dst[...] = src
        print(f"{geo:12s} {pred:10s} " + "  ".join(f"{k} {min(v):6.1f}" for k, v in t.items())
              + f"  | step {min(steps):6.1f} ns/cell ({1e3 / min(steps):5.2f}e6 cell-updates/s)"
              f"  {sim.memory_bytes() / cells:5.0f} B/cell", flush=True)


if __name__ == "__main__":
    main()
