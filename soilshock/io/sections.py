"""The building blocks of case-file sections, shared by :mod:`soilshock.io.case` and the problem types.

A problem type (a module of :mod:`soilshock.problems`, see
``docs/architecture.md``) declares its ``[problem]`` table with these:
:class:`Section` (unknown keys are errors, no inf/nan, immutable), the
quantity types (:data:`Density`, :data:`Pressure`, :data:`Velocity`,
:data:`Length`, :data:`Time`: a bare number is SI, a string carries a unit),
:data:`MaterialRef` (a material by name or inline), :class:`StateSpec` (a
uniform material state) and its check against the material
(:func:`check_state`), and the error helpers :func:`err` and
:func:`raise_errors` that report a problem at a field path.

Both :mod:`soilshock.io.case` (which assembles the :class:`~soilshock.io.case.Case`
from the registry of problem types) and the problem modules import this
module, and it imports neither: the dependency runs one way::

    io.sections  <-  problems.<type>  <-  problems.registry  <-  io.case  <-  run

The block from ``_FiniteMaterialSpec`` to ``MaterialRef`` (the validation of
material tables) is kept here as it was in ``io/case.py``, in one piece.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable, Mapping
from typing import Annotated, Any, NoReturn, Union, get_args

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, PlainValidator, Strict, ValidationError, \
    model_validator
from pydantic.fields import FieldInfo
from pydantic_core import InitErrorDetails, PydanticCustomError

from .. import units
from ..materials.model import (ALWAYS, EOS_PARAMETERS, STRENGTH_PARAMETERS, UNLOADING_PARAMETERS,
                               Material, MaterialSpec)
from ..materials.presets import PRESETS, preset_names

__all__ = ["NO_VALUE", "Section", "StateSpec", "Density", "Pressure", "Velocity", "Length", "Time", "MaterialRef",
           "MaterialInput", "expand_preset", "field_dimension", "format_path", "err", "raise_errors",
           "check_state", "side_state_of", "range_errors", "did_you_mean", "YIELD_RTOL"]

#: Relative tolerance of the yield check of an initial state (round-off of unit conversion).
YIELD_RTOL = 1e-9


# --------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------
class _NoValue:
    def __repr__(self) -> str:
        return "<no value>"


NO_VALUE: Any = _NoValue()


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


def _did_you_mean(word: Any, choices: Iterable[str]) -> str:
    if not isinstance(word, str):
        return ""
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


#: the public names of the error helpers, for the problem modules
err = _err
raise_errors = _raise
did_you_mean = _did_you_mean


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


def range_errors(model, names) -> list[InitErrorDetails]:
    """An error for each (start, end) field of ``model`` whose end does not exceed its start."""
    errors = []
    for name in names:
        a, b = getattr(model, name)
        if not b > a:
            errors.append(_err((name,), "the end must exceed the start", [a, b]))
    return errors


def side_state_of(st, mat: Material):
    """``(SideState, Material)`` of a state spec (a side, a layer, a region) in material ``mat`` (SI)."""
    from ..riemann.solution import SideState

    kw = dict(u=st.velocity, v=st.tangential_velocity, tau=st.shear_stress, rho_star=st.max_density)
    if st.stress is not None:
        return SideState.from_stress(mat, st.density, st.stress, **kw), mat
    return SideState(rho=st.density, s=st.deviator or 0.0, **kw), mat


def check_state(st: StateSpec, mat: Material, loc: tuple) -> list[InitErrorDetails]:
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

