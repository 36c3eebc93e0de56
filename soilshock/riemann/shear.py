"""Shear (transverse) waves of the decay problem, eq. (2.14).

Under the paper's assumption 1 the shear waves (zones II and IV, speeds
u -/+ b with b^2 = mu/rho, eq. 2.3) do not change the longitudinal ones and
are linear simple waves: across the left wave tau - tau1 = Z1 (v - v1), across
the right wave tau - tau2 = -Z2 (v - v2), with the shear impedances
Z = rho b = sqrt(mu rho) evaluated at the densities next to the contact
(R^I, R^V; the linearized decay of refs [6, 7] uses the initial densities).
"""

from __future__ import annotations

import math


from ..kernel import unmanaged


@unmanaged
def shear_impedance(mu, rho):
    """Z = rho b = sqrt(mu rho)."""
    return math.sqrt(mu * rho) if mu > 0.0 and rho > 0.0 else 0.0


@unmanaged
def shear_decay(zl, zr, vl, vr, taul, taur):
    """Contact tangential velocity V and shear stress T, eq. (2.14).

    With no shear stiffness on either side (two fluids) the tangential
    velocity is discontinuous across the contact and T = 0; V is then the
    mean of the two sides, the value a face between them carries.
    """
    z = zl + zr
    if z <= 0.0:
        return 0.5 * (vl + vr), 0.0
    V = (zl * vl + zr * vr + taur - taul) / z
    T = (zl * zr * (vr - vl) + taur * zl + taul * zr) / z
    return V, T
