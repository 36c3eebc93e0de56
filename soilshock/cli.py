"""Command line: ``soilshock run | validate | riemann``.

Input errors (bad case files, bad options) print one clear message and exit
with status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

EXIT_INPUT = 2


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


def parse_time(text: str) -> float:
    from .units import UnitError, to_si

    try:
        t = to_si(text, "time")
    except UnitError as exc:
        raise InputError(f"--time: {exc}") from None
    if not t > 0:
        raise InputError(f"--time must be positive, got {text!r}")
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
    if n < 2:
        raise InputError(f"--points: N must be at least 2, got {n}")
    if not b > a:
        raise InputError(f"--points: B must be greater than A, got {a:g} and {b:g}")
    return np.linspace(a, b, n)


def cmd_validate(args) -> int:
    case = _load(args.case, args.set)
    print(f"{args.case}: valid ({case.title})")
    return 0


def cmd_riemann(args) -> int:
    from .problems.riemann_problem import solve_case
    from .riemann import SOLVERS

    case = _load(args.case, args.set)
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


def cmd_run(args) -> int:
    from .io.case import case_to_dict
    from .problems.riemann_problem import solve_case, write_runs

    case = _load(args.case, args.set)
    out = Path(args.out)
    runs = solve_case(case)
    files = write_runs(runs, out, case_dict=case_to_dict(case), title=case.title, time=case.problem.time)
    if not args.quiet:
        print(f"{case.title}: exact solution and both predictor decays at t = {case.problem.time:g} s")
        print(runs["exact"].solution.describe())
        print("wrote: " + ", ".join(str(f) for f in files))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="soilshock", description=__doc__.splitlines()[0])
    from . import __version__

    p.add_argument("--version", action="version", version=f"soilshock {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    def add_set(sp):
        sp.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                        help="override a value of the case (validated like the file); repeatable")

    r = sub.add_parser("run", help="run a case (default: the paper's elastoplastic Riemann problem)")
    r.add_argument("case", nargs="?", help="case file (TOML); omitted: the embedded Table 1 case")
    r.add_argument("--out", default="soilshock-out", help="output folder (default ./soilshock-out)")
    r.add_argument("--quiet", action="store_true", help="print nothing but errors")
    add_set(r)
    r.set_defaults(func=cmd_run)

    v = sub.add_parser("validate", help="check a case file without running it")
    v.add_argument("case")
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
    args = parser.parse_args(_join_values(list(sys.argv[1:] if argv is None else argv)))
    try:
        return args.func(args)
    except InputError as exc:
        print(f"soilshock {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except (ValueError, OSError) as exc:
        # input that passed validation but cannot be solved, or a file that cannot be written
        print(f"soilshock {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT


if __name__ == "__main__":
    sys.exit(main())
