"""Sphinx configuration of the docs site: the Markdown pages (MyST), the API reference
from the docstrings (autodoc) and Drake's ``pydrake_system`` port blocks.

    python -m sphinx -W -b html docs DIR
"""
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))

project = "drake_landing"
author = "the drake_landing authors"
copyright = "the drake_landing authors, BSD-3-Clause"
extensions = ["myst_parser", "sphinx.ext.autodoc", "pydrake_system"]
source_suffix = {".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build"]
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the signatures say them; the docstrings say the units
autodoc_default_options = {"exclude-members": "__init__"}
html_theme = "furo"
html_title = "drake_landing"
