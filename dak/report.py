"""Execute the notebook sequence in fresh kernels and render the report (``make report``).

Usage::

    python -m dak.report [--out DIR] [--angles CSV] [--geometry JSON] [--validation CSV]

Each notebook in ``notebooks/`` whose name starts with two digits is executed
top to bottom in a new ``python3`` kernel, with the values of a cell tagged
``parameters`` overridden (papermill's convention) so that the same notebooks
can run on other data or write to another folder. Tables and figures are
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


def inject_parameters(nb: Any, parameters: dict[str, Any]) -> Any:
    """Insert a cell tagged ``injected-parameters`` after the ``parameters`` cell.

    Raises
    ------
    ValueError
        If parameters are given but the notebook has no cell tagged ``parameters``.
    """
    import nbformat

    if not parameters:
        return nb
    index = next(
        (i for i, c in enumerate(nb.cells) if "parameters" in c.get("metadata", {}).get("tags", [])),
        None,
    )
    if index is None:
        raise ValueError("the notebook has no cell tagged 'parameters'")
    source = "# Injected parameters\n" + "".join(f"{k} = {v!r}\n" for k, v in parameters.items())
    cell = nbformat.v4.new_code_cell(source, metadata={"tags": ["injected-parameters"]})
    cell.id = "injected-parameters"
    nb.cells.insert(index + 1, cell)
    return nb


def execute_notebook(path: Path, parameters: dict[str, Any] | None = None, timeout: int = CELL_TIMEOUT_S) -> Any:
    """Execute one notebook in a fresh kernel, from its own folder; return the executed notebook."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    inject_parameters(nb, parameters or {})
    client = NotebookClient(
        nb,
        timeout=timeout,
        kernel_name=KERNEL_NAME,
        record_timing=False,
        resources={"metadata": {"path": str(path.parent)}},
    )
    # the kernel knows it runs headless (no live widgets; see dak.explorer.is_headless)
    client.execute(env={**os.environ, "DAK_HEADLESS": "1"})
    return nb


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
