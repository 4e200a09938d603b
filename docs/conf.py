"""Sphinx configuration of the drake-tail documentation site.

Build (from the checkout, with ``pip install ".[docs]"``)::

    sphinx-build -W --keep-going -b html docs docs/_build/html

Everything that can go stale is generated at build time by ``docs/_ext/drake_tail_docs.py``
into ``docs/_generated/`` (not committed): one API page per layer from a walk of the package,
the tutorials from ``notebooks/`` and the gallery of the figures ``drake-tail reproduce`` makes.
The site makes no network request: no intersphinx, no CDN fonts or scripts, math as inline SVG.
"""

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

# The notebooks run short (the tests' convention) and headless, at build time or in the tests.
os.environ.setdefault("DRAKE_TAIL_NOTEBOOK_SHORT", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

from drake_tail import __version__  # noqa: E402

project = "drake-tail"
author = "the drake-tail developers"
copyright = "the drake-tail developers, BSD 3-Clause"
release = version = __version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "myst_nb",
    "sphinxarg.ext",
    "drake_tail_docs",
]

exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "figures", "**.ipynb_checkpoints",
                    "_generated/gallery/results", "_generated/static"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"

# Every reference must resolve; a broken one fails the -W build.
nitpicky = True
# Third-party and standard-library types that appear in signatures and docstrings: without
# intersphinx (no network at build time) there is no inventory to link them to.
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|np|pydrake|scipy|matplotlib|dask|distributed|pathlib|argparse|typing"
               r"|collections|concurrent|multiprocessing|io|os|datetime|enum|dataclasses"
               r"|contextlib|collections\.abc|types|subprocess|tqdm)(\..*)?"),
    (r"py:.*", r"(int|float|str|bool|dict|list|tuple|set|frozenset|bytes|object|type|None"
               r"|callable|iterable|Callable|Iterable|Iterator|Sequence|Mapping|Any|Optional"
               r"|Union|Literal|ndarray|array|array_like|path|Path|PathLike|TextIO|IO"
               r"|Exception|ValueError|TypeError|RuntimeError|KeyError|OSError|FileNotFoundError"
               r"|KeyboardInterrupt|NotImplementedError|IndexError|TimeoutError|BrokenPipeError"
               r"|SystemExit|ArithmeticError|ZeroDivisionError|FloatingPointError)"),
    # autodoc splits a dataclass field's annotation ``dict[str, float]`` at its comma
    (r"py:class", r"dict\[str"),
]

# autodoc: every name of a module's __all__, in source order, documented or not.
autodoc_default_options = {"members": True, "undoc-members": True}
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_preserve_defaults = True
autoclass_content = "both"
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False
napoleon_use_ivar = True  # Attributes sections as fields: the dataclass fields are documented once

# Math: MathJax 2 from a local copy (the jupyter-server-mathjax package, copied into
# _generated/static/mathjax by the extension), never from a CDN.
mathjax_path = "mathjax/MathJax.js"
# myst-nb marks a notebook's section tex2jax_ignore and its math "math": process only those.
mathjax2_config = {"config": ["TeX-AMS-MML_HTMLorMML-full.js"], "showMathMenu": False,
                   "tex2jax": {"processClass": "math|output_area|tex2jax_process",
                               "ignoreClass": "tex2jax_ignore|mathjax_ignore"}}
mathjax3_config = None

# MyST / myst-nb.
myst_enable_extensions = ["colon_fence", "dollarmath", "amsmath"]
myst_heading_anchors = 3
nb_execution_mode = "force"  # per notebook "off" when the tests' executed copy is current
nb_execution_in_temp = False  # files a notebook writes land beside it (then in the site)
nb_execution_timeout = 300
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
nb_ipywidgets_js = {}  # no require.js / widget manager from a CDN

html_theme = "furo"
html_title = f"drake-tail {release}"
html_static_path = ["_generated/static"]
html_theme_options = {
    "source_repository": "",
    "navigation_with_keys": True,
}
html_show_sourcelink = False
html_copy_source = False
smartquotes = False  # flags stay as --help prints them (no en dashes)
