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

The validation of material tables (``MaterialInput``, ``MaterialRef``,
``expand_preset``) is :mod:`soilshock.materials.spec`'s; it is re-exported here
for the problem modules.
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
from ..materials.model import Material
from ..materials.spec import MaterialInput, MaterialRef, expand_preset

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


# materials: MaterialInput, MaterialRef and expand_preset are soilshock/materials/spec.py's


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
    # sqrt(3/2 S:S), S_yy = S_zz = -s/2, S_xy = tau (hypot: no overflow for extreme materials)
    intensity = math.hypot(1.5 * s, math.sqrt(3.0) * tau)
    if not (math.isfinite(s) and math.isfinite(intensity)):
        return [_err(loc + ("density",), f"material {mat.name!r} gives p = {p!r} here: the deviator s = {s!r} "
                     "cannot be evaluated (are its moduli within reason?)", st.density)]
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

