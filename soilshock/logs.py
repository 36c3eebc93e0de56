"""Logging of runs: ``--log-level`` on stderr, and ``run.log`` in the output folder.

Everything goes through the standard :mod:`logging` logger ``soilshock``, so a notebook or a
workflow tool sees it like any other library's.  On stderr only what reaches
``--log-level`` (default ``warning``: nothing new is printed unless asked).  Each run or
restart writes ``run.log`` into its output folder (INFO, or DEBUG with ``--log-level
debug``): the version, the command, the resolved case (JSON), the time spent compiling numba
kernels (0 when every kernel came from the cache), the run's timings and how it ended.

The run layer calls, per run::

    with run_log(out_dir, command="run", case=case) as log:   # "restart" appends to run.log
        res = run_case(...)
        log.result(res)          # status, t, step, steps, wall and set-up time, cell-updates/s

(``run_log`` itself measures the numba compile time, with numba's event listener, and the total
wall time, and logs an exception that leaves the block.)  :func:`note_result`,
:func:`note_failure` and :func:`note_exit` log into the run.log that is open (the command
line's, which catches the run's errors itself).
"""

from __future__ import annotations

import contextlib
import json
import logging
import math
import sys
import time
from pathlib import Path
from typing import Any, Iterator

__all__ = ["LOGGER_NAME", "LOG_NAME", "LEVELS", "configure", "hoist_log_level", "progress_wanted", "run_log",
           "RunLog", "note_result", "note_failure", "note_exit", "for_command", "claim_folder", "CompileWatch"]

LOGGER_NAME = "soilshock"
LOG_NAME = "run.log"
LEVELS = ("debug", "info", "warning", "error")
_FORMAT = "%(asctime)s %(levelname)-7s %(message)s"

log = logging.getLogger(LOGGER_NAME)
_state: dict[str, Any] = {"level": logging.WARNING, "active": []}


class _StderrHandler(logging.StreamHandler):
    """A handler on whatever ``sys.stderr`` is when a message comes (a test or a notebook may swap it)."""

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value):  # StreamHandler.__init__ sets it; the property always follows sys.stderr
        pass


def configure(level: str | None) -> None:
    """Send the ``soilshock`` logger's messages at ``level`` and above to stderr.

    Raises
    ------
    ValueError
        ``level`` is not one of :data:`LEVELS` (the message names them).
    """
    text = (level or "warning").lower()
    if text not in LEVELS:
        raise ValueError(f"--log-level must be one of {', '.join(LEVELS)}, got {level!r}")
    number = getattr(logging, text.upper())
    _state["level"] = number
    for h in [h for h in log.handlers if getattr(h, "_soilshock_stderr", False)]:
        log.removeHandler(h)
    handler = _StderrHandler()
    handler.setLevel(number)
    handler.setFormatter(logging.Formatter("soilshock: %(levelname)s %(message)s"))
    handler._soilshock_stderr = True  # type: ignore[attr-defined]
    log.addHandler(handler)
    log.setLevel(min(number, logging.INFO))
    log.propagate = False


def hoist_log_level(argv: list[str]) -> list[str]:
    """Move ``--log-level X`` (or ``--log-level=X``) to the front, so it may follow the subcommand."""
    out, front, i = [], [], 0
    while i < len(argv):
        tok = argv[i]
        if tok == "--log-level" and i + 1 < len(argv):
            front += [tok, argv[i + 1]]
            i += 2
            continue
        if tok.startswith("--log-level="):
            front.append(tok)
        else:
            out.append(tok)
        i += 1
    return front + out


def progress_wanted(quiet: bool) -> bool:
    """A progress bar only when asked for (not ``--quiet``) and stderr is a terminal."""
    try:
        return not quiet and sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class CompileWatch:
    """Seconds spent compiling numba kernels while it is entered (numba's ``numba:compile`` events, nested
    compilations counted once; a kernel loaded from the cache is no compilation), and a callback when a
    compilation begins -- the progress bar says "compiling the kernels (first run only)" then.

    >>> with CompileWatch(on_start=lambda: print("compiling")) as w:  # doctest: +SKIP
    ...     sim.run(1e-3)
    >>> w.total()  # doctest: +SKIP
    """

    def __init__(self, on_start=None):
        self.on_start = on_start
        self._depth = 0
        self._t0 = 0.0
        self._done = 0.0
        self._stack = None

    @property
    def compiling(self) -> bool:
        return self._depth > 0

    def total(self) -> float:
        """Seconds of compilation so far (one going on included)."""
        return self._done + (time.perf_counter() - self._t0 if self._depth else 0.0)

    def notify(self, event) -> None:  # numba's Listener protocol
        if event.is_start:
            if self._depth == 0:
                self._t0 = time.perf_counter()
                if self.on_start is not None:
                    try:
                        self.on_start()
                    except Exception:  # a message must never stop a compilation
                        pass
            self._depth += 1
        elif event.is_end and self._depth:
            self._depth -= 1
            if self._depth == 0:
                self._done += time.perf_counter() - self._t0

    def __enter__(self) -> "CompileWatch":
        try:
            from numba.core import event
        except ImportError:  # numba without the event API: no compile time
            return self
        watch = self

        class _Listener(event.Listener):  # numba checks the type of what it registers
            def on_start(self, ev):
                watch.notify(ev)

            def on_end(self, ev):
                watch.notify(ev)

        self._stack = contextlib.ExitStack()
        self._stack.enter_context(event.install_listener("numba:compile", _Listener()))
        return self

    def __exit__(self, *exc) -> None:
        if self._stack is not None:
            self._stack.close()
            self._stack = None


def _compile_listener():
    """A numba listener of the time spent compiling (nested compilations counted once), or None."""
    try:
        from numba.core import event
    except ImportError:  # numba without the event API: no compile time in the log
        return None, contextlib.nullcontext()
    listener = event.TimingListener()
    return listener, event.install_listener("numba:compile", listener)


class RunLog:
    """The ``run.log`` of one run (see :func:`run_log`)."""

    def __init__(self, path: Path):
        self.path = path
        self.t0 = time.perf_counter()
        self.listener = None
        self.logged_case = False
        self.handler = None   # the _DeferredFileHandler of run.log

    @property
    def compile_time(self) -> float:
        """Seconds spent compiling numba kernels so far in this run (0: all from the cache)."""
        lst = self.listener
        return float(lst.duration) if lst is not None and lst.done else 0.0

    def case(self, case) -> None:
        """Log the case: its title, problem type and resolved form (JSON, SI, one line)."""
        self.logged_case = True
        log.info("case: %s (problem type %s)", getattr(case, "title", "?"),
                 getattr(getattr(case, "problem", None), "type", "?"))
        try:
            from .io.hdf5 import case_json

            log.info("resolved case (JSON, SI): %s", json.dumps(json.loads(case_json(case)), separators=(",", ":")))
        except Exception as exc:  # the log must never stop a run
            log.debug("no resolved case in the log: %s", exc)

    def result(self, res) -> None:
        """Log a run's result: status, time, steps, wall and set-up time, cell-updates per second."""
        if not self.logged_case and getattr(res, "case", None) is not None:
            self.case(res.case)
        steps = getattr(res, "steps", None)
        rate = getattr(res, "cell_updates_per_second", math.nan)
        try:
            rate = float(rate)
        except (TypeError, ValueError):
            rate = math.nan
        log.info("status %s at t = %r s (end %r s), step %s: %s steps in %.4g s of stepping, set-up %.4g s%s",
                 getattr(res, "status", "?"), float(getattr(res, "t", math.nan)),
                 float(getattr(res, "t_end", math.nan)), getattr(res, "step", "?"), steps,
                 float(getattr(res, "wall_time", math.nan)), float(getattr(res, "setup_time", math.nan)),
                 f", {rate:.4g} cell-updates/s" if math.isfinite(rate) else "")
        for key, p in dict(getattr(res, "paths", {}) or {}).items():
            log.info("wrote %s: %s", key, p)
        for note in getattr(res, "notes", []) or []:
            log.info("note: %s", note)


@contextlib.contextmanager
def run_log(out_dir: str | Path, *, command: str = "run", case=None, argv: list[str] | None = None
            ) -> Iterator[RunLog]:
    """Write ``OUT/run.log`` while the block runs: start, case, numba compile time, timings, end.

    Parameters
    ----------
    out_dir
        The run's output folder (created).
    command
        ``run`` (a new run.log) or ``restart`` (appended to the run's log).
    case
        The validated case, for its title and its resolved form (JSON) in the log.
    argv
        The command line, to log it.
    """
    from ._version import __version__

    out = Path(out_dir)
    if out.suffix == ".h5":
        out = out.parent
    path = out / LOG_NAME
    # nothing is written into the folder before the run controller claims it (claim_folder): a run
    # refused before it starts leaves the log of the run there as it was
    handler = _DeferredFileHandler(path, mode="a" if command == "restart" else "w")
    handler.setLevel(logging.DEBUG if _state["level"] <= logging.DEBUG else logging.INFO)
    handler.setFormatter(logging.Formatter(_FORMAT))
    old_level = log.level
    log.addHandler(handler)
    log.setLevel(min(handler.level, _state["level"], log.level or logging.WARNING))
    rl = RunLog(path)
    rl.handler = handler
    _state["active"].append(rl)
    listener, installed = _compile_listener()
    rl.listener = listener
    try:
        import numba
        import numpy

        log.info("soilshock %s %s into %s (python %s, numpy %s, numba %s)", __version__, command, out,
                 sys.version.split()[0], numpy.__version__, numba.__version__)
        if argv:
            log.info("command line: %s", " ".join(argv))
        if case is not None:
            rl.case(case)
        with installed:
            try:
                yield rl
            except BaseException as exc:
                # INFO, not ERROR: the caller reports the error itself (the command line on stderr)
                log.info("stopped by %s: %s", type(exc).__name__, exc)
                raise
            finally:
                log.info("numba compile time %.3g s (0: every kernel from the cache)", rl.compile_time)
                log.info("total wall time %.4g s", time.perf_counter() - rl.t0)
    finally:
        _state["active"].remove(rl)
        log.removeHandler(handler)
        handler.close()  # (a run refused before it claimed its folder wrote nothing there)
        log.setLevel(old_level)


class _DeferredFileHandler(logging.Handler):
    """A file handler that keeps its records in memory until :meth:`open` (the folder claimed by the run),
    then writes them and every later one; a write that fails (a full disk) is dropped without a word."""

    def __init__(self, path: Path, mode: str):
        super().__init__()
        self.path, self.mode = Path(path), mode
        self.buffer: list[logging.LogRecord] = []
        self.file: logging.FileHandler | None = None

    @property
    def opened(self) -> bool:
        return self.file is not None

    def setFormatter(self, fmt) -> None:  # noqa: N802 - logging's name
        super().setFormatter(fmt)
        if self.file is not None:
            self.file.setFormatter(fmt)

    def open(self) -> None:
        if self.file is not None:
            return
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.file = logging.FileHandler(self.path, mode=self.mode, encoding="utf-8")
        except OSError:
            return
        self.file.setFormatter(self.formatter)
        self.file.setLevel(self.level)
        self.file.handleError = lambda record: None  # type: ignore[method-assign]  # a full disk: no traceback
        for record in self.buffer:
            self.file.handle(record)
        self.buffer = []

    def emit(self, record: logging.LogRecord) -> None:
        if self.file is not None:
            self.file.handle(record)
        elif len(self.buffer) < 10_000:
            self.buffer.append(record)

    def close(self) -> None:
        if self.file is not None:
            self.file.close()
        super().close()


def claim_folder(out_dir: str | Path) -> None:
    """The run controller has claimed ``out_dir`` (locked it, started its outputs): the run.log that is
    open for it starts writing."""
    out = Path(out_dir).resolve()
    for rl in _state["active"]:
        if rl.path.parent.resolve() == out:
            rl.handler.open()


def note_result(res) -> None:
    """Log a run's result into the run.log that is open (the command line's); no-op without one."""
    if _state["active"]:
        _state["active"][-1].result(res)


def note_failure(exc: BaseException) -> None:
    """Log why a run stopped (an error the caller handles itself) into the run.log that is open."""
    if _state["active"]:
        log.info("stopped by %s: %s", type(exc).__name__, exc)


def note_exit(status: int) -> int:
    """Log a command's exit status into the run.log that is open; returns it."""
    if _state["active"]:
        log.info("exit status %s", status)
    return status


def for_command(args, argv: list[str] | None = None):
    """The :func:`run_log` of a ``run`` or ``restart`` command line (a no-op context for the others)."""
    command = getattr(args, "command", "")
    if command == "run":
        return run_log(Path(args.out), command="run", argv=argv)
    if command == "restart" and Path(args.output).exists():
        return run_log(Path(args.output), command="restart", argv=argv)
    return contextlib.nullcontext()
