"""Face values of a radial flow shared by the 1D and 2D schemes (cylindrical, spherical, axisymmetric).

The first-order decay at a face sees piecewise-constant cells; in a radial
flow two such reconstructions to the face keep it from reading the geometry
as a jump (docs/models.md 13.2, 13.2a): the normal stress along the static
equilibrium (each scheme's ``equilibrium_shift`` / ``radial_shift``) and the
velocity along the divergence-free flow (:func:`divergence_free_velocity`).
"""

from __future__ import annotations

from ...kernel import unmanaged


@unmanaged
def divergence_free_velocity(nu, r_c, r_face, u, du_across, du_away):
    """The velocity of a cell (centre r_c, velocity u) at its face r_face, along the divergence-free flow.

    A flow that keeps every volume, u = u_c (r_c / r)^nu, has a velocity
    gradient -nu u / r; with piecewise-constant cells, neighbours then differ
    by Delta u ~ -nu u Delta r / r.  A first-order decay that saw the raw
    cell values would read that jump as a collision and put
    Z_l Z_r / (Z_l + Z_r) |Delta u| of compression into the face stress: the
    cells are then left less compressed than their faces by about
    rho a Delta r nu |u| / (2 r), which on the stiff unloading branch of a
    compacted soil (rho a ~ 1e7 Pa s/m) exceeds the whole pressure and opens
    the soil next to an expanding cavity (docs/verification.md, section 6).
    Extrapolating u to the face along the divergence-free flow removes that
    (exactly for such a flow), as :func:`equilibrium_shift` does for the
    stress of a body at rest; the jump the decay sees is then that of the
    volumetric strain rate only.

    The increment u_c ((r_c / r_face)^nu - 1) is limited like a slope
    (minmod) by the two one-sided differences of u in the face's direction,
    ``du_across`` (the neighbour across the face minus u) and ``du_away``
    (u minus the neighbour on the other side): it is taken only where u
    falls off monotonically as that flow does, never beyond a neighbour's
    value, and never larger than the divergence-free one.  Near the centre,
    where the flow is not divergence-free (u grows with r), and at extrema,
    the face sees the cell value; planar geometry: u.
    """
    if nu == 0:
        return u
    x = r_c / r_face
    d = u * (x - 1.0) if nu == 1 else u * (x * x - 1.0)
    if d * du_across <= 0.0 or d * du_away <= 0.0:
        return u
    m = abs(d)
    if abs(du_across) < m:
        m = abs(du_across)
    if abs(du_away) < m:
        m = abs(du_away)
    return u + m if d > 0.0 else u - m
