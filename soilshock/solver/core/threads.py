"""How many threads the parallel passes of a step use.

The 2D face passes and corrector run over the grid's columns on numba's
threads (``prange``); their results are the same bit for bit for any
number of threads.  The number is, in this order: the command line's
``--threads`` (:func:`set_override`, for ``run`` and ``restart`` alike), the
case's ``solver.threads`` (the simulation's ``threads``), or every core numba
may use (``NUMBA_NUM_THREADS``, by default the machine's cores).

OpenMP, numba's first threading layer, spins its threads while they wait
for the next parallel region; on a machine whose cores are shared (a loaded
laptop, an oversubscribed node) a spinning thread takes the core the other
one needs, and a step on two threads measured 12 times slower than on one.
So the wait policy is passive unless the user set ``OMP_WAIT_POLICY``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

_override: int | None = None


def set_override(n: int | None) -> None:
    """The threads every simulation of this process uses (None: each its own setting)."""
    global _override
    _override = n


def max_threads() -> int:
    """The most threads numba may use in this process."""
    import numba

    return int(numba.config.NUMBA_NUM_THREADS)


def threads_for(own: int | None) -> int:
    """The threads a simulation uses: the override, ``own``, or all numba may use (at most that)."""
    n = _override if _override is not None else own
    return max_threads() if n is None else min(int(n), max_threads())


def use_threads(own: int | None) -> int:
    """Set numba's threads for the next parallel pass (:func:`threads_for`); returns the number."""
    import numba

    n = threads_for(own)
    if numba.get_num_threads() != n:
        numba.set_num_threads(n)
    return n
