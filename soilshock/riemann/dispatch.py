"""Choice of the decay solver by name (for case files) and by code (in kernels)."""

from __future__ import annotations


from ..kernel import unmanaged, unmanaged_inline

from . import state as Q
from .linearized import linearized
from .nonlinear import nonlinear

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
