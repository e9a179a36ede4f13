"""Executing the notebook sequence in fresh kernels and rendering the report (``make report``, ``dak report``).

``dak report [--out DIR] [--angles CSV] [--geometry JSON] [--validation CSV] [--jobs N]`` (or
``python -m dak report``) runs it through :mod:`dak.workflows.reporting`; nothing in this package imports
the command line or the workflows. The work is split by step:

- :mod:`~dak.report.kernels`: one notebook executed top to bottom by papermill, in a new ``python3``
  kernel over encrypted sockets, with the values of its cell tagged ``parameters`` overridden, so that
  the same notebooks run on other data or write to another folder;
- :mod:`~dak.report.html`: the executed notebook as offline HTML, in full and as a supplement without
  code cells (nbconvert's ``exclude_input``), with a local MathJax; the markdown cells tagged
  ``paper-reading`` (readings that quote the paper's finger) left out of a report on other data;
- :mod:`~dak.report.manifest`: ``SHA256SUMS``, the checksum of every table, figure and thumbnail
  (``sha256sum -c SHA256SUMS`` checks a folder): two builds on one machine give the same bytes;
- :mod:`~dak.report.record`: the committed record of the paper's build (``reports/record/``) and the check of a
  build against it on any machine, tables within stated tolerances and figures by image difference;
- :mod:`~dak.report.builder`: every notebook (several at once with ``jobs``), the thumbnails and the
  gallery (:mod:`dak.gallery`). A notebook that fails does not stop the others; the build then raises
  :class:`~dak.core.exceptions.ReportError`.

:func:`dak.workflows.reporting.build` checks the inputs and calls :func:`build_report`.
"""

from __future__ import annotations

from dak.core._lazy import attach, public_submodules

#: the public submodules, read from the folder (a list kept by hand went stale)
MODULES = public_submodules(__name__)
#: the names this package gives, each from the module of its step
NAMES = {
    "Outcome": "builder",
    "build_report": "builder",
    "notebook_paths": "builder",
    "PAPER_TAG": "html",
    "render_html": "html",
    "install_mathjax": "html",
    "select_cells": "html",
    "execute_notebook": "kernels",
    "quiet_kernel_manager": "kernels",
    "MANIFEST": "manifest",
    "write_manifest": "manifest",
    "written_since": "manifest",
    "RECORD_DIR": "record",
    "check_record": "record",
    "write_record": "record",
}

__all__ = sorted(NAMES)

__getattr__, __dir__ = attach(__name__, NAMES, globals())
