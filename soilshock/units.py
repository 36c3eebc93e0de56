"""Units at the I/O boundary.

Inside soilshock every number is SI (Pa, kg/m^3, m/s, m, s).  Case files and
command-line options may give a quantity as a string with a unit
(``"250 MPa"``, ``"1.36 g/cm^3"``, ``"1 ms"``); a bare number is taken as SI.
This module converts such values once, at load time, and checks their
dimension, so that a density given in MPa is an error and not a wrong run.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from typing import Annotated, Any, get_args

from pydantic import BeforeValidator

#: Name of each physical dimension used by soilshock -> its SI unit.
SI_UNITS: dict[str, str] = {
    "density": "kg/m^3",
    "pressure": "Pa",
    "velocity": "m/s",
    "length": "m",
    "time": "s",
    "dimensionless": "",
    "specific_energy": "J/kg",
}


class UnitError(ValueError):
    """A quantity that cannot be read or has the wrong dimension."""


@lru_cache(maxsize=1)
def _registry():
    import pint  # imported lazily: pint's start-up is slow and a run needs it once

    return pint.UnitRegistry()


def to_si(value: Any, dimension: str) -> float:
    """Convert ``value`` (number or "number unit" string) to SI for ``dimension``.

    Raises :class:`UnitError` with a message that names the value, the unit and
    the dimension that was expected.
    """
    if dimension not in SI_UNITS:
        raise KeyError(f"unknown dimension {dimension!r}")
    example = f"'1 {SI_UNITS[dimension]}'" if SI_UNITS[dimension] else "a plain number such as 0.3"
    if isinstance(value, bool):
        raise UnitError(f"expected a number or a quantity string, got {value!r}")
    if isinstance(value, (int, float)):
        try:
            return float(value)
        except OverflowError:
            raise UnitError(f"the integer {str(value)[:12]}... is too large for a float") from None
    if not isinstance(value, str):
        raise UnitError(f"expected a number or a quantity string such as {example}, "
                        f"got {type(value).__name__} {value!r}")
    text = value.strip().replace("\u2212", "-")  # the typographic minus sign is a minus
    number, unit = _split_quantity(value, text, example)
    plain = float(number.replace("_", ""))
    _check_representable(value, number, plain)
    if not unit:
        return plain
    _check_powers(value, text)
    ureg = _registry()
    try:
        parsed_unit = ureg.parse_units(unit)
        q = ureg.Quantity(text)
    except Exception as exc:  # pint raises several error types for bad strings
        raise UnitError(f"cannot read {value!r} as a quantity ({exc.__class__.__name__}); "
                        f"write a number and a unit, e.g. {example}") from None
    if not isinstance(q, ureg.Quantity) or q.magnitude != plain or q.units != parsed_unit:
        # pint read the text otherwise than as "number unit": refuse rather than guess
        raise UnitError(f"cannot read {value!r} exactly as a number and a unit; write e.g. {example}")
    si = SI_UNITS[dimension]
    target = ureg.Unit(si) if si else ureg.dimensionless
    if q.dimensionality != target.dimensionality:
        raise UnitError(f"{value!r} is not a {dimension} (expected a unit convertible to "
                        f"{si or 'a pure number'}, got dimension {q.dimensionality})")
    try:
        mag = float(q.to(target).magnitude)
    except (OverflowError, ValueError, TypeError) as exc:
        raise UnitError(f"cannot convert {value!r} to {si or 'a number'} ({exc.__class__.__name__})") from None
    if not math.isfinite(mag):
        raise UnitError(f"{value!r} is not a finite quantity")
    # pint's factors carry round-off ("1 g/cm^3" -> 999.9999999999999): keep 15 digits
    mag = float(f"{mag:.15g}")
    _check_representable(value, number, mag, converted=True)
    return mag


#: a number as written: digits (groups joined by '_'), an optional fraction and exponent; ASCII only
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:_[0-9]+)*(?:\.(?:[0-9]+(?:_[0-9]+)*)?)?|\.[0-9]+(?:_[0-9]+)*)"
                     r"(?:[eE][+-]?[0-9]+)?")
#: the smallest normal float: a non-zero quantity below it is not read exactly
TINY = 2.2250738585072014e-308


def _split_quantity(value: str, text: str, example: str) -> tuple[str, str]:
    """``"1.5e3 m/s"`` -> ``("1.5e3", "m/s")``: one number, then (optionally) a unit; anything else refused.

    Refused, because a unit parser would read them as something else: a decimal comma
    (``"1,5 m/s"`` is not 15 m/s), digits split by spaces (``"1 000 m/s"`` is not 0), arithmetic
    (``"2*3 m/s"``), a unit without its number (``"MPa"``).
    """
    m = _NUMBER.match(text)
    if m is None or not re.search(r"[0-9]", m.group(0)):
        raise UnitError(f"cannot read {value!r}: a quantity is a number (ASCII digits, '.' as the decimal "
                        f"point), optionally followed by a unit, e.g. {example}")
    number, rest = m.group(0), text[m.end():]
    unit = rest.strip()
    if unit and (unit[0] in "0123456789.,_+-*/^(" or unit[0] in "eE" and rest[:1] != " " and
                 re.match(r"[eE][+-]?[0-9]", unit)):
        raise UnitError(f"cannot read {value!r} exactly: after the number {number!r} comes {unit!r}; write "
                        f"one number with '.' as the decimal point and no spaces, commas or arithmetic in it, "
                        f"then the unit, e.g. {example}")
    return number, unit


def _check_representable(value: Any, number: str, x: float, converted: bool = False) -> None:
    """Refuse a non-zero quantity that a float cannot hold (``1e-400`` would be read as 0)."""
    nonzero = re.search(r"[1-9]", number.split("e")[0].split("E")[0]) is not None
    if nonzero and abs(x) < TINY:
        what = "in SI units " if converted else ""
        raise UnitError(f"{value!r} is {what}too small to be represented (below {TINY:.3g}; it would be read "
                        f"as {x!r}): write 0 or a larger value")


_POWER = re.compile(r"(\^|\*\*)\s*\(?\s*([-+]?[0-9.eE+-]*)")


def _check_powers(value: str, text: str) -> None:
    """Refuse exponents that would make pint compute for ever ("9^9^9 s")."""
    if re.search(r"(\^|\*\*)[^a-zA-Z]*(\^|\*\*)", text):
        raise UnitError(f"cannot read {value!r}: chained powers are not allowed")
    for m in _POWER.finditer(text):
        try:
            e = float(m.group(2))
        except ValueError:
            continue
        if abs(e) > 12:
            raise UnitError(f"cannot read {value!r}: exponent {m.group(2)} is outside -12..12 "
                            "(write large numbers as 1e400, not 10^400)")


def quantity(dimension: str):
    """A pydantic ``Annotated[float, ...]`` type that accepts numbers or unit strings."""

    def _convert(v: Any) -> Any:
        if isinstance(v, (str, int, float)):  # booleans too: to_si refuses them clearly
            return to_si(v, dimension)
        return v  # let pydantic's float validation report the type error

    _convert.dimension = dimension
    return Annotated[float, BeforeValidator(_convert)]


def quantity_list(dimension: str):
    """A list of quantities of one dimension."""

    def _convert(v: Any) -> Any:
        if isinstance(v, list):
            return [to_si(x, dimension) if isinstance(x, (str, int, float)) else x for x in v]
        return v

    _convert.dimension = dimension
    return Annotated[list[float], BeforeValidator(_convert)]


def dimension_of(field: Any) -> str | None:
    """The dimension of a pydantic field typed by :func:`quantity` or :func:`quantity_list`.

    None if it is not a quantity.  (The converters carry their dimension as ``.dimension``.)
    """
    stack = [field.annotation, *field.metadata]
    while stack:
        a = stack.pop()
        dim = getattr(getattr(a, "func", None), "dimension", None)
        if isinstance(dim, str):
            return dim
        stack += list(getattr(a, "__metadata__", ())) + [x for x in get_args(a) if x is not type(None)]
    return None


Density = quantity("density")
Pressure = quantity("pressure")
Velocity = quantity("velocity")
Length = quantity("length")
Time = quantity("time")
Dimensionless = quantity("dimensionless")
