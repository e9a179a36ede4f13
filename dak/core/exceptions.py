"""Every exception and warning the package raises, in one module (as statsmodels' ``sm_exceptions``)."""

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
    """A bad command-line value (the command line exits with code 2, as for a :class:`DataError`)."""


class OpeningError(ValueError):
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
