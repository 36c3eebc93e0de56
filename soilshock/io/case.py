"""Case files: TOML in, validated parameters out.

A case file is TOML.  A bare number is SI; a string is a quantity with a unit
(``"250 MPa"``, ``"1.36 g/cm^3"``, ``"1 ms"``), converted once, at load time,
and checked for its dimension (:mod:`soilshock.units`).  The file is checked by
the pydantic models below; every problem is reported with its field path, the
value given and what is allowed, and unknown keys are errors at every level.

Pipeline::

    file / text / dict --read_case_dict--> raw dict --apply_overrides--> raw dict
        --validate_case--> Case  --case_to_dict--> resolved dict (SI, presets expanded)

Layout of a case (see ``docs/case-files.md``, generated from these models by
:mod:`soilshock.io.schema_doc`)::

    title, description
    [materials.NAME]        preset = "..." + overrides, or a full MaterialSpec
    [problem]               type = "riemann" (registry PROBLEM_TYPES), ...
    [problem.left/right]    StateSpec
    [riemann]               RiemannOptions (defaults for `soilshock riemann`)
    [solver]                SolverOptions (scheme, predictor, cells, cfl, grid motion)
    [boundaries]            BoundaryOptions (left, right: wall/free/pressure/transmitting/symmetry)
    [output]                OutputOptions (snapshot times, gauges, checkpoints)

New sections (solver, grid, output) are new optional fields of :class:`Case`
with their own :class:`Section` model; new problem types are new entries of
``PROBLEM_TYPES``.
"""

from __future__ import annotations

import copy
import difflib
import math
import os
import re
import tomllib
import types
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, NoReturn, Union, get_args, get_origin

from pydantic import (BaseModel, BeforeValidator, ConfigDict, Field, PlainValidator, PrivateAttr,
                      Strict, ValidationError, model_validator)
from pydantic.fields import FieldInfo
from pydantic_core import InitErrorDetails, PydanticCustomError

from .. import units
from ..materials.model import (ALWAYS, EOS_PARAMETERS, STRENGTH_PARAMETERS, UNLOADING_PARAMETERS,
                               Material, MaterialSpec, build_material)
from ..materials.presets import PRESETS, preset_names

__all__ = [
    "Case", "CaseError", "Issue", "Section", "RiemannProblem", "LayersProblem", "LayerSpec", "StateSpec",
    "RiemannOptions",
    "RodImpactProblem", "Grid2DProblem", "RegionSpec", "SolverOptions", "BoundarySpec", "BoundaryOptions", "GaugeSpec", "OutputOptions",
    "PROBLEM_TYPES", "SolverName", "load_case", "read_case_dict", "apply_overrides",
    "validate_case", "case_to_dict", "expand_preset", "field_dimension", "format_path",
]

#: Relative tolerance of the yield check of an initial state (round-off of unit conversion).
YIELD_RTOL = 1e-9


# --------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------
class _NoValue:
    def __repr__(self) -> str:
        return "<no value>"


NO_VALUE: Any = _NoValue()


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


def _short(value: Any, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 4] + " ..."


_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def format_path(loc: Iterable[Any]) -> str:
    """``("problem", "left", "density")`` -> ``problem.left.density``; indices as ``[i]``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
            continue
        key = str(part)
        if not _BARE_KEY.match(key):
            key = '"' + key.replace("\\", "\\\\").replace('"', '\\"') + '"'
        out += f".{key}" if out else key
    return out


def _err(loc: tuple, message: str, value: Any, kind: str = "case") -> InitErrorDetails:
    return InitErrorDetails(type=PydanticCustomError(kind, "{message}", {"message": message}),
                            loc=loc, input=value)


def _raise(errors: list[InitErrorDetails]) -> NoReturn:
    raise ValidationError.from_exception_data("case", errors)


# --------------------------------------------------------------------------
# field types
# --------------------------------------------------------------------------
def _to_si(value: Any, dimension: str) -> float:
    """:func:`soilshock.units.to_si`, with every failure a :class:`~soilshock.units.UnitError`."""
    try:
        return units.to_si(value, dimension)
    except units.UnitError:
        raise
    except Exception as exc:  # e.g. OverflowError from "10^400 Pa" or a huge integer
        raise units.UnitError(f"cannot read {_short(value, 40)} as a {dimension} "
                              f"({type(exc).__name__}: {exc})") from None


def _q(dimension: str):
    """A quantity of ``dimension`` (number = SI, or string with a unit); booleans rejected."""

    def _convert(v: Any) -> Any:
        if isinstance(v, (str, int, float)) and not isinstance(v, bool):
            return _to_si(v, dimension)
        return v  # pydantic's (strict) float check reports it

    return Annotated[float, BeforeValidator(_convert), Strict()]


def field_dimension(field: FieldInfo) -> str | None:
    """The dimension (a key of ``units.SI_UNITS``) of a quantity field, None if it is not one.

    Quantity types are ``Annotated`` with a BeforeValidator whose converter
    closes over the dimension name (``units.quantity``, ``units.quantity_list``, ``_q``).
    """
    metadata = list(field.metadata)
    stack = [field.annotation]
    while stack:
        a = stack.pop()
        metadata += list(getattr(a, "__metadata__", ()))
        stack += [x for x in get_args(a) if x is not type(None)]
    for m in metadata:
        for cell in getattr(getattr(m, "func", None), "__closure__", None) or ():
            v = cell.cell_contents
            if isinstance(v, str) and v in units.SI_UNITS:
                return v
    return None


Density = _q("density")
Pressure = _q("pressure")
Velocity = _q("velocity")
Length = _q("length")
Time = _q("time")

SolverName = Literal["exact", "nonlinear", "linearized"]


class _FiniteMaterialSpec(MaterialSpec):
    """MaterialSpec that also refuses inf and nan (a case file must not carry them)."""

    model_config = ConfigDict(allow_inf_nan=False)


_KIND_FIELDS = {"eos": EOS_PARAMETERS, "unloading": UNLOADING_PARAMETERS, "strength": STRENGTH_PARAMETERS}
_ELASTIC_PAIR = ("youngs_modulus", "poisson_ratio")


def expand_preset(name: str, overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Parameters of preset ``name`` with ``overrides`` (raw values) applied.

    Rules that keep overrides useful (TOML cannot delete a key):

    * overriding ``eos``, ``unloading`` or ``strength`` drops the preset's
      parameters that the new combination of kinds does not take;
    * giving ``bulk_modulus`` or ``shear_modulus`` for a preset described by
      ``youngs_modulus`` and ``poisson_ratio`` converts the pair to K and mu
      first; giving either of the pair drops the preset's K and mu.

    Parameters given explicitly are never dropped: a wrong one is reported.
    """
    base = dict(PRESETS[name])
    over = dict(overrides)
    if any(k in over for k in _KIND_FIELDS):
        kinds = {k: over.get(k, base.get(k, MaterialSpec.model_fields[k].default)) for k in _KIND_FIELDS}
        if all(isinstance(kinds[k], str) and kinds[k] in _KIND_FIELDS[k] for k in kinds):
            allowed = set(ALWAYS)
            for k, table in _KIND_FIELDS.items():
                req, opt = table[kinds[k]]
                allowed |= set(req) | set(opt)
            base = {k: v for k, v in base.items() if k in allowed}
    has_pair = all(isinstance(base.get(k), (int, float)) for k in _ELASTIC_PAIR)
    if has_pair and ({"bulk_modulus", "shear_modulus"} & over.keys()) and not (set(_ELASTIC_PAIR) & over.keys()):
        E, nu = base.pop("youngs_modulus"), base.pop("poisson_ratio")
        base.setdefault("bulk_modulus", E / (3 * (1 - 2 * nu)))
        base.setdefault("shear_modulus", E / (2 * (1 + nu)))
    if set(_ELASTIC_PAIR) & over.keys():
        base.pop("bulk_modulus", None)
        base.pop("shear_modulus", None)
    return {**base, **over}


def _validate_material(value: Any) -> MaterialSpec:
    """A material table: ``preset = NAME`` plus overrides, or a full MaterialSpec."""
    if isinstance(value, MaterialSpec):
        return value
    if not isinstance(value, Mapping):
        raise PydanticCustomError(
            "material_type", "{message}",
            {"message": "expected a material table: { preset = NAME, ... } or the full parameter set"})
    data = dict(value)
    if "preset" in data:
        name = data.pop("preset")
        if not isinstance(name, str) or name not in PRESETS:
            _raise([_err(("preset",), f"unknown material preset; presets: {', '.join(preset_names())}"
                         + _did_you_mean(name, PRESETS), name, "unknown_preset")])
        data = expand_preset(name, data)
    bad = _precheck_material(data)
    if bad:  # validate the rest too, so that every problem is reported at once
        rest = {k: v for k, v in data.items() if k not in {e["loc"][0] for e in bad}}
        try:
            _FiniteMaterialSpec.model_validate(rest)
        except ValidationError as exc:
            bad += [_err(tuple(e["loc"]), e["msg"].removeprefix("Value error, "), e.get("input"), e["type"])
                    for e in exc.errors(include_url=False)
                    if e["loc"] and e["type"] != "missing"]  # field errors only: rest lacks keys
        except Exception:
            pass
        _raise(bad)
    try:
        checked = _FiniteMaterialSpec.model_validate(data)
    except ValidationError:
        raise
    except Exception as exc:  # a cross-field check that tripped on an odd value
        raise PydanticCustomError("material_invalid", "{message}",
                                  {"message": f"invalid material ({type(exc).__name__}: {exc})"}) from None
    return MaterialSpec.model_validate(checked.model_dump())


def _precheck_material(data: Mapping[str, Any]) -> list[InitErrorDetails]:
    """What MaterialSpec's own types would let through or crash on: booleans taken
    as numbers, and unit conversions failing with other errors than UnitError
    (those escape pydantic).  Ordinary unit errors are left to MaterialSpec."""
    errors = []
    for k, v in data.items():
        dim = _MATERIAL_DIMENSIONS.get(k)
        if dim is None:
            continue
        items = list(enumerate(v)) if isinstance(v, list) else [(None, v)]
        for i, x in items:
            loc = (k,) if i is None else (k, i)
            if isinstance(x, bool):
                errors.append(_err(loc, "expected a number or a quantity string, not a boolean", x, "bool_value"))
            elif isinstance(x, (str, int, float)):
                try:
                    units.to_si(x, dim)
                except units.UnitError:
                    pass
                except Exception as exc:
                    errors.append(_err(loc, f"cannot read {_short(x, 40)} as a {dim} ({type(exc).__name__}: "
                                       f"{exc})", x, "unit_error"))
    return errors


def _validate_material_ref(value: Any) -> str | MaterialSpec:
    if isinstance(value, str):
        if not value.strip():
            raise PydanticCustomError("material_ref", "{message}",
                                      {"message": "empty material name"})
        return value
    if isinstance(value, Mapping):
        return _validate_material(value)
    if isinstance(value, MaterialSpec):
        return value
    raise PydanticCustomError(
        "material_ref", "{message}",
        {"message": "expected a material name (from [materials] or a preset) or an inline material table"})


_MATERIAL_DIMENSIONS = {name: d for name, f in MaterialSpec.model_fields.items()
                        if (d := field_dimension(f)) is not None}

MaterialInput = Annotated[MaterialSpec, PlainValidator(_validate_material)]
MaterialRef = Annotated[Union[str, MaterialSpec], PlainValidator(_validate_material_ref)]


# --------------------------------------------------------------------------
# sections
# --------------------------------------------------------------------------
class Section(BaseModel):
    """Base of every case-file table: unknown keys are errors, no inf/nan, immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class StateSpec(Section):
    """Initial state of one side of a decay problem (uniaxial strain, face frame)."""

    material: MaterialRef = Field(
        ..., description="a name defined in [materials], a preset name, or an inline material table",
        json_schema_extra={"kind": "material"})
    density: Density = Field(..., gt=0, description="density rho",
                             json_schema_extra={"check": "below the material's limit density"})
    velocity: Velocity = Field(0.0, description="normal velocity u")
    stress: Pressure | None = Field(
        None, description="normal stress sigma = s - p (tension positive); the deviator follows as s = sigma + p",
        json_schema_extra={"check": "not with deviator"})
    deviator: Pressure | None = Field(
        None, description="normal stress deviator s (absent, and no stress: 0)",
        json_schema_extra={"check": "not with stress"})
    tangential_velocity: Velocity = Field(0.0, description="tangential velocity v")
    shear_stress: Pressure = Field(0.0, description="shear stress tau")
    max_density: Density | None = Field(
        None, gt=0, description="compaction memory rho*, the largest density reached "
        "(absent: the material's default, max(rho, rho0) for materials with memory)",
        json_schema_extra={"check": ">= density, below the material's limit density"})

    @model_validator(mode="after")
    def _check(self):
        errors = []
        if self.stress is not None and self.deviator is not None:
            errors.append(_err(("deviator",), "give at most one of stress and deviator", self.deviator))
        if self.max_density is not None and self.max_density < self.density:
            errors.append(_err(("max_density",), f"must not be below density = {self.density:g} kg/m^3",
                               self.max_density))
        if errors:
            _raise(errors)
        return self


class RiemannProblem(Section):
    """Decay of a discontinuity at ``interface`` between two uniform states."""

    type: Literal["riemann"] = Field(..., description="problem type")
    interface: Length = Field(0.0, description="position x0 of the initial discontinuity")
    domain: tuple[Length, Length] = Field(
        ..., description="[left end, right end] of the profiles and runs",
        json_schema_extra={"check": "left end < interface < right end"})
    time: Time = Field(..., gt=0, description="time t of the solution")
    left: StateSpec = Field(..., description="state for x < interface ([problem.left])")
    right: StateSpec = Field(..., description="state for x > interface ([problem.right])")

    @model_validator(mode="after")
    def _check(self):
        a, b = self.domain
        if not a < b:
            _raise([_err(("domain",), "the left end must be below the right end", list(self.domain))])
        if not a < self.interface < b:
            _raise([_err(("interface",), f"must lie inside the domain [{a:g}, {b:g}] m", self.interface)])
        return self


class LayerSpec(StateSpec):
    """One layer of a layered (1D) problem: a material state from the previous layer's outer radius."""

    outer: Length = Field(..., description="outer coordinate of the layer (its inner one is the previous "
                          "layer's outer, or problem.inner)")
    cells: int = Field(..., ge=1, le=100_000_000, strict=True, description="number of cells of the layer")


class LayersProblem(Section):
    """Concentric (or stacked) layers of materials, e.g. a charge inside soil (Fig. 3)."""

    type: Literal["layers"] = Field(..., description="problem type")
    geometry: Literal["planar", "cylindrical", "spherical"] = Field("spherical", description="1D geometry")
    inner: Length = Field(0.0, description="inner end of the first layer (0: the centre)")
    time: Time = Field(..., gt=0, description="end time of the run")
    layers: list[LayerSpec] = Field(..., min_length=1, description="layers from the inside out: [[problem.layers]]")

    @model_validator(mode="after")
    def _check(self):
        if self.geometry != "planar" and self.inner < 0:
            _raise([_err(("inner",), f"must be >= 0 in {self.geometry} geometry", self.inner)])
        prev = self.inner
        for k, layer in enumerate(self.layers):
            if not layer.outer > prev:
                _raise([_err(("layers", k, "outer"), f"must exceed the inner end of the layer ({prev:g} m)",
                             layer.outer)])
            prev = layer.outer
        return self


class RodImpactProblem(Section):
    """A flat-ended rod striking a soil half-space head on, axisymmetric 2D (the paper's Fig. 4).

    The rod (x < 0, r < rod_radius) moves at ``velocity`` into the soil
    (x > 0) at rest; beside the rod is void.  One structured grid of square
    cells of side ``cell``; the contact is a Lagrangian interface, the rod's
    side and rear and the soil's surface are free surfaces, the soil's far
    sides transmitting (docs/models.md, section 15).  Recorded every step:
    the contact force on the rod's end, the force across the rod at
    ``section`` from its end, the penetration on the axis.
    """

    type: Literal["rod_impact"] = Field(..., description="problem type")
    rod_material: MaterialRef = Field("steel", description="material of the rod: a name defined in [materials], a "
                                      "preset name, or an inline material table", json_schema_extra={"kind": "material"})
    soil_material: MaterialRef = Field("sand", description="material of the soil: a name defined in [materials], a "
                                       "preset name, or an inline material table",
                                       json_schema_extra={"kind": "material"})
    velocity: Velocity = Field(200.0, gt=0, description="impact velocity (the paper gives none)")
    rod_radius: Length = Field(0.010, gt=0, description="rod radius (the paper: 20 mm diameter)")
    rod_length: Length = Field(0.400, gt=0, description="modelled length of the rod (the paper's is 1 m; the "
                               "reflection from a free rear reaches the end after 2 L / c, 158 us in steel)")
    rear: Literal["free", "transmitting"] = Field("free", description="the modelled rod's rear: its free end, or "
                                                  "transmitting (the rod goes on; in 2D about 10 % of a bar wave "
                                                  "comes back from it)")
    slide_line: bool = Field(True, strict=True, description="a slide line along the rod's radius (free slip of "
                             "rod on soil, soil flowing across it ahead of the rod), so the rod can penetrate; "
                             "without it the grid folds at the rod's edge after about four cells")
    soil_depth: Length = Field(0.060, gt=0, description="depth of the soil along the axis")
    soil_radius: Length = Field(0.040, gt=0, description="radius of the soil")
    cell: Length = Field(1e-3, gt=0, description="cell size (square cells)")
    section: Length | None = Field(None, gt=0, description="distance from the rod's end of the section whose "
                                   "force is recorded (default five diameters, the paper's)")
    time: Time = Field(25e-6, gt=0, description="end time of the run")

    @model_validator(mode="after")
    def _check(self):
        h = self.cell
        errors = []
        if round(self.rod_radius / h) < 2:
            errors.append(_err(("cell",), f"must give the rod at least 2 cells across its radius "
                               f"({self.rod_radius:g} m)", h))
        if round(self.soil_radius / h) <= round(self.rod_radius / h):
            errors.append(_err(("soil_radius",), f"must exceed the rod radius ({self.rod_radius:g} m) by a cell "
                               f"({h:g} m) at least", self.soil_radius))
        for name in ("rod_length", "soil_depth"):
            if round(getattr(self, name) / h) < 2:
                errors.append(_err((name,), f"must hold at least 2 cells of {h:g} m", getattr(self, name)))
        if not self.section_distance <= self.rod_length - 2 * h:
            errors.append(_err(("section",), f"{self.section_distance:g} m from the rod's end must lie inside the "
                               f"modelled rod, two cells from its rear at least (rod_length {self.rod_length:g} m)",
                               self.section if self.section is not None else "five diameters (the default)"))
        if errors:
            _raise(errors)
        return self

    @property
    def section_distance(self) -> float:
        return 10.0 * self.rod_radius if self.section is None else self.section


def _range_errors(model, names) -> list[InitErrorDetails]:
    """An error for each (start, end) field of ``model`` whose end does not exceed its start."""
    errors = []
    for name in names:
        a, b = getattr(model, name)
        if not b > a:
            errors.append(_err((name,), "the end must exceed the start", [a, b]))
    return errors


class RegionSpec(Section):
    """A rectangle of the initial state of a 2D grid (a cell belongs to the first region holding its centre).

    Either ``void = true``, or a material state as in `[problem.left]`: its velocity, stress and
    deviator along ``direction``, the tangential velocity and shear stress across it.
    """

    x: tuple[Length, Length] = Field(..., description="x range [x0, x1) of the rectangle")
    y: tuple[Length, Length] = Field(..., description="y range [y0, y1) of the rectangle (the radius, "
                                     "axisymmetric)")
    void: bool = Field(False, strict=True, description="empty: no material (its faces against material are "
                       "free surfaces)")
    material: MaterialRef | None = Field(None, description="a name defined in [materials], a preset name, or an "
                                         "inline material table (not with void)",
                                         json_schema_extra={"kind": "material"})
    density: Density | None = Field(None, gt=0, description="density rho (required unless void)")
    direction: Literal["x", "y"] = Field("x", description="the normal of the state: velocity, stress and "
                                          "deviator along it (uniaxial strain)")
    velocity: Velocity = Field(0.0, description="velocity along direction")
    tangential_velocity: Velocity = Field(0.0, description="velocity across direction")
    stress: Pressure | None = Field(None, description="normal stress sigma = s - p along direction (tension "
                                    "positive); the deviator follows as s = sigma + p")
    deviator: Pressure | None = Field(None, description="normal stress deviator s along direction")
    shear_stress: Pressure = Field(0.0, description="shear stress tau")
    max_density: Density | None = Field(None, gt=0, description="compaction memory rho* (absent: the "
                                        "material's default)")

    @model_validator(mode="after")
    def _check(self):
        errors = _range_errors(self, ("x", "y"))
        if self.void:
            for name in ("material", "density", "stress", "deviator", "max_density"):
                if getattr(self, name) is not None:
                    errors.append(_err((name,), "not with void = true", getattr(self, name)))
        else:
            for name in ("material", "density"):
                if getattr(self, name) is None:
                    errors.append(_err((name,), "required unless void = true", NO_VALUE))
        if self.stress is not None and self.deviator is not None:
            errors.append(_err(("deviator",), "give at most one of stress and deviator", self.deviator))
        if errors:
            _raise(errors)
        return self


class Grid2DProblem(Section):
    """A 2D problem on one structured grid, planar or axisymmetric: rectangles of material or void.

    The sides' boundaries are `[boundaries]` left, right, bottom and top (an axisymmetric grid
    from y = 0 has the axis at its bottom). Written: fields at the snapshot times, and every
    step history.csv (the totals of mass and momentum and the force on each side).
    """

    type: Literal["grid2d"] = Field(..., description="problem type")
    geometry: Literal["planar", "axisymmetric"] = Field("planar", description="plane strain, or axisymmetric "
                                                       "(x the axis, y the radius)")
    x: tuple[Length, Length] = Field(..., description="x extent of the grid")
    y: tuple[Length, Length] = Field(..., description="y extent of the grid (the radius, axisymmetric)")
    cells: tuple[int, int] = Field(..., description="cells along x and along y")
    time: Time = Field(..., gt=0, description="end time of the run")
    motion: Literal["euler", "surfaces"] = Field(
        "surfaces", description="node motion: fixed (no material surfaces allowed), or following contacts "
        "and free surfaces with the other nodes redistributed along rows and columns")
    slide_y: Length | None = Field(None, description="a slide line along the grid row at this y (free slip "
                                   "between materials, flow across it in one material)")
    regions: list[RegionSpec] = Field(..., min_length=1, description="the initial state: [[problem.regions]]")

    @model_validator(mode="after")
    def _check(self):
        errors = _range_errors(self, ("x", "y"))
        for k, n in enumerate(self.cells):
            if not (isinstance(n, int) and 1 <= n <= 100_000_000):
                errors.append(_err(("cells", k), "must be a whole number of cells, 1 .. 1e8", n))
        if self.geometry == "axisymmetric" and self.y[0] < 0:
            errors.append(_err(("y",), "the radius must be >= 0 in the axisymmetric geometry", list(self.y)))
        if all(r.void for r in self.regions):
            errors.append(_err(("regions",), "at least one region must hold a material", NO_VALUE))
        if self.slide_y is not None and not errors:
            rows = [self.y[0] + (self.y[1] - self.y[0]) * j / self.cells[1] for j in range(1, self.cells[1])]
            if not any(abs(r - self.slide_y) <= 1e-9 * max(1.0, abs(r)) for r in rows):
                errors.append(_err(("slide_y",), f"must be an inner grid row: y0 + k (y1 - y0) / {self.cells[1]}",
                                   self.slide_y))
        if errors:
            _raise(errors)
        return self


#: Problem types by the value of ``problem.type``.
PROBLEM_TYPES: dict[str, type[Section]] = {"riemann": RiemannProblem, "layers": LayersProblem,
                                           "rod_impact": RodImpactProblem, "grid2d": Grid2DProblem}

#: The problem types that run on the 2D grid (soilshock.runner2d).
PROBLEM_TYPES_2D = ("rod_impact", "grid2d")


def _validate_problem(value: Any):
    if isinstance(value, tuple(PROBLEM_TYPES.values())):
        return value
    if not isinstance(value, Mapping):
        raise PydanticCustomError("problem_type", "{message}",
                                  {"message": "expected a [problem] table with a type key"})
    kind = value.get("type", NO_VALUE)
    if kind is NO_VALUE:
        _raise([InitErrorDetails(type="missing", loc=("type",), input=dict(value))])
    if not isinstance(kind, str) or kind not in PROBLEM_TYPES:
        _raise([_err(("type",), f"unknown problem type; allowed: {', '.join(PROBLEM_TYPES)}", kind,
                     "problem_type")])
    return PROBLEM_TYPES[kind].model_validate(value)


# Later problem types join the Union (and PROBLEM_TYPES).
Problem = Annotated[Union[RiemannProblem, LayersProblem, RodImpactProblem, Grid2DProblem],
                    PlainValidator(_validate_problem),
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
    motion: Literal["euler", "lagrange", "redistribute"] = Field(
        "euler", description="motion of the faces inside a block: fixed, with the material, or spread "
        "evenly between the Lagrangian block ends (the paper's combined approach)")
    order: Literal[1, 2] = Field(1, description="order in space and time: 1 (the paper) or 2 (MUSCL-Hancock)")
    viscosity: float = Field(0.0, ge=0, description="cross scheme: quadratic artificial viscosity "
                             "coefficient c_q (0: none, as in the paper)")
    linear_viscosity: float = Field(0.0, ge=0, description="cross scheme: linear artificial viscosity "
                                    "coefficient c_l (0: none)")
    end_time: Time | None = Field(None, gt=0, description="end of the run (default: problem.time)")
    max_steps: int = Field(100_000_000, ge=1, strict=True, description="stop after this many steps")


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
        if isinstance(self.problem, RiemannProblem):
            for side in ("left", "right"):
                mat = self._state_material(side, errors)
                if mat is not None:
                    errors += _check_state(getattr(self.problem, side), mat, ("problem", side))
        elif isinstance(self.problem, RodImpactProblem):
            for role in ("rod", "soil"):
                self._resolve(getattr(self.problem, f"{role}_material"), ("problem", f"{role}_material"),
                              _inline_key(role), errors)
            if self.solver.scheme != "godunov":
                errors.append(_err(("solver", "scheme"), "a rod_impact problem runs with the godunov scheme only",
                                   self.solver.scheme))
            # (compared with the defaults, not with what was set: a resolved case lists every key)
            for key in ("cells", "motion"):
                if getattr(self.solver, key) != SolverOptions.model_fields[key].default:
                    errors.append(_err(("solver", key), "not used by a rod_impact problem (its grid is set by "
                                       "problem.cell, its nodes follow the surfaces)", getattr(self.solver, key)))
            default_ends = BoundaryOptions()
            for key in ("left", "right", "bottom", "top"):
                if getattr(self.boundaries, key) != getattr(default_ends, key):
                    errors.append(_err(("boundaries", key), "not used by a rod_impact problem (the rod's sides "
                                       "are free, the soil's far sides transmitting)", NO_VALUE))
            if self.solver.order != 1:
                errors.append(_err(("solver", "order"), "the 2D scheme is first order (order = 1)", self.solver.order))
        elif isinstance(self.problem, Grid2DProblem):
            for k, reg in enumerate(self.problem.regions):
                if reg.void:
                    continue
                mat = self._resolve(reg.material, ("problem", "regions", k, "material"), _region_key(k), errors)
                if mat is not None:
                    errors += _check_state(reg, mat, ("problem", "regions", k))
            for key in ("scheme", "order", "cells", "motion"):
                if getattr(self.solver, key) != SolverOptions.model_fields[key].default:
                    errors.append(_err(("solver", key), "not used by a grid2d problem (the scheme is Godunov's, "
                                       "first order; the grid and its motion are problem.cells and "
                                       "problem.motion)", getattr(self.solver, key)))
        two_d = self.problem.type in PROBLEM_TYPES_2D
        for k, g in enumerate(self.output.gauges):
            if two_d and g.y is None:
                errors.append(_err(("output", "gauges", k, "y"), "a 2D gauge needs its y (position is its x)",
                                   NO_VALUE))
            elif not two_d and g.y is not None:
                errors.append(_err(("output", "gauges", k, "y"), "only for 2D problems", g.y))
        if not two_d:
            default_ends = BoundaryOptions()
            for key in ("bottom", "top"):
                if getattr(self.boundaries, key) != getattr(default_ends, key):
                    errors.append(_err(("boundaries", key), "only for 2D problems (grid2d)", NO_VALUE))
        if isinstance(self.problem, LayersProblem):
            for k, layer in enumerate(self.problem.layers):
                mat = self._resolve(layer.material, ("problem", "layers", k, "material"), _layer_key(k), errors)
                if mat is not None:
                    errors += _check_state(layer, mat, ("problem", "layers", k))
        if errors:
            _raise(errors)
        return self

    def _state_material(self, side: str, errors: list) -> Material | None:
        return self._resolve(getattr(self.problem, side).material, ("problem", side, "material"),
                             _inline_key(side), errors)

    def _resolve(self, ref, loc: tuple, key: str, errors: list) -> Material | None:
        """Build the material a state refers to (inline, [materials] name or preset)."""
        if isinstance(ref, MaterialSpec):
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

    # ---- helpers for the layers above ----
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
        return self._built_material(self._state(side).material, _inline_key(side), f"problem.{side}.material")

    def side_state(self, side: Literal["left", "right"]):
        """``(SideState, Material)`` of one side of a Riemann problem (SI)."""
        return _side_state_of(self._state(side), self.state_material(side))

    def layer_state(self, k: int):
        """``(SideState, Material)`` of layer ``k`` of a layered problem (SI)."""
        if not isinstance(self.problem, LayersProblem):
            raise TypeError(f"problem type {self.problem.type!r} has no layers")
        st = self.problem.layers[k]
        return _side_state_of(st, self._built_material(st.material, _layer_key(k), f"problem.layers.{k}.material"))

    def region_state(self, k: int):
        """``(SideState, Material)`` of region ``k`` of a grid2d problem (SI), or ``(None, None)`` for void."""
        if not isinstance(self.problem, Grid2DProblem):
            raise TypeError(f"problem type {self.problem.type!r} has no regions")
        st = self.problem.regions[k]
        if st.void:
            return None, None
        return _side_state_of(st, self._built_material(st.material, _region_key(k),
                                                       f"problem.regions.{k}.material"))

    def _built_material(self, ref, key: str, where: str) -> Material:
        """The built material of a reference: an inline table (cached under ``key``) or a name."""
        if isinstance(ref, MaterialSpec):
            if key not in self._built:
                self._built[key] = build_material(ref, where)
            return self._built[key]
        return self.material(ref)

    def problem_material(self, role: Literal["rod", "soil"]) -> Material:
        """The built rod or soil material of a rod_impact problem."""
        if not isinstance(self.problem, RodImpactProblem):
            raise TypeError(f"problem type {self.problem.type!r} has no {role} material")
        return self._built_material(getattr(self.problem, f"{role}_material"), _inline_key(role),
                                    f"problem.{role}_material")

    def _state(self, side: str) -> StateSpec:
        if not isinstance(self.problem, RiemannProblem):
            raise TypeError(f"problem type {self.problem.type!r} has no left/right states")
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        return getattr(self.problem, side)


def _side_state_of(st, mat: Material):
    """``(SideState, Material)`` of a state spec (a side, a layer, a region) in material ``mat`` (SI)."""
    from ..riemann.solution import SideState

    kw = dict(u=st.velocity, v=st.tangential_velocity, tau=st.shear_stress, rho_star=st.max_density)
    if st.stress is not None:
        return SideState.from_stress(mat, st.density, st.stress, **kw), mat
    return SideState(rho=st.density, s=st.deviator or 0.0, **kw), mat


def _region_key(k: int) -> str:
    return f"<inline problem.regions.{k}.material>"


def _layer_key(k: int) -> str:
    return f"<inline problem.layers.{k}.material>"


def _inline_key(side: str) -> str:
    return f"<inline problem.{side}.material>"


def _check_state(st: StateSpec, mat: Material, loc: tuple) -> list[InitErrorDetails]:
    """Density within the material's range and the deviator within the yield limit."""
    errors = []
    lim = mat.max_density
    if st.density >= lim:
        errors.append(_err(loc + ("density",), f"must be below the limit density {lim:g} kg/m^3 of material "
                           f"{mat.name!r}", st.density, "density_range"))
    if st.max_density is not None and st.max_density >= lim:
        errors.append(_err(loc + ("max_density",), f"must be below the limit density {lim:g} kg/m^3 of "
                           f"material {mat.name!r}", st.max_density, "density_range"))
    if errors:
        return errors
    rho_star = mat.initial_max_density(st.density) if st.max_density is None else st.max_density
    try:
        p = mat.pressure(st.density, rho_star)
        y = mat.yield_stress(p)
    except Exception as exc:
        return [_err(loc + ("density",), f"cannot evaluate material {mat.name!r} here ({exc})", st.density)]
    if not (math.isfinite(p) and math.isfinite(y)):
        return [_err(loc + ("density",), f"material {mat.name!r} gives p = {p!r}, Y = {y!r} here", st.density)]
    s = st.stress + p if st.stress is not None else (st.deviator or 0.0)
    tau = st.shear_stress
    intensity = math.sqrt((1.5 * s) ** 2 + 3.0 * tau ** 2)  # sqrt(3/2 S:S), S_yy = S_zz = -s/2, S_xy = tau
    tol = YIELD_RTOL * max(y, abs(p), abs(s), abs(tau)) + 1e-6
    if intensity <= y + tol:
        return []
    if st.stress is not None:
        field, value, what = "stress", st.stress, f"deviator s = stress + p = {s:.6g} Pa (p = {p:.6g} Pa)"
    elif st.deviator is not None:
        field, value, what = "deviator", st.deviator, f"deviator s = {s:.6g} Pa"
    else:
        field, value, what = "shear_stress", tau, f"shear stress tau = {tau:.6g} Pa"
    if 1.5 * abs(s) <= y + tol and tau != 0:
        field, value = "shear_stress", tau
    if y == 0:
        hint = (f"material {mat.name!r} has no shear strength here: the deviator and the shear stress must be 0"
                + (f", i.e. stress = -p = {-p:.6g} Pa" if st.stress is not None else ""))
    else:
        hint = (f"the state is beyond the yield limit of material {mat.name!r}: "
                f"sqrt((3/2 s)^2 + 3 tau^2) = {intensity:.6g} Pa > Y(p) = {y:.6g} Pa, "
                f"i.e. |s| <= (2/3) Y = {2 * y / 3:.6g} Pa when tau = 0")
    return [_err(loc + (field,), f"{hint}; {what}", value, "yield")]


# --------------------------------------------------------------------------
# reading, overrides, validation
# --------------------------------------------------------------------------
def read_case_dict(source: str | os.PathLike | Mapping) -> tuple[dict, str | None]:
    """The raw dict of a case and a name for messages.

    ``source`` is a mapping (copied), a path, or TOML text (a string with a
    newline or an ``=`` that is not the name of an existing file).
    """
    if isinstance(source, Mapping):
        return copy.deepcopy(dict(source)), None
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


def _parse_toml(text: str, name: str | None) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(exc))
        where = f"{name}:{m.group(1)}:{m.group(2)}: " if (m and name) else ""
        raise CaseError([Issue("", f"{where}TOML syntax error: {exc}")], name) from None


def _parse_override(text: str) -> tuple[tuple[str, ...], Any]:
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise CaseError([Issue("", f"--set {text!r}: expected key.path=value")])
    try:
        doc = tomllib.loads(f"{key.strip()} = 0")
    except tomllib.TOMLDecodeError:
        raise CaseError([Issue("", f"--set {text!r}: {key.strip()!r} is not a key path like problem.time")]) from None
    path = []
    node: Any = doc
    while isinstance(node, dict):
        (k, node), = node.items()
        path.append(k)
    value = value.strip()
    try:
        parsed = tomllib.loads(f"v = {value}")
        parsed = parsed["v"] if list(parsed) == ["v"] else value
    except tomllib.TOMLDecodeError:
        parsed = value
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


def _did_you_mean(word: Any, choices: Iterable[str]) -> str:
    if not isinstance(word, str):
        return ""
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _strip(ann: Any) -> Any:
    while get_origin(ann) is Annotated:
        ann = get_args(ann)[0]
    return ann


def _members(ann: Any) -> list:
    ann = _strip(ann)
    if get_origin(ann) in (Union, types.UnionType):
        return [_strip(a) for a in get_args(ann)]
    return [ann]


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
        ann = _strip(f.annotation)
        if get_origin(ann) is dict:
            if not parts:
                return None
            k = parts.pop(0)
            node = node.get(k) if isinstance(node, Mapping) else None
            ann = get_args(ann)[1]
        models = [m for m in _members(ann) if isinstance(m, type) and issubclass(m, BaseModel)]
        kinds = tuple(PROBLEM_TYPES.values())
        if any(m in kinds for m in models):
            cls = PROBLEM_TYPES.get(node.get("type")) if isinstance(node, Mapping) and isinstance(
                node.get("type"), str) else None
        else:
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
def _spec_dict(spec: MaterialSpec) -> dict[str, Any]:
    return spec.model_dump(exclude_none=True)


def case_to_dict(case: Case) -> dict[str, Any]:
    """The resolved case: SI numbers, every material as its full parameter set.

    Presets named by a state are added to ``materials`` under their name;
    inline materials stay inline, expanded.  The result is a valid case again:
    ``load_case(case_to_dict(c))`` gives the same problem.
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

    prob = case.problem
    if isinstance(prob, RiemannProblem):
        pd = prob.model_dump(exclude={"left", "right"})
        pd["domain"] = list(prob.domain)
        for side in ("left", "right"):
            pd[side] = state_dict(getattr(prob, side))
    elif isinstance(prob, LayersProblem):
        pd = prob.model_dump(exclude={"layers"})
        pd["layers"] = [state_dict(layer) for layer in prob.layers]
    else:
        pd = prob.model_dump()
    out["problem"] = pd
    out["riemann"] = case.riemann.model_dump()
    out["solver"] = case.solver.model_dump(exclude_none=True)
    out["boundaries"] = case.boundaries.model_dump()
    out["output"] = case.output.model_dump()
    return out
