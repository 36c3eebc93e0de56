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
a first run).  (The 1D interior decay's loading is inlined into the sweep
(``godunov1d.kernels._interior_decay``), the decay itself a call: apart, the
call passed the step's containers, some 190 words a face, and the nonlinear
1D step was 15-20 % slower; its end faces' boundary forms stay apart.)  No kernel has numba's C-callable
wrapper (``no_cfunc_wrapper``).

``unmanaged_apart``: a kernel whose code is never linked into a caller's.  Its
callers call its machine code by address: numba's own call (``user_function``
in numba/core/imputils.py: declare the callee, link its library) is replaced,
for each compiled version of the kernel, by a call through a word of the
process (a *slot*, :class:`_Slot`) that holds the address.  The callers' code
reads the word through an external LLVM global (``soilshock_slot_<name>_<digest
of the signature>``) that is resolved to the process's word when their code is
loaded (``llvm.add_symbol``): it holds no address and is cached like any
other.  The slots are recorded in the cache folder (``slots/``: the kernel
and the signature) and declared when this module is imported and again before each compile or
load (another process may have recorded new ones since: an MPI rank), so a cached
caller finds its words as it is loaded; :class:`Kernel` fills the words of
every version it compiles or loads from the cache (compiling or loading the
callees).  For the big kernels called from several levels (the decays, their
boundary forms and sampling, the nonlinear decay's big parts, the 2D face
lines (with the face's flux inlined), row passes and slide line, the ghost fills, the 1D
reconstruction): each is optimized and generated once instead of once more
in every kernel above it (the CPU time of a first run with an empty cache:
default 1D case 24.8, 27.1 -> 20.2, 20.9 s, the 31 x 40 plate 47.9, 50.1 ->
31.6, 30.2 s).  ``unmanaged_apart_entry`` is the same with numba's Python
wrapper, for a kernel Python calls too (the first-order 1D step, which
``godunov_step_order2`` calls by address after the reconstruction: a
first-order run compiles no reconstruction).  An indirect call costs about
what a direct one does, but a kernel apart is never inlined: the small
kernels of a cell's or a face's update stay ``unmanaged`` (everything apart
made the linearized 1D step about 2x slower), and so do the EOS functions
(the EOS curves apart made the nonlinear decay of sand 2.4x slower).  A numba function that calls a kernel apart must be a
:class:`Kernel` itself: a plain ``njit(cache=True)`` one loaded from its
cache would not fill the slots (it stops with "kernel ... not loaded").

The kernels LLVM inlines, those apart and the ``unmanaged`` helpers are only
called from compiled code: they are compiled without numba's Python wrapper
(``no_cpython_wrapper``, as numba compiles its own ``@overload`` functions),
the code that unpacks every argument from Python objects -- for the named
containers of arrays of a 2D kernel, half of its module (:class:`_InternalKernel`;
the optimized modules of the plate's first run 8.1 -> 6.3 MB of IR, its compile
some 2-3 s shorter, the 1D one unchanged; with the kernels apart, against the
code before them: default 1D case 27.0, 23.3 -> 18.9, 17.1 s, the plate 45.0,
43.8 -> 25.1, 26.1 s of CPU time).  Called from Python (a test, a material's
curve), such a kernel runs a twin compiled with the wrapper, cached apart; a
kernel that Python and kernels both call in a run (``pressure_c2``, a step that
:class:`~soilshock.solver.core.stepcall.StepCall` resolves) is ``unmanaged_entry``,
compiled once with its wrapper.  The kernels LLVM inlines and the ``unmanaged``
helpers generate no machine code of their own either (:class:`_LinkedOnlyLibrary`):
nothing runs it, their callers link their optimized module and generate the
code there (the default 1D run's compile 13.8-15.1 -> 12.2-12.7 s with the
wrapper gone from the helpers).  Without the wrapper, which called it too, LLVM
inlines a helper into its callers more often (the nonlinear decay's module 146
-> 125 calls); the decays ran as fast or 1-3 % faster.

A kernel can be compiled for the kinds one case uses (:func:`specialised`): a
module constant such as ``riemann.boundary.BOUNDARY_FORMS`` lists the kinds,
``if STRESS in BOUNDARY_FORMS:`` guards the call of each kind's kernel, and
numba drops the branch of a constant condition before it types the function,
so a kind left out is never compiled (the 1D step: its boundary forms and its
decay solver, ``godunov1d.kernels.for_case``).  And Python's cyclic collector
is off while a tree of kernels compiles (:meth:`Kernel.compile`).  On a first run the biggest
kernels apart (the decays) can compile in background processes while this one compiles their
callers from their declared signatures (:func:`compile_in_background`).

``forceinline`` is set on every kernel, True or False: numba passes a
caller's setting on to the callees it compiles for it that do not set their
own, and a big callee (a decay) inlined everywhere would be compiled into
every caller.

``unmanaged`` (and ``unmanaged_entry``): a compiled function that allocates no arrays: the equations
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

import ctypes
import gc as _gc
import hashlib
import importlib
import os
import pickle
import shutil
import tempfile
from pathlib import Path
from types import FunctionType as _FunctionType

import numba
from llvmlite import binding as _llvm
from llvmlite import ir as _ir
from numba import njit
from numba.core import cgutils
from numba.core import config as _numba_config
from numba.core import imputils as _imputils
from numba.core.caching import IndexDataCacheFile as _IndexDataCacheFile
from numba.core import event as _event
from numba.core import sigutils as _sigutils
from numba.core import types as _types
from numba.core import typing as _typing
from numba.core.registry import CPUDispatcher
from numba.core.codegen import JITCodeLibrary as _JITCodeLibrary
from numba.core.compiler import Compiler as _Compiler
from numba.core.compiler_lock import require_global_compiler_lock as _require_lock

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


#: True while a compile runs with the cyclic collector off (Kernel.compile)
_GC_PAUSED = False
#: the depth of Kernel.compile calls outside the collector's pause (0: no compile of this process runs)
_COMPILE_DEPTH = 0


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

    def compile(self, sig):
        global _GC_PAUSED, _COMPILE_DEPTH
        # the slots another process recorded since this one started (an MPI rank, a test's subprocess,
        # a second run): a caller it cached reads them, and they must be declared before its code loads
        _declare_recorded_slots()
        if _GC_PAUSED:   # a kernel compiled (or loaded) for the one being compiled: its young garbage
            known = len(self.overloads)
            try:
                return super().compile(sig)
            finally:
                if len(self.overloads) != known:   # (not for a call typed again: a look-up)
                    _gc.collect(1)
        _COMPILE_DEPTH += 1
        try:
            entry = self._compile_collecting(sig)
        finally:
            _COMPILE_DEPTH -= 1
        if _COMPILE_DEPTH == 0 and _UNFILLED:
            # the code compiled reads the slots of kernels a background process compiles: they are
            # filled before any of it can run (Python runs it once this returns)
            _fill_background_slots()
        return entry

    def _compile_collecting(self, sig):
        global _GC_PAUSED
        if not _gc.isenabled():   # (a program that runs without the collector)
            return super().compile(sig)
        # Python's cyclic collector off while numba compiles: its full collections scanned every object
        # of the process again and again (default run 10.9-11.7 -> 10.0-10.4 s, the first 2D run
        # 24.4 -> 21.7 s); the young generations are collected after each kernel, so the peak memory
        # stays what it was (327 MB for the default run, against 382 MB with no collection at all)
        _gc.disable()
        _GC_PAUSED = True
        try:
            return super().compile(sig)
        finally:
            _GC_PAUSED = False
            _gc.enable()

    def get_call_template(self, args, kws):
        args = tuple(_types.unliteral(a) for a in args)
        kws = {k: _types.unliteral(v) for k, v in kws.items()}
        if _BACKGROUND and not kws and args not in self.overloads:
            job = _BACKGROUND.get((self, args))
            if job is not None:   # typed from its declared signature: its code is compiled in the background
                pysig, args = self._compiler.fold_argument_types(args, kws)
                template = _typing.make_concrete_template(
                    f"CallTemplate({self.py_func.__name__})", key=self.py_func.__name__,
                    signatures=[job.signature] + self.nopython_signatures)
                return template, pysig, args, {}
        return super().get_call_template(args, kws)

    def get_overload(self, sig):
        args = tuple(_sigutils.normalize_signature(sig)[0])
        if _BACKGROUND and args not in self.overloads:
            job = _BACKGROUND.get((self, args))
            if job is not None:   # (the key of the call through its slot, _Background)
                return job.key
        return super().get_overload(sig)

    def add_overload(self, cres):
        super().add_overload(cres)
        _fill_slots_of(cres.library)  # (compiled or loaded from the cache: the callees it calls by address)
        if getattr(self, "_by_address", False) and CACHE_DIR is not None:
            _call_by_address(self, cres)


class _InternalKernel(Kernel):
    """A kernel compiled without numba's Python wrapper (``no_cpython_wrapper``), as numba compiles
    its own ``@overload`` functions: one LLVM inlines and one apart, which only compiled code
    calls.  The wrapper unpacks every argument from Python objects (for the named containers of
    arrays, half the code of a 2D kernel).  A call from Python (a test) goes to a twin compiled
    with the wrapper, cached in files of its own (``NAME-python``)."""

    def __call__(self, *args, **kws):
        twin = self.__dict__.get("_python_twin")
        if twin is None:
            twin = self._python_twin = _jit(self.py_func, twin_of=self, spec=self._spec, **self._twin_options)
        return twin(*args, **kws)


class _LinkedOnlyLibrary(_JITCodeLibrary):
    """The code library of a kernel whose own machine code nothing runs: one LLVM inlines
    (``inline_kernel``) or a helper that stays a call (``unmanaged``), which only compiled code calls.

    Its callers link its optimized module into theirs (numba's ``add_linking_library``) and
    generate the code there; numba's own library would also generate its machine code (MCJIT's
    ``finalize_object``), for nothing.  :meth:`finalize` does what numba's does up to that point --
    links the modules of its callees, optimizes the whole -- and keeps that module for linking
    (``_shared_module``, its functions ``linkonce_odr`` as numba's ``_get_module_for_linking`` makes
    them); what this process loads is a module with only the function's environment word (numba
    writes the environment's address into it, ``set_env``), a few bytes of machine code.  The
    cache stores the two as numba stores any library (the object code and the module for
    linking) and loads them unchanged.
    """

    def finalize(self):
        _require_lock()
        self._raise_if_finalized()
        seen = set()
        for library in self._linking_libraries:   # (as CPUCodeLibrary.finalize)
            if library not in seen:
                self._reload_init.update(library._reload_init)
                seen.add(library)
                self._final_module.link_in(library._get_module_for_linking(), preserve=True)
        self._optimize_final_module()
        mod = self._final_module
        for fn in mod.functions:
            if not fn.is_declaration and fn.linkage == _llvm.Linkage.external:
                fn.linkage = "linkonce_odr"
        self._shared_module = mod
        env = self._codegen._create_empty_module(self.name)
        for gv in mod.global_variables:
            if gv.name.startswith("_ZN08NumbaEnv") and not gv.is_declaration:
                g = _ir.GlobalVariable(env, cgutils.voidptr_t, name=gv.name)
                g.linkage = "common"
                g.initializer = cgutils.get_null_value(g.type.pointee)
        self._final_module = _llvm.parse_assembly(str(env))
        self._final_module.name = mod.name
        self._finalize_final_module()


class _LinkedOnlyCompiler(_Compiler):
    """numba's compiler, with a :class:`_LinkedOnlyLibrary` for the function's code."""

    def compile_extra(self, func):
        if self.state.library is None:
            lib = self.state.targetctx.codegen().create_library(func.__qualname__)
            lib.enable_object_caching()   # (as numba's NativeLowering makes it)
            lib.__class__ = _LinkedOnlyLibrary
            self.state.library = lib
        return super().compile_extra(func)


class _LockedCacheFile(_IndexDataCacheFile):
    """numba's index and data files of a kernel's cache, read and written under a lock of their folder.

    numba's ``save`` reads the index, picks the first free data file number, writes the index and
    then the data: two processes saving two signatures of one kernel at once (a background compile
    and this process, MPI ranks) could both pick number 1, and the index of one would name the
    other's code.  Under an exclusive lock (``flock`` of ``.soilshock-lock`` in the folder) the
    read-modify-write is whole, and a load (shared lock) never sees an index whose data file is
    not written yet."""

    def _locked(self, how, op, *args):
        try:
            import fcntl
        except ImportError:   # (no flock: as numba does it)
            return op(*args)
        try:
            fh = open(os.path.join(self._cache_path, ".soilshock-lock"), "a")
        except OSError:
            return op(*args)
        with fh:
            fcntl.flock(fh, how(fcntl))
            return op(*args)

    def save(self, key, data):
        return self._locked(lambda f: f.LOCK_EX, super().save, key, data)

    def load(self, key):
        return self._locked(lambda f: f.LOCK_SH, super().load, key)


def _jit(fn, by_address=False, internal=False, twin_of=None, linked_only=False, spec=(), **options):
    """``njit(cache=True, **options)(fn)`` with its cache in :data:`CACHE_DIR` (numba's global
    setting is changed only while the function is decorated), as a :class:`Kernel`
    (``internal``: an :class:`_InternalKernel`, compiled without numba's Python wrapper;
    ``spec``: the constants of a :func:`specialised` copy, for its cache files' names)."""
    saved = _numba_config.CACHE_DIR
    if CACHE_DIR is not None:
        _numba_config.CACHE_DIR = CACHE_DIR
    try:
        if internal:
            extra = {"pipeline_class": _LinkedOnlyCompiler} if linked_only else {}
            d = njit(cache=True, no_cfunc_wrapper=True, no_cpython_wrapper=True, **extra, **options)(fn)
            d.__class__ = _InternalKernel
            d._twin_options = options
        else:
            d = njit(cache=True, no_cfunc_wrapper=True, **options)(fn)
            d.__class__ = Kernel  # (numba's decorator takes no dispatcher class; Kernel adds no state)
        d._by_address = by_address
        d._spec = spec
        d._jit_args = dict(by_address=by_address, internal=internal, linked_only=linked_only, **options)
        # a specialised copy and a twin have cache files of their own beside the kernel's (numba's index
        # tells versions apart by their signature and bytecode, which theirs share)
        suffix = (f"-{hashlib.sha1(repr(spec).encode()).hexdigest()[:12]}" if spec else "") + \
            ("-python" if twin_of is not None else "")
        c = d._cache
        c._cache_file = _LockedCacheFile(cache_path=c._cache_path, filename_base=c._impl.filename_base + suffix,
                                         source_stamp=c._impl.locator.get_source_stamp())
        return d
    finally:
        _numba_config.CACHE_DIR = saved


# ---- kernels compiled for the kinds a case uses -----------------------------------------------------

#: (kernel, its constants) -> its specialised copy
_SPECIALISED: dict = {}
#: kernel -> the names its code and that of every kernel it calls read (a superset: attributes too)
_TREE_NAMES: dict = {}


def _names_read(code) -> set:
    names = set(code.co_names)
    for c in code.co_consts:
        if hasattr(c, "co_names"):
            names |= _names_read(c)
    return names


def _callees(k):
    g = k.py_func.__globals__
    return [g[n] for n in _names_read(k.py_func.__code__) if isinstance(g.get(n), Kernel) and g[n] is not k]


def _tree_names(k) -> frozenset:
    names = _TREE_NAMES.get(k)
    if names is None:
        _TREE_NAMES[k] = frozenset()   # (a cycle: its own names are added below)
        found = set(_names_read(k.py_func.__code__))
        for c in _callees(k):
            found |= _tree_names(c)
        names = _TREE_NAMES[k] = frozenset(found)
    return names


def specialised(kernel, **consts):
    """``kernel`` compiled with the module constants ``consts`` instead of its modules' values.

    For the kinds a case uses (the boundary forms of a 1D step, ``riemann.boundary.BOUNDARY_FORMS``;
    its decay solver, ``riemann.dispatch.DECAY_KINDS``): a kernel tests ``if STRESS in
    BOUNDARY_FORMS:`` where it would call the kind's kernel, numba removes the branches whose
    condition is a constant before it types the function (its ``dead_branch_prune``), so the kernels
    of a kind the constant leaves out are not compiled; with the module's value (every kind) the
    condition holds and the code is the code without the test.  The copy is made of every kernel
    whose tree of callees (through the names of its module) reads one of the constants: the
    function's code with its module's globals, the constants and the copies of its callees in place
    (``types.FunctionType``); every other kernel is shared.  Each copy is a kernel of its own, with
    its own cache files and slots (the constants in their names); the results are those of the
    kernel itself wherever the kinds are in ``consts`` (a kind left out makes the face fail, it is
    never computed otherwise).
    """
    return _specialise(kernel, tuple(sorted(consts.items())))


def _specialise(k, spec):
    if not isinstance(k, Kernel):
        return k
    names = _tree_names(k)
    rel = tuple((n, v) for n, v in spec if n in names)
    if not rel:
        return k
    key = (k, rel)
    d = _SPECIALISED.get(key)
    if d is None:
        f = k.py_func
        g = dict(f.__globals__)
        g.update(rel)
        for name in _names_read(f.__code__):
            v = f.__globals__.get(name)
            if isinstance(v, Kernel) and v is not k:
                g[name] = _specialise(v, rel)
        nf = _FunctionType(f.__code__, g, f.__name__, f.__defaults__, f.__closure__)
        nf.__qualname__ = f.__qualname__
        nf.__doc__ = f.__doc__
        nf.__kwdefaults__ = f.__kwdefaults__
        d = _SPECIALISED[key] = _jit(nf, spec=rel, **k._jit_args)
        d._generic = k
    return d


def kernel(fn):
    """Compile ``fn`` as an ordinary (reference-counted) kernel."""
    return _jit(fn, forceinline=False)


def inline_kernel(fn):
    """Compile ``fn`` as a kernel that LLVM inlines into every kernel that calls it (see the module docstring).

    Without reference counting, as ``unmanaged``: it allocates no arrays.
    """
    return _jit(fn, internal=True, linked_only=True, _nrt=False, forceinline=True)


def unmanaged(fn):
    """Compile ``fn`` as a kernel without reference counting (see the module docstring).

    Without numba's Python wrapper and without machine code of its own (:class:`_LinkedOnlyLibrary`):
    its callers link its code.  Called from Python (a test, a material's curve), it runs a twin
    with the wrapper; a kernel both Python and kernels call in a run is :func:`unmanaged_entry`.
    """
    return _jit(fn, internal=True, linked_only=True, _nrt=False, forceinline=False)


def unmanaged_entry(fn):
    """``unmanaged`` with numba's Python wrapper: a kernel Python calls (a step, a set-up pass, a material
    function the case checks call too), compiled once for both (a twin would compile its body again)."""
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


def unmanaged_apart(fn):
    """``unmanaged``, and called by its address: its code is never linked into a caller's (module docstring).

    For a big kernel called from several levels of a call tree (a decay, a boundary form, a face's
    flux), or once a step (the ghost fill, the reconstruction): it is optimized and generated
    once, not again with every kernel above it.  Not for a small kernel of a cell's or a face's
    update, which LLVM inlines when it is linked in.
    """
    return _jit(fn, by_address=True, internal=True, _nrt=False, forceinline=False)


def unmanaged_apart_entry(fn):
    """``unmanaged_apart`` with numba's Python wrapper: a kernel apart that Python calls too (the 1D step)."""
    return _jit(fn, by_address=True, _nrt=False, forceinline=False)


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



# ---- calls through an address: a callee whose code is not linked into its callers -----------------

_SLOT_PREFIX = "soilshock_slot_"
#: slot name -> _Slot: every slot of this process (those recorded in the cache folder, those made here)
_SLOTS: dict[str, "_Slot"] = {}


class _Slot:
    """The address of the machine code of one kernel for one signature, in a word of this process.

    A caller's code reads the word, named ``soilshock_slot_<kernel>_<digest of the signature>`` (an
    external LLVM global, resolved to this process's word as the code is loaded:
    ``llvm.add_symbol``), and holds no address of its own: it can be cached.  Every slot is
    recorded in :data:`CACHE_DIR` (``slots/NAME``: the kernel's module and name, the signature pickled), and every
    recorded one is declared as this module is imported, so a cached caller finds its words when
    it is loaded; :class:`Kernel` fills the words a compiled or loaded caller reads (compiling or
    loading the callee).
    """

    def __init__(self, name, target=None, argtypes=None):
        self.name = name
        self.target = target
        self.argtypes = argtypes
        self.cell = ctypes.c_void_p(0)
        self.restype = None
        _llvm.add_symbol(name, ctypes.addressof(self.cell))
        _SLOTS[name] = self

    def fill(self):
        """Compile (or load) the callee for its signature and store its address; its return type."""
        if self.restype is None:
            if self.target is None:
                with open(os.path.join(CACHE_DIR, "slots", self.name), "rb") as fh:
                    module, qualname, self.argtypes, spec = pickle.load(fh)
                self.target = _specialise(getattr(importlib.import_module(module), qualname), spec)
            self.target.compile(self.argtypes)
            cres = self.target.overloads[self.argtypes]
            addr = cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name)
            if not addr:
                raise RuntimeError(f"no machine code for {self.target.py_func.__qualname__}")
            self.cell.value = addr
            self.restype = cres.signature.return_type
        return self.restype


def _slot_for(target, argtypes):
    """The slot of ``target`` compiled for ``argtypes`` (made and recorded if new)."""
    spec = target._spec
    key = f"{target.py_func.__module__}:{target.py_func.__qualname__}{spec if spec else ''}{argtypes}"
    name = (f"{_SLOT_PREFIX}{target.py_func.__qualname__}_"
            f"{hashlib.sha1(key.encode()).hexdigest()[:16]}")
    slot = _SLOTS.get(name)
    if slot is None:
        slot = _Slot(name, target, argtypes)
    elif slot.target is None:
        slot.target, slot.argtypes = target, argtypes
    path = os.path.join(CACHE_DIR, "slots", name)
    if not os.path.exists(path):  # (written whole, then renamed: a reader never sees half of it)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        tmp = f"{path}.{os.getpid()}"
        with open(tmp, "wb") as fh:
            pickle.dump((target.py_func.__module__, target.py_func.__qualname__, argtypes, spec), fh)
        os.replace(tmp, path)
    return slot


def _declare_recorded_slots():
    if CACHE_DIR is None:
        return
    try:
        names = os.listdir(os.path.join(CACHE_DIR, "slots"))
    except OSError:
        return
    for name in names:
        if name.startswith(_SLOT_PREFIX) and "." not in name and name not in _SLOTS:
            _Slot(name)


_declare_recorded_slots()


def _fill_slots_of(library):
    """Fill the slots the code of ``library`` reads (its own and that of the kernels linked into it).

    A slot of a kernel a background process compiles (:func:`compile_in_background`) is filled at
    the end of the outermost compile instead (:func:`_fill_background_slots`)."""
    mod = library._shared_module if library._shared_module is not None else library._final_module
    for gv in mod.global_variables:
        if gv.name.startswith(_SLOT_PREFIX):
            if gv.name in _BACKGROUND_SLOTS:
                if gv.name not in _UNFILLED:
                    _UNFILLED.append(gv.name)
                continue
            slot = _SLOTS.get(gv.name)
            if slot is None:
                _declare_recorded_slots()
                slot = _SLOTS.get(gv.name)
            if slot is None:
                raise RuntimeError(f"compiled code reads an unknown kernel slot {gv.name}")
            slot.fill()


def _call_by_address(dispatcher, cres):
    """Make the kernels that call this overload call it by its address (a slot), not with its code linked in."""
    argtypes = tuple(cres.signature.args)
    slot = _slot_for(dispatcher, argtypes)
    slot.fill()
    fndesc = cres.fndesc
    imp = _slot_call(slot, cres.signature.return_type, argtypes)
    sel = dispatcher.targetctx._defns[cres.entry_point]
    sel.versions = [(s, imp if s == fndesc.argtypes else v) for s, v in sel.versions]
    sel._cache.clear()


def _slot_call(slot, restype, argtypes):
    """The lowering of a call of the kernel of ``slot``: through the slot's word."""

    def imp(context, builder, sig, args):
        fn = _load_slot(context, builder, slot, restype, argtypes)
        status, res = context.call_conv.call_function(builder, fn, restype, argtypes, args)
        with cgutils.if_unlikely(builder, status.is_error):
            context.call_conv.return_status_propagate(builder, status)
        return _imputils.fix_returning_optional(context, builder, sig, status, res)

    imp.signature = argtypes
    return imp


def _load_slot(context, builder, slot, restype, argtypes):
    mod = builder.module
    try:
        gv = mod.get_global(slot.name)
    except KeyError:
        gv = _ir.GlobalVariable(mod, _ir.IntType(8).as_pointer(), name=slot.name)
        gv.linkage = "external"
    ptr = builder.load(gv)
    with builder.if_then(cgutils.is_null(builder, ptr), likely=False):
        context.call_conv.return_user_exc(
            builder, RuntimeError, (f"kernel {slot.name} not loaded (soilshock.kernel.Kernel)",))
    fnty = context.call_conv.get_function_type(restype, argtypes)
    return builder.bitcast(ptr, fnty.as_pointer())


# ---- the big kernels apart compiled by a second process, beside the first run's other compiles -------
#
# A first run compiles its kernels one after the other under numba's compiler lock, on one core.  A
# kernel apart (``unmanaged_apart``) is called through its slot, so its callers need its signature,
# not its code: with its return type declared, a caller is typed and compiled while a background
# process compiles the kernel itself into the cache (compile_in_background); the slot is filled, from
# the cache, when the outermost compile of this process ends and before any of its code runs.  The
# code is the one this process would have compiled (the same function, signature and options; numba's
# cache key is the same) -- only where it was compiled differs.  If the background process fails or
# is slow, this process compiles the kernel itself (nothing is lost but the time).

#: (kernel, argument types) -> _Background: a kernel being compiled by a background process
_BACKGROUND: dict = {}
#: slot name -> _Background
_BACKGROUND_SLOTS: dict = {}
#: names of the slots compiled code of this process reads whose kernel compiles in the background
_UNFILLED: list = []
#: the background processes of this process (terminated at its exit)
_WORKERS: list = []
#: seconds a compile waits for a background kernel before it compiles the kernel itself
BACKGROUND_TIMEOUT = 300.0
#: False: no background compiles (an MPI run: its ranks take the machine's cores; parallel.Session)
BACKGROUND = True


class _BackgroundKey:
    """The implementation key of a call of a kernel compiled in the background (numba's ``_defns``)."""

    def __init__(self, name):
        self.name = name

    def __repr__(self):
        return f"<background {self.name}>"


class _Background:
    """One kernel and signature compiled by a background process: its slot, and how to wait for it."""

    def __init__(self, target, argtypes, restype, proc, marker):
        self.target = target
        self.argtypes = argtypes
        self.restype = restype
        self.signature = _typing.signature(restype, *argtypes)
        self.proc = proc
        self.marker = marker
        self.slot = _slot_for(target, argtypes)
        self.key = _BackgroundKey(self.slot.name)
        target.targetctx._defns[self.key].append(_slot_call(self.slot, restype, argtypes), argtypes)

    def wait(self) -> None:
        """Until the background process has compiled it (its marker), has ended, or the timeout."""
        import time
        t_end = time.monotonic() + BACKGROUND_TIMEOUT
        while not os.path.exists(self.marker):
            if self.proc.poll() is not None or time.monotonic() > t_end:
                return
            time.sleep(0.002)


def _background_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _in_cache(target, argtypes) -> bool:
    c = target._cache
    try:
        key = c._index_key(argtypes, target.targetctx.codegen())
        return key in c._cache_file._load_index()
    except Exception:   # (an unreadable index: as if absent)
        return False


def compile_in_background(groups, workers: int | None = None) -> int:
    """Compile kernels apart in background processes while this one goes on (a first run's compile).

    ``groups``: lists of (kernel apart, argument types, return type), each list for one background
    process, which compiles them in its order (a kernel that calls another of its list finds it
    compiled); the largest group first.  With C cores free for this process, the first
    ``min(len(groups), C - 1)`` (or ``workers``) groups, without their kernels already compiled,
    cached or in the background, go to one process each.  A kernel of this process that calls one
    of theirs is typed from the declared signature and compiled meanwhile, and its slot is filled
    when the outermost compile ends (the wait counts as compile time: it is inside a
    ``numba:compile`` event).  Nothing happens without a kernel cache (the background process
    hands the code over through it), on one core, in an MPI run (:data:`BACKGROUND`) or with
    ``SOILSHOCK_BACKGROUND_COMPILE=0``.  Returns the number of processes started.
    """
    import subprocess
    import sys
    if (not BACKGROUND or CACHE_DIR is None or os.environ.get("SOILSHOCK_BACKGROUND_COMPILE", "1") == "0"
            or _numba_config.DISABLE_JIT):
        return 0
    todo = []
    for group in groups:
        group = [(k, tuple(a), r) for k, a, r in group
                 if (k, tuple(a)) not in _BACKGROUND and tuple(a) not in k.overloads and not _in_cache(k, tuple(a))]
        if group:
            todo.append(group)
    running = sum(1 for proc, _ in _WORKERS if proc.poll() is None)
    n = min(len(todo), max(_background_cores() - 1 - running, 0) if workers is None else workers)
    if n <= 0:
        return 0
    _prune_background_folders()
    folder = tempfile.mkdtemp(prefix="background-", dir=CACHE_DIR)
    for g, group in enumerate(todo[:n]):
        job = os.path.join(folder, f"{g}.job")
        markers = [os.path.join(folder, f"{g}-{i}.done") for i in range(len(group))]
        with open(job, "wb") as fh:
            pickle.dump((CACHE_DIR, [(k.py_func.__module__, k.py_func.__qualname__, a, k._spec, m)
                                     for (k, a, r), m in zip(group, markers)]), fh)
        proc = subprocess.Popen([sys.executable, "-c", "import sys; from soilshock import kernel; "
                                 "kernel._background_main(sys.argv[1])", job],
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _WORKERS.append((proc, folder))
        for (k, a, r), m in zip(group, markers):
            b = _Background(k, a, r, proc, m)
            _BACKGROUND[(k, a)] = b
            _BACKGROUND_SLOTS[b.slot.name] = b
    return n


def _prune_background_folders(age: float = 3600.0) -> None:
    """Remove the job folders of background compiles an hour old (of a process killed before its exit)."""
    import time
    try:
        for p in Path(CACHE_DIR).glob("background-*"):
            if time.time() - p.stat().st_mtime > age:
                shutil.rmtree(p, ignore_errors=True)
    except OSError:
        pass


def _fill_background_slots() -> None:
    """Wait for the background kernels the code compiled here reads, and fill their slots from the cache."""
    while _UNFILLED:
        b = _BACKGROUND_SLOTS.pop(_UNFILLED.pop())   # (a name is listed only while its kernel is in the background)
        with _event.trigger_event("numba:compile", data=dict(dispatcher=b.target, args=b.argtypes,
                                                             return_type=b.restype)):
            b.wait()
        del _BACKGROUND[(b.target, b.argtypes)]
        restype = b.slot.fill()   # (loaded from the cache; compiled here if the background process failed)
        if restype != b.restype:
            raise RuntimeError(f"kernel {b.target.py_func.__qualname__} returns {restype}, not the declared "
                               f"{b.restype} its callers were compiled for (kernel.compile_in_background)")


def _background_main(job: str) -> None:
    """The background process: compile its kernels, each for its signature, into the cache; mark each done."""
    with open(job, "rb") as fh:
        cache, items = pickle.load(fh)
    if cache != CACHE_DIR:   # (another kernel cache than the one the code is handed over in: nothing to do)
        return
    for module, qualname, argtypes, spec, marker in items:
        target = _specialise(getattr(importlib.import_module(module), qualname), spec)
        target.compile(argtypes)   # (numba has saved it in the cache when this returns)
        with open(marker, "w"):
            pass


def _end_background() -> None:
    for proc, folder in _WORKERS:
        if proc.poll() is None:
            proc.terminate()   # (numba writes its cache files whole, then renames them)
            try:
                proc.wait(5)
            except Exception:
                pass
        shutil.rmtree(folder, ignore_errors=True)
    _WORKERS.clear()


import atexit as _atexit   # noqa: E402

_atexit.register(_end_background)
