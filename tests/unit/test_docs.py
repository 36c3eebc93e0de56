"""The documentation site builds with warnings as errors, gallery included (short settings)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytest.importorskip("sphinx")
pytest.importorskip("sphinx_gallery")
pytest.importorskip("myst_parser")


def test_the_site_builds_with_warnings_as_errors(tmp_path):
    # a copy: the build writes the gallery's pages next to its sources
    src = tmp_path / "src"
    shutil.copytree(ROOT / "docs", src / "docs", ignore=shutil.ignore_patterns("_build", "auto_examples"))
    shutil.copytree(ROOT / "examples", src / "examples", ignore=shutil.ignore_patterns("__pycache__"))
    html = tmp_path / "html"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.pop("SOILSHOCK_GALLERY", None)
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                           "-d", str(tmp_path / "doctrees"), str(src / "docs"), str(html)],
                          capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-5000:]
    for page in ("index", "models", "case-files", "outputs", "verification", "python", "studies", "api"):
        assert (html / f"{page}.html").is_file(), page
    api = (html / "api.html").read_text()
    assert "soilshock.api.run" in api and "soilshock.io.dataset.open_run" in api and "ground_shock" in api
    gallery = sorted((html / "auto_examples").glob("plot_*.html"))
    assert len(gallery) == len(list((ROOT / "examples" / "gallery").glob("plot_*.py"))) >= 6
    images = list((html / "_images").glob("sphx_glr_plot_*_001.png"))
    assert len(images) >= 6  # every script drew its figure
    index = (html / "index.html").read_text()
    assert ("architecture.html" in index) == (ROOT / "docs" / "architecture.md").is_file()
