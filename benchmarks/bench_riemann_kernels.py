"""Cost per call of the decay kernels ``linearized`` and ``nonlinear``.

    python benchmarks/bench_riemann_kernels.py [--pairs 4000] [--repeats 5]

For each family of faces it prepares many state pairs (``q`` vectors of
:mod:`soilshock.riemann.state`), then times a compiled loop (``soilshock.kernel.kernel``, so
that its cached code finds the decays it calls by address) that calls the
kernel on all of them (no Python per call) and prints the best of a few
repetitions in ns per call, the ratio nonlinear / linearized, the mean of the
nonlinear kernel's ITER slot and its count of flags.  Families:

* identical  the same state on both sides (a uniform region of the grid)
* tiny       relative jumps of 1e-10 (round-off noise on a numerical plateau)
* small      relative jumps of 1e-3 (a smooth flow on a fine grid)
* large      the Table 1 states (rho 1360 kg/m^3, sigma -100 MPa | rho 1000 at rest)
* pairs      strong faces between presets: sand impact, steel on sand, products on sand

The first run after an edit of a kernel compiles it (numba ``cache=True``);
time the second.  Expect some 10 % from run to run: the machine code is
placed anew at each compilation.  Nothing here is run by the test suite.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from soilshock.kernel import kernel
from soilshock.materials import preset
from soilshock.riemann import SideState
from soilshock.riemann import state as Q
from soilshock.riemann.linearized import linearized
from soilshock.riemann.nonlinear import nonlinear


@kernel
def _loop_nonlinear(QL, QR, matl, matr, OUT):
    for i in range(QL.shape[0]):
        nonlinear(QL[i], QR[i], matl, matr, OUT[i])


@kernel
def _loop_linearized(QL, QR, matl, matr, OUT):
    for i in range(QL.shape[0]):
        linearized(QL[i], QR[i], matl, matr, OUT[i])


LOOPS = {"linearized": _loop_linearized, "nonlinear": _loop_nonlinear}


def _base_states(name, mat, n, rng):
    """n admissible states of material ``name`` spread over its typical range."""
    states = []
    for _ in range(n):
        if name == "table1":
            rho = 1000.0 * rng.uniform(0.95, 1.35)
            # pressure up to 88 MPa and a deviator within the yield limit |s| <= 10 MPa
            st = SideState(rho, rng.uniform(-100.0, 100.0), rng.uniform(-10e6, 10e6))
        elif name == "sand":
            if rng.uniform() < 0.3:  # sand at rest ahead of the wave: at the tension cut-off (p = 0)
                st = SideState(1760.0)
            else:
                rho = 1760.0 * rng.uniform(1.0, 1.15)
                rs = rho * rng.uniform(1.0, 1.03)
                p = mat.pressure(rho, rs)
                ylim = (2.0 / 3.0) * mat.yield_stress(p)
                st = SideState(rho, rng.uniform(-300.0, 300.0), rng.uniform(-1.0, 1.0) * ylim, rho_star=rs)
        elif name == "steel":
            rho = 7800.0 * rng.uniform(0.995, 1.01)
            st = SideState(rho, rng.uniform(-200.0, 200.0), rng.uniform(-800e6, 800e6))
        elif name == "tnt-products":
            st = SideState(1600.0 * rng.uniform(0.3, 1.0), rng.uniform(-1000.0, 1000.0))
        else:
            raise ValueError(name)
        states.append(st)
    return states


def _perturbed(st, mat, eps, rng):
    """st with relative jumps of size ~eps in rho, u, s (and rho* if it carries memory)."""
    if eps == 0.0:
        return st
    rs = st.memory(mat)
    a = mat.longitudinal_speed(st.rho, rs)
    rho = st.rho * (1.0 + eps * rng.uniform(-1.0, 1.0))
    u = st.u + eps * a * rng.uniform(-1.0, 1.0)
    s = st.s + (eps * st.rho * a * a * rng.uniform(-1.0, 1.0) if mat.shear_modulus > 0.0 else 0.0)
    rho_star = None
    if mat.has_memory:
        rho_star = max(rho, rs * (1.0 + eps * rng.uniform(-1.0, 1.0)))
    return SideState(rho, u, s, st.v, st.tau, rho_star)


def _arrays(pairs, ml, mr):
    QL = np.array([a.vector(ml) for a, _ in pairs])
    QR = np.array([b.vector(mr) for _, b in pairs])
    return QL, QR


def families(n, seed=1):
    """(family, faces, QL, QR, mat_left, mat_right) for every row of the table."""
    rng = np.random.default_rng(seed)
    mats = {k: preset(k) for k in ("table1", "sand", "steel", "tnt-products")}
    rows = []
    for fam, eps in (("identical", 0.0), ("tiny", 1e-10), ("small", 1e-3)):
        for name, m in mats.items():
            base = _base_states(name, m, n, rng)
            pairs = [(b, _perturbed(b, m, eps, rng)) for b in base]
            rows.append((fam, name, *_arrays(pairs, m, m), m, m))
    t1 = mats["table1"]
    pairs = [(SideState.from_stress(t1, 1360.0, -100e6), SideState(1000.0))] * n
    rows.append(("large", "table1", *_arrays(pairs, t1, t1), t1, t1))
    sand, steel, tnt = mats["sand"], mats["steel"], mats["tnt-products"]
    pairs = [(SideState(1760.0), SideState(1760.0, u=-rng.uniform(50.0, 500.0))) for _ in range(n)]
    rows.append(("pairs", "sand-impact", *_arrays(pairs, sand, sand), sand, sand))
    pairs = [(SideState(7800.0, u=rng.uniform(50.0, 500.0)), SideState(1760.0)) for _ in range(n)]
    rows.append(("pairs", "steel/sand", *_arrays(pairs, steel, sand), steel, sand))
    pairs = [(SideState(1600.0 * rng.uniform(0.5, 1.0)), SideState(1760.0)) for _ in range(n)]
    rows.append(("pairs", "products/sand", *_arrays(pairs, tnt, sand), tnt, sand))
    return rows


def time_kernel(kernel, QL, QR, ml, mr, repeats):
    out = np.zeros((QL.shape[0], Q.NOUT))
    loop = LOOPS[kernel]
    loop(QL[:1], QR[:1], ml, mr, out[:1])  # compile
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        loop(QL, QR, ml, mr, out)
        best = min(best, time.perf_counter() - t0)
    return 1e9 * best / QL.shape[0], out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=4000, help="state pairs per family")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(f"{'family':10s} {'faces':14s} {'linearized':>11s} {'nonlinear':>11s} {'ratio':>7s} "
          f"{'iter':>6s}  flags (ok/sep/failed)")
    for fam, name, QL, QR, ml, mr in families(args.pairs):
        tl, _ = time_kernel("linearized", QL, QR, ml.params, mr.params, args.repeats)
        tn, out = time_kernel("nonlinear", QL, QR, ml.params, mr.params, args.repeats)
        flags = out[:, Q.OUT_FLAG].astype(int)
        counts = "/".join(str(int(np.sum(flags == f))) for f in (Q.FLAG_OK, Q.FLAG_SEPARATED, Q.FLAG_FAILED))
        print(f"{fam:10s} {name:14s} {tl:9.1f}ns {tn:9.1f}ns {tn / tl:7.1f} "
              f"{out[:, Q.OUT_ITER].mean():6.2f}  {counts}")


if __name__ == "__main__":
    main()
