"""The web app (``make app``): two pages served by Voila from ``notebooks/app/``.

- :func:`paper_page`: the paper's finger, the explorer of notebook 08 (pressure slider; toggles
  for constant curvature, the measured markers and the 95% band; read-out of phi, q and the
  gripper opening; a target-opening box answering with the pressure to apply).
- :class:`FitPage`: your own finger, for someone who does not program. Upload an angles CSV and
  a geometry JSON (optionally validation markers), choose the order (or auto), and see the fits
  with their prediction bands, the coefficients, the shape under a pressure slider and, with
  markers, the validation table; download the ``MODEL.json`` that ``dak fit`` would write, byte
  for byte (both call :func:`dak.workflows.fitting.fit_files`).

A malformed upload shows the one line the command line prints for that file
(:func:`dak.workflows.error_line`, naming the file by its uploaded name, the row and the column), and
the page keeps working. Uploads are read in memory (:class:`dak.core._files.NamedBytes`): nothing
touches the disk. The pages load nothing from the network.

Every part carries a CSS class (``dak-upload-angles``, ``dak-order``, ``dak-message``,
``dak-coefficients``, ``dak-fits``, ``dak-download``, ``dak-validation``, and those of
:meth:`dak.viz.explorer.Explorer.widget`) for the browser tests.
"""

from __future__ import annotations

import argparse
import base64
import html
import io
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from dak.core.exceptions import DataError, UsageError
from dak.io.config import NOTEBOOKS_DIR, missing_checkout
from dak.workflows import error_line

APP_DIR = NOTEBOOKS_DIR / "app"
TEMPLATES_ROOT = Path(__file__).with_name("templates")  # holds voila/templates/dak_app
TEMPLATE = "dak_app"
DEFAULT_PORT = 8866
BUTTON_STYLE = (
    "display:inline-block;padding:0.3em 0.9em;margin:0.3em 0;border-radius:3px;"
    "background:#1976d2;color:white;text-decoration:none;font-weight:bold"
)

ORDERS = [("2 (the paper's M2)", "2"), ("1 (M1)", "1"), ("3", "3"), ("auto (F-tests, orders 1-3)", "auto")]


def paper_page():
    """Page 1: the explorer of notebook 08 on the paper's data (M2, calibrated on Tables 4-7)."""
    import ipywidgets as w

    from dak.baselines import fit_constant_curvature
    from dak.gripper import Gripper
    from dak.io.inputs import load_angles, load_geometry, load_validation
    from dak.stats.calibration import calibrate
    from dak.stats.regression import fit
    from dak.viz.explorer import Explorer
    from dak.viz.style import use_style

    use_style()
    geometry = load_geometry()
    angles = load_angles(n_chambers=geometry.n_chambers)
    validation = load_validation(n_chambers=geometry.n_chambers)
    model = calibrate(fit(angles, order=2, geometry=geometry), validation)
    explorer = Explorer(model, validation, fit_constant_curvature(angles, geometry), Gripper(model))
    intro = w.HTML(
        "<h2>The paper's finger</h2><p>Drag the pressure (or type it into the box beside the slider): the finger is "
        "redrawn from the DAK model M2 and the table reads out the absolute angles φ, the relative angles q and the "
        "opening of a two-finger gripper. Enter a target opening to get the pressure to apply.</p>"
    )
    return w.VBox([intro, explorer.widget()])


def _upload_content(upload: Any) -> tuple[str, bytes] | None:
    """The (file name, bytes) of a FileUpload's file, or None when nothing was uploaded."""
    value = upload.value
    if not value:
        return None
    item = value[0]
    name = Path(str(item["name"])).name or "upload"
    return name, bytes(item["content"])


class _Failed(Exception):
    """A bad upload, with the command whose line the command line would print for it."""

    def __init__(self, command: str, error: DataError | UsageError) -> None:
        super().__init__(str(error))
        self.command, self.error = command, error


def coefficient_html(model) -> str:
    """Table 3 for one fitted model (:func:`dak.stats.regression.coefficient_table`) as HTML, 6 significant digits."""
    from dak.stats.regression import coefficient_table

    table = coefficient_table({"your finger": model})
    powers = [c for c in table.columns if c[0] == "b" and c[1:].isdigit()]
    head = "".join(f"<th>{c}</th>" for c in powers)
    rows = [
        f"<tr><th>φ{row['angle'][3:]}</th>"
        + "".join(f"<td class='dak-{c}'>{row[c]:.6g}</td>" for c in powers)
        + f"<td>{row['adj_r2']:.4f}</td><td>{row['S']:.4g}</td></tr>"
        for _, row in table.iterrows()
    ]
    return (
        f"<table class='dak-coefficient-table'><thead><tr><th>angle</th>{head}<th>adj. R²</th><th>S (deg)</th></tr>"
        f"</thead><tbody>{''.join(rows)}</tbody></table>"
    )


class FitPage:
    """Page 2: fit your own finger from uploaded files, in the browser; the uploads stay in memory."""

    def __init__(self) -> None:
        import ipywidgets as w

        wide = w.Layout(width="auto")
        self.angles_upload = w.FileUpload(
            accept=".csv", multiple=False, description="angles CSV", layout=wide
        ).add_class("dak-upload-angles")
        self.geometry_upload = w.FileUpload(
            accept=".json", multiple=False, description="geometry JSON", layout=wide
        ).add_class("dak-upload-geometry")
        self.validation_upload = w.FileUpload(
            accept=".csv", multiple=False, description="markers CSV (optional)", layout=wide
        ).add_class("dak-upload-validation")
        self.order = w.Dropdown(options=ORDERS, value="2", description="order").add_class("dak-order")
        self.message = w.HTML().add_class("dak-message")
        self.coefficients = w.HTML().add_class("dak-coefficients")
        self.fits_image = w.Image(format="png", layout=w.Layout(max_width="760px")).add_class("dak-fits")
        self.download = w.HTML().add_class("dak-download")
        self.validation = w.HTML().add_class("dak-validation")
        self.shape = w.VBox().add_class("dak-shape")
        self.model = None
        self.model_text: str | None = None
        for control in (self.angles_upload, self.geometry_upload, self.validation_upload, self.order):
            control.observe(self.refresh, names="value")
        self.refresh()

    @property
    def widget(self):
        """The page's widgets, top to bottom."""
        import ipywidgets as w

        intro = w.HTML(
            "<h2>Your own finger</h2><p>Upload the angles you measured (CSV: <code>pressure_bar, chamber, phi_deg</code>, "
            "or the wide form <code>pressure_bar, phi1_deg .. phiN_deg</code>) and the geometry "
            '(JSON: <code>{"base_mm": [x, y], "lengths_mm": [l1, ..., lN]}</code>). Markers '
            "(<code>pressure_bar, joint, x_mm, y_mm</code>) add the validation table.</p>"
        )
        uploads = w.HBox([self.angles_upload, self.geometry_upload, self.validation_upload, self.order])
        return w.VBox(
            [
                intro,
                uploads,
                self.message,
                self.download,
                self.coefficients,
                self.fits_image,
                self.shape,
                self.validation,
            ]
        )

    def _clear(self) -> None:
        self.model, self.model_text = None, None
        self.coefficients.value = ""
        self.fits_image.value = b""
        self.download.value = ""
        self.validation.value = ""
        self.shape.children = ()

    def refresh(self, *_: Any) -> None:
        """Fit again from the current uploads and order; show the result or the one-line error."""
        angles, geometry = _upload_content(self.angles_upload), _upload_content(self.geometry_upload)
        markers = _upload_content(self.validation_upload)
        self._clear()
        if angles is None or geometry is None:
            missing = [n for n, u in (("an angles CSV", angles), ("a geometry JSON", geometry)) if u is None]
            self.message.value = f"Upload {' and '.join(missing)} to fit."
            return
        try:
            self._fit(angles, geometry, markers)
        except _Failed as failed:
            self._clear()
            line = self.error_line(failed.command, failed.error)
            self.message.value = f"<span class='dak-error'>{html.escape(line)}</span>"
        except Exception as exc:  # noqa: BLE001 - as the command line: one line, no traceback, the page lives on
            self._clear()
            line = f"dak fit: error: {type(exc).__name__}: {exc}"
            self.message.value = f"<span class='dak-error'>{html.escape(line)}</span>"

    @staticmethod
    def error_line(command: str, exc: BaseException) -> str:
        """The command line's line for ``exc`` (:func:`dak.workflows.error_line`); uploads are named as uploaded."""
        return error_line(command, exc)

    def _fit(self, angles: tuple[str, bytes], geometry: tuple[str, bytes], markers: tuple[str, bytes] | None) -> None:
        import matplotlib.pyplot as plt

        from dak.core._files import NamedBytes
        from dak.core.modelfile import model_json
        from dak.io.inputs import load_validation
        from dak.stats.metrics import validation_summary, validation_table
        from dak.viz import figures
        from dak.viz.explorer import Explorer
        from dak.viz.style import use_style
        from dak.workflows.fitting import fit_files

        use_style()
        angles_file, geometry_file = NamedBytes(*angles), NamedBytes(*geometry)
        try:
            fitted = fit_files(angles_file, geometry_file, self.order.value)
        except (DataError, UsageError) as exc:
            raise _Failed("fit", exc) from None
        validation = None
        if markers is not None:
            try:  # on the command line, dak report --validation reads the markers
                validation = load_validation(NamedBytes(*markers), n_chambers=fitted.geometry.n_chambers)
            except DataError as exc:
                raise _Failed("report", exc) from None
        model = fitted.model
        self.model = model
        self.model_text = model_json(model, fitted.source)
        fig = figures.fits({"your finger": model}, fitted.angles)
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=110)
        plt.close(fig)
        self.fits_image.value = buffer.getvalue()
        self.coefficients.value = coefficient_html(model)
        payload = base64.b64encode(self.model_text.encode()).decode()
        self.download.value = (
            f"<a download='MODEL.json' href='data:application/json;base64,{payload}' style='{BUTTON_STYLE}'>"
            "download MODEL.json</a> "
            f"(what <code>dak fit {html.escape(fitted.source['angles_file'])} --geometry "
            f"{html.escape(fitted.source['geometry_file'])} --order {self.order.value} -o MODEL.json</code> writes)"
        )
        shown = model
        if validation is not None:
            from dak.stats.calibration import calibrate

            shown = calibrate(model, validation)  # its regions cover the markers, as in notebook 08
            table = validation_table(model, validation)
            self.validation.value = (
                "<h3>Validation against your markers</h3>"
                + validation_summary(table).round(3).to_html(index=False)
                + table.round(3).to_html(index=False)
            )
        self.shape.children = (Explorer(shown, validation=validation).widget(),)
        orders = ", ".join(str(k) for k in model.orders)
        self.message.value = (
            f"Fitted {model.n_chambers} angles on {fitted.source['n_observations']} observations "
            f"(orders {orders}), calibrated over {model.pressure_range_bar[0]:g}-{model.pressure_range_bar[1]:g} bar."
        )


def fit_page():
    """Page 2's widget (:class:`FitPage`)."""
    return FitPage().widget


def voila_command(port: int = DEFAULT_PORT, ip: str = "127.0.0.1") -> tuple[list[str], dict[str, str]]:
    """The Voila command line and environment that serve the app (``make app``, the browser test).

    Voila serves ``notebooks/app/`` (a page per notebook, listed at ``/``) with the offline
    template ``dak_app`` (found through ``JUPYTER_PATH``), without opening a browser, showing
    no tracebacks, and without the JupyterLab preview extension, which has no use inside Voila.
    """
    argv = [
        sys.executable,
        "-m",
        "voila",
        str(APP_DIR),
        "--no-browser",
        f"--port={int(port)}",
        f"--Voila.ip={ip}",
        f"--template={TEMPLATE}",
        "--show_tracebacks=False",
        "--VoilaConfiguration.extension_denylist",
        "@voila-dashboards/jupyterlab-preview",
    ]
    env = dict(os.environ)
    env["JUPYTER_PATH"] = os.pathsep.join(p for p in (str(TEMPLATES_ROOT), env.get("JUPYTER_PATH", "")) if p)
    env.pop("DAK_HEADLESS", None)  # the pages are live
    return argv, env


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m dak.app [--port N]``: serve the app at http://127.0.0.1:N (8866) until Ctrl-C."""
    parser = argparse.ArgumentParser(prog="python -m dak.app", description=main.__doc__)
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"port on 127.0.0.1 (default {DEFAULT_PORT})")
    args = parser.parse_args(argv)
    if missing := missing_checkout("the app (make app)"):
        print(f"dak app: error: {missing}", file=sys.stderr)
        return 2
    command, env = voila_command(args.port)
    print(f"dak app: http://127.0.0.1:{args.port}/ (page 1: paper-finger, page 2: your-finger); Ctrl-C stops it")
    sys.stdout.flush()
    os.execvpe(command[0], command, env)  # Voila in this process: Ctrl-C and signals reach it directly
    return 0  # not reached


if __name__ == "__main__":
    sys.exit(main())
