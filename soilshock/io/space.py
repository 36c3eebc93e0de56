"""Room on the disk for a run's outputs: checked before each write, so that a full disk stops a run cleanly.

A write that meets a full disk half way can break the file it writes (an HDF5 file whose last
group is half there).  So before each snapshot, fields file, checkpoint and flush of the CSVs the
writer asks :func:`ensure_space` for the bytes it is about to write plus :data:`RESERVE`, the room
the run needs to close its files (the status of results.h5, the last lines of the CSVs); if the
disk has less, :class:`DiskFullError` stops the run before the write, with one message, and
every file written before stays as it was.  A write that fails anyway (another program filled the
disk in between) is turned into the same error by :func:`guard`.
"""

from __future__ import annotations

import contextlib
import errno
import shutil
from pathlib import Path
from typing import Iterator

__all__ = ["RESERVE", "DiskFullError", "free_bytes", "ensure_space", "guard", "is_disk_full"]

#: bytes kept free for closing a run's files after the disk is found full
RESERVE = 256 * 1024


class DiskFullError(OSError):
    """The disk of the output folder has no room for the next write (the run stops before it)."""

    def __init__(self, message: str):
        super().__init__(errno.ENOSPC, message)
        self.message = message

    def __str__(self) -> str:
        return self.message


def free_bytes(folder: str | Path) -> int | None:
    """Bytes free for this user on the filesystem of ``folder`` (None if it cannot be told)."""
    p = Path(folder)
    while not p.exists() and p != p.parent:
        p = p.parent
    try:
        return int(shutil.disk_usage(p).free)
    except OSError:
        return None


def _size(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if abs(n) < 1024 or unit == "TiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g}"


def ensure_space(folder: str | Path, need: int, what: str) -> None:
    """Raise :class:`DiskFullError` if the disk of ``folder`` has less than ``need`` + RESERVE bytes free."""
    free = free_bytes(folder)
    if free is None or free >= need + RESERVE:
        return
    raise DiskFullError(f"the disk of {folder} is full: {what} needs about {_size(need)}, and {_size(free)} is "
                        f"free ({_size(RESERVE)} is kept for closing the run's files); free some space, then "
                        "continue with `soilshock restart` if a checkpoint was written")


def is_disk_full(exc: BaseException) -> bool:
    """An exception of a write that met a full disk (errno ENOSPC or EDQUOT, also inside h5py's messages)."""
    if isinstance(exc, DiskFullError):
        return True
    if getattr(exc, "errno", None) in (errno.ENOSPC, errno.EDQUOT):
        return True
    text = str(exc)
    return "No space left on device" in text or "errno = 28" in text or "Disk quota exceeded" in text


@contextlib.contextmanager
def guard(folder: str | Path, what: str) -> Iterator[None]:
    """Turn a write's failure on a full disk into :class:`DiskFullError` naming ``what``."""
    try:
        yield
    except DiskFullError:
        raise
    except (OSError, RuntimeError) as exc:
        if is_disk_full(exc):
            raise DiskFullError(f"the disk of {folder} is full: writing {what} failed ({type(exc).__name__}); "
                                "free some space, then continue with `soilshock restart` if a checkpoint was "
                                "written") from None
        raise
