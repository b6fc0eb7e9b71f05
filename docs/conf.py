"""Sphinx configuration of rotordrop's documentation: the user guide (MyST-NB pages whose code
cells run when the site is built), the model (model.md), the API reference (autosummary over
numpydoc docstrings) and the command-line reference (generated from the parser itself)."""

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import rotordrop  # noqa: E402

project = "rotordrop"
author = "the rotordrop developers"
copyright = "2026, the rotordrop developers"
release = version = rotordrop.__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_copybutton",
    "cli_reference",
    "layouts",
]
exclude_patterns = ["_build", "**.ipynb_checkpoints", "jupyter_execute"]

# MyST: $...$ maths, ::: fences; model.md's headings are its anchors
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
# every example runs when the site is built; one that fails fails the build
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 600
nb_execution_show_tb = True
nb_merge_streams = True

autosummary_generate = True
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_validation_checks = set()
numpydoc_xref_param_type = False

html_theme = "pydata_sphinx_theme"
html_title = f"rotordrop {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "header_links_before_dropdown": 5,
    # the search as an icon: the field does not fit beside five links at 1280 px
    "navbar_persistent": ["search-button"],
    "show_toc_level": 2,
    "footer_start": ["copyright"],
}
html_static_path = []
# the theme's light and dark modes: start light (an unset mode is a console error)
html_context = {"default_mode": "light"}
# quotes and ellipses, not dashes: "--then" in a flag's help stays two hyphens
smartquotes_action = "qe"
copybutton_prompt_text = r"\$ |>>> "
copybutton_prompt_is_regexp = True

# the examples write their files into a scratch folder, not into the source tree
os.environ.setdefault("ROTORDROP_DOCS_SCRATCH", str(HERE / "_build" / "scratch"))
# the pages' hidden first cell imports guide_cells from here (the kernels inherit the environment)
os.environ["ROTORDROP_DOCS_EXT"] = str(HERE / "_ext")
