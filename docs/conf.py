"""Sphinx configuration of the millipede documentation (built by ``bash scripts/docs.sh``
into build/docs/html, warnings as errors)."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))

import millipede  # noqa: E402  (the installed package, or python/ on PYTHONPATH)

project = "millipede"
author = "the millipede authors"
copyright = "2026, the millipede authors"  # noqa: A001
release = millipede.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "sphinx_gallery.gen_gallery",
    "sphinxarg.ext",
    "millipede_docs",  # docs/_ext: the generated reference pages (docgen.py)
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
smartquotes = False  # "--out" in the CLI's and docstrings' text stays two hyphens
exclude_patterns = [
    "_build",
    "**/GALLERY_HEADER.rst",
    "gallery/*.ipynb",
    "gallery/*.py",
    "gallery/*.zip",
    "gallery/*.json",
    "gallery/*.md5",
    "sg_execution_times.rst",
]
templates_path: list[str] = []

# --- MyST ---------------------------------------------------------------------------
myst_enable_extensions = ["colon_fence", "deflist", "dollarmath", "amsmath"]
myst_heading_anchors = 3
suppress_warnings = ["myst.header"]  # the science pages keep their numbered headings

# --- autodoc ------------------------------------------------------------------------
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_default_options = {"members": True, "undoc-members": True, "show-inheritance": True}
autodoc_class_signature = "mixed"

# --- sphinx-gallery: examples/python, executed at build time --------------------------
# sphinx-gallery runs each example in its own folder, where the examples write files
# (walk.npz, ...): it runs a scratch copy in build/docs/examples instead.
EXAMPLES = ROOT / "build" / "docs" / "examples"
EXAMPLES.mkdir(parents=True, exist_ok=True)
for _f in sorted((ROOT / "examples" / "python").iterdir()):
    if _f.suffix in (".py", ".rst") and (
        not (EXAMPLES / _f.name).exists() or (EXAMPLES / _f.name).read_bytes() != _f.read_bytes()
    ):
        shutil.copyfile(_f, EXAMPLES / _f.name)
for _f in EXAMPLES.glob("*.py"):
    if not (ROOT / "examples" / "python" / _f.name).exists():
        _f.unlink()
sphinx_gallery_conf = {
    "examples_dirs": [str(EXAMPLES)],
    "gallery_dirs": ["gallery"],
    "filename_pattern": r".*\.py$",  # run every example (not only plot_*)
    "ignore_pattern": r"__init__\.py",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "show_memory": False,
    "abort_on_example_error": True,
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "plot_gallery": "True",
}

# --- HTML ---------------------------------------------------------------------------
html_theme = "furo"
html_title = f"millipede {release}"
html_static_path: list[str] = []
html_theme_options = {"source_repository": "", "navigation_with_keys": True}

os.environ.setdefault("MPLBACKEND", "Agg")
