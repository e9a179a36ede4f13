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


def test_the_manifest_and_the_gallery_see_only_what_this_build_wrote(tmp_path):
    """A table a previous build left in the folder is neither checksummed nor read for a finding."""
    import hashlib
    import os
    import time

    from dak.report import write_manifest, written_since

    (tmp_path / "tables").mkdir()
    (tmp_path / "figures").mkdir()
    stale, fresh = tmp_path / "tables" / "claims.csv", tmp_path / "figures" / "fig.png"
    stale.write_text("verdict\nreproduced\n")
    os.utime(stale, (time.time() - 3600, time.time() - 3600))
    started = time.time() - 2.0
    fresh.write_bytes(b"png")
    files = written_since(tmp_path, started)
    assert files == [fresh]
    lines = write_manifest(tmp_path, files).read_text().splitlines()
    assert lines == [f"{hashlib.sha256(b'png').hexdigest()}  figures/fig.png"]  # sha256sum's format
