"""The parameters of the paper's named materials: plain dicts in the flat form (SI).

A leaf module (it imports nothing of soilshock), so that the schema
(:mod:`.spec`) and the builders (:mod:`.presets`) can both read it.
"""

from __future__ import annotations

from typing import Any

PRESETS: dict[str, dict[str, Any]] = {
    "table1": dict(
        description=("Linear elastoplastic test medium of the paper's section 3 (Table 1, Fig. 2): "
                     "p = K(rho/rho0 - 1), K = 250 MPa, mu = 150 MPa, sigma_y = 15 MPa, rho0 = 1 g/cm^3."),
        reference_density=1000.0,
        eos="linear",
        bulk_modulus=250e6,
        strength="mises",
        shear_modulus=150e6,
        yield_stress=15e6,
    ),
    "sand": dict(
        description=(
            "Dry sand of the paper's section 3 (refs [17, 18]), Grigoryan model. RECONSTRUCTION: the "
            "paper lists the constants but not the formulas. Loading: p = M eps^n (eps = 1 - rho0/rho) to "
            "rho1, the shock adiabat p = rho0 A^2 eps/(1 - B eps)^2 from rho4, a monotone C1 cubic between; "
            "unloading: Murnaghan branch of exponent gamma_p from the largest density reached with "
            "C_u^2 = C0^2 + c_L^2; no tension; Y(p) = b + k p. alpha, beta and gamma_c are recorded but "
            "not used (their role is not published). See docs/models.md."),
        reference_density=1760.0,
        eos="sand",
        power_modulus=2.1e9,
        power_exponent=1.8,
        hugoniot_c0=500.0,
        hugoniot_slope=2.41,
        compaction_density=1860.0,
        hugoniot_density=2150.0,
        grain_density=2650.0,
        interpolation_alpha=0.06,
        interpolation_beta=0.06,
        gamma_c=3.0,
        gamma_p=4.0,
        unloading="murnaghan",
        unloading_sound_speed=350.0,
        unloading_exponent=4.0,
        tension_cutoff=0.0,
        strength="grigoryan",
        shear_modulus=100e6,
        yield_cohesion=0.5e6,
        yield_slope=1.25,
    ),
    "steel": dict(
        description=("Steel of the impactor rod of the paper's section 3: E = 200 GPa, nu = 0.3, "
                     "Mises yield 1200 MPa, rho = 7.8 g/cm^3; linear pressure p = K(rho/rho0 - 1), "
                     "K = E/(3(1 - 2 nu))."),
        reference_density=7800.0,
        eos="linear",
        youngs_modulus=200e9,
        poisson_ratio=0.3,
        strength="mises",
        yield_stress=1200e6,
    ),
    "tnt-products": dict(
        description=("Detonation products of an instantaneous (constant-volume) detonation of TNT at "
                     "1.6 g/cm^3: polytropic isentrope p = p_H (rho/rho0)^gamma through the initial state "
                     "p_H = 12 GPa (paper, section 3), gamma = 3 ((gamma - 1) rho Q with Q = 3.75 MJ/kg)."),
        reference_density=1600.0,
        eos="polytropic",
        state_pressure=12e9,
        gamma=3.0,
        strength="none",
    ),
    "tnt-products-jwl": dict(
        description=("Detonation products of TNT after an instantaneous detonation at 1.6 g/cm^3: the JWL "
                     "isentrope p = A e^(-R1 V) + B e^(-R2 V) + C V^-(omega+1), V = rho0/rho, with the TNT "
                     "constants of Dobratz & Crawford, LLNL Explosives Handbook (1985): A = 371.2 GPa, "
                     "B = 3.231 GPa, R1 = 4.15, R2 = 0.95, omega = 0.30, and C set so that p = 12 GPa at "
                     "V = 1 (the paper's initial state). Its pressure is above the gamma = 3 isentrope's at every "
                     "lower density (0.88 against 0.19 GPa at 0.4 g/cm^3)."),
        reference_density=1600.0,
        eos="jwl",
        jwl_a=371.2e9,
        jwl_b=3.231e9,
        jwl_r1=4.15,
        jwl_r2=0.95,
        jwl_omega=0.30,
        state_pressure=12e9,
        strength="none",
    ),
}


def preset_names() -> list[str]:
    return sorted(PRESETS)
