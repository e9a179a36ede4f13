"""Page 3 of the app: measure your photographs, fix a marker by clicking on it, download what ``dak measure`` writes.

Upload the photographs, a pressure for each (an ``IMAGES.csv`` beside them, or the pressures typed in the
photographs' order), the geometry and the ``FRAME.json`` (any reference kind), and optionally a
``CAMERA.json``. Each photograph is measured as ``dak measure`` measures it and shown with its markers
named; the quality table says what was found. Where the detector missed a marker or took the wrong
blob, choose the marker and click on the photograph where it is: the photograph is measured again from
the centres it had with that one moved (clicked points, as ``dak measure --points`` takes them). The
downloads are ``markers.csv`` and ``angles.csv`` byte for byte as ``dak measure`` writes them for the same
files, with ``--points POINTS.csv`` once a marker was clicked, and that ``POINTS.csv``. A finger without marks is
measured by its outline from its base, clicked (``dak measure --markers outline --base U,V --appearance LOOK``,
the look typed in the page's field).

The uploads stay in memory (:class:`~dak.core.NamedBytes`, read by the same loaders as the command line's files):
nothing is written to disk. A bad upload shows the line the command line prints for it, naming the file as
uploaded; the page keeps working.
"""

from __future__ import annotations

import base64
import dataclasses
import html
from dataclasses import dataclass
from typing import Any

import numpy as np

from dak.app.uploads import BUTTON_STYLE, UploadError, named_as_uploaded, upload_button, upload_files
from dak.core import NamedBytes
from dak.core.exceptions import DataError, UsageError
from dak.workflows import error_line, unexpected_error_text

#: the marker choice that makes a click pick the marks' colour instead of placing a marker
PICK_COLOUR = "the marks' colour (click one mark)"
#: the marker choice that makes a click the base of a finger without marks, measured by its outline
BASE_CLICK = "the finger's base, no marks (click where it leaves its clamp)"
#: the photograph is shown at most this wide (px); clicks are scaled back to the photograph's pixels
SHOWN_WIDTH_PX = 960
#: the colours of the names drawn on a photograph
NAMED_COLOUR, CLICKED_COLOUR = (230, 159, 0), (0, 114, 178)


@dataclass
class ShownShot:
    """One photograph as the page shows it: its measurement (:class:`dak.workflows.photographs.Shot`), the line
    the command line prints for its error, and its picture with the markers named."""

    shot: Any
    picture: bytes = b""
    scale: float = 1.0  # photograph pixels per shown pixel

    def __getattr__(self, name: str) -> Any:  # name, pressure_bar, result, centres_px, clicked, marker_names
        if name == "shot":
            raise AttributeError(name)
        return getattr(self.shot, name)

    @property
    def error(self) -> str | None:
        """``dak measure: error: ...`` for a photograph that could not be measured, naming it as uploaded."""
        return None if self.shot.error is None else error_line("measure", named_as_uploaded(self.shot.error))


def draw(image: np.ndarray, shot: ShownShot) -> tuple[bytes, float]:
    """The photograph at most :data:`SHOWN_WIDTH_PX` wide with each marker circled and named, as PNG; and the scale
    (:func:`dak.workflows.photographs.shot_picture`)."""
    from dak.workflows.photographs import shot_picture

    return shot_picture(image, shot.shot, SHOWN_WIDTH_PX, NAMED_COLOUR, CLICKED_COLOUR)


class MeasurePage:
    """Page 3: measure uploaded photographs, fix markers by clicking, download ``dak measure``'s files."""

    def __init__(self) -> None:
        import ipywidgets as w

        self.photos_upload = upload_button("image/*", "photographs", "photos", multiple=True)
        self.images_upload = upload_button(".csv", "IMAGES.csv (or type the pressures)", "images")
        self.geometry_upload = upload_button(".json", "geometry JSON", "geometry")
        self.frame_upload = upload_button(".json", "FRAME.json", "frame")
        self.camera_upload = upload_button(".json", "CAMERA.json (optional)", "camera")
        self.pressures = w.Text(
            placeholder="without IMAGES.csv: the pressures in bar, in the photographs' order, e.g. 0.2, 0.4, 0.6",
            layout=w.Layout(width="60%"),
        ).add_class("dak-pressures")
        self.message = w.HTML().add_class("dak-message")
        self.choice = w.Dropdown(description="photograph", options=[]).add_class("dak-photo-choice")
        self.marker = w.Dropdown(description="click places", options=[]).add_class("dak-marker-choice")
        self.finger_look = w.Text(
            value="bright", description="finger's look", placeholder="bright, dark or R,G,B (a finger without marks)"
        ).add_class("dak-finger-look")
        self.status = w.HTML().add_class("dak-photo-status")
        self.photo = w.Image(format="png").add_class("dak-photo")
        self.centres = w.HTML().add_class("dak-centres")
        self.quality = w.HTML().add_class("dak-quality")
        self.download = w.HTML().add_class("dak-download")
        self.shots: dict[str, ShownShot] = {}
        self.session: Any = None  # the PhotographSession of the current uploads (it holds the clicked points)
        self.picked_rgb: tuple[float, float, float] | None = None  # the marks' colour picked by a click, 0..1
        self.base_px: tuple[int, int] | None = None  # a finger without marks: its base, clicked (dak measure --base)
        self.outputs: dict[str, bytes] = {}
        self._listen_for_clicks()
        for control in (self.photos_upload, self.images_upload, self.geometry_upload, self.frame_upload):
            control.observe(self.refresh, names="value")
        self.camera_upload.observe(self.refresh, names="value")
        self.pressures.observe(self.refresh, names="value")
        self.finger_look.observe(self._look_changed, names="value")
        self.choice.observe(self._show, names="value")
        self.refresh()

    def _listen_for_clicks(self) -> None:
        from ipyevents import Event

        self._events = Event(source=self.photo, watched_events=["click"])
        self._events.on_dom_event(self._on_click)

    @property
    def widget(self):
        """The page's widgets, top to bottom."""
        import ipywidgets as w

        intro = w.HTML(
            "<h2>Measure your photographs</h2><p>Upload the photographs of your finger, a pressure for each (an "
            "<code>IMAGES.csv</code>: <code>image, pressure_bar</code>, or type them below), the geometry and the "
            "<code>FRAME.json</code> that says how a photograph maps to the bending plane. Each photograph is "
            "measured as <code>dak measure</code> measures it. Where a marker is missed or wrong, choose it and "
            "click on the photograph where it is. A finger without marks: choose its base and click where it leaves "
            "its clamp (<code>dak measure --markers outline</code>).</p>"
        )
        uploads = w.VBox(
            [
                w.HBox([self.photos_upload, self.images_upload]),
                self.pressures,
                w.HBox([self.geometry_upload, self.frame_upload, self.camera_upload]),
            ]
        )
        viewer = w.VBox([w.HBox([self.choice, self.marker, self.finger_look]), self.status, self.photo, self.centres])
        return w.VBox([intro, uploads, self.message, self.download, viewer, self.quality])

    # -- measuring ----------------------------------------------------------------------------------------------
    def refresh(self, *_: Any) -> None:
        """Measure again from the current uploads (clicked points are kept for photographs of the same name)."""
        photos = upload_files(self.photos_upload)
        geometry, frame = upload_files(self.geometry_upload), upload_files(self.frame_upload)
        missing = [
            n for n, f in (("photographs", photos), ("a geometry JSON", geometry), ("a FRAME.json", frame)) if not f
        ]
        if not upload_files(self.images_upload) and not self.pressures.value.strip():
            missing.append("an IMAGES.csv or the pressures")
        self._clear()
        if missing:
            self.message.value = f"Upload {', '.join(missing[:-1]) + ' and ' if len(missing) > 1 else ''}{missing[-1]}."
            return
        self._run()

    def _clear(self) -> None:
        self.shots, self.outputs = {}, {}
        self.download.value = self.quality.value = self.status.value = self.centres.value = ""
        self.photo.value = b""
        self.choice.options, self.marker.options = [], []

    def _run(self) -> None:
        try:
            self._measure()
        except UploadError as bad:
            self.message.value = f"<span class='dak-error'>{html.escape(bad.line)}</span>"
        except Exception as exc:  # noqa: BLE001 - as the command line: one line, no traceback, the page lives on
            line = unexpected_error_text("measure", exc)  # the traceback too with DAK_DEBUG=1, for a bug report
            self.message.value = f"<pre class='dak-error'>{html.escape(line)}</pre>"

    def _uploads(self) -> tuple[dict[str, NamedBytes | None], dict[str, bytes]]:
        """Every upload held in memory as ``dak measure`` would read its file (``IMAGES.csv`` from the typed
        pressures when none was uploaded), and the photographs by name: nothing is written to disk."""
        files: dict[str, NamedBytes | None] = {}
        for key, upload in (
            ("geometry", self.geometry_upload),
            ("frame", self.frame_upload),
            ("camera", self.camera_upload),
        ):
            uploaded = upload_files(upload)
            files[key] = NamedBytes(*uploaded[0]) if uploaded else None
        images = upload_files(self.images_upload)
        files["images"] = (
            NamedBytes(*images[0]) if images else NamedBytes("IMAGES.csv", self._typed_images_csv().encode())
        )
        return files, dict(upload_files(self.photos_upload))

    def _typed_images_csv(self) -> str:
        names = [n for n, _ in upload_files(self.photos_upload)]
        texts = [t.strip() for t in self.pressures.value.replace(";", ",").split(",") if t.strip()]
        if len(texts) != len(names):
            raise UploadError(
                "measure",
                UsageError(
                    f"{len(texts)} pressures typed for {len(names)} photographs (one each, in bar, in their order)"
                ),
            )
        return "image,pressure_bar\n" + "".join(f"{n},{t}\n" for n, t in zip(names, texts))

    def _measure(self) -> None:
        """Check the uploads as ``dak measure`` checks its files, and measure every photograph once, in memory."""
        from dak.workflows.photographs import PhotographSession

        kept = self.session.points if self.session is not None else {}
        self.session = None
        files, photographs = self._uploads()
        try:
            session = PhotographSession(
                files["images"], files["geometry"], files["frame"], files["camera"], photographs=photographs
            )
        except (DataError, UsageError) as exc:
            raise UploadError("measure", exc) from None
        session.points = {k: v for k, v in kept.items() if k in session.rows}
        if self.base_px is not None:  # a finger without marks, measured by its outline from the base clicked
            session.outline = (self.base_px, self.finger_look.value.strip(), None)
        if self.picked_rgb is not None:  # the colour picked replaces FRAME.json's appearance, for every photograph
            session.frame = dataclasses.replace(session.frame, appearance=self.picked_rgb)
        self.session = session
        for name in session.rows:
            self._measure_one(name)
        self.choice.options = list(self.shots)
        failed_first = [s.name for s in self.shots.values() if s.error] + list(self.shots)
        self.choice.value = failed_first[0] if failed_first else None  # a photograph to fix first, if any
        self._summarise()

    def _measure_one(self, name: str, place: tuple[str, float, float] | None = None) -> ShownShot:
        """One photograph measured by the session (``place``: a marker put by hand first); its picture drawn."""
        try:
            shot, image = self.session.measure(name) if place is None else self.session.place(name, *place)
        except DataError as exc:  # the photograph cannot be read
            raise UploadError("measure", exc) from None
        shown = ShownShot(shot)
        shown.picture, shown.scale = draw(image, shown)
        self.shots[name] = shown
        return shown

    def _summarise(self) -> None:
        """The downloads, the quality table and the message, from the photographs as measured now."""
        measured = self.session.tables()  # once: the downloads and the quality table are of the same tables
        self.outputs = self.session.files(measured)
        self.quality.value = (
            ""
            if measured is None
            else "<h3>Quality, one row per photograph</h3>" + measured.quality.round(4).to_html(index=False)
        )
        self._offer_downloads()
        bad = [s.name for s in self.shots.values() if s.error]
        unmarked = not self.session.frame.has_markers
        self.message.value = f"Measured {len(self.shots) - len(bad)} of {len(self.shots)} photographs." + (
            f" Fix {', '.join(bad)}: choose a marker and click where it is."
            if bad and self.base_px is None and not unmarked
            else ""
        )
        if self.base_px is not None:
            self.message.value += f" By the finger's outline from its base {self.base_px[0]},{self.base_px[1]}" + (
                f"; fix {', '.join(bad)}: click its base again, or change its look." if bad else "."
            )
        elif unmarked:
            self.message.value += f' FRAME.json describes no marks: choose "{BASE_CLICK}" and click it.'

    # -- showing and clicking -------------------------------------------------------------------------------------
    def _show(self, *_: Any) -> None:
        shot = self.shots.get(self.choice.value)
        if shot is None:
            return
        self.photo.value = shot.picture
        if self.base_px is not None:  # measured by its outline: a click moves the base
            self.marker.options = [BASE_CLICK]
        else:
            named = shot.marker_names if shot.result is not None else ["a missing marker"]
            self.marker.options = named + [PICK_COLOUR, BASE_CLICK]
        self.marker.value = self.marker.options[0] if self.session.frame.has_markers else BASE_CLICK
        if shot.error:
            self.status.value = f"<span class='dak-error'>{html.escape(shot.error)}</span>"
        else:
            how = "clicked points" if shot.clicked else "detected"
            self.status.value = f"{html.escape(shot.name)} at {shot.pressure_bar:g} bar: every marker named ({how})."
        self.centres.value = centres_html(shot.marker_names if shot.result is not None else [], shot.centres_px)

    def _on_click(self, event: dict) -> None:
        shot = self.shots.get(self.choice.value)
        if shot is None or "dataX" not in event:
            return
        u = (float(event["dataX"]) + 0.5) * shot.scale - 0.5  # shown pixel to photograph pixel, centres at 0
        v = (float(event["dataY"]) + 0.5) * shot.scale - 0.5
        if self.marker.value == PICK_COLOUR:
            self.pick_colour(shot.name, u, v)
        elif self.marker.value == BASE_CLICK:
            self.set_base(shot.name, u, v)
        else:
            self.place(shot.name, self.marker.value, u, v)

    def pick_colour(self, photograph: str, u_px: float, v_px: float) -> None:
        """Take the marks' colour from the mark under ``(u_px, v_px)`` of ``photograph`` and measure every photograph
        again with it, as ``"appearance": "R,G,B"`` in ``FRAME.json`` would (``pick:U,V`` of ``dak detect``:
        :meth:`dak.workflows.photographs.PhotographSession.picked_colour`); the message says which colour, for
        ``FRAME.json``."""
        try:
            rgb = self.session.picked_colour(photograph, u_px, v_px)
        except (DataError, UsageError) as exc:
            self.message.value = f"<span class='dak-error'>{html.escape(str(exc))}</span>"
            return
        typed = ",".join(str(round(c * 255)) for c in rgb)
        self.picked_rgb = tuple(round(c * 255) / 255 for c in rgb)  # as typed, so that dak measure is the same
        self.refresh()
        self.message.value += (
            f' The marks\' colour picked: {typed} ("appearance": "{typed}" in FRAME.json measures the same with'
            " dak measure)."
        )
        self.choice.value = photograph

    def set_base(self, photograph: str, u_px: float, v_px: float) -> None:
        """A finger without marks: its base at ``(u_px, v_px)`` (rounded to the pixel, as ``--base U,V`` is typed),
        and every photograph measured again by its outline, as ``dak measure --markers outline --base U,V
        --appearance LOOK`` measures them (the look from the page's field)."""
        self.base_px = (int(round(u_px)), int(round(v_px)))
        self.refresh()
        if photograph in self.shots:
            self.choice.value = photograph

    def _look_changed(self, *_: Any) -> None:
        if self.base_px is not None:  # the finger's look changes what its outline is
            self.refresh()

    def place(self, photograph: str, marker: str, u_px: float, v_px: float) -> None:
        """Put ``marker`` (``"A3"``, ``"R"``; any name for a photograph that failed) of ``photograph`` at ``(u_px, v_px)``.

        The photograph's centres become clicked points (the named markers with this one moved, or for a
        photograph that failed its detections and this one), and that photograph alone is measured again
        (:meth:`dak.workflows.photographs.PhotographSession.place`).
        """
        try:
            self._measure_one(photograph, (marker, u_px, v_px))
        except UploadError as bad:
            self.message.value = f"<span class='dak-error'>{html.escape(bad.line)}</span>"
            return
        self._summarise()
        self.choice.value = None
        self.choice.value = photograph  # shown again, redrawn
        if marker in self.marker.options:
            self.marker.value = marker  # the next click places the same marker again

    def _offer_downloads(self) -> None:
        links = []
        for name, content in self.outputs.items():
            payload = base64.b64encode(content).decode()
            links.append(
                f"<a download='{name}' href='data:text/csv;base64,{payload}' style='{BUTTON_STYLE}' "
                f"class='dak-download-{name.split('.')[0].lower()}'>download {name}</a>"
            )
        command = (
            "dak measure IMAGES.csv --geometry GEOMETRY.json --frame FRAME.json -o markers.csv --angles-out angles.csv"
        )
        if "POINTS.csv" in self.outputs:
            command += " --points POINTS.csv"
        if self.base_px is not None:
            look = self.finger_look.value.strip()
            command += f" --markers outline --base {self.base_px[0]},{self.base_px[1]} --appearance {look}"
        self.download.value = (
            (" ".join(links) + f"<br>(what <code>{html.escape(command)}</code> writes)") if links else ""
        )


def measure_page():
    """Page 3's widget (:class:`MeasurePage`)."""
    return MeasurePage().widget


def centres_html(names: list[str], centres_px) -> str:
    """The markers' centres as an HTML table (``marker, u_px, v_px``, two decimals), or nothing for none."""
    import pandas as pd

    if not len(names):
        return ""
    table = pd.DataFrame(list(centres_px)[: len(names)], columns=["u_px", "v_px"], index=pd.Index(names, name="marker"))
    return table.to_html(float_format="{:.2f}".format, classes="dak-centres-table", border=0)
