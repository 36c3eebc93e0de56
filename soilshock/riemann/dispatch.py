"""Choice of the decay solver by name (for case files) and by code (in kernels)."""

from __future__ import annotations


from ..kernel import unmanaged, unmanaged_inline

from .linearized import linearized
from .nonlinear import nonlinear

LINEARIZED = 0
NONLINEAR = 1

#: name in case files / on the command line -> kernel code
KERNEL_SOLVERS = {"linearized": LINEARIZED, "nonlinear": NONLINEAR}


@unmanaged_inline
def decay(kind, ql, qr, matl, matr, out):
    """Run the decay kernel ``kind`` (LINEARIZED or NONLINEAR)."""
    if kind == NONLINEAR:
        nonlinear(ql, qr, matl, matr, out)
    else:
        linearized(ql, qr, matl, matr, out)
