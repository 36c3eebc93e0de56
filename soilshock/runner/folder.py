"""The output folder of a run: one run at a time, one run per folder, nothing lost to a refused start.

A run claims its folder before it writes anything and keeps the claim until it ends::

    folder = RunFolder(out)          # nothing touched yet
    folder.lock("run")               # the folder created, .soilshock.lock locked (a second run stops here)
    folder.remove_temporaries()      # what killed runs left: .checkpoint.h5.PID.tmp, *.csv.tmp
    folder.set_aside()               # a fresh run: the files of the run there moved to .previous-run/
    ... the trackers start (the t = 0 files) ...
    folder.discard()                 # the new run has its files: the old ones go
    (or folder.restore() if the start failed: the old run is back as it was)
    folder.unlock()

**The lock** is an advisory ``flock`` on ``OUT/.soilshock.lock``, held by an open file: the
operating system releases it when the process ends, however it ends (``kill -9`` included), so
a stale lock cannot block a folder.  The file holds the holder's pid, command and start date,
for the message a second run gives.  It stays in the folder (removing it would race with a
third run).

**One run per folder**: a fresh run sets aside every file a run of any problem type writes
(:data:`RUN_FILES`, and its own trackers' patterns): a 2D run into the folder of a 1D run
leaves no ``results.h5`` behind for ``plot`` and ``export`` to read as its own.  Files of other
names are left alone.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
from pathlib import Path
from typing import Iterable

__all__ = ["RUN_FILES", "TEMPORARIES", "LOCK_NAME", "PREVIOUS_NAME", "FolderInUse", "RunFolder"]

#: every file a run (of any problem type) or a command on its outputs writes into its folder
RUN_FILES = ("results.h5", "gauges.csv", "checkpoint.h5", "profiles.png", "run.log",
             "fields_*.h5", "fields_*.xmf", "fields_*_pressure.png",
             "forces.csv", "history.csv", "forces.png", "history.png", "forces_plot.png", "history_plot.png",
             "snapshots.png", "ground_shock.csv", "ground_shock.nc", "ground_shock.png")
#: what a run killed while writing leaves behind (never part of a run's output)
TEMPORARIES = (".checkpoint.h5.*.tmp", "*.csv.tmp", ".*.h5.tmp", ".*.xmf.tmp")
LOCK_NAME = ".soilshock.lock"
PREVIOUS_NAME = ".previous-run"


class FolderInUse(RuntimeError):
    """Another run holds the output folder."""


def _flock(fd: int) -> bool:
    """Try to lock ``fd`` exclusively without waiting; False if another process holds it."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        try:
            import msvcrt

            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
            return True
        except OSError:
            return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return True
    except OSError as exc:
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            return False
        raise


class RunFolder:
    """The output folder of one run (see the module docstring)."""

    def __init__(self, out: str | Path, patterns: Iterable[str] = ()):
        self.out = Path(out)
        self.patterns = tuple(dict.fromkeys(tuple(RUN_FILES) + tuple(patterns)))
        self._fd: int | None = None
        self.previous = self.out / PREVIOUS_NAME
        self._moved: list[Path] = []
        self._aside = False

    # ---- the lock ----
    @property
    def locked(self) -> bool:
        return self._fd is not None

    def lock(self, command: str = "run") -> None:
        """Create the folder and lock it; :class:`FolderInUse` if another run holds it."""
        if self._fd is not None:
            return
        self.out.mkdir(parents=True, exist_ok=True)
        path = self.out / LOCK_NAME
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        if not _flock(fd):
            try:
                holder = json.loads(os.read(fd, 4096).decode() or "{}")
            except (ValueError, OSError):
                holder = {}
            os.close(fd)
            who = (f" (pid {holder.get('pid')}, `soilshock {holder.get('command', '?')}` since "
                   f"{holder.get('since', '?')})") if holder else ""
            raise FolderInUse(f"{self.out} is in use by another run{who}: wait for it to end, or give another "
                              "folder (--out)")
        from ..io.hdf5 import now_iso

        try:
            os.ftruncate(fd, 0)
            os.write(fd, json.dumps({"pid": os.getpid(), "command": command, "since": now_iso()}).encode())
        except OSError:  # a full disk: the lock holds without its note
            pass
        self._fd = fd

    def unlock(self) -> None:
        if self._fd is not None:
            try:
                os.close(self._fd)  # closing the file releases the lock
            finally:
                self._fd = None

    def __enter__(self) -> "RunFolder":
        return self

    def __exit__(self, *exc) -> None:
        self.unlock()

    # ---- what is in it ----
    def files(self) -> list[Path]:
        """The files of a run in the folder (every pattern of :data:`RUN_FILES` and the run's own)."""
        found: dict[Path, None] = {}
        if self.out.is_dir():
            for pattern in self.patterns:
                for p in sorted(self.out.glob(pattern)):
                    if p.is_file():
                        found[p] = None
        return list(found)

    def remove_temporaries(self) -> list[Path]:
        """Remove what killed runs left (temporary checkpoints and CSVs); call with the lock held."""
        gone = []
        for pattern in TEMPORARIES:
            for p in self.out.glob(pattern):
                try:
                    p.unlink()
                    gone.append(p)
                except OSError:
                    pass
        return gone

    # ---- a fresh run replaces the run there only once it has started ----
    def set_aside(self) -> list[Path]:
        """Move the files of the run in the folder to ``.previous-run/`` (call with the lock held)."""
        if self.previous.exists():  # left by a start that was killed: the files there are an older run's
            shutil.rmtree(self.previous, ignore_errors=True)
        self._aside = False
        files = self.files()
        if files:
            self.previous.mkdir()
            for p in files:
                p.replace(self.previous / p.name)
                self._moved.append(p)
        self._aside = True   # every old file is set aside: what matches the patterns now is the new run's
        return list(self._moved)

    def restore(self) -> None:
        """The start failed: remove what it wrote and put the set-aside files back."""
        if getattr(self, "_aside", False):  # (if setting aside was itself cut short, nothing new was written)
            for p in self.files():
                try:
                    p.unlink()
                except OSError:
                    pass
        for p in self._moved:
            try:
                (self.previous / p.name).replace(p)
            except OSError:
                pass
        self._moved = []
        self._aside = False
        shutil.rmtree(self.previous, ignore_errors=True)

    def discard(self) -> None:
        """The new run has its files: the set-aside ones go."""
        self._moved = []
        shutil.rmtree(self.previous, ignore_errors=True)
