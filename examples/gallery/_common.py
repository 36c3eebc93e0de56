"""Helpers of the gallery scripts: short or full settings, a scratch folder, the example modules."""

from __future__ import annotations

import importlib.util
import os
import tempfile
from pathlib import Path

#: the examples folder (the gallery scripts are run from their own folder or from anywhere)
EXAMPLES = Path(__file__).resolve().parents[1]
#: full settings (the paper's resolutions) when SOILSHOCK_GALLERY=full, else short ones
FULL = os.environ.get("SOILSHOCK_GALLERY", "").lower() == "full"


def pick(short, full):
    """``full`` with SOILSHOCK_GALLERY=full, else ``short``."""
    return full if FULL else short


def scratch(name: str) -> Path:
    """A fresh folder for a script's runs (outside the source tree)."""
    return Path(tempfile.mkdtemp(prefix=f"soilshock-gallery-{name}-"))


def example_module(relative: str):
    """Import an example script (``riemann/fig2.py`` ...) as a module."""
    path = EXAMPLES / relative
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
