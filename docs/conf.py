"""Sphinx configuration of the soilshock documentation site.

Build (what CI does, warnings as errors)::

    pip install -e '.[docs]'
    python -m sphinx -W --keep-going -b html docs docs/_build/html

The pages are the Markdown files of docs/ (MyST), the API reference comes from the docstrings
(autodoc + napoleon: numpydoc style), and the gallery from examples/gallery/ (sphinx-gallery:
each script is run and its figures shown).  The gallery runs short settings unless
``SOILSHOCK_GALLERY=full`` is set (the paper's resolutions: minutes).
"""

from __future__ import annotations

import os
from pathlib import Path

import soilshock

HERE = Path(__file__).resolve().parent

project = "soilshock"
author = "the soilshock authors"
copyright = "the soilshock authors, MIT licence"
release = version = soilshock.__version__

extensions = [
    "myst_parser",            # the pages of docs/ stay Markdown, readable on GitHub as they are
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",    # numpydoc-style docstrings
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip",
                    "auto_examples/*.md5", "auto_examples/*.json", "sg_execution_times.rst"]

myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 4      # links such as outputs.md#gauges-csv and verification.md#7-performance
myst_dmath_double_inline = True
suppress_warnings = ["myst.header"]  # the generated case-files.md and models.md skip heading levels on purpose

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "undoc-members": False}
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
napoleon_use_ivar = True   # dataclass attributes listed once (as fields), not twice

html_theme = "furo"
html_title = f"soilshock {version}"

FULL = os.environ.get("SOILSHOCK_GALLERY", "").lower() == "full"
sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples" / "gallery"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "ignore_pattern": r"(__init__\.py|_common\.py)",
    "download_all_examples": False,
    "within_subsection_order": "FileNameSortKey",
    "remove_config_comments": True,
    "matplotlib_animations": False,
    "reset_modules": ("matplotlib",),
}


def _toctree_places(app, docname, source):
    """docs/architecture.md is the lead's page: listed in the toctree when it exists."""
    if docname == "index":
        entry = "architecture\n" if (HERE / "architecture.md").is_file() else ""
        source[0] = source[0].replace("ARCHITECTURE_IF_PRESENT\n", entry)


def setup(app):
    app.connect("source-read", _toctree_places)
