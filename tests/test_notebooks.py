"""Every notebook executes top to bottom in a fresh kernel, and writes the tables other tools read."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from dak.report import execute_notebook, notebook_paths

NOTEBOOKS = notebook_paths()

EXPECTED_TABLES = {
    "table3.csv": ["angle", "model", "b0", "b1", "b2", "adj_r2", "S"],
    "validation.csv": ["pressure_bar", "joint", "Ax_est", "Ay_est", "Ax_meas", "Ay_meas", "RE_x", "RE_y", "AE_x", "AE_y"],
    "validation_summary.csv": ["pressure_bar", "MRE_x", "MRE_y", "MAE_x", "MAE_y"],
}


def test_the_sequence_is_numbered():
    names = [p.name for p in NOTEBOOKS]
    assert names[:5] == ["00-index.ipynb", "01-data-import.ipynb", "02-regression.ipynb", "03-kinematics.ipynb", "04-validation.ipynb"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_committed_without_outputs(path):
    nb = json.loads(path.read_text())
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            assert cell["outputs"] == [] and cell["execution_count"] is None, path.name
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    tagged = [c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1, "one cell tagged 'parameters'"


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, tmp_path):
    execute_notebook(path, {"reports_dir": str(tmp_path)})


@pytest.mark.slow
def test_report_writes_the_tables_and_html(built_report):
    tmp_path = built_report
    html = sorted((tmp_path / "html").glob("*.html"))
    assert [p.name for p in html] == [p.stem + ".html" for p in NOTEBOOKS]
    assert (tmp_path / "index.html").exists()
    for name, columns in EXPECTED_TABLES.items():
        frame = pd.read_csv(tmp_path / "tables" / name)
        assert list(frame.columns) == columns, name
    claims = pd.read_csv(tmp_path / "tables" / "claims.csv")
    assert {"claim", "section", "paper_value", "reproduced_value", "verdict", "note"} <= set(claims.columns)
    index = (tmp_path / "index.html").read_text()
    for p in NOTEBOOKS:
        assert f'href="html/{p.stem}.html"' in index
    assert not list(tmp_path.rglob("*.tmp"))
