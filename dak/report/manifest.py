"""The checksum manifest of a report (``SHA256SUMS``): which files a build wrote, and their SHA-256."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from dak.core._files import file_sha256
from dak.io.outputs import THUMBS_DIR, write_text

MANIFEST = "SHA256SUMS"


def written_since(out_dir: Path, since: float) -> list[Path]:
    """The tables, figures and thumbnails in ``out_dir`` modified at or after ``since`` (seconds since the epoch), sorted."""
    out_dir = Path(out_dir)
    return sorted(
        p
        for folder in ("tables", "figures", f"html/{THUMBS_DIR}")
        for p in (out_dir / folder).rglob("*")
        if p.is_file() and not p.name.endswith(".tmp") and p.stat().st_mtime >= since
    )


def write_manifest(out_dir: Path, files: Iterable[Path]) -> Path:
    """Write ``out_dir/SHA256SUMS`` over ``files``, in ``sha256sum``'s format (``sha256sum -c`` checks it)."""
    out_dir = Path(out_dir)
    lines = [f"{file_sha256(p)}  {p.relative_to(out_dir).as_posix()}\n" for p in files]
    return write_text(out_dir / MANIFEST, "".join(lines))
