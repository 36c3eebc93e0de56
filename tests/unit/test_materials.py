"""Material models against independent truth: derivatives, closed forms, presets, validation.

The truths used here are not taken from the code under test:

* c^2 = dp/drho is checked against a central finite difference of p;
* the shock adiabat is checked by the Rankine-Hugoniot relations of its own p(rho);
* the sand curves are checked against the reconstructed formulas written out again here
  (docs/models.md, "The sand: what is reconstructed");
* preset values against the numbers printed in the paper (section 3) and seed-notes;
* the Murnaghan residual density against its closed form.
"""

from __future__ import annotations

import math
import re
import tomllib
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from soilshock.materials import MaterialSpec, build_material, preset, preset_spec
from soilshock.materials import eos, layout as L
from soilshock.materials.presets import PRESETS
from soilshock.units import UnitError, to_si

DOCS = Path(__file__).resolve().parents[2] / "docs" / "models.md"
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(autouse=True)
def _float_errors_raise():
    old = np.seterr(all="raise")
    yield
    np.seterr(**old)


# ----------------------------------------------------------------------------------------
# materials under test: every preset and every EOS / unloading kind
# ----------------------------------------------------------------------------------------
SAND_LIKE_TABLE = dict(
    description="sand-like measured loading curve with an unloading-speed table",
    reference_density=1760.0,
    eos="table",
    loading_density=[1760.0, 1800.0, 1860.0, 1950.0, 2050.0, 2150.0, 2300.0],
    loading_pressure=[0.0, 2.2e6, 10.9e6, 40e6, 120e6, 252e6, 548e6],
    unloading="linear",
    unloading_table_density=[1800.0, 2000.0, 2300.0],
    unloading_table_speed=[500.0, 1000.0, 1800.0],
    tension_cutoff=0.0,
    strength="grigoryan",
    shear_modulus=100e6,
    yield_cohesion=0.5e6,
    yield_slope=1.25,
)

SPECS: dict[str, dict] = {
    "power-linear-unload": dict(
        reference_density=2000.0, eos="power", bulk_modulus=1.0e9, exponent=4.0,
        unloading="linear", unloading_sound_speed=1500.0, tension_cutoff=-1.0e6,
        strength="elastic", shear_modulus=50e6),
    "hugoniot-murnaghan": dict(
        reference_density=1760.0, eos="hugoniot", hugoniot_c0=500.0, hugoniot_slope=2.41,
        unloading="murnaghan", unloading_sound_speed=350.0, unloading_exponent=4.0,
        tension_cutoff=0.0, strength="grigoryan", shear_modulus=100e6,
        yield_cohesion=0.5e6, yield_slope=1.25, yield_cap=200e6),
    "hugoniot-reversible": dict(
        reference_density=2700.0, eos="hugoniot", hugoniot_c0=5350.0, hugoniot_slope=1.34),
    "table-linear-unload-table": SAND_LIKE_TABLE,
    "table-murnaghan": dict(
        reference_density=1000.0, eos="table",
        loading_density=[1000.0, 1100.0, 1250.0, 1400.0], loading_pressure=[0.0, 30e6, 120e6, 300e6],
        unloading="murnaghan", unloading_sound_speed=400.0, unloading_exponent=3.0,
        tension_cutoff=-0.2e6),
}

# density ranges to sample the loading curve in (kg/m^3) and compaction maxima rho* to unload from
RANGES: dict[str, tuple[float, float, list[float]]] = {
    "table1": (800.0, 1600.0, []),
    "steel": (7000.0, 9000.0, []),
    "tnt-products": (50.0, 1600.0, []),
    "sand": (1770.0, 2900.0, [1800.0, 1860.0, 2000.0, 2150.0, 2400.0]),
    "power-linear-unload": (1900.0, 2600.0, [2050.0, 2300.0, 2600.0]),
    "hugoniot-murnaghan": (1770.0, 2950.0, [1800.0, 2000.0, 2600.0]),
    "hugoniot-reversible": (2500.0, 4000.0, []),
    "table-linear-unload-table": (1700.0, 2400.0, [1800.0, 1900.0, 2000.0, 2250.0, 2350.0]),
    "table-murnaghan": (950.0, 1450.0, [1050.0, 1300.0, 1450.0]),
}
ALL = sorted(RANGES)


@lru_cache(maxsize=None)
def material(name: str):
    if name in PRESETS:
        return preset(name)
    return build_material(MaterialSpec(**SPECS[name]), name=name)


def kinks(m) -> list[float]:
    """Densities where the loading curve is only C1 or C0 (FD must stay away from them)."""
    sp = m.spec
    out = [sp.reference_density]
    if sp.eos == "sand":
        out += [sp.compaction_density, sp.hugoniot_density]
    if sp.eos == "table":
        out += list(sp.loading_density)
    return out


def away_from(points, xs, rel=1e-3):
    xs = np.asarray(xs, dtype=float)
    keep = np.ones(xs.shape, dtype=bool)
    for k in points:
        keep &= np.abs(xs - k) > rel * k
    return xs[keep]


def fd_c2(m, rho, rho_star, h_rel=1e-6):
    h = h_rel * rho
    return (m.pressure(rho + h, rho_star) - m.pressure(rho - h, rho_star)) / (2 * h)


def residual_density(m, rho_star):
    """Where the unloading branch from rho_star meets the tension cut-off (bisection here)."""
    pc = m.tension_cutoff
    lo, hi = 1e-6 * rho_star, rho_star
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if m.pressure(mid, rho_star) > pc:
            hi = mid
        else:
            lo = mid
    return hi


# ----------------------------------------------------------------------------------------
# c^2 = dp/drho on both branches
# ----------------------------------------------------------------------------------------
def fd_c2_loading(m, rho, h_rel=1e-6):
    """Central FD along the loading curve (each point on its own virgin branch, rho* = rho)."""
    h = h_rel * rho
    return (m.pressure(rho + h, rho + h) - m.pressure(rho - h, rho - h)) / (2 * h)


@pytest.mark.parametrize("name", ALL)
def test_sound_speed_is_slope_of_loading_curve(name):
    m = material(name)
    lo, hi, _ = RANGES[name]
    for rho in away_from(kinks(m), np.linspace(lo, hi, 41)):
        c2 = m.sound_speed(rho, rho) ** 2
        assert c2 == pytest.approx(fd_c2_loading(m, rho), rel=2e-6, abs=1e-6 * (c2 + 1.0)), rho


@pytest.mark.parametrize("name", [n for n in ALL if RANGES[n][2]])
def test_sound_speed_is_slope_of_unloading_branch(name):
    m = material(name)
    assert m.has_memory
    for rs in RANGES[name][2]:
        r_sep = residual_density(m, rs) if m.tension_cutoff is not None else 0.5 * rs
        rhos = np.linspace(max(r_sep, 0.5 * rs), rs, 23)[1:-1]
        for rho in away_from([r_sep, rs], rhos):
            c2 = m.sound_speed(rho, rs) ** 2
            assert c2 > 0.0
            assert c2 == pytest.approx(fd_c2(m, rho, rs), rel=2e-6), (rs, rho)


# ----------------------------------------------------------------------------------------
# monotonicity, continuity, stiffer unloading, irreversibility
# ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ALL)
def test_loading_pressure_increases_with_density(name):
    m = material(name)
    lo, hi, _ = RANGES[name]
    rho = np.linspace(lo, hi, 2001)
    p = np.array([m.pressure(r, r) for r in rho])
    above = p > (m.tension_cutoff if m.tension_cutoff is not None else -np.inf)
    if m.spec.eos in ("sand",):
        above &= rho > m.reference_density  # the power law is flat (p = 0) below rho0
    dp = np.diff(p)
    assert np.all(dp >= 0.0)
    both = above[1:] & above[:-1]
    assert np.all(dp[both] > 0.0)


@pytest.mark.parametrize("name", [n for n in ALL if RANGES[n][2]])
def test_unloading_branch_increases_with_density(name):
    m = material(name)
    for rs in RANGES[name][2]:
        rho = np.linspace(0.7 * rs, rs, 801)
        p = np.array([m.pressure(r, rs) for r in rho])
        assert np.all(np.diff(p) >= 0.0)
        live = p > m.tension_cutoff if m.tension_cutoff is not None else np.ones_like(p, bool)
        both = live[1:] & live[:-1]
        assert np.all(np.diff(p)[both] > 0.0)


@pytest.mark.parametrize("name", [n for n in ALL if RANGES[n][2]])
def test_unloading_meets_loading_at_rho_star(name):
    m = material(name)
    for rs in RANGES[name][2]:
        pl = m.loading_pressure(rs)
        assert m.pressure(rs, rs) == pl
        below = m.pressure(rs * (1 - 1e-10), rs)
        assert below == pytest.approx(pl, rel=1e-7, abs=1.0)
        # the loading branch goes on beyond rho* (reloading past the old maximum)
        assert m.pressure(rs * (1 + 1e-10), rs) == pytest.approx(pl, rel=1e-7, abs=1.0)


@pytest.mark.parametrize("name", [n for n in ALL if RANGES[n][2]])
def test_unloading_is_stiffer_than_loading(name):
    m = material(name)
    for rs in RANGES[name][2]:
        c_load = m.sound_speed(rs, rs)
        c_unload = m.sound_speed(rs * (1 - 1e-9), rs)
        assert c_unload >= c_load
        if m.spec.unloading_sound_speed is not None:
            # C_u(rho*)^2 = C0^2 + c_L(rho*)^2
            c0 = m.spec.unloading_sound_speed
            assert c_unload**2 == pytest.approx(c0**2 + c_load**2, rel=1e-6)


def test_unloading_table_speed_is_interpolated_linearly():
    m = material("table-linear-unload-table")
    # knots: C_u(1800) = 500, C_u(2000) = 1000; halfway 1900 -> 750; beyond the last knot constant
    for rs, cu in ((1800.0, 500.0), (1900.0, 750.0), (2000.0, 1000.0), (2350.0, 1800.0)):
        assert m.sound_speed(rs * (1 - 1e-9), rs) == pytest.approx(cu, rel=1e-9)


def test_sand_unloading_branch_lies_below_loading_curve():
    m = material("sand")
    for rs in (1800.0, 1860.0, 2000.0, 2150.0, 2500.0):
        rho = np.linspace(m.reference_density, rs, 200)[:-1]
        pu = m.pressure(rho, np.full_like(rho, rs))
        pl = m.loading_pressure(rho)
        assert np.all(pu <= np.maximum(pl, 0.0) + 1e-6)


def test_sand_compaction_is_irreversible():
    m = material("sand")
    rs = 2000.0
    r_res = residual_density(m, rs)
    assert m.pressure(r_res, rs) == pytest.approx(0.0, abs=1.0)
    assert r_res > m.reference_density + 100.0  # ~1905.5 kg/m^3, well above rho0 = 1760
    # closed form of the Murnaghan branch: p* + rho* Cu^2/g ((r/rho*)^g - 1) = 0
    g = m.spec.unloading_exponent
    p_star = m.loading_pressure(rs)
    cu2 = m.spec.unloading_sound_speed**2 + m.sound_speed(rs, rs) ** 2
    closed = rs * (1 - g * p_star / (rs * cu2)) ** (1 / g)
    assert r_res == pytest.approx(closed, rel=1e-9)
    assert eos.separation_density(m.params, rs) == pytest.approx(closed, rel=1e-9)
    # a reversible twin comes back to rho0
    rev = preset("sand", unloading="reversible", unloading_sound_speed=None, unloading_exponent=None)
    assert rev.pressure(m.reference_density, rs) == 0.0
    assert rev.pressure(1800.0, rs) == pytest.approx(rev.loading_pressure(1800.0))


def test_sand_residual_density_grows_with_compaction():
    m = material("sand")
    res = [residual_density(m, rs) for rs in (1800.0, 1860.0, 2000.0, 2150.0, 2400.0)]
    assert np.all(np.diff(res) > 0)
    assert res[1] == pytest.approx(1823.58, abs=0.05)
    assert res[2] == pytest.approx(1905.52, abs=0.05)


# ----------------------------------------------------------------------------------------
# tension cut-off
# ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", [n for n in ALL if material(n).tension_cutoff is not None])
def test_tension_cutoff_clamps_pressure(name):
    m = material(name)
    pc = m.tension_cutoff
    lo, hi, rstars = RANGES[name]
    for rs in [m.reference_density] + rstars:
        r_sep = residual_density(m, rs)
        for rho in np.linspace(0.3 * m.reference_density, rs, 97):
            p = m.pressure(rho, rs)
            assert p >= pc
            if rho < r_sep * (1 - 1e-9):  # separated: clamped at the cut-off, no sound speed
                assert p == pc
                assert m.sound_speed(rho, rs) == 0.0
    # far below: separated, p = p_cut exactly, no sound speed
    assert m.pressure(0.3 * m.reference_density, m.reference_density) == pc
    assert m.sound_speed(0.3 * m.reference_density, m.reference_density) == 0.0


def test_tension_cutoff_of_a_linear_solid():
    m = build_material(MaterialSpec(reference_density=1000.0, eos="linear", bulk_modulus=250e6,
                                    tension_cutoff="-5 MPa"))
    r_cut = 1000.0 * (1 - 5e6 / 250e6)  # 980 kg/m^3
    assert m.pressure(r_cut + 1.0) == pytest.approx(250e6 * (r_cut + 1.0 - 1000.0) / 1000.0)
    assert m.sound_speed(r_cut + 1.0) == pytest.approx(500.0)
    assert m.pressure(r_cut - 1.0) == -5e6
    assert m.sound_speed(r_cut - 1.0) == 0.0
    assert eos.separation_density(m.params, 1000.0) == pytest.approx(r_cut, rel=1e-12)
    # no cut-off: tension without limit, separation never reached
    free = preset("table1")
    assert free.tension_cutoff is None
    assert free.pressure(500.0) == pytest.approx(-125e6)
    assert eos.separation_density(free.params, 1000.0) == 0.0


# ----------------------------------------------------------------------------------------
# the sand loading curve (reconstruction): formulas and C1 joints
# ----------------------------------------------------------------------------------------
def test_sand_loading_curve_matches_reconstructed_formulas():
    m = material("sand")
    rho0, M, n = 1760.0, 2.1e9, 1.8
    A, B = 500.0, 2.41
    for rho in (1765.0, 1800.0, 1850.0):
        eps = 1 - rho0 / rho
        assert m.loading_pressure(rho) == pytest.approx(M * eps**n, rel=1e-12)
    for rho in (2150.0, 2300.0, 2800.0):
        eps = 1 - rho0 / rho
        assert m.loading_pressure(rho) == pytest.approx(rho0 * A**2 * eps / (1 - B * eps) ** 2, rel=1e-12)
    assert m.loading_pressure(1700.0) == 0.0
    assert m.max_density == pytest.approx(rho0 / (1 - 1 / B))


@pytest.mark.parametrize("joint", ["compaction_density", "hugoniot_density"])
def test_sand_loading_curve_is_C1_at_joints(joint):
    m = material("sand")
    r = getattr(m.spec, joint)
    d = 1e-7 * r
    p_minus, p_plus = m.loading_pressure(r - d), m.loading_pressure(r + d)
    assert p_plus - p_minus == pytest.approx(m.sound_speed(r, r) ** 2 * 2 * d, rel=1e-4)
    c2_minus, c2_plus = m.sound_speed(r - d, r - d) ** 2, m.sound_speed(r + d, r + d) ** 2
    assert c2_minus == pytest.approx(c2_plus, rel=1e-5)
    # one-sided finite-difference slopes agree (C1, not only matching c^2 values)
    # (second-order one-sided stencils, each using one piece of the curve only)
    h = 1e-4 * r
    P = m.loading_pressure
    left = (3 * P(r) - 4 * P(r - h) + P(r - 2 * h)) / (2 * h)
    right = (-3 * P(r) + 4 * P(r + h) - P(r + 2 * h)) / (2 * h)
    assert left == pytest.approx(right, rel=1e-5)
    assert left == pytest.approx(m.sound_speed(r, r) ** 2, rel=1e-5)


def test_sand_at_rest_linearized_speed():
    m = material("sand")
    rho0 = m.reference_density
    # zero initial slope of the power law: c = 0, a = sqrt(4G/(3 rho0)) on loading
    assert m.sound_speed(rho0, rho0) == 0.0
    a = m.longitudinal_speed(rho0, rho0)
    assert a == pytest.approx(math.sqrt(4 * 100e6 / (3 * 1760.0)), rel=1e-12)
    assert a == pytest.approx(275.24, abs=0.01)
    assert m.longitudinal_speed(rho0) == a  # default compaction memory of a fresh state


# ----------------------------------------------------------------------------------------
# closed forms of the other kinds
# ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name,A,B", [("hugoniot-murnaghan", 500.0, 2.41),
                                      ("hugoniot-reversible", 5350.0, 1.34),
                                      ("sand", 500.0, 2.41)])
def test_hugoniot_satisfies_rankine_hugoniot(name, A, B):
    """From rest (rho0, p = 0): rho0 D = rho (D - u), p = rho0 D u  =>  D = A + B u."""
    m = material(name)
    rho0 = m.reference_density
    start = m.spec.hugoniot_density if m.spec.eos == "sand" else 1.02 * rho0
    for rho in np.linspace(start, 0.98 * m.max_density, 12):
        p = m.loading_pressure(rho)
        eps = 1 - rho0 / rho
        D = math.sqrt(p / (rho0 * eps))
        u = D * eps
        assert p == pytest.approx(rho0 * D * u, rel=1e-12)
        assert D == pytest.approx(A + B * u, rel=1e-10)


def test_hugoniot_in_tension_is_monotone():
    m = material("hugoniot-reversible")  # no tension cut-off
    rho = np.linspace(0.3 * m.reference_density, m.reference_density, 301)
    pc2 = np.array([eos.pressure_c2(m.params, r, r) for r in rho])
    assert np.all(np.diff(pc2[:, 0]) > 0.0)
    assert np.all(pc2[:, 1] >= 0.0)


def test_power_and_polytropic_closed_forms():
    pw = material("power-linear-unload")
    for rho in (2100.0, 2500.0):
        assert pw.loading_pressure(rho) == pytest.approx(1e9 * ((rho / 2000.0) ** 4 - 1), rel=1e-12)
    tnt = material("tnt-products")
    for rho in (100.0, 800.0, 1600.0):
        assert tnt.pressure(rho) == pytest.approx(12e9 * (rho / 1600.0) ** 3, rel=1e-12)
        assert tnt.sound_speed(rho) ** 2 == pytest.approx(3 * tnt.pressure(rho) / rho, rel=1e-12)


# ----------------------------------------------------------------------------------------
# the table EOS
# ----------------------------------------------------------------------------------------
def test_table_reproduces_its_knots():
    m = material("table-linear-unload-table")
    for d, p in zip(SAND_LIKE_TABLE["loading_density"], SAND_LIKE_TABLE["loading_pressure"]):
        assert m.loading_pressure(d) == pytest.approx(p, abs=1e-6)


def test_table_from_linear_eos_reproduces_it_everywhere():
    K, rho0 = 250e6, 1000.0
    lin = build_material(MaterialSpec(reference_density=rho0, eos="linear", bulk_modulus=K))
    knots = [1000.0, 1050.0, 1130.0, 1200.0, 1360.0, 1500.0]
    tab = build_material(MaterialSpec(reference_density=rho0, eos="table", loading_density=knots,
                                      loading_pressure=[lin.pressure(r) for r in knots]))
    for rho in np.linspace(900.0, 1700.0, 77):  # in between and on the linear extensions
        assert tab.pressure(rho) == pytest.approx(lin.pressure(rho), rel=1e-9, abs=1e-3)
        assert tab.sound_speed(rho) == pytest.approx(500.0, rel=1e-9)


def test_table_from_smooth_curve_converges_to_it():
    tnt = material("tnt-products")
    knots = list(np.linspace(200.0, 1600.0, 57))
    tab = build_material(MaterialSpec(reference_density=1600.0, eos="table", loading_density=knots,
                                      loading_pressure=[tnt.pressure(r) for r in knots]))
    rho = np.linspace(210.0, 1590.0, 301)
    assert np.max(np.abs(tab.pressure(rho) / tnt.pressure(rho) - 1)) < 1e-3


def test_table_extends_linearly_beyond_its_ends():
    m = material("table-murnaghan")
    # beyond the last knot: p = p_n + m_n (rho - rho_n) with constant slope m_n
    c2_end = m.sound_speed(1400.0, 1400.0) ** 2
    for d in (10.0, 100.0):
        assert m.pressure(1400.0 + d, 1400.0 + d) == pytest.approx(300e6 + c2_end * d, rel=1e-12)
        assert m.sound_speed(1400.0 + d, 1400.0 + d) ** 2 == pytest.approx(c2_end, rel=1e-12)


# ----------------------------------------------------------------------------------------
# presets against the paper
# ----------------------------------------------------------------------------------------
def test_steel_preset_moduli():
    m = preset("steel")
    E, nu = 200e9, 0.3
    K = E / (3 * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    assert m.params[L.P1] == pytest.approx(K, rel=1e-12)
    assert m.shear_modulus == pytest.approx(mu, rel=1e-12)
    assert m.sound_speed(7800.0) == pytest.approx(math.sqrt(K / 7800.0), rel=1e-12)
    assert m.longitudinal_speed(7800.0) == pytest.approx(math.sqrt((K + 4 * mu / 3) / 7800.0), rel=1e-12)
    assert m.yield_stress(0.0) == 1200e6 and m.yield_stress(5e9) == 1200e6


def test_tnt_products_preset():
    m = preset("tnt-products")
    assert m.pressure(1600.0) == pytest.approx(12e9, rel=1e-12)
    assert m.shear_modulus == 0.0
    # (gamma - 1) rho Q with Q = 3.75 MJ/kg
    assert (3.0 - 1.0) * 1600.0 * 3.75e6 == pytest.approx(m.pressure(1600.0))


def test_table1_preset():
    m = preset("table1")
    assert m.pressure(1360.0) == pytest.approx(90e6, rel=1e-12)
    assert m.pressure(1000.0) == 0.0
    assert m.sound_speed(1000.0) == pytest.approx(500.0)
    assert m.longitudinal_speed(1000.0) == pytest.approx(math.sqrt(250e6 / 1000 + 4 * 150e6 / 3000), rel=1e-12)
    # the elastic head of the left fan of Table 1 is at x1 = -0.63013 (t = 1 ms)
    assert m.longitudinal_speed(1360.0) == pytest.approx(630.13, abs=0.005)
    assert m.yield_stress(-50e6) == m.yield_stress(90e6) == 15e6


def test_sand_preset_constants():
    sp = preset_spec("sand")
    assert (sp.reference_density, sp.grain_density) == (1760.0, 2650.0)
    assert (sp.power_modulus, sp.power_exponent) == (2.1e9, 1.8)
    assert (sp.hugoniot_c0, sp.hugoniot_slope) == (500.0, 2.41)
    assert (sp.compaction_density, sp.hugoniot_density) == (1860.0, 2150.0)
    assert (sp.interpolation_alpha, sp.interpolation_beta, sp.gamma_c, sp.gamma_p) == (0.06, 0.06, 3.0, 4.0)
    assert sp.unloading_sound_speed == 350.0 and sp.unloading_exponent == sp.gamma_p
    assert (sp.shear_modulus, sp.yield_cohesion, sp.yield_slope) == (100e6, 0.5e6, 1.25)
    assert sp.tension_cutoff == 0.0


def test_every_preset_builds_and_overrides_validate():
    for name in PRESETS:
        m = preset(name)
        assert m.params.dtype == np.float64 and m.params.flags.c_contiguous
    assert preset("sand", shear_modulus="80 MPa").shear_modulus == 80e6
    with pytest.raises(KeyError, match="unknown material preset"):
        preset("clay")


# ----------------------------------------------------------------------------------------
# strength: Y(p)
# ----------------------------------------------------------------------------------------
def test_yield_none_elastic_mises():
    assert preset("tnt-products").yield_stress(1e9) == 0.0
    el = material("power-linear-unload")
    assert el.yield_stress(0.0) >= 1e299 and el.yield_stress(1e9) >= 1e299  # no yield
    assert el.shear_modulus == 50e6
    ms = preset("table1")
    assert np.all(ms.yield_stress(np.array([-1e8, 0.0, 1e8])) == 15e6)


def test_yield_grigoryan_pressure_dependent():
    m = preset("sand")
    b, k = 0.5e6, 1.25
    for p in (0.0, 1e6, 10e6, 150e6):
        assert m.yield_stress(p) == pytest.approx(b + k * p, rel=1e-12)
    # no shear strength in tension: Y = max(0, b + k p) vanishes from p = -b/k on
    assert m.yield_stress(-b / k) == pytest.approx(0.0, abs=1e-6)
    for p in (-b / k - 1.0, -1e6, -1e9):
        assert m.yield_stress(p) == 0.0
    assert 0.0 < m.yield_stress(-0.1e6) < b
    # with a cap
    capped = material("hugoniot-murnaghan")
    assert capped.yield_stress(100e6) == pytest.approx(b + k * 100e6)
    assert capped.yield_stress(1e9) == 200e6


# ----------------------------------------------------------------------------------------
# validation: clear errors that name the field
# ----------------------------------------------------------------------------------------
def _spec_error(match, **kw):
    with pytest.raises((ValueError, ValidationError), match=match):
        MaterialSpec(**kw)


def test_negative_density_is_rejected():
    _spec_error("reference_density", reference_density=-1000.0, eos="linear", bulk_modulus=1e9)
    _spec_error("reference_density", reference_density=0.0, eos="linear", bulk_modulus=1e9)


def test_poisson_ratio_one_half_is_rejected():
    with pytest.raises(ValidationError, match="poisson_ratio"):
        preset_spec("steel", poisson_ratio=0.5)


def test_non_monotone_table_is_rejected():
    _spec_error("loading_pressure", reference_density=1000.0, eos="table",
                loading_density=[1000.0, 1100.0, 1200.0], loading_pressure=[0.0, 2e7, 1e7])
    _spec_error("loading_density", reference_density=1000.0, eos="table",
                loading_density=[1000.0, 1200.0, 1100.0], loading_pressure=[0.0, 1e7, 2e7])
    _spec_error("loading_density.*loading_pressure", reference_density=1000.0, eos="table",
                loading_density=[1000.0, 1200.0], loading_pressure=[0.0, 1e7, 2e7])


def test_missing_parameters_are_named():
    _spec_error("bulk_modulus", reference_density=1000.0, eos="linear")
    _spec_error("bulk_modulus", reference_density=1000.0, eos="power", exponent=3.0)
    _spec_error("yield_stress", reference_density=1000.0, eos="linear", bulk_modulus=1e9,
                strength="mises", shear_modulus=1e8)
    _spec_error("shear_modulus", reference_density=1000.0, eos="linear", bulk_modulus=1e9,
                strength="mises", yield_stress=1e6)
    _spec_error("unloading_exponent", reference_density=1000.0, eos="linear", bulk_modulus=1e9,
                unloading="murnaghan", unloading_sound_speed=100.0)
    _spec_error("unloading_sound_speed", reference_density=1000.0, eos="linear", bulk_modulus=1e9,
                unloading="linear")


def test_parameter_not_used_by_the_kind_is_rejected():
    _spec_error("exponent", reference_density=1000.0, eos="linear", bulk_modulus=1e9, exponent=2.0)
    _spec_error("shear_modulus", reference_density=1000.0, eos="linear", bulk_modulus=1e9,
                shear_modulus=1e8)  # strength = "none" takes no shear modulus
    _spec_error("yield_cap", **{**PRESETS["table1"], "yield_cap": 1e8})
    _spec_error("unloading_exponent", **{**PRESETS["sand"], "unloading": "linear"})
    _spec_error("bulk_modulus", **{**PRESETS["sand"], "bulk_modulus": 1e9})
    _spec_error("extra|bulk_moduls", reference_density=1000.0, eos="linear", bulk_moduls=1e9)  # typo


def test_both_young_poisson_and_bulk_modulus_is_rejected():
    with pytest.raises(ValidationError, match="youngs_modulus.*bulk_modulus"):
        preset_spec("steel", bulk_modulus=160e9)
    with pytest.raises(ValidationError, match="youngs_modulus.*poisson_ratio"):
        preset_spec("steel", poisson_ratio=None)


def test_unloading_needs_exactly_one_speed_source():
    _spec_error("unloading_sound_speed", **{**SAND_LIKE_TABLE, "unloading_sound_speed": 300.0})
    _spec_error("unloading_table_density.*unloading_table_speed",
                **{**SAND_LIKE_TABLE, "unloading_table_speed": None})


def test_unloading_table_softer_than_loading_is_rejected():
    spec = MaterialSpec(**{**SAND_LIKE_TABLE, "unloading_table_speed": [500.0, 600.0, 1800.0]})
    with pytest.raises(ValueError, match=r"unloading_table_speed .* at rho\* = .* below the loading sound speed"):
        build_material(spec)


def _stiffer_everywhere(m, rho_stars):
    # C_u(rho*), the speed at the top of the unloading branch, against c_L(rho*)
    return all(math.sqrt(eos.unloading_speed2(m.params, rs)) >= math.sqrt(eos.loading(m.params, rs)[1])
               for rs in rho_stars)


def test_unloading_table_softer_between_knots_is_rejected_or_absent():
    spec = MaterialSpec(**{**SAND_LIKE_TABLE, "unloading_table_density": [1800.0, 2300.0],
                           "unloading_table_speed": [290.0, 1540.0]})  # both knots stiffer than loading
    try:
        m = build_material(spec)
    except ValueError:
        return
    assert _stiffer_everywhere(m, np.linspace(1765.0, 2400.0, 161))


def test_unloading_table_softer_beyond_last_knot_is_rejected_or_absent():
    try:
        m = preset("sand", unloading_sound_speed=None, unloading_table_density=[1800.0, 2150.0],
                   unloading_table_speed=[600.0, 1300.0])
    except ValueError:
        return
    assert _stiffer_everywhere(m, np.linspace(1770.0, 0.98 * m.max_density, 61))


def test_sand_densities_are_checked():
    with pytest.raises(ValidationError, match="hugoniot_density"):
        preset_spec("sand", hugoniot_density=3100.0)  # limit rho0/(1 - 1/B) = 3008 kg/m^3
    with pytest.raises(ValidationError, match="compaction_density"):
        preset_spec("sand", compaction_density=2200.0)
    with pytest.raises(ValueError, match="not monotone"):
        preset("sand", compaction_density=1770.0, hugoniot_density=2900.0)


def test_field_ranges():
    _spec_error("exponent", reference_density=1000.0, eos="power", bulk_modulus=1e9, exponent=-1.0)
    _spec_error("gamma", reference_density=1000.0, eos="polytropic", state_pressure=1e9, gamma=1.0)
    _spec_error("yield_slope", **{**PRESETS["sand"], "yield_slope": -0.1})
    _spec_error("eos", reference_density=1000.0, eos="ideal-gas")


# ----------------------------------------------------------------------------------------
# units at the boundary
# ----------------------------------------------------------------------------------------
def test_unit_strings_convert():
    assert to_si("1.36 g/cm^3", "density") == pytest.approx(1360.0)
    assert to_si("250 MPa", "pressure") == pytest.approx(250e6)
    assert to_si("2.41", "dimensionless") == 2.41
    assert to_si(500, "velocity") == 500.0
    sp = MaterialSpec(reference_density="1 g/cm^3", eos="linear", bulk_modulus="250 MPa",
                      strength="mises", shear_modulus="0.15 GPa", yield_stress="15 MPa",
                      tension_cutoff="-1 bar")
    assert (sp.reference_density, sp.bulk_modulus, sp.shear_modulus, sp.yield_stress) == \
        pytest.approx((1000.0, 250e6, 150e6, 15e6))
    assert sp.tension_cutoff == pytest.approx(-1e5)
    tab = MaterialSpec(reference_density=1000.0, eos="table",
                       loading_density=["1 g/cm^3", "1.2 g/cm^3"], loading_pressure=["0 MPa", "0.05 GPa"])
    assert tab.loading_density == pytest.approx([1000.0, 1200.0])
    assert tab.loading_pressure == pytest.approx([0.0, 50e6])
    assert preset_spec("sand", unloading_sound_speed="0.35 km/s").unloading_sound_speed == pytest.approx(350.0)


def test_wrong_dimension_is_an_error():
    with pytest.raises(UnitError, match="density"):
        to_si("250 MPa", "density")
    with pytest.raises(UnitError):
        to_si("fast", "velocity")
    with pytest.raises(ValidationError, match="reference_density"):
        MaterialSpec(reference_density="250 MPa", eos="linear", bulk_modulus=1e9)
    with pytest.raises(ValidationError, match="bulk_modulus"):
        MaterialSpec(reference_density=1000.0, eos="linear", bulk_modulus="1.36 g/cm^3")
    with pytest.raises(ValidationError, match="loading_pressure"):
        MaterialSpec(reference_density=1000.0, eos="table", loading_density=[1000.0, 1100.0],
                     loading_pressure=["0 MPa", "3 m/s"])


# ----------------------------------------------------------------------------------------
# the calibration example of docs/models.md is a valid material
# ----------------------------------------------------------------------------------------
def test_docs_table_example_builds():
    if not DOCS.exists():
        pytest.skip("docs/models.md not present")
    blocks = re.findall(r"```toml\n(.*?)```", DOCS.read_text(), flags=re.S)
    found = 0
    for text in blocks:
        doc = tomllib.loads(text)
        for name, spec in doc.get("materials", {}).items():
            spec = dict(spec)
            base = spec.pop("preset", None)
            sp = preset_spec(base, **spec) if base else MaterialSpec(**spec)
            m = build_material(sp, name=name)
            found += 1
            if m.spec.eos == "table" and m.has_memory:
                rs = m.spec.loading_density[-2]
                assert m.sound_speed(rs * (1 - 1e-9), rs) >= m.sound_speed(rs, rs)
    assert found >= 1


def test_a_material_with_no_sound_speed_at_rest_is_refused_naming_it():
    # the sand's loading curve p = M eps^1.8 has zero slope at rho0: without a shear modulus the
    # linearized decay of steel striking it carried no stress and the nonlinear one divided by zero
    with pytest.raises(ValueError, match=r"longitudinal sound speed at reference_density 1760 kg/m\^3 is 0"):
        preset("sand", strength={"kind": "none"})
    # the same EOS with a shear modulus has a = sqrt(4 mu / (3 rho0)) at rest, and builds
    m = preset("sand", strength={"kind": "elastic", "shear_modulus": 1e8})
    assert m.longitudinal_speed(1760.0) == pytest.approx(math.sqrt(4e8 / (3 * 1760.0)), rel=1e-12)


def test_a_case_with_a_material_of_no_sound_speed_is_refused_before_any_output(tmp_path, capsys):
    from soilshock.cli import main

    case = tmp_path / "case.toml"
    text = (EXAMPLES / "rod_impact" / "fig4.toml").read_text().replace('soil_material = "sand"',
                                                                      'soil_material = "loose"')
    case.write_text(text + '\n[materials.loose]\npreset = "sand"\nstrength = { kind = "none" }\n')
    for cmd in ("validate", "run"):
        assert main([cmd, str(case), "--out", str(tmp_path / "out")] if cmd == "run" else [cmd, str(case)]) == 2
        err = capsys.readouterr().err
        assert "materials.loose" in err and "sound speed" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()
