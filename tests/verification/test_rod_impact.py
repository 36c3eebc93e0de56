"""The steel rod striking sand (Fig. 4), axisymmetric 2D, against the 1D decay and the paper's observation.

Independent truth: the first contact force is the decay of steel at the
impact velocity against sand at rest, a 1D problem (the 2D face decay must
give it exactly, times the rod's end area); the paper's report that the
predictors differ by more than 3x at t = 0 and agree by 2 us.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from soilshock.materials import preset
from soilshock.problems.rod_impact import RodImpact, contact_force, rod_impact_simulation, run_rod_impact
from soilshock.riemann import SideState, solve
from soilshock.solver import godunov2d as G2


@pytest.mark.parametrize("predictor", ["linearized", "nonlinear"])
def test_the_first_contact_force_is_the_decay_of_steel_on_sand(predictor):
    """Every contact face but the outermost decays as the 1D problem; the force is that times pi R^2.

    The outermost face ends at the rod's edge, whose node also follows the
    rod's side and the sand's free surface: its half-step face leans a
    little, so its Sigma and the end's area differ from the 1D ones by about
    1e-7 at the first step.
    """
    case = RodImpact(velocity=200.0, cell=1e-3, predictor=predictor)
    sim = rod_impact_simulation(case)
    sim.advance(sim.stable_dt())
    steel, sand = preset("steel"), preset("sand")
    sigma = solve(SideState(steel.reference_density, u=200.0), SideState(sand.reference_density), steel, sand,
                  predictor).Sigma
    contact = sim.CI == G2.FACE_INTERFACE
    faces = sim.FI[:, :, G2.F_SIGMA][contact]
    assert len(faces) == round(case.rod_radius / case.cell)
    assert np.max(np.abs(faces[:-1] / sigma - 1.0)) < 1e-12
    assert abs(faces[-1] / sigma - 1.0) < 1e-5
    assert contact_force(sim) == pytest.approx(-sigma * math.pi * case.rod_radius ** 2, rel=1e-5)


def test_the_predictors_differ_threefold_at_first_and_agree_by_two_microseconds():
    """The paper's Fig. 4: more than 300 % apart at t = 0, equal by 2 us; closer on a finer grid."""
    gaps = []
    for cell in (1e-3, 0.5e-3):
        runs = {p: run_rod_impact(RodImpact(velocity=200.0, cell=cell, predictor=p), 2.2e-6)
                for p in ("nonlinear", "linearized")}
        a, b = runs["nonlinear"], runs["linearized"]
        assert a.stopped is None and b.stopped is None
        assert a.contact[0] / b.contact[0] > 3.0
        gaps.append(abs(np.interp(2e-6, a.t, a.contact) / np.interp(2e-6, b.t, b.contact) - 1.0))
    assert gaps[0] < 0.05, gaps
    assert gaps[1] < 0.5 * gaps[0], gaps
