"""One tile of a distributed 2D run: a Simulation2D on the tile's kernel box, with the MPI hooks.

A tile is built from the global simulation (rank 0 slices its ghosted
containers: :func:`tile_parts`) and runs the same kernels on its box
(tiling.py): the step's ghost fill, faces, slide line, corrector and node
motion are Simulation2D's.  What a tile adds:

* the halo exchange before each step (:meth:`TileSimulation2D.exchange_step`)
  and the global step, one allreduce(MIN) of the tiles' steps (a minimum is
  exact: the serial step bit for bit);
* after the node velocities (``_motion_done``): the agreement on a failed
  decay (allreduce), the redistribution of the nodes it owns along whole
  grid lines (redistribute.py), the exchange of the node velocities;
* after the step kernel (``_step_done``): the agreement on a failure, the
  one the serial sweep reports (the first pass that fails, in it the lowest
  column, then the lowest row; owned faces and cells before the rest), in
  global indices;
* the snap of a slide line's upper row on a tile that holds both rows but
  not the line's band (the row-local np.interp of Simulation2D.advance).

The sides of the box inside the grid are transmitting for the ghost fill
and the node motion, and their faces are transmitting (or none, beside
void) so that the cells of the box's outermost layer -- wrong by
construction, overwritten by the next exchange -- stay physical states.
"""

from __future__ import annotations

import numpy as np

from ..mesh.ghosts import NG
from ..mesh.grid2d import FACE_NONE
from ..solver.core.boundaries import BC_TRANSMIT, Boundary
from ..solver.godunov2d import data as D
from ..solver.godunov2d.simulation import Simulation2D
from .exchange import TAG_MOTION, TAG_STEP, Halo
from .redistribute import line_anchors, nearest, redistribute_owned
from .tiling import Tiling

#: the attributes of a Simulation2D a tile takes over as they are
_ATTRS = ("geometry", "predictor", "cfl", "adaptive_tolerance", "motion", "threads", "face_velocity", "slide_y",
          "order", "slide_friction", "tension_cutoff", "nu", "mats", "kind", "t", "step", "dt_first", "x", "y")

_NO_FAILURE = 1 << 62


def _order_key(x: float) -> int:
    """An int64 whose order is the order of the float64 x (so a MIN of keys is the MIN of the values)."""
    b = int(np.float64(x).view(np.int64))
    return b if b >= 0 else -(b & 0x7FFFFFFFFFFFFFFF) - 1


def _from_order_key(k: int) -> float:
    b = k if k >= 0 else (-k - 1) | -0x8000000000000000
    return float(np.int64(b).view(np.float64))


def _prescribed(X, Y):  # pragma: no cover - stands for a node_velocity callable (not called after set-up)
    raise RuntimeError("a tile does not evaluate node_velocity")


def tile_parts(g: Simulation2D, tiling: Tiling, rank: int) -> dict:
    """What rank ``rank`` needs to build its tile: slices of ``g``'s ghosted containers and its settings."""
    i0, i1, j0, j1 = tiling.box(rank)
    nx, ny = tiling.nx, tiling.ny
    cut = {"cells": (slice(i0, i1 + 2 * NG), slice(j0, j1 + 2 * NG)),
           "nodes": (slice(i0, i1 + 1 + 2 * NG), slice(j0, j1 + 1 + 2 * NG)),
           "iface": (slice(i0, i1 + 1 + 2 * NG), slice(j0, j1 + 2 * NG)),
           "jface": (slice(i0, i1 + 2 * NG), slice(j0, j1 + 1 + 2 * NG))}
    take = lambda a, kind: np.ascontiguousarray(a[cut[kind]]).copy()  # noqa: E731
    nodes = {k: take(getattr(g.nodes_data, k), "nodes") for k in D.Nodes._fields}
    cells = {k: take(getattr(g.cell_data, k), "cells") for k in D.Cells._fields}
    faces = {k: take(getattr(g.faces, k), "iface" if k.endswith("I") else "jface") for k in D.Faces._fields}
    # the box's sides inside the grid: transmitting (ghost fill, node motion), their faces transmitting
    # from the box's cell, or none beside void
    inner = (i0 > 0, i1 < nx, j0 > 0, j1 < ny)
    sides = list(g._sides)
    bc_kind = np.array(g.bc_kind)
    mid = cells["mid"]
    bnx, bny = i1 - i0, j1 - j0
    for side, is_inner in enumerate(inner):
        if not is_inner:
            continue
        sides[side] = Boundary("transmitting")
        bc_kind[side] = BC_TRANSMIT
        if side < 2:
            f = NG if side == 0 else NG + bnx
            m = mid[f if side == 0 else f - 1, NG:NG + bny]
            C, S, V = faces["CI"], faces["SI"], faces["VI"]
            C[f, NG:NG + bny] = np.where(m >= 0, BC_TRANSMIT, FACE_NONE)
            S[f, NG:NG + bny] = -1 if side == 0 else 1
            V[f, NG:NG + bny] = -1
        else:
            f = NG if side == 2 else NG + bny
            m = mid[NG:NG + bnx, f if side == 2 else f - 1]
            C, S, V = faces["CJ"], faces["SJ"], faces["VJ"]
            C[NG:NG + bnx, f] = np.where(m >= 0, BC_TRANSMIT, FACE_NONE)
            S[NG:NG + bnx, f] = -1 if side == 2 else 1
            V[NG:NG + bnx, f] = -1
    attrs = {k: getattr(g, k) for k in _ATTRS}
    attrs.update(_sides=sides, bc_kind=bc_kind, bc_value=np.array(g.bc_value), regions=[], boundaries={},
                 nodes=None, node_velocity=None if g.node_velocity is None else _prescribed)
    js = g.slide_j
    attrs["slide_j"] = js - j0 if tiling.computes_slide(rank) else -1
    # a tile that holds both rows of the line but not its band keeps the upper row on the lower one too
    attrs["snap_j"] = js - j0 if js >= 0 and attrs["slide_j"] < 0 and j0 <= js and js + 1 <= j1 else -1
    return {"nodes": nodes, "cells": cells, "faces": faces, "attrs": attrs}


class TileSimulation2D(Simulation2D):
    """A Simulation2D on one tile's kernel box (see the module docstring); built by :meth:`from_parts`."""

    #: the overlap cells change after the step (exchange_step): the CFL step is found afresh after it
    _fused_dt = False

    @classmethod
    def from_parts(cls, parts: dict, comm, tiling: Tiling, rank: int) -> "TileSimulation2D":
        self = object.__new__(cls)
        for k, v in parts["attrs"].items():
            setattr(self, k, v)
        self.nodes_data = D.Nodes(**parts["nodes"])
        self.cell_data = D.Cells(**parts["cells"])
        self.faces = D.Faces(**parts["faces"])
        nx = self.cell_data.W.shape[0] - 2 * NG
        self.work = self._make_work(nx)
        self.states = self._make_states(nx, self.cell_data.W.shape[1] - 2 * NG)
        from ..mesh.grid2d import interior

        self.X, self.Y, self.VX, self.VY = (interior(a) for a in self.nodes_data)
        self.mid, self.W, self.cons, self.aux = (interior(a) for a in self.cell_data)
        self.CI, self.SI, self.VI, self.FI, self.CJ, self.SJ, self.VJ, self.FJ = (interior(a) for a in self.faces)
        self.comm = comm
        self.tiling = tiling
        self.rank = rank
        self.halo = Halo(comm, tiling, rank)
        self.next_dt = None
        a, b = tiling.coords(rank)
        # the tiles along one grid row share its x redistribution, along one column its y redistribution
        self.row_comm = comm.Split(b, a) if tiling.tx > 1 else None
        self.col_comm = comm.Split(a + tiling.tx * tiling.ty, b) if tiling.ty > 1 else None
        return self

    def __repr__(self) -> str:
        return f"TileSimulation2D(rank {self.rank}, box {self.tiling.box(self.rank)} of {self.tiling.describe()})"

    # ------------------------------------------------------------------ the step
    def step_arrays(self) -> dict:
        n, c = self.nodes_data, self.cell_data
        return {"cells": (c.W, c.cons, c.aux), "nodes": (n.X, n.Y, n.VX, n.VY)}

    def exchange_step(self) -> None:
        """The overlap from its owners: cells W, cons, aux and nodes X, Y, VX, VY."""
        self.halo.exchange(self.step_arrays(), TAG_STEP)

    def global_dt(self) -> float:
        """The stable step of the whole grid: the halo exchange, then the minimum over the tiles."""
        from mpi4py import MPI

        self.exchange_step()
        return float(self.comm.allreduce(self.stable_dt(), op=MPI.MIN))

    def advance(self, dt: float) -> None:
        if self.snap_j >= 0:
            js = self.snap_j
            self.Y[:, js + 1] = np.interp(self.X[:, js + 1], self.X[:, js], self.Y[:, js])
        super().advance(dt)

    def _motion_done(self, ok: bool) -> bool:
        from mpi4py import MPI

        if not self.comm.allreduce(int(bool(ok)), op=MPI.MIN):
            return False
        if self.tiling.tx > 1:
            self._redistribute(along_j=False)
        if self.tiling.ty > 1:
            self._redistribute(along_j=True)
        n = self.nodes_data
        self.halo.exchange({"nodes": (n.VX, n.VY)}, TAG_MOTION)
        return True

    def _redistribute(self, along_j: bool) -> None:
        """The owned nodes' velocity along whole grid columns (y, along_j) or rows (x) (redistribute.py)."""
        t = self.tiling
        oi0, oi1, oj0, oj1 = t.owned_of(self.rank, "nodes")
        bi, _, bj, _ = t.box(self.rank)
        n, w = self.nodes_data, self.work
        a, b = t.coords(self.rank)
        if along_j:
            pos, vel, anch, comm, me = n.Y, n.VY, w.cnty, self.col_comm, b
            l0, l1, k0, k1, g0, last = oi0 - bi + NG, oi1 - bi + NG, oj0 - bj + NG, oj1 - bj + NG, oj0, t.ny
        else:
            pos, vel, anch, comm, me = n.X, n.VX, w.cnt, self.row_comm, a
            l0, l1, k0, k1, g0, last = oj0 - bj + NG, oj1 - bj + NG, oi0 - bi + NG, oi1 - bi + NG, oi0, t.nx
        mine = np.empty((l1 - l0, 6))
        lines = (l0, l1, k0, k1, g0, last)
        line_anchors(pos, vel, anch, along_j, lines, mine)
        table = np.empty((comm.Get_size(), l1 - l0, 6))
        comm.Allgather(mine, table)
        before, after = nearest(table, me)
        redistribute_owned(pos, vel, anch, along_j, lines, before, after)

    def _failure_key(self, status: int) -> int:
        """This tile's failure as one number whose minimum over the tiles is the serial sweep's report."""
        if status == 0:
            return _NO_FAILURE
        from ..solver.core.status import ERR_DECAY

        t = self.tiling
        bi, _, bj, _ = t.box(self.rank)
        nxt = self.cell_data.W.shape[0] - 2 * NG
        d1, d2 = int(self.work.diag[1]), int(self.work.diag[2])
        if status == ERR_DECAY and d1 < nxt + 1:
            phase, gi, gj, kind = 0, d1 + bi, d2 + bj, "iface"
        elif status == ERR_DECAY and d1 == nxt + 1 and self.slide_j >= 0 and d2 == self.slide_j:
            phase, gi, gj, kind = 2, 0, d2 + bj, None
        elif status == ERR_DECAY:
            phase, gi, gj, kind = 1, d1 - (nxt + 1) + bi, d2 + bj, "jface"
        else:
            phase, gi, gj, kind = 3, d1 + bi, d2 + bj, "cells"
        owned = True
        if kind is not None:
            o = t.owned_of(self.rank, kind)
            owned = o[0] <= gi < o[1] and o[2] <= gj < o[3]
        key = ((1 - int(owned)) * 4 + phase) * (t.nx + 2) + gi
        key = (key * (t.ny + 2) + gj) * 64 + int(status)
        return key

    def _step_done(self, status: int) -> tuple[int, int, int]:
        """The failure agreed by the tiles; and, in the same allreduce(MIN), the next step's length (after
        the halo exchange the next step needs anyway: ``next_dt``, None after a failure)."""
        from mpi4py import MPI

        self.exchange_step()
        both = np.array([self._failure_key(int(status)), _order_key(self.stable_dt())], dtype=np.int64)
        self.comm.Allreduce(MPI.IN_PLACE, both, op=MPI.MIN)
        key = int(both[0])
        self.next_dt = _from_order_key(int(both[1])) if key == _NO_FAILURE else None
        if key == _NO_FAILURE:
            return 0, 0, 0
        t = self.tiling
        status = key % 64
        key //= 64
        gj = key % (t.ny + 2)
        key //= t.ny + 2
        gi = key % (t.nx + 2)
        phase = (key // (t.nx + 2)) % 4
        return status, (t.nx + 1 + gi if phase in (1, 2) else gi), gj
