"""Rendering an executed notebook as offline HTML: the full page, the supplement without code, local MathJax."""

from __future__ import annotations

import re
import shutil
from pathlib import Path
from typing import Any

from dak.io.outputs import write_text

TEMPLATES_DIR = Path(__file__).parent.parent / "templates"
MATHJAX_DIR = "mathjax"
MATHJAX_CONFIG = "TeX-AMS-MML_HTMLorMML-full,Safe"


def render_html(nb: Any, destination: Path, no_input: bool = False, mathjax_prefix: str = "") -> None:
    """Write an executed notebook as HTML that works offline.

    nbconvert's lab template, without require.js, with MathJax loaded from a local copy in
    ``<destination folder>/<mathjax_prefix>mathjax/`` (see :func:`install_mathjax`) instead of a CDN.
    With ``no_input`` the code cells and prompts are left out (nbconvert's ``--no-input``): the
    markdown, tables and figures remain.
    """
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(
        template_name="dak_lab",
        extra_template_basedirs=[str(TEMPLATES_DIR)],
        mathjax_url=f"{mathjax_prefix}{MATHJAX_DIR}/MathJax.js?config={MATHJAX_CONFIG}",
        exclude_input=no_input,
        exclude_input_prompt=no_input,
        exclude_output_prompt=no_input,
    )
    body, _ = exporter.from_notebook_node(nb)
    # links between notebooks (``02-regression.ipynb``) point to their HTML renderings in a report
    body = re.sub(r'href="(\d\d-[\w.-]+)\.ipynb(#[^"]*)?"', r'href="\1.html\2"', body)
    write_text(destination, body)


def install_mathjax(html_dir: Path) -> Path:
    """Copy MathJax 2.7 (from the ``jupyter_server_mathjax`` package) next to the HTML reports."""
    import jupyter_server_mathjax

    source = Path(jupyter_server_mathjax.__file__).parent / "static"
    target = html_dir / MATHJAX_DIR
    if not (target / "MathJax.js").exists():
        shutil.copytree(source, target, dirs_exist_ok=True)
    return target


def title_of(nb: Any, fallback: str) -> str:
    """The notebook's first level-1 markdown heading, or ``fallback``."""
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    return fallback


#: a markdown cell tagged so reads the paper's finger (its numbers, its seven chambers): it is dropped from a report on other data
PAPER_TAG = "paper-reading"


def select_cells(nb: Any, keep: set[str] | None = None) -> Any:
    """Drop the markdown cells tagged :data:`PAPER_TAG` unless ``"paper"`` is in ``keep``.

    The readings that quote the paper's finger stay in a report on the paper's data and leave a
    report on anyone else's, where the cells that print that data's own numbers remain.
    """
    if keep is not None and "paper" in keep:
        return nb
    nb.cells = [
        c for c in nb.cells if not (c.cell_type == "markdown" and PAPER_TAG in c.get("metadata", {}).get("tags", []))
    ]
    return nb
