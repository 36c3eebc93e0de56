"""MPI: a 2D run cut into tiles, one per rank (``mpiexec -n N soilshock run CASE``).

The optional extra ``pip install -e '.[mpi]'`` brings mpi4py and the mpich
wheel; a cluster's own MPI works too (mpi4py built against it).  Nothing here
imports mpi4py unless the process was started by an MPI launcher
(:func:`launched`), so a serial run never initializes MPI.

* :mod:`.tiling`       -- the tiles (columns x rows of cells), who owns what, the kernel boxes;
* :mod:`.tile`         -- one tile: a Simulation2D on its box with the MPI hooks;
* :mod:`.exchange`     -- the halo exchange;
* :mod:`.redistribute` -- the node motion along whole grid lines across tiles;
* :mod:`.distributed`  -- rank 0's global view (DistributedSimulation2D), the other ranks' loop.

docs/parallel.md tells the design, what is bit for bit and what the scaling
measurements and model are.
"""

from __future__ import annotations

import os

__all__ = ["launched", "Session", "session"]

#: environment variables an MPI launcher sets (MPICH/Hydra and PMI, Open MPI, PMIx, MVAPICH, Intel MPI)
_LAUNCHER_VARS = ("PMI_SIZE", "PMI_RANK", "OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "MV2_COMM_WORLD_SIZE",
                  "MPI_LOCALNRANKS", "I_MPI_HYDRA_HOST_FILE")


def launched() -> bool:
    """Was this process started by an MPI launcher (mpiexec, mpirun, srun with PMI)?"""
    return any(v in os.environ for v in _LAUNCHER_VARS)


class Session:
    """The MPI side of one ``run`` or ``restart`` command: rank 0 leads, the others serve.

    ``worker`` tells a rank > 0 (it calls :meth:`serve` and returns its
    status); rank 0 passes :meth:`wrap` to the controller (the simulation it
    builds becomes a distributed one) and calls :meth:`release` at the end,
    whatever happened, so that no rank waits for ever.
    """

    def __init__(self, comm, tiles: str | None = None):
        from mpi4py import MPI

        self.comm = comm
        self.rank = comm.Get_rank()
        self.size = comm.Get_size()
        self.tiles = tiles
        self.local_ranks = comm.Split_type(MPI.COMM_TYPE_SHARED).Get_size()
        self.leader = None
        from .. import kernel
        kernel.BACKGROUND = False   # (the ranks take the cores: no compile of a first run in the background)

    @property
    def worker(self) -> bool:
        return self.rank > 0

    def serve(self) -> int:
        from .distributed import serve

        return serve(self.comm)

    def wrap(self, sim, case=None):
        """The distributed simulation of ``sim`` (built, or restored, on rank 0)."""
        from .distributed import distribute

        from .tiling import parse_tiles

        tiles = parse_tiles(self.tiles) if self.tiles else None
        dist = distribute(sim, self.comm, tiles, self.local_ranks)
        self.leader = dist.leader
        return dist

    def release(self, status: int = 0) -> None:
        """Tell the other ranks to stop (with rank 0's exit status); idempotent."""
        from .distributed import Leader

        if self.leader is None:
            self.leader = Leader(self.comm)
        self.leader.stop(status)


def session(tiles: str | None = None) -> Session | None:
    """The MPI session of a ``run``/``restart`` started by mpiexec with more than one rank, else None.

    Raises ImportError with what to install when launched by mpiexec without mpi4py.
    """
    if not launched():
        return None
    try:
        from mpi4py import MPI
    except ImportError:
        raise ImportError("soilshock was started by an MPI launcher, but mpi4py is not installed: "
                          "pip install 'soilshock[mpi]' (mpi4py and the mpich wheel)") from None
    comm = MPI.COMM_WORLD
    if comm.Get_size() == 1:
        return None
    return Session(comm, tiles)
