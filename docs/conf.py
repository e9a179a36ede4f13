"""Sphinx configuration of the dak documentation (``make docs``: offline, warnings are errors)."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE / "_ext"))

import dak  # noqa: E402

project = "dak"
author = "the dak developers"
copyright = "2026, the dak developers; the paper and its data CC BY 4.0, Actuators 2022, 11(2), 58"
release = version = dak.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_nb",
    "dak_docs",
]

# --- sources -------------------------------------------------------------------------------------------
exclude_patterns = ["_build", "**/.ipynb_checkpoints", "notebooks/README.md"]
myst_enable_extensions = ["colon_fence", "dollarmath"]
myst_heading_anchors = 3
nb_execution_mode = "off"  # the notebooks as `make report` executed them, never run a second time
nb_ipywidgets_js = {}  # no widget JavaScript from a CDN: the executed notebooks hold static figures
nb_output_stderr = "remove"
suppress_warnings = ["mystnb.unknown_mime_type"]

# --- the API reference: autosummary pages from the numpydoc docstrings -------------------------------------
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "undoc-members": False}
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# Broken cross-references fail the build. Offline there are no inventories of the other libraries, so
# references into them (and into the standard library) are not checked; every reference into dak is.
nitpicky = True
nitpick_ignore_regex = [
    (
        r"py:.*",
        r"(numpy|np|pandas|pd|scipy|statsmodels|matplotlib|plt|mpl|cv2|PIL|ipywidgets|nbformat|papermill"
        r"|jupyter_client|traitlets|pathlib|collections|typing|concurrent|argparse|importlib|io|os|re)(\..*)?",
    ),
    (r"py:.*", r"(Path|ArrayLike|NDArray|Any|Callable|Iterable|Sequence|Mapping|IO|Literal|NotebookNode|Figure|Axes)"),
    (
        r"py:.*",
        r"(str|int|float|bool|bytes|dict|list|tuple|set|None|object|type|callable|optional|default|array|"
        r"array_like|ndarray|DataFrame|Series|sequence|mapping|iterable|function|file|path)",
    ),
]

# --- HTML: the PyData theme, and nothing from a CDN -----------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"dak {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 6,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
templates_path = ["_templates"]
html_static_path = [str(HERE / "_build" / "static")]
html_context = {"default_mode": "auto"}  # light or dark as the reader's system says (the theme's script wants it set)
html_favicon = str(HERE / "_build" / "favicon.png")
html_show_sourcelink = False
html_last_updated_fmt = None
# MathJax 2.7 from the jupyter-server-mathjax package, copied into _static (as the HTML reports carry their own copy)
mathjax_path = "mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML"


def _copy_mathjax() -> None:
    import jupyter_server_mathjax

    target = HERE / "_build" / "static" / "mathjax"
    if not (target / "MathJax.js").exists():
        shutil.copytree(Path(jupyter_server_mathjax.__file__).parent / "static", target, dirs_exist_ok=True)


def _favicon() -> None:
    """A 32-px icon cut from the committed Figure 8, so that a browser asking for an icon gets one."""
    from PIL import Image

    target = HERE / "_build" / "favicon.png"
    if not target.exists():
        target.parent.mkdir(parents=True, exist_ok=True)
        with Image.open(ROOT / "reports" / "figures" / "fig08_shapes.png") as image:
            side = min(image.size)
            left = (image.width - side) // 2
            image.convert("RGB").crop((left, 0, left + side, side)).resize((32, 32), Image.Resampling.LANCZOS).save(
                target
            )


_copy_mathjax()
_favicon()
