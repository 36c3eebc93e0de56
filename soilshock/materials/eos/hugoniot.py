"""Shock-adiabat loading curve D = A + B u from rest (rho0, p = 0).

With eps = 1 - rho0/rho the Rankine-Hugoniot relations rho0 D = rho (D - u), p = rho0 D u give
u = D eps, D = A/(1 - B eps) and p = rho0 A^2 eps / (1 - B eps)^2.  For B > 1 the pressure
goes to infinity at the limit density rho0/(1 - 1/B) (slot RHO_MAX).  In tension (eps < 0) the
curve is continued by its tangent at rho0.  docs/models.md, section 4.3.

Slots: P1 = A [m/s], P2 = B [-]; RHO_MAX.
"""

from __future__ import annotations

from typing import Literal

from ...kernel import unmanaged, unmanaged_inline
from ...units import Dimensionless, Velocity
from .. import layout as L
from ..kinds import EOSKind, param

CODE = 2


def limit_density(rho0: float, slope: float) -> float | None:
    """rho0/(1 - 1/B), where p of the adiabat goes to infinity; None for B <= 1 (no limit)."""
    return rho0 / (1 - 1 / slope) if slope > 1 else None


class HugoniotEOS(EOSKind):
    """The shock adiabat p = rho0 A^2 eps/(1 - B eps)^2 (tangent continuation in tension)."""

    kind: Literal["hugoniot"] = "hugoniot"
    hugoniot_c0: Velocity = param(..., gt=0, description="A of the shock adiabat D = A + B u [m/s]",
                                  source="Rankine-Hugoniot; paper, section 3 (sand: A = 500 m/s)")
    hugoniot_slope: Dimensionless = param(..., gt=0, description="B of the shock adiabat D = A + B u [-]",
                                          source="Rankine-Hugoniot; paper, section 3 (sand: B = 2.41)")

    def pack(self, material, out) -> None:
        out[L.EOS_KIND] = CODE
        out[L.P1], out[L.P2] = self.hugoniot_c0, self.hugoniot_slope
        rho_max = limit_density(material.reference_density, self.hugoniot_slope)
        if rho_max is not None:
            out[L.RHO_MAX] = rho_max


Spec = HugoniotEOS

#: a material of this kind (the tests build it and check the kernel against the dispatch)
EXAMPLE = {"reference_density": 2700.0, "eos": "hugoniot", "hugoniot_c0": 5350.0, "hugoniot_slope": 1.34}


@unmanaged
def shock_adiabat(rho0, A, B, rho):
    """p and dp/drho on the shock adiabat D = A + B u (from rho0, p0 = 0).

    With eps = 1 - rho0/rho the Rankine-Hugoniot relations give
    p = rho0 A^2 eps / (1 - B eps)^2.
    """
    eps = 1.0 - rho0 / rho
    if eps < 0.0:
        # in tension the adiabat has no meaning and the formula turns back
        # (a minimum at eps = -1/B): continue it by its tangent at rho0
        K = rho0 * A * A
        return K * eps, K * rho0 / (rho * rho)
    lim = (1.0 - 1e-9) / B if B > 0.0 else 1e300
    if eps > lim:
        eps = lim
    d = 1.0 - B * eps
    p = rho0 * A * A * eps / (d * d)
    dp_deps = rho0 * A * A * (1.0 + B * eps) / (d * d * d)
    return p, dp_deps * rho0 / (rho * rho)


@unmanaged_inline
def loading(mat, rho):
    return shock_adiabat(mat[L.RHO0], mat[L.P1], mat[L.P2], rho)
