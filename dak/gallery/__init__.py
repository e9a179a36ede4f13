"""The report's front page (``index.html``): a gallery of the reports, and the claims ledger.

Each report of ``make report`` gets a card: its key figure as a thumbnail, its title, a
one-line finding and links to the full report and to its rendering without code (the paper
supplement). The findings are drawn from the report's own tables (``tables/*.csv``) when the
index is written, never typed: each notebook names its finding in its metadata
(``{"dak": {"finding": "validation"}}``), and :data:`~dak.gallery.findings.FINDINGS` maps that name to the function that
reads the tables, so a renumbered notebook keeps its line, and the same index describes a report on the paper's data or on a user's.
A page that checks its own results (:meth:`dak.notebook.Study.save_checks`) has its card computed from those checks: one
that failed is what the card says, and the card comes first on the index (:func:`~dak.gallery.findings.failed_checks`). Below the
cards, the claims ledger (``tables/claims.csv``, written only for the paper's data) is a small
table coloured by verdict.

The key figure of a notebook is the first PNG output of the cell tagged ``key-figure``, or
else its first PNG output (:func:`~dak.gallery.thumbnails.key_figure`).

One module per part: :mod:`~dak.gallery.thumbnails`, :mod:`~dak.gallery.findings`, :mod:`~dak.gallery.page`.
"""

from dak.gallery.findings import CHECKS, FINDINGS, Tables, declared_finding, failed_checks, finding, table_reader
from dak.gallery.page import VERDICT_COLOURS, Card, claims_table, write_gallery, write_index
from dak.gallery.thumbnails import KEY_FIGURE_TAG, THUMBNAIL_WIDTH_PX, key_figure, write_thumbnail

__all__ = [
    "CHECKS",
    "FINDINGS",
    "KEY_FIGURE_TAG",
    "THUMBNAIL_WIDTH_PX",
    "Card",
    "Tables",
    "VERDICT_COLOURS",
    "claims_table",
    "declared_finding",
    "failed_checks",
    "finding",
    "key_figure",
    "table_reader",
    "write_gallery",
    "write_index",
    "write_thumbnail",
]

from dak.core._lazy import attach  # noqa: E402 - after the names it lists

__getattr__, __dir__ = attach(__name__, module_globals=globals())  # every submodule, on first access
