"""Per-function numba compile times of one soilshock command with an empty kernel cache.

    python benchmarks/compile_profile.py run [CASE] [--set ...] --out DIR --quiet
    python benchmarks/compile_profile.py --passes run ...   (also the compiler passes' own times)
    python benchmarks/compile_profile.py --pytest tests/...   (a pytest run instead of a command)

Prints the whole time and the process CPU time, the top-level compile time, the compiles by
cumulative time (a function's time includes the callees it compiled) with each one's own time
(without the compiles nested in it) and, with --passes, the own time of each compiler pass summed
over the compiles (type inference, lowering -- which includes LLVM's optimisation and code
generation of the function's module with its callees linked in --, inlining, ...).  Nothing here
runs in the tests.
"""
import os, sys, time, tempfile
from collections import defaultdict
os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp()
from numba.core import event
records = []
passes = defaultdict(float)
stack = []  # (kind, name, t0, nested time)


class L(event.Listener):
    def on_start(self, ev):
        if ev.kind == "numba:compile":
            f = ev.data["dispatcher"].py_func
            mod = f.__module__.split('.')
            name = '.'.join(mod[-2:]) + ':' + f.__qualname__
        elif ev.kind == "numba:llvm_lock":
            name = "LLVM (llvm_lock held)"
        else:
            name = ev.data["name"]
        stack.append((ev.kind, name, time.perf_counter(), [0.0, 0.0]))

    def on_end(self, ev):
        kind, name, t0, nested = stack.pop()
        dt = time.perf_counter() - t0
        if stack:
            stack[-1][3][0] += dt
            if kind == "numba:compile":
                stack[-1][3][1] += dt
            else:
                stack[-1][3][1] += nested[1]
        if kind == "numba:compile":
            own = dt - nested[1]
            depth = sum(1 for s in stack if s[0] == "numba:compile")
            records.append((dt, own, depth, name))
        else:
            own = dt - nested[0]
            passes[name] += own
            passes[name.split(" [")[0] + " (all)"] += own


argv = sys.argv[1:]
show_passes = "--passes" in argv
argv = [a for a in argv if a != "--passes"]
lst = L()
event.register("numba:compile", lst)
if show_passes:
    event.register("numba:run_pass", lst)
    event.register("numba:llvm_lock", lst)
c0 = time.process_time()
t0 = time.perf_counter()
try:
    if argv and argv[0] == "--pytest":
        import pytest
        pytest.main(argv[1:])
    else:
        from soilshock.cli import main
        main(argv)
except SystemExit:
    pass
tot = time.perf_counter() - t0
cpu = time.process_time() - c0
top = sum(r[0] for r in records if r[2] == 0)
own = sum(r[1] for r in records)
print(f"total {tot:.1f} s (CPU {cpu:.1f} s), compile (top level) {top:.1f} s, {len(records)} compiles")
print("cumulative    own   depth  function")
for r in sorted(records, reverse=True)[:30]:
    print(f"{r[0]:7.2f} s {r[1]:6.2f} s  {r[2]:3d}   {r[3]}")
print("by own time:")
for r in sorted(records, key=lambda r: -r[1])[:15]:
    print(f"{r[1]:6.2f} s  {r[3]}")
counts = defaultdict(lambda: [0, 0.0])
for r in records:
    counts[r[3]][0] += 1
    counts[r[3]][1] += r[1]
again = {k: v for k, v in counts.items() if v[0] > 1}
if again:
    print("compiled more than once (specialisations): count, own time summed")
    for k, (n, t) in sorted(again.items(), key=lambda kv: -kv[1][1]):
        print(f"{n:3d}  {t:6.2f} s  {k}")
if show_passes:
    print("compiler passes, own time summed:")
    for name, t in sorted(passes.items(), key=lambda kv: -kv[1])[:25]:
        print(f"{t:7.2f} s  {name}")
