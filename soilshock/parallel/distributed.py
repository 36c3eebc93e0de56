"""The distributed 2D simulation: rank 0 drives, every rank steps its tile.

``mpiexec -n N soilshock run CASE``: rank 0 runs the command as in a serial
run -- the case, the controller, every tracker and every file -- on a
:class:`DistributedSimulation2D`, which *is* the global Simulation2D (the
same attributes, constants and methods) except that

* ``stable_dt()`` and ``advance(dt)`` are commands that every rank carries
  out on its tile (tile.py: halo exchange, one allreduce(MIN) for the step,
  the node motion across tiles, the agreed status);
* its state arrays (``X, Y, VX, VY, W, cons, aux, FI, FJ``) are gathered
  from their owners when read (:class:`Gathered`): the box of rows, columns
  and components the index reads (one value: its grid column), once per
  step (a part read again is not gathered again); written (a restore,
  ``sim.W[...] = ...``) they are sent back to every tile.

The other ranks do nothing but serve rank 0's commands (:func:`serve`): they
read no case and write no file.  Outputs are the serial run's files, written
by rank 0 from the gathered arrays; checkpoints hold the global arrays (and
restart on any number of ranks).  Every collective is started by rank 0, so
the ranks cannot disagree on what comes next: no deadlock by construction.
A rank whose command raises anything but the agreed SimulationError prints
the traceback and aborts the whole job (MPI_Abort): the others never wait.
"""

from __future__ import annotations

import os
import signal
import sys
import time
import traceback

import numpy as np

from ..errors import SimulationError
from ..solver.core.exactsum import partial_sums, rounded
from ..solver.godunov2d.simulation import Simulation2D, side_face_boxes, side_force_limbs
from .tile import TileSimulation2D, tile_parts
from .tiling import Tiling, make_tiling

# commands (the first value of the header every rank receives)
STOP, SETUP, DT, ADVANCE, GATHER, SCATTER, REFRESH, PRIMITIVE, TOTALS, FORCES = range(10)
TAG_SETUP = 21
TAG_GATHER = 22
TAG_SCATTER = 23

#: the state arrays and the kind of index range each has (tiling.owned_of)
STATE_KINDS = {"X": "nodes", "Y": "nodes", "VX": "nodes", "VY": "nodes", "W": "cells", "cons": "cells",
               "aux": "cells", "FI": "iface", "FJ": "jface"}


def _abort(comm, where: str) -> None:  # pragma: no cover - the job ends here
    sys.stderr.write(f"soilshock (MPI rank {comm.Get_rank()} of {comm.Get_size()}): {where} failed; "
                     f"aborting every rank\n{traceback.format_exc()}")
    sys.stderr.flush()
    comm.Abort(1)


class Node:
    """The part every rank plays in a command (rank 0 in its own call, the others in :func:`serve`)."""

    def __init__(self, comm):
        self.comm = comm
        self.rank = comm.Get_rank()
        self.tile: TileSimulation2D | None = None
        self.tiling: Tiling | None = None
        self.error: SimulationError | None = None

    def setup(self, parts: dict, tiling: Tiling, threads: int | None) -> None:
        from ..solver.core.threads import set_override

        set_override(threads)
        self.tiling = tiling
        self.tile = TileSimulation2D.from_parts(parts, self.comm, tiling, self.rank)

    def run(self, code: int, args: tuple, payload):
        tile = self.tile
        if code == DT:
            return tile.global_dt()
        if code == ADVANCE:
            t, dt = args
            tile.t = t
            tile.next_dt = None
            self.error = None
            try:
                tile.advance(dt)  # (then the halo exchange and the next step: tile._step_done)
            except SimulationError as exc:  # agreed by every tile (tile.py): each raises the same
                self.error = exc
            return tile.next_dt
        if code == GATHER:
            return self._gather_many(payload)
        if code == SCATTER:
            return self._scatter(*payload)
        if code == REFRESH:
            tile.refresh()
            return None
        if code == PRIMITIVE:
            tile.from_primitive()
            return None
        if code == TOTALS:
            return self._totals()
        if code == FORCES:
            return self._side_forces()
        raise ValueError(f"unknown command {code}")

    def _totals(self):
        """The exact sums of mass and momentum of the tile's own cells, added up as integers on rank 0
        (one reduce of 3 x NLIMB int64): the serial run's totals to the last bit (core/exactsum.py)."""
        from ..solver.core.threads import threads_for

        own = self._local("cons", "cells", self.tiling.owned_of(self.rank, "cells"))
        return self._reduced(partial_sums(own, 3, threads_for(self.tile.threads)))

    def _side_forces(self):
        """The side forces of the faces the tile owns, their exact sums added up on rank 0 (one reduce)."""
        t = self.tiling
        bi, _, bj, _ = t.box(self.rank)
        boxes = []
        for k, (i0, i1, j0, j1) in enumerate(side_face_boxes(t.nx, t.ny)):   # the side's faces the tile owns,
            o = t.owned_of(self.rank, "iface" if k < 2 else "jface")         # in its own indices
            a0, a1, b0, b1 = max(i0, o[0]), min(i1, o[1]), max(j0, o[2]), min(j1, o[3])
            boxes.append((a0 - bi, a1 - bi, b0 - bj, b1 - bj) if a0 < a1 and b0 < b1 else (0, 0, 0, 0))
        return self._reduced(side_force_limbs(self.tile, boxes))

    def _reduced(self, part):
        """Exact sums' limbs of every tile added up on rank 0 and rounded there (None on the other ranks)."""
        from mpi4py import MPI

        whole = np.zeros_like(part) if self.rank == 0 else None
        self.comm.Reduce(part, whole, op=MPI.SUM, root=0)
        return None if whole is None else tuple(rounded(whole))

    def _local(self, name, kind, region, comps=None):
        i0, i1, j0, j1 = region[:4]
        bi, _, bj, _ = self.tiling.box(self.rank)
        a = getattr(self.tile, name)[i0 - bi:i1 - bi, j0 - bj:j1 - bj]
        return a if comps is None or a.ndim < 3 else a[:, :, comps[0]:comps[1]]

    def _gather_many(self, items, stores=None):
        """Each (name, kind, box) of ``items`` in turn (rank 0: into ``stores[name]``)."""
        for name, kind, box in items:
            self._gather(name, kind, box, None if stores is None else stores[name])
        return None

    def _gather(self, name, kind, box, store=None):
        """The owned values of ``box`` (i0, i1, j0, j1, c0, c1) of array ``name`` to rank 0's ``store``."""
        t = self.tiling
        comps = box[4:6]
        for r in range(t.size):
            o = t.owned_of(r, kind)
            reg = (max(o[0], box[0]), min(o[1], box[1]), max(o[2], box[2]), min(o[3], box[3]))
            if reg[0] >= reg[1] or reg[2] >= reg[3]:
                continue
            if r == self.rank and self.rank == 0:
                dst = store[reg[0]:reg[1], reg[2]:reg[3]]
                (dst if dst.ndim < 3 else dst[:, :, comps[0]:comps[1]])[...] = self._local(name, kind, reg, comps)
            elif r == self.rank:
                self.comm.Send(np.ascontiguousarray(self._local(name, kind, reg, comps)), dest=0, tag=TAG_GATHER)
            elif self.rank == 0:
                dst = store[reg[0]:reg[1], reg[2]:reg[3]]
                dst = dst if dst.ndim < 3 else dst[:, :, comps[0]:comps[1]]
                buf = np.empty(dst.shape, dtype=dst.dtype)
                self.comm.Recv(buf, source=r, tag=TAG_GATHER)
                dst[...] = buf
        return None

    def _scatter(self, name, kind, store=None):
        t = self.tiling
        mine = getattr(self.tile, name)
        if self.rank == 0:
            for r in range(t.size):
                b = t.box_of(r, kind)
                block = np.ascontiguousarray(store[b[0]:b[1], b[2]:b[3]])
                if r == 0:
                    mine[...] = block
                else:
                    self.comm.Send(block, dest=r, tag=TAG_SCATTER)
        else:
            buf = np.empty(mine.shape, dtype=mine.dtype)
            self.comm.Recv(buf, source=0, tag=TAG_SCATTER)
            mine[...] = buf
        return None


_CONTAINERS = ("nodes", "cells", "faces")


def _send_parts(comm, rank: int, parts: dict, tiling: Tiling, threads) -> None:
    """A tile's parts to its rank: the settings pickled, the arrays as buffers (no pickled copy of a
    large grid)."""
    shapes = {c: {k: (a.shape, a.dtype.str) for k, a in parts[c].items()} for c in _CONTAINERS}
    comm.send((parts["attrs"], shapes, tiling, threads), dest=rank, tag=TAG_SETUP)
    for c in _CONTAINERS:
        for a in parts[c].values():
            comm.Send(a, dest=rank, tag=TAG_SETUP)


def _recv_parts(comm):
    attrs, shapes, tiling, threads = comm.recv(source=0, tag=TAG_SETUP)
    parts = {"attrs": attrs}
    for c in _CONTAINERS:
        parts[c] = {}
        for k, (shape, dtype) in shapes[c].items():
            a = np.empty(shape, dtype=np.dtype(dtype))
            comm.Recv(a, source=0, tag=TAG_SETUP)
            parts[c][k] = a
    return parts, tiling, threads


#: "RANK:STEP": that rank (> 0) raises in that step (the test of a failing rank: the job must abort, not hang)
FAULT_VARIABLE = "SOILSHOCK_MPI_FAULT"


def _fault(rank: int) -> int | None:
    text = os.environ.get(FAULT_VARIABLE, "")
    if not text:
        return None
    r, _, step = text.partition(":")
    return int(step or 1) if int(r) == rank else None


def _wait_header(comm, header: np.ndarray) -> None:
    """Receive rank 0's next command header: polled, yielding the core for the first 2 ms (rank 0's
    trackers send their commands in quick succession), then sleeping up to 1 ms between polls (no core
    spins while rank 0 writes a snapshot)."""
    req = comm.Ibcast(header, root=0)
    t0 = time.perf_counter()
    pause = 0.0
    while not req.Test():
        if pause or time.perf_counter() - t0 > 2e-3:
            pause = min(1e-3, pause * 2 if pause else 1e-5)
            time.sleep(pause)


def serve(comm=None) -> int:
    """The loop of a rank > 0: build its tile, carry out rank 0's commands until it says stop.

    Returns rank 0's exit status (as the rank's own).
    """
    if comm is None:
        from mpi4py import MPI

        comm = MPI.COMM_WORLD
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is rank 0's: it writes the outputs, then says stop
    node = Node(comm)
    fault = _fault(comm.Get_rank())
    header = np.zeros(4)
    while True:
        _wait_header(comm, header)
        code = int(header[0])
        try:
            if code == STOP:
                return int(header[1])
            if code == SETUP:
                node.setup(*_recv_parts(comm))
                continue
            payload = comm.bcast(None, root=0) if code in (GATHER, SCATTER) else None
            if fault is not None and code == ADVANCE and node.tile.step + 1 >= fault:
                raise RuntimeError(f"a fault injected by {FAULT_VARIABLE} at step {node.tile.step + 1}")
            node.run(code, (float(header[1]), float(header[2])), payload)
        except Exception:  # pragma: no cover - a bug or a broken machine: never leave rank 0 waiting
            _abort(comm, f"command {code}")


class _signals_deferred:
    """Ctrl-C (SIGINT) and a Python handler's SIGTERM wait until the command in hand is done on every rank,
    then take their course (the run is interrupted between two commands, and its outputs written)."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __enter__(self):
        import threading

        self.old = {}
        self.caught = []
        if threading.current_thread() is not threading.main_thread():
            return self
        for sig in self.SIGNALS:
            old = signal.getsignal(sig)
            if callable(old):
                self.old[sig] = old
                signal.signal(sig, lambda signum, frame: self.caught.append((signum, frame)))
        return self

    def __exit__(self, *exc):
        for sig, old in self.old.items():
            signal.signal(sig, old)
        for signum, frame in self.caught[:1]:
            self.old[signum](signum, frame)
        return False


class Leader:
    """Rank 0's side of the commands: the header to every rank, then its own part."""

    def __init__(self, comm):
        self.comm = comm
        self.node = Node(comm)
        self.stopped = False

    def _header(self, code: int, a: float = 0.0, b: float = 0.0) -> None:
        h = np.array([code, a, b, 0.0])
        self.comm.Ibcast(h, root=0).Wait()

    def setup(self, g: Simulation2D, tiling: Tiling, threads: int | None) -> None:
        with _signals_deferred():
            try:
                self._header(SETUP)
                for r in range(1, tiling.size):
                    _send_parts(self.comm, r, tile_parts(g, tiling, r), tiling, threads)
                self.node.setup(tile_parts(g, tiling, 0), tiling, threads)
            except Exception:  # pragma: no cover
                _abort(self.comm, "the set-up of the tiles")

    def call(self, code: int, a: float = 0.0, b: float = 0.0, payload=None, store=None):
        with _signals_deferred():  # a command is never left half done: the ranks would disagree on the next
            try:
                self._header(code, a, b)
                if code in (GATHER, SCATTER):
                    self.comm.bcast(payload, root=0)
                    return self.node._gather_many(payload, store) if code == GATHER else \
                        self.node._scatter(*payload, store=store)
                return self.node.run(code, (a, b), payload)
            except Exception:  # pragma: no cover
                _abort(self.comm, f"command {code}")

    def stop(self, status: int = 0) -> None:
        if not self.stopped:
            self.stopped = True
            self._header(STOP, float(status))


class Gathered(np.lib.mixins.NDArrayOperatorsMixin):
    """A state array of the distributed simulation: numpy-like, its values gathered when read.

    Indexing returns a view of rank 0's global array (gathered for the rows and
    columns asked for), as indexing the serial array does; numpy functions and
    operators see the whole array.
    """

    __slots__ = ("_sim", "_name")

    def __init__(self, sim: "DistributedSimulation2D", name: str):
        self._sim = sim
        self._name = name

    @property
    def _store(self) -> np.ndarray:
        return self._sim.__dict__[self._name]

    @property
    def shape(self):
        return self._store.shape

    @property
    def dtype(self):
        return self._store.dtype

    @property
    def ndim(self):
        return self._store.ndim

    @property
    def size(self):
        return self._store.size

    def __len__(self):
        return len(self._store)

    def __array__(self, dtype=None, copy=None):
        a = self._sim._fetch(self._name, None)
        if copy:
            return np.array(a, dtype=dtype, copy=True)
        return a if dtype is None else a.astype(dtype)

    def __getitem__(self, key):
        return self._sim._fetch(self._name, key)[key]

    def __setitem__(self, key, value):
        self._sim._assign(self._name, key, value)

    def __iter__(self):
        return iter(np.asarray(self))

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        inputs = tuple(np.asarray(x) if isinstance(x, Gathered) else x for x in inputs)
        if "out" in kwargs:
            kwargs["out"] = tuple(np.asarray(x) if isinstance(x, Gathered) else x for x in kwargs["out"])
        return getattr(ufunc, method)(*inputs, **kwargs)

    def __getattr__(self, attr):  # .sum(), .copy(), .max(), .astype(), ... of the whole array
        if attr.startswith("_"):
            raise AttributeError(attr)
        return getattr(np.asarray(self), attr)

    def __repr__(self) -> str:
        return f"Gathered({self._name}, shape {self.shape})"


def _box(key, shape) -> tuple[int, ...] | None:
    """The part of an array a basic index reads: (i0, i1, j0, j1, c0, c1), rows, columns and the range of
    the last axis of a 3D array (0, 1 for a 2D one); None: another kind of index (the whole array).

    One value (i, j) reads the whole grid column i: a recorder that walks a column (the rod's section
    force) or a cell's corners then costs one gather, not one per value.
    """
    if not isinstance(key, tuple):
        key = (key,)
    if any(k is Ellipsis or k is None for k in key):
        return None
    out = []
    for axis in range(3):
        if axis == 2 and len(shape) < 3:
            out += [0, 1]
            break
        k = key[axis] if axis < len(key) else slice(None)
        n = shape[axis]
        if isinstance(k, (int, np.integer)) and not isinstance(k, (bool, np.bool_)):
            k = int(k) + (n if k < 0 else 0)
            if not 0 <= k < n:
                return None
            out += [k, k + 1]
        elif isinstance(k, slice):
            r = range(*k.indices(n))
            out += [min(r[0], r[-1]), max(r[0], r[-1]) + 1] if len(r) else [0, 0]
        else:
            return None
    if out[1] - out[0] == 1 and out[3] - out[2] == 1:  # one value: its grid column
        out[2], out[3] = 0, shape[1]
    return tuple(out)


def _inside(b, big) -> bool:
    return all(big[2 * k] <= b[2 * k] and b[2 * k + 1] <= big[2 * k + 1] for k in range(3))


def _state_property(name: str):
    def get(self):
        return Gathered(self, name)
    return property(get, doc=f"{name}: gathered from the tiles when read")


class DistributedSimulation2D(Simulation2D):
    """Rank 0's view of a 2D run whose tiles are stepped on every rank (see the module docstring)."""

    X, Y, VX, VY = (_state_property(n) for n in ("X", "Y", "VX", "VY"))
    W, cons, aux = (_state_property(n) for n in ("W", "cons", "aux"))
    FI, FJ = _state_property("FI"), _state_property("FJ")

    #: a checkpoint holds the global simulation's fields: it restores into a serial run or a distributed one
    checkpoint_kind = "Simulation2D"

    @classmethod
    def of(cls, g: Simulation2D, leader: Leader, tiling: Tiling) -> "DistributedSimulation2D":
        self = object.__new__(cls)
        self.__dict__.update(g.__dict__)
        self.leader = leader
        self.tiling = tiling
        self._stamp = 0
        # the parts of each array gathered at the current stamp (the global arrays hold the start: all)
        self._fresh: dict[str, tuple[int, list]] = {n: (0, [(0, 1 << 62, 0, 1 << 62, 0, 1 << 62)])
                                                    for n in STATE_KINDS}
        self._gathered: list[set] = [set(), set()]   # the parts gathered in the step before and in this one
        self._prefetch: list | None = None
        self._next_dt: float | None = None
        return self

    def __repr__(self) -> str:
        return f"DistributedSimulation2D({self.tiling.describe()}, t = {self.t!r} s, step {self.step})"

    # ---- the arrays
    def _fetch(self, name: str, key) -> np.ndarray:
        """The global array ``name`` with (at least) the part ``key`` reads up to date (None: all of it).

        The first read after a step also gathers, in the same command, every part that was gathered
        in each of the two steps before (the trackers read the same parts every step: one command
        a step, not one a part).
        """
        store = self.__dict__[name]
        whole = (0, store.shape[0], 0, store.shape[1], 0, store.shape[2] if store.ndim > 2 else 1)
        box = whole if key is None else (_box(key, store.shape) or whole)
        if box[0] == box[1] or box[2] == box[3] or box[4] == box[5] or self._has(name, box):
            return store
        items = [(name, box)]
        if self._prefetch is not None:
            items += [it for it in self._prefetch if it != (name, box)]
            self._prefetch = None
        self.leader.call(GATHER, payload=[(n, STATE_KINDS[n], b) for n, b in items],
                         store={n: self.__dict__[n] for n, _ in items})
        for n, b in items:
            self._has(n, b)  # (a part of a step before is dropped)
            self._fresh[n][1].append(b)
            self._gathered[-1].add((n, b))
        return store

    def _has(self, name: str, box) -> bool:
        stamp, boxes = self._fresh[name]
        if stamp != self._stamp:
            self._fresh[name] = (self._stamp, [])
            return False
        return any(_inside(box, b) for b in boxes)

    def _assign(self, name: str, key, value) -> None:
        store = self._fetch(name, None)
        store[key] = value
        self.leader.call(SCATTER, payload=(name, STATE_KINDS[name]), store=store)
        self._next_dt = None
        self._fresh[name] = (self._stamp, [(0, 1 << 62, 0, 1 << 62, 0, 1 << 62)])

    def _changed(self) -> None:
        self._stamp += 1
        last, now = self._gathered
        self._prefetch = sorted(last & now) or None
        self._gathered = [now, set()]

    # ---- the stepping
    def stable_dt(self) -> float:
        """The step: the one the last advance computed for the state it left (nothing has changed it
        since: trackers only read), else a command (halo exchange, allreduce)."""
        if self._next_dt is not None:
            dt, self._next_dt = self._next_dt, None
            return dt
        return self.leader.call(DT)

    def advance(self, dt: float) -> None:
        node = self.leader.node
        self._next_dt = None
        try:
            self._next_dt = self.leader.call(ADVANCE, self.t, dt)
        finally:
            self._changed()
            self.t = node.tile.t
            self.step = node.tile.step
        if node.error is not None:
            raise node.error

    def refresh(self) -> None:
        self.leader.call(REFRESH)
        self._next_dt = None
        self._changed()

    def from_primitive(self) -> None:
        self.leader.call(PRIMITIVE)
        self._next_dt = None
        self._changed()

    def totals(self) -> tuple[float, float, float]:
        """Total mass and momentum: each tile sums its own cells (a command), not a gather of every cell."""
        return self.leader.call(TOTALS)

    def side_forces(self) -> tuple[float, float, float, float]:
        """The sides' forces: each tile sums the side faces it owns (a command), not a gather of the sides."""
        return self.leader.call(FORCES)

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        self._fetch("X", None)  # whole, once: the formula's four shifted windows are then free
        self._fetch("Y", None)
        return super().centres()

    def _volumes(self, nu: int) -> np.ndarray:
        self._fetch("X", None)
        self._fetch("Y", None)
        return super()._volumes(nu)


def distribute(g: Simulation2D, comm, tiles: tuple[int, int] | None = None, local_ranks: int = 1
               ) -> DistributedSimulation2D:
    """The distributed run of the global simulation ``g`` (rank 0): its tiles sent to every rank.

    ``local_ranks``: the ranks on this machine (the default threads of each: its share of the cores).
    """
    from ..solver.core import threads as T

    if not isinstance(g, Simulation2D):
        raise ValueError(f"mpiexec -n {comm.Get_size()}: only 2D problems (grid2d, rod_impact) are cut into tiles; "
                         f"run a {type(g).__name__} without mpiexec (or with -n 1)")
    nx, ny = g.shape
    tiling = make_tiling(nx, ny, comm.Get_size(), slide_j=g.slide_j, tiles=tiles)
    threads = T._override if T._override is not None else g.threads
    if threads is None:  # the cores of this machine shared by its ranks
        threads = max(1, (os.cpu_count() or 1) // max(1, local_ranks))
    leader = Leader(comm)
    leader.setup(g, tiling, threads)
    return DistributedSimulation2D.of(g, leader, tiling)
