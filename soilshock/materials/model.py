"""The built material: a spec packed into the float64 vector the kernels read.

:class:`~soilshock.materials.spec.MaterialSpec` is the validated description (re-exported
here); ``build_material`` lets each of its three kinds pack itself into the vector (slots of
:mod:`~soilshock.materials.layout`) and run the checks that need the assembled curves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import eos, layout as L, strength
from .kinds import Packer
from .spec import MaterialSpec

__all__ = ["Material", "MaterialSpec", "build_material", "material_table"]


@dataclass(frozen=True)
class Material:
    """A built material: its spec, its name and the kernel parameter vector."""

    name: str
    spec: MaterialSpec
    params: np.ndarray = field(repr=False)

    # ---- scalar (and array) forms of the kernels, for tests, plots, set-up ----
    @property
    def reference_density(self) -> float:
        return self.spec.reference_density

    @property
    def shear_modulus(self) -> float:
        return float(self.params[L.SHEAR_MODULUS])

    @property
    def has_memory(self) -> bool:
        """True when unloading differs from loading (compaction is irreversible)."""
        return int(self.params[L.UNLOAD_KIND]) != L.UNLOAD_REVERSIBLE

    @property
    def tension_cutoff(self) -> float | None:
        pc = float(self.params[L.P_CUT])
        return None if pc <= -L.NO_BOUND else pc

    @property
    def max_density(self) -> float:
        """Largest admissible density (the limit of a shock adiabat), inf if none."""
        r = float(self.params[L.RHO_MAX])
        return math.inf if r >= L.NO_BOUND else r

    def initial_max_density(self, rho: float) -> float:
        """Default compaction memory rho* of a fresh state of density rho."""
        return max(rho, self.reference_density) if self.has_memory else rho

    def pressure(self, rho, rho_star=None):
        return self._vec(lambda r, rs: eos.pressure_c2(self.params, r, rs)[0], rho, rho_star)

    def sound_speed(self, rho, rho_star=None):
        """Bulk sound speed c = sqrt(dp/drho) on the branch in use [m/s]."""
        return self._vec(lambda r, rs: math.sqrt(eos.pressure_c2(self.params, r, rs)[1]), rho, rho_star)

    def longitudinal_speed(self, rho, rho_star=None):
        """a = sqrt(c^2 + 4 mu / (3 rho)), eq. (2.3) [m/s]."""
        return self._vec(lambda r, rs: math.sqrt(strength.longitudinal_speed2(
            self.params, r, eos.pressure_c2(self.params, r, rs)[1])), rho, rho_star)

    def loading_pressure(self, rho):
        return self._vec(lambda r, rs: eos.loading(self.params, r)[0], rho, None)

    def yield_stress(self, p):
        f = np.vectorize(lambda x: strength.yield_stress(self.params, float(x)), otypes=[float])
        out = f(p)
        return float(out) if np.ndim(out) == 0 else out

    def _vec(self, fn, rho, rho_star):
        rho_a = np.asarray(rho, dtype=float)
        rs_a = rho_a if rho_star is None else np.asarray(rho_star, dtype=float)
        if rho_star is None:
            rs_a = np.vectorize(self.initial_max_density, otypes=[float])(rho_a)
        out = np.vectorize(lambda r, rs: fn(float(r), float(rs)), otypes=[float])(rho_a, rs_a)
        return float(out) if np.ndim(out) == 0 else out


def build_material(spec: MaterialSpec, name: str = "material") -> Material:
    """Pack a validated spec into the kernel parameter vector (each kind packs its part)."""
    out = Packer()
    out[L.RHO0] = spec.reference_density
    out[L.RHO_MAX] = L.NO_BOUND
    out[L.P_CUT] = -L.NO_BOUND if spec.tension_cutoff is None else spec.tension_cutoff
    out[L.YIELD_CAP] = L.NO_BOUND
    for member in spec.members():
        member.pack(spec, out)
    mat = Material(name=name, spec=spec, params=out.vector())
    for member in spec.members():
        member.check_built(mat)
    rho0 = float(spec.reference_density)
    if not mat.longitudinal_speed(rho0) > 0.0:
        # every decay solver starts from the impedance rho a of the state at rest (linearized:
        # eq. 2.5; nonlinear: the Newton start), and the time step divides by a: at a = 0 the
        # linearized decay carries no stress and the nonlinear one divides by zero.  The sand's
        # loading curve p = M eps^n (n > 1) has zero slope at rho0, so without a shear modulus it
        # has no sound speed at rest
        raise ValueError(f"the longitudinal sound speed at reference_density {rho0:g} kg/m^3 is 0 (bulk "
                         f"dp/drho = 0 there and no shear modulus): the decay solvers need a > 0 at rest; "
                         f"give the material a strength with a shear_modulus, or an EOS stiffer at rho0")
    return mat


def material_table(mats: list[Material]) -> np.ndarray:
    """Stack parameter vectors into one C-contiguous 2D array (rows padded)."""
    n = max(len(m.params) for m in mats)
    out = np.zeros((len(mats), n))
    for i, m in enumerate(mats):
        out[i, : len(m.params)] = m.params
    return out
