"""The node motion's redistribution along whole grid lines, across tiles.

With ``motion = "surfaces"`` a node that no material surface holds moves
with the velocity interpolated along its grid row (x velocity) and its grid
column (y velocity) between the nearest anchors on either side
(godunov2d/motion.py ``_redistribute``: nodes of Lagrangian faces, the
line's ends).  A tile's kernel does this on its box, whose ends are not the
line's: so afterwards each tile recomputes the nodes it owns from the
nearest anchors of the whole line.  Each tile tells the others on its line
of tiles (one allgather per direction) the first and the last anchor it
owns on each grid line: index, position, velocity; the nearest anchor
outside is then the last one of the nearest tile before it that has one
(the first one of the nearest tile after it).  Every node is the serial
formula of the same two anchors, so the velocities are the serial ones bit
for bit.
"""

from __future__ import annotations

import numpy as np

from ..kernel import kernel


@kernel
def line_anchors(pos, vel, anch, along_j, lines, out):
    """First and last anchor of each line l in [l0, l1) among the owned nodes k in [k0, k1) (``lines`` =
    (l0, l1, k0, k1, g0, n_last): global index g0 + k - k0; anchored: anch > 0 or an end 0, n_last):
    out[l - l0] = (g, pos, vel) of both, g = -1: none.  ``along_j``: the lines are columns pos[l, :]."""
    l0, l1, k0, k1, g0, n_last = lines
    for l in range(l0, l1):
        r = l - l0
        out[r, 0] = -1.0
        out[r, 3] = -1.0
        for k in range(k0, k1):
            g = g0 + k - k0
            a = anch[l, k] if along_j else anch[k, l]
            if a > 0.0 or g == 0 or g == n_last:
                p = pos[l, k] if along_j else pos[k, l]
                v = vel[l, k] if along_j else vel[k, l]
                if out[r, 0] < 0.0:
                    out[r, 0] = g
                    out[r, 1] = p
                    out[r, 2] = v
                out[r, 3] = g
                out[r, 4] = p
                out[r, 5] = v


@kernel
def redistribute_owned(pos, vel, anch, along_j, lines, before, after):
    """The owned non-anchor nodes of each line from the nearest anchors of the whole line (as
    motion._redistribute; ``lines`` as for :func:`line_anchors`): ``before[l - l0]``, ``after[l - l0]`` =
    (g, pos, vel) of the nearest anchor before the owned range and after it (g = -1: not needed)."""
    l0, l1, k0, k1, g0, n_last = lines
    for l in range(l0, l1):
        r = l - l0
        ga = before[r, 0]
        pa = before[r, 1]
        va = before[r, 2]
        start = k0
        for k in range(k0, k1 + 1):
            if k < k1:
                g = g0 + k - k0
                a = anch[l, k] if along_j else anch[k, l]
                if not (a > 0.0 or g == 0 or g == n_last):
                    continue
                gb = float(g)
                pb = pos[l, k] if along_j else pos[k, l]
                vb = vel[l, k] if along_j else vel[k, l]
            else:
                if start >= k1:
                    break
                gb = after[r, 0]
                pb = after[r, 1]
                vb = after[r, 2]
            span = pb - pa
            for m in range(start, k):
                gm = g0 + m - k0
                pm = pos[l, m] if along_j else pos[m, l]
                x = (pm - pa) / span if span != 0.0 else (gm - ga) / (gb - ga)
                if along_j:
                    vel[l, m] = va + x * (vb - va)
                else:
                    vel[m, l] = va + x * (vb - va)
            ga = gb
            pa = pb
            va = vb
            start = k + 1


def nearest(table: np.ndarray, me: int) -> tuple[np.ndarray, np.ndarray]:
    """From the allgathered anchors ``table[tile, line, 6]`` of a line of tiles: for tile ``me`` the last
    anchor of the nearest tile before it that has one, and the first of the nearest after it."""
    n_tiles, n_lines, _ = table.shape
    before = np.full((n_lines, 3), -1.0)
    after = np.full((n_lines, 3), -1.0)
    for t in range(me - 1, -1, -1):
        need = before[:, 0] < 0
        has = table[t, :, 3] >= 0
        take = need & has
        before[take] = table[t, take, 3:6]
    for t in range(me + 1, n_tiles):
        need = after[:, 0] < 0
        has = table[t, :, 0] >= 0
        take = need & has
        after[take] = table[t, take, 0:3]
    return before, after
