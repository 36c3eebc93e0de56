"""The shared solver core: ghost layers, declared checkpoint fields and their versions, the layering."""

from __future__ import annotations

import ast
import pathlib

import h5py
import numpy as np
import pytest

from soilshock.io.checkpoint import CheckpointError, read_checkpoint, restore_simulation, write_checkpoint
from soilshock.materials import preset
from soilshock.mesh.ghosts import NG
from soilshock.riemann import SideState
from soilshock.riemann import state as Q
from soilshock.solver import Block, Boundary, Region, Region2D, Simulation1D, Simulation2D
from soilshock.solver import godunov2d as G2

TABLE1 = preset("table1")
PACKAGE = pathlib.Path(__file__).resolve().parents[2] / "soilshock"


def _sim1d(left="wall", right="transmitting", n=20, order=1):
    a = SideState(1100.0, u=30.0, s=-2e6)
    b = SideState(1000.0, u=-10.0)
    return Simulation1D("planar", [Block(TABLE1, 0.0, 1.0, n, [Region(0, 0.5, a), Region(0.5, 1, b)])],
                        left=Boundary(left), right=Boundary(right), order=order)


# ---------------------------------------------------------------- ghost layers
def test_1d_ghosts_mirror_a_wall_and_repeat_the_edge_at_a_transmitting_end():
    sim = _sim1d("wall", "transmitting")
    W = sim.cell_data.W
    n = sim.cells
    # left (wall): ghost k is interior cell k - 1 mirrored: u and tau reversed
    for k in range(1, NG + 1):
        src = W[NG + k - 1]
        dst = W[NG - k]
        assert dst[Q.RHO] == src[Q.RHO] and dst[Q.S] == src[Q.S]
        assert dst[Q.U] == -src[Q.U] and dst[Q.TAU] == -src[Q.TAU]
    # right (transmitting): every ghost is the edge cell
    for k in range(1, NG + 1):
        assert np.array_equal(W[NG + n - 1 + k], W[NG + n - 1])
    # ghost faces are the interior ones reflected through the end face
    r = sim.face_data.r
    assert r[NG - 1] == pytest.approx(2 * r[NG] - r[NG + 1])
    assert r[NG + n + 2] == pytest.approx(2 * r[NG + n] - r[NG + n - 2])


def test_1d_ghosts_follow_the_state_after_a_step():
    sim = _sim1d("symmetry", "free")
    sim.run(2e-5)
    W = sim.cell_data.W
    # the ghosts were filled at the start of the last step, from the state before it: fill again and compare
    before = W.copy()
    sim.refresh()
    n = sim.cells
    assert W[NG - 1, Q.U] == -W[NG, Q.U]
    assert np.array_equal(W[NG + n], W[NG + n - 1])
    assert np.array_equal(W[NG:NG + n], before[NG:NG + n])  # the interior is untouched by a refresh


def test_interior_views_share_memory_with_the_kernels_containers():
    sim = _sim1d()
    assert np.shares_memory(sim.W, sim.cell_data.W) and np.shares_memory(sim.rf, sim.face_data.r)
    assert sim.W.shape == (sim.cells, Q.NQ) and sim.rf.shape == (sim.cells + 1,)
    s2 = _sim2d()
    assert np.shares_memory(s2.W, s2.cell_data.W) and np.shares_memory(s2.X, s2.nodes_data.X)
    assert s2.W.shape[:2] == s2.shape and s2.FI.shape[:2] == (s2.shape[0] + 1, s2.shape[1])


def _sim2d(**kw):
    hi = SideState.from_stress(TABLE1, 1100.0, -50e6)
    lo = SideState(1000.0)
    return Simulation2D("planar", TABLE1, (-1.0, 1.0, 12), (0.0, 1.0, 6),
                        [Region2D(-9, 0, -9, 9, hi), Region2D(0, 9, -9, 9, lo)],
                        boundaries={"left": Boundary("wall"), "right": Boundary("transmitting"),
                                    "bottom": Boundary("symmetry"), "top": Boundary("transmitting")}, **kw)


def test_2d_ghost_cells_mirror_walls_and_repeat_transmitting_sides_corners_included():
    sim = _sim2d()
    sim.W[:, :, G2.UX] = np.linspace(1, 2, sim.W.shape[0])[:, None]
    sim.W[:, :, G2.UY] = np.linspace(3, 4, sim.W.shape[1])[None, :]
    sim.W[:, :, G2.SXY] = 1e5
    sim.refresh()
    W = sim.cell_data.W
    nx, ny = sim.shape
    j = NG + 2
    # left wall: mirror, u_x and s_xy reversed
    assert W[NG - 1, j, G2.UX] == -W[NG, j, G2.UX] and W[NG - 2, j, G2.UX] == -W[NG + 1, j, G2.UX]
    assert W[NG - 1, j, G2.SXY] == -W[NG, j, G2.SXY] and W[NG - 1, j, G2.UY] == W[NG, j, G2.UY]
    # right transmitting: the edge cell repeated
    assert np.array_equal(W[NG + nx, j], W[NG + nx - 1, j]) and np.array_equal(W[NG + nx + 1, j], W[NG + nx - 1, j])
    # bottom symmetry: u_y and s_xy reversed; top transmitting: repeated
    i = NG + 3
    assert W[i, NG - 1, G2.UY] == -W[i, NG, G2.UY] and W[i, NG - 1, G2.SXY] == -W[i, NG, G2.SXY]
    assert np.array_equal(W[i, NG + ny], W[i, NG + ny - 1])
    # the corner below the left wall: the bottom's mirror of the left wall's ghost
    assert W[NG - 1, NG - 1, G2.UX] == -W[NG, NG, G2.UX] and W[NG - 1, NG - 1, G2.UY] == -W[NG, NG, G2.UY]
    # ghost nodes: reflections through the boundary node
    X, Y = sim.nodes_data.X, sim.nodes_data.Y
    assert X[NG - 1, j] == pytest.approx(2 * X[NG, j] - X[NG + 1, j])
    assert Y[i, NG - 2] == pytest.approx(2 * Y[i, NG] - Y[i, NG + 2])


# ------------------------------------------------------- declared fields, checkpoints
def test_a_checkpoint_holds_exactly_the_declared_fields_with_their_roles(tmp_path):
    sim = _sim1d()
    sim.run(1e-5)
    path = write_checkpoint(tmp_path / "c.h5", sim, case_text="{}", bookkeeping={})
    with h5py.File(path) as f:
        assert int(f.attrs["format_version"]) == 2
        assert int(f.attrs["fields_version"]) == Simulation1D.FIELDS_VERSION
        assert sorted(f["state"]) == sorted(fs.name for fs in Simulation1D.FIELDS)
        assert f["state/W"].attrs["role"] == "state" and f["state/mid"].attrs["role"] == "constant"
        assert f["state/W"].shape == sim.W.shape   # the interior: ghosts are not stored


def test_restore_is_bit_for_bit_and_refuses_another_case(tmp_path):
    a = _sim1d()
    a.run(1e-5)
    path = write_checkpoint(tmp_path / "c.h5", a, case_text="{}", bookkeeping={})
    a.run(3e-5)
    b = _sim1d()
    restore_simulation(b, read_checkpoint(path))
    b.run(3e-5)
    assert np.array_equal(a.W, b.W) and np.array_equal(a.rf, b.rf) and a.step == b.step
    other = _sim1d(left="symmetry")   # other boundaries: a constant field differs
    with pytest.raises(CheckpointError, match="bc_kind"):
        restore_simulation(other, read_checkpoint(path))
    finer = _sim1d(n=21)
    with pytest.raises(CheckpointError, match="another grid"):
        restore_simulation(finer, read_checkpoint(path))


def test_a_format_1_checkpoint_loads_and_one_without_a_field_is_refused(tmp_path):
    a = _sim1d(order=2)
    a.run(1e-5)
    path = write_checkpoint(tmp_path / "c.h5", a, case_text="{}", bookkeeping={})
    with h5py.File(path, "r+") as f:   # as format 1 wrote it: every array attribute, no fields version
        f.attrs["format_version"] = 1
        del f.attrs["fields_version"]
        f["state"].create_dataset("scratch", data=np.zeros((4, Q.NOUT)))
    a.run(2e-5)
    b = _sim1d(order=2)
    restore_simulation(b, read_checkpoint(path))
    b.run(2e-5)
    assert np.array_equal(a.W, b.W)
    with h5py.File(path, "r+") as f:
        del f["state/cons"]
    with pytest.raises(CheckpointError, match="lacks the fields cons"):
        restore_simulation(_sim1d(order=2), read_checkpoint(path))
    with h5py.File(path, "r+") as f:
        f.attrs["format_version"] = 7
    with pytest.raises(CheckpointError, match="format version 7"):
        read_checkpoint(path)


def test_2d_restore_is_bit_for_bit(tmp_path):
    a = _sim2d()
    a.run(2e-5)
    path = write_checkpoint(tmp_path / "c.h5", a, case_text="{}", bookkeeping={})
    a.run(5e-5)
    b = _sim2d()
    restore_simulation(b, read_checkpoint(path))
    b.run(5e-5)
    assert np.array_equal(a.W, b.W) and np.array_equal(a.FI, b.FI) and a.step == b.step


def test_a_fields_version_3_checkpoint_of_a_2d_run_restores_bit_for_bit(tmp_path):
    """Fields version 4 keeps M, M u_x, M u_y in cons (M s_ij and M rho* are M times W) and the face
    codes in one byte each; a version-3 checkpoint (eight conserved slots, int64 codes) restores."""
    from soilshock.io.checkpoint import CHECKED_ATTRS, _array_digest, _attrs_digest

    a = _sim2d()
    a.run(2e-5)
    path = write_checkpoint(tmp_path / "c.h5", a, case_text="{}", bookkeeping={})
    a_fi = a.FI.copy()
    with h5py.File(path, "r+") as f:   # as version 3 wrote it, its checksums too
        M = a.cons[:, :, :1]
        old = {"cons": np.concatenate([a.cons, M * a.W[:, :, G2.SXX:G2.RHO_STAR + 1]], axis=2),
               "CI": a.CI.astype(np.int64), "CJ": a.CJ.astype(np.int64)}
        for name, F in (("FI", a.FI), ("FJ", a.FJ)):   # the donors' values where version 4 has their fluxes
            fm = F[:, :, G2.F_MASS:G2.F_MASS + 1]
            old[name] = F.copy()
            old[name][:, :, G2.F_TRANSPORT:G2.F_TRANSPORT + 5] = np.divide(
                F[:, :, G2.F_TRANSPORT:G2.F_TRANSPORT + 5], fm, out=np.zeros_like(F[:, :, :5]), where=fm != 0.0)
        for name, arr in old.items():
            attrs = dict(f[f"state/{name}"].attrs)
            del f[f"state/{name}"]
            f.create_dataset(f"state/{name}", data=arr)
            f[f"state/{name}"].attrs.update(attrs)
            f[f"state/{name}"].attrs["sha256"] = _array_digest(arr)
        f.attrs["fields_version"] = 3
        f.attrs["attrs_sha256"] = _attrs_digest({k: f.attrs[k] for k in CHECKED_ATTRS})
    a.run(5e-5)
    b = _sim2d()
    restore_simulation(b, read_checkpoint(path))
    fluxes = slice(G2.F_TRANSPORT, G2.F_TRANSPORT + 5)
    assert np.allclose(b.FI[:, :, fluxes], a_fi[:, :, fluxes], rtol=1e-15, atol=0.0)
    b.run(5e-5)
    assert np.array_equal(a.W, b.W) and np.array_equal(a.cons, b.cons) and a.step == b.step


# --------------------------------------------------------------------- layering
def _imports(path: pathlib.Path) -> set[str]:
    """Modules a file imports (absolute dotted names; relative ones resolved)."""
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    pkg = list(rel.parts[:-1]) if rel.name != "__init__" else list(rel.parts[:-1])
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = pkg[: len(pkg) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            out.add(mod)
            out |= {f"{mod}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return out


def test_no_2d_module_imports_a_1d_module_and_the_core_imports_no_scheme():
    for path in (PACKAGE / "solver" / "godunov2d").glob("*.py"):
        bad = {m for m in _imports(path) if ".godunov1d" in m or ".cross1d" in m}
        assert not bad, f"{path.name} imports {bad}"
    for path in list((PACKAGE / "solver" / "core").glob("*.py")) + list((PACKAGE / "mesh").glob("*.py")):
        bad = {m for m in _imports(path) if any(s in m for s in (".godunov1d", ".godunov2d", ".cross1d"))}
        assert not bad, f"{path.name} imports {bad}"


def test_every_step_kernel_takes_at_most_ten_or_so_parameters():
    """The solver's kernels take named containers, not dozens of arrays (the Riemann layer's scalar
    functions are pure functions of the two sides' scalars and are not counted)."""
    for path in (PACKAGE / "solver").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef) and any(
                    "njit" in ast.unparse(d) or "unmanaged" in ast.unparse(d) for d in node.decorator_list):
                assert len(node.args.args) <= 10, f"{path.name}:{node.name} takes {len(node.args.args)} parameters"


# ------------------------------------------------------------------ kernel cache
def test_the_kernel_cache_follows_every_kernel_source(tmp_path):
    """numba checks only the file of the function it compiled; soilshock's cache folder is named
    after all kernel sources, so an edit of a callee in another file (an EOS, a decay) is never
    served stale code."""
    import shutil

    from soilshock import kernel

    root = tmp_path / "soilshock"
    root.mkdir()
    shutil.copy(PACKAGE / "kernel.py", root / "kernel.py")
    for d in ("materials", "riemann", "mesh", "solver"):
        shutil.copytree(PACKAGE / d, root / d, ignore=shutil.ignore_patterns("__pycache__"))
    before = kernel._sources_digest(root)
    assert before == kernel._sources_digest(PACKAGE)
    eos = root / "materials" / "eos" / "linear.py"
    eos.write_text(eos.read_text() + "\n# an edit\n")
    assert kernel._sources_digest(root) != before
    (root / "io").mkdir()   # files outside the kernels do not matter
    (root / "io" / "x.py").write_text("x = 1\n")
    eos.write_text(eos.read_text().replace("\n# an edit\n", ""))
    assert kernel._sources_digest(root) == before
    assert kernel.CACHE_DIR is None or kernel.CACHE_DIR.endswith(before)


#: a kernel apart and its caller (the modules of the two tests below)
_FAR_NEAR = """
import numpy as np
from soilshock.kernel import unmanaged_apart, unmanaged_entry

@unmanaged_apart
def far(x, out):
    out[0] = 2.0 * x[0] + x[1]
    return out[0] > 0.0

@unmanaged_entry
def near(x, out):
    ok = far(x, out)
    return out[0] + (1.0 if ok else -1.0)
"""

_APART_MODULE = _FAR_NEAR + """
if __name__ == "__main__":
    out = np.zeros(1)
    print(near(np.array([1.5, 0.25]), out), near.stats.cache_hits.get(near.signatures[0], 0))
    if not near.stats.cache_hits:
        ir = near.inspect_llvm(near.signatures[0])   # (the callee's address is read from its slot)
        print("apart" if "soilshock_slot_far_" in ir else "linked")
    print(far(np.array([1.0, -3.0]), out))   # from Python: the twin with numba's Python wrapper
"""


def _module_runner(tmp_path, name: str, source: str):
    """A function that runs the module ``source`` (written as tmp_path/name.py) in a fresh Python process
    with its own numba cache in tmp_path, and returns what it printed, split into words."""
    import os
    import subprocess
    import sys

    (tmp_path / f"{name}.py").write_text(source)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
           "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])}

    def run():
        out = subprocess.run([sys.executable, str(tmp_path / f"{name}.py")], env=env, capture_output=True,
                             text=True, check=True)
        return out.stdout.split()
    return run


def test_a_kernel_apart_is_called_by_address_and_cached(tmp_path):
    """``unmanaged_apart``: the caller holds no copy of the callee's code (it calls the address in a
    slot), and the caller loaded from the cache in a new process finds the callee's address; the
    callee (compiled without numba's Python wrapper) still runs when called from Python."""
    run = _module_runner(tmp_path, "apart_mod", _APART_MODULE)
    first = run()
    assert first == ["4.25", "0", "apart", "False"]
    second = run()                   # the caller and the callee loaded from the cache
    assert second == ["4.25", "1", "False"]


_BACKGROUND_KERNELS = _FAR_NEAR

_BACKGROUND_MODULE = """
import sys
import numpy as np
from numba import types
from soilshock import kernel
from bg_kernels import far, near

V = types.float64[::1]
declared = types.int64 if "wrong" in sys.argv else types.boolean
if "unimportable" in sys.argv:   # a kernel the background process cannot import: it fails at once
    far.py_func.__module__ = "no_such_module"
started = kernel.compile_in_background([[(far, (V, V), declared)]], workers=1)
try:
    r = near(np.array([1.5, 0.25]), np.zeros(1))
except RuntimeError as e:
    print("refused", "declared" in str(e))
    raise SystemExit
code = kernel._WORKERS[0][0].wait() if kernel._WORKERS else "-"
print(started, r, code, far.stats.cache_hits.get((V, V), 0), far.stats.cache_misses.get((V, V), 0))
"""


def test_a_kernel_apart_compiles_in_a_background_process_and_its_callers_meanwhile(tmp_path):
    """``kernel.compile_in_background``: the caller is compiled from the callee's declared signature
    while another process compiles the callee into the cache; the callee is then loaded from the cache
    (a cache hit, no compile here) and the result is the one of the kernels compiled here.  A second
    run finds everything cached and starts no process.  A wrong declared return type is refused, and a
    background process that fails leaves the compile to this one."""
    (tmp_path / "bg_kernels.py").write_text(_BACKGROUND_KERNELS)
    run = _module_runner(tmp_path, "bg_mod", _BACKGROUND_MODULE)
    assert run() == ["1", "4.25", "0", "1", "0"]
    assert run() == ["0", "4.25", "-", "1", "0"]        # (far loaded from the cache, no process)
    import shutil
    shutil.rmtree(tmp_path / "cache")
    assert _module_runner(tmp_path, "bg_mod2", _BACKGROUND_MODULE.replace(
        '"wrong" in sys.argv', "True"))() == ["refused", "True"]
    shutil.rmtree(tmp_path / "cache")
    # the background process fails (exit code 1): this process compiles the callee itself (a cache miss)
    assert _module_runner(tmp_path, "bg_mod3", _BACKGROUND_MODULE.replace(
        '"unimportable" in sys.argv', "True"))() == ["1", "4.25", "1", "0", "1"]


_SPECIALISED_MODULE = """
from soilshock.kernel import specialised, unmanaged, unmanaged_apart, unmanaged_entry

KINDS = (0, 1)

@unmanaged
def heavy(x):
    return 2.0 * x

@unmanaged_apart
def light(x):
    return x + 1.0

@unmanaged
def pick(k, x):
    if k == 0:
        if 0 in KINDS:
            return heavy(x)
        return -1.0          # a kind left out: the caller sees it fail
    if 1 in KINDS:
        return light(x)
    return -2.0

@unmanaged_entry
def top(k, x):
    return pick(k, x)

if __name__ == "__main__":
    only1 = specialised(top, KINDS=(1,))
    print(only1(1, 3.0), only1(0, 3.0), len(heavy.overloads), only1.stats.cache_hits.get(only1.signatures[0], 0))
    print(top(0, 3.0), top(1, 3.0), len(heavy.overloads))   # the generic kernel: every kind
"""


def test_a_specialised_kernel_compiles_only_its_kinds_and_is_cached(tmp_path):
    """``kernel.specialised``: a copy of a kernel with a module constant replaced, in it and in the
    kernels it calls; the branches the constant rules out are not compiled (a kind left out takes
    the failing branch), the generic kernel keeps every kind, and the copy (its callee apart too)
    is loaded from its own cache files in a new process."""
    run = _module_runner(tmp_path, "spec_mod", _SPECIALISED_MODULE)
    assert run() == ["4.0", "-1.0", "0", "0", "6.0", "4.0", "1"]
    # the copy loaded from the cache (and the generic one, whose cached code holds heavy's)
    assert run() == ["4.0", "-1.0", "0", "1", "6.0", "4.0", "0"]


def test_step_call_resolves_once_and_follows_new_containers():
    """StepCall (core/stepcall.py) calls the compiled version directly while the containers are the same
    objects, and goes back to numba's dispatcher for new ones; the results are the dispatcher's."""
    import numpy as np
    from numba import njit

    from soilshock.solver.core.stepcall import StepCall

    @njit
    def step(prm, a, b):
        a[0] += prm[0] * b[0]
        return a[0]

    a, b = np.zeros(1), np.ones(1)
    call = StepCall(step)
    assert call((2.0, 1), a, b) == 2.0
    assert call._entry is not None
    assert call((3.0, 1), a, b) == 5.0          # the direct call
    a2 = np.zeros(2, dtype=np.int64)              # other containers, another type: the dispatcher again
    assert call((1.0, 1), a2, b) == 1
    assert call._containers[0] is a2
    assert call((1.5, 1), a, b) == 6.5
    with np.testing.assert_raises(Exception):     # a wrong type still meets numba's type check
        call(("x", 1), a, b)


def test_step_call_step_checks_the_rest_by_identity_and_follows_a_new_rest():
    """StepCall.step (the 1D step's call): the parameters' rest checked by identity while it stays, a new
    rest (or one of other types) and a generic call in between go through the full check again."""
    from typing import NamedTuple

    import numpy as np
    from numba import njit

    from soilshock.solver.core.stepcall import StepCall

    class P(NamedTuple):
        dt: float
        k: int

    @njit
    def step(prm, a):
        a[0] += prm.dt * prm.k
        return a[0]

    a = np.zeros(1)
    call = StepCall(step)
    rest = (2,)
    assert call.step(P, 1.0, rest, (a,)) == 2.0
    assert call._rest is rest and call._entry is not None
    assert call.step(P, 0.5, rest, (a,)) == 3.0      # the direct call
    assert call.step(P, 1.0, (3,), (a,)) == 6.0      # a new rest: the full check, then kept
    assert call._rest == (3,)
    assert call(P(1.0, 1.0), a) == 7.0              # a call of other types resolves anew ...
    assert call._rest is None                        # ... and forgets the rest resolved before
    assert call.step(P, 1.0, rest, (a,)) == 9.0      # the full check again, with the right types
    a2 = np.zeros(1)
    assert call.step(P, 1.0, rest, (a2,)) == 2.0     # other containers: not the direct call's
    assert call._containers[0] is a2
    with np.testing.assert_raises(Exception):        # a wrong type still meets numba's type check
        call.step(P, 1.0, ("x",), (a,))


def _face_codes_one_by_one(mid, bc_kind):
    """The face codes face by face, as the set-up computed them before it took whole arrays."""
    import numpy as np

    from soilshock.mesh.grid2d import BOTTOM, FACE_FLOW, FACE_INTERFACE, FACE_NONE, LEFT, RIGHT, TOP
    from soilshock.riemann import boundary as B

    nx, ny = mid.shape
    out = []
    for shape, step, k_lo, k_hi in (((nx + 1, ny), (1, 0), LEFT, RIGHT), ((nx, ny + 1), (0, 1), BOTTOM, TOP)):
        C, S, V = np.full(shape, FACE_NONE), np.zeros(shape, dtype=np.int64), np.full(shape, -1)
        for i in range(shape[0]):
            for j in range(shape[1]):
                lo, hi = (i - step[0], j - step[1]), (i, j)
                a = None if min(lo) < 0 else mid[lo]
                b = None if hi[0] >= nx or hi[1] >= ny else mid[hi]
                if a is None or b is None:
                    cell, side, k = (b, -1, k_lo) if a is None else (a, 1, k_hi)
                    if cell >= 0:
                        C[i, j], S[i, j], V[i, j] = bc_kind[k], side, k
                elif (a < 0) != (b < 0):
                    C[i, j], S[i, j] = B.FREE, (1 if b < 0 else -1)
                elif a >= 0:
                    C[i, j] = FACE_FLOW if a == b else FACE_INTERFACE
        out += [C, S, V]
    return out


def test_face_codes_equal_the_face_by_face_rule():
    import numpy as np

    from soilshock.mesh.grid2d import face_codes

    rng = np.random.default_rng(7)
    for _ in range(100):
        mid = rng.integers(-1, 3, tuple(rng.integers(1, 7, 2)))
        bc = rng.integers(0, 9, 4)
        for got, want in zip(face_codes(mid, bc), _face_codes_one_by_one(mid, bc)):
            assert np.array_equal(got, want) and got.flags.c_contiguous


def test_cells_take_the_first_region_that_holds_their_centre():
    """The 2D set-up's regions (whole arrays): overlapping regions, a void, the slide line's empty row,
    and the errors of a cell in no region and of a region without a state."""
    import numpy as np
    import pytest

    from soilshock.materials import preset
    from soilshock.riemann import SideState
    from soilshock.solver.godunov2d import Region2D, Simulation2D

    sand, steel = preset("sand"), preset("steel")
    a, b = SideState(1700.0, u=3.0), SideState(7850.0, u=-5.0)
    regions = [Region2D(0.0, 0.5, 0.0, 0.5, b, material=steel), Region2D(0.25, 1.0, 0.25, 1.0, None, void=True),
               Region2D(0.0, 1.0, 0.0, 1.0, a)]
    sim = Simulation2D("planar", sand, (0.0, 1.0, 8), (0.0, 1.0, 8), regions, motion="surfaces")
    xc = (np.arange(8) + 0.5) / 8
    X, Y = np.meshgrid(xc, xc, indexing="ij")
    want = np.where((X < 0.5) & (Y < 0.5), 1, np.where((X >= 0.25) & (Y >= 0.25), -1, 0))
    assert np.array_equal(sim.mid, want)
    assert np.all(sim.W[want == 1][:, 0] == 7850.0) and np.all(sim.W[want == 0][:, 0] == 1700.0)
    with pytest.raises(ValueError, match=r"cell \(4, 0\) .* lies in no region"):
        Simulation2D("planar", sand, (0.0, 1.0, 8), (0.0, 1.0, 8), [Region2D(0.0, 0.5, 0.0, 1.0, a)])
    with pytest.raises(ValueError, match="a state is needed"):
        Simulation2D("planar", sand, (0.0, 1.0, 8), (0.0, 1.0, 8), [Region2D(0.0, 1.0, 0.0, 1.0, None)])


def test_a_fields_version_2_checkpoint_of_sand_loads_and_other_parameters_are_refused(tmp_path):
    """Fields version 3 packs the sand's power law at rho1 into its table row (eos/sand.py PACKED);
    a checkpoint of version 2 held zeros there and matches its case on the parameters alone."""
    from soilshock.io.checkpoint import CHECKED_ATTRS, _array_digest, _attrs_digest
    from soilshock.materials import layout as L
    from soilshock.materials import preset

    sand = preset("sand")
    assert sand.params[L.P7] > 0.0   # packed: p of the power law at rho1

    def make(**kw):
        return Simulation1D("planar", [Block(preset("sand", **kw), 0.0, 1.0, 20,
                                             [Region(0, 0.5, SideState(1900.0, u=30.0)), Region(0.5, 1, SideState(1800.0))])],
                            left=Boundary("wall"), right=Boundary("transmitting"))
    a = make()
    a.run(2e-5)
    path = write_checkpoint(tmp_path / "c.h5", a, case_text="{}", bookkeeping={})
    def rewrite(version, zero_packed):   # as that version wrote it, its checksums too
        with h5py.File(path, "r+") as f:
            f.attrs["fields_version"] = version
            if zero_packed:
                m = f["state/mats"][...]
                m[:, L.P7] = 0.0
                m[:, L.P8] = 0.0
                f["state/mats"][...] = m
                f["state/mats"].attrs["sha256"] = _array_digest(m)
            f.attrs["attrs_sha256"] = _attrs_digest({k: f.attrs[k] for k in CHECKED_ATTRS})

    rewrite(2, True)
    a.run(4e-5)
    b = make()
    restore_simulation(b, read_checkpoint(path))
    b.run(4e-5)
    assert np.array_equal(a.W, b.W) and a.step == b.step
    with pytest.raises(CheckpointError, match="mats"):   # another sand: its parameters differ
        restore_simulation(make(power_modulus=2.5e9), read_checkpoint(path))
    rewrite(3, False)   # version 3 with the packed slots zero: another table
    with pytest.raises(CheckpointError, match="mats"):
        restore_simulation(make(), read_checkpoint(path))


# ------------------------------------------------------------------ exact sums (core/exactsum.py)
def test_exact_sums_are_the_exactly_rounded_sums_for_any_partition_and_threads():
    """The 2D totals' sums equal math.fsum (the exactly rounded sum) for values of every magnitude and
    sign, subnormals and cancellations included, and are the same to the last bit for any split of the
    cells (MPI tiles) and any number of chunks (threads); np.sum is not."""
    import math

    import numpy as np

    from soilshock.solver.core.exactsum import exact_sums, partial_sums, rounded

    rng = np.random.default_rng(3)
    a = rng.standard_normal((37, 23, 5)) * 10.0 ** rng.integers(-300, 300, (37, 23, 5))
    a[3, 4, 0], a[5, 6, 1], a[7, 8, 2] = 5e-324, -2.5e-320, 0.0
    a[9, 10, 0] = 1e300                    # a big value and its negative: what is left is the small ones
    a[11, 12, 0] = -1e300
    fsums = [math.fsum(a[:, :, k].ravel()) for k in range(3)]
    assert exact_sums(a, 3) == fsums
    assert any(float(a[:, :, k].sum()) != fsums[k] for k in range(3))   # (the test can tell)
    for chunks in (2, 5, 37):
        assert exact_sums(a, 3, chunks) == fsums
    for cut in (1, 18, 36):
        assert rounded(partial_sums(a[:cut], 3) + partial_sums(a[cut:], 3, 3)) == fsums
    view = np.zeros((41, 27, 8))
    view[2:-2, 2:-2, :5] = a                # an interior view with ghost layers, as the totals read
    assert exact_sums(view[2:-2, 2:-2], 3) == fsums
    same = np.full((600, 3, 1), 0.1)        # one exponent in a row: the significands summed first (> 512)
    assert exact_sums(same, 1) == [math.fsum(same.ravel())]
    assert exact_sums(np.array([1e16, 1.0, -1e16]).reshape(3, 1, 1), 1) == [1.0]
    assert exact_sums(np.array([1.7e308, 1.7e308]).reshape(2, 1, 1), 1) == [math.inf]
    assert exact_sums(np.array([1.0, np.nan, np.inf, 2.0]).reshape(4, 1, 1), 1) == [3.0]   # non-finite: left out
