"""The report builder: a failing notebook stops the build with its name, and the kernels stay quiet."""

from __future__ import annotations

import nbformat
import pytest

from dak.report import build


def _notebook(folder, name: str, code: str):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.cells = [nbformat.v4.new_markdown_cell(f"# {name}"), nbformat.v4.new_code_cell(code)]
    path = folder / f"{name}.ipynb"
    nbformat.write(nb, path)
    return path


@pytest.mark.slow
def test_a_failing_notebook_stops_a_parallel_build_with_its_name_and_kernels_are_encrypted(tmp_path, capfd):
    # the kernel's connection file carries CurveZMQ keys: its sockets are encrypted, so it has nothing to warn about
    check = "import json\nfrom ipykernel.connect import get_connection_info\nassert 'curve_publickey' in json.loads(get_connection_info())"
    good = _notebook(tmp_path, "01-good", check)
    bad = _notebook(tmp_path, "02-bad", "raise ValueError('this notebook is broken')")
    lines: list[str] = []
    with pytest.raises(RuntimeError, match="02-bad.ipynb failed: ValueError: this notebook is broken"):
        build(tmp_path / "out", notebooks=[good, bad], log=lines.append, jobs=2)
    assert lines and lines[0].startswith("01-good.ipynb")
    assert not (tmp_path / "out" / "index.html").exists()
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out == ""  # the kernels' own log lines stay out of the build's output
