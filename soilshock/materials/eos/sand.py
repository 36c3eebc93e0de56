"""The sand of the paper's section 3 (refs [17, 18]); the formulas are a reconstruction [R].

Three pieces in eps = 1 - rho0/rho:

* rho0 <= rho <= rho1: power law p = M eps^n (p = 0 below rho0);
* rho >= rho4: the shock adiabat p = rho0 A^2 eps/(1 - B eps)^2 (:mod:`.hugoniot`);
* between: the cubic Hermite bridge through the end values and slopes of the two curves,
  rebuilt in the kernel (C1 at both joints; its monotonicity is checked at build).

The paper's alpha, beta, gamma_c, gamma_p and the grain density are recorded, not used (their
formulas are not published).  docs/models.md, section 4.6 and "The sand: what is reconstructed".

Slots: P1 = M [Pa], P2 = n [-], P3 = A [m/s], P4 = B [-], P5 = rho1, P6 = rho4 [kg/m^3]; RHO_MAX;
P7, P8 = p and dp/drho of the power law at rho1 (the bridge's left end: computed once, by the
kernel itself, when the material is packed -- a power less at every point on the bridge, where
the compacted sand of an impact spends most of its time).
"""

from __future__ import annotations

from typing import Literal

from ...kernel import unmanaged, unmanaged_inline
from ...units import Density, Dimensionless, Pressure, Velocity
from .. import layout as L
from ..kinds import EOSKind, param
from ._cubic import hermite
from .hugoniot import limit_density, shock_adiabat

CODE = 5
#: the power law's p and dp/drho at rho1, packed (not parameters: eos.without_packed)
PACKED = (L.P7, L.P8)

_PAPER = "paper, section 3 (refs [17, 18])"
_RECORDED = "paper, section 3; recorded, not used (its formula is not published)"


class SandEOS(EOSKind):
    """Power law to rho1, C1 cubic bridge, shock adiabat from rho4 [R]."""

    kind: Literal["sand"] = "sand"
    hugoniot_c0: Velocity = param(..., gt=0, description="A of the shock adiabat D = A + B u [m/s]",
                                  source=_PAPER + ": A = 500 m/s")
    hugoniot_slope: Dimensionless = param(..., gt=0, description="B of the shock adiabat D = A + B u [-]",
                                          source=_PAPER + ": B = 2.41")
    power_modulus: Pressure = param(..., gt=0, description="M of p = M eps^n, eps = 1 - rho0/rho [Pa]",
                                    source=_PAPER + ": M = 2.1 GPa; formula [R]")
    power_exponent: Dimensionless = param(..., gt=1, description="n of p = M eps^n [-]",
                                          source=_PAPER + ": n = 1.8; formula [R]")
    compaction_density: Density = param(..., gt=0, description="rho1: end of the power law [kg/m^3]",
                                        source=_PAPER + ": rho1 = 1.86 g/cm^3; role [R]")
    hugoniot_density: Density = param(..., gt=0, description="rho4: start of the shock adiabat [kg/m^3]",
                                      source=_PAPER + ": rho4 = 2.15 g/cm^3; role [R]")
    grain_density: Density | None = param(None, gt=0, description="rho_g, density of the mineral grains "
                                          "(recorded) [kg/m^3]", source=_PAPER + ": 2.65 g/cm^3")
    interpolation_alpha: Dimensionless | None = param(
        None, description="alpha of the paper's interpolating polynomial (recorded; its formula is not "
        "published) [-]", source=_RECORDED)
    interpolation_beta: Dimensionless | None = param(
        None, description="beta of the paper's interpolating polynomial (recorded) [-]", source=_RECORDED)
    gamma_c: Dimensionless | None = param(None, description="gamma_c of the paper (recorded) [-]",
                                          source=_RECORDED)
    gamma_p: Dimensionless | None = param(None, description="gamma_p of the paper (recorded) [-]",
                                          source=_RECORDED + "; the preset uses it as unloading_exponent")

    def check(self, material) -> None:
        r0, r1, r4 = material.reference_density, self.compaction_density, self.hugoniot_density
        if not (r0 < r1 < r4):
            raise ValueError(f"sand needs reference_density < compaction_density < hugoniot_density, "
                             f"got {r0} < {r1} < {r4}")
        eps4 = 1 - r0 / r4
        if self.hugoniot_slope * eps4 >= 1:
            raise ValueError(f"hugoniot_density {r4} is beyond the limit density of the shock adiabat "
                             f"rho0/(1 - 1/B) = {r0 / (1 - 1 / self.hugoniot_slope):.6g}")

    def check_built(self, material) -> None:
        # the C1 bridge must be monotone (Fritsch-Carlson: slopes within 3x the secant)
        r1, r4 = self.compaction_density, self.hugoniot_density
        p1, m1 = loading(material.params, r1)
        p4, m4 = loading(material.params, r4)
        sec = (p4 - p1) / (r4 - r1)
        if sec <= 0 or m1 / sec > 3 or m4 / sec > 3:
            raise ValueError(f"the cubic bridge between compaction_density {r1:g} and hugoniot_density "
                             f"{r4:g} is not monotone (end slopes {m1:.4g}, {m4:.4g} vs secant {sec:.4g}); "
                             "move the two densities")

    def loading_nodes(self) -> list[float]:
        return [float(self.compaction_density), float(self.hugoniot_density)]

    def pack(self, material, out) -> None:
        out[L.EOS_KIND] = CODE
        out[L.P1], out[L.P2] = self.power_modulus, self.power_exponent
        out[L.P3], out[L.P4] = self.hugoniot_c0, self.hugoniot_slope
        out[L.P5], out[L.P6] = self.compaction_density, self.hugoniot_density
        out[L.P7], out[L.P8] = power_eps(float(self.power_modulus), float(self.power_exponent),
                                         float(material.reference_density), float(self.compaction_density))
        rho_max = limit_density(material.reference_density, self.hugoniot_slope)
        if rho_max is not None:
            out[L.RHO_MAX] = rho_max


Spec = SandEOS

#: a material of this kind (the tests build it and check the kernel against the dispatch)
EXAMPLE = {"reference_density": 1760.0, "eos": "sand", "hugoniot_c0": 500.0, "hugoniot_slope": 2.41,
           "power_modulus": 2.1e9, "power_exponent": 1.8, "compaction_density": 1860.0, "hugoniot_density": 2150.0,
           # the loading curve has zero slope at rho0: the shear modulus gives the sound speed at rest
           # that every material needs (materials.model.build_material)
           "strength": "elastic", "shear_modulus": 1.0e8}


@unmanaged
def power_eps(M, n, rho0, rho):
    """p = M eps^n, eps = 1 - rho0/rho (sand compaction, low pressures)."""
    eps = 1.0 - rho0 / rho
    if eps <= 0.0:
        return 0.0, 0.0
    en1 = eps ** (n - 1.0)  # one power: eps^n = eps * eps^(n-1)
    return M * eps * en1, M * n * en1 * rho0 / (rho * rho)


@unmanaged_inline
def loading(mat, rho):
    """Power law to rho1, C1 cubic bridge, shock adiabat from rho4."""
    rho0 = mat[L.RHO0]
    M = mat[L.P1]
    n = mat[L.P2]
    A = mat[L.P3]
    B = mat[L.P4]
    rho1 = mat[L.P5]
    rho4 = mat[L.P6]
    if rho <= rho1:
        return power_eps(M, n, rho0, rho)
    if rho >= rho4:
        return shock_adiabat(rho0, A, B, rho)
    p1 = mat[L.P7]  # power_eps(M, n, rho0, rho1), packed
    m1 = mat[L.P8]
    p4, m4 = shock_adiabat(rho0, A, B, rho4)
    return hermite(rho1, rho4, p1, m1, p4, m4, rho)
