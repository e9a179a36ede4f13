"""The report builder: a failing notebook stops the build with its name, and the kernels stay quiet."""

from __future__ import annotations

import nbformat
import pytest

from dak.core.exceptions import ReportError
from dak.workflows.reporting import build


def _notebook(folder, name: str, code: str):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.cells = [nbformat.v4.new_markdown_cell(f"# {name}"), nbformat.v4.new_code_cell(code)]
    path = folder / f"{name}.ipynb"
    nbformat.write(nb, path)
    return path


@pytest.mark.slow
def test_a_failing_notebook_is_reported_and_the_others_are_written_and_kernels_are_encrypted(tmp_path, capfd):
    # the kernel's connection file carries CurveZMQ keys: its sockets are encrypted, so it has nothing to warn about
    check = "import json\nfrom ipykernel.connect import get_connection_info\nassert 'curve_publickey' in json.loads(get_connection_info())"
    good = _notebook(tmp_path, "01-good", check)
    bad = _notebook(tmp_path, "02-bad", "x = 1\nraise ValueError('this notebook is broken')")
    after = _notebook(tmp_path, "03-after", "print('still run')")
    lines: list[str] = []
    out = tmp_path / "out"
    with pytest.raises(ReportError, match="02-bad.ipynb failed: ValueError: this notebook is broken") as raised:
        build(out, notebooks=[good, bad, after], log=lines.append, jobs=2)
    assert "02-bad.html shows the cell that failed, and the other 2 reports are in" in str(raised.value)
    assert [line.split()[0] for line in lines] == ["01-good.ipynb", "02-bad.ipynb", "03-after.ipynb"]
    assert "FAILED: ValueError: this notebook is broken" in lines[1] and "FAILED" not in lines[0] + lines[2]
    # every report is written; the failed one as far as it ran, its failing cell and traceback marked
    page = (out / "html" / "02-bad.html").read_text()
    assert "An Exception was encountered" in page and "this notebook is broken" in page and "ValueError" in page
    assert "still run" in (out / "html" / "03-after.html").read_text()
    index = (out / "index.html").read_text()
    assert 'class="card failed-card" id="02-bad"' in index and "This notebook failed:" in index
    assert index.count('class="card"') == 2
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out == ""  # the kernels' own log lines stay out of the build's output


@pytest.mark.slow
def test_dak_report_exits_1_naming_the_failed_notebook_and_keeps_the_report(tmp_path, monkeypatch):
    from cli_run import run

    import dak.report.builder

    bad = _notebook(tmp_path, "01-bad", "assert 0.083 <= 0.02, 'a quality number'")
    monkeypatch.setattr(dak.report.builder, "notebook_paths", lambda: [bad])
    out = tmp_path / "report"
    result = run("report", "--out", out)
    assert result.returncode == 1
    message = result.stderr.splitlines()[-1]
    assert message.startswith("dak report: error: 01-bad.ipynb failed: AssertionError: a quality number; ")
    assert f"{out / 'html' / '01-bad.html'} shows the cell that failed" in message and "Traceback" not in result.stderr
    assert (out / "index.html").exists() and (out / "html" / "01-bad.html").exists()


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


def test_a_kernel_that_dies_before_its_first_reply_is_started_again(tmp_path, monkeypatch):
    """Two kernels started at once can draw the same port (jupyter_client#154): the start is retried, a cell never."""
    import papermill

    import dak.report

    real = papermill.execute_notebook
    calls = []

    def flaky(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            raise RuntimeError("Kernel died before replying to kernel_info")
        return real(*args, **kwargs)

    monkeypatch.setattr(papermill, "execute_notebook", flaky)
    executed = dak.report.execute_notebook(_notebook(tmp_path, "01-ok", "print('ran')"))
    assert len(calls) == 2 and "ran" in executed.cells[1].outputs[0]["text"]
    monkeypatch.setattr(
        papermill,
        "execute_notebook",
        lambda *a, **k: (_ for _ in ()).throw(RuntimeError("Kernel died before replying to kernel_info")),
    )
    with pytest.raises(RuntimeError, match="Kernel died"):
        dak.report.execute_notebook(_notebook(tmp_path, "02-never", "print('never')"))
