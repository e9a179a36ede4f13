"""The committed record of the paper's build (``reports/record/``), and a check of any build against it.

A build's ``SHA256SUMS`` says whether two builds on one machine wrote the same bytes, and they do. Across
machines bytes are the wrong test: OpenBLAS picks its kernels by CPU and numpy its SIMD paths, so the last digits
of a result, and a pixel of antialiasing here and there, differ. The record holds instead what a result means:

- ``tables/``: every table of the build, as written (each quantity at its precision, :mod:`dak.io.precision`),
  compared numerically within the tolerance of its kind (:data:`TOLERANCES`), text and integers exactly;
- ``figures/``: every PNG figure at a third of its 300 dpi, and the GIF as it is, compared by image difference
  (:func:`matplotlib.testing.compare.calculate_rms`, at most :data:`RMS_TOLERANCE` grey levels); a PDF is the same
  figure as its PNG, so it is checked by name here, and by bytes between two builds on one machine;
- ``thumbs/``: the gallery's thumbnails, compared like the figures;
- ``FILES``: the name of every table, figure and thumbnail the build wrote, so that a file gone or new is a
  difference too.

``python -m dak.report.record check [DIR]`` checks a build (``reports/`` by default) and exits 1 with one line per
difference; ``python -m dak.report.record write [DIR]`` (``make record``) records a build after a deliberate
change of results, to be committed with the change named.
"""

from __future__ import annotations

import fnmatch
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dak.io.config import REPORTS_DIR
from dak.io.outputs import THUMBS_DIR
from dak.io.precision import unit_suffix

#: where the paper's build is recorded
RECORD_DIR: Path = REPORTS_DIR / "record"
#: a figure is recorded at 1/FIGURE_REDUCTION of its size (300 dpi to 100 dpi: 1.1 MB for every figure)
FIGURE_REDUCTION = 3
#: the largest RMS difference (grey levels of 255) between a figure and its record. Two CPUs differ by at most
#: 0.03 (a few antialiased pixels); a curve moved by a pixel, or a changed label, differs by several times this
RMS_TOLERANCE = 0.25


@dataclass(frozen=True)
class Tolerance:
    """``|built - recorded| <= atol + rtol * |recorded|``, with ``atol`` by the unit ending a column's name."""

    rtol: float
    atol: dict[str, float]
    reason: str
    atol_other: float = field(default=0.0)

    def atol_for(self, column: str) -> float:
        """The absolute tolerance of a column, by the unit ending its name (:func:`dak.io.precision.unit_suffix`)."""
        return self.atol.get(unit_suffix(column), self.atol_other)


#: linear algebra and closed forms: two CPUs were seen to differ by at most 1e-13 mm and 1e-7 relative
#: (a Monte Carlo band's bound), so this is a hundred times that, and a thousand times below any claim
COMPUTED = Tolerance(
    rtol=1e-6,
    atol={"_mm": 1e-6, "_deg": 1e-6, "_rad": 1e-8, "_bar": 1e-8, "_kpa": 1e-6, "_psi": 1e-6, "_px": 1e-4, "_s": 1e-6},
    atol_other=1e-9,
    reason="closed forms and linear algebra (least squares, the Eq. 6/7 chain)",
)
#: measured from pixels, or found by an iterative optimiser: a CPU's last digit moves an edge sample or an
#: optimiser's path. Two CPUs were seen to differ by up to 3e-6 mm, 1e-6 deg and 1e-4 relative (a mixed model's
#: likelihood-ratio statistic); these are thirty times that, and still far below the 0.05 mm and 0.3 deg budgets
MEASURED = Tolerance(
    rtol=3e-3,
    atol={"_mm": 1e-4, "_deg": 1e-4, "_rad": 2e-6, "_bar": 1e-6, "_kpa": 1e-4, "_psi": 1e-4, "_px": 1e-2, "_s": 1e-6},
    atol_other=1e-6,
    reason="measured from pixels (notebooks 09-11) or fitted by an iterative optimiser (mixed models, 05's error term)",
)
#: which tables are of which kind (shell patterns on the table's name); the rest are :data:`COMPUTED`
TOLERANCES: dict[str, Tolerance] = {
    "image_*": MEASURED,
    "photo_*": MEASURED,
    "sweep_*": MEASURED,
    "hysteresis*": MEASURED,
    "shape_coverage": MEASURED,
}


def tolerance_for(table: str) -> Tolerance:
    """The tolerance of the table named ``table`` (without ``.csv``)."""
    for pattern, tolerance in TOLERANCES.items():
        if fnmatch.fnmatchcase(table, pattern):
            return tolerance
    return COMPUTED


def recorded_names(build_dir: str | Path) -> list[str]:
    """Every table, figure and thumbnail of a build, as paths relative to it (what ``FILES`` lists)."""
    build_dir = Path(build_dir)
    return sorted(
        p.relative_to(build_dir).as_posix()
        for folder in ("tables", "figures", f"html/{THUMBS_DIR}")
        for p in (build_dir / folder).rglob("*")
        if p.is_file() and not p.name.endswith(".tmp")
    )


def _record_path(record_dir: Path, name: str) -> Path | None:
    """Where the record keeps the build's file ``name``; ``None`` for a PDF (checked through its PNG)."""
    if name.endswith(".pdf"):
        return None
    if name.startswith(f"html/{THUMBS_DIR}/"):
        return record_dir / "thumbs" / name.split("/")[-1]
    return record_dir / name


def _reduced(path: Path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as image:
        return np.asarray(image.convert("RGB").reduce(FIGURE_REDUCTION))


def _frames(path: Path) -> list[np.ndarray]:
    from PIL import Image, ImageSequence

    with Image.open(path) as image:
        return [np.asarray(frame.convert("RGB")) for frame in ImageSequence.Iterator(image)]


def image_rms(built: np.ndarray, recorded: np.ndarray) -> float:
    """The RMS difference (grey levels) of two pictures of one size (matplotlib's ``calculate_rms``)."""
    from matplotlib.testing.compare import calculate_rms

    return float(calculate_rms(recorded.astype(float), built.astype(float)))


def table_differences(built, recorded, name: str, tolerance: Tolerance | None = None) -> list[str]:
    """Lines naming each column of table ``name`` whose values differ beyond ``tolerance``, with the first row."""
    tolerance = tolerance or tolerance_for(name)
    where = f"tables/{name}.csv"
    if list(built.columns) != list(recorded.columns):
        return [f"{where}: columns {list(built.columns)}, recorded {list(recorded.columns)}"]
    if len(built) != len(recorded):
        return [f"{where}: {len(built)} rows, recorded {len(recorded)}"]
    out = []
    for column in built.columns:
        a, b = built[column], recorded[column]
        numeric = a.dtype.kind in "fiub" and b.dtype.kind in "fiub"
        if numeric and "f" in (a.dtype.kind + b.dtype.kind):
            x, y = a.to_numpy(dtype=float), b.to_numpy(dtype=float)
            allowed = tolerance.atol_for(str(column)) + tolerance.rtol * np.abs(y)
            with np.errstate(invalid="ignore"):
                bad = (np.isnan(x) != np.isnan(y)) | (np.abs(x - y) > allowed)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                out.append(
                    f"{where} row {i + 1} column {column}: {x[i]:.12g}, recorded {y[i]:.12g} "
                    f"(tolerance {allowed[i]:.3g}; {int(bad.sum())} rows differ)"
                )
        else:
            bad = (~((a.astype(str) == b.astype(str)) | (a.isna() & b.isna()))).to_numpy()
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                out.append(f"{where} row {i + 1} column {column}: {a.iloc[i]!r}, recorded {b.iloc[i]!r}")
    return out


def file_difference(built_dir: Path, record_dir: Path, name: str) -> list[str]:
    """The differences between the build's file ``name`` and its record (none for a PDF)."""
    import pandas as pd

    recorded = _record_path(record_dir, name)
    if recorded is None:
        return []
    if not recorded.exists():
        return [f"{name}: not in the record ({recorded})"]
    built = built_dir / name
    if name.endswith(".csv"):
        return table_differences(pd.read_csv(built), pd.read_csv(recorded), Path(name).stem)
    if name.endswith(".gif"):
        a, b = _frames(built), _frames(recorded)
        if len(a) != len(b) or any(x.shape != y.shape for x, y in zip(a, b)):
            return [f"{name}: {len(a)} frames, recorded {len(b)} (or another size)"]
        worst = max(image_rms(x, y) for x, y in zip(a, b))
    else:
        a = _reduced(built) if not name.startswith("html/") else _frames(built)[0]
        b = _frames(recorded)[0]
        if a.shape != b.shape:
            return [f"{name}: {a.shape[1]} x {a.shape[0]} px, recorded {b.shape[1]} x {b.shape[0]} px"]
        worst = image_rms(a, b)
    if worst > RMS_TOLERANCE:
        return [f"{name}: differs from its record by RMS {worst:.3f} grey levels (tolerance {RMS_TOLERANCE})"]
    return []


def check_record(build_dir: str | Path, record_dir: str | Path = RECORD_DIR) -> list[str]:
    """Every difference between a build and the record, one line each; empty when the build is the record's.

    Tables within :data:`TOLERANCES`, figures and thumbnails within :data:`RMS_TOLERANCE`, and the set of files.
    """
    build_dir, record_dir = Path(build_dir), Path(record_dir)
    files = record_dir / "FILES"
    if not files.exists():
        return [f"{record_dir}: no record here (FILES is missing)"]
    listed = files.read_text().split()
    built = recorded_names(build_dir)
    out = [f"{name}: recorded, but the build did not write it" for name in sorted(set(listed) - set(built))]
    out += [f"{name}: written, but not in the record" for name in sorted(set(built) - set(listed))]
    for name in sorted(set(built) & set(listed)):
        out += file_difference(build_dir, record_dir, name)
    return out


def write_record(build_dir: str | Path, record_dir: str | Path = RECORD_DIR) -> list[Path]:
    """Record a build: its tables as written, its figures reduced, its thumbnails, and ``FILES``; the paths written.

    The old record is replaced whole, so a table or figure the build no longer writes leaves it.
    """
    import shutil

    from PIL import Image

    from dak.io.outputs import write_text

    build_dir, record_dir = Path(build_dir), Path(record_dir)
    names = recorded_names(build_dir)
    if not names:
        raise FileNotFoundError(f"{build_dir} holds no build (no tables, figures or thumbnails)")
    for folder in ("tables", "figures", "thumbs"):
        shutil.rmtree(record_dir / folder, ignore_errors=True)
    written = []
    for name in names:
        target = _record_path(record_dir, name)
        if target is None:
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        source = build_dir / name
        if name.startswith("figures/") and name.endswith(".png"):
            Image.fromarray(_reduced(source)).save(target, "PNG", optimize=True)
        else:
            shutil.copyfile(source, target)
        written.append(target)
    written.append(write_text(record_dir / "FILES", "".join(f"{name}\n" for name in names)))
    return written


def main(argv: list[str] | None = None) -> int:
    """``python -m dak.report.record check|write [DIR]``: check a build against the record, or record it."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m dak.report.record", description=__doc__.split("\n\n")[0])
    parser.add_argument("action", choices=["check", "write"])
    parser.add_argument("build", nargs="?", default=str(REPORTS_DIR), help="a build's folder (default: reports/)")
    args = parser.parse_args(argv)
    if args.action == "write":
        written = write_record(args.build, RECORD_DIR)
        print(f"recorded {args.build} in {RECORD_DIR} ({len(written)} files); commit it, naming what changed")
        return 0
    differences = check_record(args.build, RECORD_DIR)
    for line in differences:
        print(line, file=sys.stderr)
    if differences:
        print(f"{len(differences)} difference(s) from the record {RECORD_DIR}", file=sys.stderr)
        return 1
    print(f"{args.build}: every table and figure is the record's, within its tolerance")
    return 0


if __name__ == "__main__":
    sys.exit(main())
