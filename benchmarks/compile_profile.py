"""Per-function numba compile times of one soilshock command with an empty kernel cache.

    python benchmarks/compile_profile.py run [CASE] [--set ...] --out DIR --quiet

Prints the whole time, the top-level compile time and the compiles by cumulative time (a
function's time includes the callees it compiled).  Nothing here runs in the tests.
"""
import os, sys, time, tempfile
os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp()
from numba.core import event
records = []
class L(event.Listener):
    def __init__(self): self.stack = []
    def on_start(self, ev): self.stack.append((ev.data["dispatcher"].py_func.__qualname__, ev.data["dispatcher"].py_func.__module__, time.perf_counter()))
    def on_end(self, ev):
        name, mod, t0 = self.stack.pop()
        records.append((time.perf_counter() - t0, len(self.stack), mod.split('.')[-2] + '.' + mod.split('.')[-1] + ':' + name))
event.register("numba:compile", L())
from soilshock.cli import main
t0 = time.perf_counter()
try:
    main(sys.argv[1:])
except SystemExit:
    pass
tot = time.perf_counter() - t0
top = sum(r[0] for r in records if r[1] == 0)
print(f"total {tot:.1f} s, compile (top level) {top:.1f} s, {len(records)} compiles")
for r in sorted(records, reverse=True)[:25]:
    print(f"{r[0]:7.2f} s  depth {r[1]}  {r[2]}")
