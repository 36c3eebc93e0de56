"""Tabulated loading curve: knots (rho_i, p_i), monotone cubic (PCHIP) between them.

The node slopes are those of SciPy's ``PchipInterpolator`` (Fritsch-Carlson), computed when the
material is built and stored beside the knots; beyond the ends the curve goes on linearly with
the end slopes.  It passes through every knot, is monotone and C1, and is exact for data
taken from a straight line.  docs/models.md, section 4.5.

Slots: TAB_LOAD_OFF, TAB_LOAD_N locate the table rho_0..rho_{n-1}, p_0.., slope_0.. (3 n values).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import model_validator

from ...kernel import unmanaged_inline
from ...units import quantity_list
from .. import layout as L
from ..kinds import EOSKind, check_table, param
from ._cubic import hermite

CODE = 4


class TableEOS(EOSKind):
    """A measured loading curve through the knots (loading_density, loading_pressure)."""

    kind: Literal["table"] = "table"
    loading_density: quantity_list("density") = param(
        ..., description="densities of the loading table, increasing [kg/m^3]",
        source="your measurements (docs/models.md 4.5)")
    loading_pressure: quantity_list("pressure") = param(
        ..., description="pressures of the loading table, non-decreasing [Pa]",
        source="your measurements (docs/models.md 4.5)")

    @model_validator(mode="after")
    def _monotone(self):
        d, p = self.loading_density, self.loading_pressure
        check_table("loading_density", "loading_pressure", "loading table", d, p)
        if any(b < a for a, b in zip(p, p[1:])):
            raise ValueError(f"loading_pressure must not decrease (a loading curve is monotone), got {p}")
        return self

    def loading_nodes(self) -> list[float]:
        return [float(x) for x in self.loading_density]

    def pack(self, material, out) -> None:
        from scipy.interpolate import PchipInterpolator

        d = np.asarray(self.loading_density)
        p = np.asarray(self.loading_pressure)
        out[L.EOS_KIND] = CODE
        out.table(L.TAB_LOAD_OFF, L.TAB_LOAD_N, d, p, PchipInterpolator(d, p).derivative()(d))


Spec = TableEOS

#: a material of this kind (the tests build it and check the kernel against the dispatch)
EXAMPLE = {"reference_density": 1000.0, "eos": "table", "loading_density": [1000.0, 1100.0, 1250.0, 1400.0],
           "loading_pressure": [0.0, 30e6, 120e6, 300e6]}


@unmanaged_inline
def loading(mat, rho):
    """Piecewise cubic Hermite (PCHIP slopes stored) with linear extension."""
    off = int(mat[L.TAB_LOAD_OFF])
    n = int(mat[L.TAB_LOAD_N])
    # table stored as rho_0..rho_{n-1}, p_0.., slope_0..
    r0 = mat[off]
    rn = mat[off + n - 1]
    if rho <= r0:
        m = mat[off + 2 * n]
        return mat[off + n] + m * (rho - r0), m
    if rho >= rn:
        m = mat[off + 3 * n - 1]
        return mat[off + 2 * n - 1] + m * (rho - rn), m
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if mat[off + mid] <= rho:
            lo = mid
        else:
            hi = mid
    return hermite(mat[off + lo], mat[off + hi], mat[off + n + lo], mat[off + 2 * n + lo],
                   mat[off + n + hi], mat[off + 2 * n + hi], rho)
