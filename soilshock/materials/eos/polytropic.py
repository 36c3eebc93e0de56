"""Polytropic isentrope of detonation products: p = p_H (rho/rho0)^gamma, c^2 = gamma p/rho.

The isentrope through the initial state (rho0, p_H).  With an instantaneous (constant-volume)
detonation p_H = (gamma - 1) rho0 Q: 12 GPa for TNT at 1.6 g/cm^3 with gamma = 3 and
Q = 3.75 MJ/kg (paper, section 3; seed-notes).  p -> 0 as rho -> 0: no tension.
docs/models.md, section 4.4.

Slots: P1 = p_H [Pa], P2 = gamma [-].
"""

from __future__ import annotations

from typing import ClassVar, Literal

from ...kernel import unmanaged_inline
from ...units import Dimensionless, Pressure
from .. import layout as L
from ..kinds import EOSKind, param

CODE = 3


class PolytropicEOS(EOSKind):
    """p = p_H (rho/rho0)^gamma."""

    kind: Literal["polytropic"] = "polytropic"
    state_pressure: Pressure = param(
        ..., gt=0, description="p_H: pressure at rho = reference_density of the isentrope p = p_H (rho/rho0)^gamma [Pa]",
        source="paper, section 3 (12 GPa, instantaneous detonation of TNT)")
    gamma: Dimensionless = param(..., gt=1, description="isentrope exponent gamma [-]",
                                 source="seed-notes (gamma = 3 for TNT products)")

    expands_to_vacuum: ClassVar[bool] = True

    def pack(self, material, out) -> None:
        out[L.EOS_KIND] = CODE
        out[L.P1], out[L.P2] = self.state_pressure, self.gamma


Spec = PolytropicEOS

#: a material of this kind (the tests build it and check the kernel against the dispatch)
EXAMPLE = {"reference_density": 1600.0, "eos": "polytropic", "state_pressure": 12e9, "gamma": 3.0}


@unmanaged_inline
def loading(mat, rho):
    pH = mat[L.P1]
    g = mat[L.P2]
    p = pH * (rho / mat[L.RHO0]) ** g
    return p, g * p / rho
