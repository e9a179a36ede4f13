"""Every exception and warning the package raises, in one module (as statsmodels' ``sm_exceptions``).

The policy, the same in every module:

- :class:`DataError` is for the content of data: a file's (naming the file, and the row and column where
  they apply), or a data table's passed in memory (a table of angles with too few rows, say).
- :class:`UsageError` is for an argument: a keyword of a Python call (``pressure_bar`` that is NaN or
  outside the calibrated range without ``extrapolate``, an unknown ``kind``, a negative
  ``pad_thickness_mm``), or an option of the command line, which the workflows word with the option's
  name (``--pad-thickness-mm``) and the library with the keyword's.
- :class:`OpeningError` is the one argument error of its own kind: an opening the gripper cannot reach.
- ``TypeError`` is for an argument of the wrong type (a number where a geometry goes).

Both :class:`DataError` and :class:`UsageError` are ``ValueError`` subclasses, so that plain Python
handling (``except ValueError``) still works; no module of dak raises a bare ``ValueError`` (a test
checks the source). The command line exits with 2 for either, printing one line and no traceback.
"""

from __future__ import annotations

from pathlib import Path


class DataError(ValueError):
    """Malformed input: names the file and, where they apply, the row and the column.

    Parameters
    ----------
    message
        What is wrong, in one line.
    path
        The file the bad value came from (``None`` for in-memory data).
    row
        1-based data row (the header is not counted); the file line is ``row + 1``.
    column
        Column name.
    """

    def __init__(
        self,
        message: str,
        path: str | Path | None = None,
        row: int | None = None,
        column: str | None = None,
    ) -> None:
        self.path = None if path is None else str(path)
        self.row = row
        self.column = column
        self.reason = message
        where = []
        if self.path is not None:
            where.append(self.path)
        if row is not None:
            where.append(f"row {row} (line {row + 1})")
        if column is not None:
            where.append(f"column '{column}'")
        prefix = ", ".join(where)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class UsageError(ValueError):
    """A bad argument: a Python keyword's value, or a command-line option's (the command line exits with code 2)."""


class OpeningError(UsageError):
    """A target opening that the gripper cannot reach in its calibrated pressure range."""


class ReportError(RuntimeError):
    """Notebooks of a report failed; every report, the failed ones as far as they ran, was written first.

    Attributes
    ----------
    out_dir
        The report folder.
    failures
        ``(notebook file name, error)`` of each failed notebook, in pipeline order.
    n_notebooks
        How many notebooks the build ran.
    """

    def __init__(self, out_dir: str | Path, failures: list[tuple[str, str]], n_notebooks: int) -> None:
        self.out_dir = Path(out_dir)
        self.failures = failures
        self.n_notebooks = n_notebooks
        name, error = failures[0]
        more = f" (and {len(failures) - 1} more)" if len(failures) > 1 else ""
        page = self.out_dir / "html" / name.replace(".ipynb", ".html")
        super().__init__(
            f"{name} failed{more}: {error.splitlines()[0]}; {page} shows the cell that failed, and the other "
            f"{n_notebooks - len(failures)} reports are in {self.out_dir}"
        )


class ExtrapolationWarning(UserWarning):
    """A pressure lies outside the range the model was fitted on."""
