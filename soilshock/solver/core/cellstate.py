"""A cell's equation-of-state quantities, and its state after the corrector.

The one place the schemes ask a material for the pressure and the
longitudinal speed of a cell (:func:`eos_state`), and the common end of the
1D and 2D correctors (:func:`compacted_state`: mass, volume and transported
memory to density, memory, pressure and speed, with the checks of the
density's range).  Per-cell cached quantities live in ``aux[..., AUX_P]`` and
``aux[..., AUX_A]``.
"""

from __future__ import annotations

import math

from ...kernel import unmanaged
from ...materials import layout as L
from ...materials.eos import pressure_c2, unloading_speed2
from ...materials.strength import longitudinal_speed2
from .status import ERR_DENSITY, ERR_MAX_DENSITY, ERR_NAN, OK

#: below this fraction of its reference density a cell counts as void (see the correctors)
VOID_FRACTION = 1e-3

# per-cell derived quantities kept between steps (aux[..., k])
AUX_P = 0    # pressure
AUX_A = 1    # longitudinal speed a, a^2 = c^2 + 4 mu/(3 rho) (kept, not a^2: faces and the
             # time step need a, and a square root per cell is cheaper than one per face)
NAUX = 2


@unmanaged
def separated(mat, p, rho, rho_star):
    """Has the material come apart (tension cut-off reached below its largest density)?

    Soil unloaded below the density at which its branch reaches the cut-off
    is a loose aggregate: no pressure beyond p_cut and no shear strength.  Its
    wave speed (time step, impedance) is the speed it regains when it is
    pushed together again, C_u(rho*) at the top of its unloading branch, not
    sqrt(4 mu/(3 rho)), which would grow without bound as a void opens.
    Soil at rest on its loading curve (rho = rho*) is not separated.
    """
    return p <= mat[L.P_CUT] and rho < rho_star


@unmanaged
def eos_state(mat, rho, rho_star):
    """(p, a^2, separated) of a material point: the one place the schemes ask their EOS.

    a^2 is the longitudinal speed squared (2.3), or for separated soil the
    reloading speed C_u(rho*)^2 (see :func:`separated`).
    """
    p, c2 = pressure_c2(mat, rho, rho_star)
    if separated(mat, p, rho, rho_star):
        return p, unloading_speed2(mat, rho_star), True
    return p, longitudinal_speed2(mat, rho, c2), False


@unmanaged
def compacted_state(mat, M, volume, MR):
    """A cell's (status, 1/M, rho, rho*, p, a^2, separated) from its mass, volume and M rho*.

    The compaction memory rho* (transported as M rho*) never falls below the
    density; the density must be positive and below the material's limit.
    The 1D and 2D correctors both end here.
    """
    if not (M > 0.0):
        return (ERR_DENSITY if math.isfinite(M) else ERR_NAN), 0.0, 0.0, 0.0, 0.0, 0.0, False
    inv_M = 1.0 / M
    rho = M / volume
    if rho >= mat[L.RHO_MAX]:
        return ERR_MAX_DENSITY, inv_M, rho, rho, 0.0, 0.0, False
    rs = MR * inv_M
    if rs < rho:
        rs = rho
    p, a2, sep = eos_state(mat, rho, rs)
    return OK, inv_M, rho, rs, p, a2, sep
