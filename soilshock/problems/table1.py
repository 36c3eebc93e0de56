"""The paper's test problem (section 3, Table 1): its default case file.

The case itself is data, ``cases/table1.toml`` beside this module (the same
file as ``examples/riemann/table1.toml``).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def default_case_path() -> Path:
    """Path of the embedded default case ``table1.toml``."""
    ref = resources.files("soilshock.problems").joinpath("cases", "table1.toml")
    return Path(str(ref))


def default_case(overrides=()):
    """The default case, loaded and validated (``overrides`` as for ``--set``)."""
    from ..io.case import load_case

    return load_case(default_case_path(), overrides)
