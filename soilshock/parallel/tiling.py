"""How a 2D grid is cut into tiles: ranges of columns times ranges of rows, one tile per rank.

A tiling of a grid of ``nx`` x ``ny`` cells is ``tx`` x ``ty`` tiles: the
cell columns are cut into ``tx`` ranges and the cell rows into ``ty``; rank
``r`` holds the tile (``r % tx``, ``r // tx``).  A tile **owns** its cells,
the nodes and faces at their low corner and sides (the last tile of a row or
column also the nodes and faces of the grid's far side): every value of the
grid has exactly one owner, which computes it, sends it to the others that
need it and writes it to the outputs.

A tile **computes** more than it owns: its kernel box is its cells and
``OVERLAP`` more on each side that is not a side of the grid, and the
kernels run on the box as if it were a grid of its own (the box carries the
usual NG ghost layers beyond it, filled as from a transmitting side: values
there, and in the box's outermost layers, are wrong and never used).  Two
layers are what one step reads around a face (the cells on its two sides
and the next ones beyond, as the divergence-free radial velocity and a
second-order slope do), so that every face and cell a tile owns is computed
from the values the serial run has, by the same kernels in the same order:
the results are the serial ones bit for bit.

A slide line (one node row paired with the next, whose nodes slide along
each other) is computed whole by every tile that owns a cell next to it:
so its tiles are whole rows (``tx = 1``), and no cut falls on the two rows
where the band of five cell rows it reads would leave a tile that owns one
of them (:func:`make_tiling` moves a cut off them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: cell layers a tile computes beyond each of its sides inside the grid
OVERLAP = 2
#: the fewest cells of a tile across each cut direction
MIN_CELLS = 2


class TilingError(ValueError):
    """A grid that cannot be cut as asked (too many ranks, tiles too small, a slide line across tiles)."""


@dataclass(frozen=True)
class Tiling:
    """Cuts of the cell columns (xcuts, tx + 1 values 0 .. nx) and rows (ycuts, ty + 1 values 0 .. ny)."""

    nx: int
    ny: int
    xcuts: tuple[int, ...]
    ycuts: tuple[int, ...]
    slide_j: int = -1        # the slide line's empty cell row (-1: none)

    @property
    def tx(self) -> int:
        return len(self.xcuts) - 1

    @property
    def ty(self) -> int:
        return len(self.ycuts) - 1

    @property
    def size(self) -> int:
        return self.tx * self.ty

    def coords(self, rank: int) -> tuple[int, int]:
        return rank % self.tx, rank // self.tx

    def owned(self, rank: int) -> tuple[int, int, int, int]:
        """The cells the tile owns: (i0, i1, j0, j1), half-open."""
        a, b = self.coords(rank)
        return self.xcuts[a], self.xcuts[a + 1], self.ycuts[b], self.ycuts[b + 1]

    def box(self, rank: int) -> tuple[int, int, int, int]:
        """The cells the tile computes (its kernel box): owned and OVERLAP beyond each inner side."""
        i0, i1, j0, j1 = self.owned(rank)
        return (max(0, i0 - OVERLAP), min(self.nx, i1 + OVERLAP), max(0, j0 - OVERLAP), min(self.ny, j1 + OVERLAP))

    def owned_of(self, rank: int, kind: str) -> tuple[int, int, int, int]:
        """The owned index ranges of an array of ``kind`` (cells, nodes, iface, jface): nodes and faces at
        the far side of the grid belong to the last tile."""
        i0, i1, j0, j1 = self.owned(rank)
        node_i = kind in ("nodes", "iface")
        node_j = kind in ("nodes", "jface")
        return (i0, i1 + (1 if node_i and i1 == self.nx else 0), j0, j1 + (1 if node_j and j1 == self.ny else 0))

    def box_of(self, rank: int, kind: str) -> tuple[int, int, int, int]:
        """The index ranges of an array of ``kind`` in the tile's kernel box (interior of its arrays)."""
        i0, i1, j0, j1 = self.box(rank)
        return (i0, i1 + (1 if kind in ("nodes", "iface") else 0), j0, j1 + (1 if kind in ("nodes", "jface") else 0))

    def computes_slide(self, rank: int) -> bool:
        """Does the tile hold the slide line's whole band (cell rows slide_j - 2 .. slide_j + 2)?"""
        if self.slide_j < 0:
            return False
        _, _, b0, b1 = self.box(rank)
        return self.tx == 1 and b0 <= max(0, self.slide_j - 2) and min(self.ny, self.slide_j + 3) <= b1

    def describe(self) -> str:
        return f"{self.tx} x {self.ty} tiles of {self.nx} x {self.ny} cells"


def _cuts(n: int, parts: int, forbidden: set[int] = frozenset()) -> list[int]:
    """n cells cut into ``parts`` ranges as even as can be, no cut at a forbidden index (moved by one or two)."""
    cuts = [round(n * k / parts) for k in range(parts + 1)]
    for k in range(1, parts):
        c = cuts[k]
        for d in (0, -1, 1, -2, 2, -3, 3):
            if c + d not in forbidden and cuts[k - 1] < c + d:
                cuts[k] = c + d
                break
    return cuts


def _shape_for(n: int, nx: int, ny: int, slide: bool) -> tuple[int, int]:
    """The tiles along x and y for n ranks: the fewest cut cells (tx (ny) + ty (nx)), whole rows with a slide line."""
    if slide:
        return 1, n
    best = None
    for tx in range(1, n + 1):
        if n % tx:
            continue
        ty = n // tx
        if nx // tx < MIN_CELLS or ny // ty < MIN_CELLS:
            continue
        cost = (tx - 1) * ny + (ty - 1) * nx
        if best is None or cost < best[0]:
            best = (cost, tx, ty)
    if best is None:
        raise TilingError(f"{n} ranks: the grid of {nx} x {ny} cells cannot be cut into {n} tiles of at least "
                          f"{MIN_CELLS} x {MIN_CELLS} cells: use fewer ranks")
    return best[1], best[2]


def parse_tiles(text: str) -> tuple[int, int]:
    """'TXxTY' (tiles along x times along y) as two whole numbers >= 1."""
    parts = str(text).lower().replace("*", "x").split("x")
    try:
        tx, ty = (int(p) for p in parts)
    except ValueError:
        raise TilingError(f"--tiles must be TXxTY (tiles along x times along y, e.g. 1x2), got {text!r}") from None
    if tx < 1 or ty < 1:
        raise TilingError(f"--tiles: both numbers must be >= 1, got {text!r}")
    return tx, ty


def make_tiling(nx: int, ny: int, ranks: int, *, slide_j: int = -1, tiles: tuple[int, int] | None = None) -> Tiling:
    """The tiling of an nx x ny grid over ``ranks`` ranks (``tiles``: tx, ty as asked, else chosen).

    Raises TilingError naming what does not fit: tiles that do not multiply
    to the ranks, a tile of fewer than MIN_CELLS cells across a cut, a slide
    line across tiles of x.
    """
    if ranks < 1:
        raise TilingError(f"ranks must be >= 1, got {ranks}")
    slide = slide_j >= 0
    if tiles is None:
        tx, ty = _shape_for(ranks, nx, ny, slide)
    else:
        tx, ty = tiles
        if tx * ty != ranks:
            raise TilingError(f"--tiles {tx}x{ty} makes {tx * ty} tiles, but the run has {ranks} ranks")
    if slide and tx != 1:
        raise TilingError(f"--tiles {tx}x{ty}: a grid with a slide line is cut into whole rows only (1x{ranks}): "
                          "the slide line pairs faces along its whole row")
    for name, n, t in (("x", nx, tx), ("y", ny, ty)):
        if t > 1 and n // t < MIN_CELLS:
            raise TilingError(f"{ranks} ranks: {t} tiles along {name} leave fewer than {MIN_CELLS} of the {n} cells "
                              f"along {name} to a tile: use fewer ranks or another --tiles")
    # a cut at the slide line's empty row or the row above would leave a tile that owns a cell next to the
    # line without the whole band of rows the line reads
    forbidden = {slide_j, slide_j + 1} if slide else set()
    xcuts = _cuts(nx, tx)
    ycuts = _cuts(ny, ty, forbidden)
    for name, cuts in (("x", xcuts), ("y", ycuts)):
        widths = np.diff(cuts)
        if len(widths) > 1 and widths.min() < MIN_CELLS:
            raise TilingError(f"{ranks} ranks: a tile would hold {int(widths.min())} cells along {name} (at least "
                              f"{MIN_CELLS}): use fewer ranks")
    t = Tiling(nx, ny, tuple(int(c) for c in xcuts), tuple(int(c) for c in ycuts), slide_j)
    if slide:
        for r in range(t.size):
            i0, i1, j0, j1 = t.owned(r)
            if j0 <= slide_j + 1 and slide_j - 1 < j1 and not t.computes_slide(r):  # pragma: no cover - by the cuts
                raise TilingError(f"tile {r} owns a row next to the slide line without its band of rows")
    return t
