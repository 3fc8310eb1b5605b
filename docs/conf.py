"""Sphinx configuration of swbench's documentation (``sphinx-build -W docs docs/_build``)."""

from importlib import metadata

project = "swbench"
author = "the swbench developers"
release = version = metadata.version("swbench")
extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.napoleon"]
source_suffix = {".md": "markdown"}
exclude_patterns = ["_build"]
myst_heading_anchors = 3
autodoc_member_order = "bysource"
autodoc_typehints = "none"
# the peers' libraries are optional: their modules' docstrings build without them
autodoc_mock_imports = ["anuga", "clawpack", "pysph", "compyle"]
html_theme = "alabaster"
# the docstrings write formulas in plain text between double backquotes (reST literals)
nitpicky = False


def _verbatim(app, what, name, obj, options, lines):
    """The schemes' and exact solutions' docstrings are plain text with formulas (``h_i^2``,
    ``|u|``), not reStructuredText: shown as written."""
    if what == "module" and name.startswith(("swbench.solvers.", "swbench.reference.")) and lines:
        lines[:] = ["::", ""] + ["    " + line for line in lines] + [""]


def setup(app):
    app.connect("autodoc-process-docstring", _verbatim)
