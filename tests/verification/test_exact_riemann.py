"""Verification of the exact elastoplastic decay solver (the project's oracle).

Checks against: the paper's Table 1 with the seed-notes errata, closed forms
of the linear Table 1 medium, the Rankine-Hugoniot relations (2.9), the
characteristics (2.4), mirror symmetry, an independent barotropic
gas-dynamics solution (mu = 0), acoustics (small amplitude), the composite /
overdriven shock structure, and sand impact and separation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from soilshock.materials import MaterialSpec, build_material, preset
from soilshock.riemann import exact as exact_module
from soilshock.riemann.exact import solve_exact, solve_exact_boundary, solve_exact_wall
from soilshock.riemann.solution import SideState

MPA = 1e6
T_MS = 1e-3  # Table 1 is at t = 1 ms, x in metres (r0 = 1 m)

K, MU, Y0, RHO0 = 250e6, 150e6, 15e6, 1000.0   # the Table 1 medium


@pytest.fixture(scope="module")
def table1_solution(table1):
    left = SideState.from_stress(table1, 1360.0, -100 * MPA)
    return solve_exact(left, SideState(1000.0), table1, table1)


@pytest.fixture(scope="module")
def gas():
    return build_material(MaterialSpec(reference_density=1.0, eos="polytropic", state_pressure=1e5,
                                       gamma=1.4, strength="none"), name="gas")


@pytest.fixture(scope="module")
def sand():
    return preset("sand")


def rel(a, b, floor=0.0):
    return abs(a - b) / max(abs(b), floor)


def shocks_and_states(sol):
    """(wave, state ahead/left, state right) for every shock of a solution."""
    return [(w, sol.plateaus[i], sol.plateaus[i + 1]) for i, w in enumerate(sol.waves) if w.kind == "shock"]


# ---------------------------------------------------------------------------
# 1. Table 1 (seed-notes table: errata 2 and 3 applied)
# ---------------------------------------------------------------------------
TABLE1_PLATEAUS = [  # p, sigma [MPa], u [m/s], s [MPa]
    (90.0, -100.0, 0.0, -10.0),
    (57.645, -47.645, 63.612, 10.0),
    (53.251, -43.251, 70.804, 10.0),
    (33.251, -43.251, 70.804, -10.0),
    (12.818, -22.818, 33.359, -10.0),
    (0.0, 0.0, 0.0, 0.0),
]
TABLE1_EDGES = [-0.63013, -0.57867, -0.43639, -0.42920, 0.070804, 0.55243, 0.68400]


def table1_edges(sol):
    w = sol.waves
    return [w[0].xi_min, w[0].xi_max, w[1].xi_min, w[1].xi_max, w[2].xi_min, w[3].xi_min, w[4].xi_min]


def test_table1_wave_structure(table1_solution):
    sol = table1_solution
    assert [(w.kind, w.label) for w in sol.waves] == [
        ("fan", "elastic fan"), ("fan", "plastic fan"), ("contact", "contact"),
        ("shock", "plastic shock"), ("shock", "elastic precursor")]
    assert not sol.separated


def test_table1_plateaus_match_seed_notes(table1_solution):
    sol = table1_solution
    assert len(sol.plateaus) == len(TABLE1_PLATEAUS)
    for pt, (p, sig, u, s) in zip(sol.plateaus, TABLE1_PLATEAUS):
        for got, want, abs_floor in ((pt.p / MPA, p, 1e-9), (pt.sigma / MPA, sig, 1e-9), (pt.u, u, 1e-9),
                                     (pt.s / MPA, s, 1e-9)):
            if want == 0.0:
                assert abs(got) < abs_floor
            else:
                assert rel(got, want) < 5e-3, (pt, p, sig, u, s)
    # the s values are exactly on the Mises limits +-(2/3) sigma_y
    for pt, (_, _, _, s) in zip(sol.plateaus[:-1], TABLE1_PLATEAUS[:-1]):
        assert pt.s == pytest.approx(s * MPA, rel=1e-12)


def test_table1_wave_positions(table1_solution):
    got = [xi * T_MS for xi in table1_edges(table1_solution)]
    for g, want in zip(got, TABLE1_EDGES):
        assert abs(g - want) < 2e-3, (got, TABLE1_EDGES)
    # and, much tighter, every printed digit of the seed-notes table
    for g, want in zip(got, TABLE1_EDGES):
        assert abs(g - want) < 1e-5


def test_table1_closed_forms(table1_solution):
    """The linear medium has closed forms: check the oracle to round-off against them."""
    sol = table1_solution
    c2 = K / RHO0                      # dp/drho of p = K (rho/rho0 - 1)
    a_l = math.sqrt(c2 + 4 * MU / (3 * 1360.0))
    assert sol.waves[0].xi_min == pytest.approx(-a_l, rel=1e-10)            # x1 = -a(rho1)
    # elastic unloading from s = -10 to +10 MPa: ln(rho1/rho) = 20 MPa / (4 mu / 3), eq. (2.7)
    rho2 = 1360.0 * math.exp(-2 * (2 / 3) * Y0 / (4 * MU / 3))
    assert sol.plateaus[1].rho == pytest.approx(rho2, rel=1e-12)
    u2 = quad(lambda r: math.sqrt(c2 + 4 * MU / (3 * r)) / r, rho2, 1360.0, epsabs=0, epsrel=1e-13)[0]
    assert sol.plateaus[1].u == pytest.approx(u2, rel=1e-11)                # (2.10), RW branch
    assert sol.waves[0].xi_max == pytest.approx(u2 - math.sqrt(c2 + 4 * MU / (3 * rho2)), rel=1e-9)
    assert sol.waves[1].xi_min == pytest.approx(u2 - math.sqrt(c2), rel=1e-9)   # x3 = u - c
    # plastic fan: a = c = const, u = u2 + c ln(rho2/R); its tail at U - c
    RL = sol.R_left
    assert sol.U == pytest.approx(u2 + math.sqrt(c2) * math.log(rho2 / RL), rel=1e-11)
    assert sol.waves[1].xi_max == pytest.approx(sol.U - math.sqrt(c2), rel=1e-9)
    # right side: precursor to the yield onset rho = rho0 exp(0.05), then the plastic shock
    rho_y = RHO0 * math.exp((2 / 3) * Y0 / (4 * MU / 3))
    assert sol.plateaus[4].rho == pytest.approx(rho_y, rel=1e-12)
    p_y = K * (rho_y / RHO0 - 1)
    sig_y = -(2 / 3) * Y0 - p_y
    D1 = math.sqrt(-sig_y / (1 / RHO0 - 1 / rho_y)) / RHO0            # m^2 = [sigma]/[1/rho]
    assert sol.waves[4].xi_min == pytest.approx(D1, rel=1e-12)
    u_y = math.sqrt(-sig_y * (1 / RHO0 - 1 / rho_y))                 # erratum 1, product form
    assert sol.plateaus[4].u == pytest.approx(u_y, rel=1e-12)


def test_table1_sampling_and_profile(table1_solution):
    sol = table1_solution
    for (a, b), pt in zip(zip([-1.0] + TABLE1_EDGES, TABLE1_EDGES + [1.0]), [0, None, 1, None, 2, 3, 4, 5]):
        if pt is None:
            continue
        mid = 0.5 * (a + b) / T_MS
        assert sol.sample(mid) == sol.plateaus[pt]
    prof = sol.profile(np.linspace(-1, 1, 41), T_MS)
    assert np.all(np.isfinite(prof["sigma"])) and prof["u"].max() == pytest.approx(sol.U, rel=1e-9)
    assert "elastic precursor" in sol.describe()


# ---------------------------------------------------------------------------
# 2. Rankine-Hugoniot relations (2.9) on every shock
# ---------------------------------------------------------------------------
def _rh_cases():
    t1, sand, steel, tnt = preset("table1"), preset("sand"), preset("steel"), preset("tnt-products")
    gas = build_material(MaterialSpec(reference_density=1.0, eos="polytropic", state_pressure=1e5, gamma=1.4,
                                      strength="none"))
    nonconvex = build_material(MaterialSpec(
        reference_density=1000.0, eos="table", loading_density=[1000, 1050, 1100, 1150, 1200, 1300, 1400],
        loading_pressure=[0, 50e6, 70e6, 80e6, 120e6, 300e6, 600e6], strength="none"))
    return {
        "table1": (SideState.from_stress(t1, 1360.0, -100 * MPA), SideState(1000.0), t1, t1),
        "table1-overdriven": (SideState(1000.0, u=1000.0), SideState(1000.0), t1, t1),
        "table1-weak": (SideState(1000.0, u=100.0), SideState(1000.0), t1, t1),
        "sand-impact": (SideState(1760.0), SideState(1760.0, u=-100.0), sand, sand),
        "sand-unloaded": (SideState(1900.0, rho_star=1950.0, u=50.0), SideState(1760.0), sand, sand),
        "steel-sand": (SideState(7800.0, u=300.0), SideState(1760.0), steel, sand),
        "tnt-sand": (SideState(1600.0), SideState(1760.0), tnt, sand),
        "gas-two-shock": (SideState(1.0, u=100.0), SideState(1.0, u=-100.0), gas, gas),
        "nonconvex-table": (SideState(1000.0, u=300.0), SideState(1000.0), nonconvex, nonconvex),
    }


RH_CASES = _rh_cases()


@pytest.mark.parametrize("name", list(RH_CASES))
def test_rankine_hugoniot_on_every_shock(name):
    left, right, ml, mr = RH_CASES[name]
    sol = solve_exact(left, right, ml, mr)
    shocks = shocks_and_states(sol)
    assert shocks, name
    for w, a, b in shocks:
        D = w.xi_min
        assert w.xi_max == D
        # (2.9): [rho] D - [rho u] = 0,  [rho u] D - [rho u^2 - sigma] = 0
        m_scale = max(a.rho * abs(D - a.u), b.rho * abs(D - b.u))
        mass = (b.rho - a.rho) * D - (b.rho * b.u - a.rho * a.u)
        assert abs(mass) <= 1e-12 * max(m_scale, a.rho * abs(D), b.rho * abs(D)), (name, w, a, b)
        mom = (b.rho * b.u - a.rho * a.u) * D - ((b.rho * b.u**2 - b.sigma) - (a.rho * a.u**2 - a.sigma))
        f_scale = max(abs(a.sigma), abs(b.sigma), a.rho * a.u**2, b.rho * b.u**2, a.rho * abs(a.u * D),
                      b.rho * abs(b.u * D))
        assert abs(mom) <= 1e-12 * f_scale, (name, w, a, b)
        # a real, compressive-or-expansive jump with a positive mass flux through it
        assert (b.rho - a.rho) != 0.0
    # contact: u and sigma continuous (2.12)
    for i, w in enumerate(sol.waves):
        if w.kind == "contact":
            a, b = sol.plateaus[i], sol.plateaus[i + 1]
            assert abs(a.u - b.u) <= 1e-9 * max(abs(a.u), 1.0)
            assert abs(a.sigma - b.sigma) <= 1e-12 * max(abs(a.sigma), 1.0)
            assert a.sigma == pytest.approx(sol.Sigma, rel=1e-12, abs=1e-6)


def test_admissibility_of_shocks(table1):
    """Lax conditions on the composite wave (right-going): the characteristic of the branch
    the shock runs on is slower ahead of it than the shock, and faster behind it."""
    sol = solve_exact(SideState(1000.0, u=100.0), SideState(1000.0), table1)
    right = [w for w in sol.waves if w.side == "right"]
    assert [w.label for w in right] == ["plastic shock", "elastic precursor"]
    plastic, precursor = right[0].xi_min, right[1].xi_min
    assert plastic < precursor
    behind_p, mid, ahead = sol.plateaus[-3], sol.plateaus[-2], sol.plateaus[-1]
    c = math.sqrt(K / RHO0)                     # plastic characteristic speed (Mises: a = c)
    assert mid.u + c < plastic < behind_p.u + c

    def a_el(rho):
        return math.sqrt(K / RHO0 + 4 * MU / (3 * rho))
    assert ahead.u + a_el(ahead.rho) < precursor < mid.u + a_el(mid.rho)


# ---------------------------------------------------------------------------
# 3. Contact continuity and fans on their characteristics (2.4)
# ---------------------------------------------------------------------------
def test_fans_lie_on_characteristics_table1(table1_solution):
    sol = table1_solution
    c2 = K / RHO0
    checked = 0
    for w in sol.waves:
        if w.kind != "fan":
            continue
        for xi in np.linspace(w.xi_min, w.xi_max, 9)[1:-1]:
            pt = w.profile(float(xi))
            elastic = w.label == "elastic fan"
            a = math.sqrt(c2 + 4 * MU / (3 * pt.rho)) if elastic else math.sqrt(c2)
            assert xi == pytest.approx(pt.u - a, rel=1e-9, abs=1e-9)
            # state on the deviator law of its piece: elastic (2.7) from rho1, or the tensile limit
            s_want = -10 * MPA - (4 * MU / 3) * math.log(pt.rho / 1360.0) if elastic else 10 * MPA
            assert pt.s == pytest.approx(s_want, rel=1e-10)
            assert pt.p == pytest.approx(K * (pt.rho / RHO0 - 1), rel=1e-12)
            # u from (2.10) by independent quadrature
            if elastic:
                u = quad(lambda r: math.sqrt(c2 + 4 * MU / (3 * r)) / r, pt.rho, 1360.0, epsrel=1e-13)[0]
            else:
                u = sol.plateaus[1].u + math.sqrt(c2) * math.log(sol.plateaus[1].rho / pt.rho)
            assert pt.u == pytest.approx(u, rel=1e-10)
            checked += 1
    assert checked == 14


def test_fan_on_characteristics_gas_and_sand(gas, sand):
    cases = [(solve_exact(SideState(1.0), SideState(0.125), gas), lambda pt: math.sqrt(1.4 * pt.p / pt.rho)),
             # compacted sand unloading elastically on its Murnaghan branch (rho* = 1950)
             (solve_exact(SideState(1900.0, u=-2.0, rho_star=1950.0), SideState(1900.0, u=2.0, rho_star=1950.0),
                          sand),
              lambda pt: math.sqrt(sand.sound_speed(pt.rho, 1950.0) ** 2 + 4 * sand.shear_modulus / (3 * pt.rho)))]
    for sol, speed in cases:
        fans = [w for w in sol.waves if w.kind == "fan"]
        assert fans
        for w in fans:
            sgn = -1 if w.side == "left" else 1
            for xi in np.linspace(w.xi_min, w.xi_max, 7)[1:-1]:
                pt = w.profile(float(xi))
                assert xi == pytest.approx(pt.u + sgn * speed(pt), rel=1e-9, abs=1e-9)
                assert sol.sample(float(xi)) == pt


# ---------------------------------------------------------------------------
# 4. Mirror symmetry
# ---------------------------------------------------------------------------
def _mirror(st: SideState) -> SideState:
    return SideState(rho=st.rho, u=-st.u, s=st.s, v=st.v, tau=-st.tau, rho_star=st.rho_star)


@pytest.mark.parametrize("name", ["table1", "steel-sand", "tnt-sand", "sand-unloaded", "nonconvex-table"])
def test_mirror_symmetry(name):
    left, right, ml, mr = RH_CASES[name]
    sol = solve_exact(left, right, ml, mr)
    mir = solve_exact(_mirror(right), _mirror(left), mr, ml)
    assert mir.Sigma == pytest.approx(sol.Sigma, rel=1e-11)
    assert mir.U == pytest.approx(-sol.U, rel=1e-9, abs=1e-9)
    assert (mir.R_left, mir.R_right) == pytest.approx((sol.R_right, sol.R_left), rel=1e-11)
    assert len(mir.waves) == len(sol.waves)
    for w, wm in zip(sol.waves, mir.waves[::-1]):
        assert wm.kind == w.kind and wm.label == w.label
        assert (wm.xi_min, wm.xi_max) == pytest.approx((-w.xi_max, -w.xi_min), rel=1e-9, abs=1e-9)
    for pt, pm in zip(sol.plateaus, mir.plateaus[::-1]):
        assert (pm.rho, pm.p, pm.s, pm.sigma) == pytest.approx((pt.rho, pt.p, pt.s, pt.sigma), rel=1e-10, abs=1e-6)
        assert pm.u == pytest.approx(-pt.u, rel=1e-9, abs=1e-9)
    # fan interiors too
    for w in sol.waves:
        if w.kind == "fan":
            xi = 0.37 * w.xi_min + 0.63 * w.xi_max
            a, b = sol.sample(xi), mir.sample(-xi)
            assert (b.rho, b.sigma) == pytest.approx((a.rho, a.sigma), rel=1e-9)
            assert b.u == pytest.approx(-a.u, rel=1e-9, abs=1e-9)


# ---------------------------------------------------------------------------
# 5. Fluid limit: an independent barotropic gas-dynamics solution
# ---------------------------------------------------------------------------
class BarotropicGas:
    """p = pH (rho/rho0)^gamma; rarefaction by the Riemann invariant, shock by [u]^2 = [p][1/rho]."""

    def __init__(self, pH, rho0, gamma):
        self.pH, self.rho0, self.g = pH, rho0, gamma

    def p(self, rho):
        return self.pH * (rho / self.rho0) ** self.g

    def rho(self, p):
        return self.rho0 * (p / self.pH) ** (1 / self.g)

    def c(self, rho):
        return math.sqrt(self.g * self.p(rho) / rho)

    def wave(self, rho1, P):
        """|u* - u1| sign-convention function f: U = u1 - f (left), U = u2 + f (right)."""
        p1, R = self.p(rho1), self.rho(P)
        if P > p1:
            return math.sqrt((P - p1) * (1 / rho1 - 1 / R))
        return 2 * (self.c(R) - self.c(rho1)) / (self.g - 1)

    def solve(self, rl, ul, rr, ur):
        P = brentq(lambda P: ur - ul + self.wave(rl, P) + self.wave(rr, P), 1e-12 * self.pH, 1e3 * self.pH,
                   xtol=1e-14, rtol=1e-15)
        U = ul - self.wave(rl, P)
        out = {"P": P, "U": U, "RL": self.rho(P), "RR": self.rho(P)}
        for side, r1, u1, sg in (("L", rl, ul, -1), ("R", rr, ur, 1)):
            R = self.rho(P)
            if P > self.p(r1):
                m = math.sqrt((P - self.p(r1)) / (1 / r1 - 1 / R))
                out[side] = ("shock", u1 + sg * m / r1)
            else:
                out[side] = ("fan", (u1 + sg * self.c(r1), U + sg * self.c(R)))
        return out

    def fan_density(self, rho1, u1, xi, sg):
        """Inside a centred fan: u + sg*c = xi and u - sg*2c/(g-1) = u1 - sg*2c1/(g-1)."""
        J = u1 - sg * 2 * self.c(rho1) / (self.g - 1)
        c = sg * (xi - J) * (self.g - 1) / (self.g + 1)
        return brentq(lambda r: self.c(r) - c, 1e-12 * rho1, 1e3 * rho1, xtol=1e-15, rtol=1e-15)


@pytest.mark.parametrize("case", [
    (1.0, 0.0, 0.125, 0.0),        # shock tube: rarefaction left, shock right
    (1.0, 100.0, 1.0, -100.0),     # two shocks
    (2.0, -30.0, 0.5, 80.0),       # two rarefactions, asymmetric
])
def test_fluid_limit_matches_gas_dynamics(gas, case):
    rl, ul, rr, ur = case
    ref = BarotropicGas(1e5, 1.0, 1.4)
    want = ref.solve(rl, ul, rr, ur)
    sol = solve_exact(SideState(rl, u=ul), SideState(rr, u=ur), gas)
    assert -sol.Sigma == pytest.approx(want["P"], rel=1e-10)
    assert sol.U == pytest.approx(want["U"], rel=1e-9, abs=1e-9)
    assert sol.R_left == pytest.approx(want["RL"], rel=1e-10)
    assert sol.R_right == pytest.approx(want["RR"], rel=1e-10)
    left = [w for w in sol.waves if w.side == "left"]
    right = [w for w in sol.waves if w.side == "right"]
    assert len(left) == 1 and len(right) == 1
    for w, (kind, speed), r1, u1, sg in ((left[0], want["L"], rl, ul, -1), (right[0], want["R"], rr, ur, 1)):
        assert w.kind == kind and w.label == kind
        if kind == "shock":
            assert w.xi_min == pytest.approx(speed, rel=1e-10)
        else:
            lo, hi = sorted(speed)
            assert (w.xi_min, w.xi_max) == pytest.approx((lo, hi), rel=1e-8)
            for xi in np.linspace(lo, hi, 6)[1:-1]:
                assert w.profile(float(xi)).rho == pytest.approx(ref.fan_density(r1, u1, xi, sg), rel=1e-9)


@pytest.mark.parametrize("gamma", [1.4, 3.0, 1.1])
def test_gas_expansion_into_vacuum(gamma):
    """Streams pulled apart faster than 2c/(gamma-1) leave a vacuum between two fronts."""
    g = build_material(MaterialSpec(reference_density=1.0, eos="polytropic", state_pressure=1e5, gamma=gamma,
                                    strength="none"))
    c = math.sqrt(gamma * 1e5)
    u = 1.2 * 2 * c / (gamma - 1)
    sol = solve_exact(SideState(1.0, u=-u), SideState(1.0, u=u), g)
    assert sol.separated
    assert sol.U == pytest.approx(-u + 2 * c / (gamma - 1), rel=1e-9)
    assert sol.U_right == pytest.approx(u - 2 * c / (gamma - 1), rel=1e-9)
    assert abs(sol.Sigma) < 1e-20 * 1e5
    assert [w.kind for w in sol.waves] == ["fan", "gap", "fan"]
    ref = BarotropicGas(1e5, 1.0, gamma)
    fan = sol.waves[0]
    assert fan.xi_min == pytest.approx(-u - c, rel=1e-12)
    for xi in np.linspace(fan.xi_min, 0.5 * (fan.xi_min + sol.U), 5)[1:]:
        assert fan.profile(float(xi)).rho == pytest.approx(ref.fan_density(1.0, -u, xi, -1), rel=1e-9)
    free = solve_exact_boundary(SideState(1.0), g, side="right")      # free surface of a gas: vacuum
    assert not free.separated and free.U == pytest.approx(2 * c / (gamma - 1), rel=1e-9)


# ---------------------------------------------------------------------------
# 6. Elastic small amplitude: acoustics to second order
# ---------------------------------------------------------------------------
def test_elastic_small_amplitude_is_acoustic():
    m1 = build_material(MaterialSpec(reference_density=1000.0, eos="linear", bulk_modulus=250e6,
                                     strength="elastic", shear_modulus=150e6), name="soft")
    m2 = build_material(MaterialSpec(reference_density=2500.0, eos="power", bulk_modulus=10e9, exponent=4.0,
                                     strength="elastic", shear_modulus=5e9), name="stiff")

    def state(mat, strain, u):
        rho = mat.reference_density * (1 + strain)
        return SideState(rho=rho, u=u, s=-(4 * mat.shear_modulus / 3) * math.log1p(strain))

    def errors(amp):
        left, right = state(m1, 0.8 * amp, 400 * amp), state(m2, -0.5 * amp, -900 * amp)
        z = []
        for st, mat in ((left, m1), (right, m2)):
            p = mat.pressure(st.rho)
            z.append((st.rho * mat.longitudinal_speed(st.rho), st.s - p))
        (z1, s1), (z2, s2) = z
        U_ac = (z1 * left.u + z2 * right.u + s2 - s1) / (z1 + z2)
        S_ac = (z2 * s1 + z1 * s2 + z1 * z2 * (right.u - left.u)) / (z1 + z2)
        sol = solve_exact(left, right, m1, m2)
        assert [w.label for w in sol.waves if w.kind != "contact"] in (["shock", "fan"], ["fan", "shock"],
                                                                       ["shock", "shock"], ["fan", "fan"])
        return abs(sol.U - U_ac), abs(sol.Sigma - S_ac), abs(U_ac)

    e1, f1, u1 = errors(2e-3)
    e2, f2, _ = errors(1e-3)
    e3, f3, _ = errors(5e-4)
    assert e1 < 1e-2 * u1                     # small: acoustics is a good approximation
    for a, b in ((e1, e2), (e2, e3), (f1, f2), (f2, f3)):
        assert a / b == pytest.approx(4.0, rel=0.05)


# ---------------------------------------------------------------------------
# 7. Overdriven vs composite compression
# ---------------------------------------------------------------------------
def test_weak_compression_has_precursor_and_plastic_shock(table1):
    sol = solve_exact(SideState(1000.0, u=100.0), SideState(1000.0), table1)
    labels = [w.label for w in sol.waves]
    assert labels == ["elastic precursor", "plastic shock", "contact", "plastic shock", "elastic precursor"]
    rho_y = RHO0 * math.exp((2 / 3) * Y0 / (4 * MU / 3))     # precursor state at the yield onset
    assert sol.plateaus[1].rho == pytest.approx(rho_y, rel=1e-12)
    assert sol.plateaus[1].s == pytest.approx(-(2 / 3) * Y0, rel=1e-12)
    assert sol.U == pytest.approx(50.0, rel=1e-12)


def test_strong_compression_is_one_overdriven_shock(table1):
    sol = solve_exact(SideState(1000.0, u=1000.0), SideState(1000.0), table1)
    assert [w.label for w in sol.waves] == ["shock", "contact", "shock"]
    weak = solve_exact(SideState(1000.0, u=100.0), SideState(1000.0), table1)
    # the single shock outruns the elastic precursor of the weak case
    assert sol.waves[-1].xi_min > weak.waves[-1].xi_min
    assert sol.plateaus[1].s == pytest.approx(-(2 / 3) * Y0, rel=1e-12)     # behind it: on the limit


def test_overdriving_threshold(table1):
    """Exactly where the plastic chord becomes as steep as the elastic one the two shocks merge."""
    rho_y = RHO0 * math.exp((2 / 3) * Y0 / (4 * MU / 3))
    sig_y = -(2 / 3) * Y0 - K * (rho_y / RHO0 - 1)
    slope = -sig_y / (1 / RHO0 - 1 / rho_y)                 # (rho0 D_precursor)^2
    # on the plastic branch sigma = -(2/3)Y - K(rho/rho0 - 1): solve for the density on the chord
    R = brentq(lambda r: (2 / 3) * Y0 + K * (r / RHO0 - 1) - slope * (1 / RHO0 - 1 / r), rho_y * 1.0001, 5000.0)
    u_star = math.sqrt(((2 / 3) * Y0 + K * (R / RHO0 - 1)) * (1 / RHO0 - 1 / R))
    below = solve_exact(SideState(1000.0, u=2 * u_star * 0.98), SideState(1000.0), table1)
    above = solve_exact(SideState(1000.0, u=2 * u_star * 1.02), SideState(1000.0), table1)
    assert len(below.waves) == 5 and len(above.waves) == 3


# ---------------------------------------------------------------------------
# 8. Sand: impact and separation
# ---------------------------------------------------------------------------
def test_sand_impact(sand):
    sol = solve_exact(SideState(1760.0), SideState(1760.0, u=-100.0), sand)
    assert not sol.separated
    assert sol.U == pytest.approx(-50.0, rel=1e-12)               # symmetric problem
    assert -60 * MPA < sol.Sigma < -30 * MPA
    assert math.isfinite(sol.R_left) and sol.R_left == pytest.approx(sol.R_right, rel=1e-12)
    for w in sol.waves:
        assert math.isfinite(w.xi_min) and math.isfinite(w.xi_max)
    for pt in sol.plateaus:
        assert abs(pt.s) <= (2 / 3) * sand.yield_stress(pt.p) * (1 + 1e-12)   # inside or on the surface


def test_sand_separates_when_pulled_apart(sand):
    sol = solve_exact(SideState(1760.0, u=-50.0), SideState(1760.0, u=50.0), sand)
    assert sol.separated
    gap = [w for w in sol.waves if w.kind == "gap"]
    assert len(gap) == 1 and gap[0].xi_min == sol.U and gap[0].xi_max == sol.U_right
    assert sol.U < sol.U_right
    # no tensile normal stress across the contact of a material with a cut-off at p = 0
    assert sol.Sigma == 0.0
    assert sol.sample(0.0).rho == 0.0                               # void
    assert all(math.isfinite(pt.rho) for pt in sol.plateaus)


def test_sand_at_rest_separates_under_any_pull(sand):
    """The cohesion b lets the deviator hold (2/3) b, but the contact carries no tension (p_cut = 0)."""
    sol = solve_exact(SideState(1760.0, u=-0.3), SideState(1760.0, u=0.3), sand)
    assert sol.separated and sol.Sigma == 0.0
    assert sol.U == pytest.approx(-0.3, abs=1e-12) and sol.U_right == pytest.approx(0.3, abs=1e-12)


def test_sand_reloading_from_unloaded_state(sand):
    """rho < rho*: reloading runs up the stiff unloading branch to rho*, then onto the loading curve."""
    left, right, ml, mr = RH_CASES["sand-unloaded"]
    sol = solve_exact(left, right, ml, mr)
    assert not sol.separated and sol.Sigma < 0
    assert sol.R_left > left.rho


# ---------------------------------------------------------------------------
# boundary forms, input checking, the sampling does not matter
# ---------------------------------------------------------------------------
def test_free_surface_and_wall(table1, table1_solution):
    left = SideState.from_stress(table1, 1360.0, -100 * MPA)
    free = solve_exact_boundary(left, table1, side="right", sigma_b=0.0)
    assert free.Sigma == 0.0 and not free.separated
    assert [w.label for w in free.waves] == ["elastic fan", "plastic fan", "boundary"]
    assert free.plateaus[-1].rho == 0.0                              # void beyond the face
    # the first two waves are those of the decay against the resting medium (same rarefaction curve)
    assert free.waves[0].xi_min == pytest.approx(table1_solution.waves[0].xi_min, rel=1e-12)
    a, b = free.plateaus[1], table1_solution.plateaus[1]
    assert (a.rho, a.u, a.p, a.s) == pytest.approx((b.rho, b.u, b.p, b.s), rel=1e-12)
    assert free.plateaus[2].p == pytest.approx(10 * MPA, rel=1e-10)  # sigma = 0 with s = +10 MPa
    assert free.U > table1_solution.U
    # the same medium as a left boundary: mirror image
    free_l = solve_exact_boundary(_mirror(left), table1, side="left")
    assert free_l.U == pytest.approx(-free.U, rel=1e-12)
    moving = SideState(1000.0, u=50.0, v=3.0, tau=1e6)
    wall = solve_exact_wall(moving, table1, side="right")
    assert wall.U == pytest.approx(0.0, abs=1e-9) and wall.T == pytest.approx(0.0, abs=1e-6)
    # free slip: T = 0, so the shear wave takes tau to 0: (2.11) T - tau1 = R b (V - v1)
    assert wall.V == pytest.approx(3.0 - 1e6 / math.sqrt(MU * wall.R_left), rel=1e-12)


def test_shear_by_2_14(table1):
    left = SideState(1000.0, v=2.0, tau=1e6)
    right = SideState(1000.0, v=-1.0, tau=-0.5e6)
    sol = solve_exact(left, right, table1)
    z = math.sqrt(MU * 1000.0)   # R b with b = sqrt(mu/R): no longitudinal waves here, R = rho
    assert sol.V == pytest.approx((z * 2.0 + z * -1.0 + -0.5e6 - 1e6) / (2 * z), rel=1e-12)
    assert sol.T == pytest.approx((z * z * (-3.0) + -0.5e6 * z + 1e6 * z) / (2 * z), rel=1e-12)
    assert [w.kind for w in sol.waves] == ["shear", "contact", "shear"]


@pytest.mark.parametrize("kw, match", [
    (dict(rho=0.0), "density must be positive"),
    (dict(rho=-5.0), "-5"),
    (dict(rho=1360.0, s=-20e6), "outside the yield surface"),
    (dict(rho=float("nan")), "finite"),
])
def test_bad_input_table1(table1, kw, match):
    with pytest.raises(ValueError, match=match):
        solve_exact(SideState(**kw), SideState(1000.0), table1)


def test_bad_input_beyond_limit_density(sand):
    with pytest.raises(ValueError, match="3100"):
        solve_exact(SideState(1760.0), SideState(3100.0), sand)
    with pytest.raises(ValueError, match="rho_star"):
        solve_exact(SideState(1900.0, rho_star=1800.0), SideState(1760.0), sand)


def test_independent_of_sampling(monkeypatch):
    """A non-convex EOS (fan + attached shock): refining the path sampling 4x changes nothing."""
    left, right, ml, mr = RH_CASES["nonconvex-table"]
    base = solve_exact(left, right, ml, mr)
    assert [w.kind for w in base.waves] == ["fan", "shock", "contact", "shock", "fan"]
    orig = exact_module._base_grid

    def finer(t_end):
        g = orig(t_end)
        return np.unique(np.concatenate([np.linspace(a, b, 5) for a, b in zip(g[:-1], g[1:])]))
    monkeypatch.setattr(exact_module, "_base_grid", finer)
    fine = solve_exact(left, right, ml, mr)
    assert fine.Sigma == pytest.approx(base.Sigma, rel=1e-12)
    assert fine.U == pytest.approx(base.U, rel=1e-12)
    for a, b in zip(base.waves, fine.waves):
        assert (b.xi_min, b.xi_max) == pytest.approx((a.xi_min, a.xi_max), rel=1e-10)
    # the fan ends on the characteristic of the shock it feeds (tangency of the chord)
    assert base.waves[0].xi_max == pytest.approx(base.waves[1].xi_min, rel=1e-8)
