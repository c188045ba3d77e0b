"""Sphinx configuration of the frbcas documentation site.

Build (the ``docs`` extra): ``python -m sphinx -W --keep-going -b html docs docs/_build/html``.
The reference pages (configuration keys, the scripts' options, result tables) are generated at
build time by ``docs/_ext/frbcas_docs.py`` from the code and from ``results/``; nothing in them is
typed by hand.
"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent / "_ext"))

import frbcas  # noqa: E402

project = "frbcas"
author = "the frbcas developers"
copyright = "2026, the frbcas developers"
release = version = frbcas.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "myst_parser",
    "frbcas_docs",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "_generated_src", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_typehints = "description"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
# a reference to a name the API pages do not document (numpy, casadi, a private helper) is not an
# error of the docs; a broken page, a bad docstring markup or a failing generator is (-W)
nitpicky = False

html_theme = "furo"
html_title = f"frbcas {release}"
html_static_path = []
