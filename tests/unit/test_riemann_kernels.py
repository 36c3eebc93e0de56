"""Linearized and nonlinear decay kernels: twins, limits, symmetry, robustness."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from soilshock.materials import MaterialSpec, build_material, preset
from soilshock.riemann import SideState, boundary_vector, decay_vector, solve
from soilshock.riemann import state as Q
from soilshock.riemann.nonlinear import path_stress, wave_function
from soilshock.riemann.reference import _WavePath, linearized_ref, nonlinear_ref

from ..gas_dynamics import gas_riemann

TABLE1 = preset("table1")
SAND = preset("sand")
STEEL = preset("steel")
TNT = preset("tnt-products")
GAS = build_material(MaterialSpec(reference_density=1.0, eos="polytropic", state_pressure=1e5, gamma=1.4), "gas")

CASES = {
    "table1": (SideState.from_stress(TABLE1, 1360.0, -100e6), SideState(1000.0), TABLE1, TABLE1),
    "table1-shear": (SideState.from_stress(TABLE1, 1100.0, -30e6, v=3.0, tau=2e6),
                     SideState(1000.0, u=-20.0, v=-1.0, tau=-1e6), TABLE1, TABLE1),
    "sand-impact": (SideState(1760.0), SideState(1760.0, u=-300.0), SAND, SAND),
    "steel-on-sand": (SideState(7800.0, u=200.0), SideState(1760.0), STEEL, SAND),
    "products-sand": (SideState(1600.0), SideState(1760.0), TNT, SAND),
    "gas-tube": (SideState(1.0), SideState(0.125), GAS, GAS),
    "unloaded-sand": (SideState(1950.0, rho_star=2000.0, u=30.0), SideState(1900.0, rho_star=2050.0), SAND, SAND),
    "sand-unloading": (SideState(1900.0, u=-20.0, rho_star=1950.0), SideState(1900.0, u=20.0, rho_star=1950.0),
                       SAND, SAND),
}


def _close(a, b, rel, what):
    assert abs(a - b) <= rel * (abs(a) + abs(b)) + 1e-9, f"{what}: {a!r} vs {b!r}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_nonlinear_kernel_equals_reference_twin(name):
    left, right, ml, mr = CASES[name]
    k = decay_vector(left, right, ml, mr, "nonlinear")
    r = nonlinear_ref(left, right, ml, mr)
    assert int(k[Q.OUT_FLAG]) in (Q.FLAG_OK, Q.FLAG_SEPARATED)
    assert (int(k[Q.OUT_FLAG]) == Q.FLAG_SEPARATED) == r["separated"]
    scale_s = abs(r["Sigma"]) + abs(left.s) + abs(right.s) + ml.pressure(left.rho) + mr.pressure(right.rho)
    assert abs(k[Q.OUT_SIGMA] - r["Sigma"]) <= 1e-9 * scale_s
    for key, slot in (("U", Q.OUT_U), ("U_right", Q.OUT_UR), ("R_left", Q.OUT_RL), ("R_right", Q.OUT_RR),
                      ("V", Q.OUT_V), ("T", Q.OUT_T)):
        _close(k[slot], r[key], 1e-9, key)


@pytest.mark.parametrize("name", sorted(CASES))
def test_linearized_kernel_equals_reference_twin(name):
    left, right, ml, mr = CASES[name]
    k = decay_vector(left, right, ml, mr, "linearized")
    r = linearized_ref(left, right, ml, mr)
    for key, slot in (("U", Q.OUT_U), ("Sigma", Q.OUT_SIGMA), ("U_right", Q.OUT_UR), ("R_left", Q.OUT_RL),
                      ("R_right", Q.OUT_RR), ("V", Q.OUT_V), ("T", Q.OUT_T)):
        _close(k[slot], r[key], 1e-12, key)


def test_linearized_table1_is_the_papers_acoustic_answer():
    """seed-notes: the linearized decay of the Table 1 data gives Sigma ~ -43.9 MPa, U ~ 65.5 m/s."""
    left, right, ml, mr = CASES["table1"]
    sol = solve(left, right, ml, mr, "linearized")
    assert sol.Sigma / 1e6 == pytest.approx(-43.9, abs=0.05)
    assert sol.U == pytest.approx(65.5, abs=0.05)


@pytest.mark.parametrize("mat,rho,sig0", [(TABLE1, 1200.0, -60e6), (SAND, 1900.0, None), (STEEL, 7800.0, -1e8)])
def test_small_jumps_nonlinear_minus_linearized_is_second_order(mat, rho, sig0):
    """The two decays have second-order tangency at the initial point (sec. 2)."""
    errs = []
    for amp in (0.02, 0.01, 0.005):
        base = SideState(rho) if sig0 is None else SideState.from_stress(mat, rho, sig0)
        u_jump = amp * mat.longitudinal_speed(rho)
        left = SideState(base.rho, u=0.5 * u_jump, s=base.s, rho_star=base.rho_star)
        right = SideState(base.rho * (1 + 0.3 * amp), u=-0.5 * u_jump, s=base.s,
                          rho_star=None if not mat.has_memory else base.rho * (1 + 0.3 * amp))
        nl = solve(left, right, mat, mat, "nonlinear")
        li = solve(left, right, mat, mat, "linearized")
        errs.append(abs(nl.U - li.U) / u_jump)
    r1, r2 = errs[0] / errs[1], errs[1] / errs[2]
    # the difference is quadratic in the amplitude: relative to the jump it halves with it
    assert 1.8 < r1 < 2.2 and 1.8 < r2 < 2.2, errs


@pytest.mark.parametrize("solver", ["linearized", "nonlinear"])
@pytest.mark.parametrize("name", sorted(CASES))
def test_mirroring_the_states_mirrors_the_answer(solver, name):
    left, right, ml, mr = CASES[name]

    def mirror(s):  # x -> -x: u and tau = sigma_xy change sign, v and s do not
        return SideState(s.rho, -s.u, s.s, s.v, -s.tau, s.rho_star)

    a = decay_vector(left, right, ml, mr, solver)
    b = decay_vector(mirror(right), mirror(left), mr, ml, solver)
    sc = abs(a[Q.OUT_SIGMA]) + 1.0
    assert abs(a[Q.OUT_SIGMA] - b[Q.OUT_SIGMA]) <= 1e-9 * sc
    _close(a[Q.OUT_U], -b[Q.OUT_UR], 1e-9, "U")
    _close(a[Q.OUT_RL], b[Q.OUT_RR], 1e-9, "R")
    _close(a[Q.OUT_V], b[Q.OUT_V], 1e-9, "V")
    _close(a[Q.OUT_T], -b[Q.OUT_T], 1e-9, "T")


@pytest.mark.parametrize("rl,ul,rr,ur", [(1.0, 0.0, 0.125, 0.0), (1.0, 300.0, 1.0, -300.0), (0.5, -100.0, 1.0, 50.0),
                                         (2.0, 0.0, 1.0, 200.0)])
def test_fluid_limit_is_barotropic_gas_dynamics(rl, ul, rr, ur):
    """mu = 0: the nonlinear decay is the exact solution of barotropic gas dynamics."""
    kappa = GAS.pressure(1.0)
    P, U, RL, RR = gas_riemann(kappa, 1.4, rl, ul, rr, ur)
    sol = solve(SideState(rl, ul), SideState(rr, ur), GAS, GAS, "nonlinear")
    assert -sol.Sigma == pytest.approx(P, rel=1e-10)
    assert sol.U == pytest.approx(U, rel=1e-10, abs=1e-9)
    assert sol.R_left == pytest.approx(_gas_rho(kappa, P), rel=1e-10)


def _gas_rho(kappa, p):
    return (p / kappa) ** (1 / 1.4)


def test_vanishing_shear_modulus_tends_to_the_fluid():
    fluid = build_material(MaterialSpec(reference_density=1000.0, eos="linear", bulk_modulus=250e6), "f")
    left, right = SideState(1300.0), SideState(1000.0)
    ref = solve(left, right, fluid, fluid, "nonlinear")
    diffs = []
    for mu in (1e6, 1e5, 1e4):
        m = build_material(MaterialSpec(reference_density=1000.0, eos="linear", bulk_modulus=250e6,
                                        strength="elastic", shear_modulus=mu), "e")
        diffs.append(abs(solve(left, right, m, m, "nonlinear").U - ref.U))
    assert diffs[0] > diffs[1] > diffs[2] and diffs[2] < 1e-3 * ref.U


@pytest.mark.parametrize("solver", ["linearized", "nonlinear"])
def test_wall_and_free_surface(solver):
    st_ = SideState.from_stress(TABLE1, 1200.0, -55e6, u=40.0, v=2.0, tau=1e6)
    for side in ("left", "right"):
        w = boundary_vector(st_, TABLE1, side, "wall", solver)
        assert w[Q.OUT_U] == 0.0 and w[Q.OUT_T] == 0.0
        f = boundary_vector(st_, TABLE1, side, "free", solver)
        assert f[Q.OUT_SIGMA] == 0.0 and f[Q.OUT_T] == 0.0
    # free surface of a medium on the left: the left wave taken to Sigma = 0
    f = boundary_vector(st_, TABLE1, "right", "free", solver)
    if solver == "nonlinear":
        path = _WavePath(st_, TABLE1)
        R = path.density(0.0)
        assert f[Q.OUT_U] == pytest.approx(st_.u - path.f(R), rel=1e-10)
        assert f[Q.OUT_RL] == pytest.approx(R, rel=1e-10)
    else:
        z = 1200.0 * TABLE1.longitudinal_speed(1200.0)
        sig = st_.s - TABLE1.pressure(1200.0)
        assert f[Q.OUT_U] == pytest.approx(st_.u - sig / z, rel=1e-12)
    # prescribed stress equals the two-sided decay against a medium that holds that stress rigidly
    s = boundary_vector(st_, TABLE1, "right", "stress", solver, stress=-20e6)
    assert s[Q.OUT_SIGMA] == -20e6


def test_sand_cannot_be_pulled():
    """No tension: sand pulled apart separates with Sigma = 0 (cut-off p = 0)."""
    for solver in ("linearized", "nonlinear"):
        sol = solve(SideState(1760.0, u=-10.0), SideState(1760.0, u=10.0), SAND, SAND, solver)
        assert sol.separated and sol.Sigma == 0.0 and sol.U <= sol.U_right
        f = boundary_vector(SideState(1800.0, u=-5.0), SAND, "left", "stress", solver, stress=1e6)
        assert int(f[Q.OUT_FLAG]) == Q.FLAG_SEPARATED and f[Q.OUT_SIGMA] == 0.0


# ------------------------------------------------------------------ properties
MATS = {"table1": TABLE1, "sand": SAND, "steel": STEEL, "tnt": TNT, "gas": GAS}


@st.composite
def side_states(draw):
    name = draw(st.sampled_from(sorted(MATS)))
    m = MATS[name]
    rho0 = m.reference_density
    lo, hi = (0.2, 3.0) if name in ("gas", "tnt") else (0.9, 1.3)
    rho = rho0 * draw(st.floats(lo, hi))
    if m.max_density < math.inf:
        rho = min(rho, 0.999 * m.max_density)
    rho_star = None
    if m.has_memory:
        rho = max(rho, rho0)
        rho_star = rho * draw(st.floats(1.0, 1.15))
    p = m.pressure(rho, rho_star)
    ylim = (2 / 3) * min(m.yield_stress(p), 1e12)
    s = draw(st.floats(-1.0, 1.0)) * ylim if m.shear_modulus > 0 else 0.0
    u = draw(st.floats(-800.0, 800.0))
    v = draw(st.floats(-50.0, 50.0))
    tau = draw(st.floats(-1.0, 1.0)) * ylim / 2
    return SideState(rho, u, s, v, tau, rho_star), m


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(side_states(), side_states(), st.sampled_from(["linearized", "nonlinear"]))
def test_random_states_give_finite_consistent_answers(a, b, solver):
    (left, ml), (right, mr) = a, b
    out = decay_vector(left, right, ml, mr, solver)  # raises RiemannError on failure
    assert np.all(np.isfinite(out))
    assert out[Q.OUT_RL] > 0 and out[Q.OUT_RR] > 0
    assert out[Q.OUT_U] <= out[Q.OUT_UR] + 1e-9 * (1 + abs(out[Q.OUT_U]))
    if solver == "nonlinear":
        # the contact state lies on both wave curves (2.10)
        sig = out[Q.OUT_SIGMA]
        for st_, m, R, sign, Uc in ((left, ml, out[Q.OUT_RL], -1, out[Q.OUT_U]),
                                    (right, mr, out[Q.OUT_RR], 1, out[Q.OUT_UR])):
            rs = st_.memory(m)
            s_path, _ = path_stress(m.params, st_.rho, st_.s, rs, R)
            f, _ = wave_function(m.params, st_.rho, st_.s, rs, R)
            # the inversion's tolerance is relative to the side's stiffness rho a^2 (steel: 1e11 Pa)
            sc = abs(sig) + abs(st_.s) + abs(m.pressure(st_.rho, rs)) + st_.rho * m.longitudinal_speed(st_.rho, rs) ** 2
            if int(out[Q.OUT_FLAG]) == Q.FLAG_OK or s_path <= sig + 1e-6 * sc:
                assert abs(s_path - sig) <= 1e-10 * sc or int(out[Q.OUT_FLAG]) == Q.FLAG_SEPARATED
            if int(out[Q.OUT_FLAG]) == Q.FLAG_OK:
                assert abs((st_.u + sign * f) - Uc) <= 1e-7 * (abs(st_.u) + abs(f) + 1.0)


@pytest.mark.parametrize("name", ["table1", "gas-tube", "sand-unloading"])
def test_sampled_fans_lie_on_their_characteristics(name):
    """Inside a fan of the nonlinear decay xi = u -/+ a, and the fan joins its plateaus."""
    left, right, ml, mr = CASES[name]
    sol = solve(left, right, ml, mr, "nonlinear")
    fans = [w for w in sol.waves if w.kind == "fan"]
    assert fans
    for w in fans:
        sign, st_, m = (-1, left, ml) if w.side == "left" else (1, right, mr)
        for xi in np.linspace(w.xi_min, w.xi_max, 9):
            pt = sol.sample(float(xi))
            a = m.longitudinal_speed(pt.rho, st_.memory(m))
            assert pt.u + sign * a == pytest.approx(xi, rel=1e-9, abs=1e-6)
        inner = sol.sample(w.xi_max if sign < 0 else w.xi_min)
        star = sol.plateaus[1] if sign < 0 else sol.plateaus[2]
        assert inner.u == pytest.approx(star.u, rel=1e-9, abs=1e-9)
        assert inner.sigma == pytest.approx(star.sigma, rel=1e-9, abs=1e-3)


@pytest.mark.parametrize("solver", ["linearized", "nonlinear"])
def test_contact_densities_stay_below_the_limit_of_the_shock_adiabat(solver):
    """Products at 12 GPa against sand at rest (a = 275 m/s): the acoustic estimate is kept physical."""
    sol = solve(SideState(1600.0), SideState(1760.0), TNT, SAND, solver)
    assert 1760.0 < sol.R_right < SAND.max_density


@st.composite
def neighbouring_states(draw):
    """Two states a smooth flow puts side by side: jumps of relative size 1e-12 to 0.3."""
    (left, m) = draw(side_states())
    eps = 10.0 ** draw(st.floats(-12.0, -0.5))
    a = m.longitudinal_speed(left.rho, left.memory(m))
    rho = left.rho * (1.0 + eps * draw(st.floats(-1.0, 1.0)))
    rho_star = None
    if m.has_memory:
        rho = max(rho, m.reference_density)
        # on the loading curve (rho = rho*), or unloaded with the left side's memory
        rho_star = rho if draw(st.booleans()) else max(rho, left.memory(m))
    right = SideState(rho, left.u + eps * a * draw(st.floats(-1.0, 1.0)),
                      left.s + 0.01 * eps * left.rho * a * a * draw(st.floats(-1.0, 1.0)), left.v, left.tau,
                      rho_star)
    return (left, right, m) if draw(st.booleans()) else (right, left, m)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(neighbouring_states())
def test_nonlinear_contact_of_close_states_lies_on_both_wave_curves(states):
    """The decay's fast path (Newton on the contact densities, steps accepted on their quadratic model)
    meets the solver's tolerances: the contact stress on each wave path to 1e-13 of that side's
    stiffness, the contact velocity on each wave curve to 1e-13 of the velocity scale -- checked by
    evaluating the paths afresh (path_stress, wave_function) at the densities returned."""
    left, right, m = states
    out = decay_vector(left, right, m, m, "nonlinear")
    if int(out[Q.OUT_FLAG]) != Q.FLAG_OK:
        return
    sig = out[Q.OUT_SIGMA]
    uscale = sum(abs(s.u) + m.longitudinal_speed(s.rho, s.memory(m)) for s in (left, right))
    for st_, R, sign in ((left, out[Q.OUT_RL], -1), (right, out[Q.OUT_RR], 1)):
        rs = st_.memory(m)
        s_path, _ = path_stress(m.params, st_.rho, st_.s, rs, R)
        f, _ = wave_function(m.params, st_.rho, st_.s, rs, R)
        stiffness = abs(st_.s - m.pressure(st_.rho, rs)) + st_.rho * m.longitudinal_speed(st_.rho, rs) ** 2
        # REL_TOL of the inversion, and the 4-point Gauss fan integral's 1e-14
        assert abs(s_path - sig) <= 1.2e-13 * stiffness
        assert abs(st_.u + sign * f - out[Q.OUT_U]) <= 1.2e-13 * uscale


def test_acoustic_contact_of_a_uniform_state_is_that_state_to_the_last_bit():
    """A state at rest between walls feels no force: the interior decay of equal states returns them
    exactly, as the wall's mirror decay does (in 2D, an ulp here grew into a shear mode)."""
    from soilshock.riemann.linearized import acoustic_contact
    for u, sig, z in ((70.72598039313421, -58248413.15244961, 781221.7), (-3.1e-5, 1.0e5 / 3.0, 0.1)):
        U, S, UR, flag = acoustic_contact(u, sig, z, u, sig, z, math.inf)
        assert (U, S, UR) == (u, sig, u)
        a = acoustic_contact(u, sig, z, -u, 0.7 * sig, 2.3 * z, math.inf)
        b = acoustic_contact(u, 0.7 * sig, 2.3 * z, -u, sig, z, math.inf)
        assert a[1] == b[1] and a[0] == -b[0]  # mirrored sides, mirrored answer, bit for bit


def _gamma3_expansion(rho0, p0, rho_vac):
    """Products (p = p0 (rho/rho0)^3) at rest against the same at rho_vac: (U, P, R), closed form.

    gamma = 3: c = c0 rho/rho0, so the left fan gives U = c0 (1 - R/rho0); the
    right shock [u]^2 = [p][1/rho] (the same R on both sides of the contact);
    one equation in ln R, solved to round-off.
    """
    from scipy.optimize import brentq

    c0 = math.sqrt(3.0 * p0 / rho0)
    p = lambda r: p0 * (r / rho0) ** 3
    g = lambda y: (c0 * (1.0 - math.exp(y) / rho0)) ** 2 - (p(math.exp(y)) - p(rho_vac)) * (1.0 / rho_vac
                                                                                         - math.exp(-y))
    y = brentq(g, math.log(rho_vac) + 1e-12, math.log(rho0), xtol=1e-15, rtol=1e-15, maxiter=500)
    R = math.exp(y)
    return c0 * (1.0 - R / rho0), p(R), R


@pytest.mark.parametrize("rho_vac", [1e-4, 1e-6, 1e-8])
def test_expansion_into_a_near_vacuum_tends_to_the_vacuum_limit(rho_vac):
    """TNT products (gamma = 3) at 1600 kg/m^3 next to the same products at rho_vac.

    Independent truth: the closed form of this gamma = 3 decay (above) and, as
    rho_vac -> 0, the front of an expansion into vacuum, U = 2 c0/(gamma - 1).
    The light side is compressed far beyond 1e6 times its own density
    (2e6-fold at 1e-6 kg/m^3): the nonlinear decay failed there, and the
    linearized one put 1e300 kg/m^3 next to the contact, before their
    compressions were bounded by 1e6 times the denser side's density.
    """
    g = preset("tnt-products")
    c0 = math.sqrt(3.0 * 12e9 / 1600.0)
    U, P, R = _gamma3_expansion(1600.0, 12e9, rho_vac)
    stress_tol = 1e-12 * 1600.0 * c0**2  # the contact stress resolves to the dense side's stiffness
    for solver in ("nonlinear", "exact"):
        sol = solve(SideState(1600.0), SideState(rho_vac), g, g, solver)
        assert sol.U == pytest.approx(U, rel=1e-7), solver  # 1e-9 to 1e-4 kg/m^3, 1.4e-8 at 1e-8
        assert abs(-sol.Sigma - P) < stress_tol, solver
        assert sol.R_left == pytest.approx(R, rel=1e-4) and sol.R_right == pytest.approx(R, rel=1e-4), solver
    # the vacuum limit: U falls short of 2 c0/(gamma - 1) by c0 R/rho0, and R -> 0 like rho_vac^(1/3)
    assert 2 * c0 / (3.0 - 1.0) - U == pytest.approx(c0 * R / 1600.0, rel=1e-9)
    assert R < 2e3 * rho_vac ** (1 / 3)
    lin = solve(SideState(1600.0), SideState(rho_vac), g, g, "linearized")  # the acoustic free surface
    assert lin.U == pytest.approx(12e9 / (1600.0 * c0), rel=1e-6)
    assert 0 < lin.R_right <= 1e6 * 1600.0 and 0 < lin.R_left < 1600.0
