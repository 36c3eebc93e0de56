"""Power-law loading curve: p = K ((rho/rho0)^n - 1) (Murnaghan/Tait form).

Here K is the prefactor: the tangent bulk modulus at rho0 is n K.  docs/models.md, section 4.2.

Slots: P1 = K [Pa], P2 = n [-].
"""

from __future__ import annotations

from typing import Literal

from ...kernel import unmanaged_inline
from ...units import Dimensionless, Pressure
from .. import layout as L
from ..kinds import EOSKind, param

CODE = 1


class PowerEOS(EOSKind):
    """p = K((rho/rho0)^n - 1), c^2 = K n (rho/rho0)^(n-1) / rho0."""

    kind: Literal["power"] = "power"
    bulk_modulus: Pressure = param(
        ..., gt=0, description="K [Pa]: the prefactor of p = K((rho/rho0)^n - 1) (tangent modulus at rho0: n K)",
        source="Murnaghan/Tait form; docs/models.md 4.2")
    exponent: Dimensionless = param(..., gt=0, description="n of the power law [-]",
                                    source="Murnaghan/Tait form; docs/models.md 4.2")

    def pack(self, material, out) -> None:
        out[L.EOS_KIND] = CODE
        out[L.P1] = self.bulk_modulus
        out[L.P2] = self.exponent


Spec = PowerEOS

#: a material of this kind (the tests build it and check the kernel against the dispatch)
EXAMPLE = {"reference_density": 2000.0, "eos": "power", "bulk_modulus": 1.0e9, "exponent": 4.0}


@unmanaged_inline
def loading(mat, rho):
    K = mat[L.P1]
    n = mat[L.P2]
    rho0 = mat[L.RHO0]
    x = rho / rho0
    return K * (x**n - 1.0), K * n * x ** (n - 1.0) / rho0
