"""Linear loading curve: p = K (rho/rho0 - 1), c^2 = K/rho0.

The medium of the paper's Table 1 (section 3: K = 250 MPa, rho0 = 1 g/cm^3) and the steel of
the rod, which is given by Young's modulus and Poisson's ratio instead:
K = E/(3(1 - 2 nu)), mu = E/(2(1 + nu)).  docs/models.md, section 4.1.

Slots: P1 = K [Pa].
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

from pydantic import model_validator

from ...kernel import unmanaged_inline
from ...units import Dimensionless, Pressure
from .. import layout as L
from ..kinds import EOSKind, param

#: value of the EOS_KIND slot (``loading`` takes this kind first, inline)
CODE = 0

_PAIR = ("youngs_modulus", "poisson_ratio")


class LinearEOS(EOSKind):
    """p = K (rho/rho0 - 1): give `bulk_modulus`, or `youngs_modulus` with `poisson_ratio` (which then
    also give the shear modulus: not with `shear_modulus`, nor with strength 'none')."""

    kind: Literal["linear"] = "linear"
    bulk_modulus: Pressure | None = param(
        None, gt=0, description="K [Pa]: p = K(rho/rho0 - 1)", source="paper, section 3 (Table 1: K = 250 MPa)")
    youngs_modulus: Pressure | None = param(
        None, gt=0, description="E [Pa], with poisson_ratio instead of bulk_modulus/shear_modulus: "
        "K = E/(3(1 - 2 nu)), mu = E/(2(1 + nu))", source="paper, section 3 (steel rod: E = 200 GPa)")
    poisson_ratio: Dimensionless | None = param(
        None, gt=-1, lt=0.5, description="Poisson's ratio nu, -1 < nu < 0.5 [-]",
        source="paper, section 3 (steel rod: nu = 0.3)")

    shear_modulus_from: ClassVar[tuple[str, ...]] = _PAIR

    @model_validator(mode="after")
    def _one_description(self):
        given = {n for n in (*_PAIR, "bulk_modulus") if getattr(self, n) is not None}
        pair = given & set(_PAIR)
        if pair and pair != set(_PAIR):
            raise ValueError("youngs_modulus and poisson_ratio go together")
        if pair and "bulk_modulus" in given:
            raise ValueError("give either youngs_modulus and poisson_ratio, or bulk_modulus "
                             "(and shear_modulus), not both")
        if not given:
            raise ValueError("eos = 'linear' needs bulk_modulus (or youngs_modulus and poisson_ratio)")
        return self

    def _has_pair(self) -> bool:
        return self.youngs_modulus is not None and self.poisson_ratio is not None

    def bulk(self) -> float:
        """K [Pa], given or from E and nu."""
        if self.bulk_modulus is not None:
            return self.bulk_modulus
        return self.youngs_modulus / (3 * (1 - 2 * self.poisson_ratio))

    def implied_shear_modulus(self) -> float | None:
        if self._has_pair():
            return self.youngs_modulus / (2 * (1 + self.poisson_ratio))
        return None

    def check(self, material) -> None:
        if not self._has_pair():
            return
        if getattr(material.strength, "shear_modulus", None) is not None:
            raise ValueError("give either youngs_modulus and poisson_ratio, or bulk_modulus "
                             "(and shear_modulus), not both")
        if material.strength.kind == "none":
            raise ValueError("youngs_modulus/poisson_ratio describe a solid: choose strength "
                             "'elastic', 'mises' or 'grigoryan', or give bulk_modulus")

    def pack(self, material, out) -> None:
        out[L.EOS_KIND] = CODE
        out[L.P1] = self.bulk()

    @classmethod
    def preset_override(cls, base: dict[str, Any], given: set[str]) -> dict[str, Any]:
        """A preset described by E and nu (steel): K or mu given converts the pair to K and mu
        first; either of the pair given drops the preset's K and mu."""
        base = dict(base)
        has_pair = all(isinstance(base.get(k), (int, float)) for k in _PAIR)
        if has_pair and ({"bulk_modulus", "shear_modulus"} & given) and not (set(_PAIR) & given):
            E, nu = base.pop("youngs_modulus"), base.pop("poisson_ratio")
            base.setdefault("bulk_modulus", E / (3 * (1 - 2 * nu)))
            base.setdefault("shear_modulus", E / (2 * (1 + nu)))
        if set(_PAIR) & given:
            base.pop("bulk_modulus", None)
            base.pop("shear_modulus", None)
        return base


Spec = LinearEOS

#: a material of this kind (the tests build it and check the kernel against the dispatch)
EXAMPLE = {"reference_density": 1000.0, "eos": "linear", "bulk_modulus": 250e6}


@unmanaged_inline
def loading(mat, rho):
    """p_L and c_L^2 of the linear curve (inlined into ``eos.loading``)."""
    K = mat[L.P1]
    rho0 = mat[L.RHO0]
    return K * (rho / rho0 - 1.0), K / rho0
