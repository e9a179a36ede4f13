"""Every notebook executes top to bottom in a fresh kernel, and writes the tables other tools read.

The notebooks run once for the whole test run (``built_report`` in ``conftest.py``); a notebook that
raised would have stopped that build, so each notebook's test checks its rendering.
"""

from __future__ import annotations

import json

import pandas as pd
import pytest

from dak.report import notebook_paths

NOTEBOOKS = notebook_paths()

EXPECTED_TABLES = {
    "table3.csv": ["angle", "model", "b0", "b1", "b2", "adj_r2", "S"],
    "validation.csv": [
        "pressure_bar",
        "joint",
        "Ax_est",
        "Ay_est",
        "Ax_meas",
        "Ay_meas",
        "RE_x",
        "RE_y",
        "AE_x",
        "AE_y",
    ],
    "validation_summary.csv": ["pressure_bar", "MRE_x", "MRE_y", "MAE_x", "MAE_y"],
}


def test_the_sequence_is_numbered():
    names = [p.name for p in NOTEBOOKS]
    assert names[:5] == [
        "00-index.ipynb",
        "01-data-import.ipynb",
        "02-regression.ipynb",
        "03-kinematics.ipynb",
        "04-validation.ipynb",
    ]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_committed_without_outputs(path):
    nb = json.loads(path.read_text())
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            assert cell["outputs"] == [] and cell["execution_count"] is None, path.name
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    tagged = [c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1, "one cell tagged 'parameters'"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_committed_notebooks_set_up_with_one_call_and_import_only_what_they_use(path):
    """No pasted set-up cell, and every imported name is used somewhere in the notebook."""
    import ast

    nb = json.loads(path.read_text())
    code = [("".join(c["source"])) for c in nb["cells"] if c["cell_type"] == "code"]
    tree = ast.parse("\n".join(line for line in "\n".join(code).splitlines() if not line.startswith(("%", "!"))))
    imported = {
        (a.asname or a.name).split(".")[0]
        for node in ast.walk(tree)
        if isinstance(node, (ast.Import, ast.ImportFrom))
        for a in node.names
    }
    used = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)} | {
        n.value.id for n in ast.walk(tree) if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name)
    }
    assert imported <= used, f"{path.name} imports but never uses {sorted(imported - used)}"
    if path.name != "00-index.ipynb":
        assert "study = setup(angles_path, geometry_path, validation_path, reports_dir, model_path)" in code[1], (
            path.name
        )
        assert "load_inputs" not in "\n".join(code) and "use_style" not in "\n".join(code), path.name


@pytest.mark.slow
@pytest.mark.xdist_group("report")
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, built_report):
    page = (built_report / "html" / f"{path.stem}.html").read_text()
    assert len(page) > 10_000 and "Traceback (most recent call last)" not in page, path.name
    supplement = (built_report / "html" / "supplement" / f"{path.stem}.html").read_text()
    assert "hl-ipython3" in page and "hl-ipython3" not in supplement, "the supplement shows no code"
    assert supplement.count("<img") == page.count("<img"), "and every figure"


@pytest.mark.slow
@pytest.mark.xdist_group("report")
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
    assert sorted(p.name for p in (tmp_path / "html" / "supplement").glob("*.html")) == [p.name for p in html]
    index = (tmp_path / "index.html").read_text()
    for p in NOTEBOOKS:
        assert f'href="html/{p.stem}.html"' in index and f'href="html/supplement/{p.stem}.html"' in index
    assert not list(tmp_path.rglob("*.tmp"))
