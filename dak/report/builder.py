"""Building a report: every notebook executed (in a process pool), rendered, thumbnailed, indexed and checksummed."""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dak.core.exceptions import ReportError
from dak.io.config import NOTEBOOKS_DIR, REPORTS_DIR
from dak.io.outputs import SUPPLEMENT_DIR, THUMBS_DIR, make_report_dirs, write_text
from dak.report.html import install_mathjax, render_html, select_cells, title_of
from dak.report.kernels import execute_notebook
from dak.report.manifest import write_manifest, written_since

#: the executed notebooks, as rendered (the documentation shows them, not run again)
EXECUTED_DIR = "notebooks"


def write_executed(nb: Any, destination: Path) -> Path:
    """Write an executed notebook without papermill's clock readings, so that a rebuild writes the same bytes."""
    import copy

    import nbformat

    nb = copy.deepcopy(nb)
    for key in ("start_time", "end_time", "duration", "environment_variables"):
        nb.metadata.get("papermill", {}).pop(key, None)
    for cell in nb.cells:
        cell.metadata.pop("papermill", None)
        cell.metadata.pop("execution", None)
    destination.parent.mkdir(parents=True, exist_ok=True)
    return write_text(destination, nbformat.writes(nb) + "\n")


def notebook_paths(folder: Path = NOTEBOOKS_DIR) -> list[Path]:
    """The numbered notebooks (``NN-name.ipynb``) in pipeline order."""
    return sorted(p for p in folder.glob("[0-9][0-9]-*.ipynb"))


@dataclass(frozen=True)
class Outcome:
    """One notebook of a build: its title, whether it has a key figure, the seconds it took, and its error if it failed."""

    path: Path
    title: str
    has_thumbnail: bool
    seconds: float
    error: str | None = None
    finding: str | None = None  #: the finding the notebook declares (:func:`dak.gallery.declared_finding`)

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
    from dak.gallery import declared_finding, key_figure, write_thumbnail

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
    write_executed(nb, html_dir.parent / EXECUTED_DIR / path.name)
    render_html(nb, html_dir / (path.stem + ".html"))
    render_html(nb, html_dir / SUPPLEMENT_DIR / (path.stem + ".html"), no_input=True, mathjax_prefix="../")
    png = key_figure(nb)
    if png is not None:
        write_thumbnail(png, html_dir / THUMBS_DIR / (path.stem + ".png"))
    seconds = time.perf_counter() - start
    return Outcome(path, title_of(nb, path.stem), png is not None, seconds, error, declared_finding(nb))


def build_report(
    out_dir: Path,
    parameters: dict[str, Any] | None = None,
    notebooks: list[Path] | None = None,
    log: Callable[[str], None] = print,
    jobs: int = 1,
    paper: bool = True,
    actuator: str | None = None,
) -> list[Path]:
    """Execute every notebook and write ``out_dir/{tables,figures,html}``, ``index.html`` and ``SHA256SUMS``.

    The inputs are not checked here: :func:`dak.workflows.reporting.build` checks them, tells whether
    they are the paper's, and calls this. A notebook that fails does not stop the others: every report
    is written, the failing one as far as it ran with its failing cell marked, the gallery names it,
    and then :class:`ReportError` is raised naming every failed notebook.

    Parameters
    ----------
    out_dir
        Report folder; the notebooks receive it as ``reports_dir``.
    parameters
        Further notebook parameters (``angles_path``, ``geometry_path``, ``validation_path``).
    notebooks
        The notebooks to run, in order; every numbered notebook (:func:`notebook_paths`) by default.
    log
        Called with one line per notebook: its name and the seconds it took (and FAILED with the error).
    jobs
        Notebooks executed at once, each in its own process and kernel.
    paper
        Whether the data are the paper's: the cells tagged :data:`~dak.report.html.PAPER_TAG` stay.
    actuator
        The name the gallery gives a report on other data (``None``: the paper's reproduction).

    Returns
    -------
    list of Path
        The HTML files written, in pipeline order.

    Raises
    ------
    ReportError
        After everything is written, when a notebook failed.
    """
    from dak.gallery import write_gallery

    started = time.time() - 2.0  # file times come from a coarser clock than time.time(); none is 2 s behind
    params = dict(parameters or {})
    out_dir = Path(out_dir).resolve()
    dirs = make_report_dirs(out_dir)
    if out_dir != REPORTS_DIR.resolve():  # the default needs no injection, so no local path enters the HTML
        params["reports_dir"] = str(out_dir)
    keep = {"paper"} if paper else set()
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
    write_gallery(out_dir, [outcomes[p] for p in paths], written, None if paper else actuator)
    write_manifest(out_dir, written)
    failed = [o for o in outcomes.values() if o.error]
    if failed:
        raise ReportError(out_dir, [(o.path.name, o.error) for o in failed], len(paths))
    return [dirs["html"] / (p.stem + ".html") for p in paths]
