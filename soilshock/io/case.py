"""Case files: TOML in, validated parameters out.

A case file is TOML.  A bare number is SI; a string is a quantity with a unit
(``"250 MPa"``, ``"1.36 g/cm^3"``, ``"1 ms"``), converted once, at load time,
and checked for its dimension (:mod:`soilshock.units`).  The file is checked by
the pydantic models below and those of its problem type; every problem is
reported with its field path, the value given and what is allowed, and
unknown keys are errors at every level.

Pipeline::

    file / text / dict --read_case_dict--> raw dict --apply_overrides--> raw dict
        --validate_case--> Case  --case_to_dict--> resolved dict (SI, presets expanded)

Layout of a case (see ``docs/case-files.md``, generated from these models by
:mod:`soilshock.io.schema_doc`)::

    title, description
    [materials.NAME]        preset = "..." + overrides, or a full MaterialSpec
    [problem]               type = "riemann", ...: the schema of that problem type
                            (soilshock.problems.registry; e.g. problems/riemann.py)
    [riemann]               RiemannOptions (defaults for `soilshock riemann`)
    [solver]                SolverOptions (scheme, predictor, cells, cfl, grid motion)
    [boundaries]            BoundaryOptions (left, right: wall/free/pressure/transmitting/symmetry)
    [output]                OutputOptions (snapshot times, gauges, checkpoints)

New sections (solver, grid, output) are new optional fields of :class:`Case`
with their own :class:`Section` model; a new problem type is a new module of
:mod:`soilshock.problems` (``docs/architecture.md``), nothing here.  The
building blocks that problem types share with this module (:class:`Section`,
:class:`StateSpec`, the quantity types, the material references, the error
helpers) are in :mod:`soilshock.io.sections`.
"""

from __future__ import annotations

import copy
import os
import re
import tomllib
import types
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, Union, get_args, get_origin

from pydantic import (BaseModel, BeforeValidator, Field, PlainValidator, PrivateAttr, SerializeAsAny,
                      ValidationError, field_validator, model_validator)
from pydantic_core import InitErrorDetails, PydanticCustomError

from ..materials.model import Material, MaterialSpec, build_material
from ..materials.presets import PRESETS, preset_names
from ..materials.spec import spec_dict as _spec_dict
from .. import units
from ..problems import registry
from .gauges import gauge_name_problem
from .sections import (NO_VALUE, YIELD_RTOL, Density, Length, MaterialInput, MaterialRef, Pressure, Section,
                       StateSpec, Time, Velocity, _did_you_mean, _err, _raise, _short, check_state,
                       expand_preset, field_dimension, format_path, side_state_of)

__all__ = [
    "Case", "CaseError", "Issue", "Section", "StateSpec", "RiemannOptions", "SolverOptions", "BoundarySpec",
    "BoundaryOptions", "GaugeSpec", "OutputOptions", "SolverName", "load_case", "read_case_dict",
    "apply_overrides", "validate_case", "case_to_dict", "end_time", "expand_preset", "field_dimension",
    "format_path", "Density", "Pressure", "Velocity", "Length", "Time", "MaterialRef", "MaterialInput",
    "YIELD_RTOL",
]


# --------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Issue:
    """One problem of a case: where (``path``), what is wrong, and the value given."""

    path: str
    message: str
    value: Any = NO_VALUE

    def __str__(self) -> str:
        got = "" if self.value is NO_VALUE else f" (got {_short(self.value)})"
        return f"{self.path}: {self.message}{got}" if self.path else f"{self.message}{got}"


class CaseError(Exception):
    """A case that cannot be read or is invalid; ``issues`` lists every problem."""

    def __init__(self, issues: Iterable[Issue], source: str | None = None):
        self.issues: list[Issue] = list(issues)
        self.source = source
        super().__init__(str(self))

    def __str__(self) -> str:
        n = len(self.issues)
        head = f"invalid case{f' {self.source}' if self.source else ''}: {n} problem{'s' if n != 1 else ''}"
        return "\n".join([head] + [f"  {i}" for i in self.issues])


SolverName = Literal["exact", "nonlinear", "linearized"]


# --------------------------------------------------------------------------
# the [problem] table: its schema is its type's (soilshock.problems.registry)
# --------------------------------------------------------------------------
def _validate_problem(value: Any):
    """Validate ``[problem]`` with the schema of its ``type``."""
    if isinstance(value, Section):
        ptype = registry.find(getattr(value, "type", None))
        if ptype is not None and isinstance(value, ptype.schema):
            return value
    if not isinstance(value, Mapping):
        raise PydanticCustomError("problem_type", "{message}",
                                  {"message": "expected a [problem] table with a type key"})
    kind = value.get("type", NO_VALUE)
    if kind is NO_VALUE:
        _raise([InitErrorDetails(type="missing", loc=("type",), input=dict(value))])
    ptype = registry.find(kind)
    if ptype is None:
        _raise([_err(("type",), f"unknown problem type; allowed: {', '.join(registry.problem_types())}", kind,
                     "problem_type")])
    return ptype.schema.model_validate(value)


# (SerializeAsAny: a problem table dumps as its own type, whichever it is)
Problem = Annotated[SerializeAsAny[Section], PlainValidator(_validate_problem),
                    Field(json_schema_extra={"kind": "problem"})]


class RiemannOptions(Section):
    """Defaults of ``soilshock riemann`` for this case."""

    solver: SolverName = Field("exact", description="decay solver")
    points: int = Field(2001, ge=2, le=10_000_000, strict=True, description="number of sample points of a profile")


# --------------------------------------------------------------------------
# run sections: [solver], [boundaries], [output]
# --------------------------------------------------------------------------
class SolverOptions(Section):
    """How a run is computed (``soilshock run``)."""

    scheme: Literal["godunov", "cross"] = Field(
        "godunov", description="Godunov's scheme in Euler variables, or the Lagrangian 'cross' (Wilkins) scheme")
    predictor: Literal["linearized", "nonlinear", "adaptive"] = Field(
        "nonlinear", description="decay solver of the predictor; adaptive: nonlinear only where the jump "
        "exceeds adaptive_tolerance")
    adaptive_tolerance: float = Field(0.01, gt=0, description="relative jump above which the adaptive "
                                      "predictor uses the nonlinear decay [-]")
    cells: int = Field(400, ge=2, le=100_000_000, strict=True, description="number of cells of the domain")
    cfl: float | None = Field(None, gt=0, le=1, description="Courant number (default 0.5 for godunov, "
                              "1 for cross, as in the paper)")
    motion: Literal["auto", "euler", "lagrange", "redistribute"] = Field(
        "auto", description="motion of the faces inside a block: fixed, with the material, or spread "
        "evenly between the Lagrangian block ends (the paper's combined approach); auto: 'redistribute' where "
        "a block has a Lagrangian end (an interface between materials, a free, pressure or velocity end), "
        "else 'euler' (the resolved case records the choice)")
    order: Literal[1, 2] = Field(1, description="order in space and time: 1 (the paper) or 2 (MUSCL-Hancock)")
    tension_cutoff: Literal["faces", "principal"] = Field(
        "faces", description="Godunov's scheme: where a material's tension cut-off acts: on the pressure and at "
        "the faces ('faces', the scheme of before: a lateral principal stress can pull), or also on every "
        "principal stress of the cells ('principal': no principal tension beyond the cut-off)")
    viscosity: float = Field(0.0, ge=0, description="cross scheme: quadratic artificial viscosity "
                             "coefficient c_q (0: none, as in the paper)")
    linear_viscosity: float = Field(0.0, ge=0, description="cross scheme: linear artificial viscosity "
                                    "coefficient c_l (0: none)")
    end_time: Time | None = Field(None, gt=0, description="end of the run (default: problem.time)")
    max_steps: int = Field(100_000_000, ge=1, strict=True, description="stop after this many steps")
    threads: int | None = Field(None, ge=1, le=4096, strict=True, description="threads of a step: the 2D face passes "
                                "and corrector, the 1D sweep in chunks on large grids (20000 cells a thread; "
                                "smaller 1D grids sweep on one core) (default: every core; `soilshock run "
                                "--threads N` overrides it); the results are the same bit for bit for any number")


def _one_or_list(v: Any) -> Any:
    return v if isinstance(v, (list, tuple)) else [v]


class BoundarySpec(Section):
    """One end of the domain."""

    kind: Literal["wall", "free", "pressure", "transmitting", "symmetry", "velocity"] = Field(
        "transmitting", description="rigid wall, free surface, pressure history, transmitting, the "
        "symmetry centre r = 0, or a prescribed normal velocity (a piston, free slip)")
    times: list[Time] = Field(default_factory=list, description="pressure or velocity history: times "
                              "(increasing)")
    pressures: list[Pressure] = Field(default_factory=list, description="pressure history: pressures "
                                      "(held constant beyond the ends)")
    velocities: Annotated[list[Velocity], BeforeValidator(_one_or_list)] = Field(
        default_factory=list, description="velocity boundary: the normal velocity along +r (+x, +y), one "
        "value (constant) or a history at times (held beyond the ends)")

    @model_validator(mode="after")
    def _check(self):
        if self.kind == "velocity":
            n = len(self.velocities)
            if n == 0 or (n > 1 and len(self.times) != n) or (n == 1 and len(self.times) > 1):
                _raise([_err(("velocities",), "a velocity boundary needs one velocity (constant), or "
                             "velocities and times of equal length", list(self.velocities))])
            if self.pressures:
                _raise([_err(("pressures",), "pressures are only for kind = 'pressure'", list(self.pressures))])
            if any(b <= a for a, b in zip(self.times, self.times[1:])):
                _raise([_err(("times",), "must increase", list(self.times))])
            return self
        if self.velocities:
            _raise([_err(("velocities",), f"velocities are only for kind = 'velocity', not {self.kind!r}",
                         list(self.velocities))])
        if self.kind == "pressure":
            if len(self.times) < 1 or len(self.times) != len(self.pressures):
                _raise([_err(("pressures",), "a pressure boundary needs times and pressures of equal, "
                             "non-zero length", list(self.pressures))])
            if any(b <= a for a, b in zip(self.times, self.times[1:])):
                _raise([_err(("times",), "must increase", list(self.times))])
        elif self.times or self.pressures:
            _raise([_err(("times",), f"times/pressures are only for kind = 'pressure', not {self.kind!r}",
                         list(self.times))])
        return self


def _boundary_shorthand(v: Any) -> Any:
    return {"kind": v} if isinstance(v, str) else v


BoundaryInput = Annotated[BoundarySpec, BeforeValidator(_boundary_shorthand)]


class BoundaryOptions(Section):
    """The two ends of a 1D domain (a kind name, or a table with kind and a history)."""

    left: BoundaryInput = Field(default_factory=BoundarySpec, description="left end (2D: the side x = x0)")
    right: BoundaryInput = Field(default_factory=BoundarySpec, description="right end (2D: the side x = x1)")
    bottom: BoundaryInput = Field(default_factory=BoundarySpec, description="2D only: the side y = y0 (the axis "
                                  "of an axisymmetric grid from y = 0 is a symmetry side whatever is given)")
    top: BoundaryInput = Field(default_factory=BoundarySpec, description="2D only: the side y = y1")


class GaugeSpec(Section):
    """A point where histories are recorded."""

    name: str = Field(..., min_length=1, description="name of the gauge (a CSV column prefix)")
    position: Length = Field(..., description="initial position r (2D: its x)")
    y: Length | None = Field(None, description="2D problems only, and there required: the point's y")
    lagrangian: bool = Field(False, strict=True, description="follow the material (a tracer) instead of "
                             "staying at a fixed point")

    @field_validator("name")
    @classmethod
    def _column_prefix(cls, name: str) -> str:
        why = gauge_name_problem(name)
        if why:
            raise ValueError(why)
        return name


class OutputOptions(Section):
    """What a run writes."""

    times: list[Time] = Field(default_factory=list, description="snapshot times (the end is always one)")
    snapshots: int = Field(0, ge=0, le=100_000, strict=True, description="also this many evenly spaced "
                           "snapshots")
    gauges: list[GaugeSpec] = Field(default_factory=list, description="gauges: [[output.gauges]]")
    gauge_every: int = Field(1, ge=1, strict=True, description="record gauges every this many steps")
    checkpoint_every_steps: int = Field(0, ge=0, strict=True, description="write a checkpoint every this "
                                        "many steps (0: never)")
    checkpoint_every_seconds: float = Field(0.0, ge=0, description="write a checkpoint every this many "
                                            "seconds of wall time (0: never)")

    @model_validator(mode="after")
    def _check(self):
        names = [g.name for g in self.gauges]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            _raise([_err(("gauges",), f"gauge names must be unique, repeated: {', '.join(dup)}", names)])
        return self


class _MaterialCache(dict):
    """Built materials; ignored by comparisons of cases."""

    def __eq__(self, other):
        return isinstance(other, _MaterialCache)

    __hash__ = None  # type: ignore[assignment]


class Case(Section):
    """A validated case.  Build one with :func:`load_case`."""

    title: str = Field(..., min_length=1, description="one-line title of the case")
    description: str = Field("", description="free text")
    materials: dict[str, MaterialInput] = Field(
        default_factory=dict, description="named materials: [materials.NAME]",
        json_schema_extra={"kind": "materials"})
    problem: Problem = Field(..., description="the problem to solve; its keys depend on type")
    riemann: RiemannOptions = Field(default_factory=RiemannOptions,
                                    description="defaults of `soilshock riemann`")
    solver: SolverOptions = Field(default_factory=SolverOptions, description="how `soilshock run` computes")
    boundaries: BoundaryOptions = Field(default_factory=BoundaryOptions, description="ends of the domain")
    output: OutputOptions = Field(default_factory=OutputOptions, description="what a run writes")

    _built: _MaterialCache = PrivateAttr(default_factory=_MaterialCache)

    # ---- checks that need the materials ----
    @model_validator(mode="after")
    def _check_states(self):
        errors: list[InitErrorDetails] = []
        for name, spec in self.materials.items():
            try:
                self._built[name] = build_material(spec, name)
            except Exception as exc:
                errors.append(_err(("materials", name), f"invalid material: {exc}", NO_VALUE, "material_invalid"))
        ptype = registry.problem_type(self.problem.type)
        if self.solver.motion == "auto" and ptype.motion is not None and not errors:
            try:
                chosen = ptype.motion(self)
            except Exception:  # a material or state its check reports
                chosen = None
            if chosen is not None:  # the resolved case records the choice
                object.__setattr__(self, "solver", self.solver.model_copy(update={"motion": chosen}))
        size = None
        if ptype.size is not None and not errors:
            from ..problems.size import size_errors

            try:
                size = ptype.size(self)
            except Exception:  # a material or state its check reports
                size = None
            if size is not None:
                errors += size_errors(size)
        if not errors:  # (a run too large for memory is not laid out to be checked)
            ptype.check(self, errors)
        errors += self._run_errors(ptype)
        if errors:
            _raise(errors)
        return self

    def _run_errors(self, ptype) -> list[InitErrorDetails]:
        """What every run refuses, whatever its problem type: gauges and sides that do not fit its
        dimension, gauges outside the grid, snapshot times outside the run, an end time too short."""
        errors = []
        two_d = ptype.dimension == 2
        try:
            extent = ptype.domain(self) if ptype.domain is not None else None
        except Exception:  # the problem's own checks report what is wrong
            extent = None
        for k, g in enumerate(self.output.gauges):
            if two_d and g.y is None:
                errors.append(_err(("output", "gauges", k, "y"), "a 2D gauge needs its y (position is its x)",
                                   NO_VALUE))
            elif not two_d and g.y is not None:
                errors.append(_err(("output", "gauges", k, "y"), "only for 2D problems", g.y))
            elif extent is not None:
                for key, value, (lo, hi) in zip(("position", "y"), (g.position, g.y), extent):
                    tol = 1e-12 * max(abs(lo), abs(hi), 1e-300)
                    if not lo - tol <= value <= hi + tol:
                        axis = ("its x" if two_d else "its position") if key == "position" else "its y"
                        errors.append(_err(("output", "gauges", k, key), f"outside the grid: {axis} must lie "
                                           f"in [{lo:.6g}, {hi:.6g}] m (a gauge there would read NaN)", value))
        if not two_d:
            default_ends = BoundaryOptions()
            for key in ("bottom", "top"):
                if getattr(self.boundaries, key) != getattr(default_ends, key):
                    errors.append(_err(("boundaries", key), "only for 2D problems (grid2d)", NO_VALUE))
        t_end = end_time(self)
        for k, t in enumerate(self.output.times):
            if not (0 <= t <= t_end * (1 + 1e-12)):
                errors.append(_err(("output", "times", k), f"outside the run (0 .. {t_end:g} s; the end is "
                                   "solver.end_time or problem.time)", t))
        return errors

    # ---- materials and states, for the problem types' checks and set-ups ----
    def resolve_material(self, ref, loc: tuple, errors: list) -> Material | None:
        """Build the material a state refers to at ``loc`` (inline, [materials] name or preset).

        For the checks of a problem type: an unknown name or an invalid inline
        table is appended to ``errors`` (None is returned); an inline material
        is named by its path (``problem.left.material``) and cached under it.
        """
        if isinstance(ref, MaterialSpec):
            key = _inline_key(loc)
            try:
                self._built[key] = build_material(ref, format_path(loc))
            except Exception as exc:
                errors.append(_err(loc, f"invalid material: {exc}", NO_VALUE, "material_invalid"))
                return None
            return self._built[key]
        if ref in self.materials:
            return self._built.get(ref)  # None: its definition was reported
        if ref in PRESETS:
            return self.material(ref)
        known = sorted(self.materials)
        errors.append(_err(loc, "unknown material; "
                           + (f"defined in [materials]: {', '.join(known)}; " if known else "")
                           + f"presets: {', '.join(preset_names())}"
                           + _did_you_mean(ref, known + preset_names()), ref, "unknown_material"))
        return None

    def checked_state(self, spec: StateSpec, loc: tuple, errors: list) -> Material | None:
        """Resolve the material of the state ``spec`` at ``loc`` and check the state in it
        (:func:`soilshock.io.sections.check_state`); problems go to ``errors``."""
        mat = self.resolve_material(spec.material, loc + ("material",), errors)
        if mat is not None:
            errors += check_state(spec, mat, loc)
        return mat

    def material_at(self, ref, loc: tuple) -> Material:
        """The built material of the reference ``ref`` found at ``loc`` (an inline table, or a name)."""
        if isinstance(ref, MaterialSpec):
            key = _inline_key(loc)
            if key not in self._built:
                self._built[key] = build_material(ref, format_path(loc))
            return self._built[key]
        return self.material(ref)

    def state_at(self, spec: StateSpec, loc: tuple):
        """``(SideState, Material)`` of the state ``spec`` found at ``loc`` (SI)."""
        return side_state_of(spec, self.material_at(spec.material, loc + ("material",)))

    def material(self, name: str) -> Material:
        """The built material ``name`` (from [materials], else a preset); cached."""
        if name not in self._built:
            if name in self.materials:
                spec = self.materials[name]
            elif name in PRESETS:
                spec = MaterialSpec.model_validate(PRESETS[name])
            else:
                raise KeyError(f"unknown material {name!r}; defined: {', '.join(sorted(self.materials)) or '-'}; "
                               f"presets: {', '.join(preset_names())}")
            self._built[name] = build_material(spec, name)
        return self._built[name]

    def state_material(self, side: Literal["left", "right"]) -> Material:
        """The built material of ``problem.left`` or ``problem.right``."""
        return self.material_at(self._state(side).material, ("problem", side, "material"))

    def side_state(self, side: Literal["left", "right"]):
        """``(SideState, Material)`` of one side of a two-state (Riemann) problem (SI)."""
        return self.state_at(self._state(side), ("problem", side))

    def _state(self, side: str) -> StateSpec:
        if not isinstance(getattr(self.problem, "left", None), StateSpec):
            raise TypeError(f"problem type {self.problem.type!r} has no left/right states")
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        return getattr(self.problem, side)


def _inline_key(loc: tuple) -> str:
    """The key of an inline material in the cache of built materials."""
    return f"<inline {format_path(loc)}>"


def end_time(case: Case) -> float:
    """The end of a run of ``case``: ``solver.end_time``, else ``problem.time`` [s]."""
    return case.solver.end_time if case.solver.end_time is not None else case.problem.time


# --------------------------------------------------------------------------
# reading, overrides, validation
# --------------------------------------------------------------------------
def read_case_dict(source: str | os.PathLike | Mapping) -> tuple[dict, str | None]:
    """The raw dict of a case and a name for messages.

    ``source`` is a mapping (copied), a path, or TOML text (a string with a
    newline or an ``=`` that is not the name of an existing file).
    """
    if isinstance(source, Mapping):
        try:
            return copy.deepcopy(dict(source)), None
        except RecursionError:
            raise CaseError([Issue("", f"the case's tables and arrays are nested too deeply (at most {MAX_DEPTH} "
                                   "levels)")]) from None
    if isinstance(source, (bytes, bytearray)):
        source = source.decode("utf-8", errors="replace")
    if isinstance(source, str) and ("\n" in source or ("=" in source and not os.path.isfile(source))):
        return _parse_toml(source, None), None
    if not isinstance(source, (str, os.PathLike)):
        raise CaseError([Issue("", f"expected a path, TOML text or a dict, got {type(source).__name__}")])
    path = Path(source)
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise CaseError([Issue("", f"case file not found: {path}")], str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError([Issue("", f"cannot read case file {path}: {exc}")], str(path)) from None
    return _parse_toml(text, str(path)), str(path)


class _InexactFloat(float):
    """A TOML float that a float cannot hold (``1e-400`` would be 0): kept with its text, refused by
    :func:`raw_issues` naming its key."""

    text: str = ""


def _parse_float(text: str) -> float:
    """TOML floats as tomllib reads them, but one that underflows is marked (``_InexactFloat``)."""
    x = float(text)
    mantissa = text.replace("_", "").lower().split("e")[0]
    if x != 0.0 and abs(x) >= units.TINY or not any(c in "123456789" for c in mantissa):
        return x
    out = _InexactFloat(x)
    out.text = text
    return out


def toml_loads(text: str) -> dict:
    """``tomllib.loads`` with floats that underflow marked (:func:`raw_issues` refuses them)."""
    return tomllib.loads(text, parse_float=_parse_float)


def _parse_toml(text: str, name: str | None) -> dict:
    text = text.removeprefix("\ufeff")  # a UTF-8 byte-order mark (some editors write one)
    try:
        return toml_loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(exc))
        where = f"{name}:{m.group(1)}:{m.group(2)}: " if (m and name) else ""
        raise CaseError([Issue("", f"{where}TOML syntax error: {exc}")], name) from None
    except RecursionError:
        raise CaseError([Issue("", f"{name + ': ' if name else ''}arrays or inline tables are nested too deeply "
                               f"to read (a case nests at most {MAX_DEPTH} levels)")], name) from None


#: how deep the tables and arrays of a case may nest (a real case nests 5 levels)
MAX_DEPTH = 32


def raw_issues(raw: Any) -> list[Issue]:
    """What no field may hold, found in the raw dict before validation: nesting deeper than MAX_DEPTH,
    NUL characters in a key or a string (HDF5 attributes cannot hold them), floats that underflow."""
    issues: list[Issue] = []
    stack: list[tuple[tuple, Any]] = [((), raw)]
    while stack and len(issues) < 20:
        loc, node = stack.pop()
        if len(loc) > MAX_DEPTH:
            issues.append(Issue(format_path(loc[:MAX_DEPTH]), f"tables and arrays nested more than {MAX_DEPTH} "
                                "levels deep"))
            continue
        if isinstance(node, Mapping):
            for k, v in node.items():
                if isinstance(k, str) and "\x00" in k:
                    issues.append(Issue(format_path(loc), "a key holds a NUL character (\\u0000)", k))
                    continue
                stack.append((loc + (k,), v))
        elif isinstance(node, (list, tuple)):
            stack += [(loc + (i,), v) for i, v in enumerate(node)]
        elif isinstance(node, str) and "\x00" in node:
            issues.append(Issue(format_path(loc) or "(case)", "must not hold a NUL character (\\u0000)", node))
        elif isinstance(node, _InexactFloat):
            issues.append(Issue(format_path(loc) or "(case)", f"{node.text} is too small to be represented (below "
                                f"{units.TINY:.3g}; it would be read as {float(node)!r}): write 0 or a larger "
                                "value", node.text))
    return issues


def _parse_override(text: str) -> tuple[tuple[str, ...], Any]:
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise CaseError([Issue("", f"--set {text!r}: expected key.path=value")])
    try:
        doc = toml_loads(f"{key.strip()} = 0")
    except RecursionError:
        raise CaseError([Issue("", f"--set: the key path is nested too deeply (at most {MAX_DEPTH} levels)")]) from None
    except tomllib.TOMLDecodeError:
        raise CaseError([Issue("", f"--set {text!r}: {key.strip()!r} is not a key path like problem.time")]) from None
    path = []
    node: Any = doc
    while isinstance(node, dict):
        (k, node), = node.items()
        path.append(k)
    value = value.strip()
    try:
        parsed = toml_loads(f"v = {value}")
        parsed = parsed["v"] if list(parsed) == ["v"] else value
    except tomllib.TOMLDecodeError:
        parsed = value
    except RecursionError:
        raise CaseError([Issue(format_path(path), f"--set: the value's arrays or inline tables are nested too "
                               f"deeply (at most {MAX_DEPTH} levels)")]) from None
    return tuple(path), parsed


def apply_overrides(raw: dict, overrides: Iterable[str]) -> tuple[dict, list[tuple[tuple[str, ...], str]]]:
    """Apply ``key.path=value`` strings to ``raw`` (in place); returns it and the paths set.

    The value is read as a TOML value when it is one (``1400``, ``"80 MPa"``,
    ``[1, 2]``, ``{ preset = "sand" }``), else it is taken as a string
    (``2ms``, ``-100 MPa``).  Missing tables on the way are created, so an
    unknown path reaches validation and is reported there.
    """
    done = []
    for text in overrides:
        path, value = _parse_override(text)
        node = raw
        for i, k in enumerate(path):
            last = i == len(path) - 1
            if isinstance(node, list):
                # an element of an array of tables: problem.layers.0.cells=8
                if not (k.isdigit() and int(k) < len(node)):
                    raise CaseError([Issue(format_path(path[: i + 1]),
                                           f"--set {text!r}: index {k!r} of a list of {len(node)} "
                                           f"(allowed: 0..{len(node) - 1})", NO_VALUE)])
                k = int(k)
                if last:
                    node[k] = value
                    break
                node = node[k]
                continue
            if last:
                node[k] = value
                break
            nxt = node.setdefault(k, {})
            if not isinstance(nxt, (dict, list)):
                raise CaseError([Issue(format_path(path[: i + 1]),
                                       f"--set {text!r}: this is a {type(nxt).__name__}, not a table", nxt)])
            node = nxt
        done.append((path, text))
    return raw, done


def validate_case(raw: Mapping, source: str | None = None,
                  overridden: Iterable[tuple[tuple[str, ...], str]] = ()) -> Case:
    """Validate a raw dict into a :class:`Case`; :class:`CaseError` lists every problem."""
    raw = dict(raw)
    found = raw_issues(raw)
    if found:
        raise CaseError(found, source)
    try:
        return Case.model_validate(raw)
    except ValidationError as exc:
        raise CaseError(_issues(exc, raw, list(overridden)), source) from None
    except Exception as exc:  # a bug: still say where we were
        raise CaseError([Issue("", f"internal error while validating: {type(exc).__name__}: {exc}")],
                        source) from exc


def load_case(source: str | os.PathLike | Mapping, overrides: Iterable[str] = ()) -> Case:
    """Read, override and validate a case (path, TOML text or dict).

    >>> case = load_case("examples/riemann/table1.toml", ["problem.time=2ms"])  # doctest: +SKIP
    """
    raw, name = read_case_dict(source)
    raw, done = apply_overrides(raw, overrides)
    return validate_case(raw, name, done)


_MESSAGES = {
    "missing": "required key is missing",
    "float_type": "expected a number (SI) or a quantity string with a unit",
    "float_parsing": "expected a number (SI) or a quantity string with a unit",
    "finite_number": "must be a finite number",
}


def _issues(exc: ValidationError, raw: Mapping, overridden: list) -> list[Issue]:
    out = []
    for e in exc.errors(include_url=False):
        loc = tuple(e["loc"])
        kind = e["type"]
        msg = _MESSAGES.get(kind, e["msg"])
        if kind.startswith("value_error") and msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        value = _raw_at(raw, loc)
        if value is NO_VALUE:
            value = e.get("input", NO_VALUE)
        if kind == "extra_forbidden":
            allowed = _allowed_keys(loc[:-1], raw)
            msg = "unknown key" + (_did_you_mean(loc[-1], allowed) if allowed else "")
            if allowed:
                msg += f"; allowed here: {', '.join(allowed)}"
        if kind == "missing":
            value = NO_VALUE
            if loc and isinstance(loc[-1], int):
                msg = "item missing"
        for path, text in overridden:
            if tuple(path) == loc[: len(path)]:
                msg += f" [from --set {text if len(text) <= 60 else text[:56] + ' ...'}]"
                break
        out.append(Issue(format_path(loc) or "(case)", msg, value))
    return out


def _raw_at(raw: Any, loc: tuple) -> Any:
    node = raw
    for part in loc:
        if isinstance(node, Mapping) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]
        else:
            return NO_VALUE
    return node


def _strip(ann: Any) -> Any:
    while get_origin(ann) is Annotated:
        ann = get_args(ann)[0]
    return ann


def _members(ann: Any) -> list:
    ann = _strip(ann)
    if get_origin(ann) in (Union, types.UnionType):
        return [_strip(a) for a in get_args(ann)]
    return [ann]


def _is_problem_field(f) -> bool:
    extra = f.json_schema_extra
    return isinstance(extra, dict) and extra.get("kind") == "problem"


def _model_at(loc: tuple, raw: Any) -> Any:
    """The model class that validates the table at ``loc`` (None if not a table)."""
    cls: Any = Case
    node = raw
    parts = list(loc)
    while parts:
        if not (isinstance(cls, type) and issubclass(cls, BaseModel)):
            return None
        key = parts.pop(0)
        f = cls.model_fields.get(key) if isinstance(key, str) else None
        if f is None:
            return None
        node = node.get(key) if isinstance(node, Mapping) else None
        if _is_problem_field(f):  # the schema of its type
            ptype = registry.find(node.get("type")) if isinstance(node, Mapping) else None
            cls = ptype.schema if ptype is not None else None
            continue
        ann = _strip(f.annotation)
        if get_origin(ann) is dict:
            if not parts:
                return None
            k = parts.pop(0)
            node = node.get(k) if isinstance(node, Mapping) else None
            ann = get_args(ann)[1]
        models = [m for m in _members(ann) if isinstance(m, type) and issubclass(m, BaseModel)]
        cls = models[0] if models else None
    return cls


def _allowed_keys(loc: tuple, raw: Any) -> list[str]:
    cls = _model_at(loc, raw)
    if cls is None:
        return []
    keys = list(cls.model_fields)
    if issubclass(cls, MaterialSpec):
        keys = ["preset"] + keys
    return keys


# --------------------------------------------------------------------------
# the resolved case, for outputs
# --------------------------------------------------------------------------
def case_to_dict(case: Case) -> dict[str, Any]:
    """The resolved case: SI numbers, every material as its full parameter set.

    Presets named by a state are added to ``materials`` under their name;
    inline materials stay inline, expanded.  The result is a valid case again:
    ``load_case(case_to_dict(c))`` gives the same problem.  The ``[problem]``
    table is its type's ``resolve`` (:mod:`soilshock.problems.registry`).
    """
    mats = {name: _spec_dict(spec) for name, spec in case.materials.items()}
    out: dict[str, Any] = {"title": case.title, "description": case.description, "materials": mats}

    def state_dict(st: StateSpec) -> dict[str, Any]:
        sd = st.model_dump(exclude={"material"}, exclude_none=True)
        if st.stress is None and st.deviator is None:
            sd["deviator"] = 0.0
        if isinstance(st.material, MaterialSpec):
            return {"material": _spec_dict(st.material), **sd}
        if st.material not in mats:
            mats[st.material] = _spec_dict(MaterialSpec.model_validate(PRESETS[st.material]))
        return {"material": st.material, **sd}

    out["problem"] = registry.problem_type(case.problem.type).resolve(case.problem, state_dict)
    out["riemann"] = case.riemann.model_dump()
    out["solver"] = case.solver.model_dump(exclude_none=True)
    out["boundaries"] = case.boundaries.model_dump()
    out["output"] = case.output.model_dump()
    return out
