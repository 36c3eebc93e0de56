"""Node motion of a grid whose material surfaces move with the material (``motion = "surfaces"``).

Nodes on an interface or a free or loaded surface (Lagrangian faces) take
the mean contact velocity of those faces, from their decays on the current
grid; the other nodes are redistributed between them along the grid lines,
as the 1D grid's interior faces are (the combined Lagrange-Euler grid of the
paper).  A slide line's rows slide along each other (slideline.py).
"""

from __future__ import annotations

from numba import prange

from ...kernel import unmanaged, unmanaged_parallel
from ...mesh.ghosts import NG
from ...mesh.grid2d import BOTTOM, LEFT, RIGHT, TOP
from ..core.boundaries import BC_FREE
from .data import F_ULX, F_ULY, F_URX, F_URY
from .faces import i_face_line, j_face_line, moves_through, moves_with_material
from .slideline import slide_line


#: what _gather_column leaves in work.cnty for _mean_column: along which grid direction a node's own
#: motion is the material's (ANCHORED_BOTH, or only across the free surfaces that alone hold it)
ANCHORED_BOTH = 0.0
ANCHORED_X_ONLY = 1.0   # only free i-faces hold it (a surface whose normal is along x)
ANCHORED_Y_ONLY = 2.0   # only free j-faces hold it


@unmanaged
def _gather_column(VX, VY, cnt, cnty, faces, i, nx, ny):
    """The nodes (i, j) of one column: the sums of their Lagrangian faces' mean contact velocities, and how many.

    In the order of a serial sweep over the faces: the i-faces (i, j - 1) and (i, j), then the
    j-faces (i - 1, j) and (i, j) (a slide face is the slide line's: not here).  ``cnty`` receives
    along which directions the node is an anchor (ANCHORED_*, for :func:`_mean_column`).
    """
    CI = faces.CI
    CJ = faces.CJ
    FI = faces.FI
    FJ = faces.FJ
    for j in range(NG, NG + ny + 1):
        vx = 0.0
        vy = 0.0
        n = 0.0
        free_i = 0
        free_j = 0
        other = 0
        for jj in (j - 1, j):
            if NG <= jj < NG + ny and moves_with_material(CI[i, jj]):
                vx += 0.5 * (FI[i, jj, F_ULX] + FI[i, jj, F_URX])
                vy += 0.5 * (FI[i, jj, F_ULY] + FI[i, jj, F_URY])
                n += 1.0
                if CI[i, jj] == BC_FREE:
                    free_i += 1
                else:
                    other += 1
        for ii in (i - 1, i):
            if NG <= ii < NG + nx and moves_with_material(CJ[ii, j]):
                vx += 0.5 * (FJ[ii, j, F_ULX] + FJ[ii, j, F_URX])
                vy += 0.5 * (FJ[ii, j, F_ULY] + FJ[ii, j, F_URY])
                n += 1.0
                if CJ[ii, j] == BC_FREE:
                    free_j += 1
                else:
                    other += 1
        VX[i, j] = vx
        VY[i, j] = vy
        cnt[i, j] = n
        if other == 0 and free_j == 0 and free_i > 0:
            cnty[i, j] = ANCHORED_X_ONLY
        elif other == 0 and free_i == 0 and free_j > 0:
            cnty[i, j] = ANCHORED_Y_ONLY
        else:
            cnty[i, j] = ANCHORED_BOTH


@unmanaged
def _mean_column(VX, VY, cnt, cnty, i, ny):
    """The nodes (i, j) of one column: the mean of their faces' velocities; the anchors of its row and column.

    A node that only free surfaces across one grid direction hold (its i-faces, a surface whose
    normal is along x, or its j-faces; ``cnty`` as :func:`_gather_column` left it) is an anchor
    along that direction only: along the surface its motion is not the material's but the grid's,
    redistributed as an interior node's.  Moved along the surface with the material, such a node
    left the nodes beside it behind: the sand's surface column beside a rod rose 1 mm (two 0.5 mm
    cells) against the next column in 80 us and its cells folded (verification.md 8.2).
    """
    for j in range(NG, NG + ny + 1):
        along = cnty[i, j]
        cnty[i, j] = cnt[i, j]
        if cnt[i, j] > 0.0:
            VX[i, j] /= cnt[i, j]
            VY[i, j] /= cnt[i, j]
            if along == ANCHORED_X_ONLY:
                cnty[i, j] = 0.0
            elif along == ANCHORED_Y_ONLY:
                cnt[i, j] = 0.0


@unmanaged
def _redistribute_row(X, VX, cnt, j, nx):
    _redistribute(X[NG:NG + nx + 1, j], VX[NG:NG + nx + 1, j], cnt[NG:NG + nx + 1, j])


@unmanaged
def _redistribute_column(Y, VY, cnty, i, ny):
    _redistribute(Y[i, NG:NG + ny + 1], VY[i, NG:NG + ny + 1], cnty[i, NG:NG + ny + 1])


@unmanaged_parallel
def surface_node_velocities(prm, mats, nodes, cells, faces, states, work):
    """Node velocities (into nodes.VX, nodes.VY) of a grid whose material surfaces move with the material.

    ``prm.dt`` must be 1.0 (the decays are taken on the current grid, at
    rest).  Nodes on an interface or a free or loaded surface (Lagrangian
    faces) take the mean contact velocity (U n + V t, the gap's middle if the
    media separate) of those faces; the velocity normal to a wall, symmetry
    or transmitting side is zero.  Every other node is redistributed: its x
    velocity interpolated along its grid row between the nearest nodes that
    are Lagrangian or on the left/right side, its y velocity along its column
    likewise.  A driven side (``velocity``) is a material surface whose contact moves with the
    piston.  A slide line (prm.js >= 0): the nodes of both its rows are
    redistributed along their rows (unless another Lagrangian face holds
    them); the lower row's move normally with their faces' contact
    velocities, the upper row's with the lower row's polyline (the simulation
    keeps them on it).  At second order the decays are those of the step's
    face states (``states``, muscl.py: the contact velocities at the half
    step, as the 1D Lagrangian faces move with their order-2 decays).
    work.cnt and work.cnty are work arrays (the anchors of
    the rows and of the columns).  Returns False if a decay failed.

    The passes over every node run over the grid's columns (or rows) in
    parallel (numba's prange): each node gathers its faces' velocities in
    the order a serial sweep over the faces added them (its i-faces below
    and above, then its j-faces left and right), so the result is the same
    bit for bit for any number of threads.  The decays themselves (the
    surfaces' faces only) run on one thread.
    """
    X = nodes.X
    Y = nodes.Y
    VX = nodes.VX
    VY = nodes.VY
    mid = cells.mid
    FJ = faces.FJ
    bc_kind = prm.bc_kind
    js = prm.js
    cnt = work.cnt
    cnty = work.cnty
    cover = work.cover
    scratch = work.scratch
    nx = cells.W.shape[0] - 2 * NG
    ny = cells.W.shape[1] - 2 * NG
    i0 = NG
    j0 = NG
    # the decays on one thread: they are few (the surfaces' faces), and each parallel loop
    # would compile another copy of them (kernel.py)
    for i in range(i0, i0 + nx + 1):
        if i_face_line(prm, mats, nodes, cells, faces, states, i, False, True, scratch) >= 0:
            return False
    for i in range(i0, i0 + nx):
        if j_face_line(prm, mats, nodes, cells, faces, states, i, False, True, scratch) >= 0:
            return False
    for i in prange(i0, i0 + nx + 1):
        _gather_column(VX, VY, cnt, cnty, faces, i, nx, ny)
    if js >= 0 and not slide_line(prm, mats, nodes, cells, faces, states, work, False):
        return False
    for i in prange(i0, i0 + nx + 1):
        _mean_column(VX, VY, cnt, cnty, i, ny)
    if js >= 0:
        # the slide line's lower row moves normally with its material surfaces (y: the mean of
        # their contact velocities; where the soil flows across, see below); along the line its
        # nodes are redistributed like interior ones.
        # A node another Lagrangian face holds (the rod's corner, on its end face) moves with
        # that face: the mean with the slide faces would carry the corner out with the soil
        # that flows around it.  Along the line, a node that
        # followed the rod's side would shear the rod's top row of cells against the rows below,
        # which are redistributed between the rear and the end face
        for i in range(i0, i0 + nx + 1):
            vy = 0.0
            n = 0.0
            for a in (i - 1, i):
                if i0 <= a < i0 + nx and mid[a, js - 1] >= 0 and cover[2, a] == 0.0:  # a material surface
                    vy += FJ[a, js, F_ULY]
                    n += 1.0
            if n > 0.0 and cnt[i, js] == 0.0:  # (a node another Lagrangian face holds keeps its motion)
                VY[i, js] = vy / n
                cnty[i, js] = 1.0
        # where no surface holds the lower row (the soil flows across the line: ahead of a rod), its
        # y velocity is interpolated along the row between the nodes that are held and the row's
        # ends, and the row is then an anchor of every column.  Redistributed in its columns instead,
        # such a node took the y velocity of the upper row's node of its column, which follows the
        # lower row's polyline at another x (slope times their x velocities' difference): an odd-even
        # zig-zag of the line grew from round-off, tenfold every 10 us on 0.5 mm cells, until the
        # cells beside it folded (verification.md 8.6)
        _redistribute(X[i0:i0 + nx + 1, js], VY[i0:i0 + nx + 1, js], cnty[i0:i0 + nx + 1, js])
        for i in range(i0, i0 + nx + 1):
            cnty[i, js] = 1.0
    # no motion through the fixed sides
    for j in range(j0, j0 + ny + 1):
        if not moves_through(bc_kind[LEFT]):
            VX[i0, j] = 0.0
        if not moves_through(bc_kind[RIGHT]):
            VX[i0 + nx, j] = 0.0
    for i in range(i0, i0 + nx + 1):
        if not moves_through(bc_kind[BOTTOM]):
            VY[i, j0] = 0.0
        if not moves_through(bc_kind[TOP]):
            VY[i, j0 + ny] = 0.0
    if js >= 0:
        # the upper row slides: its x velocity is redistributed along it, its y velocity follows
        # the lower row's polyline (at the node's x, with the slope of the line)
        for i in range(i0, i0 + nx + 1):
            cnty[i, js + 1] = 1.0
    # redistribution along rows (x velocity) and columns (y velocity)
    for j in prange(j0, j0 + ny + 1):
        _redistribute_row(X, VX, cnt, j, nx)
    if js >= 0:
        k = i0
        for i in range(i0, i0 + nx + 1):
            x = X[i, js + 1]
            while k < i0 + nx - 1 and X[k + 1, js] < x:
                k += 1
            dx = X[k + 1, js] - X[k, js]
            w = (x - X[k, js]) / dx if dx > 0.0 else 0.0
            w = min(max(w, 0.0), 1.0)
            slope = (Y[k + 1, js] - Y[k, js]) / dx if dx > 0.0 else 0.0
            vy_line = VY[k, js] + w * (VY[k + 1, js] - VY[k, js])
            vx_line = VX[k, js] + w * (VX[k + 1, js] - VX[k, js])
            VY[i, js + 1] = vy_line + slope * (VX[i, js + 1] - vx_line)
    for i in prange(i0, i0 + nx + 1):
        _redistribute_column(Y, VY, cnty, i, ny)
    return True


@unmanaged
def _redistribute(pos, vel, anchored):
    """Along one grid line: velocities between anchors (anchored > 0, and both ends) in proportion to position."""
    n = pos.shape[0] - 1
    a = 0
    for b in range(1, n + 1):
        if anchored[b] > 0.0 or b == n:
            span = pos[b] - pos[a]
            for k in range(a + 1, b):
                x = (pos[k] - pos[a]) / span if span != 0.0 else (k - a) / (b - a)
                vel[k] = vel[a] + x * (vel[b] - vel[a])
            a = b
