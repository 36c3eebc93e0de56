"""Node motion of a grid whose material surfaces move with the material (``motion = "surfaces"``).

Nodes on an interface or a free or loaded surface (Lagrangian faces) take
the mean contact velocity of those faces, from their decays on the current
grid; the other nodes are redistributed between them along the grid lines,
as the 1D grid's interior faces are (the combined Lagrange-Euler grid of the
paper).  A slide line's rows slide along each other (slideline.py).
"""

from __future__ import annotations

from ...kernel import unmanaged
from ...mesh.ghosts import NG
from ...mesh.grid2d import BOTTOM, FACE_INTERFACE, FACE_SLIDE, LEFT, RIGHT, TOP
from ..core.boundaries import BC_FREE, BC_STRESS, BC_VELOCITY
from .data import F_ULX, F_ULY, F_URX, F_URY
from .faces import i_face, j_face
from .slideline import slide_line


@unmanaged
def _lagrangian(code):
    return code == FACE_INTERFACE or code == BC_FREE or code == BC_STRESS or code == BC_VELOCITY


@unmanaged
def _moves_through(kind):
    """Do the nodes of a side of this kind move along its normal (a free, loaded or driven side)?"""
    return kind == BC_FREE or kind == BC_STRESS or kind == BC_VELOCITY


@unmanaged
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
    """
    X = nodes.X
    Y = nodes.Y
    VX = nodes.VX
    VY = nodes.VY
    mid = cells.mid
    CI = faces.CI
    CJ = faces.CJ
    FI = faces.FI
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
    for i in range(i0, i0 + nx + 1):
        for j in range(j0, j0 + ny + 1):
            VX[i, j] = 0.0
            VY[i, j] = 0.0
            cnt[i, j] = 0.0
    for i in range(i0, i0 + nx + 1):
        for j in range(j0, j0 + ny):
            if not _lagrangian(CI[i, j]):
                continue
            if not i_face(prm, mats, nodes, cells, faces, states, i, j, False, scratch):
                return False
            vx = 0.5 * (FI[i, j, F_ULX] + FI[i, j, F_URX])
            vy = 0.5 * (FI[i, j, F_ULY] + FI[i, j, F_URY])
            for jj in (j, j + 1):
                VX[i, jj] += vx
                VY[i, jj] += vy
                cnt[i, jj] += 1.0
    for i in range(i0, i0 + nx):
        for j in range(j0, j0 + ny + 1):
            slide = CJ[i, j] == FACE_SLIDE
            if not (_lagrangian(CJ[i, j]) or slide):
                continue
            if not j_face(prm, mats, nodes, cells, faces, states, i, j, False, scratch):
                return False
            if slide:  # its geometry, for slide_line below
                continue
            vx = 0.5 * (FJ[i, j, F_ULX] + FJ[i, j, F_URX])
            vy = 0.5 * (FJ[i, j, F_ULY] + FJ[i, j, F_URY])
            for ii in (i, i + 1):
                VX[ii, j] += vx
                VY[ii, j] += vy
                cnt[ii, j] += 1.0
    if js >= 0 and not slide_line(prm, mats, nodes, cells, faces, states, work, False):
        return False
    for i in range(i0, i0 + nx + 1):
        for j in range(j0, j0 + ny + 1):
            if cnt[i, j] > 0.0:
                VX[i, j] /= cnt[i, j]
                VY[i, j] /= cnt[i, j]
            cnty[i, j] = cnt[i, j]
    if js >= 0:
        # the slide line's lower row moves normally with its material surfaces (y: the mean of
        # their contact velocities; where the soil flows across, the nodes are redistributed as
        # interior ones); along the line its nodes are redistributed like interior ones.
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
    # no motion through the fixed sides
    for j in range(j0, j0 + ny + 1):
        if not _moves_through(bc_kind[LEFT]):
            VX[i0, j] = 0.0
        if not _moves_through(bc_kind[RIGHT]):
            VX[i0 + nx, j] = 0.0
    for i in range(i0, i0 + nx + 1):
        if not _moves_through(bc_kind[BOTTOM]):
            VY[i, j0] = 0.0
        if not _moves_through(bc_kind[TOP]):
            VY[i, j0 + ny] = 0.0
    if js >= 0:
        # the upper row slides: its x velocity is redistributed along it, its y velocity follows
        # the lower row's polyline (at the node's x, with the slope of the line)
        for i in range(i0, i0 + nx + 1):
            cnty[i, js + 1] = 1.0
    # redistribution along rows (x velocity) and columns (y velocity)
    for j in range(j0, j0 + ny + 1):
        _redistribute(X[i0:i0 + nx + 1, j], VX[i0:i0 + nx + 1, j], cnt[i0:i0 + nx + 1, j])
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
    for i in range(i0, i0 + nx + 1):
        _redistribute(Y[i, j0:j0 + ny + 1], VY[i, j0:j0 + ny + 1], cnty[i, j0:j0 + ny + 1])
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
