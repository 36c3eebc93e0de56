"""Ghost layers: their width and how each boundary kind fills them.

Each block carries ``NG`` layers of ghost cells beyond every end (1D) or side
(2D): two, so that a second-order stencil (a cell's slope from its two
neighbours, then its face values) fits at the boundary.  The interior cell
``i`` is stored at index ``i + NG``; faces and nodes are numbered with the
same offset, so that cell ``k`` lies between faces (nodes) ``k`` and ``k + 1``
in ghosted indices as in interior ones.

How a boundary kind fills its ghosts:

* ``wall``, ``symmetry`` -- the mirror image of the interior: ghost ``k``
  beyond the face is interior cell ``k`` inside it, with the normal velocity
  and the shear stress reversed (as the wall's boundary form decays against
  the mirror state, riemann/boundary.py);
* ``velocity`` -- the mirror image in the frame of the piston: as a wall's,
  with the normal velocity u -> 2 u_b - u (u_b its velocity);
* ``free``, ``pressure``, ``transmitting`` -- the edge cell repeated (zero
  gradient): a slope at the edge cell is then zero, and a transmitting
  boundary's inflow carries the edge cell's state.

Positions beyond the boundary are reflected through the boundary face (1D)
or node (2D), so that ghost cells have the widths of the interior ones.

The face at a domain boundary keeps its boundary form (the decay with the
medium on one side); the ghosts serve the stencils that reach across it.  A
tile boundary between two parts of one grid is an ordinary interior face
whose ghosts hold the neighbour's cells.
"""

from __future__ import annotations

from ..kernel import unmanaged
from ..riemann import boundary as B

#: ghost layers beyond each end or side of a block
NG = 2


@unmanaged
def mirrors(kind):
    """Does boundary ``kind`` fill its ghosts with the mirror image of the interior (else: the edge cell)?"""
    return kind == B.WALL or kind == B.SYMMETRY or kind == B.VELOCITY
