"""Running a case: one controller for every problem type and dimension, its outputs as plug-ins.

``run_case(case, out_dir, ...)`` runs a case from its start, ``restart(out_dir, ...)``
continues it from its checkpoint; both return a :class:`RunResult`.  The loop is
:mod:`soilshock.runner.controller`, the outputs (snapshots, gauges, histories,
checkpoints, the progress bar, the figures) are the trackers of
:mod:`soilshock.runner.trackers`; ``docs/architecture.md`` describes both.
"""

from .controller import Interrupted, RunResult, restart, run_case, snapshot_plan
from .folder import FolderInUse
from .trackers import format_time

__all__ = ["FolderInUse", "Interrupted", "RunResult", "format_time", "restart", "run_case", "snapshot_plan"]
