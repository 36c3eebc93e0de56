"""Profile tables: the columns every soilshock export shares.

``soilshock riemann`` and (later) ``soilshock export`` write the same columns,
so that any run can be compared with an exact solution in a few lines.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

#: column name -> SI unit
PROFILE_COLUMNS = {"x": "m", "rho": "kg/m^3", "u": "m/s", "p": "Pa", "s": "Pa", "sigma": "Pa"}


def write_profile_csv(path: str | Path, cols: Mapping[str, np.ndarray]) -> Path:
    """Write columns x,rho,u,p,s,sigma (SI) with a one-line header."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = np.column_stack([np.asarray(cols[c], dtype=float) for c in PROFILE_COLUMNS])
    np.savetxt(path, data, delimiter=",", header=",".join(PROFILE_COLUMNS), comments="", fmt="%.10g")
    return path


def read_profile_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Read a profile CSV back into columns."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: np.asarray(data[name], dtype=float) for name in data.dtype.names}
