"""Rod impact (Fig. 4) studies of issue 11: the forces by cell, order, tension cut-off, friction, frame.

    python benchmarks/rod_force_studies.py [--cells 2,1] [--time 50] [--only NAME,...] [--soil NAME]
                                           [--threads N] [--out FILE.json]

Each study is the rod_impact problem at 200 m/s (the defaults of soilshock.problems.rod_impact:
400 mm of rod, 60 x 40 mm of sand) with one thing changed (the order, the principal tension
cut-off, the slide line's friction, the inverse experiment); printed and written as JSON: the
contact and section forces at 10, 25, 50 (and 100) us, the penetration, the wall time, and in the
JSON the end face's contact pressure by radius at those times.  Nothing here runs in the test
suite (a 0.5 mm run to 100 us takes minutes).  Results: docs/verification.md 8.2-8.4.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from soilshock.problems.rod_impact import RodImpact, force_recorder
from soilshock.problems.rod_impact import rod_impact_simulation

TIMES = (10e-6, 25e-6, 50e-6, 100e-6)


def run(cell_mm: float, t_end: float, **kw) -> dict:
    case = RodImpact(cell=cell_mm * 1e-3, **kw)
    sim = rod_impact_simulation(case)
    from soilshock.problems.rod_impact import ForceHistory

    hist = ForceHistory()
    record = force_recorder(case, hist)
    profiles = {}

    def on_step(s):
        record(s)
        for tt in TIMES:
            if abs(s.t - tt) <= 1e-12 * tt:
                profiles[f"{tt * 1e6:.0f}us"] = end_face_profile(s)

    from soilshock.solver import SimulationError

    t0 = time.perf_counter()
    stopped = None
    try:
        sim.run(t_end, stop_times=[t for t in TIMES if t < t_end], on_step=on_step)
    except SimulationError as exc:  # a fine grid that goes bad keeps the times it reached (and says why)
        stopped = str(exc)
    wall = time.perf_counter() - t0
    t = np.array(hist.t)
    out = {"cell_mm": cell_mm, "wall_s": wall, "steps": sim.step, "penetration_mm": 1e3 * hist.penetration[-1]}
    if stopped:
        out["stopped"] = stopped
    for tt in TIMES:
        if tt <= min(t_end, hist.t[-1]) * (1 + 1e-12):
            k = int(np.argmin(np.abs(t - tt)))
            out[f"contact_{tt * 1e6:.0f}us_kN"] = hist.contact[k] / 1e3
            out[f"section_{tt * 1e6:.0f}us_kN"] = hist.section[k] / 1e3
    out["contact_first_kN"] = hist.contact[0] / 1e3
    out["end_face"] = profiles
    return out


def end_face_profile(sim) -> dict:
    """The contact pressure -Sigma on the rod's end face by radius, and its force inside r = R/2 and beyond."""
    from soilshock.solver import godunov2d as G2

    inter = sim.CI == G2.FACE_INTERFACE
    ii, jj = np.nonzero(inter)
    p = -sim.FI[ii, jj, G2.F_SIGMA]
    force = 2.0 * np.pi * p * sim.FI[ii, jj, G2.F_AREA]
    r = 0.5 * (sim.Y[ii, jj] + sim.Y[ii, jj + 1])
    half = 0.5 * float(sim.Y[ii, jj + 1].max())
    return {"r_mm": [round(float(v) * 1e3, 3) for v in r], "p_MPa": [round(float(v) / 1e6, 2) for v in p],
            "inner_half_kN": float(force[r < half].sum() / 1e3), "outer_kN": float(force[r >= half].sum() / 1e3)}


STUDIES = {
    "order1": {},
    "order2": {"order": 2},
    "order1_principal_cutoff": {"tension_cutoff": "principal"},
    "order2_principal_cutoff": {"order": 2, "tension_cutoff": "principal"},
    "mu0.2": {"slide_friction": 0.2},
    "mu0.4": {"slide_friction": 0.4},
    "order2_mu0.2": {"order": 2, "slide_friction": 0.2},
    "order2_mu0.4": {"order": 2, "slide_friction": 0.4},
    "inverse": {"inverse": True},
    # radial cells graded to a finer size at the rod's edge r = R (RodImpact.edge_cell), growing by 1.15 a cell
    "edge0.5": {"edge_cell": 0.5e-3},
    "edge0.25": {"edge_cell": 0.25e-3},
    "edge0.125": {"edge_cell": 0.125e-3},
    "edge0.0625": {"edge_cell": 0.0625e-3},
    "order2_edge0.25": {"order": 2, "edge_cell": 0.25e-3},
    "order2_edge0.125": {"order": 2, "edge_cell": 0.125e-3},
}


#: the soil's strength changed, everything else the sand (docs/verification.md 8.2: how the force's
#: convergence depends on the strength); Y of the Grigoryan kind is min(cap, b + k p)
SOILS = {
    "sand": {},
    "mises0.5": {"strength": {"kind": "grigoryan", "shear_modulus": 1e8, "yield_cohesion": 0.5e6, "yield_slope": 0.0}},
    "mises20": {"strength": {"kind": "grigoryan", "shear_modulus": 1e8, "yield_cohesion": 20e6, "yield_slope": 0.0}},
    "mises80": {"strength": {"kind": "grigoryan", "shear_modulus": 1e8, "yield_cohesion": 80e6, "yield_slope": 0.0}},
    "cap20": {"strength": {"kind": "grigoryan", "shear_modulus": 1e8, "yield_cohesion": 0.5e6, "yield_slope": 1.25,
                           "yield_cap": 20e6}},
    "cap80": {"strength": {"kind": "grigoryan", "shear_modulus": 1e8, "yield_cohesion": 0.5e6, "yield_slope": 1.25,
                           "yield_cap": 80e6}},
}


def soil_material(name: str):
    """The sand preset with the strength of SOILS[name] (None: the problem's own sand)."""
    from soilshock.materials.presets import preset

    return preset("sand", **SOILS[name]) if SOILS[name] else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", default="2,1")
    ap.add_argument("--time", type=float, default=50.0, help="end time [us]")
    ap.add_argument("--only", default="")
    ap.add_argument("--predictor", default="nonlinear")
    ap.add_argument("--soil", default="sand", choices=sorted(SOILS), help="the soil's strength (SOILS)")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--rod-length", type=float, default=None,
                    help="modelled rod length [mm] (default the problem's 400 mm; 250 mm gives the same forces to "
                         "50 us: the reflection from the rear, at steel's 5875 m/s, reaches the section 100 mm up at "
                         "68 us and the end at 85 us; with 200 mm the section's force at 50 us is 4 %% low)")
    ap.add_argument("--out", default="")
    args = ap.parse_args()
    only = set(filter(None, args.only.split(",")))
    results = []
    for cell in (float(c) for c in args.cells.split(",")):
        for name, kw in STUDIES.items():
            if only and name not in only:
                continue
            r = run(cell, args.time * 1e-6, predictor=args.predictor, sand_material=soil_material(args.soil),
                    threads=args.threads, **({"rod_length": args.rod_length * 1e-3} if args.rod_length else {}),
                    **dict(kw))
            r["study"] = name
            r["soil"] = args.soil
            results.append(r)
            print(json.dumps({k: v for k, v in r.items() if k != "end_face"}), flush=True)
            if args.out:
                with open(args.out, "w") as f:
                    json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
