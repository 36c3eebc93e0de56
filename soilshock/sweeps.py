"""Sweeps: one case run over lists and products of values, in parallel, with a summary table.

``soilshock sweep CASE --set problem.velocity=50,100,200,400 --set solver.cells=100,200``
runs the 4 x 2 cases of the product (the first key varies slowest), each into its own
folder of the sweep folder, on local worker processes (``--workers N``, default the number of
cores) or on a Dask cluster (``--scheduler ADDRESS``; the extra ``soilshock[sweep]``).  A
``--set`` with one value is a fixed override of every case.  Values are split at the commas
outside brackets, braces and quotes, so ``--set "output.times=['1 us', '2 us'],['5 us']"`` sweeps
two lists.

Every case is validated before anything runs (a bad value is an input error naming the case,
the key and what is allowed).  A case that goes bad during its run is reported and the others go
on.  A finished case (completed, stopped or failed) leaves ``sweep-case.json`` in its folder;
running the same sweep again skips it, so an interrupted sweep resumes (``retry_failed`` runs the
failed ones again).

The sweep folder holds ``sweep.json`` (what was swept), one folder per case (the run's outputs,
``run.log``, ``sweep-case.json``), and the summary of chosen scalars: ``summary.csv``,
``summary.nc`` (an :class:`xarray.Dataset` with one dimension per swept key) and
``summary.png``.  The scalars of a case come from its output files (:func:`case_scalars`):
the peak, the final value and the late mean (:func:`late_mean`: the time mean over the second
half of the run) of every history column of a 2D run (``peak_contact_force``,
``final_penetration``, ``late_mean_contact_force``, ``peak_force_bottom`` ...), the scalars its
problem type declares (``ProblemType.scalars``, e.g. ``peak_contact_force_2d`` of a rod impact),
the peak pressure and peak speed at every gauge (``peak_p_NAME``, ``peak_speed_NAME``), the L1
errors of a Riemann run against the exact solution (``l1_error_u`` ...), and of every run
``end_time`` and ``wall_time``.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import itertools
import json
import math
import os
import platform
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

__all__ = ["SweepInputError", "SweepPlan", "SweepCase", "split_values", "plan_sweep", "available_scalars",
           "case_scalars", "late_mean", "run_sweep", "CASE_MARKER", "SUMMARY_NAME"]

CASE_MARKER = "sweep-case.json"
SWEEP_NAME = "sweep.json"
SUMMARY_NAME = "summary"
#: statuses of a finished case (it is skipped when the sweep runs again)
FINISHED = ("completed", "stopped", "failed")


class SweepInputError(ValueError):
    """A sweep that cannot start: a bad --set, a case that does not validate, an unknown scalar."""


# --------------------------------------------------------------------------
# the plan: which cases
# --------------------------------------------------------------------------
def split_values(text: str) -> list[str]:
    """``"50,100,'a,b',[1, 2]"`` -> ``["50", "100", "'a,b'", "[1, 2]"]``: commas outside brackets and quotes."""
    out, depth, quote, cur = [], 0, "", []
    for ch in text:
        if quote:
            cur.append(ch)
            if ch == quote:
                quote = ""
            continue
        if ch in "'\"":
            quote = ch
        elif ch in "[{(":
            depth += 1
        elif ch in "]})":
            depth -= 1
        elif ch == "," and depth == 0:
            out.append("".join(cur).strip())
            cur = []
            continue
        cur.append(ch)
    out.append("".join(cur).strip())
    return out


@dataclass
class SweepCase:
    """One case of a sweep: its swept values (as given), its overrides and its folder."""

    index: int
    values: dict[str, str]
    overrides: list[str]
    folder: str
    case: Any = None
    si_values: dict[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        return ", ".join(f"{k}={v}" for k, v in self.values.items())


@dataclass
class SweepPlan:
    """The product of the swept values, the fixed overrides, and the base case (a raw dict)."""

    base: dict
    base_name: str
    keys: list[str]
    values: dict[str, list[str]]
    fixed: list[str]
    cases: list[SweepCase]

    @property
    def dims(self) -> dict[str, str]:
        """Dimension name of each swept key: its last part when that is unique, else the whole key."""
        leaves = [k.split(".")[-1] for k in self.keys]
        return {k: (leaf if leaves.count(leaf) == 1 and not leaf.isdigit() else k)
                for k, leaf in zip(self.keys, leaves)}

    @property
    def digest(self) -> str:
        """Hash of the base case and the fixed overrides: a case folder of another sweep is not reused."""
        text = json.dumps({"base": self.base, "fixed": self.fixed}, sort_keys=True, default=str)
        return hashlib.sha1(text.encode()).hexdigest()[:16]


def _raw_case(source) -> tuple[dict, str]:
    """The base case as a plain dict of tables (from a file, TOML text, a dict or a Case)."""
    import tomllib

    from .io.case import Case

    if isinstance(source, Case):
        from .io.hdf5 import resolved_case

        return resolved_case(source), "(a Case object)"
    if isinstance(source, Mapping):
        return json.loads(json.dumps(source, default=str)), "(a dict)"
    if source is None:
        from .problems.table1 import default_case_path

        source = default_case_path()
    path = Path(source)
    if isinstance(source, (str, os.PathLike)) and (isinstance(source, os.PathLike) or "\n" not in str(source)):
        if not path.is_file():
            raise SweepInputError(f"case file {source}: no such file")
        try:
            return tomllib.loads(path.read_text()), str(path)
        except tomllib.TOMLDecodeError as exc:
            raise SweepInputError(f"case file {path}: not valid TOML: {exc}") from None
    try:
        return tomllib.loads(str(source)), "(TOML text)"
    except tomllib.TOMLDecodeError as exc:
        raise SweepInputError(f"case text: not valid TOML: {exc}") from None


def _folder_name(values: Mapping[str, str], dims: Mapping[str, str]) -> str:
    parts = [f"{dims[k]}={v}" for k, v in values.items()]
    name = re.sub(r"[^A-Za-z0-9._=+-]+", "_", "__".join(parts)).strip("_.")
    return (name or "case")[:120]


def _value_at(case, key: str) -> Any:
    """The validated (SI) value of ``key`` in a case, or None when it is not a plain number."""
    node: Any = case
    for part in key.split("."):
        if isinstance(node, (list, tuple)) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        elif isinstance(node, Mapping) and part in node:
            node = node[part]
        elif hasattr(node, part):
            node = getattr(node, part)
        else:
            return None
    if isinstance(node, bool) or not isinstance(node, (int, float)):
        return None
    return node


def plan_sweep(case_or_path, sets: Sequence[str]) -> SweepPlan:
    """Parse the ``--set`` strings into the cases of a sweep and validate every one of them.

    Raises
    ------
    SweepInputError
        A ``--set`` without ``=`` or with an empty value, a key given twice, or a case that does
        not validate (the message names the case and every problem of it).
    """
    from .io.case import CaseError, load_case

    base, name = _raw_case(case_or_path)
    keys, values, fixed = [], {}, []
    for text in sets:
        key, sep, rhs = text.partition("=")
        key = key.strip()
        if not sep or not key:
            raise SweepInputError(f"--set {text!r}: expected KEY.PATH=VALUE or KEY.PATH=V1,V2,...")
        items = split_values(rhs)
        if any(v == "" for v in items):
            raise SweepInputError(f"--set {text!r}: an empty value in the list (values: {items})")
        if key in values or any(f.split("=", 1)[0].strip() == key for f in fixed):
            raise SweepInputError(f"--set {text!r}: the key {key} is given twice")
        if len(items) == 1:
            fixed.append(f"{key}={items[0]}")
        else:
            keys.append(key)
            values[key] = items
    plan = SweepPlan(base=base, base_name=name, keys=keys, values=values, fixed=fixed, cases=[])
    dims = plan.dims
    seen: dict[str, int] = {}
    problems = []
    for index, combo in enumerate(itertools.product(*(values[k] for k in keys))):
        vals = dict(zip(keys, combo))
        folder = _folder_name(vals, dims) if keys else "case"
        if folder in seen:
            folder = f"{folder}-{index:04d}"
        seen[folder] = index
        overrides = fixed + [f"{k}={v}" for k, v in vals.items()]
        sc = SweepCase(index=index, values=vals, overrides=overrides, folder=folder)
        try:
            sc.case = load_case(json.loads(json.dumps(base)), overrides)
        except CaseError as exc:
            problems.append(f"case {sc.label or '(the only one)'}: {exc}")
            continue
        sc.si_values = {k: _value_at(sc.case, k) for k in keys}
        plan.cases.append(sc)
    if problems:
        more = f"\n(and {len(problems) - 5} more cases)" if len(problems) > 5 else ""
        raise SweepInputError("\n".join(problems[:5]) + more)
    return plan


# --------------------------------------------------------------------------
# scalars of a finished case
# --------------------------------------------------------------------------
def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]+", "_", name).strip("_") or "x"


#: history columns of the 2D problem types (docs/outputs.md), as soilshock.open names them
_HISTORY = {"rod_impact": {"contact_force": "N", "section_force": "N", "penetration": "m"},
            "grid2d": {"mass": "kg", "momentum_x": "kg m/s", "momentum_y": "kg m/s", "force_left": "N",
                       "force_right": "N", "force_bottom": "N", "force_top": "N"}}


def available_scalars(case) -> dict[str, tuple[str, str]]:
    """The scalars a case's run gives: name -> (units, description), known before it runs."""
    out: dict[str, tuple[str, str]] = {}
    kind = case.problem.type
    for col, units in _HISTORY.get(kind, {}).items():
        out[f"peak_{col}"] = (units, f"largest {col.replace('_', ' ')} of the history")
        out[f"final_{col}"] = (units, f"{col.replace('_', ' ')} at the end of the history")
        out[f"late_mean_{col}"] = (units, f"time mean of the {col.replace('_', ' ')} over the second half of "
                                          f"the history (t_end / 2 to t_end)")
    for name, scalar in _problem_scalars(case).items():
        out[name] = (scalar.units, scalar.description)
    for g in case.output.gauges:
        out[f"peak_p_{_safe(g.name)}"] = ("Pa", f"peak pressure at gauge {g.name}")
        out[f"peak_speed_{_safe(g.name)}"] = ("m/s", f"peak speed at gauge {g.name}")
    if kind == "riemann":
        for q, units in (("u", "m/s"), ("sigma", "Pa"), ("p", "Pa"), ("rho", "kg/m^3")):
            out[f"l1_error_{q}"] = (units, f"mean |{q} - exact| over the cells at the end")
    out["end_time"] = ("s", "simulated time reached")
    out["wall_time"] = ("s", "wall time of the case (its process)")
    return out


def _peak(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else math.nan


def late_mean(t, values) -> float:
    """The time mean of a history over the second half of its time, t_end / 2 to t_end.

    The trapezoidal rule on the recorded points, the value at t_end / 2 interpolated
    linearly; the points may be unevenly spaced (a 2D history has a row per step).
    Why the second half: a run's early transient (a rod impact's first decay and the
    release from the rod's edge, over by about 25 us at the paper's sizes:
    docs/verification.md 8.6) is left out, and the window scales with the run. NaN
    for fewer than two finite points or a history that does not start before
    t_end / 2.
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float)
    keep = np.isfinite(t) & np.isfinite(v)
    t, v = t[keep], v[keep]
    if t.size < 2:
        return math.nan
    t_end = float(t[-1])
    t_start = 0.5 * t_end
    if t[0] > t_start or t_end <= t_start:
        return math.nan
    inside = t > t_start
    tw = np.concatenate(([t_start], t[inside]))
    vw = np.concatenate(([np.interp(t_start, t, v)], v[inside]))
    return float(np.sum(0.5 * (vw[1:] + vw[:-1]) * np.diff(tw)) / (t_end - t_start))


def _problem_scalars(case) -> dict:
    """The scalars the case's problem type declares (``ProblemType.scalars``): name -> RunScalar."""
    from .problems.registry import problem_type

    declare = problem_type(case).scalars
    return declare(case) if declare is not None else {}


def case_scalars(folder: str | Path) -> dict[str, float]:
    """The scalars of a run's output folder (see :func:`available_scalars`), read from its files."""
    from .io.dataset import open_run

    tree = open_run(folder)
    out: dict[str, float] = {}
    if "history" in tree.children:
        hist = tree["history"].to_dataset()
        t = np.asarray(hist.time.values, dtype=float)
        for name, var in hist.data_vars.items():
            v = np.asarray(var.values, dtype=float)
            out[f"peak_{name}"] = _peak(v)
            out[f"final_{name}"] = float(v[-1]) if v.size else math.nan
            out[f"late_mean_{name}"] = late_mean(t, v)
        out["end_time"] = float(hist.time.values[-1]) if hist.sizes["time"] else 0.0
        if "case" in tree.attrs:  # the resolved case, written with the history
            from .io.case import load_case

            for name, scalar in _problem_scalars(load_case(json.loads(tree.attrs["case"]))).items():
                out[name] = float(scalar.value(hist))
    if "snapshots" in tree.children:
        snaps = tree["snapshots"].to_dataset()
        out["end_time"] = float(snaps.time.values[-1]) if snaps.sizes["time"] else 0.0
    if "reference" in tree.children:
        for k, v in tree["reference"].attrs.items():
            if k.startswith("l1_error_"):
                out[k] = float(v)
    if "gauges" in tree.children:
        g = tree["gauges"].to_dataset()
        two_d = "u_x" in g
        for k, name in enumerate(g.gauge.values.tolist()):
            out[f"peak_p_{_safe(name)}"] = _peak(np.asarray(g.p.values[k]))
            speed = (np.hypot(g.u_x.values[k], g.u_y.values[k]) if two_d else np.abs(g.u.values[k]))
            out[f"peak_speed_{_safe(name)}"] = _peak(np.asarray(speed))
    return out


# --------------------------------------------------------------------------
# one case (runs in a worker)
# --------------------------------------------------------------------------
def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, default=str))
    tmp.replace(path)


def run_one(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run one case of a sweep into its folder and write its ``sweep-case.json``; returns that record.

    ``task``: ``base`` (the raw case dict), ``overrides``, ``folder``, ``digest``, ``figure``.
    A run that goes bad, or any other error of the case, is recorded (status ``failed``, the
    message), not raised: the other cases go on.  An interrupt is raised (no record: the case runs
    again when the sweep resumes).
    """
    from ._version import __version__
    from .errors import SimulationError
    from .io.case import load_case
    from .runner import run_case
    from .logs import run_log

    folder = Path(task["folder"])
    folder.mkdir(parents=True, exist_ok=True)
    (folder / CASE_MARKER).unlink(missing_ok=True)
    record: dict[str, Any] = {"overrides": list(task["overrides"]), "digest": task["digest"],
                              "soilshock_version": __version__, "host": platform.node(), "pid": os.getpid(),
                              "started": _dt.datetime.now(_dt.timezone.utc).astimezone().isoformat(
                                  timespec="seconds")}
    t0 = time.perf_counter()
    try:
        case = load_case(json.loads(json.dumps(task["base"])), list(task["overrides"]))
        with run_log(folder, command="run", case=case) as log:
            res = run_case(case, folder, progress=False, figure=bool(task.get("figure", True)))
            log.result(res)
        record.update(status=res.status, message="; ".join(getattr(res, "notes", []) or []))
    except SimulationError as exc:
        record.update(status="failed", message=f"simulation failed: {exc}")
    except Exception as exc:  # a case that cannot run must not stop the sweep
        record.update(status="failed", message=f"{type(exc).__name__}: {exc}")
    record["wall_time"] = time.perf_counter() - t0
    try:
        scalars = case_scalars(folder)
    except Exception as exc:  # nothing readable was written (e.g. it failed before its first output)
        scalars = {}
        record["scalars_message"] = f"no scalars: {type(exc).__name__}: {exc}"
    scalars["wall_time"] = record["wall_time"]
    record["scalars"] = scalars
    _write_json(folder / CASE_MARKER, record)
    return record


def _finished(folder: Path, overrides: list[str], digest: str, retry_failed: bool) -> dict | None:
    """The record of a case finished by an earlier invocation of the same sweep, else None."""
    path = folder / CASE_MARKER
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if record.get("overrides") != overrides or record.get("digest") != digest:
        return None
    if record.get("status") not in FINISHED or (retry_failed and record.get("status") == "failed"):
        return None
    return record


# --------------------------------------------------------------------------
# executing many
# --------------------------------------------------------------------------
def _local_pool(workers: int):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # spawn: a fresh interpreter per worker (no forked numba/threads state); kernels load from the cache
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_pool_worker_start)


def _pool_worker_start() -> None:
    """A local pool's worker compiles nothing in the background (the workers take the cores already)."""
    os.environ["SOILSHOCK_BACKGROUND_COMPILE"] = "0"


def _execute(tasks: list[dict], *, workers: int, scheduler, on_done: Callable[[int, dict], None]) -> None:
    """Run the tasks: in this process (one worker), in local processes, or on a Dask cluster."""
    if not tasks:
        return
    if scheduler is not None:
        _execute_dask(tasks, scheduler, on_done)
        return
    if workers <= 1:
        for k, task in enumerate(tasks):
            on_done(k, run_one(task))
        return
    from concurrent.futures import as_completed

    pool = _local_pool(min(workers, len(tasks)))
    try:
        futures = {pool.submit(run_one, task): k for k, task in enumerate(tasks)}
        for fut in as_completed(futures):
            k = futures[fut]
            try:
                record = fut.result()
            except Exception as exc:  # the worker process died (killed, out of memory)
                record = {"status": "failed", "message": f"the worker died: {type(exc).__name__}: {exc}",
                          "scalars": {}}
            on_done(k, record)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _execute_dask(tasks: list[dict], scheduler, on_done) -> None:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise SweepInputError("--scheduler needs dask.distributed: pip install 'soilshock[sweep]'") from None
    own = not isinstance(scheduler, Client)
    try:
        client = Client(scheduler, timeout="20s") if own else scheduler
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepInputError(f"--scheduler {scheduler!r}: cannot connect to a Dask scheduler there ({exc})") \
            from None
    try:
        futures = client.map(run_one, tasks, pure=False, key=[f"soilshock-{t['folder']}-{time.time_ns()}"
                                                             for t in tasks])
        index = {f.key: k for k, f in enumerate(futures)}
        try:
            for fut in as_completed(futures):
                try:
                    record = fut.result()
                except Exception as exc:  # the worker died or the task was lost
                    record = {"status": "failed", "message": f"the Dask task failed: {type(exc).__name__}: {exc}",
                              "scalars": {}}
                on_done(index[fut.key], record)
        except BaseException:
            client.cancel(futures)
            raise
    finally:
        if own:
            client.close()


# --------------------------------------------------------------------------
# the sweep
# --------------------------------------------------------------------------
def _say(text: str, verbose: bool) -> None:
    if verbose:
        print(text, file=sys.stderr, flush=True)


def run_sweep(case_or_path, sets: Sequence[str], out: str | os.PathLike = "soilshock-sweep", *,
              workers: int | None = None, scheduler=None, scalars: Iterable[str] | None = None,
              retry_failed: bool = False, figure: bool = False, plot: bool = True, verbose: bool = False,
              _on_case_done: Callable[[dict], None] | None = None):
    """Run a sweep and write its summary; returns the summary as an :class:`xarray.Dataset`.

    Parameters
    ----------
    case_or_path
        The base case: a case file, TOML text, a dict of tables, a Case, or None (Table 1).
    sets
        ``"key.path=v1,v2,..."`` swept (the product over keys), ``"key.path=value"`` fixed.
    out
        The sweep folder (created): one folder per case, ``sweep.json``, ``summary.csv``,
        ``summary.nc``, ``summary.png``.
    workers
        Local worker processes (default: the number of cores, at most the number of cases;
        1 runs the cases one after the other in this process).
    scheduler
        A Dask scheduler address (``tcp://host:8786``) or a ``distributed.Client``: run there
        instead of locally.  The output folder must be reachable from the workers.
    scalars
        Names of the scalars in the summary (default: every one the cases give;
        :func:`available_scalars`).
    retry_failed
        Run the cases that failed in an earlier invocation again (default: they are finished).
    figure
        Let each run draw its own figure (off by default: a sweep's figure is summary.png).
    plot
        Draw ``summary.png``.
    verbose
        One line per case on stderr as it finishes.

    Returns
    -------
    xarray.Dataset
        Dimensions: the swept keys (coordinates their SI values when they are numbers, else the
        values as given); variables: the scalars (NaN where a case failed), ``status``,
        ``message``, ``folder`` and ``reused`` (1: finished by an earlier invocation) per case.

    Raises
    ------
    SweepInputError
        The sweep cannot start (bad --set, a case that does not validate, an unknown scalar).
    KeyboardInterrupt
        Interrupted: the finished cases keep their records and the summary so far is written;
        the same call resumes.
    """
    from ._version import __version__

    plan = plan_sweep(case_or_path, sets)
    out = Path(out)
    available: dict[str, tuple[str, str]] = {}
    for sc in plan.cases:
        for k, v in available_scalars(sc.case).items():
            available.setdefault(k, v)
    chosen = list(available) if scalars is None else list(scalars)
    unknown = [s for s in chosen if s not in available]
    if unknown:
        raise SweepInputError(f"--scalar {', '.join(unknown)}: not given by these cases; allowed: "
                              f"{', '.join(available)}")
    out.mkdir(parents=True, exist_ok=True)
    _write_json(out / SWEEP_NAME, {"soilshock_version": __version__, "base_case": plan.base_name,
                                   "swept": plan.values, "fixed": plan.fixed, "digest": plan.digest,
                                   "cases": {sc.folder: sc.overrides for sc in plan.cases}, "base": plan.base})
    records: list[dict | None] = [None] * len(plan.cases)
    reused = [False] * len(plan.cases)
    tasks, where = [], []
    for k, sc in enumerate(plan.cases):
        rec = _finished(out / sc.folder, sc.overrides, plan.digest, retry_failed)
        if rec is not None:
            records[k], reused[k] = rec, True
            _say(f"[{sc.index + 1}/{len(plan.cases)}] {sc.label}: {rec['status']} earlier, skipped", verbose)
            continue
        tasks.append({"base": plan.base, "overrides": sc.overrides, "folder": str(out / sc.folder),
                      "digest": plan.digest, "figure": figure})
        where.append(k)
    n_workers = workers if workers is not None else (os.cpu_count() or 1)
    done = [sum(r is not None for r in records)]

    def on_done(j: int, record: dict) -> None:
        k = where[j]
        records[k] = record
        done[0] += 1
        sc = plan.cases[k]
        msg = f": {record.get('message')}" if record.get("status") == "failed" else ""
        _say(f"[{done[0]}/{len(plan.cases)}] {sc.label}: {record.get('status')} in "
             f"{record.get('wall_time', math.nan):.3g} s{msg}", verbose)
        if _on_case_done is not None:
            _on_case_done(record)

    try:
        _execute(tasks, workers=n_workers, scheduler=scheduler, on_done=on_done)
    finally:
        ds = _summary(plan, records, reused, chosen, available)
        _write_summary(ds, plan, out, plot)
    return ds


def _summary(plan: SweepPlan, records, reused, chosen, available):
    """The summary dataset: one dimension per swept key, the scalars and the status of each case."""
    import xarray as xr

    from ._version import __version__

    dims = plan.dims
    shape = tuple(len(plan.values[k]) for k in plan.keys)
    coords: dict[str, Any] = {}
    for d, key in enumerate(plan.keys):
        given = plan.values[key]
        stride = int(np.prod(shape[d + 1:], dtype=int))
        si = [plan.cases[j * stride].si_values.get(key) for j in range(len(given))]
        if all(v is not None for v in si) and len(set(si)) == len(si):
            kind = int if all(isinstance(v, int) for v in si) else float
            coords[dims[key]] = (dims[key], np.array(si, dtype=kind),
                                 {"key": key, "long_name": key, "description": f"{key} (SI, as validated)",
                                  "given": ", ".join(given)})
        else:
            coords[dims[key]] = (dims[key], np.array(given, dtype=str),
                                 {"key": key, "long_name": key, "description": f"{key} as given to --set"})
    names = [dims[k] for k in plan.keys]
    data: dict[str, Any] = {}
    for s in chosen:
        arr = np.full(len(plan.cases), np.nan)
        for k, rec in enumerate(records):
            if rec is not None and rec.get("status") in ("completed", "stopped"):
                v = rec.get("scalars", {}).get(s)
                arr[k] = math.nan if v is None else float(v)
        units, desc = available[s]
        data[s] = (names, arr.reshape(shape), {"units": units, "long_name": s, "description": desc})
    data["status"] = (names, np.array([r.get("status", "not run") if r else "not run" for r in records],
                                      dtype=str).reshape(shape),
                      {"description": "completed, stopped, failed, or not run (interrupted before it)"})
    data["message"] = (names, np.array([(r or {}).get("message", "") or "" for r in records], dtype=str)
                       .reshape(shape), {"description": "why a case failed or stopped"})
    data["folder"] = (names, np.array([sc.folder for sc in plan.cases], dtype=str).reshape(shape),
                      {"description": "the case's output folder in the sweep folder"})
    data["reused"] = (names, np.array(reused, dtype=np.int8).reshape(shape),
                      {"units": "1", "description": "1: finished by an earlier invocation of the sweep, skipped"})
    attrs = {"soilshock_version": __version__, "base_case": plan.base_name,
             "fixed": "; ".join(plan.fixed), "swept": "; ".join(f"{k}={','.join(v)}" for k, v in plan.values.items()),
             "case": json.dumps(plan.base, default=str),
             "created": _dt.datetime.now(_dt.timezone.utc).astimezone().isoformat(timespec="seconds")}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _write_summary(ds, plan: SweepPlan, out: Path, plot: bool) -> None:
    """summary.csv (commented header, one row per case, the values as given), summary.nc, summary.png."""
    import csv

    keys = list(ds.dims)
    scalar_names = [v for v in ds.data_vars if v not in ("status", "message", "folder", "reused")]
    columns = {name: ds[name].values.ravel() for name in list(ds.data_vars)}  # C order: the order of the cases
    tmp = out / f"{SUMMARY_NAME}.csv.tmp"
    with open(tmp, "w", newline="", encoding="utf-8") as fh:
        for key in ("soilshock_version", "created", "base_case", "swept", "fixed", "case"):
            fh.write(f"# {key}: {ds.attrs.get(key, '')}\n")
        w = csv.writer(fh)
        units = [f" [{ds[s].attrs['units']}]" if ds[s].attrs.get("units") else "" for s in scalar_names]
        w.writerow(plan.keys + ["status", "folder"] + [s + u for s, u in zip(scalar_names, units)] + ["message"])
        for j, sc in enumerate(plan.cases):
            w.writerow([sc.values[k] for k in plan.keys] + [columns["status"][j], columns["folder"][j]]
                       + [repr(float(columns[s][j])) for s in scalar_names] + [columns["message"][j]])
    tmp.replace(out / f"{SUMMARY_NAME}.csv")
    tmp = out / f"{SUMMARY_NAME}.nc.tmp"
    ds.to_netcdf(tmp, engine="h5netcdf")
    tmp.replace(out / f"{SUMMARY_NAME}.nc")
    if plot and keys and scalar_names:
        _plot_summary(ds, scalar_names, out / f"{SUMMARY_NAME}.png")


def _text(v) -> str:
    v = v.item() if hasattr(v, "item") else v
    return repr(v) if isinstance(v, float) else str(v)


def _plot_summary(ds, scalar_names: list[str], path: Path) -> Path:
    """Each scalar against the first swept key, one line per combination of the others."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(ds.dims)
    x_dim, others = keys[0], keys[1:]
    shown = [s for s in scalar_names if s != "wall_time" and np.isfinite(ds[s].values).any()][:6] or ["wall_time"]
    ncol = min(3, len(shown))
    nrow = math.ceil(len(shown) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.3 * nrow), squeeze=False)
    xv = ds[x_dim].values
    numeric = xv.dtype.kind in "fi"
    xs = xv if numeric else np.arange(len(xv))
    combos = list(itertools.product(*(range(ds.sizes[o]) for o in others)))[:8]
    for ax, s in zip(axes.ravel(), shown):
        for combo in combos:
            sel = ds[s].isel(dict(zip(others, combo)))
            label = ", ".join(f"{o}={_text(ds[o].values[c])}" for o, c in zip(others, combo))
            ax.plot(xs, sel.values, "o-", label=label or None)
        ax.set_xlabel(f"{ds[x_dim].attrs.get('key', x_dim)}")
        if not numeric:
            ax.set_xticks(xs, [str(v) for v in xv], rotation=30, fontsize=7)
        units = ds[s].attrs.get("units", "")
        ax.set_ylabel(f"{s} [{units}]" if units else s)
        ax.grid(alpha=0.3)
        if others:
            ax.legend(fontsize=6)
    for ax in axes.ravel()[len(shown):]:
        ax.set_visible(False)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
