"""The time loop shared by every scheme: steps of the stable length, landing exactly on stop times.

A scheme provides ``t``, ``step``, ``dt_first``, ``stable_dt()`` and
``advance(dt)``, and ``collapse_error(dt)`` (the error for a time step that
collapsed, naming the cell that made it); it may replace
``_landing_dt(dt, target)`` (the cross scheme takes equal steps to a target).
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

from ...errors import SimulationError


class StepLoop:
    """The driving loop of a simulation (mixed into each scheme's simulation class)."""

    def run(self, t_end: float, *, stop_times: Sequence[float] = (), on_step: Callable | None = None,
            on_stop_time: Callable | None = None, dt_collapse: float = 1e-6, max_steps: int = 10**9) -> None:
        """Advance to t_end, landing exactly on each of ``stop_times``.

        ``on_step(sim)`` runs after every step, ``on_stop_time(sim)`` on landing
        on a stop time.  The run stops with a SimulationError if dt falls below
        ``dt_collapse`` times the first step's dt (a collapsing time step), and
        after ``max_steps`` steps (counted from step 0).
        """
        stops = sorted(t for t in stop_times if self.t < t <= t_end)
        while self.t < t_end * (1 - 1e-14):
            dt = self.stable_dt()
            if self.dt_first is None:
                self.dt_first = dt
            if not (dt > dt_collapse * self.dt_first) or not math.isfinite(dt):
                raise self.collapse_error(dt)
            dt, landing = self._landing_dt(dt, stops[0] if stops else t_end)
            target = stops[0] if stops else t_end
            self.advance(dt)
            if landing:
                self.t = target
            if on_step is not None:
                on_step(self)
            if landing and stops:
                stops.pop(0)
                if on_stop_time is not None:
                    on_stop_time(self)
            if self.step >= max_steps:
                break

    def _landing_dt(self, dt: float, target: float) -> tuple[float, bool]:
        """The step toward ``target``: the stable one, the rest if it lands, two even halves for a sliver."""
        if self.t + dt >= target * (1 - 1e-14):
            return target - self.t, True
        if self.t + 2 * dt > target:
            return 0.5 * (target - self.t), False
        return dt, False

    def collapse_error(self, dt: float) -> SimulationError:  # pragma: no cover - every scheme has its own
        return SimulationError(f"the time step collapsed to {dt:.3g} s at step {self.step}", step=self.step,
                               time=self.t, index=-1)
