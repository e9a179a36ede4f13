"""What every page that takes files shares: an upload's name and bytes, and the failure a bad one causes."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dak.core.exceptions import DataError, UsageError

#: the look of a download link (the app's pages offer each output as one)
BUTTON_STYLE = (
    "display:inline-block;padding:0.3em 0.9em;margin:0.3em 0;border-radius:3px;"
    "background:#1976d2;color:white;text-decoration:none;font-weight:bold"
)


def upload_files(upload: Any) -> list[tuple[str, bytes]]:
    """Every file of a FileUpload as (file name, bytes), in the order chosen; none when nothing was uploaded."""
    return [(Path(str(item["name"])).name or "upload", bytes(item["content"])) for item in upload.value or ()]


def _upload_content(upload: Any) -> tuple[str, bytes] | None:
    """The (file name, bytes) of a FileUpload's one file, or None when nothing was uploaded."""
    files = upload_files(upload)
    return files[0] if files else None


class UploadError(Exception):
    """A bad upload or value on a page: the command whose line the command line would print for it, the error, and
    that line (``line``), with each file named as it was uploaded. One class for every page."""

    def __init__(self, command: str, error: DataError | UsageError) -> None:
        from dak.workflows import error_line

        self.command, self.error = command, error
        self.line = error_line(command, named_as_uploaded(error) if isinstance(error, DataError) else error)
        super().__init__(self.line)


def named_as_uploaded(exc: DataError) -> DataError:
    """The same error naming the file by its uploaded name (not the temporary folder it was written to)."""
    if exc.path is None:
        return exc
    return DataError(exc.reason, Path(exc.path).name, exc.row, exc.column)


def upload_button(accept: str, description: str, name: str, multiple: bool = False) -> Any:
    """A FileUpload button with the CSS class ``dak-upload-<name>`` (the browser tests find it by that)."""
    import ipywidgets as w

    button = w.FileUpload(accept=accept, multiple=multiple, description=description, layout=w.Layout(width="auto"))
    return button.add_class(f"dak-upload-{name}")
