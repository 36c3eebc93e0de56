"""Sums of many float64 values that are exact, then rounded once: the same for any order or partition.

A 2D run's history holds the total mass and momentum of every step.  A
floating-point sum depends on the order of its terms, so a run split into
MPI tiles, each summing its own cells, would not give the serial run's
totals bit for bit -- and gathering every cell to rank 0 to sum them in
the serial order costs 24 bytes a cell a step, what limited the modelled
weak scaling to 8 % at 1000 ranks (docs/parallel.md).  Here each value is
added *exactly* into an accumulator of integer limbs (a "superaccumulator":
every float64 is an integer multiple of 2^-1074, so the sum of any number
of them is one too); limbs add as integers, which is associative, so the
accumulators of tiles (or threads) add to the accumulator of the whole, and
the one rounding at the end (:func:`rounded`, Python's correctly rounded
integer division) gives the same float64 for every partition: the exactly
rounded sum, which is also at least as accurate as numpy's pairwise sum.

Layout: ``acc[k, l]`` is limb l of component k, of weight 2^(32 l - 1074);
a value's 53-bit significand lands in three consecutive limbs.  Limbs are
int64 and take up to 2^31 additions of less than 2^32 before a carry must
be propagated (:func:`_carry`, every 2^28 values and at the end).
"""

from __future__ import annotations

import math

import numpy as np

from numba import prange

from ...kernel import unmanaged, unmanaged_parallel

#: limbs of 32 bits that hold every float64 (2^-1074 ... 2^1024: 2098 bits) with room for the carries
NLIMB = 68
_BITS = 32
_MASK = (1 << _BITS) - 1
_CARRY_EVERY = 1 << 28


@unmanaged
def _carry(acc, k):
    """Propagate the carries of sum k: every limb but the top one in [0, 2^32), the top one signed."""
    for l in range(NLIMB - 1):
        c = acc[k, l] >> _BITS          # (arithmetic shift: a floor, also for a negative limb)
        acc[k, l] -= c << _BITS
        acc[k, l + 1] += c


@unmanaged
def _add_scaled(acc, k, q, pos):
    """acc[k] += q 2^(pos - 1074), exactly (|q| < 2^62)."""
    neg = q < 0
    m = -q if neg else q
    l = pos >> 5                         # (_BITS = 32)
    s = pos & 31
    lo = (m & _MASK) << s                # < 2^63
    hi = (m >> _BITS) << s               # < 2^61
    a0 = lo & _MASK
    a1 = (lo >> _BITS) + (hi & _MASK)
    a2 = hi >> _BITS
    if neg:
        acc[k, l] -= a0
        acc[k, l + 1] -= a1
        acc[k, l + 2] -= a2
    else:
        acc[k, l] += a0
        acc[k, l + 1] += a1
        acc[k, l + 2] += a2


@unmanaged
def _add_rows(bits, i0, i1, acc, work):
    """acc[k] += the values of bits[i0:i1, :, k], exactly (``work``: (3, ncomp) int64 scratch).

    Values of one binary exponent in a row (neighbouring cells of a smooth field: the common
    case) are summed as integers first, their significands in one int64, and go into the limbs
    when the exponent changes (at most 2^9 of them: the sum stays below 2^62): on a developed
    2D pulse 1.6 ms for 400 x 400 cells' three totals against 2.9 ms with each value into the limbs.
    """
    ncomp = acc.shape[0]
    field = work[0]   # the exponent field of the values in run[k]
    run = work[1]     # their signed significands' sum
    count = work[2]
    for k in range(ncomp):
        field[k] = -1
        run[k] = 0
        count[k] = 0
    total = 0
    for i in range(i0, i1):
        for j in range(bits.shape[1]):
            for k in range(ncomp):
                b = bits[i, j, k]
                f = (b >> 52) & 0x7FF
                if f == 0x7FF:
                    continue
                q = b & 0xFFFFFFFFFFFFF           # the 52 stored bits of the significand
                if f != 0:
                    q |= 0x10000000000000         # normal: (2^52 + q) 2^(f - 1075); subnormal: q 2^-1074
                if b < 0:
                    q = -q
                if f != field[k] or count[k] == 512:
                    if count[k] > 0:
                        _add_scaled(acc, k, run[k], max(field[k] - 1, 0))
                    field[k] = f
                    run[k] = 0
                    count[k] = 0
                run[k] += q
                count[k] += 1
            total += 1
            if total == _CARRY_EVERY:
                for k in range(ncomp):
                    _carry(acc, k)
                total = 0
    for k in range(ncomp):
        if count[k] > 0:
            _add_scaled(acc, k, run[k], max(field[k] - 1, 0))
        _carry(acc, k)


@unmanaged_parallel
def add_components(bits, acc, work):
    """acc[c, k] += the values of bits[:, :, k] of chunk c of the rows, exactly, the chunks on threads.

    ``bits`` is a 3D float64 array (any view) seen as int64 (``a.view(np.int64)``): the values'
    bits, read without a conversion; ``acc`` (chunks, ncomp, NLIMB), ``work`` (chunks, 3, ncomp)
    int64.  A non-finite value is not added (the run stops on it before its history row is
    written).  The chunks' limbs add as integers: the result is the same for any number of chunks.
    """
    nch = acc.shape[0]
    n = bits.shape[0]
    for c in prange(nch):
        _add_rows(bits, (c * n) // nch, ((c + 1) * n) // nch, acc[c], work[c])


def rounded(acc: np.ndarray) -> list[float]:
    """Each exact sum of ``acc`` rounded to the nearest float64 (ties to even): one rounding only."""
    out = []
    for row in acc:
        n = 0
        for l in range(NLIMB - 1, -1, -1):
            n = (n << _BITS) + int(row[l])
        try:
            out.append(n / (1 << 1074) if n else 0.0)   # (int / int: correctly rounded in Python)
        except OverflowError:                           # beyond the largest float64
            out.append(math.inf if n > 0 else -math.inf)
    return out


def partial_sums(a: np.ndarray, ncomp: int, chunks: int = 1) -> np.ndarray:
    """The exact sums of a[:, :, k], k < ncomp, as limbs (ncomp, NLIMB): ``chunks`` of rows on threads."""
    chunks = max(1, min(int(chunks), a.shape[0]))
    acc = np.zeros((chunks, ncomp, NLIMB), dtype=np.int64)
    add_components(a.view(np.int64), acc, np.zeros((chunks, 3, ncomp), dtype=np.int64))
    return acc.sum(axis=0)   # (limbs below 2^32 each: their integer sum is exact)


def exact_sums(a: np.ndarray, ncomp: int, chunks: int = 1) -> list[float]:
    """The sums of a[:, :, k], k < ncomp, each exactly rounded (the same for any partition of ``a``)."""
    return rounded(partial_sums(a, ncomp, chunks))
