"""The handout: the exercise notebooks without their solutions, and ``python -m dak.teaching handout DIR``."""

from __future__ import annotations

import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from dak.teaching.checks import SOLUTIONS_DIR

# --- the handout ------------------------------------------------------------------------------------------

SOLUTION_BLOCK = re.compile(r"^([ \t]*)# BEGIN SOLUTION\n.*?^[ \t]*# END SOLUTION\n?", re.S | re.M)
EXERCISE_PLACEHOLDER = "...  # your code here"


def exercise_source(source: str) -> str:
    """A solution cell's code with each ``# BEGIN SOLUTION`` .. ``# END SOLUTION`` block cut (nbgrader's markers).

    The block's lines ``# ANSWER: name = ...`` are what the student sees instead (``name = ...``);
    a block without one becomes ``...  # your code here``.
    """

    def cut(match: re.Match) -> str:
        indent, block = match.group(1), match.group(0)
        shown = re.findall(r"^[ \t]*# ANSWER: (.*)$", block, re.M) or [EXERCISE_PLACEHOLDER]
        return "".join(f"{indent}{line}\n" for line in shown)

    return SOLUTION_BLOCK.sub(cut, source)


def exercise_notebook(solution: Any) -> Any:
    """The exercise a solution notebook gives: solution blocks cut, outputs cleared, ``solution``-tagged markdown dropped."""
    import copy

    nb = copy.deepcopy(solution)
    cells = []
    for cell in nb.cells:
        tags = cell.get("metadata", {}).get("tags", [])
        if "solution" in tags:
            continue
        if cell.cell_type == "code":
            cell.source = exercise_source(cell.source)
            cell.outputs, cell.execution_count = [], None
        cells.append(cell)
    nb.cells = cells
    return nb


def write_handout(destination: str | Path, solutions: Path = SOLUTIONS_DIR) -> list[Path]:
    """Write the exercise notebooks (no solutions) into ``destination``; returns the files written."""
    import nbformat

    from dak.core._files import atomic_write

    destination = Path(destination)
    destination.mkdir(parents=True, exist_ok=True)
    written = []
    for path in sorted(Path(solutions).glob("*.ipynb")):
        nb = exercise_notebook(nbformat.read(path, as_version=4))
        target = destination / path.name
        with atomic_write(target) as stream:
            stream.write(nbformat.writes(nb) + "\n")
        written.append(target)
    return written


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m dak.teaching handout DIR``: write the exercises without their solutions into DIR."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m dak.teaching", description=main.__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    handout = sub.add_parser("handout", help="write the exercise notebooks, without solutions, into DIR")
    handout.add_argument("destination", type=Path, metavar="DIR")
    args = parser.parse_args(argv)
    from dak.io.config import missing_checkout

    if missing := missing_checkout("python -m dak.teaching handout"):
        print(f"python -m dak.teaching: error: {missing}", file=sys.stderr)
        return 2
    for path in write_handout(args.destination):
        print(path)
    return 0
