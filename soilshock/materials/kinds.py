"""What every material kind declares: its schema member and how it packs into the vector.

A material is three choices, each a *family* of kinds:

========== ============================================ =====================================
family     kinds                                        where
========== ============================================ =====================================
eos        linear, power, hugoniot, polytropic, table,  one module each in ``materials/eos/``
           sand, jwl (the loading curve)
unloading  reversible, linear, murnaghan                ``materials/unloading.py``
strength   none, elastic, mises, grigoryan              ``materials/strength.py``
========== ============================================ =====================================

Each kind is a pydantic model (a member of its family's discriminated union in
:class:`~soilshock.materials.spec.MaterialSpec`) with ``kind: Literal[...]`` and only its own
parameters.  It packs itself into the kernel parameter vector (:class:`Packer`, slots of
:mod:`~soilshock.materials.layout`) and may check what needs the other families or the built
curves.  The base classes here give the hooks and their defaults; a kind overrides what it
needs.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from . import layout as L

if TYPE_CHECKING:  # (imports for annotations only: spec and model import this module)
    from .model import Material
    from .spec import MaterialSpec

__all__ = ["KindSpec", "EOSKind", "Packer", "param", "check_table"]


def param(default: Any = ..., *, description: str, source: str = "", **constraints: Any) -> Any:
    """A parameter of a kind: ``Field`` with its description and its source.

    ``source`` says where the parameter (or the formula that uses it) comes from: an equation
    or section of the paper, a reference, or **[R]** for a reconstruction (docs/models.md).
    The unit is the parameter's type (:mod:`soilshock.units`); both appear in
    docs/case-files.md.
    """
    extra = {"source": source} if source else None
    return Field(default, description=description, json_schema_extra=extra, **constraints)


def check_table(density_name: str, values_name: str, what: str, density, values) -> None:
    """The common checks of a (density, value) table: same length, >= 2 points, densities
    positive and strictly increasing.  Raises ValueError naming the fields."""
    if len(density) != len(values):
        raise ValueError(f"{density_name} has {len(density)} values but {values_name} has {len(values)}")
    if len(density) < 2:
        raise ValueError(f"the {what} needs at least 2 points, got {len(density)}")
    if any(x <= 0 for x in density):
        raise ValueError(f"{density_name} must be positive, got {density}")
    if any(b <= a for a, b in zip(density, density[1:])):
        raise ValueError(f"{density_name} must increase strictly, got {density}")


class Packer:
    """The parameter vector of one material while it is being built.

    Kinds write their header slots (``packer[L.P1] = K``) and append tables
    (:meth:`table`); :meth:`vector` gives the C-contiguous float64 array the kernels read.
    """

    def __init__(self) -> None:
        self.head = np.zeros(L.HEADER)
        self._tables: list[float] = []

    def __setitem__(self, slot: int, value: float) -> None:
        self.head[slot] = value

    def __getitem__(self, slot: int) -> float:
        return float(self.head[slot])

    def table(self, offset_slot: int, count_slot: int, *columns) -> None:
        """Append a table of equally long ``columns``; its offset and length go to the two slots."""
        n = len(columns[0])
        if any(len(c) != n for c in columns):
            raise ValueError("the columns of a table must have the same length")
        self.head[offset_slot] = L.HEADER + len(self._tables)
        self.head[count_slot] = n
        for c in columns:
            self._tables += [float(x) for x in c]

    def vector(self) -> np.ndarray:
        return np.ascontiguousarray(np.concatenate([self.head, np.asarray(self._tables, dtype=float)]))


class KindSpec(BaseModel):
    """Base of the schema member of one kind: ``kind`` plus its own parameters.

    A kind compares equal to its name, so ``spec.eos == "sand"`` reads as before the
    members existed (the flat form of a material names kinds by strings).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    #: "eos", "unloading" or "strength"
    family: ClassVar[str] = ""

    kind: str

    # ---- what the kind is ---------------------------------------------------
    @classmethod
    def kind_name(cls) -> str:
        """The value of ``kind`` (the one string of its ``Literal``)."""
        (name,) = get_args(cls.model_fields["kind"].annotation)
        return name

    @classmethod
    def parameters(cls) -> tuple[str, ...]:
        """Names of the kind's own parameters, in the order of the schema."""
        return tuple(n for n in cls.model_fields if n != "kind")

    @classmethod
    def required(cls) -> tuple[str, ...]:
        return tuple(n for n in cls.parameters() if cls.model_fields[n].is_required())

    # ---- hooks ----------------------------------------------------------------
    def pack(self, material: MaterialSpec, out: Packer) -> None:
        """Write the kind's code and parameters into the vector (slots of ``layout``)."""
        raise NotImplementedError(f"{self.family} kind {self.kind!r} does not pack itself")

    def check(self, material: MaterialSpec) -> None:
        """Checks that need the other parts of the material; raise ValueError naming the fields."""

    def check_built(self, material: Material) -> None:
        """Checks that need the assembled curves (after packing); raise ValueError."""

    # ---- equality with the kind's name --------------------------------------
    def __eq__(self, other: object) -> bool:
        if isinstance(other, str):
            return other == self.kind
        return super().__eq__(other)

    def __hash__(self) -> int:
        return hash((type(self), tuple(_hashable(v) for v in self.__dict__.values())))


def _hashable(v: Any) -> Any:
    return tuple(v) if isinstance(v, list) else v


class EOSKind(KindSpec):
    """Base of a loading curve p_L(rho) (one module per kind in ``materials/eos/``)."""

    family: ClassVar[str] = "eos"

    #: a products isentrope: p -> 0 as rho -> 0, drawn from 5 % of rho0 (material_report)
    expands_to_vacuum: ClassVar[bool] = False

    #: parameters of this kind from which a shear modulus follows (linear: E and nu);
    #: named in the message when a strength kind lacks its shear_modulus
    shear_modulus_from: ClassVar[tuple[str, ...]] = ()

    def implied_shear_modulus(self) -> float | None:
        """A shear modulus that this curve's parameters fix (linear: E/(2(1+nu))), else None."""
        return None

    def loading_nodes(self) -> list[float]:
        """Densities where the curve is only C1 (joints, knots): nodes for the exact solver."""
        return []

    @classmethod
    def preset_override(cls, base: dict[str, Any], given: set[str]) -> dict[str, Any]:
        """Rules of a preset override that concern this curve's parameters (``expand_preset``).

        ``base`` is the preset's parameters (flat names) after kinds changed by the
        override have dropped theirs, ``given`` the names the override sets.  Returns the
        base to which the override is applied.
        """
        return base

