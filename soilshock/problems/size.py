"""The memory a run needs, known before its simulation is built: a run that cannot fit is refused.

A problem type tells its size (``ProblemType.size``: a
:class:`~soilshock.problems.registry.RunSize`, the cells and the key that sets them);
:func:`size_errors` refuses a run whose arrays would not fit in the memory available now,
naming that key (``problem.cells``, ``problem.cell``, ``solver.cells``,
``problem.layers[k].cells``), before anything is allocated.  :mod:`soilshock.io.case` calls it
when a case is validated, so ``validate`` refuses what ``run`` would run out of memory on.
"""

from __future__ import annotations


__all__ = ["BYTES_PER_CELL", "available_memory", "size_errors"]

#: bytes of memory per cell a run needs, with room for its outputs (measured: the arrays of a 1D
#: Godunov run are 217 B per cell, the cross scheme's 136, a 2D run's 566 (613 on a small grid, its ghost
#: layers included); the peak while building
#: and writing a snapshot about 1.5 times that; tests/unit/test_inputs_refused.py checks them)
BYTES_PER_CELL = {1: 600, 2: 1500}


def available_memory() -> int | None:
    """Bytes of memory a new allocation may take now (Linux: MemAvailable; else the physical memory)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        import os

        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def _bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"):
        if abs(n) < 1024 or unit == "EiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g}"


def size_errors(size, memory: int | None = None) -> list:
    """The run of ``size`` (a :class:`~soilshock.problems.registry.RunSize`) refused if it cannot fit in
    memory, naming the key that sets its cells."""
    from ..io.sections import err

    need = float(size.cells) * BYTES_PER_CELL.get(size.dimension, BYTES_PER_CELL[2])
    memory = available_memory() if memory is None else memory
    if memory is None or need <= memory:
        return []
    return [err(size.cells_key, f"the run would hold {size.cells:.4g} cells, about {_bytes(need)} of memory "
                f"({BYTES_PER_CELL[size.dimension]} B per cell); {_bytes(memory)} is available: use fewer or "
                f"larger cells", size_value(size))]


def size_value(size):
    return f"{size.cells:.4g} cells"


