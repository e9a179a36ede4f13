"""The paper's own data files, recognised by their content (their checksums in ``data/SHA256SUMS``)."""

from __future__ import annotations

from dak.core._files import FileLike, file_sha256
from dak.io.config import ANGLES_CSV, CHECKSUMS, GEOMETRY_JSON, VALIDATION_CSV


def is_paper_file(path: FileLike, name: str) -> bool:
    """True if ``path`` holds exactly the paper's ``data/<name>``, by its checksum in ``data/SHA256SUMS``.

    The paper's files are recognised by content, wherever they are and whatever they are called.
    """
    listed = dict(reversed(line.split()) for line in CHECKSUMS.read_text().splitlines() if line.strip())
    try:
        return file_sha256(path) == listed[name]
    except OSError:
        return False


def is_paper_finger(angles_path: FileLike, geometry_path: FileLike) -> bool:
    """True when the angles and the geometry are the paper's Table 2 and finger."""
    return is_paper_file(angles_path, ANGLES_CSV.name) and is_paper_file(geometry_path, GEOMETRY_JSON.name)


def is_paper_markers(validation_path: FileLike | None) -> bool:
    """True when the markers are the paper's Tables 4-7."""
    return validation_path is not None and is_paper_file(validation_path, VALIDATION_CSV.name)


__all__ = ["is_paper_file", "is_paper_finger", "is_paper_markers"]
