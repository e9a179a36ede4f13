"""Execute the notebook sequence in fresh kernels and render the report (``make report``).

Usage::

    python -m dak.report [--out DIR] [--angles CSV] [--geometry JSON] [--validation CSV]

Each notebook in ``notebooks/`` whose name starts with two digits is executed
top to bottom by papermill in a new ``python3`` kernel, with the values of the
cell tagged ``parameters`` overridden, so that the same notebooks can run on
other data or write to another folder. Tables and figures are
written by the notebooks themselves; this module writes ``html/`` and
``index.html``.
"""

from __future__ import annotations

import argparse
import html
import os
import re
import shutil
import sys
from pathlib import Path
from typing import Any, Iterable

from dak.paths import NOTEBOOKS_DIR, REPORTS_DIR, output_dirs

KERNEL_NAME = "python3"
CELL_TIMEOUT_S = 600


def notebook_paths(folder: Path = NOTEBOOKS_DIR) -> list[Path]:
    """The numbered notebooks (``NN-name.ipynb``) in pipeline order."""
    return sorted(p for p in folder.glob("[0-9][0-9]-*.ipynb"))


def execute_notebook(path: Path, parameters: dict[str, Any] | None = None, timeout: int = CELL_TIMEOUT_S) -> Any:
    """Execute one notebook with papermill in a fresh ``python3`` kernel, from its own folder.

    ``parameters`` override the cell tagged ``parameters`` (papermill injects a cell after it);
    names the notebook does not declare are not injected. The kernel runs with
    ``DAK_HEADLESS=1`` (no live widgets; see :func:`dak.explorer.is_headless`).

    Returns
    -------
    nbformat.NotebookNode
        The executed notebook (nothing is written to disk).
    """
    import nbformat
    import papermill

    nb = nbformat.read(path, as_version=4)
    declared = _declared_parameters(nb)
    given = {k: v for k, v in (parameters or {}).items() if k in declared}
    previous = os.environ.get("DAK_HEADLESS")
    os.environ["DAK_HEADLESS"] = "1"  # inherited by the kernel papermill starts
    try:
        executed = papermill.execute_notebook(
            nb, None, parameters=given, kernel_name=KERNEL_NAME, cwd=str(path.parent), progress_bar=False,
            request_save_on_cell_execute=False, execution_timeout=timeout, record_timing=False,
        )
    finally:
        if previous is None:
            os.environ.pop("DAK_HEADLESS", None)
        else:
            os.environ["DAK_HEADLESS"] = previous
    for cell in executed.cells:  # papermill gives its injected cell a random id; the HTML must not change
        if "injected-parameters" in cell.get("metadata", {}).get("tags", []):
            cell.id = "injected-parameters"
    return executed


def _declared_parameters(nb: Any) -> set[str]:
    """Names assigned in the notebook's cell tagged ``parameters``."""
    for cell in nb.cells:
        if "parameters" in cell.get("metadata", {}).get("tags", []):
            return set(re.findall(r"^([A-Za-z_]\w*)\s*=", cell.source, flags=re.M))
    return set()


TEMPLATES_DIR = Path(__file__).with_name("templates")
MATHJAX_DIR = "mathjax"
MATHJAX_CONFIG = "TeX-AMS-MML_HTMLorMML-full,Safe"


def render_html(nb: Any, destination: Path) -> None:
    """Write an executed notebook as HTML that works offline.

    nbconvert's lab template, without require.js, with MathJax loaded from a local copy in
    ``<destination folder>/mathjax/`` (see :func:`install_mathjax`) instead of a CDN.
    """
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(
        template_name="dak_lab",
        extra_template_basedirs=[str(TEMPLATES_DIR)],
        mathjax_url=f"{MATHJAX_DIR}/MathJax.js?config={MATHJAX_CONFIG}",
    )
    body, _ = exporter.from_notebook_node(nb)
    # links between notebooks (``02-regression.ipynb``) point to their HTML renderings in a report
    body = re.sub(r'href="(\d\d-[\w.-]+)\.ipynb(#[^"]*)?"', r'href="\1.html\2"', body)
    _write_text(destination, body)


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


def write_index(entries: Iterable[tuple[str, str]], destination: Path) -> None:
    """Write ``index.html`` linking each rendered notebook, in order."""
    items = "\n".join(f'    <li><a href="{html.escape(href)}">{html.escape(title)}</a></li>' for href, title in entries)
    page = f"""<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>dak: reproduction report</title><link rel="icon" href="data:,">
<style>body{{font-family:sans-serif;max-width:44em;margin:2em auto;line-height:1.5}}</style></head>
<body>
  <h1>dak: reproduction of the DAK model (Actuators 2022, 11(2), 58)</h1>
  <p>Each report below is a notebook of <code>notebooks/</code>, executed top to bottom in a fresh kernel.
  Tables are in <a href="tables/">tables/</a>.</p>
  <ol>
{items}
  </ol>
</body>
</html>
"""
    _write_text(destination, page)


def _write_text(destination: Path, text: str) -> None:
    destination.parent.mkdir(parents=True, exist_ok=True)
    tmp = destination.with_name(destination.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(destination)


def build(
    out_dir: Path = REPORTS_DIR,
    parameters: dict[str, Any] | None = None,
    notebooks: list[Path] | None = None,
    log=print,
) -> list[Path]:
    """Execute every notebook and write ``out_dir/{tables,figures,html}`` and ``out_dir/index.html``.

    Parameters
    ----------
    out_dir
        Report folder; the notebooks receive it as ``reports_dir``.
    parameters
        Further notebook parameters (``angles_path``, ``geometry_path``, ``validation_path``).

    Returns
    -------
    list of Path
        The HTML files written.
    """
    out_dir = Path(out_dir).resolve()
    dirs = output_dirs(out_dir)
    params = dict(parameters or {})
    if out_dir != REPORTS_DIR.resolve():  # the default needs no injection, so no local path enters the HTML
        params["reports_dir"] = str(out_dir)
    install_mathjax(dirs["html"])
    written, entries = [], []
    for path in notebooks if notebooks is not None else notebook_paths():
        log(f"executing {path.name} ...")
        try:
            nb = execute_notebook(path, params)
        except Exception as exc:
            ename, evalue = getattr(exc, "ename", type(exc).__name__), getattr(exc, "evalue", str(exc))
            raise RuntimeError(f"{path.name} failed: {ename}: {evalue}") from None
        target = dirs["html"] / (path.stem + ".html")
        render_html(nb, target)
        written.append(target)
        entries.append((f"html/{target.name}", _title(nb, path.stem)))
    write_index(entries, out_dir / "index.html")
    log(f"wrote {out_dir / 'index.html'}")
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m dak.report", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=REPORTS_DIR, help="report folder (default: reports/)")
    parser.add_argument("--angles", type=Path, help="angle CSV (default: the paper's Table 2)")
    parser.add_argument("--geometry", type=Path, help="geometry JSON (default: the paper's finger)")
    parser.add_argument("--validation", type=Path, help="marker CSV (default: Tables 4-7)")
    args = parser.parse_args(argv)
    params = {}
    for key, value in (("angles_path", args.angles), ("geometry_path", args.geometry), ("validation_path", args.validation)):
        if value is not None:
            params[key] = str(value.resolve())
    try:
        build(args.out, params)
    except Exception as exc:  # noqa: BLE001 - one clear line, no traceback
        print(f"dak report: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
