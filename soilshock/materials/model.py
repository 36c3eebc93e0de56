"""Material description (validated parameters) and the built material.

A material is described by a flat set of named parameters (:class:`MaterialSpec`),
the same names in case files, presets and Python.  ``build_material`` checks
the combination (which parameters each kind needs and allows, their ranges)
and packs them into the float64 vector the kernels read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..units import Density, Dimensionless, Pressure, Velocity, quantity_list
from . import eos, layout as L, strength

EosKind = Literal["linear", "power", "hugoniot", "polytropic", "table", "sand", "jwl"]
UnloadingKind = Literal["reversible", "linear", "murnaghan"]
StrengthKind = Literal["none", "elastic", "mises", "grigoryan"]

# Which parameters each kind requires / may take.  Anything set but not listed
# for the chosen kinds is an error: a parameter that would be silently ignored
# is a wrong run waiting to happen.
EOS_PARAMETERS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    # kind: (required, optional)
    "linear": ((), ("bulk_modulus", "youngs_modulus", "poisson_ratio")),
    "power": (("bulk_modulus", "exponent"), ()),
    "hugoniot": (("hugoniot_c0", "hugoniot_slope"), ()),
    "polytropic": (("state_pressure", "gamma"), ()),
    "table": (("loading_density", "loading_pressure"), ()),
    "jwl": (("jwl_a", "jwl_b", "jwl_r1", "jwl_r2", "jwl_omega", "state_pressure"), ()),
    "sand": (("power_modulus", "power_exponent", "hugoniot_c0", "hugoniot_slope",
              "compaction_density", "hugoniot_density"),
             ("grain_density", "interpolation_alpha", "interpolation_beta", "gamma_c", "gamma_p")),
}
UNLOADING_PARAMETERS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "reversible": ((), ()),
    "linear": ((), ("unloading_sound_speed", "unloading_table_density", "unloading_table_speed")),
    "murnaghan": (("unloading_exponent",),
                  ("unloading_sound_speed", "unloading_table_density", "unloading_table_speed")),
}
STRENGTH_PARAMETERS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "none": ((), ()),
    "elastic": ((), ("shear_modulus",)),
    "mises": (("yield_stress",), ("shear_modulus",)),
    "grigoryan": (("yield_cohesion", "yield_slope"), ("shear_modulus", "yield_cap")),
}
ALWAYS = ("description", "reference_density", "eos", "unloading", "strength", "tension_cutoff")


class MaterialSpec(BaseModel):
    """Parameters of one material (SI; strings with units are converted)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    description: str = Field("", description="free text: what the material is, where its data come from")
    reference_density: Density = Field(..., gt=0, description="initial/reference density rho0 [kg/m^3]")
    eos: EosKind = Field(..., description="loading curve p_L(rho)")
    # linear / power
    bulk_modulus: Pressure | None = Field(None, gt=0, description="K [Pa]: linear p = K(rho/rho0-1), power p = K((rho/rho0)^n-1)")
    exponent: Dimensionless | None = Field(None, gt=0, description="n of the power law [-]")
    youngs_modulus: Pressure | None = Field(None, gt=0, description="E [Pa], with poisson_ratio instead of bulk_modulus/shear_modulus (linear eos)")
    poisson_ratio: Dimensionless | None = Field(None, gt=-1, lt=0.5, description="Poisson's ratio nu, -1 < nu < 0.5 [-]")
    # hugoniot / sand
    hugoniot_c0: Velocity | None = Field(None, gt=0, description="A of the shock adiabat D = A + B u [m/s]")
    hugoniot_slope: Dimensionless | None = Field(None, gt=0, description="B of the shock adiabat D = A + B u [-]")
    # polytropic
    state_pressure: Pressure | None = Field(None, gt=0, description="pressure at rho = reference_density of a products isentrope (polytropic p = p_H (rho/rho0)^gamma; jwl: fixes C) [Pa]")
    gamma: Dimensionless | None = Field(None, gt=1, description="isentrope exponent gamma [-]")
    # jwl
    jwl_a: Pressure | None = Field(None, gt=0, description="A of the JWL isentrope [Pa]")
    jwl_b: Pressure | None = Field(None, ge=0, description="B of the JWL isentrope [Pa]")
    jwl_r1: Dimensionless | None = Field(None, gt=0, description="R1 of the JWL isentrope [-]")
    jwl_r2: Dimensionless | None = Field(None, gt=0, description="R2 of the JWL isentrope [-]")
    jwl_omega: Dimensionless | None = Field(None, gt=0, description="omega (Grueneisen) of the JWL isentrope [-]")
    # table
    loading_density: quantity_list("density") | None = Field(None, description="densities of the loading table, increasing [kg/m^3]")
    loading_pressure: quantity_list("pressure") | None = Field(None, description="pressures of the loading table, non-decreasing [Pa]")
    # sand (section 3 of the paper)
    power_modulus: Pressure | None = Field(None, gt=0, description="M of p = M eps^n, eps = 1 - rho0/rho [Pa]")
    power_exponent: Dimensionless | None = Field(None, gt=1, description="n of p = M eps^n [-]")
    compaction_density: Density | None = Field(None, gt=0, description="rho1: end of the power law [kg/m^3]")
    hugoniot_density: Density | None = Field(None, gt=0, description="rho4: start of the shock adiabat [kg/m^3]")
    grain_density: Density | None = Field(None, gt=0, description="rho_g, density of the mineral grains (recorded) [kg/m^3]")
    interpolation_alpha: Dimensionless | None = Field(None, description="alpha of the paper's interpolating polynomial (recorded; its formula is not published) [-]")
    interpolation_beta: Dimensionless | None = Field(None, description="beta of the paper's interpolating polynomial (recorded) [-]")
    gamma_c: Dimensionless | None = Field(None, description="gamma_c of the paper (recorded) [-]")
    gamma_p: Dimensionless | None = Field(None, description="gamma_p of the paper (recorded) [-]")
    # unloading
    unloading: UnloadingKind = Field("reversible", description="unloading branch below the largest density reached")
    unloading_sound_speed: Velocity | None = Field(None, gt=0, description="C0: unloading sound speed at the reference state; C_u(rho*)^2 = C0^2 + c_L(rho*)^2 [m/s]")
    unloading_exponent: Dimensionless | None = Field(None, gt=1, description="g of the Murnaghan unloading branch [-]")
    unloading_table_density: quantity_list("density") | None = Field(None, description="rho* values of the unloading-speed table, increasing [kg/m^3]")
    unloading_table_speed: quantity_list("velocity") | None = Field(None, description="C_u(rho*) of the unloading-speed table [m/s]")
    tension_cutoff: Pressure | None = Field(None, description="lowest pressure (no tension beyond it; soils: 0) [Pa]; absent: none")
    # strength
    strength: StrengthKind = Field("none", description="shear strength model")
    shear_modulus: Pressure | None = Field(None, gt=0, description="mu [Pa]")
    yield_stress: Pressure | None = Field(None, gt=0, description="Mises yield stress Y [Pa]")
    yield_cohesion: Pressure | None = Field(None, ge=0, description="b of Y(p) = b + k p [Pa]")
    yield_slope: Dimensionless | None = Field(None, ge=0, description="k of Y(p) = b + k p [-]")
    yield_cap: Pressure | None = Field(None, gt=0, description="upper bound of Y(p) [Pa]; absent: none")

    @model_validator(mode="after")
    def _check_combination(self):
        given = {k for k, v in self.model_dump().items() if v is not None}
        allowed = set(ALWAYS)
        for table, kind, what in ((EOS_PARAMETERS, self.eos, "eos"),
                                  (UNLOADING_PARAMETERS, self.unloading, "unloading"),
                                  (STRENGTH_PARAMETERS, self.strength, "strength")):
            req, opt = table[kind]
            missing = [r for r in req if r not in given]
            if missing:
                raise ValueError(f"{what} = {kind!r} needs {', '.join(missing)}")
            allowed |= set(req) | set(opt)
        extra = sorted(given - allowed)
        if extra:
            raise ValueError(
                f"{', '.join(extra)} not used with eos = {self.eos!r}, unloading = {self.unloading!r}, "
                f"strength = {self.strength!r} (remove it, or choose the kind that takes it)")
        self._check_linear_elastic(given)
        self._check_tables(given)
        self._check_sand()
        if self.unloading != "reversible":
            has_table = "unloading_table_density" in given or "unloading_table_speed" in given
            if has_table == ("unloading_sound_speed" in given):
                raise ValueError("unloading needs exactly one of unloading_sound_speed or "
                                 "the pair unloading_table_density/unloading_table_speed")
        if self.strength in ("elastic", "mises", "grigoryan") and self._shear_modulus() is None:
            raise ValueError(f"strength = {self.strength!r} needs shear_modulus "
                             "(or youngs_modulus and poisson_ratio)")
        return self

    def _check_linear_elastic(self, given):
        if self.eos != "linear":
            return
        en = {"youngs_modulus", "poisson_ratio"} & given
        if en and en != {"youngs_modulus", "poisson_ratio"}:
            raise ValueError("youngs_modulus and poisson_ratio go together")
        if en:
            if "bulk_modulus" in given or "shear_modulus" in given:
                raise ValueError("give either youngs_modulus and poisson_ratio, or bulk_modulus "
                                 "(and shear_modulus), not both")
            if self.strength == "none":
                raise ValueError("youngs_modulus/poisson_ratio describe a solid: choose strength "
                                 "'elastic', 'mises' or 'grigoryan', or give bulk_modulus")
        elif "bulk_modulus" not in given:
            raise ValueError("eos = 'linear' needs bulk_modulus (or youngs_modulus and poisson_ratio)")

    def _check_tables(self, given):
        for dens_name, val_name, what, strict_vals in (
                ("loading_density", "loading_pressure", "loading table", False),
                ("unloading_table_density", "unloading_table_speed", "unloading table", False)):
            d = getattr(self, dens_name)
            v = getattr(self, val_name)
            if d is None and v is None:
                continue
            if d is None or v is None:
                raise ValueError(f"{dens_name} and {val_name} go together")
            if len(d) != len(v):
                raise ValueError(f"{dens_name} has {len(d)} values but {val_name} has {len(v)}")
            if len(d) < 2:
                raise ValueError(f"the {what} needs at least 2 points, got {len(d)}")
            if any(x <= 0 for x in d):
                raise ValueError(f"{dens_name} must be positive, got {d}")
            if any(b <= a for a, b in zip(d, d[1:])):
                raise ValueError(f"{dens_name} must increase strictly, got {d}")
            if dens_name == "loading_density" and any(b < a for a, b in zip(v, v[1:])):
                raise ValueError(f"{val_name} must not decrease (a loading curve is monotone), got {v}")
            if dens_name == "unloading_table_density" and any(x <= 0 for x in v):
                raise ValueError(f"{val_name} must be positive, got {v}")

    def _check_sand(self):
        if self.eos != "sand":
            return
        r0, r1, r4 = self.reference_density, self.compaction_density, self.hugoniot_density
        if not (r0 < r1 < r4):
            raise ValueError(f"sand needs reference_density < compaction_density < hugoniot_density, "
                             f"got {r0} < {r1} < {r4}")
        eps4 = 1 - r0 / r4
        if self.hugoniot_slope * eps4 >= 1:
            raise ValueError(f"hugoniot_density {r4} is beyond the limit density of the shock adiabat "
                             f"rho0/(1 - 1/B) = {r0 / (1 - 1 / self.hugoniot_slope):.6g}")

    def _shear_modulus(self) -> float | None:
        if self.shear_modulus is not None:
            return self.shear_modulus
        if self.youngs_modulus is not None and self.poisson_ratio is not None:
            return self.youngs_modulus / (2 * (1 + self.poisson_ratio))
        return None

    def _bulk_modulus(self) -> float | None:
        if self.bulk_modulus is not None:
            return self.bulk_modulus
        if self.youngs_modulus is not None and self.poisson_ratio is not None:
            return self.youngs_modulus / (3 * (1 - 2 * self.poisson_ratio))
        return None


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
    """Pack a validated spec into the kernel parameter vector."""
    from scipy.interpolate import PchipInterpolator

    head = np.zeros(L.HEADER)
    tables: list[float] = []
    head[L.EOS_KIND] = L.EOS_KINDS[spec.eos]
    head[L.RHO0] = spec.reference_density
    head[L.RHO_MAX] = L.NO_BOUND
    head[L.P_CUT] = -L.NO_BOUND if spec.tension_cutoff is None else spec.tension_cutoff
    head[L.YIELD_CAP] = L.NO_BOUND
    if spec.eos in ("linear", "power"):
        head[L.P1] = spec._bulk_modulus()
        if spec.eos == "power":
            head[L.P2] = spec.exponent
    elif spec.eos == "hugoniot":
        head[L.P1], head[L.P2] = spec.hugoniot_c0, spec.hugoniot_slope
        if spec.hugoniot_slope > 1:
            head[L.RHO_MAX] = spec.reference_density / (1 - 1 / spec.hugoniot_slope)
    elif spec.eos == "polytropic":
        head[L.P1], head[L.P2] = spec.state_pressure, spec.gamma
    elif spec.eos == "jwl":
        # the isentrope of the JWL family through (rho0, p_H): C from p(V = 1) = p_H
        a, b, r1, r2, w = spec.jwl_a, spec.jwl_b, spec.jwl_r1, spec.jwl_r2, spec.jwl_omega
        c = spec.state_pressure - a * math.exp(-r1) - b * math.exp(-r2)
        if c <= 0:
            raise ValueError(f"state_pressure {spec.state_pressure:g} Pa is below A e^-R1 + B e^-R2 = "
                             f"{spec.state_pressure - c:g} Pa: no JWL isentrope of positive C passes through it")
        head[L.P1], head[L.P2], head[L.P3], head[L.P4], head[L.P5], head[L.P6] = a, b, r1, r2, w, c
    elif spec.eos == "table":
        d = np.asarray(spec.loading_density)
        p = np.asarray(spec.loading_pressure)
        slopes = PchipInterpolator(d, p).derivative()(d)
        head[L.TAB_LOAD_OFF] = L.HEADER + len(tables)
        head[L.TAB_LOAD_N] = len(d)
        tables += list(d) + list(p) + list(slopes)
    elif spec.eos == "sand":
        head[L.P1], head[L.P2] = spec.power_modulus, spec.power_exponent
        head[L.P3], head[L.P4] = spec.hugoniot_c0, spec.hugoniot_slope
        head[L.P5], head[L.P6] = spec.compaction_density, spec.hugoniot_density
        if spec.hugoniot_slope > 1:
            head[L.RHO_MAX] = spec.reference_density / (1 - 1 / spec.hugoniot_slope)
    head[L.UNLOAD_KIND] = L.UNLOAD_KINDS[spec.unloading]
    if spec.unloading != "reversible":
        if spec.unloading_sound_speed is not None:
            head[L.UNLOAD_C0] = spec.unloading_sound_speed
        else:
            head[L.TAB_UNLOAD_OFF] = L.HEADER + len(tables)
            head[L.TAB_UNLOAD_N] = len(spec.unloading_table_density)
            tables += list(spec.unloading_table_density) + list(spec.unloading_table_speed)
        if spec.unloading == "murnaghan":
            head[L.UNLOAD_GAMMA] = spec.unloading_exponent
    head[L.STRENGTH_KIND] = L.STRENGTH_KINDS[spec.strength]
    mu = spec._shear_modulus()
    head[L.SHEAR_MODULUS] = 0.0 if (mu is None or spec.strength == "none") else mu
    if spec.strength == "mises":
        head[L.YIELD0] = spec.yield_stress
    elif spec.strength == "grigoryan":
        head[L.YIELD0], head[L.YIELD_SLOPE] = spec.yield_cohesion, spec.yield_slope
        if spec.yield_cap is not None:
            head[L.YIELD_CAP] = spec.yield_cap
    params = np.ascontiguousarray(np.concatenate([head, np.asarray(tables, dtype=float)]))
    mat = Material(name=name, spec=spec, params=params)
    _check_built(mat)
    return mat


def _check_built(mat: Material) -> None:
    """Checks that need the assembled curves."""
    spec = mat.spec
    if spec.unloading_table_density is not None:
        d = np.asarray(spec.unloading_table_density)
        grid = np.unique(np.concatenate([d, np.linspace(d[0], d[-1], 801)]))
        for rs, cu in zip(grid, np.interp(grid, d, spec.unloading_table_speed)):
            cl = math.sqrt(eos.loading(mat.params, rs)[1])
            if cu < cl * (1 - 1e-12):
                raise ValueError(f"unloading_table_speed {cu:g} m/s at rho* = {rs:g} kg/m^3 is below the "
                                 f"loading sound speed {cl:g} m/s there: unloading must be stiffer")
    if spec.eos == "sand":
        # the C1 bridge must be monotone (Fritsch-Carlson: slopes within 3x the secant)
        r1, r4 = spec.compaction_density, spec.hugoniot_density
        p1, m1 = eos.loading(mat.params, r1)
        p4, m4 = eos.loading(mat.params, r4)
        sec = (p4 - p1) / (r4 - r1)
        if sec <= 0 or m1 / sec > 3 or m4 / sec > 3:
            raise ValueError(f"the cubic bridge between compaction_density {r1:g} and hugoniot_density "
                             f"{r4:g} is not monotone (end slopes {m1:.4g}, {m4:.4g} vs secant {sec:.4g}); "
                             "move the two densities")


def material_table(mats: list[Material]) -> np.ndarray:
    """Stack parameter vectors into one C-contiguous 2D array (rows padded)."""
    n = max(len(m.params) for m in mats)
    out = np.zeros((len(mats), n))
    for i, m in enumerate(mats):
        out[i, : len(m.params)] = m.params
    return out
