"""A fixed number of steps of a case, for instruction counts of the step kernels (callgrind).

    python benchmarks/instr_steps.py [CASE] --steps N [--warmup 20] [--set KEY=VALUE ...]
    python benchmarks/instr_steps.py --ipc [CASE] --steps 20,120 [--set ...]   (both runs under callgrind)

Builds the case's simulation (default: the paper's Table 1), runs ``--warmup`` steps
(compilation, or loading the kernel cache), then N more.  Under
``valgrind --tool=callgrind`` the difference of the instruction counts of two such runs with
different N, divided by the cell-updates between them, is the instructions per cell-update of
the steps, independent of the machine's load.  ``--ipc`` does that: it compiles once outside
valgrind (so both runs load the kernels from the cache), runs both counts and prints
instructions per cell-update.  Valgrind instruments only the N steps (``--instr-atstart=no``,
switched on and off by benchmarks/cgctl.c, built with gcc on the fly): the start-up runs at
near native speed.  Nothing here runs in the tests.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile


def build(case_path, sets):
    from soilshock.io.case import load_case
    from soilshock.problems.registry import simulation_from_case
    from soilshock.problems.table1 import default_case_path
    case = load_case(case_path or default_case_path(), sets)
    return case, simulation_from_case(case)


def cells(sim) -> int:
    W = sim.W
    return int(W.shape[0] * (W.shape[1] if W.ndim == 3 else 1))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("case", nargs="?")
    ap.add_argument("--steps", required=True)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--ipc", action="store_true")
    a = ap.parse_args()
    if a.ipc:
        n1, n2 = (int(s) for s in a.steps.split(","))
        tmp = tempfile.mkdtemp()
        lib = os.path.join(tmp, "libcgctl.so")
        subprocess.run(["gcc", "-O2", "-shared", "-fPIC", "-o", lib,
                        os.path.join(os.path.dirname(os.path.abspath(__file__)), "cgctl.c")], check=True)
        os.environ["SOILSHOCK_CGCTL"] = lib
        base = [sys.executable, __file__] + ([a.case] if a.case else []) + [f"--warmup={a.warmup}"]
        for s in a.set:
            base += ["--set", s]
        subprocess.run(base + ["--steps", "0"], check=True)  # compile into the cache
        counts = []
        for n in (n1, n2):
            with tempfile.TemporaryDirectory() as d:
                out = os.path.join(d, "cg.out")
                r = subprocess.run(["valgrind", "--tool=callgrind", "--instr-atstart=no",
                                    f"--callgrind-out-file={out}"] + base + ["--steps", str(n)],
                                   capture_output=True, text=True, check=True)
                dumps = [f for f in os.listdir(d) if f.startswith("cg.out")]
                text = "".join(open(os.path.join(d, f)).read() for f in dumps)
                counts.append(sum(int(x) for x in re.findall(r"^totals: (\d+)", text, re.M)))
                upd = int(re.search(r"cell-updates (\d+)", r.stdout).group(1))
                counts[-1] = (counts[-1], upd)
        (c1, u1), (c2, u2) = counts
        print(f"instructions {c1} ({n1} steps), {c2} ({n2} steps): "
              f"{(c2 - c1) / (u2 - u1):.1f} per cell-update ({u2 - u1} cell-updates)")
        return
    case, sim = build(a.case, a.set)
    t_end = case.problem.time
    sim.run(t_end, max_steps=a.warmup)
    s0 = sim.step
    cg = None
    if os.environ.get("SOILSHOCK_CGCTL"):
        import ctypes
        cg = ctypes.CDLL(os.environ["SOILSHOCK_CGCTL"])
        cg.cg_start()
    sim.run(t_end, max_steps=s0 + int(a.steps))
    if cg is not None:
        cg.cg_stop()
    print(f"steps {sim.step - s0} cell-updates {cells(sim) * (sim.step - s0)}")


if __name__ == "__main__":
    main()
