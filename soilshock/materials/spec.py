"""The material schema: :class:`MaterialSpec`, its two written forms, presets in case files.

A material is a reference density, an optional tension cut-off and three kinds, one of each
family (:mod:`.kinds`): the loading curve ``eos``, the ``unloading`` branch and the
``strength``.  Each family is a discriminated union of its kinds' schema members (on
``kind``), each member with only its own parameters.  A material may be written

* **nested**, each family a table with its kind and parameters::

      [materials.soil]
      reference_density = "1.76 g/cm^3"
      tension_cutoff = 0
      eos = { kind = "sand", power_modulus = "2.1 GPa", ... }
      unloading = { kind = "murnaghan", unloading_sound_speed = "350 m/s", unloading_exponent = 4 }
      strength = { kind = "grigoryan", shear_modulus = "100 MPa", yield_cohesion = "0.5 MPa", yield_slope = 1.25 }

* or **flat**, as every file, preset and test of soilshock does: the family keys name the
  kinds and the parameters stand beside them (``eos = "sand"``, ``power_modulus = ...``).

A parameter has one name in both forms, and no two families share a name (checked when this
module is imported), so the flat form translates to the nested one without ambiguity; that
is done before validation, and every error names the key as it was written, its value and
what is allowed there.  One material may mix the forms family by family (a family is either
a table or flat).  The resolved form (``model_dump``, ``case_to_dict``) is flat, as it was:
outputs, restarts and their readers are unchanged; ``model_dump(context={"material_form":
"nested"})`` gives the nested one.

For compatibility the flat parameters can also be read from a spec (``spec.shear_modulus``:
the strength's, or None when its kind has none), and a kind compares equal to its name
(``spec.eos == "sand"``).

The second half of the module reads materials of case files: ``preset = NAME`` with
overrides (:func:`expand_preset`), the checks that a case adds (booleans, non-finite
numbers), and the pydantic types :data:`MaterialInput` and :data:`MaterialRef` that
:mod:`soilshock.io.case` uses.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Annotated, Any, NoReturn, Union

from pydantic import (BaseModel, ConfigDict, Field, PlainValidator, ValidationError, model_serializer,
                      model_validator)
from pydantic.fields import FieldInfo
from pydantic_core import InitErrorDetails, PydanticCustomError

from .. import units
from ..units import Density, Pressure
from . import eos as _eos
from . import strength as _strength
from . import unloading as _unloading
from .kinds import EOSKind, KindSpec
from .preset_data import PRESETS, preset_names

__all__ = ["MaterialSpec", "Family", "FAMILIES", "TOP_LEVEL", "PARAMETER_FAMILY", "parameter_field",
           "kind_parameters", "expand_preset", "spec_dict", "MaterialInput", "MaterialRef"]


# --------------------------------------------------------------------------
# the families and their kinds
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Family:
    """One choice a material makes: its kinds (kind name -> schema member) and the default."""

    name: str
    members: dict[str, type[KindSpec]]
    default: str | None  # None: the family must be given

    def union(self) -> Any:
        """The discriminated union of the members (on ``kind``)."""
        types = tuple(self.members.values())
        if len(types) == 1:
            return types[0]
        return Annotated[Union[types], Field(discriminator="kind")]


def _family(name: str, specs: Iterable[type[KindSpec]], default: str | None) -> Family:
    return Family(name, {s.kind_name(): s for s in specs}, default)


#: the families in the order of the flat form (eos, unloading, strength)
FAMILIES: dict[str, Family] = {
    "eos": _family("eos", _eos.SPECS, None),
    "unloading": _family("unloading", _unloading.SPECS, "reversible"),
    "strength": _family("strength", _strength.SPECS, "none"),
}
#: keys of a material that belong to no family
TOP_LEVEL = ("description", "reference_density", "tension_cutoff")


def _parameter_index() -> dict[str, str]:
    """Flat parameter name -> its family; refuses a name two families (or the top level) use."""
    reserved = set(TOP_LEVEL) | set(FAMILIES) | {"preset", "kind"} | set(dir(BaseModel))
    index: dict[str, str] = {}
    for fam in FAMILIES.values():
        for member in fam.members.values():
            for name in member.parameters():
                if name in reserved or index.get(name, fam.name) != fam.name:
                    raise ImportError(
                        f"parameter {name!r} of {fam.name} kind {member.kind_name()!r} is also "
                        f"{'a reserved key' if name in reserved else f'a parameter of the {index[name]}'}: "
                        "a material's flat form needs every parameter name to be unique across families")
                index[name] = fam.name
    return index


#: flat parameter name -> the family it belongs to
PARAMETER_FAMILY: dict[str, str] = _parameter_index()


def kind_parameters(family: str, kind: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(required, optional) parameter names of one kind."""
    member = FAMILIES[family].members[kind]
    req = member.required()
    return req, tuple(n for n in member.parameters() if n not in req)


def _kinds_taking(name: str) -> list[str]:
    fam = FAMILIES[PARAMETER_FAMILY[name]]
    return [k for k, m in fam.members.items() if name in m.model_fields]


def parameter_field(name: str) -> FieldInfo:
    """The field of a flat parameter or top-level key (its type gives the unit)."""
    if name in MaterialSpec.model_fields:
        return MaterialSpec.model_fields[name]
    fam = FAMILIES[PARAMETER_FAMILY[name]]
    return fam.members[_kinds_taking(name)[0]].model_fields[name]


# --------------------------------------------------------------------------
# the schema
# --------------------------------------------------------------------------
class MaterialSpec(BaseModel):
    """Parameters of one material (SI; strings with units are converted).

    Accepts the nested and the flat form (module docstring); serialises to the flat one.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    description: str = Field("", description="free text: what the material is, where its data come from")
    reference_density: Density = Field(..., gt=0, description="initial/reference density rho0 [kg/m^3]")
    eos: FAMILIES["eos"].union() = Field(..., description="loading curve p_L(rho)")
    unloading: FAMILIES["unloading"].union() = Field(
        _unloading.ReversibleUnloading(), description="unloading branch below the largest density reached")
    tension_cutoff: Pressure | None = Field(
        None, description="lowest pressure (no tension beyond it; soils: 0) [Pa]; absent: none")
    strength: FAMILIES["strength"].union() = Field(_strength.NoStrength(), description="shear strength model")

    # ---- reading either form ------------------------------------------------
    @model_validator(mode="wrap")
    @classmethod
    def _either_form(cls, data: Any, handler: Any, info: Any) -> Any:
        if not isinstance(data, Mapping):
            return handler(data)  # an instance, or a type error pydantic reports
        in_case = bool(info.context and info.context.get("case"))
        grouped, forms, errors = _group(data, in_case)
        try:
            spec = handler(grouped)
        except ValidationError as exc:
            errors += _relocate(exc, forms)
            spec = None
        if errors:
            raise ValidationError.from_exception_data(cls.__name__, errors)
        for member in spec.members():
            member.check(spec)  # a ValueError is reported at the material (pydantic)
        return spec

    # ---- writing the flat form ------------------------------------------------
    @model_serializer(mode="wrap")
    def _flat(self, handler: Any, info: Any) -> Any:
        data = handler(self)
        if not isinstance(data, dict) or (info.context and info.context.get("material_form") == "nested"):
            return data
        out: dict[str, Any] = {}
        for key, value in data.items():
            if key in FAMILIES and isinstance(value, dict):
                out[key] = value["kind"]
                out.update((k, v) for k, v in value.items() if k != "kind")
            else:
                out[key] = value
        return out

    # ---- helpers ----------------------------------------------------------------
    def members(self) -> tuple[EOSKind, KindSpec, KindSpec]:
        """The chosen kinds: (eos, unloading, strength)."""
        return self.eos, self.unloading, self.strength

    def resolved_shear_modulus(self) -> float | None:
        """mu: the strength's ``shear_modulus``, or the one the EOS implies (E and nu), else None."""
        mu = getattr(self.strength, "shear_modulus", None)
        return mu if mu is not None else self.eos.implied_shear_modulus()


def _flat_parameter(name: str, family: str) -> property:
    def get(self: MaterialSpec) -> Any:
        return getattr(getattr(self, family), name, None)

    return property(get, doc=f"The {family}'s {name!r}; None when the chosen kind has none (flat form).")


# the flat parameters, read-only (spec.shear_modulus): one property per name of PARAMETER_FAMILY
for _name, _fam in PARAMETER_FAMILY.items():
    setattr(MaterialSpec, _name, _flat_parameter(_name, _fam))
del _name, _fam


def spec_dict(spec: MaterialSpec) -> dict[str, Any]:
    """The resolved (flat, SI) parameters of a material, as a case embeds them."""
    return spec.model_dump(exclude_none=True)


# --------------------------------------------------------------------------
# flat -> nested, and errors as the user wrote them
# --------------------------------------------------------------------------
_MISSING: Any = object()


def _error(loc: tuple, message: str, value: Any, kind: str) -> InitErrorDetails:
    return InitErrorDetails(type=PydanticCustomError(kind, "{message}", {"message": message}),
                            loc=loc, input=value)


def _did_you_mean(word: Any, choices: Iterable[str]) -> str:
    if not isinstance(word, str):
        return ""
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _classify(data: Mapping) -> tuple[dict, dict, dict[str, dict], dict]:
    """Split a raw material: top-level keys, family values as given, flat parameters by
    family, unknown keys (no validation)."""
    top: dict = {}
    fams: dict = {}
    flat: dict[str, dict] = {f: {} for f in FAMILIES}
    unknown: dict = {}
    for key, value in data.items():
        if key in TOP_LEVEL:
            top[key] = value
        elif key in FAMILIES:
            fams[key] = value
        elif key in PARAMETER_FAMILY:
            flat[PARAMETER_FAMILY[key]][key] = value
        else:
            unknown[key] = value
    return top, fams, flat, unknown


def _not_a_parameter(name: str, family: str, kind: str) -> str:
    member = FAMILIES[family].members[kind]
    owners = _kinds_taking(name) if name in PARAMETER_FAMILY else []
    owner = (f" (it is one of {family} kind{'s' if len(owners) > 1 else ''} "
             f"{', '.join(repr(k) for k in owners)})") if owners else ""
    takes = ", ".join(member.parameters()) or "no parameters"
    return (f"not a parameter of {family} kind {kind!r}{owner}{_did_you_mean(name, member.parameters())}; "
            f"it takes: {takes}")


def _group(data: Mapping, in_case: bool) -> tuple[dict, dict[str, str], list[InitErrorDetails]]:
    """The nested dict that pydantic validates, the form of each family ('flat', 'table',
    'model'), and the errors found on the way (located as written)."""
    top, fams, flat, unknown = _classify(data)
    grouped: dict[str, Any] = dict(top)
    forms: dict[str, str] = {}
    errors: list[InitErrorDetails] = []
    allowed = (["preset"] if in_case else []) + list(TOP_LEVEL) + list(FAMILIES)
    for name, family in FAMILIES.items():
        value = fams.get(name, _MISSING)
        params = {k: v for k, v in flat[name].items() if v is not None}  # None: absent (Python API)
        if isinstance(value, (Mapping, KindSpec)):
            forms[name] = "table" if isinstance(value, Mapping) else "model"
            for k, v in params.items():
                errors.append(_error((k,), f"a parameter of the {name}, which is given as a table here: "
                                     f"write it inside {name} = {{ kind = ..., {k} = ... }}", v,
                                     "misplaced_parameter"))
            if isinstance(value, KindSpec):
                grouped[name] = value
                continue
            member = {k: v for k, v in value.items() if v is not None}
            kind = member.get("kind")
            if isinstance(kind, str) and kind in family.members:
                fields = family.members[kind].model_fields
                for k in [k for k in member if k not in fields]:
                    errors.append(_error((name, k), _not_a_parameter(k, name, kind), member.pop(k),
                                         "not_a_parameter"))
            grouped[name] = member
            continue
        forms[name] = "flat"
        if value is _MISSING:
            if family.default is None or not params:
                continue  # the default kind (or, for eos, pydantic's "missing")
            value = family.default
        if not isinstance(value, str):
            grouped[name] = value  # pydantic says what is wrong with it
            continue
        member = {"kind": value}
        if value in family.members:
            fields = family.members[value].model_fields
            allowed += [k for k in fields if k != "kind"]
            for k, v in params.items():
                if k in fields:
                    member[k] = v
                else:
                    errors.append(_error((k,), _not_a_parameter(k, name, value), v, "not_a_parameter"))
        else:
            member.update(params)  # an unknown kind is the error to report, not its parameters
        grouped[name] = member
    for key, value in unknown.items():
        errors.append(_error((key,), "unknown key" + _did_you_mean(key, allowed + list(PARAMETER_FAMILY))
                             + f"; allowed here: {', '.join(allowed)}", value, "unknown_key"))
    return grouped, forms, errors


def _a(word: str) -> str:
    return ("an " if word[0] in "aeiou" else "a ") + word


def _relocate(exc: ValidationError, forms: dict[str, str]) -> list[InitErrorDetails]:
    """pydantic's errors of the nested dict, located and worded for the form the user wrote:
    ``("eos", "sand", "power_modulus")`` is ``power_modulus`` in the flat form and
    ``eos.power_modulus`` in the nested one; a union's tag errors name the kinds."""
    out: list[InitErrorDetails] = []
    missing: dict[tuple[str, str], list[str]] = {}
    for e in exc.errors(include_url=False):
        loc, kind, msg, value = tuple(e["loc"]), e["type"], e["msg"], e.get("input")
        if loc and loc[0] in FAMILIES:
            fam = loc[0]
            kinds = ", ".join(FAMILIES[fam].members)
            if len(loc) == 1:
                if kind == "union_tag_invalid":
                    tag = value.get("kind") if isinstance(value, Mapping) else value
                    msg, value = (f"unknown {fam} kind{_did_you_mean(tag, FAMILIES[fam].members)}; "
                                  f"{fam} kinds: {kinds}"), tag
                elif kind == "union_tag_not_found":
                    msg = f"{_a(fam)} table needs kind = one of {kinds}"
                elif kind != "missing":
                    msg = f"expected {_a(fam)} kind (one of {kinds}) or a table {{ kind = ..., ... }}"
            else:
                tag, rest = loc[1], loc[2:]
                flat = forms.get(fam) == "flat"
                if flat and kind == "missing" and len(rest) == 1:
                    missing.setdefault((fam, tag), []).append(rest[0])
                    continue
                loc = rest if flat else (fam,) + rest
        out.append(_error(loc, msg, value, kind))
    for (fam, tag), names in missing.items():
        out.append(_error((), f"{fam} = {tag!r} needs {', '.join(names)}", tag, "missing_parameter"))
    return out


# --------------------------------------------------------------------------
# case files: presets with overrides, the checks a case adds, the field types
# --------------------------------------------------------------------------
def _kind_of(value: Any) -> Any:
    if isinstance(value, str):
        return value
    if isinstance(value, KindSpec):
        return value.kind
    if isinstance(value, Mapping):
        return value.get("kind", _MISSING)
    return _MISSING


def expand_preset(name: str, overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Parameters of preset ``name`` with ``overrides`` (raw values, either form) applied.

    Rules that keep overrides useful (TOML cannot delete a key):

    * overriding a kind (``eos``, ``unloading`` or ``strength``, flat or as a table's
      ``kind``) drops the preset's parameters that the new kind does not take;
    * a family given as a table without ``kind`` keeps the preset's kind, and the preset's
      parameters of that family go into the table (the table's own values win);
    * the EOS kind may add rules of its own (:meth:`~.kinds.EOSKind.preset_override`); the
      linear curve's: giving ``bulk_modulus`` or ``shear_modulus`` for a preset described by
      ``youngs_modulus`` and ``poisson_ratio`` converts the pair to K and mu first, and giving
      either of the pair drops the preset's K and mu.

    Parameters given explicitly are never dropped: a wrong one is reported.  Each family
    comes back in the form the override used (flat when it did not touch the family).
    """
    b_top, b_fams, b_flat, _ = _classify(PRESETS[name])
    o_top, o_fams, o_flat, o_unknown = _classify(dict(overrides))
    given = {k for f in o_flat.values() for k in f}
    for v in o_fams.values():
        if isinstance(v, Mapping):
            given |= {k for k in v if k != "kind"}
    params = {k: v for f in b_flat.values() for k, v in f.items()}
    kinds: dict[str, Any] = {}
    for fam, family in FAMILIES.items():
        base_kind = b_fams.get(fam, family.default)
        new_kind = _kind_of(o_fams.get(fam, _MISSING))
        kinds[fam] = base_kind if new_kind is _MISSING else new_kind
        if new_kind is not _MISSING and new_kind != base_kind and new_kind in family.members:
            taken = set(family.members[new_kind].parameters())
            params = {k: v for k, v in params.items() if PARAMETER_FAMILY[k] != fam or k in taken}
    eos_member = FAMILIES["eos"].members.get(kinds["eos"]) if isinstance(kinds["eos"], str) else None
    if eos_member is not None:
        params = eos_member.preset_override(params, given)
    out: dict[str, Any] = {**b_top, **o_top}
    for fam in FAMILIES:
        own = {k: v for k, v in params.items() if PARAMETER_FAMILY.get(k) == fam}
        over = o_fams.get(fam, _MISSING)
        if isinstance(over, Mapping):
            out[fam] = {"kind": kinds[fam], **own, **over}
        elif isinstance(over, KindSpec):
            out[fam] = over  # a built member stands for the whole family
        else:
            if over is not _MISSING or fam in b_fams:
                out[fam] = kinds[fam]
            out.update(own)
            out.update(o_flat[fam])
    out.update(o_unknown)
    return out


def _dimensions() -> dict[str, str]:
    """Key (flat parameter or top-level) -> its dimension, for the quantities."""
    out = {n: d for n, f in MaterialSpec.model_fields.items() if (d := units.dimension_of(f)) is not None}
    for name in PARAMETER_FAMILY:
        if (d := units.dimension_of(parameter_field(name))) is not None:
            out[name] = d
    return out


_MATERIAL_DIMENSIONS = _dimensions()


def _short(value: Any, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def _raise(errors: list[InitErrorDetails]) -> NoReturn:
    raise ValidationError.from_exception_data("material", errors)


def _precheck_material(data: Mapping[str, Any]) -> list[InitErrorDetails]:
    """What the quantity types would let through or crash on: booleans taken as numbers,
    non-finite numbers (a case file must not carry them), and unit conversions failing with
    other errors than UnitError (those escape pydantic).  Ordinary unit errors are left to
    MaterialSpec.  Looks at flat keys and inside family tables."""
    errors = []
    entries = []
    for k, v in data.items():
        if k in FAMILIES and isinstance(v, Mapping):
            entries += [((k, kk), kk, vv) for kk, vv in v.items()]
        else:
            entries.append(((k,), k, v))
    for loc0, key, v in entries:
        dim = _MATERIAL_DIMENSIONS.get(key)
        if dim is None:
            continue
        items = list(enumerate(v)) if isinstance(v, list) else [(None, v)]
        for i, x in items:
            loc = loc0 if i is None else loc0 + (i,)
            if isinstance(x, bool):
                errors.append(_error(loc, "expected a number or a quantity string, not a boolean", x, "bool_value"))
            elif isinstance(x, float) and not math.isfinite(x):
                errors.append(_error(loc, "must be a finite number", x, "finite_number"))
            elif isinstance(x, (str, int, float)):
                try:
                    units.to_si(x, dim)
                except units.UnitError:
                    pass
                except Exception as exc:
                    errors.append(_error(loc, f"cannot read {_short(x, 40)} as a {dim} ({type(exc).__name__}: "
                                         f"{exc})", x, "unit_error"))
    return errors


def _without(data: Mapping[str, Any], locs: Iterable[tuple]) -> dict[str, Any]:
    """``data`` without the keys at ``locs`` (flat keys, or keys inside a family table)."""
    out = dict(data)
    for loc in locs:
        if len(loc) > 1 and loc[0] in FAMILIES and isinstance(out.get(loc[0]), Mapping):
            out[loc[0]] = {k: v for k, v in out[loc[0]].items() if k != loc[1]}
        else:
            out.pop(loc[0], None)
    return out


_CASE = {"case": True}


def _field_error(e: Mapping[str, Any]) -> bool:
    """An error of one key, not one that the keys removed by the precheck could cause (a missing
    parameter, a check of the whole material or of a whole family table)."""
    loc = tuple(e["loc"])
    if not loc or e["type"] in ("missing", "missing_parameter"):
        return False
    return not (len(loc) == 1 and loc[0] in FAMILIES and e["type"] == "value_error")


def _validate_material(value: Any) -> MaterialSpec:
    """A material table of a case: ``preset = NAME`` plus overrides, or a full MaterialSpec."""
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
            _raise([_error(("preset",), f"unknown material preset; presets: {', '.join(preset_names())}"
                           + _did_you_mean(name, PRESETS), name, "unknown_preset")])
        data = expand_preset(name, data)
    bad = _precheck_material(data)
    if bad:  # validate the rest too, so that every problem is reported at once
        rest = _without(data, [e["loc"] for e in bad])
        try:
            MaterialSpec.model_validate(rest, context=_CASE)
        except ValidationError as exc:
            bad += [_error(tuple(e["loc"]), e["msg"].removeprefix("Value error, "), e.get("input"), e["type"])
                    for e in exc.errors(include_url=False) if _field_error(e)]
        except Exception:
            pass
        _raise(bad)
    try:
        return MaterialSpec.model_validate(data, context=_CASE)
    except ValidationError:
        raise
    except Exception as exc:  # a cross-field check that tripped on an odd value
        raise PydanticCustomError("material_invalid", "{message}",
                                  {"message": f"invalid material ({type(exc).__name__}: {exc})"}) from None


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


#: a material table of a case file (``[materials.NAME]``)
MaterialInput = Annotated[MaterialSpec, PlainValidator(_validate_material)]
#: where a state names its material: a name, or an inline material table
MaterialRef = Annotated[Union[str, MaterialSpec], PlainValidator(_validate_material_ref)]
