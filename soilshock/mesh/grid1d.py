"""The 1D grid: blocks of material between faces, the motion of each face, the ghost layers.

A 1D run is described as data: :class:`Block` (cells of one material between
r0 and r1, with initial :class:`Region` states and a face motion) and two
boundaries.  This module lays the blocks out (face positions, the material of
each cell, the motion of each face) and fills the ghost layers.

Face motion (``fmode``): fixed faces (``FIXED``, w = 0), Lagrangian faces
(``LAGRANGE``, w = U: material interfaces, free and loaded ends, every face of
a Lagrangian block) and redistributed faces (``REDISTRIBUTE``: they move in
proportion between the non-redistributed faces ``flo``, ``fhi`` of their block,
the combined Lagrange-Euler grid of the paper); ``anchor`` marks the faces
that redistributed ones move between.

Indices are ghosted (:mod:`.ghosts`): interior cell i is stored at i + NG,
face f (between interior cells f - 1 and f) at f + NG.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernel import unmanaged_apart
from ..materials import Material
from ..riemann import boundary as B
from ..riemann import state as Q
from .geometry1d import GEOMETRIES
from .ghosts import NG, mirrors

# face motion
FIXED = 0
LAGRANGE = 1
REDISTRIBUTE = 2
MOTIONS = {"euler": FIXED, "lagrange": LAGRANGE, "redistribute": REDISTRIBUTE}

#: fbc[f] of a face inside the domain (else 0: the left end, 1: the right end)
INTERIOR = -1


@dataclass
class Region:
    """Initial state on [r0, r1) of a block."""

    r0: float
    r1: float
    state: object  # riemann.SideState


@dataclass
class Block:
    """Cells of one material between r0 and r1."""

    material: Material
    r0: float
    r1: float
    cells: int
    regions: list[Region]
    motion: str = "euler"
    name: str = ""


def lay_out_blocks(blocks: list[Block], geometry: str) -> tuple[list[Material], np.ndarray, np.ndarray]:
    """Check the blocks and lay out their faces: (materials, face positions, material index per cell).

    Interior arrays (no ghosts): n + 1 faces, n cells.
    """
    if not blocks:
        raise ValueError("a 1D run needs at least one block")
    nu = GEOMETRIES[geometry]
    mats: list[Material] = []
    faces = [np.array([blocks[0].r0])]
    mid: list[int] = []
    for k, b in enumerate(blocks):
        if b.material not in mats:
            mats.append(b.material)
        if b.cells < 1:
            raise ValueError(f"block {b.name or k}: cells must be >= 1, got {b.cells}")
        if not b.r1 > b.r0:
            raise ValueError(f"block {b.name or k}: r1 must exceed r0, got {b.r0} .. {b.r1}")
        if k > 0 and abs(b.r0 - blocks[k - 1].r1) > 1e-12 * max(1.0, abs(b.r0)):
            raise ValueError(f"block {b.name or k} starts at {b.r0} but the previous one ends at "
                             f"{blocks[k - 1].r1}: blocks must touch")
        if b.motion not in MOTIONS:
            raise ValueError(f"block {b.name or k}: motion must be one of {', '.join(MOTIONS)}, got {b.motion!r}")
        if nu > 0 and b.r0 < 0:
            raise ValueError(f"block {b.name or k}: r must be >= 0 in {geometry} geometry")
        faces.append(np.linspace(b.r0, b.r1, b.cells + 1)[1:])
        mid += [mats.index(b.material)] * b.cells
    return mats, np.ascontiguousarray(np.concatenate(faces), dtype=np.float64), np.array(mid, dtype=np.int64)


def initial_cell_states(blocks: list[Block], rf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cell states W (layout riemann/state.py) and hoop deviators from the blocks' regions (interior)."""
    n = len(rf) - 1
    W = np.zeros((n, Q.NQ))
    stt = np.zeros(n)
    centres = 0.5 * (rf[:-1] + rf[1:])
    c0 = 0
    for b in blocks:
        for i in range(c0, c0 + b.cells):
            x = centres[i]
            reg = next((r for r in b.regions if r.r0 <= x < r.r1), None)
            if reg is None:
                reg = min(b.regions, key=lambda r: min(abs(x - r.r0), abs(x - r.r1)))
            W[i] = reg.state.vector(b.material)
            stt[i] = -0.5 * reg.state.s  # uniaxial initial deviator: s_tt = -s_rr/2
        c0 += b.cells
    return W, stt


def face_motion(blocks: list[Block], lagrangian_ends: tuple[bool, bool]) -> tuple[np.ndarray, ...]:
    """(fmode, flo, fhi, anchor) of the n + 1 faces (interior indices; see the module docstring).

    A block's own mode inside it, Lagrangian at block ends (interfaces) and at
    the domain ends in ``lagrangian_ends`` (free and loaded ends), fixed at the
    other domain ends; redistributed faces anchored at their block's ends.
    """
    fmode, flo, fhi = [], [], []
    start = 0
    for b in blocks:
        end = start + b.cells
        for f in range(start, end + 1):
            if len(fmode) > f:  # the shared face between two blocks: an interface
                fmode[f], flo[f], fhi[f] = LAGRANGE, f, f
                continue
            fmode.append(MOTIONS[b.motion] if start < f < end else LAGRANGE)
            flo.append(start)
            fhi.append(end)
        start = end
    n = start
    for lag, f in zip(lagrangian_ends, (0, n)):
        fmode[f] = LAGRANGE if lag else FIXED
    fmode = np.array(fmode, dtype=np.int64)
    flo = np.array(flo, dtype=np.int64)
    fhi = np.array(fhi, dtype=np.int64)
    red = fmode == REDISTRIBUTE
    anchor = np.zeros(n + 1, dtype=np.int64)
    anchor[flo[red]] = 1
    anchor[fhi[red]] = 1
    return fmode, flo, fhi, anchor


def ghosted(interior: np.ndarray, fill=0) -> np.ndarray:
    """A C-contiguous array with NG ghost entries before and after the interior ones (along axis 0)."""
    shape = (interior.shape[0] + 2 * NG,) + interior.shape[1:]
    out = np.full(shape, fill, dtype=interior.dtype)
    out[NG: NG + interior.shape[0]] = interior
    return out


def interior(a: np.ndarray, extra: int = 0) -> np.ndarray:
    """The interior view of a ghosted array (``extra`` = 1 for faces: n + 1 of them)."""
    return a[NG: a.shape[0] - NG]


@unmanaged_apart
def fill_ghosts(bc_kind, bc_value, r, mid, W, stt, aux):
    """Fill the NG ghost cells beyond each end from the boundary kinds (ghosts.py), and their faces.

    ``bc_kind[0]``, ``bc_kind[1]``: the left and right boundary kinds, and
    ``bc_value`` their values (the piston velocity of a velocity end); ``r``
    the ghosted face positions (n + 1 + 2 NG), ``mid``, ``W``, ``stt``, ``aux``
    the ghosted cell arrays (n + 2 NG).  Ghost faces are the interior faces
    reflected through the end face.
    """
    nc = W.shape[0]
    n = nc - 2 * NG
    for side in range(2):
        mirror = mirrors(bc_kind[side])
        for k in range(1, NG + 1):
            if side == 0:
                dst = NG - k
                src = NG + k - 1 if mirror else NG
                r[NG - k] = 2.0 * r[NG] - r[NG + k]
            else:
                dst = NG + n - 1 + k
                src = NG + n - k if mirror else NG + n - 1
                r[NG + n + k] = 2.0 * r[NG + n] - r[NG + n - k]
            for q in range(W.shape[1]):
                W[dst, q] = W[src, q]
            if mirror:
                # in the frame of the boundary (at rest but for a piston): u - u_b -> u_b - u
                ub = bc_value[side] if bc_kind[side] == B.VELOCITY else 0.0
                W[dst, Q.U] = 2.0 * ub - W[src, Q.U]
                W[dst, Q.TAU] = -W[src, Q.TAU]
            stt[dst] = stt[src]
            mid[dst] = mid[src]
            for q in range(aux.shape[1]):
                aux[dst, q] = aux[src, q]
