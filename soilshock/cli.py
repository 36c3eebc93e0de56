"""Command line: ``soilshock run | restart | export | plot | sweep | report | validate | riemann``.

Input errors (bad case files, bad options) print one clear message and exit
with status 2, never a traceback; a simulation that goes bad prints the cell,
the step and the time and exits with status 1 (its output so far stays
readable).  The commands are thin layers on :mod:`soilshock.runner` (one run
controller for every problem type) and :mod:`soilshock.io`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from . import logs
from .io.history import history_files

EXIT_FAILED = 1       # the simulation went bad (SimulationError)
EXIT_INPUT = 2        # bad input
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143  # SIGTERM (128 + 15), as a scheduler or `timeout` expects
#: the most sample points of `soilshock riemann --points` (riemann.points allows as many)
MAX_POINTS = 10_000_000


class InputError(Exception):
    """Bad input from the user: reported without a traceback."""


def _load(case_path: str | None, overrides: list[str]):
    from .io.case import CaseError, load_case
    from .problems.table1 import default_case_path

    path = default_case_path() if case_path is None else Path(case_path)
    try:
        return load_case(path, overrides or [])
    except CaseError as exc:
        raise InputError(str(exc)) from None


def parse_time(text: str, *, allow_zero: bool = False) -> float:
    from .units import UnitError, to_si

    try:
        t = to_si(text, "time")
    except UnitError as exc:
        raise InputError(f"--time: {exc}") from None
    if allow_zero and t == 0:
        return 0.0
    if not t > 0:
        raise InputError(f"--time must be {'non-negative' if allow_zero else 'positive'}, got {text!r}")
    return t


def parse_points(text: str) -> np.ndarray:
    """``A:B:N`` -> N points from A to B (A and B may carry length units)."""
    from .units import UnitError, to_si

    parts = text.split(":")
    if len(parts) != 3:
        raise InputError(f"--points must be A:B:N (e.g. -1:1:2001 or '-1 m:1 m:2001'), got {text!r}")
    try:
        a, b = to_si(parts[0], "length"), to_si(parts[1], "length")
    except UnitError as exc:
        raise InputError(f"--points: {exc}") from None
    try:
        n = int(parts[2])
    except ValueError:
        raise InputError(f"--points: N must be a whole number, got {parts[2]!r}") from None
    if not 2 <= n <= MAX_POINTS:
        raise InputError(f"--points: N must be 2 .. {MAX_POINTS} (as riemann.points), got {n}")
    if not b > a:
        raise InputError(f"--points: B must be greater than A, got {a:g} and {b:g}")
    return np.linspace(a, b, n)


def _cost_note(case) -> str | None:
    from .problems.common import cost_note

    try:
        return cost_note(case)
    except Exception:  # an estimate never stops a command
        return None


def _announce_cost(case) -> None:
    """A run estimated to be enormous says so on stderr before it starts."""
    note = _cost_note(case)
    if note:
        logs.log.warning("%s", note)


def cmd_validate(args) -> int:
    case = _load(args.case, args.set)
    print(f"{args.case or 'the default case (Table 1)'}: valid ({case.title})")
    note = _cost_note(case)
    if note:
        print(f"  note: {note}")
    return 0


def cmd_riemann(args) -> int:
    from .problems.riemann_problem import solve_case
    from .riemann import SOLVERS

    case = _load(args.case, args.set)
    from .io.sections import StateSpec

    if not all(isinstance(getattr(case.problem, side, None), StateSpec) for side in ("left", "right")):
        raise InputError(f"problem.type: `soilshock riemann` solves the decay of two states (problem.type = "
                         f"'riemann', with [problem.left] and [problem.right]); this case's is "
                         f"{case.problem.type!r}: run it with `soilshock run`")
    solver = args.solver or (case.riemann.solver if case.riemann is not None else "exact")
    if solver not in SOLVERS:
        raise InputError(f"--solver must be one of {', '.join(SOLVERS)}, got {solver!r}")
    t = parse_time(args.time) if args.time else case.problem.time
    pts = parse_points(args.points) if args.points else None
    run = solve_case(case, (solver,), time=t, points=pts)[solver]
    print(f"{case.title}: decay at t = {t:g} s")
    print(run.solution.describe())
    if args.csv:
        from .io.profiles import write_profile_csv

        path = write_profile_csv(args.csv, run.profile)
        print(f"wrote {path} ({len(run.profile['x'])} points, columns x,rho,u,p,s,sigma in SI)")
    if args.plot:
        from .plot import plot_profiles

        path = plot_profiles({solver: run.profile}, args.plot, title=f"{case.title} -- t = {t * 1e3:g} ms")
        print(f"wrote {path}")
    return 0


def _load_run_case(case_path: str | None, overrides: list[str]):
    """The case of ``run`` (the embedded Table 1 case when none is given)."""
    return _load(case_path, overrides)


def _positive_int(name: str, value) -> int | None:
    if value is None:
        return None
    try:
        n = int(value)
    except ValueError:
        raise InputError(f"{name} must be a whole number, got {value!r}") from None
    if n < 1:
        raise InputError(f"{name} must be at least 1, got {n}")
    return n


def _simulate(args, fn, **kw) -> int:
    """Call the run controller; a run that goes bad is exit status 1 with one message."""
    from .io.case import CaseError
    from .io.checkpoint import CheckpointError
    from .io.hdf5 import RESULTS_NAME, snapshot_index
    from .io.space import DiskFullError
    from .runner import FolderInUse, Interrupted
    from .solver import SimulationError

    out = Path(kw["out_dir"])
    try:
        res = fn(**kw)
        logs.note_result(res)
    except DiskFullError as exc:
        logs.note_failure(exc)
        print(f"soilshock {args.command}: {exc}", file=sys.stderr)
        _say_what_stays(out)
        return EXIT_FAILED
    except FolderInUse as exc:
        raise InputError(str(exc)) from None
    except Interrupted as exc:
        logs.note_failure(exc)
        how = "interrupted (Ctrl-C)" if exc.signal_name == "SIGINT" else f"stopped by {exc.signal_name}"
        if exc.checkpoint is not None:
            tail = f"a checkpoint at the end of the last step: continue with `soilshock restart {out}`"
        else:
            tail = "no checkpoint of this moment (stopped during a step)"
        print(f"\nsoilshock {args.command}: {how}; output so far is in {out}; {tail}", file=sys.stderr)
        return EXIT_TERMINATED if exc.signal_name == "SIGTERM" else EXIT_INTERRUPTED
    except SimulationError as exc:
        logs.note_failure(exc)
        print(f"soilshock {args.command}: simulation failed: {exc}", file=sys.stderr)
        folder = out.parent if out.suffix == ".h5" else out
        results = folder / RESULTS_NAME
        written_2d = history_files(folder) + [p for p in (folder / "gauges.csv",) if p.is_file()]
        if written_2d and not results.is_file():
            snaps = len(list(folder.glob("fields_*.h5")))
            print(f"  output written so far stays readable: {', '.join(str(p) for p in written_2d)} and {snaps} "
                  f"fields snapshot{'s' if snaps != 1 else ''} (the last one at the stop)", file=sys.stderr)
        if results.is_file():
            try:
                k = len(snapshot_index(results))
                print(f"  output written so far stays readable: {results} ({k} snapshot{'s' if k != 1 else ''})",
                      file=sys.stderr)
            except Exception:
                pass
        return EXIT_FAILED
    except KeyboardInterrupt:
        print(f"\nsoilshock {args.command}: interrupted; output so far is in {out}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (CaseError, CheckpointError) as exc:
        raise InputError(str(exc)) from None
    if not args.quiet:
        print(res.summary())
    return 0


def _threads(args) -> None:
    """--threads N: the threads of every simulation of this command (results do not depend on it)."""
    if getattr(args, "threads", None) is None:
        return
    from .solver.core.threads import set_override

    set_override(_positive_int("--threads", args.threads))


def _say_what_stays(out: Path) -> None:
    from .runner.folder import RunFolder

    folder = out.parent if out.suffix == ".h5" else out
    files = [p.name for p in RunFolder(folder).files() if p.name != "run.log"]
    if files:
        print(f"  output written so far stays readable: {', '.join(files)} in {folder}", file=sys.stderr)


def _compile_decays_early(case_path: str | None, overrides: list[str]) -> None:
    """Start the background compile of the case's decays before the case is validated (its checks
    compile the EOS kernels: a first run's second core starts a second sooner).  The predictor is
    read from the case file and the overrides as they stand; anything unclear starts nothing (the
    validation that follows says what is wrong, and the run starts the compile it needs)."""
    from .parallel import launched

    if launched():   # (an MPI run: its ranks take the cores)
        return
    try:
        from .io.case import SolverOptions, apply_overrides, read_case_dict
        from .problems.table1 import default_case_path
        from .solver.core.predictor import PREDICTORS, compile_predictor_in_background

        raw, _ = read_case_dict(default_case_path() if case_path is None else Path(case_path))
        raw, _ = apply_overrides(raw, overrides or [])
        solver = raw.get("solver") or {}
        predictor = solver.get("predictor", SolverOptions.model_fields["predictor"].default)
        scheme = solver.get("scheme", SolverOptions.model_fields["scheme"].default)
        from .problems.registry import find

        ptype = find((raw.get("problem") or {}).get("type"))
        # (a 2D simulation starts its own, with its face lines, once its containers exist)
        if scheme == "godunov" and predictor in PREDICTORS and ptype is not None and ptype.dimension == 1:
            compile_predictor_in_background(predictor)
    except Exception:   # (a case that does not read: its validation reports it)
        pass


def cmd_run(args) -> int:
    from .runner import run_case

    _threads(args)
    _compile_decays_early(args.case, args.set)
    case = _load_run_case(args.case, args.set)
    stop = _positive_int("--stop-after", args.stop_after)
    _announce_cost(case)
    return _simulate(args, run_case, case=case, out_dir=Path(args.out), progress=logs.progress_wanted(args.quiet),
                     stop_after_steps=stop, **_mpi(args))


def cmd_restart(args) -> int:
    from .runner import restart

    _threads(args)
    stop = _positive_int("--stop-after", args.stop_after)
    return _simulate(args, restart, out_dir=Path(args.output), progress=logs.progress_wanted(args.quiet),
                     stop_after_steps=stop, **_mpi(args))


def _mpi(args) -> dict:
    """Under mpiexec (rank 0): the controller's hook that cuts the simulation into tiles (soilshock/parallel)."""
    return {"wrap_simulation": args.mpi.wrap} if getattr(args, "mpi", None) is not None else {}


def _results(path: str) -> Path:
    from .io.hdf5 import results_path

    try:
        return results_path(path)
    except FileNotFoundError as exc:
        folder = Path(path).parent if Path(path).suffix else Path(path)
        if history_files(folder):
            raise InputError(f"{folder} holds a 2D run (a history CSV, fields_*.h5/.xmf): export reads the "
                             f"results.h5 of a 1D run; open the .xmf files in ParaView, read the CSV with "
                             f"soilshock.io.history.read_history, or draw it with soilshock plot") from None
        raise InputError(str(exc)) from None


def _export_netcdf(args) -> None:
    """`soilshock export OUT --netcdf FILE.nc`: the whole run (1D or 2D) as one netCDF file."""
    from .io.dataset import RunFolderError, open_run, write_netcdf

    try:
        tree = open_run(args.output)
    except RunFolderError as exc:
        raise InputError(str(exc)) from None
    path = write_netcdf(tree, args.netcdf)
    if not args.quiet:
        print(f"wrote {path}: groups {', '.join(sorted(tree.children))} (open with soilshock.open or "
              "xarray.open_datatree)")


def _unreadable(fn):
    """A command on a run's files: a damaged file (a run killed on a full disk) is one message, exit 2."""
    import functools

    @functools.wraps(fn)
    def wrapped(args) -> int:
        try:
            return fn(args)
        except InputError:
            raise
        except (OSError, KeyError, RuntimeError, ValueError, IndexError) as exc:
            raise InputError(f"cannot read the run in {args.output} ({type(exc).__name__}: {exc}): a file of it "
                             "is damaged or incomplete") from None
    return wrapped


@_unreadable
def cmd_export(args) -> int:
    from .io.hdf5 import nearest_snapshot
    from .io.profiles import write_profile_csv

    if not (args.csv or args.netcdf):
        raise InputError("give --csv FILE (a snapshot's columns) or --netcdf FILE.nc (the whole run), or both")
    if args.netcdf:
        _export_netcdf(args)
        if not args.csv:
            return 0
    results = _results(args.output)
    t = parse_time(args.time, allow_zero=True) if args.time else None
    snap = nearest_snapshot(results, t)
    path = write_profile_csv(args.csv, snap.profile)
    if not args.quiet:
        print(f"wrote {path}: snapshot {snap.name} at t = {snap.time:.6g} s (step {snap.step}), "
              f"{len(snap.profile['x'])} cells, columns x,rho,u,p,s,sigma in SI")
    return 0


def _plot_2d(args, folder: Path) -> int:
    """`soilshock plot` of a 2D run's folder: its history and a pressure map of a fields snapshot."""
    import h5py

    from .plot import plot_fields2d, plot_force_histories
    from .io.history import read_history

    snaps = sorted(folder.glob("fields_*.h5"))
    if not snaps:
        raise InputError(f"{folder} holds no fields_*.h5 snapshots")
    times = []
    for p in snaps:
        with h5py.File(p, "r") as h:
            times.append(float(h.attrs["time"]))
    k = len(snaps) - 1
    if args.time:
        t = parse_time(args.time, allow_zero=True)
        k = min(range(len(times)), key=lambda i: abs(times[i] - t))
    with h5py.File(snaps[k], "r") as h:
        title = str(h.attrs.get("title", ""))
    out = Path(args.out) if args.out else folder / f"{snaps[k].stem}_pressure.png"
    path = plot_fields2d(snaps[k], out, "pressure", title)
    written = [str(path)]
    for path in history_files(folder):
        cols = read_history(path)
        curves = [(key.replace(" [N]", ""), values, {}) for key, values in cols.items()
                  if "force" in key and any(v != 0.0 for v in values)]
        written.append(str(plot_force_histories(path.with_name(f"{path.stem}_plot.png"), cols["t [s]"], curves,
                                                title)))
    if not args.quiet:
        print(f"wrote {', '.join(written)} (snapshot {snaps[k].name} at t = {times[k]:.6g} s)")
    return 0


@_unreadable
def cmd_plot(args) -> int:
    from .io.gauges import gauge_histories
    from .io.hdf5 import nearest_snapshot, read_meta, read_snapshot, snapshot_index
    from .plot import plot_run

    folder = Path(args.output).parent if Path(args.output).suffix else Path(args.output)
    if not (folder / "results.h5").is_file() and history_files(folder):
        return _plot_2d(args, folder)
    results = _results(args.output)
    meta = read_meta(results)
    if args.time:
        snaps = [nearest_snapshot(results, parse_time(args.time, allow_zero=True))]
    else:
        snaps = [read_snapshot(results, name) for name, _, _ in snapshot_index(results)]
    if not snaps:
        raise InputError(f"{results} holds no snapshots")
    histories = None
    csv = results.parent / "gauges.csv"
    if csv.is_file():
        try:
            histories = gauge_histories(csv)
        except ValueError as exc:
            raise InputError(f"cannot read {csv}: {exc}") from None
    out = Path(args.out) if args.out else results.parent / "snapshots.png"
    path = plot_run([(s.time, s.profile) for s in snaps], out, histories=histories,
                    title=str(meta.get("title", "")))
    if not args.quiet:
        print(f"wrote {path} ({len(snaps)} snapshot{'s' if len(snaps) != 1 else ''}"
              + (f", {len(histories[1])} gauges" if histories else "") + ")")
    return 0


def cmd_sweep(args) -> int:
    """`soilshock sweep CASE --set KEY=V1,V2 ...`: the product of the values, in parallel, and a summary."""
    from .sweeps import SweepInputError, run_sweep

    workers = _positive_int("--workers", args.workers)
    try:
        ds = run_sweep(args.case, args.set, args.out, workers=workers, scheduler=args.scheduler,
                       scalars=args.scalar or None, retry_failed=args.retry_failed, verbose=not args.quiet)
    except SweepInputError as exc:
        raise InputError(str(exc)) from None
    except KeyboardInterrupt:
        print(f"\nsoilshock sweep: interrupted; the finished cases are kept: run the same command again to "
              f"resume ({args.out})", file=sys.stderr)
        return EXIT_INTERRUPTED
    status = ds.status.values.ravel().tolist()
    failed = [f for f, s in zip(ds.folder.values.ravel().tolist(), status) if s == "failed"]
    if not args.quiet:
        print(f"{len(status)} cases: {status.count('completed')} completed, {len(failed)} failed"
              + (f" ({', '.join(failed)})" if failed else "") + f"; wrote {Path(args.out) / 'summary.csv'}, "
              f"summary.nc, summary.png")
    return EXIT_FAILED if failed else 0


def cmd_report(args) -> int:
    """`soilshock report OUT`: the ground-shock table of an explosion run at its fixed gauges."""
    from .groundshock import GroundShockError, ground_shock, table_text, write_report
    from .io.dataset import RunFolderError

    def number(name, text):
        if text is None:
            return None
        try:
            return float(text)
        except ValueError:
            raise InputError(f"{name} must be a number, got {text!r}") from None

    try:
        ds = ground_shock(args.output, arrival_fraction=number("--arrival-fraction", args.arrival_fraction) or 0.05,
                          tnt_equivalence=number("--tnt-equivalence", args.tnt_equivalence),
                          charge_mass=number("--charge-mass", args.charge_mass))
    except (GroundShockError, RunFolderError) as exc:
        raise InputError(str(exc)) from None
    folder = Path(args.output).parent if Path(args.output).is_file() else Path(args.output)
    paths = write_report(ds, Path(args.out) if args.out else folder)
    if not args.quiet:
        print(table_text(ds))
        print(f"wrote {', '.join(str(p) for p in paths.values())}")
    return 0


def cmd_material(args) -> int:
    """Show a material (a preset, or a material of a case) and optionally draw its curves."""
    from .material_report import describe, plot_material
    from .materials import preset, preset_names

    if args.case:
        case = _load(args.case, args.set)
        try:
            mat = case.material(args.name)
        except KeyError as exc:
            raise InputError(str(exc).strip('"')) from None
    else:
        if args.name not in preset_names():
            raise InputError(f"unknown material preset {args.name!r}; presets: {', '.join(preset_names())} "
                             "(or give --case CASE to name a material of a case)")
        mat = preset(args.name)
    print(describe(mat))
    if args.plot:
        print(f"wrote {plot_material(mat, args.plot)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="soilshock", description=__doc__.splitlines()[0])
    from ._version import __version__

    p.add_argument("--version", action="version", version=f"soilshock {__version__}")
    p.add_argument("--log-level", default="warning", help="messages on stderr from this level: debug, info, "
                   "warning (default), error; a run also writes them to OUT/run.log (INFO or DEBUG)")
    sub = p.add_subparsers(dest="command", required=True)

    def add_set(sp):
        sp.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                        help="override a value of the case (validated like the file); repeatable")

    r = sub.add_parser("run", help="run a 1D case (default: the paper's elastoplastic Riemann problem, Table 1)")
    r.add_argument("case", nargs="?", help="case file (TOML); omitted: the embedded Table 1 case")
    r.add_argument("--out", default="soilshock-out", help="output folder (default ./soilshock-out)")
    r.add_argument("--quiet", action="store_true", help="no progress bar, no summary: print nothing but errors")
    r.add_argument("--stop-after", metavar="N", help="stop after N steps and write a checkpoint "
                   "(continue with `soilshock restart`)")
    r.add_argument("--threads", metavar="N", help="threads of a step (2D face passes and corrector, the 1D sweep "
                   "on large grids; default: solver.threads, else every core); the results are the same for any number")
    r.add_argument("--tiles", metavar="TXxTY", help="under mpiexec: the tiles of a 2D grid, along x times along "
                   "y (default: chosen for the ranks; a slide line takes whole rows, 1xN)")
    add_set(r)
    r.set_defaults(func=cmd_run)

    rs = sub.add_parser("restart", help="continue a run from the checkpoint in its output folder")
    rs.add_argument("output", metavar="OUT", help="output folder of the run (or its results.h5)")
    rs.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    rs.add_argument("--stop-after", metavar="N", help="stop after N more steps and write a checkpoint")
    rs.add_argument("--threads", metavar="N", help="threads of a step (as for run)")
    rs.add_argument("--tiles", metavar="TXxTY", help="under mpiexec: the tiles (as for run; any number of ranks "
                    "restarts any checkpoint)")
    rs.set_defaults(func=cmd_restart)

    e = sub.add_parser("export", help="write a snapshot as columns x,rho,u,p,s,sigma (SI)")
    e.add_argument("output", metavar="OUT", help="output folder of a run (or its results.h5)")
    e.add_argument("--time", help="time of the snapshot (the nearest one is taken), units allowed (1ms); "
                   "default: the last")
    e.add_argument("--csv", help="CSV file to write")
    e.add_argument("--netcdf", metavar="FILE.nc", help="write the whole run (snapshots or fields, history, "
                   "gauges, the resolved case) as netCDF-4 groups, as soilshock.open reads it")
    e.add_argument("--quiet", action="store_true", help="print nothing but errors")
    e.set_defaults(func=cmd_export)

    pl = sub.add_parser("plot", help="draw the snapshots' profiles and the gauge histories of a run")
    pl.add_argument("output", metavar="OUT", help="output folder of a run (or its results.h5)")
    pl.add_argument("--out", help="PNG file (default OUT/snapshots.png)")
    pl.add_argument("--time", help="draw only the snapshot nearest to this time (units allowed)")
    pl.add_argument("--quiet", action="store_true", help="print nothing but errors")
    pl.set_defaults(func=cmd_plot)

    sw = sub.add_parser("sweep", help="run a case over lists and products of values, in parallel, with a summary")
    sw.add_argument("case", nargs="?", help="case file (TOML); omitted: the embedded Table 1 case")
    sw.add_argument("--set", action="append", default=[], metavar="KEY.PATH=V1,V2,...",
                    help="values of a key, comma-separated (one value: a fixed override); repeatable, the "
                    "cases are the product of the lists")
    sw.add_argument("--out", default="soilshock-sweep", help="sweep folder (default ./soilshock-sweep)")
    sw.add_argument("--workers", metavar="N", help="local worker processes (default: the number of cores)")
    sw.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask scheduler (tcp://host:8786) "
                    "instead; needs soilshock[sweep]")
    sw.add_argument("--scalar", action="append", metavar="NAME", help="a scalar of the summary (repeatable; "
                    "default every one: peak_contact_force, final_penetration, peak_p_GAUGE, ...)")
    sw.add_argument("--retry-failed", action="store_true", help="run the cases that failed before again")
    sw.add_argument("--quiet", action="store_true", help="print nothing but errors")
    sw.set_defaults(func=cmd_sweep)

    rp = sub.add_parser("report", help="ground-shock table of an explosion run: peak velocity and stress, arrival, "
                        "positive phase, impulse against range and scaled range")
    rp.add_argument("output", metavar="OUT", help="output folder of an explosion run with fixed gauges")
    rp.add_argument("--arrival-fraction", metavar="F", help="arrival when the stress first reaches F of its peak "
                    "(default 0.05)")
    rp.add_argument("--tnt-equivalence", metavar="F", help="TNT equivalence of the charge, W = F m (default 1 for "
                    "the TNT presets)")
    rp.add_argument("--charge-mass", metavar="KG", help="the charge's mass instead of the case's (kg; kg/m for a "
                    "line charge)")
    rp.add_argument("--out", help="folder for ground_shock.csv/.nc/.png (default OUT)")
    rp.add_argument("--quiet", action="store_true", help="print nothing but errors")
    rp.set_defaults(func=cmd_report)

    mt = sub.add_parser("material", help="show a material's parameters and draw its curves")
    mt.add_argument("name", help="a preset name, or with --case the name of a material of that case")
    mt.add_argument("--case", help="case file whose [materials] table holds the material")
    mt.add_argument("--plot", help="draw loading/unloading curves, yield limit and wave speeds to this PNG")
    add_set(mt)
    mt.set_defaults(func=cmd_material)

    v = sub.add_parser("validate", help="check a case file without running it")
    v.add_argument("case", nargs="?", help="case file (TOML); omitted: the embedded Table 1 case (as for run)")
    add_set(v)
    v.set_defaults(func=cmd_validate)

    m = sub.add_parser("riemann", help="solve the decay problem of a case and sample it")
    m.add_argument("case")
    m.add_argument("--solver", help="exact | nonlinear | linearized (default: the case's, else exact)")
    m.add_argument("--time", help="time of the profile, units allowed (e.g. 1ms); default: the case's")
    m.add_argument("--points", help="A:B:N sample points (default: the case's domain)")
    m.add_argument("--csv", help="write columns x,rho,u,p,s,sigma (SI) to this file")
    m.add_argument("--plot", help="draw p, sigma, u to this PNG file")
    add_set(m)
    m.set_defaults(func=cmd_riemann)
    return p


#: options whose values may start with '-' (``--points -1:1:2001``), which argparse
#: would otherwise take for an option
_VALUE_OPTIONS = ("--points", "--time", "--set")


def _join_values(argv: list[str]) -> list[str]:
    out, i = [], 0
    while i < len(argv):
        tok = argv[i]
        if tok in _VALUE_OPTIONS and i + 1 < len(argv):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(_join_values(logs.hoist_log_level(argv)))
    args.mpi = None
    if args.command in ("run", "restart"):  # under mpiexec: rank 0 runs the command, the others its tiles
        from . import parallel

        try:
            args.mpi = parallel.session(args.tiles)
        except ImportError as exc:
            print(f"soilshock {args.command}: error: {exc}", file=sys.stderr)
            return EXIT_INPUT
        if args.mpi is not None and args.mpi.worker:
            return args.mpi.serve()
    status = EXIT_FAILED
    try:
        status = _main(args, argv)
        return status
    finally:
        if args.mpi is not None:
            args.mpi.release(status)


def _main(args, argv: list[str]) -> int:
    old_term = _terminate_as_interrupt()
    try:
        logs.configure(args.log_level)
        with logs.for_command(args, argv):
            return logs.note_exit(args.func(args))
    except KeyboardInterrupt as exc:  # before or after a run's steps (during them the run handles it)
        name = getattr(exc, "signal_name", "SIGINT")
        print(f"\nsoilshock {args.command}: {'interrupted (Ctrl-C)' if name == 'SIGINT' else 'stopped by ' + name}",
              file=sys.stderr)
        return EXIT_TERMINATED if name == "SIGTERM" else EXIT_INTERRUPTED
    except InputError as exc:
        print(f"soilshock {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except (ValueError, OSError) as exc:
        # input that passed validation but cannot be solved, or a file that cannot be written
        print(f"soilshock {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    finally:
        # --threads holds for this command only (main may be called again in the same process)
        from .solver.core.threads import set_override

        set_override(None)
        if old_term is not None:
            import signal

            signal.signal(signal.SIGTERM, old_term)


def _terminate_as_interrupt():
    """SIGTERM raises an interrupt, as Ctrl-C does (a run's steps stop at the end of the step instead:
    runner.controller); returns the handler it replaced (None if it could not)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "SIGTERM"):
        return None

    def on_term(signum, frame):
        from .runner import Interrupted

        raise Interrupted(signum, at_step_end=False)

    try:
        return signal.signal(signal.SIGTERM, on_term)
    except (ValueError, OSError):
        return None


if __name__ == "__main__":
    sys.exit(main())
