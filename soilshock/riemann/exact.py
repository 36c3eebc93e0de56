"""Exact solution of the elastoplastic decay (Riemann) problem: the oracle.

This module is the project's verification reference.  It is slow, careful
pure Python (scipy root finding and Gauss quadrature over the material
kernels), and solves the longitudinal part of system (2.1) of the paper
*without* the predictor's simplifications: the deviator follows the
elastic law (2.7) only until it reaches the yield limit, the compaction
memory and the tension cut-off are honoured, and composite waves (elastic
precursor + plastic wave, elastic fan + plastic fan, ...) come out of the
construction instead of being assumed.

Physics
-------
In the face frame (uniaxial strain, paper section 2) a monotone path of
side k (rho_k, s_k, rho*_k) towards a contact density R obeys

* deviator: ds = -(4 mu / 3) d ln rho (elastic, the differential form of
  (2.7)) while |s| < (2/3) Y(p); on the limit s = -(2/3) Y(p) in compression,
  s = +(2/3) Y(p) in expansion, left again when the elastic increment points
  inwards (pressure-dependent Y: Grigoryan soil);
* pressure: p(rho; max(rho*_k, rho)) -- stiffer unloading/reloading branch
  below rho*_k, loading curve beyond, never below the tension cut-off;
* normal stress sigma = s - p, hence the path stress sigma(V), V = 1/rho,
  piecewise smooth with kinks (yield onset, rho*, cut-off, ...).

With P(V) = -sigma(V) the longitudinal equations in mass coordinates are
the p-system u_t + P_h = 0, V_t - u_h = 0.  For a non-convex P the
admissible (Liu / Oleinik) wave of side k to V* is built on the *upper
concave envelope* of P over [V*, V_k] in compression and the *lower convex
envelope* over [V_k, V*] in expansion.  Chords of the envelope are shocks,
with the Rankine-Hugoniot relations (2.9) in the product form of seed-notes
erratum 1,

    m^2 = [sigma] / [1/rho],   |[u]| = sqrt([sigma][1/rho]),

and the pieces where the envelope follows the curve are centred fans with
the Lagrangian speed rho a, a^2 = -d sigma / d rho (eq. 2.6), and the velocity
change of (2.10), |[u]| = int a / rho drho.  The Eulerian speeds are
D = u_ahead -/+ m / rho_ahead for a shock and u -/+ a on a characteristic.
For a convex P (gas, elastic medium far from yield) this is exactly the
"RW or SW on each side" choice of (2.10); with yielding it gives the elastic
precursor + plastic shock and elastic fan + plastic fan structures of
Table 1 (and one overdriven shock when the plastic chord is steeper).

Contact: Sigma solves U_left(Sigma) = U_right(Sigma) (eqs. 2.12, 2.13)
by bracketed root finding (scipy ``brentq``); the two materials may differ.
If even at the largest tension both sides can carry, Sigma_t =
min(sigma_max,left, sigma_max,right), the left contact velocity stays below
the right one, the media separate: both sides are taken to Sigma_t, the
weaker one to the start of its flat stress plateau (the cut-off), and a
"gap" (void) opens between U and U_right.

Expansion paths are followed down to 1e-30 of the initial density; a
vacuum (a gas, or any medium whose a ~ rho^beta with beta > 0 as rho -> 0)
gets the remaining velocity a/beta in closed form (2c/(gamma - 1) for a
polytropic gas), so gas expansion into vacuum is exact.  A medium whose
integral diverges (e.g. a linear p(rho) with no cut-off) never separates.

Shear (decoupled, assumption 1 of the paper): eq. (2.14) with the impedance
R b = sqrt(mu R) at the contact densities; with two fluids T = 0 and the
tangential velocity jumps at the contact (V is reported as the left v).

Wave fan (Table 1: a yielding, compressed left half-space released against
a resting one; ``t`` up, ``x`` across)::

      elastic  plastic                    plastic   elastic
        fan      fan        contact        shock   precursor
      \\ \\ \\     \\ \\           |              /          /
       \\ \\ \\     \\ \\   II     |    IV       /   IV'    /
  I     \\ \\ \\ I'  \\ \\        |            /          /      V
         \\ \\ \\     \\ \\       |           /          /
    ------------------------------+-------------------------------- x
                                  x0

The solution is returned as a :class:`~.solution.RiemannSolution` with one
:class:`~.solution.Wave` per piece (labels "elastic precursor",
"plastic shock", "elastic fan", "plastic fan", "shock", "fan", "elastic
shock", "contact", "gap") and the constant states between them as
:class:`~.solution.Point`; fan interiors are sampled by finding the density
whose characteristic speed equals xi.

Numerics: each path is sampled on a fine grid in ln rho that contains every
kink exactly (found by root finding); the envelope is a monotone-chain hull
of the samples, built once per path with parent pointers so that the hull of
any prefix, closed by the contact point, is a short walk.  Chords between
exact kinks are exact; a chord ending on a smooth part of the curve is
refined to the exact tangent point; fans are integrated with 8-point
Gauss-Legendre quadrature between samples (exact to round-off for the smooth
integrand).  A solve takes a few tens of milliseconds.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..materials import eos as _eos
from ..materials import strength as _strength
from .solution import VOID, Point, RiemannSolution, SideState, Wave

__all__ = ["solve_exact", "solve_exact_boundary", "solve_exact_wall"]

_TWO_THIRDS = 2.0 / 3.0
_FOUR_THIRDS = 4.0 / 3.0

# deviator modes along a path
ELASTIC = 0   # inside the yield surface: ds = -(4 mu/3) d ln rho   (2.7)
LOWER = -1    # on the compressive limit s = -(2/3) Y(p)
UPPER = 1     # on the tensile limit     s = +(2/3) Y(p)

COMPRESSION = 1
EXPANSION = -1

#: expansion paths end at this fraction of the initial density; below it the
#: velocity still to be gained on the way to a vacuum is added in closed form
#: for a ~ rho^beta (exact for a polytropic gas: 2c/(gamma - 1))
RHO_MIN_FRACTION = 1e-30

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
_GL_X = [float(x) for x in _GL_X]
_GL_W = [float(w) for w in _GL_W]
_ONE_SIDED = 1e-12         # relative offset (in t) of one-sided evaluations
_KINK = 1e-7               # relative jump of rho^2 a^2 that makes a node a kink


class _OutOfRange(Exception):
    """The requested stress lies beyond the sampled part of a path."""


@dataclass(frozen=True)
class _Seg:
    """One smooth piece of the deviator law along a path (t0 <= t <= t1)."""

    t0: float
    t1: float
    mode: int
    rho_a: float   # anchor of the elastic law
    s_a: float


def _base_grid(t_end: float) -> np.ndarray:
    """Distances t = |ln(rho/rho_k)|: dense near the start, geometric further out."""
    if t_end <= 0.0:
        return np.array([0.0])
    t1 = min(t_end, 0.3)
    g = np.linspace(0.0, t1, 321)
    if t_end > t1 * (1 + 1e-12):
        n2 = int(min(400, max(16, 90 * math.log(t_end / t1))))
        g = np.concatenate([g, np.geomspace(t1, t_end, n2 + 1)[1:]])
    g[-1] = t_end
    return g


def _loading_nodes(mat) -> list[float]:
    """Breakpoints of the loading curve (C1 joins; good quadrature nodes): its kind knows them."""
    return mat.spec.eos.loading_nodes()


class _Path:
    """Stress path sigma(rho) of one side in one direction, and its envelope.

    Coordinates: t = d ln(rho/rho_k) >= 0 (d = +1 compression, -1 expansion),
    x = d (1/rho_k - 1/rho) = |V - V_k| and y = -d sigma, so that in both
    directions y grows with x and the admissible envelope is the upper
    concave hull of (x, y); its slope is dy/dx = (rho a)^2.
    """

    def __init__(self, mat, rho_k: float, s_k: float, rstar: float, d: int, rho_end: float):
        self.mat = mat
        self.par = mat.params
        self.mu = mat.shear_modulus
        self.rho_k, self.s_k, self.rstar, self.d = rho_k, s_k, rstar, d
        self.rho_end = rho_end
        self.t_end = d * math.log(rho_end / rho_k)
        self.strength = mat.spec.strength  # its kind: dY/dp and the kinks of Y(p)
        self._cum = None
        self._build()

    # ---- material along the path ------------------------------------------
    def rho_of(self, t: float) -> float:
        return self.rho_k * math.exp(self.d * t)

    def eos(self, rho: float) -> tuple[float, float]:
        """p and c^2 on the branch of the path (memory updates only beyond rho*)."""
        p, c2 = _eos.pressure_c2(self.par, rho, max(self.rstar, rho))
        return p, (c2 if c2 > 0.0 else 0.0)

    def flim(self, p: float) -> float:
        """Uniaxial yield limit (2/3) Y(p) of |s|."""
        return _TWO_THIRDS * _strength.yield_stress(self.par, p)

    def dYdp(self, p: float) -> float:
        return self.strength.yield_derivative(p)

    def fprime(self, rho: float) -> float:
        """d/drho of (2/3) Y(p(rho)) along the path."""
        p, c2 = self.eos(rho)
        return _TWO_THIRDS * self.dYdp(p) * c2

    def _s(self, rho: float, p: float, seg: _Seg) -> float:
        if seg.mode == ELASTIC:
            if self.mu == 0.0:
                return seg.s_a
            return seg.s_a - _FOUR_THIRDS * self.mu * math.log(rho / seg.rho_a)   # (2.7)
        return seg.mode * self.flim(p)

    def _a2(self, rho: float, seg: _Seg) -> float:
        """a^2 = -d sigma/d rho along the path (2.6): elastic c^2 + 4mu/3rho (2.3)."""
        p, c2 = self.eos(rho)
        if self.mu == 0.0:
            return c2
        if seg.mode == ELASTIC:
            return c2 + _FOUR_THIRDS * self.mu / rho
        return c2 - seg.mode * _TWO_THIRDS * self.dYdp(p) * c2

    def seg_at(self, t: float) -> _Seg:
        i = bisect.bisect_right(self._seg_t0, t) - 1
        return self.segs[min(max(i, 0), len(self.segs) - 1)]

    def state(self, t: float, seg: _Seg | None = None) -> tuple[float, float, float, float]:
        """rho, p, s, sigma at t."""
        seg = self.seg_at(t) if seg is None else seg
        rho = self.rho_of(t)
        p = self.eos(rho)[0]
        s = self._s(rho, p, seg)
        return rho, p, s, s - p

    def xy(self, t: float, seg: _Seg | None = None) -> tuple[float, float]:
        rho, _, _, sig = self.state(t, seg)
        return self.d * (1.0 / self.rho_k - 1.0 / rho), -self.d * sig

    def a2_at(self, t: float, seg: _Seg | None = None) -> float:
        seg = self.seg_at(t) if seg is None else seg
        return self._a2(self.rho_of(t), seg)

    @staticmethod
    def inside(t: float, toward: float) -> float:
        """A point just off t towards ``toward``: past round-off of rho, never half-way."""
        h = min(0.5 * abs(toward - t), max(_ONE_SIDED * abs(t), 1e-14))
        return t + math.copysign(h, toward - t)

    def a2_inside(self, t: float, toward: float) -> float:
        """One-sided a^2 at t, from the side of ``toward``."""
        return self.a2_at(self.inside(t, toward))

    def C2(self, t: float, toward: float) -> float:
        """Slope dy/dx = (rho a)^2, one-sided."""
        te = self.inside(t, toward)
        rho = self.rho_of(te)
        return rho * rho * self.a2_at(te)

    # ---- construction --------------------------------------------------------
    def _transition(self, pred, ta: float, tb: float) -> float:
        """Bisection for the point where the boolean ``pred(rho)`` changes."""
        fa = pred(self.rho_of(ta))
        for _ in range(90):
            tm = 0.5 * (ta + tb)
            if tm <= ta or tm >= tb:
                break
            if pred(self.rho_of(tm)) == fa:
                ta = tm
            else:
                tb = tm
        return tb

    def _eos_nodes(self, grid: np.ndarray) -> list[float]:
        nodes = []
        d, mat = self.d, self.mat
        if mat.has_memory and d > 0 and self.rho_k < self.rstar < self.rho_end:
            nodes.append(math.log(self.rstar / self.rho_k))
        for rb in _loading_nodes(mat):
            on_loading = (not mat.has_memory) or rb >= self.rstar
            t = d * math.log(rb / self.rho_k)
            if on_loading and 0.0 < t < self.t_end:
                nodes.append(t)
        preds = []
        pc = mat.tension_cutoff
        if pc is not None:
            preds.append(lambda rho, pc=pc: self.eos(rho)[0] > pc)
        if self.mu > 0.0:
            for pn in self.strength.yield_kinks():  # where Y(p) bends (Grigoryan: b + k p = 0, = cap)
                preds.append(lambda rho, pn=pn: self.eos(rho)[0] > pn)
        for pred in preds:
            vals = [pred(self.rho_of(t)) for t in grid]
            for i in range(len(grid) - 1):
                if vals[i] != vals[i + 1]:
                    nodes.append(self._transition(pred, float(grid[i]), float(grid[i + 1])))
        return nodes

    def _leaves(self, t: float, mode: int) -> bool:
        """On the limit ``mode`` at t: does the elastic increment point inwards?"""
        rho = self.rho_of(self.inside(t, self.t_end))
        return self.d * (self.fprime(rho) + mode * _FOUR_THIRDS * self.mu / rho) > 0.0

    def _initial_mode(self) -> tuple[int, float]:
        p = self.eos(self.rho_k)[0]
        f0 = self.flim(p)
        tol = 1e-9 * max(f0, abs(self.s_k), abs(p), 1.0)
        lower = self.s_k <= -f0 + tol
        upper = self.s_k >= f0 - tol
        if lower and upper:
            cand = LOWER if self.d > 0 else UPPER
        elif lower:
            cand = LOWER
        elif upper:
            cand = UPPER
        else:
            return ELASTIC, self.s_k
        if self._leaves(0.0, cand):
            return ELASTIC, cand * f0
        return cand, cand * f0

    def _march(self, grid: np.ndarray) -> list[_Seg]:
        """Deviator law along the path: elastic (2.7) / on a yield limit, event by event."""
        mu, d, te = self.mu, self.d, self.t_end
        if mu == 0.0 or te <= 0.0:
            return [_Seg(0.0, max(te, 0.0), ELASTIC, self.rho_k, self.s_k)]
        segs: list[_Seg] = []
        mode, s_a = self._initial_mode()
        ta, rho_a = 0.0, self.rho_k
        tol = 1e-10 * max(self.flim(self.eos(self.rho_k)[0]), 1e-6 * mu, 1.0)
        for _ in range(200):
            later = grid[grid > ta]
            if mode == ELASTIC:
                def h(t, lam, rho_a=rho_a, s_a=s_a):
                    rho = self.rho_of(t)
                    s = s_a - _FOUR_THIRDS * mu * math.log(rho / rho_a)
                    return lam * s - self.flim(self.eos(rho)[0])
                hit = None
                prev = ta
                for t in later:
                    t = float(t)
                    hu, hl = h(t, UPPER), h(t, LOWER)
                    if hu > tol or hl > tol:
                        lam = UPPER if hu >= hl else LOWER
                        hit = (prev, t, lam)
                        break
                    prev = t
                if hit is None:
                    segs.append(_Seg(ta, te, ELASTIC, rho_a, s_a))
                    break
                a, b, lam = hit
                t_e = a if h(a, lam) >= 0.0 else brentq(h, a, b, args=(lam,), xtol=1e-15 * (b - a) + 1e-300,
                                                        rtol=1e-15, maxiter=200)
                segs.append(_Seg(ta, t_e, ELASTIC, rho_a, s_a))
                ta, rho_a = t_e, self.rho_of(t_e)
                s_a = lam * self.flim(self.eos(rho_a)[0])
                mode = ELASTIC if self._leaves(ta, lam) else lam
            else:
                lam = mode

                def ell(t, lam=lam):
                    rho = self.rho_of(t)
                    return d * (self.fprime(rho) + lam * _FOUR_THIRDS * mu / rho)
                hit = None
                prev = ta
                for t in later:
                    t = float(t)
                    if ell(t) > 0.0:
                        hit = (prev, t)
                        break
                    prev = t
                if hit is None:
                    segs.append(_Seg(ta, te, mode, rho_a, s_a))
                    break
                a, b = hit
                t_e = a if ell(a) >= 0.0 else brentq(ell, a, b, xtol=1e-15 * (b - a) + 1e-300,
                                                     rtol=1e-15, maxiter=200)
                segs.append(_Seg(ta, t_e, mode, rho_a, s_a))
                ta, rho_a = t_e, self.rho_of(t_e)
                s_a = lam * self.flim(self.eos(rho_a)[0])
                mode = ELASTIC
            if ta >= te:
                break
        # drop empty pieces, keep continuity of the t coverage
        segs = [sg for sg in segs if sg.t1 > sg.t0] or segs[:1]
        return segs

    def _build(self):
        te = self.t_end
        base = _base_grid(te)
        nodes = self._eos_nodes(base)
        scan = np.union1d(base, np.asarray(nodes, dtype=float))
        self.segs = self._march(scan)
        self._seg_t0 = [sg.t0 for sg in self.segs]
        nodes += [sg.t0 for sg in self.segs[1:]]
        nodes = sorted(set(float(t) for t in nodes if 0.0 < t < te))
        # sample grid: base grid plus nodes; drop base points crowding a node
        pts = sorted(set(float(t) for t in base) | set(nodes))
        node_set = set(nodes)
        T: list[float] = []
        for t in pts:
            if T and t - T[-1] < 1e-12 * max(te, 1e-300):
                if t in node_set and T[-1] not in node_set and len(T) > 1:
                    T[-1] = t
                continue
            T.append(t)
        if len(T) == 1 and te > 0.0:
            T.append(te)
        T[-1] = max(T[-1], te) if te > 0 else T[-1]
        self.T = T
        n = len(T)
        self.seg_of = []
        for i in range(n - 1):
            self.seg_of.append(self.seg_at(0.5 * (T[i] + T[i + 1])))
        self.R = [self.rho_of(t) for t in T]
        X, Y = [], []
        for i, t in enumerate(T):
            seg = self.seg_of[min(i, n - 2)] if n > 1 else self.segs[0]
            x, y = self.xy(t, seg)
            X.append(x)
            Y.append(y)
        X[0] = 0.0
        self.X, self.Y = X, Y
        # one-sided slopes (rho a)^2 at both ends of each interval
        self.C2L, self.C2R = [], []
        for i in range(n - 1):
            ta, tb = T[i], T[i + 1]
            self.C2L.append(self.C2(ta, tb))
            self.C2R.append(self.C2(tb, ta))
        self.kink = [False] * n
        self.node = [False] * n
        for i in range(1, n - 1):
            self.node[i] = T[i] in node_set
            cl, cr = self.C2R[i - 1], self.C2L[i]
            self.kink[i] = abs(cl - cr) > _KINK * max(abs(cl), abs(cr), 1e-300)
        self._check_hyperbolic()
        self._hull()
        self.tail = self._vacuum_tail()

    def _vacuum_tail(self) -> float:
        """int_0^rho_end a/rho drho beyond the end of an open expansion path (a ~ rho^beta)."""
        if self.d > 0 or self.truncated is not None or len(self.T) < 3:
            return 0.0
        if self.rho_end > self.rho_k * RHO_MIN_FRACTION * (1 + 1e-9):
            return 0.0
        t1, t2 = self.T[-2], self.T[-1]
        a1, a2 = self.a2_inside(t1, t2), self.a2_inside(t2, t1)
        if not (a1 > 0.0 and a2 > 0.0):
            return 0.0          # flat end: the stress limit is reached at finite density
        beta = 0.5 * math.log(a1 / a2) / (t2 - t1)     # a ~ rho^beta, t = -ln(rho/rho_k)
        return math.sqrt(a2) / beta if beta > 1e-6 else 0.0

    def _check_hyperbolic(self):
        """Cut the path where sigma stops being monotone (a^2 < 0): the path ends there."""
        self.truncated = None
        scale = max(abs(y) for y in self.Y) + 1.0
        for i in range(len(self.T) - 1):
            if self.Y[i + 1] < self.Y[i] - 1e-9 * scale or min(self.C2L[i], self.C2R[i]) < -1e-9 * max(
                    abs(self.C2L[i]), abs(self.C2R[i]), 1e-300):
                what = "compression" if self.d > 0 else "expansion"
                if i == 0:
                    raise ValueError(
                        f"the {what} path of material {self.mat.name!r} is not hyperbolic at "
                        f"rho = {self.rho_k:.6g} kg/m^3 (d sigma/d rho >= 0: a^2 <= 0); the decay is ill-posed")
                self.truncated = self.R[i]
                n = i + 1
                for name in ("T", "R", "X", "Y", "kink", "node"):
                    setattr(self, name, getattr(self, name)[:n])
                for name in ("C2L", "C2R", "seg_of"):
                    setattr(self, name, getattr(self, name)[:n - 1])
                self.kink[-1] = False
                break

    def _hull(self):
        """Upper hull of all prefixes (monotone chain with parent pointers)."""
        X, Y = self.X, self.Y
        parent = [-1] * len(X)
        stack: list[int] = []
        for i in range(len(X)):
            while len(stack) >= 2:
                o, a = stack[-2], stack[-1]
                if (X[a] - X[o]) * (Y[i] - Y[o]) - (Y[a] - Y[o]) * (X[i] - X[o]) >= 0.0:
                    stack.pop()
                else:
                    break
            parent[i] = stack[-1] if stack else -1
            stack.append(i)
        self.parent = parent

    # ---- quadrature ------------------------------------------------------------
    def _gl(self, seg: _Seg, ta: float, tb: float) -> float:
        h = 0.5 * (tb - ta)
        m = 0.5 * (tb + ta)
        tot = 0.0
        for xg, wg in zip(_GL_X, _GL_W):
            a2 = self._a2(self.rho_of(m + h * xg), seg)
            tot += wg * math.sqrt(a2 if a2 > 0.0 else 0.0)
        return tot * h

    def _cumulative(self, upto: int) -> list[float]:
        """Cumulative fan integrals over whole intervals, extended on demand to index ``upto``."""
        if self._cum is None:
            self._cum = [0.0]
        cum = self._cum
        while len(cum) <= upto:
            i = len(cum) - 1
            cum.append(cum[-1] + self._gl(self.seg_of[i], self.T[i], self.T[i + 1]))
        return cum

    def int_a(self, ta: float, tb: float) -> float:
        """int_ta^tb a dt (= |int a/rho drho|, the fan term of (2.10)); signed in t."""
        if tb < ta:
            return -self.int_a(tb, ta)
        if tb == ta:
            return 0.0
        T = self.T
        ia = min(max(bisect.bisect_right(T, ta) - 1, 0), len(T) - 2)
        ib = min(max(bisect.bisect_left(T, tb) - 1, 0), len(T) - 2)
        if ia == ib:
            return self._gl(self.seg_of[ia], ta, tb)
        cum = self._cumulative(ib)
        tot = self._gl(self.seg_of[ia], ta, T[ia + 1]) if ta > T[ia] else cum[ia + 1] - cum[ia]
        tot += cum[ib] - cum[ia + 1]
        tot += self._gl(self.seg_of[ib], T[ib], tb)
        return tot

    # ---- envelope of the path up to a stress ---------------------------------------
    @property
    def y_max(self) -> float:
        return self.Y[-1]

    def locate(self, yq: float) -> tuple[int, float]:
        """Interval j and distance t of the first point where y = yq."""
        Y, T = self.Y, self.T
        if yq > Y[-1]:
            raise _OutOfRange
        k = bisect.bisect_left(Y, yq)   # first sample with Y >= yq (Y is non-decreasing)
        if k == 0:
            return -1, 0.0
        j = k - 1
        if Y[k] == yq:
            return j, T[k]
        seg = self.seg_of[j]

        def g(t):
            return self.xy(t, seg)[1] - yq
        a, b = T[j], T[k]
        if g(a) >= 0.0:             # round-off at a node: the sample values decide the bracket
            return j, a
        if g(b) <= 0.0:
            return j, b
        return j, brentq(g, a, b, xtol=1e-15 * (b - a) + 1e-300, rtol=1e-15, maxiter=200)

    def _tangent(self, i: int, xb: float, yb: float, t_now: float) -> float:
        """Exact tangent point near sample i of the chord to (xb, yb)."""
        T = self.T
        lo, hi = T[max(i - 1, 0)], T[min(i + 1, len(T) - 1)]

        def phi(t):
            x, y = self.xy(t)
            rho = self.rho_of(t)
            return y + rho * rho * self.a2_at(t) * (xb - x) - yb
        try:
            fl, fh = phi(lo + _ONE_SIDED * (hi - lo)), phi(hi - _ONE_SIDED * (hi - lo))
        except ValueError:
            return t_now
        if fl * fh > 0.0:
            return t_now
        return brentq(phi, lo + _ONE_SIDED * (hi - lo), hi - _ONE_SIDED * (hi - lo),
                      xtol=1e-15 * (hi - lo) + 1e-300, rtol=1e-15, maxiter=200)

    def envelope(self, yq: float) -> list[tuple[str, float, float]]:
        """Pieces ("shock" | "fan", t_a, t_b) of the admissible wave to y = yq."""
        j, tq = self.locate(yq)
        if j < 0 or tq <= 0.0:
            return []
        X, Y, parent = self.X, self.Y, self.parent
        xq, yq_ = self.xy(tq, self.seg_of[j])
        t = j
        while parent[t] >= 0:
            o = parent[t]
            if (X[t] - X[o]) * (yq_ - Y[o]) - (Y[t] - Y[o]) * (xq - X[o]) >= 0.0:
                t = o
            else:
                break
        chain = [t]
        while parent[chain[-1]] >= 0:
            chain.append(parent[chain[-1]])
        chain.reverse()              # 0 ... last sample vertex
        # vertices: [sample index or None for q, t, fixed?]
        verts = [[i, self.T[i], i == 0 or self.node[i] or self.kink[i]] for i in chain]
        verts.append([None, tq, True])
        if verts[-2][1] >= tq:       # q coincides with the last sample vertex
            verts.pop(-2)
            verts[-1][2] = True
        kinds = []
        for k in range(len(verts) - 1):
            ia, ib = verts[k][0], verts[k + 1][0]
            if ib is None:
                consecutive = ia == j
                c_end = self.C2(tq, self.T[ia]) if consecutive else 0.0
            else:
                consecutive = ib == ia + 1
                c_end = self.C2R[ia] if consecutive else 0.0
            if consecutive and self.C2L[ia] > c_end:
                kinds.append("fan")
            else:
                kinds.append("shock")
        verts, kinds = self._refine(verts, kinds)
        # merge fans through smooth vertices; a kink vertex separates two fans (plateau)
        pieces: list[list] = []
        for k, kind in enumerate(kinds):
            ta, tb = verts[k][1], verts[k + 1][1]
            if tb <= ta or self.rho_of(tb) == self.rho_of(ta):
                continue
            if (pieces and kind == "fan" and pieces[-1][0] == "fan"
                    and not (verts[k][0] is not None and self.kink[verts[k][0]])):
                pieces[-1][2] = tb
            else:
                pieces.append([kind, ta, tb])
        return [tuple(p) for p in pieces]

    def _refine(self, verts, kinds):
        """Move chord ends that lie on smooth parts of the curve to the exact tangent points."""
        free = [k for k in range(1, len(verts) - 1) if not verts[k][2]
                and ("shock" in (kinds[k - 1], kinds[k]))]
        if not free:
            return verts, kinds
        new_verts = [list(v) for v in verts]
        new_kinds = list(kinds)
        for _ in range(4):
            out_v = [new_verts[0]]
            out_k = []
            k = 1
            while k < len(new_verts):
                v = new_verts[k]
                kin = new_kinds[k - 1]
                if k < len(new_verts) - 1 and not v[2] and v[0] is not None:
                    kout = new_kinds[k]
                    prev_t = out_v[-1][1]
                    next_t = new_verts[k + 1][1]
                    xa, ya = self.xy(prev_t)
                    xb, yb = self.xy(next_t)
                    if kin == "shock" and kout == "fan":
                        v[1] = self._tangent(v[0], xa, ya, v[1])
                    elif kin == "fan" and kout == "shock":
                        v[1] = self._tangent(v[0], xb, yb, v[1])
                    elif kin == "shock" and kout == "shock":
                        t_in = self._tangent(v[0], xa, ya, v[1])
                        t_out = self._tangent(v[0], xb, yb, v[1])
                        if t_in < t_out:
                            out_v.append([v[0], t_in, False, "split"])
                            out_k.append("shock")
                            out_v.append([v[0], t_out, False, "split"])
                            out_k.append("fan")
                            k += 1
                            continue
                out_v.append(v)
                out_k.append(kin)
                k += 1
            # a split vertex pair is refined as a shock->fan / fan->shock pair next sweep
            new_verts, new_kinds = [v[:3] for v in out_v], out_k
        return new_verts, new_kinds

    def pieces_and_total(self, yq: float) -> tuple[list[tuple[str, float, float]], float]:
        pieces = self.envelope(yq)
        return pieces, sum(self.magnitude(p) for p in pieces) + self.tail_at(yq)

    def tail_at(self, yq: float) -> float:
        """The vacuum tail, when the wave runs to the end of an open expansion path."""
        return self.tail if (self.tail > 0.0 and yq >= self.Y[-1]) else 0.0

    def magnitude(self, piece) -> float:
        """|[u]| across a piece: sqrt([sigma][V]) for a chord (erratum 1), int a dt for a fan (2.10)."""
        kind, ta, tb = piece
        if kind == "fan":
            return self.int_a(ta, tb)
        xa, ya = self.xy(ta)
        xb, yb = self.xy(tb)
        return math.sqrt(max((yb - ya) * (xb - xa), 0.0))

    def modes(self, ta: float, tb: float) -> set[int]:
        out = set()
        for sg in self.segs:
            if min(sg.t1, tb) - max(sg.t0, ta) > 1e-12 * max(tb - ta, 1e-300):
                out.add(sg.mode)
        if not out:
            out.add(self.seg_at(0.5 * (ta + tb)).mode)
        return out


class _Side:
    """One side of the decay: validated state, its compression and expansion paths."""

    def __init__(self, st: SideState, mat, name: str):
        if not hasattr(mat, "params"):
            raise TypeError(f"{name} material must be a soilshock Material, got {type(mat).__name__}")
        for f in ("rho", "u", "s", "v", "tau"):
            val = getattr(st, f)
            try:
                ok = math.isfinite(float(val))
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"{name} state: {f} must be a finite number, got {val!r}")
        if st.rho <= 0.0:
            raise ValueError(f"{name} state: density must be positive, got rho = {st.rho!r} kg/m^3")
        rmax = mat.max_density
        if st.rho >= rmax:
            raise ValueError(f"{name} state: density rho = {st.rho:.6g} kg/m^3 is at or beyond the limit "
                             f"density {rmax:.6g} kg/m^3 of material {mat.name!r}")
        rstar = float(st.memory(mat))
        if mat.has_memory:
            if not (math.isfinite(rstar) and rstar >= st.rho * (1 - 1e-12)):
                raise ValueError(f"{name} state: rho_star = {rstar!r} kg/m^3 is below rho = {st.rho:.6g} "
                                 "kg/m^3 (rho_star is the largest density reached)")
            if rstar >= rmax:
                raise ValueError(f"{name} state: rho_star = {rstar:.6g} kg/m^3 is beyond the limit density "
                                 f"{rmax:.6g} kg/m^3 of material {mat.name!r}")
            rstar = max(rstar, st.rho)
        else:
            rstar = st.rho
        p = float(_eos.pressure_c2(mat.params, st.rho, max(rstar, st.rho))[0])
        f0 = _TWO_THIRDS * float(_strength.yield_stress(mat.params, p))
        tol = 1e-9 * max(f0, abs(st.s), abs(p), 1.0)
        s = float(st.s)
        if abs(s) > f0 + tol:
            raise ValueError(f"{name} state is outside the yield surface: |s| = {abs(s):.6g} Pa > (2/3) Y(p) = "
                             f"{f0:.6g} Pa at p = {p:.6g} Pa (material {mat.name!r})")
        if abs(abs(s) - f0) <= tol:
            s = math.copysign(f0, s) if s != 0.0 else 0.0     # on the limit up to round-off: snap
        mu = mat.shear_modulus
        if mu == 0.0 and st.tau != 0.0:
            raise ValueError(f"{name} state: shear stress tau = {st.tau:.6g} Pa in material {mat.name!r} "
                             "which has no shear modulus")
        self.name, self.mat, self.mu = name, mat, mu
        self.rho, self.u, self.s, self.v, self.tau = float(st.rho), float(st.u), s, float(st.v), float(st.tau)
        self.rstar, self.p = rstar, p
        self.sigma = s - p
        self.rmax = rmax
        c2 = max(float(_eos.pressure_c2(mat.params, st.rho, max(rstar, st.rho))[1]), 0.0)
        modulus = st.rho * c2 + _FOUR_THIRDS * mu      # rho a^2 of (2.3)
        # a stress jump below this is round-off of the contact iteration (|[u]| ~ 1e-12 a)
        self._no_wave = 1e-12 * max(modulus, abs(p), abs(self.sigma), 1.0)
        r_end = 1.5 * self.rho
        if math.isfinite(rmax):
            r_end = min(r_end, self.rho + 0.5 * (rmax - self.rho))
        self._comp_end = r_end
        # compressions are sampled to 1e6 times the denser side (solve_exact sets the other
        # one's density): next to a near vacuum the light side is compressed far beyond 1e6
        # times its own density (TNT products against 1e-6 kg/m^3 of them: 2e6-fold)
        self.rho_other = 0.0
        self._comp: _Path | None = None
        self._exp: _Path | None = None

    @property
    def point0(self) -> Point:
        return Point(self.rho, self.u, self.p, self.s, self.sigma, self.v, self.tau)

    @property
    def comp(self) -> _Path:
        if self._comp is None:
            self._comp = _Path(self.mat, self.rho, self.s, self.rstar, COMPRESSION, self._comp_end)
        return self._comp

    @property
    def exp(self) -> _Path:
        if self._exp is None:
            rho_end = self.rho * RHO_MIN_FRACTION
            self._exp = _Path(self.mat, self.rho, self.s, self.rstar, EXPANSION, rho_end)
        return self._exp

    @property
    def sigma_max(self) -> float:
        """Largest tension this side reaches by expansion (y = sigma on expansion paths).

        A material with a tension cut-off carries no tensile normal stress
        beyond -p_cut across a contact (the rule of the decay kernels, so that
        oracle and predictors separate at the same stress), even though its
        deviator may hold the cohesion (2/3) Y(p_cut) there.
        """
        top = self.exp.y_max
        pc = self.mat.tension_cutoff
        if pc is not None:
            top = min(top, -pc)
        return max(top, self.sigma)

    @property
    def sigma_min(self) -> float:
        """Most compressive stress sampled so far (extend() samples further)."""
        return min(-self.comp.y_max, self.sigma)

    def extend(self) -> bool:
        """Sample the compression path further; False when it cannot go further."""
        old = self._comp_end
        new = self.rho + 4.0 * (old - self.rho)
        if math.isfinite(self.rmax):
            new = min(new, self.rmax - 0.1 * (self.rmax - old))
        if new > 1e6 * max(self.rho, self.rho_other) or new - old <= 1e-12 * new:
            return False
        if self._comp is not None and self._comp.truncated is not None:
            return False            # the path ends (loses hyperbolicity): no further stress
        self._comp_end = new
        self._comp = None
        return True

    def path_for(self, Sigma: float) -> _Path | None:
        if abs(Sigma - self.sigma) <= self._no_wave:
            return None             # no longitudinal wave on this side (round-off away from sigma_k)
        return self.comp if Sigma < self.sigma else self.exp

    def delta(self, Sigma: float) -> float:
        """Delta(Sigma) = int_{V_k}^{V*} sqrt(-E') dV: U_left = u + Delta, U_right = u - Delta."""
        path = self.path_for(Sigma)
        if path is None:
            return 0.0
        yq = -path.d * Sigma
        if path.d < 0 and yq > path.y_max:
            yq = path.y_max          # beyond the tension limit: the limit state
        return -path.d * path.pieces_and_total(yq)[1]

    def structure(self, Sigma: float, side_sign: int, v_c: float, tau_c: float):
        """Waves and plateaus from the initial state to the contact at Sigma.

        side_sign = -1 for the left side (xi = u - a), +1 for the right one.
        Returns (waves, plateaus, R, U) in order from the far side to the contact.
        """
        wname = "left" if side_sign < 0 else "right"
        path = self.path_for(Sigma)
        p0 = self.point0
        if path is None:
            return [], [p0], self.rho, self.u
        yq = -path.d * Sigma
        if path.d < 0 and yq > path.y_max:
            yq = path.y_max
        pieces = path.envelope(yq)
        if not pieces:
            return [], [p0], self.rho, self.u
        strong = self.mu > 0.0 and self.mat.spec.strength.plastic
        waves, plats = [], [p0]
        u_a = self.u
        n = len(pieces)
        had_precursor = False
        for k, pc in enumerate(pieces):
            kind, ta, tb = pc
            last = k == n - 1
            mag = path.magnitude(pc) + (path.tail_at(yq) if last else 0.0)
            u_b = u_a + side_sign * path.d * mag
            rho_b, p_b, s_b, sig_b = path.state(tb, path.seg_at(path.inside(tb, ta)))
            if last:
                pt = Point(rho_b, u_b, p_b, s_b, sig_b, v_c, tau_c)
            else:
                pt = Point(rho_b, u_b, p_b, s_b, sig_b, self.v, self.tau)
            modes = path.modes(ta, tb)
            if not strong:
                label = kind
            elif modes == {ELASTIC}:
                if kind == "shock":
                    label = "elastic precursor" if not last else "elastic shock"
                    had_precursor = had_precursor or not last
                else:
                    label = "elastic fan"
            elif ELASTIC not in modes:
                label = "plastic shock" if kind == "shock" else "plastic fan"
            else:
                label = kind
            if kind == "shock":
                rho_a = path.rho_of(ta)
                xa, ya = path.xy(ta)
                xb, yb = path.xy(tb)
                if xb > xa:
                    m = math.sqrt(max((yb - ya) / (xb - xa), 0.0))     # mass flux, m^2 = [sigma]/[V]
                else:
                    m = math.sqrt(max(path.C2(ta, tb), 0.0))           # vanishing jump: the characteristic
                D = u_a + side_sign * m / rho_a
                waves.append(Wave("shock", wname, D, D, label))
            else:
                xi_a = u_a + side_sign * math.sqrt(max(path.a2_inside(ta, tb), 0.0))
                xi_b = u_b + side_sign * math.sqrt(max(path.a2_inside(tb, ta), 0.0))
                prof = _fan_profile(path, ta, tb, u_a, side_sign, self.v, self.tau)
                waves.append(Wave("fan", wname, min(xi_a, xi_b), max(xi_a, xi_b), label, prof))
            plats.append(pt)
            u_a = u_b
        return waves, plats, plats[-1].rho, plats[-1].u


def _fan_profile(path: _Path, ta: float, tb: float, u_a: float, side_sign: int, v: float, tau: float):
    """xi -> Point inside a centred fan: the density whose characteristic u -/+ a equals xi."""
    d = path.d
    lo = path.inside(ta, tb)
    hi = path.inside(tb, ta)

    def u_at(t):
        return u_a + side_sign * d * path.int_a(ta, t)     # (2.10), RW branch

    def g(t, xi):
        return u_at(t) + side_sign * math.sqrt(max(path.a2_at(t), 0.0)) - xi

    def profile(xi: float) -> Point:
        glo, ghi = g(lo, xi), g(hi, xi)
        if glo == 0.0:
            t = lo
        elif ghi == 0.0:
            t = hi
        elif glo * ghi > 0.0:
            t = lo if abs(glo) <= abs(ghi) else hi
        else:
            t = brentq(g, lo, hi, args=(xi,), xtol=1e-15 * (hi - lo) + 1e-300, rtol=1e-15, maxiter=200)
        rho, p, s, sig = path.state(t)
        return Point(rho, u_at(t), p, s, sig, v, tau)
    return profile


def _shear(R_L: float, R_R: float, mu_L: float, mu_R: float, L_: _Side, R_: _Side):
    """Tangential velocity and shear stress on the contact, eq. (2.14)."""
    zl = math.sqrt(mu_L * R_L) if mu_L > 0 else 0.0    # R^I b^I = sqrt(mu R), b = sqrt(mu/R)
    zr = math.sqrt(mu_R * R_R) if mu_R > 0 else 0.0
    v1, v2, t1, t2 = L_.v, R_.v, L_.tau, R_.tau
    if zl + zr == 0.0:
        return v1, 0.0, "both media are fluids: the tangential velocity jumps at the contact (V reported = left v)"
    V = (zl * v1 + zr * v2 + t2 - t1) / (zl + zr)
    T = (zl * zr * (v2 - v1) + t2 * zl + t1 * zr) / (zl + zr)
    return V, T, ""


def _contact_states(L_: _Side, R_: _Side, V: float, T: float, zl: float, zr: float):
    """(v, tau) of the plateaus next to the contact: (V, T) on a side with shear strength."""
    vl = V if zl > 0 else L_.v
    vr = V if zr > 0 else R_.v
    return (vl, T if zl > 0 else L_.tau), (vr, T if zr > 0 else R_.tau)


def solve_exact(left: SideState, right: SideState, mat_left, mat_right=None) -> RiemannSolution:
    """Exact solution of the decay of a discontinuity in an elastoplastic medium.

    Parameters
    ----------
    left, right : SideState
        Initial states in the face frame (normal from left to right), SI units;
        ``s`` is the normal deviator s_nn and sigma = s - p.  States must lie on
        or inside the yield surface |s| <= (2/3) Y(p).
    mat_left, mat_right : Material
        The two materials (``mat_right`` defaults to ``mat_left``).

    Returns
    -------
    RiemannSolution
        ``solver = "exact"``; waves from left to right (each side's composite
        wave split into its pieces, then "contact" -- or "gap" when the media
        separate -- and the right side's pieces), the plateaus between them,
        the contact values U, Sigma, V, T, R_left, R_right, U_right, and in
        ``info`` the tension limits of both sides, the shear-wave speeds
        U -/+ b and notes.  Shear waves (eq. 2.14, decoupled by assumption 1)
        are not inserted among the longitudinal waves: the plateaus next to
        the contact carry (V, T), the others the initial (v, tau); only a side
        without any longitudinal wave gets a wave of kind "shear" at U -/+ b
        when its (v, tau) change.

    Raises
    ------
    ValueError
        Non-positive or non-finite input, a density at or beyond the
        material's limit density, a state outside the yield surface, a
        material whose stress path loses hyperbolicity.

    Notes
    -----
    Contact condition U_left(Sigma) = U_right(Sigma) (2.12)-(2.13), solved by
    ``brentq`` on a bracket [Sigma_lo, Sigma_t] that is always valid:
    U_left - U_right grows monotonically with Sigma.  Sigma_t is the
    smaller of the two tension limits; if U_left < U_right there, the media
    separate (``separated = True``, a "gap" wave between U and U_right).
    """
    mat_right = mat_left if mat_right is None else mat_right
    L_ = _Side(left, mat_left, "left")
    R_ = _Side(right, mat_right, "right")
    L_.rho_other, R_.rho_other = R_.rho, L_.rho
    calls = [0]

    def F(S):
        calls[0] += 1
        return (L_.u - R_.u) + L_.delta(S) + R_.delta(S)

    notes = []
    S_t = min(L_.sigma_max, R_.sigma_max)       # the tension limit of the pair
    # F is increasing.  At S_k = max(sigma_left, sigma_right) one side has no wave and the
    # other expands: F(S_k) >= 0 puts the root below S_k (no separation possible) without
    # integrating out to the tension limit; F(S_k) < 0 makes S_k the lower bracket end.
    S_k = max(L_.sigma, R_.sigma)
    S_lo = S_hi = None
    if S_k < S_t:
        F_k = F(S_k)
        if F_k >= 0.0:
            S_hi, F_hi = S_k, F_k
        else:
            S_lo, F_lo = S_k, F_k
    if S_hi is None:
        for side in (L_, R_):       # both sides must reach S_t (a side may have to compress to it)
            while side.sigma_min > S_t:
                if not side.extend():
                    raise RuntimeError(f"exact decay: the {side.name} material {side.mat.name!r} cannot be "
                                       f"compressed to sigma = {S_t:.6g} Pa")
        S_hi, F_hi = S_t, F(S_t)
    separated = F_hi < 0.0
    if separated or F_hi == 0.0:
        Sigma = S_hi
    else:
        for _ in range(120):
            if S_lo is not None:
                break
            S_try = max(L_.sigma_min, R_.sigma_min)
            if S_try < S_hi:
                F_try = F(S_try)
                if F_try <= 0.0:
                    S_lo, F_lo = S_try, F_try
                    break
            side = L_ if L_.sigma_min >= R_.sigma_min else R_
            if not side.extend():
                raise RuntimeError(f"exact decay: no compression of the {side.name} material "
                                   f"{side.mat.name!r} reaches the contact (sampled to "
                                   f"sigma = {side.sigma_min:.6g} Pa)")
        else:
            raise RuntimeError("exact decay: could not bracket the contact stress")
        if F_lo == 0.0:
            Sigma = S_lo
        else:
            scale = max(abs(S_lo), abs(S_hi), abs(L_.sigma), abs(R_.sigma), 1.0)
            Sigma = brentq(F, S_lo, S_hi, xtol=1e-14 * scale, rtol=1e-15, maxiter=400)
    return _assemble(L_, R_, Sigma, separated, calls[0], notes)


def _assemble(L_: _Side, R_: _Side, Sigma: float, separated: bool, iterations: int, notes: list) -> RiemannSolution:
    # contact densities first (the shear impedances of (2.14) need them)
    wl, pl, RL, UL = L_.structure(Sigma, -1, L_.v, L_.tau)
    wr, pr, RR, UR = R_.structure(Sigma, +1, R_.v, R_.tau)
    V, T, note = _shear(RL, RR, L_.mu, R_.mu, L_, R_)
    if note:
        notes.append(note)
    zl = math.sqrt(L_.mu * RL) if L_.mu > 0 else 0.0
    zr = math.sqrt(R_.mu * RR) if R_.mu > 0 else 0.0
    (vl, tl), (vr, tr) = _contact_states(L_, R_, V, T, zl, zr)
    pl[-1] = _with_shear(pl[-1], vl, tl)
    pr[-1] = _with_shear(pr[-1], vr, tr)
    bl = math.sqrt(L_.mu / RL) if L_.mu > 0 else 0.0
    br = math.sqrt(R_.mu / RR) if R_.mu > 0 else 0.0
    # a side without longitudinal waves still has its shear wave: show it if it changes v or tau
    if not wl and (vl != L_.v or tl != L_.tau):
        wl, pl = [Wave("shear", "left", UL - bl, UL - bl, "shear wave")], [L_.point0, pl[-1]]
    if not wr and (vr != R_.v or tr != R_.tau):
        wr, pr = [Wave("shear", "right", UR + br, UR + br, "shear wave")], [R_.point0, pr[-1]]
    if separated:
        mid = Wave("gap", "contact", UL, UR, "gap")
        notes.append("the media separate at the tension limit: a void opens between U and U_right")
    else:
        mid = Wave("contact", "contact", UL, UL, "contact")
    waves = wl + [mid] + wr[::-1]
    plateaus = pl + pr[::-1]
    info = {
        "tension_limit_left": L_.sigma_max,
        "tension_limit_right": R_.sigma_max,
        "shear_speeds": (UL - bl, UR + br),
        "contact_velocity_mismatch": UL - UR,
        "notes": notes,
    }
    return RiemannSolution(solver="exact", U=UL, Sigma=Sigma, V=V, T=T, R_left=RL, R_right=RR,
                           U_right=UR, waves=waves, plateaus=plateaus, separated=separated,
                           iterations=iterations, info=info)


def _with_shear(pt: Point, v: float, tau: float) -> Point:
    return Point(pt.rho, pt.u, pt.p, pt.s, pt.sigma, v, tau)


def solve_exact_boundary(state: SideState, mat, side: str = "left", sigma_b: float = 0.0,
                         tau_b: float = 0.0) -> RiemannSolution:
    """Exact decay at a face where the normal stress is prescribed (free surface: 0).

    Parameters
    ----------
    state : SideState
        The medium's state next to the face.
    mat : Material
    side : {"left", "right"}
        Which boundary of the domain the face is (the convention of
        :func:`soilshock.riemann.api.boundary_vector`): "left" -- the medium
        lies to the right of the face and its wave runs to the right;
        "right" -- the medium lies to the left.
    sigma_b : float
        Prescribed normal stress Sigma on the face [Pa] (0: free surface).
    tau_b : float
        Prescribed shear stress on the face [Pa] (default 0: no friction).

    Returns
    -------
    RiemannSolution
        One side's waves, a "contact" wave labelled "boundary" at the face
        velocity U, and ``VOID`` beyond it.  If the medium cannot carry
        ``sigma_b`` (a tension beyond its limit) it is taken to its tension
        limit and ``separated = True`` (it leaves the boundary).
    """
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right', got {side!r}")
    if not math.isfinite(sigma_b) or not math.isfinite(tau_b):
        raise ValueError(f"sigma_b and tau_b must be finite, got {sigma_b!r}, {tau_b!r}")
    # "right" boundary: the medium is the left side of the face, its wave runs left (2.10, zone I)
    S = _Side(state, mat, "left" if side == "right" else "right")
    side_sign = -1 if side == "right" else 1
    smax = S.sigma_max
    separated = sigma_b > smax + S._no_wave      # a gas reaching sigma_b = 0 at vacuum is not "separated"
    Sigma = min(sigma_b, smax)
    for _ in range(120):
        if Sigma >= S.sigma_min:
            break
        if not S.extend():
            raise RuntimeError(f"exact boundary decay: the material {mat.name!r} does not reach "
                               f"sigma_b = {sigma_b:.6g} Pa")
    w, pl, R, U = S.structure(Sigma, side_sign, S.v, S.tau)
    notes = []
    if S.mu > 0.0:
        z = math.sqrt(S.mu * R)
        # (2.11): T - tau_1 = R b (V - v_1) for a left medium; minus sign for a right one
        V = S.v - side_sign * (tau_b - S.tau) / z
        T = tau_b
    else:
        V, T = S.v, 0.0
        if tau_b != 0.0:
            notes.append("the medium has no shear strength: tau_b ignored (T = 0)")
    pl[-1] = _with_shear(pl[-1], V, T)
    if separated:
        notes.append(f"sigma_b = {sigma_b:.6g} Pa exceeds the tension limit {smax:.6g} Pa: the medium "
                     "separates from the boundary")
    face = Wave("contact", "contact", U, U, "boundary")
    info = {"tension_limit": smax, "notes": notes, "boundary": side}
    if side == "right":
        waves, plateaus = w + [face], pl + [VOID]
        RL, RR = R, math.nan
    else:
        waves, plateaus = [face] + w[::-1], [VOID] + pl[::-1]
        RL, RR = math.nan, R
    return RiemannSolution(solver="exact", U=U, Sigma=Sigma, V=V, T=T, R_left=RL, R_right=RR, U_right=U,
                           waves=waves, plateaus=plateaus, separated=separated, iterations=0, info=info)


def solve_exact_wall(state: SideState, mat, side: str = "left") -> RiemannSolution:
    """Exact decay at a rigid, free-slip wall: the decay against the mirror state.

    The mirror of (rho, u, s, v, tau) is (rho, -u, s, v, -tau), so that by
    symmetry U = 0 and T = 0 on the wall.  ``side`` follows
    :func:`solve_exact_boundary` ("left": the wall is the left boundary, the
    medium lies to its right).  The returned solution covers both halves; the
    half beyond the wall is the image.
    """
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right', got {side!r}")
    mirror = SideState(rho=state.rho, u=-state.u, s=state.s, v=state.v, tau=-state.tau,
                       rho_star=state.rho_star)
    sol = solve_exact(mirror, state, mat, mat) if side == "left" else solve_exact(state, mirror, mat, mat)
    sol.info["boundary"] = f"rigid free-slip wall ({side}); the other half is the mirror image"
    return sol
