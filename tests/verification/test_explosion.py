"""The spherical charge in sand (the paper's Fig. 3) on coarse grids: what the paper reports."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from soilshock.materials import preset
from soilshock.riemann import SideState, solve

ROOT = Path(__file__).resolve().parents[2]


def _fig3():
    spec = importlib.util.spec_from_file_location("fig3", ROOT / "examples" / "explosion" / "fig3.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def runs():
    return _fig3().compute(1.0, time="0.15ms")


def test_predictors_differ_at_first_and_come_within_ten_percent_when_the_front_reaches_three_radii(runs):
    """The paper: "the difference practically disappears" at about 3 R0.

    On the case's own grid the two predictors differ by 7.7 % in contact pressure and 6.0 % in
    velocity when the front passes 3 R0; under refinement this converges to 6.0 % and 5.3 % (4x
    cells), and the scheme before issue 15 converged to the same (5.8 %, 4.8 %).  Its 2.8 % on the
    case's grid (and the 5 % this test asked at 0.3 of it) came from a near field that had come
    apart (docs/verification.md, section 6).
    """
    lin, nl = runs["linearized"], runs["nonlinear"]
    # the first step: the linearized decay of products against sand at rest (a = 275 m/s) is far off
    assert lin.contact_pressure[0] < 0.2 * nl.contact_pressure[0]
    # when the shock front in the soil passes 3 R0 (the reading of the paper our runs support)
    t3 = nl.at_front(3 * nl.R0, "t")
    for what in ("contact_pressure", "contact_velocity"):
        a = nl.at_front(3 * nl.R0, what)
        b = float(np.interp(t3, lin.t, getattr(lin, what)))
        assert abs(b - a) <= 0.10 * abs(a), (what, a, b)


def test_initial_contact_is_the_decay_of_the_initial_states(runs):
    """The first recorded contact pressure of the nonlinear run is the t = 0 decay (2.10)-(2.13)."""
    nl = runs["nonlinear"]
    products, sand = preset("tnt-products"), preset("sand")
    sol = solve(SideState(1600.0), SideState(1760.0), products, sand, "nonlinear")
    assert nl.contact_pressure[0] == pytest.approx(-sol.Sigma, rel=1e-9)
    lin = solve(SideState(1600.0), SideState(1760.0), products, sand, "linearized")
    assert runs["linearized"].contact_pressure[0] == pytest.approx(-lin.Sigma, rel=1e-9)


def test_peak_contact_pressure_converges_under_refinement():
    fig3 = _fig3()
    peaks = [fig3.compute(s, time="0.02ms")["linearized"].contact_pressure.max() for s in (0.25, 0.5, 1.0)]
    d1, d2 = abs(peaks[1] - peaks[0]), abs(peaks[2] - peaks[1])
    assert d2 < 0.6 * d1, peaks
