"""Cubic Hermite interpolation, shared by the table and sand curves (not a kind)."""

from __future__ import annotations

from ...kernel import unmanaged


@unmanaged
def hermite(x0, x1, y0, m0, y1, m1, x):
    """The cubic through (x0, y0) and (x1, y1) with slopes m0, m1; returns (y, dy/dx) at x."""
    h = x1 - x0
    t = (x - x0) / h
    t2 = t * t
    t3 = t2 * t
    h00 = 2 * t3 - 3 * t2 + 1
    h10 = t3 - 2 * t2 + t
    h01 = -2 * t3 + 3 * t2
    h11 = t3 - t2
    y = h00 * y0 + h10 * h * m0 + h01 * y1 + h11 * h * m1
    dh00 = (6 * t2 - 6 * t) / h
    dh10 = (3 * t2 - 4 * t + 1)
    dh01 = (-6 * t2 + 6 * t) / h
    dh11 = (3 * t2 - 2 * t)
    dy = dh00 * y0 + dh10 * m0 + dh01 * y1 + dh11 * m1
    return y, dy
