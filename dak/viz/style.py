"""The one module that owns the look of every figure, and the one ``savefig``.

Figure widths come from the journal column (MDPI *Actuators*: 8.5 cm single column,
17.4 cm full width), text is caption-sized (8 pt), fonts are embedded as TrueType,
and the palette is Okabe-Ito (colour-blind safe). Output is byte-for-byte
reproducible: no creation dates in PDF or PNG, a fixed SVG hash salt.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Ellipse
from scipy import stats

from dak.core._files import atomic_path
from dak.io.outputs import make_report_dirs
from dak.io.units import UNIT_NAMES, bar_per_unit, from_bar

STYLE_FILE = Path(__file__).with_name("dak.mplstyle")
COLUMN_WIDTH_IN = 8.5 / 2.54
FULL_WIDTH_IN = 17.4 / 2.54
FORMATS = ("pdf", "png")
#: viridis without its palest yellow end, so every pressure stays visible on white
PRESSURE_CMAP = mpl.colors.ListedColormap(mpl.colormaps["viridis"](np.linspace(0.0, 0.88, 256)), name="dak_pressure")

#: metadata that would otherwise carry dates or versions into the files
_METADATA = {
    "pdf": {"CreationDate": None, "ModDate": None, "Producer": None},
    "png": {"Software": None},
    "svg": {"Date": None},
}


def use_style() -> None:
    """Apply the project's matplotlib style (``dak/dak.mplstyle``)."""
    mpl.rcdefaults()
    plt.style.use(STYLE_FILE)


def figure(width: str | float = "column", aspect: float = 0.75, **kwargs):
    """A new figure sized for the journal: ``width`` is ``"column"``, ``"full"`` or inches.

    Returns ``(fig, axes)`` as :func:`matplotlib.pyplot.subplots` does.
    """
    w = {"column": COLUMN_WIDTH_IN, "full": FULL_WIDTH_IN}.get(width, width)  # type: ignore[arg-type]
    return plt.subplots(figsize=(float(w), float(w) * aspect), **kwargs)


def savefig(fig, name: str, reports_dir: str | Path | None = None, formats: Iterable[str] = FORMATS) -> list[Path]:
    """Write ``fig`` to ``<reports_dir>/figures/<name>.<fmt>`` (vector PDF and 300-dpi PNG by default).

    Each file is written to a temporary name and renamed, so a failed save leaves nothing.

    Returns
    -------
    list of Path
        The files written.
    """
    folder = make_report_dirs(reports_dir)["figures"]
    written = []
    for fmt in formats:
        target = folder / f"{name}.{fmt}"
        with atomic_path(target) as tmp:
            fig.savefig(tmp, format=fmt, metadata=_METADATA.get(fmt))
            if fmt == "png" and _same_picture(Path(tmp), target):
                Path(tmp).write_bytes(target.read_bytes())  # the CPU's last digits only: the bytes already there
        written.append(target)
    return written


#: a PNG that differs from the one already at its path by less than this RMS (grey levels of 255) is the same
#: picture: another CPU's antialiasing of a few pixels (0.03 at most between two CPUs, ``dak.report.record``)
SAME_PICTURE_RMS = 0.05


def _same_picture(new: Path, old: Path) -> bool:
    """Whether the PNG ``new`` shows what ``old`` (if it exists) shows, to :data:`SAME_PICTURE_RMS`. A committed
    figure rewritten by another CPU then keeps its bytes, and a fresh clone's ``make report`` leaves ``git status``
    clean; a figure that changed is written."""
    if not old.exists():
        return False
    if new.read_bytes() == old.read_bytes():
        return True
    from matplotlib.image import imread
    from matplotlib.testing.compare import calculate_rms

    a, b = imread(new), imread(old)
    if a.shape != b.shape:
        return False
    return float(calculate_rms(255.0 * a, 255.0 * b)) < SAME_PICTURE_RMS


def new_axes(ax=None, width: str | float = "column", aspect: float = 0.75):
    """``(fig, ax)``: the given axes and their figure, or a new journal-sized figure (the ``ax=None`` convention)."""
    if ax is not None:
        return ax.figure, ax
    return figure(width, aspect=aspect)


def pressure_colors(pressure_bar, vmin: float | None = None, vmax: float | None = None):
    """Colours of the pressure colour map, and the ``ScalarMappable`` for a colour bar.

    The colour scale spans ``vmin``-``vmax`` (a model's calibrated range, say); by default the
    pressures given.
    """
    p = np.asarray(pressure_bar, dtype=float)
    vmin = float(p.min()) if vmin is None else vmin
    vmax = float(p.max()) if vmax is None else vmax
    norm = mpl.colors.Normalize(vmin=vmin, vmax=vmax)
    mappable = mpl.cm.ScalarMappable(norm=norm, cmap=PRESSURE_CMAP)
    return mappable.to_rgba(np.asarray(pressure_bar, dtype=float)), mappable


#: the unit every figure shows pressures in (the data's own: :func:`set_pressure_unit`); values stay in bar
_SHOWN = {"unit": "bar"}


def set_pressure_unit(unit: str) -> None:
    """Show pressures in ``unit`` (``"bar"``, ``"kPa"`` or ``"psi"``, any case) in every figure drawn after this.

    :func:`dak.notebook.setup` sets the unit the angles came in. The data and the models stay in bar: only the
    labels, the tick values (chosen as round numbers in the unit) and the pressures written in titles and legends
    change.

    Raises
    ------
    UsageError
        For another unit.
    """
    bar_per_unit(unit)  # the unit is checked
    _SHOWN["unit"] = str(unit).lower()


def pressure_unit() -> str:
    """The unit figures show pressures in, as written in a sentence (``"kPa"``)."""
    return UNIT_NAMES[_SHOWN["unit"]]


def _per_bar() -> float:
    return 1 / bar_per_unit(_SHOWN["unit"])


def pressure_value(pressure_bar: float) -> float:
    """A pressure in bar in the shown unit (rounded to 10 significant digits, so that 30 kPa is not 30.000000000004)."""
    return from_bar(pressure_bar, _SHOWN["unit"])


def pressure_text(pressure_bar: float, spec: str = "g") -> str:
    """A pressure in bar as a figure writes it, in the shown unit: ``"0.3 bar"``, ``"30 kPa"``, ``"4.35113 psi"``."""
    return f"{pressure_value(pressure_bar):{spec}} {pressure_unit()}"


def pressure_readout(pressure_bar: float) -> str:
    """A pressure in bar as a read-out writes it, in the shown unit, to the resolution of a hundredth of a bar:
    ``"0.30 bar"``, ``"30 kPa"``, ``"4.4 psi"``, ``"300 mbar"``."""
    decimals = max(0, 2 - round(math.log10(_per_bar())))
    return pressure_text(pressure_bar, f".{decimals}f")


def pressure_axis(axis, label: str = "pressure $P$") -> None:
    """Label a pressure axis (an ``ax.xaxis``, a colour bar's ``cbar.ax.yaxis``) whose data are in bar, in the shown
    unit: ``label (unit)``, with ticks at round values of that unit."""
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    factor = _per_bar()
    axis.set_label_text(f"{label} ({pressure_unit()})")
    if factor == 1.0:
        return
    nice = MaxNLocator(nbins="auto", steps=[1, 2, 2.5, 5, 10])

    class _InUnit(MaxNLocator):
        def tick_values(self, vmin, vmax):
            return np.asarray(nice.tick_values(vmin * factor, vmax * factor)) / factor

    axis.set_major_locator(_InUnit())
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v * factor:.6g}"))


def label_shape_axes(ax, adjustable: str = "datalim") -> None:
    """x/y labels in mm and an equal aspect ratio, for every plot of a shape."""
    ax.set_xlabel("$x$ (mm)")
    ax.set_ylabel("$y$ (mm)")
    ax.set_aspect("equal", adjustable=adjustable)


def covariance_ellipse(mean, cov, confidence: float = 0.95, min_size_mm: float = 0.05, **kwargs) -> Ellipse:
    """The ``confidence`` region of a 2-D normal as an ellipse patch: ``(x - m)^T C^-1 (x - m) <= chi2_2(confidence)``.

    A degenerate (rank-one) covariance is drawn as a thin ellipse ``min_size_mm`` wide, so it stays visible.
    """
    values, vectors = np.linalg.eigh(np.asarray(cov, dtype=float))
    values = np.clip(values, 0, None)
    w, h = 2 * np.sqrt(stats.chi2.ppf(confidence, 2) * values[::-1])
    angle = np.degrees(np.arctan2(vectors[1, 1], vectors[0, 1]))
    return Ellipse(tuple(mean), max(w, min_size_mm), max(h, min_size_mm), angle=angle, **kwargs)
