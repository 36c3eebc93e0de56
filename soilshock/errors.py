"""The errors of soilshock, in one place (every layer may raise them; none imports upward).

* :class:`SimulationError` -- a run that went bad (names the cell or face, the step, the time);
* :class:`StrongShockWarning` -- a run whose set-up will give results far from the truth (the
  cross scheme without artificial viscosity meeting a strong shock).

Input errors of case files are :class:`soilshock.io.case.CaseError`; unreadable or unfit
checkpoints :class:`soilshock.io.checkpoint.CheckpointError`.
"""

from __future__ import annotations


class SimulationError(RuntimeError):
    """A run that went bad: names the cell, the step and the time."""

    def __init__(self, message: str, *, step: int, time: float, index: int):
        super().__init__(message)
        self.step, self.time, self.index = step, time, index


class StrongShockWarning(UserWarning):
    """A run set up to meet strong shocks with a scheme that will not resolve them (no viscosity)."""
