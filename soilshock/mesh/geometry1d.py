"""1D geometry: cell volumes and face areas per unit angle, A(r) = r^nu.

nu = 0 planar, 1 cylindrical, 2 spherical (scheme-notes).  A face moving from
r_a to r_b sweeps the volume (r_b^(nu+1) - r_a^(nu+1))/(nu+1); dividing by
(r_b - r_a) gives the mean swept area, and using it for every flux and for
the hoop source makes the scheme satisfy the geometric conservation law (a
uniform state at rest stays so on any face motion) and keeps a hydrostatic
state at rest to round-off.
"""

from __future__ import annotations

from ..kernel import unmanaged

PLANAR = 0
CYLINDRICAL = 1
SPHERICAL = 2
GEOMETRIES = {"planar": PLANAR, "cylindrical": CYLINDRICAL, "spherical": SPHERICAL}


@unmanaged
def cell_volume(nu, r0, r1):
    if nu == 0:
        return r1 - r0
    if nu == 1:
        return 0.5 * (r1 * r1 - r0 * r0)
    return (r1 * r1 * r1 - r0 * r0 * r0) / 3.0


@unmanaged
def swept_area(nu, ra, rb):
    """Mean area of a face moving from ra to rb (its area if ra == rb)."""
    if nu == 0:
        return 1.0
    if nu == 1:
        return 0.5 * (ra + rb)
    return (ra * ra + ra * rb + rb * rb) / 3.0
