"""Shear strength: shear modulus and yield limit Y(p) (Mises intensity).

The deviator obeys (1.2), dS/dt + lambda S = 2 mu e (Prandtl-Reuss with the
Jaumann rate); plastic flow keeps sqrt(3/2 S:S) <= Y(p).  In uniaxial strain
(the face frame of the decay problem, S_yy = S_zz = -S_xx/2) the limit reads
|S_xx| <= (2/3) Y.

Kinds:

* none       mu = 0, Y = 0 (fluid, detonation products)
* elastic    mu > 0, no yield
* mises      Y = Y0 (perfect plasticity; steel, the Table 1 medium)
* grigoryan  Y(p) = min(Y_cap, b + k p); in tension (p < 0) the strength falls
             linearly to zero at p = -b/k and stays zero.  With a tension
             cut-off at p = 0 (the sand) p never falls below 0 and Y >= b, the
             cohesion; what keeps soil from pulling is the contact rule of the
             decay solvers: no tensile normal stress beyond -p_cut across a
             face, else the media separate.
"""

from __future__ import annotations

from ..kernel import unmanaged

from . import layout as L


@unmanaged
def shear_modulus(mat):
    return mat[L.SHEAR_MODULUS]


@unmanaged
def yield_stress(mat, p):
    """Yield limit Y(p) in terms of the Mises intensity sqrt(3/2 S:S), Pa."""
    kind = int(mat[L.STRENGTH_KIND])
    if kind == L.STRENGTH_NONE:
        return 0.0
    if kind == L.STRENGTH_ELASTIC:
        return L.NO_BOUND
    if kind == L.STRENGTH_MISES:
        return mat[L.YIELD0]
    y = mat[L.YIELD0] + mat[L.YIELD_SLOPE] * p
    if y < 0.0:
        return 0.0
    cap = mat[L.YIELD_CAP]
    return cap if y > cap else y


@unmanaged
def longitudinal_speed2(mat, rho, c2):
    """a^2 = c^2 + 4 mu / (3 rho), eq. (2.3)."""
    return c2 + 4.0 * mat[L.SHEAR_MODULUS] / (3.0 * rho)
