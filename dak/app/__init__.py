"""The web app (``make app``): a home page and three pages, served by Voila from ``notebooks/app/``.

- the home page (http://127.0.0.1:8866/): the app's own, with a card for each page (the template
  ``dak/templates/voila/templates/dak_app/tree-lab.html``, in place of Voila's file list);
- :func:`~dak.app.paper.paper_page`: the paper's finger, the explorer of notebook 08 (pressure slider;
  toggles for constant curvature, the measured markers and the 95% band; read-out of phi, q and the
  gripper opening; a target-opening box answering with the pressure to apply);
- :class:`~dak.app.fit.FitPage`: your own finger, for someone who does not program. Upload an angles CSV
  and a geometry JSON (optionally validation markers), choose the order (or auto), and see the fits
  with their prediction bands over the calibrated range, the coefficients, the shape under a pressure
  slider and, with markers, the validation table; download the ``MODEL.json`` that ``dak fit`` would
  write, byte for byte (both call :func:`dak.workflows.fitting.fit_files`). The uploads stay in memory;
- :class:`~dak.app.measure.MeasurePage`: your photographs, measured as ``dak measure`` measures them,
  a marker fixed by clicking on it, and ``markers.csv`` and ``angles.csv`` downloaded as ``dak measure``
  (``--points``) writes them.

A malformed upload shows the one line the command line prints for that file
(:func:`dak.workflows.error_line`, naming the file by its uploaded name, the row and the column), and
the page keeps working. The pages load nothing from the network. :mod:`~dak.app.server` starts Voila
(its :class:`~dak.app.server.ServeSettings`: culling, a pool of ready kernels for page 1 sized by
``--class-size``, a bound, a token with ``--ip``) as :mod:`~dak.app.application`, Voila with the app's own
error pages; :mod:`~dak.app.kernels` is the kernel manager it gives Voila. A page that loses its kernel, or
that the server is too busy to connect, says so at its top (the template's ``index.html.j2``).

Every part carries a CSS class (``dak-upload-angles``, ``dak-order``, ``dak-message``,
``dak-coefficients``, ``dak-fits``, ``dak-download``, ``dak-validation``, ``dak-photo``, and those of
:meth:`dak.viz.explorer.Explorer.widget`) for the browser tests.
"""

from dak.app.fit import FitPage, coefficient_html, fit_page
from dak.app.measure import MeasurePage, measure_page
from dak.app.paper import paper_page
from dak.app.server import APP_DIR, DEFAULT_PORT, TEMPLATE, TEMPLATES_ROOT, main, voila_command

__all__ = [
    "APP_DIR",
    "DEFAULT_PORT",
    "TEMPLATE",
    "TEMPLATES_ROOT",
    "FitPage",
    "MeasurePage",
    "coefficient_html",
    "fit_page",
    "main",
    "measure_page",
    "paper_page",
    "voila_command",
]

from dak.core._lazy import attach  # noqa: E402 - after the names it lists

__getattr__, __dir__ = attach(__name__, module_globals=globals())  # every submodule, on first access
