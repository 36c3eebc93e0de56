"""The halo exchange: each tile's overlap filled with the values their owners computed.

Every value of the grid has one owner (tiling.py); a tile's kernel box also
holds values owned by its neighbours (OVERLAP layers of cells and nodes
beyond each inner side).  :class:`Halo` copies them: for every other tile
whose owned range meets this tile's box, one message each way per exchange
with all the arrays of that exchange packed together (the cells' W, cons,
aux and the nodes' X, Y, VX, VY at the start of a step; VX, VY after the
node motion).  Copies are exact: the overlap then holds the serial values.
"""

from __future__ import annotations

import numpy as np

from ..mesh.ghosts import NG
from .tiling import Tiling

#: message tags of the exchanges
TAG_STEP = 11
TAG_MOTION = 12


def _meet(a, b):
    i0, i1 = max(a[0], b[0]), min(a[1], b[1])
    j0, j1 = max(a[2], b[2]), min(a[3], b[3])
    return (i0, i1, j0, j1) if i0 < i1 and j0 < j1 else None


class Halo:
    """The exchange plan of one rank: what it sends to and receives from each neighbour."""

    def __init__(self, comm, tiling: Tiling, rank: int):
        self.comm = comm
        self.tiling = tiling
        self.rank = rank
        self.box = tiling.box(rank)
        self.sends: list[tuple[int, dict]] = []   # (peer, {kind: global region})
        self.recvs: list[tuple[int, dict]] = []
        for peer in range(tiling.size):
            if peer == rank:
                continue
            out, inc = {}, {}
            for kind in ("cells", "nodes"):
                s = _meet(tiling.owned_of(rank, kind), tiling.box_of(peer, kind))
                r = _meet(tiling.owned_of(peer, kind), tiling.box_of(rank, kind))
                if s:
                    out[kind] = s
                if r:
                    inc[kind] = r
            if out:
                self.sends.append((peer, out))
            if inc:
                self.recvs.append((peer, inc))

    def _local(self, region):
        """The ghosted-array slices of a global region (the box starts at NG in the tile's arrays)."""
        i0, i1, j0, j1 = region
        bi, bj = self.box[0], self.box[2]
        return slice(i0 - bi + NG, i1 - bi + NG), slice(j0 - bj + NG, j1 - bj + NG)

    def _size(self, regions, arrays):
        n = 0
        for kind, reg in regions.items():
            cells = (reg[1] - reg[0]) * (reg[3] - reg[2])
            n += sum(cells * int(np.prod(a.shape[2:], dtype=np.int64)) for a in arrays.get(kind, ()))
        return n

    def exchange(self, arrays: dict[str, tuple[np.ndarray, ...]], tag: int) -> None:
        """Fill the overlap of the ghosted ``arrays`` ({"cells": (...), "nodes": (...)}) from their owners."""
        from mpi4py import MPI

        comm = self.comm
        reqs, bufs = [], []
        for peer, regions in self.recvs:
            buf = np.empty(self._size(regions, arrays))
            bufs.append((buf, regions))
            reqs.append(comm.Irecv(buf, source=peer, tag=tag))
        outs = []
        for peer, regions in self.sends:
            parts = []
            for kind in ("cells", "nodes"):
                if kind in regions:
                    si, sj = self._local(regions[kind])
                    parts += [a[si, sj].ravel() for a in arrays.get(kind, ())]
            buf = np.concatenate(parts) if parts else np.empty(0)
            outs.append(buf)
            reqs.append(comm.Isend(buf, dest=peer, tag=tag))
        MPI.Request.Waitall(reqs)
        for buf, regions in bufs:
            k = 0
            for kind in ("cells", "nodes"):
                if kind not in regions:
                    continue
                si, sj = self._local(regions[kind])
                for a in arrays.get(kind, ()):
                    view = a[si, sj]
                    n = view.size
                    view[...] = buf[k:k + n].reshape(view.shape)
                    k += n
        del outs

    def bytes_per_exchange(self, arrays) -> tuple[int, int]:
        """(bytes sent, messages sent) of one exchange of ``arrays`` by this rank (for the scaling model)."""
        total = 0
        for _, regions in self.sends:
            total += 8 * self._size(regions, arrays)
        return total, len(self.sends)
