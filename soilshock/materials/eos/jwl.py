"""JWL isentrope of detonation products through their initial state.

p(V) = A e^(-R1 V) + B e^(-R2 V) + C V^-(omega+1), V = rho0/rho, with the tabulated constants
A, B, R1, R2, omega of the explosive and C fixed by p(V = 1) = p_H (state_pressure):
C = p_H - A e^-R1 - B e^-R2 (must be positive).  c^2 = -dp/dV V/rho.  Like the polytropic
isentrope, p -> 0 as rho -> 0.  docs/models.md, section 4.7.

Slots: P1 = A [Pa], P2 = B [Pa], P3 = R1, P4 = R2, P5 = omega [-], P6 = C [Pa].
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal

from ...kernel import unmanaged_inline
from ...units import Dimensionless, Pressure
from .. import layout as L
from ..kinds import EOSKind, param

CODE = 6

_HANDBOOK = "Dobratz & Crawford, LLNL Explosives Handbook (1985)"


class JWLEOS(EOSKind):
    """The JWL isentrope through (rho0, p_H)."""

    kind: Literal["jwl"] = "jwl"
    state_pressure: Pressure = param(
        ..., gt=0, description="p_H: pressure at rho = reference_density; fixes C of the isentrope [Pa]",
        source="paper, section 3 (12 GPa)")
    jwl_a: Pressure = param(..., gt=0, description="A of the JWL isentrope [Pa]", source=_HANDBOOK)
    jwl_b: Pressure = param(..., ge=0, description="B of the JWL isentrope [Pa]", source=_HANDBOOK)
    jwl_r1: Dimensionless = param(..., gt=0, description="R1 of the JWL isentrope [-]", source=_HANDBOOK)
    jwl_r2: Dimensionless = param(..., gt=0, description="R2 of the JWL isentrope [-]", source=_HANDBOOK)
    jwl_omega: Dimensionless = param(..., gt=0, description="omega (Grueneisen) of the JWL isentrope [-]",
                                     source=_HANDBOOK)

    expands_to_vacuum: ClassVar[bool] = True

    def pack(self, material, out) -> None:
        # the isentrope of the JWL family through (rho0, p_H): C from p(V = 1) = p_H
        a, b, r1, r2, w = self.jwl_a, self.jwl_b, self.jwl_r1, self.jwl_r2, self.jwl_omega
        c = self.state_pressure - a * math.exp(-r1) - b * math.exp(-r2)
        if c <= 0:
            raise ValueError(f"state_pressure {self.state_pressure:g} Pa is below A e^-R1 + B e^-R2 = "
                             f"{self.state_pressure - c:g} Pa: no JWL isentrope of positive C passes through it")
        out[L.EOS_KIND] = CODE
        out[L.P1], out[L.P2], out[L.P3], out[L.P4], out[L.P5], out[L.P6] = a, b, r1, r2, w, c


Spec = JWLEOS

#: a material of this kind (the tests build it and check the kernel against the dispatch)
EXAMPLE = {"reference_density": 1600.0, "eos": "jwl", "state_pressure": 12e9, "jwl_a": 371.2e9, "jwl_b": 3.231e9,
           "jwl_r1": 4.15, "jwl_r2": 0.95, "jwl_omega": 0.30}


@unmanaged_inline
def loading(mat, rho):
    """p = A e^(-R1 V) + B e^(-R2 V) + C V^-(omega+1), V = rho0/rho, and c^2 = -dp/dV V/rho."""
    A = mat[L.P1]
    B = mat[L.P2]
    R1 = mat[L.P3]
    R2 = mat[L.P4]
    w1 = mat[L.P5] + 1.0
    C = mat[L.P6]
    V = mat[L.RHO0] / rho
    e1 = A * math.exp(-R1 * V)
    e2 = B * math.exp(-R2 * V)
    e3 = C * V ** (-w1)
    dp_dV = -R1 * e1 - R2 * e2 - w1 * e3 / V
    return e1 + e2 + e3, -dp_dV * V / rho
