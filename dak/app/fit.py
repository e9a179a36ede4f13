"""Page 2 of the app: fit your own finger from uploaded files; the uploads stay in memory."""

from __future__ import annotations

import base64
import html
import io
from typing import Any

from dak.app.uploads import BUTTON_STYLE, UploadError, _upload_content, upload_button
from dak.core.exceptions import DataError, UsageError
from dak.workflows import error_line, unexpected_error_text

ORDERS = [("2 (the paper's M2)", "2"), ("1 (M1)", "1"), ("3", "3"), ("auto (F-tests, orders 1-3)", "auto")]


def coefficient_html(table) -> str:
    """Table 3 of one fitted model (:meth:`dak.workflows.fitting.Fitted.coefficient_tables`) as HTML, 6 significant
    digits (a :class:`pandas.io.formats.style.Styler`; each coefficient's cell has the class ``dak-b<k>``)."""
    import pandas as pd

    powers = [c for c in table.columns if c[0] == "b" and c[1:].isdigit()]
    shown = pd.DataFrame(
        {
            **{c: table[c].to_numpy() for c in powers},
            "adj. R²": table["adj_r2"].to_numpy(),
            "S (deg)": table["S"].to_numpy(),
        },
        index=pd.Index([f"φ{a[3:]}" for a in table["angle"]], name="angle"),
    )
    classes = pd.DataFrame(
        [[f"dak-{c}" if c in powers else "" for c in shown.columns]] * len(shown),
        index=shown.index,
        columns=shown.columns,
    )
    styler = shown.style.format({**{c: "{:.6g}" for c in powers}, "adj. R²": "{:.4f}", "S (deg)": "{:.4g}"})
    styler = styler.set_td_classes(classes).set_table_attributes("class='dak-coefficient-table'")
    return styler.set_uuid("coefficients").to_html()


class FitPage:
    """Page 2: fit your own finger from uploaded files, in the browser; the uploads stay in memory."""

    def __init__(self) -> None:
        import ipywidgets as w

        self.angles_upload = upload_button(".csv", "angles CSV", "angles")
        self.geometry_upload = upload_button(".json", "geometry JSON", "geometry")
        self.validation_upload = upload_button(".csv", "markers CSV (optional)", "validation")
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
        except UploadError as failed:
            self._clear()
            line = failed.line
            self.message.value = f"<span class='dak-error'>{html.escape(line)}</span>"
        except Exception as exc:  # noqa: BLE001 - as the command line: one line, no traceback, the page lives on
            self._clear()
            line = unexpected_error_text("fit", exc)  # the traceback too with DAK_DEBUG=1, for a bug report
            self.message.value = f"<pre class='dak-error'>{html.escape(line)}</pre>"

    @staticmethod
    def error_line(command: str, exc: BaseException) -> str:
        """The command line's line for ``exc`` (:func:`dak.workflows.error_line`); uploads are named as uploaded."""
        return error_line(command, exc)

    def _fit(self, angles: tuple[str, bytes], geometry: tuple[str, bytes], markers: tuple[str, bytes] | None) -> None:
        import matplotlib.pyplot as plt

        from dak.core import NamedBytes
        from dak.viz import figures
        from dak.viz.explorer import Explorer
        from dak.viz.style import use_style
        from dak.workflows.fitting import check_markers, fit_files

        use_style()
        try:
            fitted = fit_files(NamedBytes(*angles), NamedBytes(*geometry), self.order.value)
        except (DataError, UsageError) as exc:
            raise UploadError("fit", exc) from None
        model = fitted.model
        checked = None
        if markers is not None:
            try:  # on the command line, dak report --validation reads the markers
                checked = check_markers(model, NamedBytes(*markers))
            except DataError as exc:
                raise UploadError("report", exc) from None
        self.model = model
        self.model_text = fitted.model_text
        gaps = fitted.gaps()
        if gaps is not None:  # a video sweep's angles: both branches and the gap between them
            fig = figures.branches(model, fitted.angles, gaps)
        else:
            fig = figures.fits({"your finger": model}, fitted.fitted_angles())
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=110)
        plt.close(fig)
        self.fits_image.value = buffer.getvalue()
        self.coefficients.value = "".join(
            ("" if branch is None else f"<h4>{branch} branch</h4>") + coefficient_html(table)
            for branch, table in fitted.coefficient_tables().items()
        )
        payload = base64.b64encode(self.model_text.encode()).decode()
        self.download.value = (
            f"<a download='MODEL.json' href='data:application/json;base64,{payload}' style='{BUTTON_STYLE}'>"
            "download MODEL.json</a> "
            f"(what <code>dak fit {html.escape(fitted.source['angles_file'])} --geometry "
            f"{html.escape(fitted.source['geometry_file'])} --order {self.order.value} -o MODEL.json</code> writes)"
        )
        shown, validation = model, None if checked is None else checked.validation
        if checked is not None and checked.calibrated is not None:
            shown = checked.calibrated  # its regions cover the markers, as in notebook 08
            self.validation.value = (
                "<h3>Validation against your markers</h3>"
                + checked.summary.round(3).to_html(index=False)
                + checked.table.round(3).to_html(index=False)
            )
        self.shape.children = (Explorer(shown, validation=validation).widget(),)
        orders = ", ".join(str(k) for k in model.orders)
        self.message.value = (
            f"Fitted {model.n_chambers} angles on {fitted.source['n_observations']} observations "
            f"(orders {orders}), calibrated over {model.pressure_range_bar[0]:g}-{model.pressure_range_bar[1]:g} bar."
        )
        if model.branches:
            each = "; ".join(
                f"{b}: orders {', '.join(str(k) for k in model.branch_model(b).orders)}, "
                f"{model.branch_model(b).pressure_range_bar[0]:g}-{model.branch_model(b).pressure_range_bar[1]:g} bar"
                for b in model.branches
            )
            self.message.value = (
                f"Fitted {model.n_chambers} angles branch by branch on {fitted.source['n_observations']} frames "
                f"({fitted.source['hold_rows_left_out']} on hold left out): {each}. The model file keeps both; "
                "the explorer below has a branch toggle."
                + (" Markers are not used to calibrate a model with branches." if checked is not None else "")
            )


def fit_page():
    """Page 2's widget (:class:`FitPage`)."""
    return FitPage().widget
