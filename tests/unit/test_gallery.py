"""Every gallery script runs (short settings, Agg backend) and draws at least one figure."""

from __future__ import annotations

import runpy
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import pytest

GALLERY = Path(__file__).resolve().parents[2] / "examples" / "gallery"
SCRIPTS = sorted(GALLERY.glob("plot_*.py"))


def test_the_gallery_has_its_scripts():
    names = [p.stem for p in SCRIPTS]
    assert len(names) >= 6 and any("xarray" in n for n in names) and any("sweep" in n for n in names)


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_a_gallery_script_runs_and_draws(script, monkeypatch, tmp_path, capsys):
    monkeypatch.delenv("SOILSHOCK_GALLERY", raising=False)
    monkeypatch.chdir(tmp_path)
    # the scripts' scratch folders (_common.scratch: tempfile.mkdtemp) under the test's own folder, not
    # left in the system's temporary folder after every run of the suite
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.syspath_prepend(str(GALLERY))
    plt.close("all")
    runpy.run_path(str(script), run_name="__main__")
    assert plt.get_fignums(), f"{script.name} drew no figure"
    plt.close("all")
