"""The numba decorators of soilshock's kernels (one place for their options).

``kernel``: an ordinary compiled function (``@njit(cache=True)``).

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

from numba import njit

kernel = njit(cache=True)


def unmanaged(fn):
    """Compile ``fn`` as a kernel without reference counting (see the module docstring)."""
    return njit(cache=True, _nrt=False)(fn)


def unmanaged_inline(fn):
    """``unmanaged``, and inlined by numba (at its IR level) into every kernel that calls it.

    For the loading curve of each EOS kind (``materials/eos/NAME.py``): each is its own
    function, but the dispatch that picks one must compile as if their bodies were written in
    it.  Left to LLVM, the calls from the dispatch were not inlined and the sand's curve cost
    a call more per evaluation (benchmarks/bench_riemann_kernels.py: 70 -> 108 ns for the
    linearized decay of sand at rest).  Called from Python, such a function compiles as usual.
    """
    return njit(cache=True, _nrt=False, inline="always")(fn)
