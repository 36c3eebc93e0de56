"""Choice of the decay solver by name (for case files) and by code (in kernels)."""

from __future__ import annotations


from numba.core import types as _types

from ..kernel import compile_in_background, unmanaged, unmanaged_inline

from . import state as Q
from .linearized import linearized
from .nonlinear import nonlinear
from .sample import sample_decay

LINEARIZED = 0
NONLINEAR = 1

#: name in case files / on the command line -> kernel code
KERNEL_SOLVERS = {"linearized": LINEARIZED, "nonlinear": NONLINEAR}

#: the decay kernels :func:`decay` is compiled for: both, except in a step compiled for one case's
#: predictor (``kernel.specialised``: the other is not compiled; a face that asks for it fails)
DECAY_KINDS = (LINEARIZED, NONLINEAR)


@unmanaged_inline
def decay(kind, ql, qr, matl, matr, out):
    """Run the decay kernel ``kind`` (LINEARIZED or NONLINEAR)."""
    # (``X in DECAY_KINDS`` is a constant: numba keeps only one of its branches, kernel.specialised)
    if kind == NONLINEAR:
        if NONLINEAR in DECAY_KINDS:
            nonlinear(ql, qr, matl, matr, out)
        else:
            out[Q.OUT_FLAG] = Q.FLAG_FAILED
    else:
        if LINEARIZED in DECAY_KINDS:
            linearized(ql, qr, matl, matr, out)
        else:
            out[Q.OUT_FLAG] = Q.FLAG_FAILED


_VECTOR = _types.float64[::1]
#: the argument types of a decay kernel (ql, qr, matl, matr, out), as every step calls it
DECAY_ARGS = (_VECTOR,) * 5
#: those of sample_decay (ql, qr, matl, matr, out, xi, res)
SAMPLE_ARGS = (_VECTOR,) * 5 + (_types.float64, _VECTOR)


def decay_targets(kinds) -> list:
    """The decay kernels apart a step of decay ``kinds`` calls, largest first, as (kernel, argument types,
    return type) for kernel.compile_in_background (they return nothing: the results are in ``out``).
    Every predictor calls the linearized decay; sample_decay samples the decay at moving faces."""
    targets = [(nonlinear, DECAY_ARGS, _types.none)] if NONLINEAR in kinds else []
    return targets + [(sample_decay, SAMPLE_ARGS, _types.none), (linearized, DECAY_ARGS, _types.none)]


def compile_decays_in_background(kinds) -> int:
    """Start compiling the decay kernels of decay ``kinds`` in background processes, one each, the
    largest first (kernel.compile_in_background): the steps that call them compile meanwhile.  The
    nonlinear decay is most of the compile of a first 1D run (about 6 of 10 s on this machine,
    docs/verification.md 7.5): on two cores it alone goes to the second one.  Returns the
    processes started."""
    return compile_in_background([[t] for t in decay_targets(kinds)])
