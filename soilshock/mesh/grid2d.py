"""The 2D structured grid: cell volumes, face codes, and the ghost layers of nodes and cells.

One structured block of quadrilateral cells: nodes X[i, j], Y[i, j], cell
(i, j) between nodes (i, j), (i+1, j), (i+1, j+1), (i, j+1)
(counter-clockwise); each cell holds a material or void.  In the
axisymmetric problem (nu = 1) y is the radius and x the axis, as in (1.1):
volumes and face areas are per radian, V = int y dA.  Arrays are ghosted
(:mod:`.ghosts`): the interior cell (i, j) at (i + NG, j + NG), nodes and
faces with the same offset.

The face codes say what each face is: ``FACE_FLOW`` (the same material on
both sides: mass crosses it), ``FACE_INTERFACE`` (two materials: a
Lagrangian contact), ``FACE_NONE`` (void on both sides), ``FACE_SLIDE`` (a
face of a slide line, taken by the slide line's kernel), or a boundary kind
(riemann/boundary.py) for the sides of the domain and for faces between a
material and void (free surfaces).
"""

from __future__ import annotations

import numpy as np

from ..kernel import unmanaged, unmanaged_apart
from ..riemann import boundary as B
from .ghosts import NG, mirrors

FACE_FLOW = -1        # the same material on both sides: mass crosses it
FACE_INTERFACE = -2   # two materials: a Lagrangian contact (no mass crosses it)
FACE_NONE = -3        # void on both sides
FACE_SLIDE = -4       # a face of a slide line: its decays are taken by the slide line (non-matching nodes)

#: the type of the face codes, the media's sides and the value indices (CI, SI, VI, CJ, SJ, VJ): small
#: integers, one byte each (as int64 they were 42 of a 2D run's bytes per cell, speed2d); the kernels
#: read them as ints (faces.i_face, j_face)
FACE_CODE_DTYPE = np.int8

# sides (bc_kind[side], bc_value[side])
LEFT = 0     # i = 0
RIGHT = 1    # i = nx
BOTTOM = 2   # j = 0 (the axis in the axisymmetric problem)
TOP = 3      # j = ny
SIDES = ("left", "right", "bottom", "top")


@unmanaged
def polygon_volume(nu, x0, y0, x1, y1, x2, y2, x3, y3):
    """Area (nu = 0) or volume per radian int y dA (nu = 1) of a quadrilateral.

    Vertices counter-clockwise for a positive result; exact for straight
    edges.  Taken about the first vertex: a small cell far from the origin
    would otherwise lose digits to cancellation in the shoelace sums.
    """
    dx1 = x1 - x0
    dy1 = y1 - y0
    dx2 = x2 - x0
    dy2 = y2 - y0
    dx3 = x3 - x0
    dy3 = y3 - y0
    c12 = dx1 * dy2 - dx2 * dy1
    c23 = dx2 * dy3 - dx3 * dy2
    area = 0.5 * (c12 + c23)
    if nu == 0:
        return area
    return area * y0 + (c12 * (dy1 + dy2) + c23 * (dy2 + dy3)) / 6.0


@unmanaged
def cell_volumes(nu, X, Y, V):
    """V[i, j] of every interior cell of the ghosted nodes X, Y (V ghosted like the cells)."""
    nx = X.shape[0] - 1 - 2 * NG
    ny = X.shape[1] - 1 - 2 * NG
    for i in range(NG, NG + nx):
        for j in range(NG, NG + ny):
            V[i, j] = polygon_volume(nu, X[i, j], Y[i, j], X[i + 1, j], Y[i + 1, j], X[i + 1, j + 1],
                                     Y[i + 1, j + 1], X[i, j + 1], Y[i, j + 1])


def ghosted(a: np.ndarray, fill=0) -> np.ndarray:
    """A ghosted, C-contiguous copy of an interior array (NG layers each side, ``fill`` there)."""
    shape = (a.shape[0] + 2 * NG, a.shape[1] + 2 * NG) + a.shape[2:]
    out = np.full(shape, fill, dtype=a.dtype)
    out[NG: NG + a.shape[0], NG: NG + a.shape[1]] = a
    return out


def interior(a: np.ndarray) -> np.ndarray:
    """The interior view of a ghosted 2D array (cells, nodes or faces)."""
    return a[NG: a.shape[0] - NG, NG: a.shape[1] - NG]


def face_codes(mid: np.ndarray, bc_kind: np.ndarray):
    """Face codes (FACE_FLOW ...) from the interior cells' materials (-1 void) and the sides' kinds.

    Returns CI, SI, VI for the i-faces and CJ, SJ, VJ for the j-faces (interior
    shapes): the code, the side of the medium at a boundary or free surface
    (+1 below/left of the face) and the index of the face's value in bc_value
    (-1: none).
    """
    CI, SI, VI = _face_codes_along(mid, bc_kind, LEFT, RIGHT)
    CJ, SJ, VJ = (a.T.copy() for a in _face_codes_along(mid.T, bc_kind, BOTTOM, TOP))
    return CI, SI, VI, CJ, SJ, VJ


def _face_codes_along(mid: np.ndarray, bc_kind: np.ndarray, k_lo: int, k_hi: int):
    """The codes of the faces between mid[f - 1] and mid[f] along the first axis (face_codes; whole
    arrays: a loop over the faces took 2.6 s of set-up at 10^6 cells)."""
    n, m = mid.shape
    C = np.full((n + 1, m), FACE_NONE, dtype=FACE_CODE_DTYPE)
    S = np.zeros((n + 1, m), dtype=FACE_CODE_DTYPE)
    V = np.full((n + 1, m), -1, dtype=FACE_CODE_DTYPE)
    for f, cell, side, k in ((0, mid[0], -1, k_lo), (n, mid[n - 1], 1, k_hi)):   # the grid's ends
        medium = cell >= 0
        C[f, medium], S[f, medium], V[f, medium] = bc_kind[k], side, k
    ma, mb = mid[:-1], mid[1:]
    Ci, Si = C[1:n], S[1:n]
    free = (ma < 0) != (mb < 0)          # a free surface: medium on one side only
    Ci[free] = B.FREE
    Si[free] = np.where(mb[free] < 0, 1, -1)
    both = (ma >= 0) & (mb >= 0)
    Ci[both] = np.where(ma[both] == mb[both], FACE_FLOW, FACE_INTERFACE)
    return C, S, V


@unmanaged_apart
def fill_ghost_nodes(X, Y):
    """Ghost nodes: the interior ones reflected through the boundary node along each grid line.

    The i-sides first (interior rows), then the j-sides over the whole width,
    so that the corner ghosts are reflections of reflections.
    """
    nxn = X.shape[0] - 2 * NG   # interior nodes per row: nx + 1
    nyn = X.shape[1] - 2 * NG
    lo = NG
    hi_i = NG + nxn - 1
    hi_j = NG + nyn - 1
    for k in range(1, NG + 1):
        for j in range(NG, NG + nyn):
            X[lo - k, j] = 2.0 * X[lo, j] - X[lo + k, j]
            Y[lo - k, j] = 2.0 * Y[lo, j] - Y[lo + k, j]
            X[hi_i + k, j] = 2.0 * X[hi_i, j] - X[hi_i - k, j]
            Y[hi_i + k, j] = 2.0 * Y[hi_i, j] - Y[hi_i - k, j]
    for k in range(1, NG + 1):
        for i in range(X.shape[0]):
            X[i, lo - k] = 2.0 * X[i, lo] - X[i, lo + k]
            Y[i, lo - k] = 2.0 * Y[i, lo] - Y[i, lo + k]
            X[i, hi_j + k] = 2.0 * X[i, hi_j] - X[i, hi_j - k]
            Y[i, hi_j + k] = 2.0 * Y[i, hi_j] - Y[i, hi_j - k]


@unmanaged_apart
def fill_ghost_cells(bc_kind, bc_value, mid, W, aux, flips):
    """Ghost cells from the sides' kinds (ghosts.py): the mirror image (components ``flips[0]`` negated
    across the i-sides, ``flips[1]`` across the j-sides; the first of each is the side's normal
    velocity, which a driven side mirrors in the frame of its piston, u -> 2 u_b - u) or the edge
    cell repeated; the j-sides after the i-sides, over the whole width, so that the corners follow
    both."""
    nx = W.shape[0] - 2 * NG
    ny = W.shape[1] - 2 * NG
    nq = W.shape[2]
    na = aux.shape[2]
    for side in range(2):  # LEFT, RIGHT
        mirror = mirrors(bc_kind[side])
        for k in range(1, NG + 1):
            if side == 0:
                dst = NG - k
                src = NG + k - 1 if mirror else NG
            else:
                dst = NG + nx - 1 + k
                src = NG + nx - k if mirror else NG + nx - 1
            for j in range(NG, NG + ny):
                for q in range(nq):
                    W[dst, j, q] = W[src, j, q]
                if mirror:
                    for q in flips[0]:
                        W[dst, j, q] = -W[src, j, q]
                    if bc_kind[side] == B.VELOCITY:
                        W[dst, j, flips[0][0]] = 2.0 * bc_value[side] - W[src, j, flips[0][0]]
                for q in range(na):
                    aux[dst, j, q] = aux[src, j, q]
                mid[dst, j] = mid[src, j]
    for side in range(2):  # BOTTOM, TOP
        mirror = mirrors(bc_kind[2 + side])
        for k in range(1, NG + 1):
            if side == 0:
                dst = NG - k
                src = NG + k - 1 if mirror else NG
            else:
                dst = NG + ny - 1 + k
                src = NG + ny - k if mirror else NG + ny - 1
            for i in range(W.shape[0]):
                for q in range(nq):
                    W[i, dst, q] = W[i, src, q]
                if mirror:
                    for q in flips[1]:
                        W[i, dst, q] = -W[i, src, q]
                    if bc_kind[2 + side] == B.VELOCITY:
                        W[i, dst, flips[1][0]] = 2.0 * bc_value[2 + side] - W[i, src, flips[1][0]]
                for q in range(na):
                    aux[i, dst, q] = aux[i, src, q]
                mid[i, dst] = mid[i, src]
