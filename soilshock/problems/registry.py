"""The registry of problem types: ``problem.type`` -> schema, checks, set-up, outputs, dimension.

A problem type is one module of :mod:`soilshock.problems` named after it
(``problem.type = "riemann"`` is ``soilshock/problems/riemann.py``) that
defines ``PROBLEM_TYPE``, a :class:`ProblemType`::

    PROBLEM_TYPE = ProblemType(name="riemann", schema=RiemannProblem, dimension=1,
                               build=build, outputs=outputs, check=check, resolve=resolve)

Nothing else names it: :mod:`soilshock.io.case` validates ``[problem]`` with
its ``schema`` and ``check``, :func:`soilshock.io.case.case_to_dict` asks its
``resolve``, :mod:`soilshock.runner` builds the simulation with ``build`` and
writes the outputs of ``outputs``, and :mod:`soilshock.io.schema_doc`
documents it. ``docs/architecture.md`` ("Adding a problem type") has the
recipe.

Discovery is lazy and by name: asking for type ``X`` imports the module
``X`` of the package folder(s) (``soilshock.problems.__path__``) and nothing
else, so loading a case imports the set-up of its own type only; listing
every type (an unknown type's message, the generated docs) imports every
module of the folder once. A type defined elsewhere joins with
:func:`register`. Module-level imports of a problem module must stay light
(the solver, the Riemann solvers and the output writers are imported inside
``build`` and ``outputs``): validating a case imports its module.

The dependency runs one way: this module imports no other part of
soilshock at module level; problem modules import it and
:mod:`soilshock.io.sections`; :mod:`soilshock.io.case` imports it.
"""

from __future__ import annotations

import importlib
import pkgutil
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Sequence

if TYPE_CHECKING:  # pragma: no cover
    from ..io.case import Case

__all__ = ["ProblemType", "DocTable", "RunSize", "RunScalar", "register", "unregister", "problem_types",
           "problem_type", "find", "simulation_from_case", "forget_discovered"]

#: the name of the attribute a problem module defines
ATTRIBUTE = "PROBLEM_TYPE"
_MODULE_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class DocTable:
    """A sub-table of a problem type for ``docs/case-files.md`` (e.g. ``[[problem.layers]]``).

    ``rows``: the keys to list (empty: every key of ``model``); ``text``: lines
    printed between the docstring and the table.
    """

    title: str
    model: type
    text: Sequence[str] = ()
    rows: Sequence[str] = ()


@dataclass(frozen=True)
class RunSize:
    """What a run will hold, known before its simulation is built (``ProblemType.size``).

    ``cells``: the number of cells, set by the case's key ``cells_key`` (a path
    such as ``("solver", "cells")``); ``smallest``: the smallest cell [m], set
    by ``smallest_key``; ``speed``: the fastest signal of the initial state,
    |u| + the longitudinal wave speed [m/s]; ``dimension``: 1 or 2.
    """

    cells: int
    cells_key: tuple
    smallest: float
    smallest_key: tuple
    speed: float
    dimension: int


@dataclass(frozen=True)
class RunScalar:
    """A scalar of a finished run that its problem type declares (``ProblemType.scalars``).

    ``value(history) -> float``: computed from the run's history, the ``history``
    dataset of :func:`soilshock.open` (a variable per column, coordinate ``time``
    [s]); NaN when the history cannot give it. :mod:`soilshock.sweeps` puts it in
    the summary beside the scalars every run of its kind gives.
    """

    units: str
    description: str
    value: Callable[[Any], float]


def _no_check(case, errors: list) -> None:
    return None


def _dump(problem, state_dict: Callable) -> dict[str, Any]:
    return problem.model_dump()


@dataclass(frozen=True)
class ProblemType:
    """One problem type, as its module declares it.

    Parameters
    ----------
    name
        The value of ``problem.type``; the module's name when it lives in
        :mod:`soilshock.problems`.
    schema
        The pydantic model of the ``[problem]`` table (a
        :class:`~soilshock.io.sections.Section` with a ``type`` field
        ``Literal[name]`` and a ``time`` field, the end of the run).
    dimension
        1 or 2: which gauges the case may have (2D ones have ``y``), whether
        ``[boundaries]`` takes ``bottom`` and ``top``, which outputs fit.
    build
        ``build(case) -> simulation`` at t = 0 (an object with the
        ``run(t_end, stop_times=..., on_step=..., max_steps=...)`` of
        :class:`soilshock.solver.StepLoop`).
    outputs
        ``outputs(case) -> list`` of trackers (:mod:`soilshock.runner.trackers`)
        that write the run's files; the run adds the progress bar and the
        checkpoints itself.
    check
        ``check(case, errors)``: the checks that need the built materials or
        other sections (``case.checked_state``, ``case.resolve_material``);
        appends :func:`soilshock.io.sections.err` items with paths from the
        case's root. Also every refusal the set-up would make, so that
        ``soilshock validate`` refuses what ``soilshock run`` refuses.
    resolve
        ``resolve(problem, state_dict) -> dict``: the ``[problem]`` table of
        the resolved case (SI numbers; ``state_dict(spec)`` resolves a
        :class:`~soilshock.io.sections.StateSpec`, adding a preset it names to
        ``[materials]``). Default: ``problem.model_dump()``.
    doc_tables
        Sub-tables for the generated ``docs/case-files.md``.
    domain
        ``domain(case) -> ((x0, x1),)`` in 1D, ``((x0, x1), (y0, y1))`` in 2D:
        the extent of the grid at t = 0 [m]; a gauge outside it is refused.
        None: not checked.
    size
        ``size(case) -> RunSize``: the cells, the smallest cell and the
        fastest initial wave, each with the key that sets it, known without
        building the simulation; a run that would not fit in memory is
        refused naming that key, and an enormous one is announced before it
        starts (:mod:`soilshock.problems.common`). None: not estimated.
    motion
        ``motion(case) -> str``: what ``solver.motion = "auto"`` (the
        default) resolves to for this case, recorded in the resolved case.
        None: the type does not use ``solver.motion``.
    scalars
        ``scalars(case) -> {name: RunScalar}``: scalars of a finished run that
        only this type knows how to read from its history (for the summaries
        of :mod:`soilshock.sweeps`), beyond the peak, final value and late mean
        of every history column. None: none.
    order
        Position in listings (error messages, docs); then by name.
    """

    name: str
    schema: type
    dimension: int
    build: Callable[["Case"], Any]
    outputs: Callable[["Case"], list]
    check: Callable[["Case", list], None] = _no_check
    resolve: Callable[[Any, Callable], dict[str, Any]] = _dump
    doc_tables: tuple[DocTable, ...] = ()
    domain: Callable[["Case"], tuple] | None = None
    size: Callable[["Case"], "RunSize"] | None = None
    motion: Callable[["Case"], str] | None = None
    scalars: Callable[["Case"], dict[str, RunScalar]] | None = None
    order: int = 100
    module: str = field(default="", compare=False)

    def __post_init__(self):
        fields = getattr(self.schema, "model_fields", None)
        if fields is None:
            raise TypeError(f"problem type {self.name!r}: schema must be a pydantic model, got {self.schema!r}")
        for key in ("type", "time"):
            if key not in fields:
                raise TypeError(f"problem type {self.name!r}: its schema {self.schema.__name__} needs a "
                                f"{key!r} field")
        if self.dimension not in (1, 2):
            raise ValueError(f"problem type {self.name!r}: dimension must be 1 or 2, got {self.dimension!r}")


_TYPES: dict[str, ProblemType] = {}
_LOOKED_UP: set[str] = set()     # module names tried already (found or not)
_ALL = False                     # every module of the folder imported


def register(ptype: ProblemType, *, replace: bool = False) -> ProblemType:
    """Add a problem type (one defined outside :mod:`soilshock.problems`, or a test's).

    Raises ValueError if another type of that name is registered, unless
    ``replace``.
    """
    if not isinstance(ptype, ProblemType):
        raise TypeError(f"expected a ProblemType, got {type(ptype).__name__}")
    old = _TYPES.get(ptype.name)
    if old is not None and old is not ptype and not replace:
        raise ValueError(f"problem type {ptype.name!r} is defined twice: by {old.module or old.schema.__module__} "
                         f"and by {ptype.module or ptype.schema.__module__}")
    _TYPES[ptype.name] = ptype
    return ptype


def unregister(name: str) -> None:
    """Remove a registered problem type (tests)."""
    _TYPES.pop(name, None)


def forget_discovered() -> None:
    """Forget what discovery found, so that the next look-up searches the folder(s) again (tests)."""
    global _ALL
    for name in [n for n, p in _TYPES.items() if p.module.startswith(__package__ + ".")]:
        del _TYPES[name]
    _LOOKED_UP.clear()
    _ALL = False


def _import(module_name: str) -> None:
    """Import ``soilshock.problems.<module_name>`` and register the type it defines (if it defines one)."""
    if module_name in _LOOKED_UP:
        return
    _LOOKED_UP.add(module_name)
    full = f"{__package__}.{module_name}"
    try:
        mod = importlib.import_module(full)
    except ModuleNotFoundError as exc:
        if exc.name == full:
            return  # no such module: not a type
        raise
    ptype = getattr(mod, ATTRIBUTE, None)
    if isinstance(ptype, ProblemType):
        if not ptype.module:
            object.__setattr__(ptype, "module", full)
        register(ptype)


def _discover_all() -> None:
    global _ALL
    if _ALL:
        return
    package = importlib.import_module(__package__)
    for info in pkgutil.iter_modules(package.__path__):
        if _MODULE_NAME.match(info.name) and info.name != "registry":
            _import(info.name)
    _ALL = True


def find(name: Any) -> ProblemType | None:
    """The problem type ``name`` (registered, or the module of that name), None if there is none."""
    if not isinstance(name, str):
        return None
    if name not in _TYPES and _MODULE_NAME.match(name) and name != "registry":
        _import(name)
    return _TYPES.get(name)


def problem_types() -> dict[str, ProblemType]:
    """Every problem type (imports every module of the folder once), in listing order."""
    _discover_all()
    return dict(sorted(_TYPES.items(), key=lambda kv: (kv[1].order, kv[0])))


def problem_type(case_or_name: Any) -> ProblemType:
    """The problem type of a case (or of a ``problem.type`` name).

    Raises KeyError naming the types there are.
    """
    name = case_or_name if isinstance(case_or_name, str) else case_or_name.problem.type
    ptype = find(name)
    if ptype is None:
        raise KeyError(f"unknown problem type {name!r}; there are: {', '.join(problem_types())}")
    return ptype


def simulation_from_case(case: "Case"):
    """The simulation of ``case`` at t = 0 (the ``build`` of its problem type), 1D or 2D."""
    return problem_type(case).build(case)
