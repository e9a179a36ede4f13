"""The gallery index: findings drawn from the tables, key figures, thumbnails and the coloured claims ledger."""

from __future__ import annotations

import base64
import html
import io

import nbformat
import pandas as pd
import pytest
from PIL import Image

from dak import gallery


def _write(folder, name, frame):
    path = folder / f"{name}.csv"
    frame.to_csv(path, index=False)
    return path


def test_findings_are_drawn_from_the_tables_and_follow_them(tmp_path):
    summary = pd.DataFrame(
        {
            "pressure_bar": [0.3, 0.6],
            "MRE_x": [1.0, 2.0],
            "MRE_y": [1.0, 2.0],
            "MAE_x": [0.25, 0.5],
            "MAE_y": [0.5, 1.75],
        }
    )
    tables = gallery.table_reader([_write(tmp_path, "validation_summary", summary)])
    assert gallery.finding("validation", tables) == (
        "Mean absolute marker error at most 1.75 mm over 2 pressures (largest at 0.6 bar)."
    )
    summary.loc[0, "MAE_y"] = 3.0
    tables = gallery.table_reader([_write(tmp_path, "validation_summary", summary)])
    assert "at most 3.00 mm" in gallery.finding("validation", tables) and "at 0.3 bar" in gallery.finding(
        "validation", tables
    )


def test_a_report_without_its_table_has_no_finding_and_stale_tables_are_not_read(tmp_path):
    stale = _write(tmp_path, "claims", pd.DataFrame({"verdict": ["reproduced"]}))
    assert gallery.finding("claims", gallery.table_reader([])) is None
    assert gallery.finding("claims", gallery.table_reader([stale])) == (
        "Of the paper's 1 checked claims: 1 reproduced (ledger below)."
    )
    assert gallery.finding("no-such-finding", gallery.table_reader([stale])) is None
    assert gallery.finding(None, gallery.table_reader([stale])) is None  # a notebook that declares none


def test_every_numbered_notebook_declares_a_finding_the_gallery_knows():
    """Keyed on the notebook's own metadata, so renumbering a notebook keeps its line."""
    import nbformat

    from dak.report import notebook_paths

    declared = [gallery.declared_finding(nbformat.read(p, as_version=4)) for p in notebook_paths()]
    assert all(name in gallery.FINDINGS for name in declared), declared
    assert len(set(declared)) == len(declared)


@pytest.mark.slow
@pytest.mark.xdist_group("report")
def test_every_numbered_notebook_has_a_finding(built_report):
    from dak.report import notebook_paths

    tables = gallery.table_reader((built_report / "tables").glob("*.csv"))
    import nbformat

    for path in notebook_paths():
        text = gallery.finding(gallery.declared_finding(nbformat.read(path, as_version=4)), tables)
        assert text and any(ch.isdigit() for ch in text), path.stem
    index = (built_report / "index.html").read_text()
    claims = pd.read_csv(built_report / "tables" / "claims.csv")
    reproduced = int((claims["verdict"] == "reproduced").sum())
    assert html.escape(f"Of the paper's {len(claims)} checked claims: {reproduced} reproduced") in index


def _png(colour, size=(800, 600)) -> bytes:
    buffer = io.BytesIO()
    Image.new("RGB", size, colour).save(buffer, format="PNG")
    return buffer.getvalue()


def _cell(png: bytes, tags=()):
    cell = nbformat.v4.new_code_cell("fig")
    cell.metadata["tags"] = list(tags)
    cell.outputs = [nbformat.v4.new_output("display_data", data={"image/png": base64.b64encode(png).decode()})]
    return cell


def test_the_key_figure_is_the_tagged_cells_else_the_first():
    red, blue = _png("red"), _png("blue")
    nb = nbformat.v4.new_notebook(cells=[_cell(red), _cell(blue, ["key-figure"])])
    assert gallery.key_figure(nb) == blue
    nb.cells[1].metadata["tags"] = []
    assert gallery.key_figure(nb) == red
    assert gallery.key_figure(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1")])) is None


def test_thumbnails_are_small_and_deterministic(tmp_path):
    a = gallery.write_thumbnail(_png("green"), tmp_path / "a.png")
    b = gallery.write_thumbnail(_png("green"), tmp_path / "b.png")
    assert a.read_bytes() == b.read_bytes()
    with Image.open(a) as image:
        assert image.size == (gallery.THUMBNAIL_WIDTH_PX, 270)
    small = gallery.write_thumbnail(_png("green", (100, 50)), tmp_path / "c.png")
    with Image.open(small) as image:
        assert image.size == (100, 50)  # never enlarged


def test_the_claims_ledger_is_coloured_by_verdict():
    claims = pd.DataFrame(
        {
            "claim": ["a <b>", "b"],
            "section": [4.1, 5.0],
            "paper_value": [1.0, 2.0],
            "reproduced_value": [1.0, 3.0],
            "verdict": ["reproduced", "differs"],
        }
    )
    page = gallery.claims_table(claims)
    assert page.count(gallery.VERDICT_COLOURS["reproduced"]) == 1
    assert page.count(gallery.VERDICT_COLOURS["differs"]) == 1
    assert "a &lt;b&gt;" in page and "<td>5</td>" in page


@pytest.mark.parametrize("with_claims", [True, False])
def test_the_index_has_one_card_per_report(tmp_path, with_claims):
    cards = [
        gallery.Card("01-a", "01 · A", "html/01-a.html", "html/supplement/01-a.html", "html/thumbs/01-a.png", "one"),
        gallery.Card("02-b", "02 · B", "html/02-b.html", "html/supplement/02-b.html", None, None),
    ]
    claims = pd.DataFrame(
        {"claim": ["c"], "section": [4.1], "paper_value": [1.0], "reproduced_value": [1.0], "verdict": ["reproduced"]}
    )
    gallery.write_index(cards, tmp_path / "index.html", claims if with_claims else None)
    page = (tmp_path / "index.html").read_text()
    assert page.count('class="card"') == 2 and "text and tables only" in page and '<p class="finding">one</p>' in page
    assert ('class="claims"' in page) is with_claims
