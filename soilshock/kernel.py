"""The numba decorators of soilshock's kernels (one place for their options, and for their cache).

``kernel``: an ordinary compiled function (``@njit(cache=True)``);
``inline_kernel``: one LLVM inlines into its callers (numba's
``forceinline``: LLVM's ``alwaysinline``).  It is compiled once, as a function
of its own, and inlined where it is called when the caller's module is
optimized.  (numba's own inlining, ``inline="always"``, copies the function's
IR into every call site before typing: each copy is typed and lowered anew,
with every kernel it inlines in turn; it made most of the compile time of a
first run: default 1D case ~30 -> ~25 s, first 2D run ~58 -> ~42 s of user
time, for the same step speed.)  Every kernel is a :class:`Kernel`, which
compiles once per argument types, not once per literal value of a constant
argument.  Every kernel is cached in :data:`CACHE_DIR`, one folder per state of
the kernel sources (see :func:`_choose_cache_dir` for why).

numba compiles a function's whole tree of callees into its own machine code
(it links in their modules and optimizes the whole): a kernel between a step
and a decay is one more copy of the decay's code to optimize and generate.
So the thin layers that only pick a kernel and call it (the decay and
boundary dispatches) are ``unmanaged_inline``: numba inlines them, and the
decays they call stay calls (with the two fixed specialisations below:
default 1D case 28.4 -> 23.8 s, first 2D run 44.2 -> 39.9 s of user time for
a first run).  (The 1D general decay inlined too compiled no faster, and its
code in the sweep's loop made the linearized 1D step 2-3 % slower.)  No kernel has numba's C-callable
wrapper (``no_cfunc_wrapper``: nothing takes their address).

``forceinline`` is set on every kernel, True or False: numba passes a
caller's setting on to the callees it compiles for it that do not set their
own, and a big callee (a decay) inlined everywhere would be compiled into
every caller.

``unmanaged``: a compiled function that allocates no arrays: the equations
of state, strength and plastic return (they read parameter vectors) and the
1D step (it updates the arrays it is given).  It is compiled without numba's
reference counting (``_nrt=False``).  A numba function increfs its
array arguments on entry and decrefs them on exit; where the pair survives
numba's pruning (a function that calls another with the same array) each
call costs two atomic operations, and an atomic operation drains the store
buffer of a kernel that writes a lot: in the 1D step these calls were most
of the time of a cell update (measured: benchmarks/bench_godunov1d.py,
docs/verification.md).  Such a function cannot create arrays; numba refuses
to compile one that tries.

Every kernel a step calls (the decays, their boundary forms and sampling,
the face and cell helpers) is unmanaged itself, not only the step.  A
callee compiled first from elsewhere -- the nonlinear decay from a test or
from ``soilshock riemann`` -- is cached and reused by the step as it was
compiled: when that was with reference counting, the 1D nonlinear step ran
13 % slower, depending on what had been compiled first.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from pathlib import Path

import numba
from numba import njit
from numba.core import config as _numba_config
from numba.core import types as _types
from numba.core.registry import CPUDispatcher

#: the folders whose sources the compiled kernels are made of
_KERNEL_SOURCES = ("kernel.py", "materials", "riemann", "mesh", "solver")
#: cache folders of other sources kept beside the current one (the newest)
_KEEP_OLD_CACHES = 3


def _sources_digest(root: Path | None = None) -> str:
    """A digest of every kernel source file under ``root`` (the package) and of numba's version."""
    root = Path(__file__).resolve().parent if root is None else Path(root)
    h = hashlib.sha1(numba.__version__.encode())
    for entry in _KERNEL_SOURCES:
        path = root / entry
        for f in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _choose_cache_dir() -> str | None:
    """The folder of the compiled kernels: one per state of the kernel sources.

    numba's own cache checks only the file of the function it compiled: a
    step kernel cached before an edit of a function it inlines from another
    file (a decay, an EOS) would go on running the old code.  So the cache of
    soilshock's kernels lives in a folder named after a digest of all their
    sources, under ``$NUMBA_CACHE_DIR`` or the user's cache folder
    (``$XDG_CACHE_HOME`` or ``~/.cache``): any change of a kernel source
    compiles afresh, once.  Older folders beyond the newest few are removed.
    None (numba's default) if no folder can be written.
    """
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "soilshock")
    for root in (base, os.path.join(tempfile.gettempdir(), f"soilshock-numba-{os.getuid()}")):
        folder = os.path.join(root, f"kernels-{_sources_digest()}")
        try:
            os.makedirs(folder, exist_ok=True)
            probe = os.path.join(folder, f".probe-{os.getpid()}")
            with open(probe, "w"):
                pass
            os.remove(probe)
        except OSError:
            continue
        _prune(root, folder)
        return folder
    return None


def _prune(root: str, current: str) -> None:
    try:
        old = sorted((p for p in Path(root).glob("kernels-*") if str(p) != current),
                     key=lambda p: p.stat().st_mtime, reverse=True)
        for p in old[_KEEP_OLD_CACHES:]:
            shutil.rmtree(p, ignore_errors=True)
    except OSError:
        pass


CACHE_DIR = _choose_cache_dir()


class Kernel(CPUDispatcher):
    """numba's dispatcher, compiling for the plain types of its arguments when called from a kernel.

    numba types a constant argument in a call from compiled code as a literal
    (``f(x, -1)``, ``g(..., True)``, a tuple ``(a, -1, r, 0.0)``) and compiles
    the callee once for every literal value (numba 0.68): the 2D slide line's
    pair kernel was compiled 8 times, ~43 s of a first 2D run's compile.  Here
    the callee is compiled once for the non-literal types (int64, bool, the
    tuple of those), which the literal arguments convert to.  (Calls from
    Python never see literals.)
    """

    def get_call_template(self, args, kws):
        return super().get_call_template(tuple(_types.unliteral(a) for a in args),
                                         {k: _types.unliteral(v) for k, v in kws.items()})


def _jit(fn, **options):
    """``njit(cache=True, **options)(fn)`` with its cache in :data:`CACHE_DIR` (numba's global
    setting is changed only while the function is decorated), as a :class:`Kernel`."""
    saved = _numba_config.CACHE_DIR
    if CACHE_DIR is not None:
        _numba_config.CACHE_DIR = CACHE_DIR
    try:
        d = njit(cache=True, no_cfunc_wrapper=True, **options)(fn)
        d.__class__ = Kernel  # (numba's decorator takes no dispatcher class; Kernel adds no state)
        return d
    finally:
        _numba_config.CACHE_DIR = saved


def kernel(fn):
    """Compile ``fn`` as an ordinary (reference-counted) kernel."""
    return _jit(fn, forceinline=False)


def inline_kernel(fn):
    """Compile ``fn`` as a kernel that LLVM inlines into every kernel that calls it (see the module docstring).

    Without reference counting, as ``unmanaged``: it allocates no arrays.
    """
    return _jit(fn, _nrt=False, forceinline=True)


def unmanaged(fn):
    """Compile ``fn`` as a kernel without reference counting (see the module docstring)."""
    return _jit(fn, _nrt=False, forceinline=False)


def unmanaged_parallel(fn):
    """``unmanaged``, with numba's ``prange`` loops run on threads (``parallel=True``).

    For the loops of a step whose iterations are independent (the 2D face
    passes and corrector over the grid's columns, the 1D sweep's chunks): the
    result is the same for any number of threads, which
    ``numba.set_num_threads`` sets.  A ``prange`` body must write through
    local arrays or call a (non-inlined) function that writes: numba 0.68's
    parallel loops lose the writes made through a NamedTuple's fields in
    their own body (``c.a[i] = x`` in the loop does nothing), so the bodies
    here are calls.
    """
    return _jit(fn, _nrt=False, parallel=True, forceinline=False)


def unmanaged_inline(fn):
    """``unmanaged``, and inlined by numba (at its IR level) into every kernel that calls it.

    For a thin layer that picks a kernel and calls it (the decay dispatch, the boundary forms'
    dispatch): retyped at each call site, which costs little, it saves a
    function that would hold another copy of the code of the kernels it calls (module
    docstring).  And for the loading curve of each EOS kind (``materials/eos/NAME.py``): each
    is its own function, but the dispatch that picks one must compile as if their bodies were
    written in it.  Left to LLVM, the calls from the dispatch were not inlined and the sand's curve cost
    a call more per evaluation (benchmarks/bench_riemann_kernels.py: 70 -> 108 ns for the
    linearized decay of sand at rest).  Called from Python, such a function compiles as usual.
    """
    return _jit(fn, _nrt=False, inline="always", forceinline=False)
