"""Unloading kinds: the branch below the largest density reached, rho* (schema and packing).

The branch runs through (rho*, p_L(rho*)) with the sound speed C_u(rho*) at its top
(docs/models.md, section 5; kernels: :func:`soilshock.materials.eos.pressure_c2`):

* ``reversible``: p = p_L(rho), no memory (the default);
* ``linear``:     p = p* + C_u^2 (rho - rho*);
* ``murnaghan``:  p = p* + rho* C_u^2/g ((rho/rho*)^g - 1).

The two branches with memory need exactly one source of C_u: ``unloading_sound_speed`` C0,
with C_u(rho*)^2 = C0^2 + c_L(rho*)^2 [R], or the table (``unloading_table_density``,
``unloading_table_speed``), linear in rho* and never below c_L(rho*).

Slots: UNLOAD_KIND, UNLOAD_C0 or the table (TAB_UNLOAD_OFF, TAB_UNLOAD_N: rho*_i, C_u,i),
UNLOAD_GAMMA.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, ClassVar, Literal

import numpy as np
from pydantic import model_validator

from ..units import Dimensionless, Velocity, quantity_list
from . import layout as L
from .kinds import KindSpec, check_table, param

__all__ = ["UnloadingKind", "ReversibleUnloading", "LinearUnloading", "MurnaghanUnloading", "SPECS"]

_C0_SOURCE = "paper, section 3 (sand: C0 = 350 m/s, 'initial velocity of sound for rarefaction'); C_u(rho*) [R]"


class UnloadingKind(KindSpec):
    """Base of the unloading kinds."""

    family: ClassVar[str] = "unloading"
    #: value of the UNLOAD_KIND slot
    CODE: ClassVar[int]

    def pack(self, material, out) -> None:
        out[L.UNLOAD_KIND] = self.CODE


class ReversibleUnloading(UnloadingKind):
    """No memory: unloading follows the loading curve."""

    kind: Literal["reversible"] = "reversible"
    CODE: ClassVar[int] = L.UNLOAD_REVERSIBLE


def _sound_speed() -> Any:
    return param(None, gt=0, description="C0: unloading sound speed at the reference state; "
                 "C_u(rho*)^2 = C0^2 + c_L(rho*)^2 [m/s]", source=_C0_SOURCE)


def _table_density() -> Any:
    return param(None, description="rho* values of the unloading-speed table, increasing [kg/m^3]",
                 source="your measurements (docs/models.md 5)")


def _table_speed() -> Any:
    return param(None, description="C_u(rho*) of the unloading-speed table [m/s]",
                 source="your measurements (docs/models.md 5)")


class _Branch(UnloadingKind):
    """A branch with memory: its checks and packing of the speed source (no fields here, so
    that each kind lists its parameters in its own order)."""

    if TYPE_CHECKING:  # declared by each kind (a field here would fix their order)
        unloading_sound_speed: float | None
        unloading_table_density: list[float] | None
        unloading_table_speed: list[float] | None

    @model_validator(mode="after")
    def _one_speed_source(self):
        d, v = self.unloading_table_density, self.unloading_table_speed
        if d is not None or v is not None:
            if d is None or v is None:
                raise ValueError("unloading_table_density and unloading_table_speed go together")
            check_table("unloading_table_density", "unloading_table_speed", "unloading table", d, v)
            if any(x <= 0 for x in v):
                raise ValueError(f"unloading_table_speed must be positive, got {v}")
        if (d is not None) == (self.unloading_sound_speed is not None):
            raise ValueError("unloading needs exactly one of unloading_sound_speed or "
                             "the pair unloading_table_density/unloading_table_speed")
        return self

    def pack(self, material, out) -> None:
        super().pack(material, out)
        if self.unloading_sound_speed is not None:
            out[L.UNLOAD_C0] = self.unloading_sound_speed
        else:
            out.table(L.TAB_UNLOAD_OFF, L.TAB_UNLOAD_N, self.unloading_table_density, self.unloading_table_speed)

    def check_built(self, material) -> None:
        """A table must be stiffer than loading at and between its knots (801 samples)."""
        from .eos import loading

        if self.unloading_table_density is None:
            return
        d = np.asarray(self.unloading_table_density)
        grid = np.unique(np.concatenate([d, np.linspace(d[0], d[-1], 801)]))
        for rs, cu in zip(grid, np.interp(grid, d, self.unloading_table_speed)):
            cl = math.sqrt(loading(material.params, rs)[1])
            if cu < cl * (1 - 1e-12):
                raise ValueError(f"unloading_table_speed {cu:g} m/s at rho* = {rs:g} kg/m^3 is below the "
                                 f"loading sound speed {cl:g} m/s there: unloading must be stiffer")


class LinearUnloading(_Branch):
    """p = p* + C_u^2 (rho - rho*). Give exactly one source of C_u: `unloading_sound_speed`, or the pair
    `unloading_table_density`, `unloading_table_speed` (never softer than loading: checked)."""

    kind: Literal["linear"] = "linear"
    CODE: ClassVar[int] = L.UNLOAD_LINEAR
    unloading_sound_speed: Velocity | None = _sound_speed()
    unloading_table_density: quantity_list("density") | None = _table_density()
    unloading_table_speed: quantity_list("velocity") | None = _table_speed()


class MurnaghanUnloading(_Branch):
    """p = p* + rho* C_u^2/g ((rho/rho*)^g - 1), c^2 = C_u^2 (rho/rho*)^(g-1). Give exactly one source of C_u: `unloading_sound_speed`, or the pair
    `unloading_table_density`, `unloading_table_speed` (never softer than loading: checked)."""

    kind: Literal["murnaghan"] = "murnaghan"
    CODE: ClassVar[int] = L.UNLOAD_MURNAGHAN
    unloading_sound_speed: Velocity | None = _sound_speed()
    unloading_exponent: Dimensionless = param(
        ..., gt=1, description="g of the Murnaghan unloading branch [-]",
        source="paper, section 3 (sand: gamma_p = 4); the branch [R]")
    unloading_table_density: quantity_list("density") | None = _table_density()
    unloading_table_speed: quantity_list("velocity") | None = _table_speed()

    def pack(self, material, out) -> None:
        super().pack(material, out)
        out[L.UNLOAD_GAMMA] = self.unloading_exponent


#: the unloading kinds (the union of ``MaterialSpec.unloading``); the first is the default
SPECS: tuple[type[UnloadingKind], ...] = (ReversibleUnloading, LinearUnloading, MurnaghanUnloading)
