"""Execute the notebook sequence in fresh kernels and render the report (``make report``, ``dak report``).

Usage::

    python -m dak.report [--out DIR] [--angles CSV] [--geometry JSON] [--validation CSV] [--jobs N]

is the same program as ``dak report`` (one parser, :func:`dak.cli.main`). Each notebook in
``notebooks/`` whose name starts with two digits is executed top to bottom by papermill in a
new ``python3`` kernel, with the values of the cell tagged ``parameters`` overridden, so that
the same notebooks can run on other data or write to another folder. The notebooks are
independent of each other (each reads the inputs and writes its own tables and figures), so
``--jobs`` runs several at once.

A notebook that fails does not stop the others: each is executed and rendered, the failed one as far as
it ran with papermill's marker at its failing cell, the gallery card says it failed, and :func:`build`
then raises :class:`~dak.core.exceptions.ReportError` (``dak report`` exits with 1). On data that are not
the paper's, the markdown cells tagged ``paper-reading`` (readings that quote the paper's finger) are
left out of the rendered reports (:func:`select_cells`), and ``index.html`` is titled with the
geometry's name.

This module writes, besides the notebooks' own ``tables/`` and ``figures/``:

- ``html/NN-name.html``, each executed notebook in full, and ``html/supplement/NN-name.html``,
  the same without its code cells (nbconvert's ``exclude_input``), for reading as a paper supplement;
- ``html/thumbs/NN-name.png``, each notebook's key figure (:func:`dak.gallery.key_figure`);
- ``index.html``, the gallery of :mod:`dak.gallery`;
- ``SHA256SUMS``, the checksum of every table, figure and thumbnail (``sha256sum -c SHA256SUMS``
  checks a folder). The repository commits the paper report's, so that a test can tell a change
  of any result, or a build that is not reproducible, from the committed run.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dak.core.exceptions import ReportError
from dak.io.config import HEADLESS_ENV, NOTEBOOKS_DIR, REPORTS_DIR
from dak.io.outputs import output_dirs, write_text

KERNEL_NAME = "python3"
CELL_TIMEOUT_S = 600


def quiet_kernel_manager(stderr: Any = None) -> type:
    """nbclient's kernel manager with CurveZMQ transport encryption, and the kernel's stderr sent to ``stderr``.

    Without encryption every kernel warns "Kernel is running over TCP without encryption"; the
    warning names the two remedies, IPC transport or manager-provisioned CurveZMQ keys. This takes
    the second (``transport_encryption="auto"``: keys whenever the kernelspec declares support, as
    ipykernel's does), so the kernels stay on loopback TCP, encrypted. ``stderr`` (a file) receives
    the kernel's own log lines (e.g. its note on the interrupt that precedes every shutdown), so
    that a build prints one line per notebook; :func:`execute_notebook` shows them if the notebook fails.
    """
    from jupyter_client import AsyncKernelManager
    from traitlets import default

    class QuietKernelManager(AsyncKernelManager):
        @default("transport_encryption")
        def _default_transport_encryption(self) -> str:
            return "auto"

        async def start_kernel(self, **kw: Any) -> None:
            if stderr is not None:
                kw.setdefault("stderr", stderr)
            await super().start_kernel(**kw)

    return QuietKernelManager


def notebook_paths(folder: Path = NOTEBOOKS_DIR) -> list[Path]:
    """The numbered notebooks (``NN-name.ipynb``) in pipeline order."""
    return sorted(p for p in folder.glob("[0-9][0-9]-*.ipynb"))


def execute_notebook(path: Path, parameters: dict[str, Any] | None = None, timeout: int = CELL_TIMEOUT_S) -> Any:
    """Execute one notebook with papermill in a fresh ``python3`` kernel, from its own folder.

    ``parameters`` override the cell tagged ``parameters`` (papermill injects a cell after it);
    names the notebook does not declare are not injected. The kernel runs with
    ``DAK_HEADLESS=1`` (no live widgets; see :func:`dak.io.config.is_headless`) and talks to
    this process over CurveZMQ-encrypted sockets (:func:`quiet_kernel_manager`).

    Returns
    -------
    nbformat.NotebookNode
        The executed notebook (nothing is written to disk).
    """
    import nbformat

    nb = nbformat.read(path, as_version=4)
    declared = _declared_parameters(nb)
    given = {k: v for k, v in (parameters or {}).items() if k in declared}
    previous = os.environ.get(HEADLESS_ENV)
    os.environ[HEADLESS_ENV] = "1"  # inherited by the kernel papermill starts
    try:
        for _ in range(KERNEL_START_ATTEMPTS - 1):
            try:
                return _execute_once(nb, path, given, timeout)
            except _KernelStartFailed:
                continue  # a fresh kernel, on fresh ports
        try:
            return _execute_once(nb, path, given, timeout)
        except _KernelStartFailed as failed:
            raise failed.error from None
    finally:
        if previous is None:
            os.environ.pop(HEADLESS_ENV, None)
        else:
            os.environ[HEADLESS_ENV] = previous


#: a kernel that dies before its first reply is started again, this many times in all: two kernels starting at
#: once can be given the same free port (jupyter_client chooses ports, releases them, and the kernel binds them
#: later; jupyter/jupyter_client#154, nteract/papermill#511), which fails the start, never a cell
KERNEL_START_ATTEMPTS = 3


class _KernelStartFailed(Exception):
    def __init__(self, error: BaseException) -> None:
        self.error = error


def _execute_once(nb: Any, path: Path, given: dict[str, Any], timeout: int) -> Any:
    import copy

    import nbformat
    import papermill

    kernel_log = tempfile.TemporaryFile(mode="w+", encoding="utf-8")
    scratch = tempfile.TemporaryDirectory(prefix="dak-report-")
    partial = Path(scratch.name) / path.name  # papermill writes the notebook here when a cell fails
    try:
        executed = papermill.execute_notebook(
            copy.deepcopy(nb),
            str(partial),
            parameters=given,
            kernel_name=KERNEL_NAME,
            cwd=str(path.parent),
            progress_bar=False,
            request_save_on_cell_execute=False,
            execution_timeout=timeout,
            record_timing=False,
            kernel_manager_class=quiet_kernel_manager(kernel_log),
        )
    except Exception as exc:
        kernel_log.seek(0)
        tail = kernel_log.read().strip()[-2000:]
        if partial.exists():  # the cells run so far, the failing one with its traceback, marked by papermill
            exc.notebook = _stable_ids(nbformat.read(partial, as_version=4))
            raise
        if tail:  # a kernel that died; a failing cell shows its own traceback
            exc.add_note(f"kernel log:\n{tail}")
        if "Kernel died before replying to kernel_info" in str(exc) or "Address already in use" in tail:
            raise _KernelStartFailed(exc) from None
        raise
    finally:
        kernel_log.close()
        scratch.cleanup()
    return _stable_ids(executed)


def _stable_ids(nb: Any) -> Any:
    """Fixed ids for the cells papermill adds (it draws random ones) and no scratch path in the metadata.

    So that the HTML of a notebook is the same bytes from build to build.
    """
    seen: dict[str, int] = {}
    for cell in nb.cells:
        for tag in ("injected-parameters", "papermill-error-cell-tag"):
            if tag in cell.get("metadata", {}).get("tags", []):
                seen[tag] = seen.get(tag, 0) + 1
                cell.id = tag if seen[tag] == 1 else f"{tag}-{seen[tag]}"
    record = nb.metadata.get("papermill", {})
    for key in ("input_path", "output_path"):
        record.pop(key, None)
    return nb


def _declared_parameters(nb: Any) -> set[str]:
    """Names assigned in the notebook's cell tagged ``parameters``."""
    for cell in nb.cells:
        if "parameters" in cell.get("metadata", {}).get("tags", []):
            return set(re.findall(r"^([A-Za-z_]\w*)\s*=", cell.source, flags=re.M))
    return set()


TEMPLATES_DIR = Path(__file__).with_name("templates")
MATHJAX_DIR = "mathjax"
MATHJAX_CONFIG = "TeX-AMS-MML_HTMLorMML-full,Safe"


SUPPLEMENT_DIR = "supplement"
THUMBS_DIR = "thumbs"
MANIFEST = "SHA256SUMS"


def render_html(nb: Any, destination: Path, no_input: bool = False, mathjax_prefix: str = "") -> None:
    """Write an executed notebook as HTML that works offline.

    nbconvert's lab template, without require.js, with MathJax loaded from a local copy in
    ``<destination folder>/<mathjax_prefix>mathjax/`` (see :func:`install_mathjax`) instead of a CDN.
    With ``no_input`` the code cells and prompts are left out (nbconvert's ``--no-input``): the
    markdown, tables and figures remain.
    """
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(
        template_name="dak_lab",
        extra_template_basedirs=[str(TEMPLATES_DIR)],
        mathjax_url=f"{mathjax_prefix}{MATHJAX_DIR}/MathJax.js?config={MATHJAX_CONFIG}",
        exclude_input=no_input,
        exclude_input_prompt=no_input,
        exclude_output_prompt=no_input,
    )
    body, _ = exporter.from_notebook_node(nb)
    # links between notebooks (``02-regression.ipynb``) point to their HTML renderings in a report
    body = re.sub(r'href="(\d\d-[\w.-]+)\.ipynb(#[^"]*)?"', r'href="\1.html\2"', body)
    write_text(destination, body)


def install_mathjax(html_dir: Path) -> Path:
    """Copy MathJax 2.7 (from the ``jupyter_server_mathjax`` package) next to the HTML reports."""
    import jupyter_server_mathjax

    source = Path(jupyter_server_mathjax.__file__).parent / "static"
    target = html_dir / MATHJAX_DIR
    if not (target / "MathJax.js").exists():
        shutil.copytree(source, target, dirs_exist_ok=True)
    return target


def _title(nb: Any, fallback: str) -> str:
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    return fallback


def written_since(out_dir: Path, since: float) -> list[Path]:
    """The tables, figures and thumbnails in ``out_dir`` modified at or after ``since`` (seconds since the epoch), sorted."""
    out_dir = Path(out_dir)
    return sorted(
        p
        for folder in ("tables", "figures", f"html/{THUMBS_DIR}")
        for p in (out_dir / folder).rglob("*")
        if p.is_file() and not p.name.endswith(".tmp") and p.stat().st_mtime >= since
    )


def write_manifest(out_dir: Path, files: Iterable[Path]) -> Path:
    """Write ``out_dir/SHA256SUMS`` over ``files``, in ``sha256sum``'s format (``sha256sum -c`` checks it)."""
    out_dir = Path(out_dir)
    lines = [f"{hashlib.sha256(p.read_bytes()).hexdigest()}  {p.relative_to(out_dir).as_posix()}\n" for p in files]
    return write_text(out_dir / MANIFEST, "".join(lines))


@dataclass(frozen=True)
class Outcome:
    """One notebook of a build: its title, whether it has a key figure, the seconds it took, and its error if it failed."""

    path: Path
    title: str
    has_thumbnail: bool
    seconds: float
    error: str | None = None

    def line(self) -> str:
        """The build's line for this notebook: its name and time, and FAILED with the error when it failed."""
        status = f"  FAILED: {self.error.splitlines()[0]}" if self.error else ""
        return f"{self.path.name:28s} {self.seconds:6.1f} s{status}"


def _run_one(path: Path, params: dict[str, Any], html_dir: Path, keep: set[str] | None = None) -> Outcome:
    """Execute one notebook and write its two HTML renderings and its thumbnail.

    A notebook whose cell fails is rendered as far as it ran, with the failing cell and its
    traceback marked at the top (papermill's marker), so the report shows where it stopped.
    ``keep`` is passed to :func:`select_cells`.
    """
    from dak.gallery import key_figure, write_thumbnail

    start = time.perf_counter()
    error = None
    try:
        nb = execute_notebook(path, params)
    except Exception as exc:
        ename, evalue = getattr(exc, "ename", type(exc).__name__), getattr(exc, "evalue", str(exc))
        notes = "".join(f"\n{note}" for note in getattr(exc, "__notes__", []))
        error = f"{ename}: {evalue}{notes}".strip()
        nb = getattr(exc, "notebook", None)
        if nb is None:  # the kernel never ran a cell: there is nothing to render
            return Outcome(path, path.stem, False, time.perf_counter() - start, error)
    nb = select_cells(nb, keep)
    render_html(nb, html_dir / (path.stem + ".html"))
    render_html(nb, html_dir / SUPPLEMENT_DIR / (path.stem + ".html"), no_input=True, mathjax_prefix="../")
    png = key_figure(nb)
    if png is not None:
        write_thumbnail(png, html_dir / THUMBS_DIR / (path.stem + ".png"))
    return Outcome(path, _title(nb, path.stem), png is not None, time.perf_counter() - start, error)


#: a markdown cell tagged so reads the paper's finger (its numbers, its seven chambers): it is dropped from a report on other data
PAPER_TAG = "paper-reading"


def select_cells(nb: Any, keep: set[str] | None = None) -> Any:
    """Drop the markdown cells tagged :data:`PAPER_TAG` unless ``"paper"`` is in ``keep``.

    The readings that quote the paper's finger stay in a report on the paper's data and leave a
    report on anyone else's, where the cells that print that data's own numbers remain.
    """
    if keep is not None and "paper" in keep:
        return nb
    nb.cells = [
        c for c in nb.cells if not (c.cell_type == "markdown" and PAPER_TAG in c.get("metadata", {}).get("tags", []))
    ]
    return nb


def build(
    out_dir: Path = REPORTS_DIR,
    parameters: dict[str, Any] | None = None,
    notebooks: list[Path] | None = None,
    log: Callable[[str], None] = print,
    jobs: int = 1,
) -> list[Path]:
    """Execute every notebook and write ``out_dir/{tables,figures,html}``, ``index.html`` and ``SHA256SUMS``.

    A notebook that fails does not stop the others: every report is written, the failing one as far
    as it ran with its failing cell marked, the gallery names it, and then :class:`ReportError` is
    raised naming every failed notebook.

    Parameters
    ----------
    out_dir
        Report folder; the notebooks receive it as ``reports_dir``.
    parameters
        Further notebook parameters (``angles_path``, ``geometry_path``, ``validation_path``).
    log
        Called with one line per notebook: its name and the seconds it took (and FAILED with the error).
    jobs
        Notebooks executed at once, each in its own process and kernel.

    Returns
    -------
    list of Path
        The HTML files written, in pipeline order.

    Raises
    ------
    ReportError
        After everything is written, when a notebook failed.
    """
    from dak.io.inputs import load_inputs

    started = time.time() - 2.0  # file times come from a coarser clock than time.time(); none is 2 s behind
    params = dict(parameters or {})
    # every input checked before any folder is made or kernel started: bad input fails fast and leaves nothing
    inputs = load_inputs(params.get("angles_path"), params.get("geometry_path"), params.get("validation_path"))
    out_dir = Path(out_dir).resolve()
    dirs = output_dirs(out_dir)
    if out_dir != REPORTS_DIR.resolve():  # the default needs no injection, so no local path enters the HTML
        params["reports_dir"] = str(out_dir)
    keep = {"paper"} if inputs.is_paper_data else set()
    install_mathjax(dirs["html"])
    paths = notebook_paths() if notebooks is None else list(notebooks)
    outcomes: dict[Path, Outcome] = {}
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = {path: pool.submit(_run_one, path, params, dirs["html"], keep) for path in paths}
            try:
                for path, future in futures.items():  # pipeline order
                    outcomes[path] = future.result()
                    log(outcomes[path].line())
            except BaseException:
                pool.shutdown(cancel_futures=True)  # interrupted: notebooks not yet started are not started
                raise
    else:
        for path in paths:
            outcomes[path] = _run_one(path, params, dirs["html"], keep)
            log(outcomes[path].line())
    written = written_since(out_dir, started)  # not the tables a previous build left in the same folder
    title = None if inputs.is_paper_data else (inputs.geometry.name or Path(params.get("geometry_path", "")).stem)
    write_gallery(out_dir, [outcomes[p] for p in paths], written, title)
    write_manifest(out_dir, written)
    failed = [o for o in outcomes.values() if o.error]
    if failed:
        raise ReportError(out_dir, [(o.path.name, o.error) for o in failed], len(paths))
    return [dirs["html"] / (p.stem + ".html") for p in paths]


def write_gallery(
    out_dir: Path, reports: Iterable[Outcome], files: Iterable[Path], actuator: str | None = None
) -> Path:
    """Write ``out_dir/index.html`` from each notebook's :class:`Outcome`, reading only the tables in ``files``.

    ``actuator`` names the actuator of a report on other data than the paper's (its geometry's
    ``name``); ``None`` is the paper's reproduction.
    """
    from dak.gallery import Card, finding, table_reader, write_index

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
                finding=finding(stem, tables) if outcome.error is None else None,
                error=outcome.error.splitlines()[0] if outcome.error else None,
            )
        )
    destination = Path(out_dir) / "index.html"
    write_index(cards, destination, tables("claims"), actuator)
    return destination


def main(argv: list[str] | None = None) -> int:
    """``python -m dak.report [flags]``: the same program, flags and exit codes as ``dak report``."""
    from dak.cli import main as cli_main

    return cli_main(["report", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
