"""Shear strength: shear modulus and yield limit Y(p) (Mises intensity).

The deviator obeys (1.2), dS/dt + lambda S = 2 mu e (Prandtl-Reuss with the
Jaumann rate); plastic flow keeps sqrt(3/2 S:S) <= Y(p).  In uniaxial strain
(the face frame of the decay problem, S_yy = S_zz = -S_xx/2) the limit reads
|S_xx| <= (2/3) Y.

Kinds:

* none       mu = 0, Y = 0 (fluid, detonation products)
* elastic    mu > 0, no yield
* mises      Y = Y0 (perfect plasticity; steel, the Table 1 medium)
* grigoryan  Y(p) = min(Y_cap, b + k p); in tension (p < 0) the strength falls
             linearly to zero at p = -b/k and stays zero.  With a tension
             cut-off at p = 0 (the sand) p never falls below 0 and Y >= b, the
             cohesion; what keeps soil from pulling is the contact rule of the
             decay solvers: no tensile normal stress beyond -p_cut across a
             face, else the media separate.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from ..kernel import unmanaged, unmanaged_entry
from ..units import Dimensionless, Pressure
from . import layout as L
from .kinds import KindSpec, param

__all__ = ["StrengthKind", "NoStrength", "ElasticStrength", "MisesStrength", "GrigoryanStrength", "SPECS",
           "shear_modulus", "yield_stress", "longitudinal_speed2"]


# --------------------------------------------------------------------------
# the kinds (schema members and packing)
# --------------------------------------------------------------------------
class StrengthKind(KindSpec):
    """Base of the strength kinds: mu and Y(p) into the vector; what the exact solver needs."""

    family: ClassVar[str] = "strength"
    #: value of the STRENGTH_KIND slot
    CODE: ClassVar[int]
    #: the kind has a shear modulus (given, or implied by the EOS: linear with E and nu)
    needs_shear_modulus: ClassVar[bool] = True
    #: the kind has a finite yield limit (the deviator can reach it: plastic waves)
    plastic: ClassVar[bool] = False

    def yield_derivative(self, p: float) -> float:
        """dY/dp at pressure p (0 where Y does not depend on p)."""
        return 0.0

    def yield_kinks(self) -> list[float]:
        """Pressures where Y(p) has a kink (nodes for the exact solver)."""
        return []

    def check(self, material) -> None:
        if self.needs_shear_modulus and material.resolved_shear_modulus() is None:
            alt = material.eos.shear_modulus_from
            raise ValueError(f"strength = {self.kind!r} needs shear_modulus"
                             + (f" (or {' and '.join(alt)})" if alt else ""))

    def pack(self, material, out) -> None:
        out[L.STRENGTH_KIND] = self.CODE
        out[L.SHEAR_MODULUS] = material.resolved_shear_modulus() if self.needs_shear_modulus else 0.0


def _shear_modulus_field():
    return param(None, gt=0, description="mu [Pa]; with eos 'linear' it may follow from youngs_modulus and "
                 "poisson_ratio instead", source="(1.2), (2.3); paper, section 3 (sand: G = 100 MPa)")


class NoStrength(StrengthKind):
    """mu = 0, Y = 0: a fluid (detonation products)."""

    kind: Literal["none"] = "none"
    CODE: ClassVar[int] = L.STRENGTH_NONE
    needs_shear_modulus: ClassVar[bool] = False


class ElasticStrength(StrengthKind):
    """mu > 0, no yield."""

    kind: Literal["elastic"] = "elastic"
    CODE: ClassVar[int] = L.STRENGTH_ELASTIC
    shear_modulus: Pressure | None = _shear_modulus_field()


class MisesStrength(StrengthKind):
    """Perfect plasticity, Y = Y0 (steel, the Table 1 medium)."""

    kind: Literal["mises"] = "mises"
    CODE: ClassVar[int] = L.STRENGTH_MISES
    plastic: ClassVar[bool] = True
    shear_modulus: Pressure | None = _shear_modulus_field()
    yield_stress: Pressure = param(..., gt=0, description="Mises yield stress Y [Pa]",
                                   source="paper, section 3 (Table 1: 15 MPa; steel: 1200 MPa)")

    def pack(self, material, out) -> None:
        super().pack(material, out)
        out[L.YIELD0] = self.yield_stress


class GrigoryanStrength(StrengthKind):
    """Y(p) = min(Y_cap, b + k p), zero from p = -b/k down (Grigoryan's soil)."""

    kind: Literal["grigoryan"] = "grigoryan"
    CODE: ClassVar[int] = L.STRENGTH_GRIGORYAN
    plastic: ClassVar[bool] = True
    shear_modulus: Pressure | None = _shear_modulus_field()
    yield_cohesion: Pressure = param(..., ge=0, description="b of Y(p) = b + k p [Pa]",
                                     source="Grigoryan's model [13]; paper, section 3 (sand: 0.5 MPa)")
    yield_slope: Dimensionless = param(..., ge=0, description="k of Y(p) = b + k p [-]",
                                       source="Grigoryan's model [13]; paper, section 3 (sand: 1.25)")
    yield_cap: Pressure | None = param(None, gt=0, description="upper bound of Y(p) [Pa]; absent: none",
                                       source="docs/models.md 7")

    def _cap(self) -> float:
        return L.NO_BOUND if self.yield_cap is None else self.yield_cap

    def yield_derivative(self, p: float) -> float:
        y = self.yield_cohesion + self.yield_slope * p
        return float(self.yield_slope) if 0.0 < y < self._cap() else 0.0

    def yield_kinks(self) -> list[float]:
        b, k = self.yield_cohesion, self.yield_slope
        if k <= 0.0:
            return []
        return [-b / k] + ([(self.yield_cap - b) / k] if self.yield_cap is not None else [])

    def pack(self, material, out) -> None:
        super().pack(material, out)
        out[L.YIELD0], out[L.YIELD_SLOPE] = self.yield_cohesion, self.yield_slope
        if self.yield_cap is not None:
            out[L.YIELD_CAP] = self.yield_cap


#: the strength kinds (the union of ``MaterialSpec.strength``); the first is the default
SPECS: tuple[type[StrengthKind], ...] = (NoStrength, ElasticStrength, MisesStrength, GrigoryanStrength)


# --------------------------------------------------------------------------
# kernels
# --------------------------------------------------------------------------


@unmanaged
def shear_modulus(mat):
    return mat[L.SHEAR_MODULUS]


@unmanaged_entry
def yield_stress(mat, p):
    """Yield limit Y(p) in terms of the Mises intensity sqrt(3/2 S:S), Pa."""
    kind = int(mat[L.STRENGTH_KIND])
    if kind == L.STRENGTH_NONE:
        return 0.0
    if kind == L.STRENGTH_ELASTIC:
        return L.NO_BOUND
    if kind == L.STRENGTH_MISES:
        return mat[L.YIELD0]
    y = mat[L.YIELD0] + mat[L.YIELD_SLOPE] * p
    if y < 0.0:
        return 0.0
    cap = mat[L.YIELD_CAP]
    return cap if y > cap else y


@unmanaged_entry
def longitudinal_speed2(mat, rho, c2):
    """a^2 = c^2 + 4 mu / (3 rho), eq. (2.3)."""
    return c2 + 4.0 * mat[L.SHEAR_MODULUS] / (3.0 * rho)
