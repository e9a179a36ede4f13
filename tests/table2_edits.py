"""Helpers for the bad-input tests: Table 2's CSV as lines, edited one cell at a time."""

from __future__ import annotations

from pathlib import Path

from dak.io.config import ANGLES_CSV

TABLE2 = ANGLES_CSV.read_text().splitlines()


def replace_cell(row: int, col: int, value: str, lines: list[str] | None = None) -> list[str]:
    """Table 2's lines with the cell at file line ``row`` (header = 0), column ``col`` set to ``value``."""
    out = list(TABLE2 if lines is None else lines)
    cells = out[row].split(",")
    cells[col] = value
    out[row] = ",".join(cells)
    return out


def write_lines(folder: Path, lines: list[str], name: str) -> Path:
    """Write ``lines`` as a CSV file in ``folder`` (an empty list gives an empty file)."""
    path = folder / name
    path.write_text("\n".join(lines) + ("\n" if lines else ""))
    return path
