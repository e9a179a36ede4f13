"""The report's front page (``index.html``): a gallery of the reports, and the claims ledger.

Each report of ``make report`` gets a card: its key figure as a thumbnail, its title, a
one-line finding and links to the full report and to its rendering without code (the paper
supplement). The findings are drawn from the report's own tables (``tables/*.csv``) when the
index is written, never typed: each notebook names its finding in its metadata
(``{"dak": {"finding": "validation"}}``), and :data:`FINDINGS` maps that name to the function that
reads the tables, so a renumbered notebook keeps its line, and the same index describes a report on the paper's data or on a user's. Below the
cards, the claims ledger (``tables/claims.csv``, written only for the paper's data) is a small
table coloured by verdict.

The key figure of a notebook is the first PNG output of the cell tagged ``key-figure``, or
else its first PNG output (:func:`key_figure`).
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from dak.io.outputs import SUPPLEMENT_DIR, THUMBS_DIR, write_text

THUMBNAIL_WIDTH_PX = 360
KEY_FIGURE_TAG = "key-figure"


@dataclass(frozen=True)
class Card:
    """One report on the gallery page."""

    stem: str
    title: str
    href: str
    supplement_href: str
    thumbnail_href: str | None
    finding: str | None
    error: str | None = None  # the notebook failed: the first line of its error


def key_figure(nb: Any) -> bytes | None:
    """The PNG bytes of a notebook's key figure (cell tagged ``key-figure``, else its first PNG), or None."""
    cells = [c for c in nb.cells if c.cell_type == "code"]
    tagged = [c for c in cells if KEY_FIGURE_TAG in c.get("metadata", {}).get("tags", [])]
    for cell in tagged + cells:
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            if "image/png" in data:
                return base64.b64decode(data["image/png"])
    return None


def write_thumbnail(png: bytes, destination: Path, width_px: int = THUMBNAIL_WIDTH_PX) -> Path:
    """Write ``png`` scaled to ``width_px`` wide (never enlarged) as a PNG; deterministic bytes."""
    from PIL import Image

    from dak.core._files import atomic_path

    with Image.open(io.BytesIO(png)) as image:
        image = image.convert("RGB")
        if image.width > width_px:
            image = image.resize((width_px, round(image.height * width_px / image.width)), Image.Resampling.LANCZOS)
        destination.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(destination) as tmp:
            image.save(tmp, format="PNG", optimize=True)
    return destination


# --- findings: one line per notebook, from its tables -------------------------------------------


Tables = Callable[[str], "pd.DataFrame | None"]
"""Reads a report's table by name (``"table3"``), or gives None when the report did not write it."""


def table_reader(files: Iterable[Path]) -> Tables:
    """A :data:`Tables` reader over the CSV files ``files`` (those one build wrote)."""
    paths = {Path(p).stem: Path(p) for p in files if Path(p).suffix == ".csv"}

    def read(name: str) -> pd.DataFrame | None:
        return pd.read_csv(paths[name]) if name in paths else None

    return read


def _range(values: Iterable[float]) -> str:
    values = list(values)
    return f"{min(values):g}-{max(values):g}"


#: finding name (declared by a notebook in its metadata, ``{"dak": {"finding": NAME}}``) to the function
#: that writes its line, and the tables that function reads
FINDINGS: dict[str, tuple[tuple[str, ...], Callable[..., str | None]]] = {}


def _finding(name: str, *table_names: str) -> Callable:
    """Register a finding: it is called with the named tables, and not at all when one of them is missing."""

    def register(function: Callable[..., str | None]) -> Callable[..., str | None]:
        FINDINGS[name] = (table_names, function)
        return function

    return register


@_finding("claims", "claims")
def _claims(claims: pd.DataFrame) -> str:
    parts = [f"{n} {verdict}" for verdict, n in claims["verdict"].value_counts().items()]
    return f"Of the paper's {len(claims)} checked claims: {', '.join(parts)} (ledger below)."


@_finding("data", "table3", "prediction_intervals")
def _data(t3: pd.DataFrame, intervals: pd.DataFrame) -> str:
    return f"{t3['angle'].nunique()} link angles, calibrated over {_range(intervals['pressure_bar'])} bar."


@_finding("regression", "table3")
def _regression(t3: pd.DataFrame) -> str | None:
    if not {"M1", "M2"} <= set(t3["model"]):
        return None
    m1, m2 = (t3[t3["model"] == m].set_index("angle") for m in ("M1", "M2"))
    ratio = m1["S"] / m2["S"]
    return (
        f"M2: adjusted R² {m2['adj_r2'].min():.3f} or more, S {m2['S'].min():.2f}-{m2['S'].max():.2f} deg; "
        f"M1's S is {ratio.min():.2f}-{ratio.max():.2f} times M2's."
    )


@_finding("kinematics", "shapes")
def _kinematics(shapes: pd.DataFrame) -> str:
    top = shapes[shapes["pressure_bar"] == shapes["pressure_bar"].max()]
    tip = top[top["joint"] == top["joint"].max()].iloc[0]
    where = f"({tip['x_mm']:.1f}, {tip['y_mm']:.1f}) mm"
    return f"At {tip['pressure_bar']:g} bar the tip reaches {where} at φ = {tip['phi_deg']:.1f}°."


@_finding("validation", "validation_summary")
def _validation(summary: pd.DataFrame) -> str:
    worst = summary.loc[(summary["MAE_x"] + summary["MAE_y"]).idxmax()]
    largest = summary[["MAE_x", "MAE_y"]].to_numpy().max()
    return (
        f"Mean absolute marker error at most {largest:.2f} mm over {len(summary)} pressures "
        f"(largest at {worst['pressure_bar']:g} bar)."
    )


@_finding("uncertainty", "shape_coverage")
def _uncertainty(coverage: pd.DataFrame) -> str | None:
    held = coverage[(coverage["evaluation"] == "leave-one-pressure-out") & (coverage["nominal"] == 0.95)]
    rows = {r["method"]: r for _, r in held.iterrows()}
    if not {"calibrated", "angle_fit"} <= set(rows):
        return None
    cal, fit = rows["calibrated"], rows["angle_fit"]
    return (
        f"Leave-one-pressure-out, the calibrated 95% regions hold {cal['covered']} of {cal['n']} markers; "
        f"the angle fits alone hold {fit['covered']}."
    )


@_finding("baselines", "baselines")
def _baselines(baselines: pd.DataFrame) -> str:
    from dak.baselines import MODEL_LABELS

    mean = baselines.groupby("model")["mean_euclid_mm"].mean().sort_values()
    best, worst = mean.index[0], mean.index[-1]
    named = {model: MODEL_LABELS.get(model, model) for model in (best, worst)}
    return f"Mean marker error from {mean[best]:.2f} mm ({named[best]}) to {mean[worst]:.2f} mm ({named[worst]})."


@_finding("gripper", "gripper_opening")
def _gripper(opening: pd.DataFrame) -> str:
    gap = opening["tip_gap_mm"]
    return f"The fingertip gap closes from {gap.max():.1f} to {gap.min():.1f} mm over {_range(opening['pressure_bar'])} bar."


@_finding("explorer", "gripper_opening")
def _explorer(opening: pd.DataFrame) -> str:
    return f"A live slider over {_range(opening['pressure_bar'])} bar (make app), and a static view here."


@_finding("images", "image_accuracy")
def _images(accuracy: pd.DataFrame) -> str:
    photographs = accuracy["pressure_bar"].nunique()
    scales = accuracy["scale"].nunique() if "scale" in accuracy else 1
    methods = f", each with {scales} ways of fixing the scale" if scales > 1 else ""
    worst = accuracy["max_error_mm"].max()
    return f"Markers measured in {photographs} synthetic photographs{methods}, within {worst:.3f} mm of the truth."


@_finding("photographs", "photo_accuracy")
def _photographs(accuracy: pd.DataFrame) -> str:
    whole = accuracy[(accuracy["bead"] == "whole") & (accuracy["centres"] == "detected")]
    references = ", ".join(sorted(whole["reference"].unique()))
    worst = whole["max_error_mm"].max()
    return f"Beads on synthetic phone photographs, camera out of square: within {worst:.3f} mm with a {references} reference."


def declared_finding(nb: Any) -> str | None:
    """The finding a notebook declares in its metadata (``nb.metadata["dak"]["finding"]``), or None."""
    return (nb.get("metadata", {}).get("dak") or {}).get("finding")


def finding(name: str | None, tables: Tables) -> str | None:
    """The one-line finding ``name`` (as a notebook declares it, :func:`declared_finding`) from the report's ``tables``.

    None when the name is None or unknown, when a table it reads was not written, or when the tables
    do not hold what it describes.
    """
    if name not in FINDINGS:
        return None
    names, function = FINDINGS[name]
    frames = [tables(t) for t in names]
    return None if any(f is None for f in frames) else function(*frames)


# --- the page ----------------------------------------------------------------------------------

VERDICT_COLOURS = {"reproduced": "#d9f2d9", "differs": "#f9d6d5"}
OTHER_VERDICT_COLOUR = "#fdf0c8"


def _section(value: Any) -> str:
    """A section number as the paper prints it: 5, not 5.0 (pandas reads the column as floats)."""
    return f"{value:g}" if isinstance(value, float) else str(value)


def claims_table(claims: pd.DataFrame) -> str:
    """The claims ledger as an HTML table, each row coloured by its verdict."""
    head = "<tr><th>§</th><th>claim</th><th>paper</th><th>reproduced</th><th>verdict</th></tr>"
    rows = []
    for _, c in claims.iterrows():
        colour = VERDICT_COLOURS.get(c["verdict"], OTHER_VERDICT_COLOUR)
        rows.append(
            f'<tr class="verdict-{html.escape(str(c["verdict"]))}" style="background:{colour}">'
            f"<td>{html.escape(_section(c['section']))}</td><td>{html.escape(str(c['claim']))}</td>"
            f"<td>{c['paper_value']:g}</td><td>{c['reproduced_value']:.4g}</td>"
            f"<td><b>{html.escape(str(c['verdict']))}</b></td></tr>"
        )
    return f'<table class="claims">\n<thead>{head}</thead>\n<tbody>\n' + "\n".join(rows) + "\n</tbody>\n</table>"


STYLE = """
body{font-family:sans-serif;max-width:72em;margin:2em auto;padding:0 1em;line-height:1.45;color:#222}
.cards{display:grid;grid-template-columns:repeat(auto-fill,minmax(20em,1fr));gap:1.2em}
.card{border:1px solid #ddd;border-radius:6px;padding:.8em;background:#fff}
.failed-card{border-color:#b3261e}.failed{color:#b3261e}
.card img{width:100%;height:13em;object-fit:contain;background:#fafafa;border-radius:4px}
.card .nofig{height:13em;display:flex;align-items:center;justify-content:center;background:#f7f7f7;color:#999;font-size:.85em}
.card h2{font-size:1.05em;margin:.5em 0 .3em}
.card p{margin:.3em 0;font-size:.92em}
.links a{margin-right:1em}
table.claims{border-collapse:collapse;font-size:.85em;margin-top:.5em}
table.claims td,table.claims th{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}
"""


def write_index(
    cards: Iterable[Card], destination: Path, claims: pd.DataFrame | None = None, actuator: str | None = None
) -> None:
    """Write the gallery ``index.html``: one card per report, then the claims ledger when there is one.

    ``actuator`` is the name of the actuator a report on other data describes; ``None`` titles the
    page as the paper's reproduction.
    """
    blocks = []
    for card in cards:
        title = html.escape(card.title)
        figure = (
            f'<a href="{html.escape(card.href)}"><img src="{html.escape(card.thumbnail_href)}" alt="{title}"></a>'
            if card.thumbnail_href and card.href
            else '<div class="nofig">(text and tables only)</div>'
        )
        text = f'<p class="finding">{html.escape(card.finding)}</p>' if card.finding else ""
        if card.error:
            text = f'<p class="failed"><b>This notebook failed:</b> {html.escape(card.error)}</p>'
        heading = f'<a href="{html.escape(card.href)}">{title}</a>' if card.href else title
        links = (
            f'<p class="links"><a href="{html.escape(card.href)}">full report</a>'
            f'<a href="{html.escape(card.supplement_href)}">without code</a></p>'
            if card.href
            else ""
        )
        css = "card failed-card" if card.error else "card"
        blocks.append(
            f'<div class="{css}" id="{html.escape(card.stem)}">\n  {figure}\n'
            f"  <h2>{heading}</h2>\n  {text}\n  {links}\n</div>"
        )
    ledger = ""
    if claims is not None:
        ledger = (
            "<h2>The paper's claims, checked</h2>\n<p>Each claim the paper prints, its value, the value this code "
            'reproduces and the verdict (<a href="tables/claims.csv">claims.csv</a>, with tolerances and notes).</p>\n'
            + claims_table(claims)
        )
    if actuator is None:
        head = "dak: reproduction report"
        heading = "dak: reproduction of the DAK model (Actuators 2022, 11(2), 58)"
        about = "Each report below is a notebook of <code>notebooks/</code>, executed top to bottom in a fresh kernel."
    else:
        name = html.escape(actuator or "your actuator")
        head = f"dak report: {name}"
        heading = f"{name}: its DAK model"
        about = (
            f"The DAK method (data-driven approximation kinematics, Actuators 2022, 11(2), 58) applied to {name}: each "
            "report below is a notebook of <code>notebooks/</code> executed on this actuator's files, top to bottom in a "
            "fresh kernel."
        )
    page = f"""<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{head}</title><link rel="icon" href="data:,">
<style>{STYLE}</style></head>
<body>
<h1>{heading}</h1>
<p>{about} Its line is
drawn from the report's tables (<a href="tables/">tables/</a>) when this page is written. "Without code" is the same
report with its code cells hidden, for reading as a supplement. To explore the model live, or fit your own finger in the
browser, run <code>make app</code>; a lab class's exercises are in <code>notebooks/teaching/</code>.</p>
<div class="cards">
{chr(10).join(blocks)}
</div>
{ledger}
</body>
</html>
"""
    write_text(destination, page)


def write_gallery(out_dir: Path, reports: Iterable[Any], files: Iterable[Path], actuator: str | None = None) -> Path:
    """Write ``out_dir/index.html`` from each notebook's :class:`~dak.report.builder.Outcome`, reading only the tables in ``files``.

    ``actuator`` names the actuator of a report on other data than the paper's (its geometry's
    ``name``); ``None`` is the paper's reproduction.
    """
    tables = table_reader(p for p in files if p.parent.name == "tables")
    cards = []
    for outcome in reports:
        stem = outcome.path.stem
        rendered = outcome.error is None or (Path(out_dir) / "html" / f"{stem}.html").exists()
        cards.append(
            Card(
                stem=stem,
                title=outcome.title,
                href=f"html/{stem}.html" if rendered else "",
                supplement_href=f"html/{SUPPLEMENT_DIR}/{stem}.html" if rendered else "",
                thumbnail_href=f"html/{THUMBS_DIR}/{stem}.png" if outcome.has_thumbnail else None,
                finding=finding(outcome.finding, tables) if outcome.error is None else None,
                error=outcome.error.splitlines()[0] if outcome.error else None,
            )
        )
    destination = Path(out_dir) / "index.html"
    write_index(cards, destination, tables("claims"), actuator)
    return destination
