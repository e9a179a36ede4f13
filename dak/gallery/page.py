"""The gallery page itself (``index.html``): a card per report, and the claims ledger coloured by verdict."""

from __future__ import annotations

import html
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from dak.gallery.findings import failed_checks, finding, table_reader
from dak.io.outputs import SUPPLEMENT_DIR, THUMBS_DIR, write_text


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
    failed_check: str | None = None  # the notebook ran, and a check of its own failed: what the card says

    @property
    def failed(self) -> bool:
        """Whether the card reports a failure: the notebook's, or one of its checks'."""
        return bool(self.error or self.failed_check)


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
    cards = sorted(cards, key=lambda card: not card.failed)  # what failed first, then pipeline order (a stable sort)
    for card in cards:
        title = html.escape(card.title)
        figure = (
            f'<a href="{html.escape(card.href)}"><img src="{html.escape(card.thumbnail_href)}" alt="{title}"></a>'
            if card.thumbnail_href and card.href
            else '<div class="nofig">(text and tables only)</div>'
        )
        text = f'<p class="finding">{html.escape(card.finding)}</p>' if card.finding else ""
        if card.failed_check:
            text = f'<p class="failed"><b>{html.escape(card.failed_check)}</b></p>'
        if card.error:
            text = f'<p class="failed"><b>This notebook failed:</b> {html.escape(card.error)}</p>'
        heading = f'<a href="{html.escape(card.href)}">{title}</a>' if card.href else title
        links = (
            f'<p class="links"><a href="{html.escape(card.href)}">full report</a>'
            f'<a href="{html.escape(card.supplement_href)}">without code</a></p>'
            if card.href
            else ""
        )
        css = "card failed-card" if card.failed else "card"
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
                failed_check=failed_checks(outcome.finding, tables) if outcome.error is None else None,
            )
        )
    destination = Path(out_dir) / "index.html"
    write_index(cards, destination, tables("claims"), actuator)
    return destination
