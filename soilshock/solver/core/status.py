"""Status codes of the step kernels and their messages (one list for every scheme).

A step kernel returns one of these codes (also in ``diag[0]``, the offending
cell or face index in ``diag[1:]``); the simulation turns a code other than
``OK`` into a :class:`~soilshock.errors.SimulationError` whose message starts
with ``STATUS_TEXT[code]``.
"""

from __future__ import annotations

OK = 0
ERR_NAN = 1
ERR_DENSITY = 2
ERR_TANGLED = 3
ERR_DECAY = 4
ERR_MAX_DENSITY = 5
ERR_AXIS = 6

STATUS_TEXT = {
    OK: "ok",
    ERR_NAN: "a value became NaN or infinite",
    ERR_DENSITY: "the density became zero or negative",
    ERR_TANGLED: "two faces crossed (the grid tangled)",
    ERR_DECAY: "the decay problem at a face could not be solved",
    ERR_MAX_DENSITY: "the density reached the limit of the material's shock adiabat",
    ERR_AXIS: "a node crossed the axis r = 0",
}

#: the messages that differ on a grid of nodes (the Lagrangian cross scheme: its cells lie between nodes)
NODE_GRID_TEXT = {**STATUS_TEXT, ERR_TANGLED: "two nodes crossed (the cell turned inside out: its volume and "
                  "density became negative)"}

#: codes that name a face (the others name a cell)
FACE_CODES = (ERR_DECAY,)


def status_message(code: int, where: str, step: int, t: float) -> str:
    """``"<what went wrong> at <where>, step N, t = T s"``."""
    return f"{STATUS_TEXT[code]} at {where}, step {step}, t = {t:.6g} s"
