"""The file operations every layer shares (stdlib only): reading JSON, checksums, in-memory files, atomic writes."""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from dak.core.exceptions import DataError


@dataclass(frozen=True)
class NamedBytes:
    """A file held in memory, e.g. an upload to the web app: its name and its bytes.

    The loaders of :mod:`dak.io.inputs` take one wherever they take a path, and name it in their
    errors as they would name a file (``angles.csv, row 3 (line 4), column 'phi_deg': ...``), so
    that the app reports an upload with the line ``dak fit`` prints for the same file on disk.
    """

    name: str
    content: bytes

    def read_bytes(self) -> bytes:
        """The bytes, as :meth:`pathlib.Path.read_bytes`."""
        return self.content

    def read_text(self, encoding: str = "utf-8") -> str:
        """The text, as :meth:`pathlib.Path.read_text` (raises :class:`UnicodeDecodeError` likewise)."""
        return self.content.decode(encoding)

    def __str__(self) -> str:
        return self.name


NamedBytes.__module__ = "dak.core"  # its public home (as numpy's set_module does): documented and imported there


#: what a loader reads: a path on disk or a file in memory
FileLike = str | Path | NamedBytes


def as_file(path: FileLike) -> Path | NamedBytes:
    """A :class:`~pathlib.Path` for a path given as text, a :class:`NamedBytes` unchanged."""
    return path if isinstance(path, NamedBytes) else Path(path)


def file_name(file: FileLike) -> str:
    """A file's name, for a path given as text, a :class:`~pathlib.Path` or a :class:`NamedBytes`."""
    return file.name if isinstance(file, NamedBytes) else Path(file).name


def file_sha256(path: FileLike) -> str:
    """Hex SHA-256 of a file's bytes (a model file's record of its source data, the paper's files' checksums)."""
    return hashlib.sha256(as_file(path).read_bytes()).hexdigest()


def is_json_number(value: Any) -> bool:
    """True for a finite JSON number (``int`` or ``float``); ``True``/``False`` are not numbers here."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def read_json(path: Path | NamedBytes, what: str) -> Any:
    """Parse a JSON file (or :class:`NamedBytes`), turning a missing, empty or malformed file into one :class:`DataError`."""
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark, as Windows editors write, is not content
    except OSError as exc:
        raise DataError(f"cannot read {what} file ({exc.strerror or exc})", path) from None
    except UnicodeDecodeError as exc:
        raise DataError(f"not a UTF-8 text file ({exc.reason} at byte {exc.start})", path) from None
    if not text.strip():
        raise DataError(f"the {what} file is empty", path)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}", path) from None


def umask_mode(mode: int = 0o666) -> int:
    """The permission bits a plain ``open()`` (``mode`` 0o666) gives a new file under this process's umask."""
    mask = os.umask(0)
    os.umask(mask)
    return mode & ~mask


def writable_folder(path: str | Path) -> Path:
    """The folder ``path`` will be written into; :class:`DataError` naming it when it does not exist.

    Called by every writer before any work, so that ``-o /nonexistent/dir/m.json`` says what is wrong
    instead of naming an internal temporary file.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        what = "is not a folder" if folder.exists() else "does not exist"
        raise DataError(f"cannot write {path.name}: the folder {folder} {what}", path)
    return folder


@contextmanager
def atomic_write(path: str | Path, mode: str = "w") -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; rename it to ``path`` only when the block succeeds.

    A failure inside the block (or a crash) leaves no partial ``path`` and no temporary file.
    Text mode writes UTF-8 with Unix line endings. The file gets the mode a plain ``open()``
    would give it under the umask (0644 under umask 022), not the 0600 of a temporary file, so
    a report copied to a lab drive can be read by others.

    Examples
    --------
    >>> with atomic_write(target) as stream:  # doctest: +SKIP
    ...     stream.write(text)
    """
    path = Path(path)
    folder = writable_folder(path)
    handle, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(handle, umask_mode())
        text = "b" not in mode
        kwargs = {"encoding": "utf-8", "newline": ""} if text else {}
        with os.fdopen(handle, mode, **kwargs) as stream:
            yield stream
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary file name beside ``path``; rename it to ``path`` when the block succeeds.

    For writers that choose their format from the file name (matplotlib, Pillow) and so cannot
    write to the stream of :func:`atomic_write`. The temporary name keeps the suffix.
    """
    path = Path(path)
    writable_folder(path)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        yield tmp
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
