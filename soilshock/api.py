"""The Python API at the top of the package: run a case, open its results, sweep, report.

>>> import soilshock
>>> res = soilshock.run("examples/riemann/table1.toml", out="t1", set=["solver.cells=200"])  # doctest: +SKIP
>>> tree = soilshock.open("t1")                                     # doctest: +SKIP
>>> tree["gauges"].sigma.sel(gauge="right").plot()                   # doctest: +SKIP

Every name here is re-exported lazily by :mod:`soilshock` (``import soilshock`` stays fast:
nothing numerical is imported until it is used).  The runner is reached through
:func:`_run_case` and :func:`_restart` only, so that a new run layer is one change here.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

__all__ = ["Result", "run", "load_case", "open", "sweep", "report"]

CaseSource = "str | os.PathLike | Mapping | Case"


# --------------------------------------------------------------------------
# the one place that knows the run layer
# --------------------------------------------------------------------------
def _run_case(case, out_dir: Path, *, progress: bool, figure: bool):
    """Run ``case`` into ``out_dir`` with the package's runner; returns its RunResult."""
    from .runner import run_case

    return run_case(case, out_dir, progress=progress, figure=figure)


def _restart(out_dir: Path, *, progress: bool, figure: bool):
    from .runner import restart

    return restart(out_dir, progress=progress, figure=figure)


def _load_case(source, overrides: Sequence[str]):
    """``load_case`` of the package; None is the embedded Table 1 case (as ``soilshock run``)."""
    from .io.case import load_case as _load

    if source is None:
        from .problems.table1 import default_case_path

        source = default_case_path()
    return _load(source, list(overrides))


def _simulation_error():
    """The exception class of a run that went bad."""
    from .errors import SimulationError

    return SimulationError


# --------------------------------------------------------------------------
# the API
# --------------------------------------------------------------------------
@dataclass
class Result:
    """What :func:`run` did: where the outputs are, how the run ended, and its timings.

    Attributes
    ----------
    out : pathlib.Path
        The output folder.
    case : soilshock.io.case.Case
        The validated case that ran.
    status : str
        ``completed`` or ``stopped`` (a run that goes bad raises instead).
    t, step : float, int
        Simulated time [s] and step number at the end.
    wall_time, setup_time : float
        Seconds spent stepping (outputs included) and building the simulation.
    paths : dict of str to pathlib.Path
        The files written, by role (``results``, ``gauges``, ``history``, ``fields`` ...).
    run_result : object
        The runner's own result (``soilshock.runner.RunResult``), with the simulation object.
    """

    out: Path
    case: Any
    status: str
    t: float
    step: int
    wall_time: float
    setup_time: float
    paths: dict
    run_result: Any

    def open(self):
        """The results as an :class:`xarray.DataTree` (:func:`soilshock.open` of :attr:`out`)."""
        return open(self.out)

    def report(self, **kwargs):
        """The ground-shock table of an explosion run (:func:`soilshock.report` of :attr:`out`)."""
        return report(self.out, **kwargs)

    def summary(self) -> str:
        """The text ``soilshock run`` prints at the end."""
        return self.run_result.summary()


def load_case(source, set: Iterable[str] = ()):  # noqa: A002 - the name of the CLI option
    """Read, override and validate a case.

    Parameters
    ----------
    source
        A case file (TOML), TOML text, or a dict of the same tables; None: the embedded Table 1
        case (the default of ``soilshock run``).
    set
        Overrides ``"key.path=value"`` as for ``soilshock run --set`` (``"problem.velocity=100 m/s"``).

    Returns
    -------
    soilshock.io.case.Case
        The validated case (SI numbers inside).

    Raises
    ------
    soilshock.io.case.CaseError
        Every problem of the case, each naming its key, its value and what is allowed.
    """
    return _load_case(source, list(set))


def _as_case(case_or_path, overrides: Sequence[str]):
    from .io.case import Case

    if isinstance(case_or_path, Case):
        if overrides:
            from .io.hdf5 import resolved_case

            return _load_case(resolved_case(case_or_path), overrides)
        return case_or_path
    return _load_case(case_or_path, overrides)


def run(case_or_path, out: str | os.PathLike = "soilshock-out", set: Iterable[str] = (),  # noqa: A002
        *, progress: bool = False, figure: bool = True) -> Result:
    """Run a case, writing its outputs (``docs/outputs.md``) into a folder.

    Parameters
    ----------
    case_or_path
        A :class:`~soilshock.io.case.Case`, a case file, TOML text or a dict; None: the embedded
        Table 1 case.
    out
        Output folder (created; an earlier run's files there are replaced).
    set
        Overrides ``"key.path=value"`` as for ``soilshock run --set``.
    progress
        Show a progress bar on stderr.
    figure
        Draw the run's figure at the end (profiles.png, forces.png, history.png).

    Returns
    -------
    Result
        The output folder, the status and the timings; ``.open()`` reads the results.

    Raises
    ------
    soilshock.io.case.CaseError
        A bad case or override.
    soilshock.errors.SimulationError
        The run went bad (the message names the cell, the step and the time); what was written
        stays readable.
    """
    from .logs import run_log

    case = _as_case(case_or_path, list(set))
    out = Path(out)
    with run_log(out, command="run", case=case) as log:
        res = _run_case(case, out, progress=progress, figure=figure)
        log.result(res)
    return _result(out, res)


def _result(out: Path, res) -> Result:
    return Result(out=out, case=res.case, status=res.status, t=float(res.t), step=int(res.step),
                  wall_time=float(res.wall_time), setup_time=float(res.setup_time), paths=dict(res.paths),
                  run_result=res)


def open(path: str | os.PathLike):  # noqa: A001 - soilshock.open, as the issue names it
    """The results of a run as an :class:`xarray.DataTree`, with units and descriptions.

    Parameters
    ----------
    path
        A run's output folder (1D or 2D), its ``results.h5``, a 2D ``fields_NNNN.h5`` file, or a
        netCDF file written by ``soilshock export OUT --netcdf FILE.nc``.

    Returns
    -------
    xarray.DataTree
        Children ``snapshots`` (1D: time, cell), ``reference`` (1D Riemann: the exact solution),
        ``fields`` (2D: time, i, j), ``history`` (2D: time), ``gauges`` (gauge, time); the run's
        metadata and resolved case (JSON, ``case``) in the attributes.  ``docs/outputs.md``
        lists every variable.

    Examples
    --------
    >>> tree = soilshock.open("soilshock-out")                       # doctest: +SKIP
    >>> snaps = tree["snapshots"].to_dataset()                        # doctest: +SKIP
    >>> snaps.sigma.sel(time=1e-3, method="nearest").plot(x="x")      # doctest: +SKIP
    """
    from .io.dataset import open_run

    return open_run(path)


def sweep(case_or_path, set: Sequence[str] = (), out: str | os.PathLike = "soilshock-sweep",  # noqa: A002
          **kwargs):
    """Run a case over lists and products of values, in parallel; returns the summary dataset.

    A thin front of :func:`soilshock.sweeps.run_sweep` (its parameters: ``workers``,
    ``scheduler``, ``scalars``, ``retry_failed``, ``figure``, ``plot``).

    Parameters
    ----------
    case_or_path
        The base case (file, text, dict or Case).
    set
        ``"key.path=v1,v2,v3"`` (swept: one dimension per key, the product of all) or
        ``"key.path=value"`` (a fixed override of every case).
    out
        The sweep folder: one folder per case, ``summary.csv``, ``summary.nc``, ``summary.png``.

    Returns
    -------
    xarray.Dataset
        One dimension per swept key (coordinate: its values in SI), the chosen scalars, and
        ``status``, ``folder``, ``message`` of every case.
    """
    from .sweeps import run_sweep

    return run_sweep(case_or_path, list(set), out, **kwargs)


def report(path: str | os.PathLike, **kwargs):
    """The ground-shock table of an explosion run at its gauges (:func:`soilshock.groundshock.ground_shock`).

    Returns
    -------
    xarray.Dataset
        Over ``gauge`` (sorted by range): range, scaled range, peak particle velocity, peak radial
        stress, arrival time, positive-phase duration and impulse; the charge mass in the attributes.
    """
    from .groundshock import ground_shock

    return ground_shock(path, **kwargs)
