"""A pressure sensor's log for a video sweep: the pressure, its branch and its cycle at each frame's time.

``LOG.csv`` holds ``time_s`` and one pressure column whose name gives the unit (``pressure_bar``,
``pressure_kpa`` or ``pressure_psi``), as the angles files do. Frame k of a video is at its time in the video plus
``offset_s`` on the log's clock; its pressure is interpolated linearly from the log.

The **branch** of a frame is the sign of dP/dt over a short window (:data:`RATE_WINDOW_S`): ``inflate``,
``deflate``, or ``hold`` where the pressure changes by less than :data:`HOLD_SHARE` of the log's typical
rate. A **cycle** starts where an inflation follows a deflation (or the log's start); a log of more than
one cycle numbers them ``1, 2, ...``, and each frame's trial is its cycle.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pandas as pd

from dak.core._files import FileLike, as_file
from dak.core.exceptions import DataError
from dak.io.inputs import numeric_cells, pressure_column, pressures_bar_of, read_cells
from dak.io.units import PRESSURE_COLUMNS

#: the window (s) over which dP/dt is fitted to tell a frame's branch
RATE_WINDOW_S = 0.3
#: a rate below this share of the log's typical absolute dP/dt (its 90th percentile) is a hold
HOLD_SHARE = 0.1
#: the branch names, in the order a model file keeps them
BRANCHES = ("inflate", "deflate")
HOLD = "hold"


@dataclass(frozen=True)
class PressureLog:
    """A validated pressure log: times (s, increasing) and pressures (bar), with the file it came from."""

    time_s: np.ndarray
    pressure_bar: np.ndarray
    unit: str
    source: object = None

    @property
    def span_s(self) -> tuple[float, float]:
        """The first and last time of the log."""
        return float(self.time_s[0]), float(self.time_s[-1])

    def check_covers(self, start_s: float, end_s: float, what: str = "the video") -> None:
        """Raise a :class:`DataError` naming the log unless it covers ``[start_s, end_s]`` (:func:`check_covers`)."""
        check_covers(self, start_s, end_s, what)

    def pressure_at(self, time_s: np.ndarray) -> np.ndarray:
        """The pressure (bar) at each time, linearly interpolated; the times must lie inside the log."""
        return np.interp(np.asarray(time_s, dtype=float), self.time_s, self.pressure_bar)

    def rate_at(self, time_s: np.ndarray, window_s: float = RATE_WINDOW_S) -> np.ndarray:
        """dP/dt (bar/s) at each time: the slope of a least-squares line through the log within ``window_s``."""
        t = np.asarray(time_s, dtype=float)
        a = np.searchsorted(self.time_s, t - window_s / 2, side="left")
        b = np.searchsorted(self.time_s, t + window_s / 2, side="right")
        few = b - a < 2  # fewer than two samples in the window: the two around the time
        a = np.where(few, np.clip(a, 0, len(self.time_s) - 2), a)
        b = np.where(few, a + 2, b)
        # every window's sums at once, from cumulative sums of the log centred on its mean (so they stay small)
        tc, pc = self.time_s - self.time_s.mean(), self.pressure_bar - self.pressure_bar.mean()
        sums = np.concatenate([np.zeros((1, 4)), np.cumsum(np.column_stack([tc, pc, tc * tc, tc * pc]), axis=0)])
        s_t, s_p, s_tt, s_tp = (sums[b] - sums[a]).T
        n = (b - a).astype(float)
        return (n * s_tp - s_t * s_p) / (n * s_tt - s_t * s_t)

    def typical_rate(self) -> float:
        """The log's typical absolute dP/dt (bar/s): the 90th percentile over its samples."""
        return float(np.percentile(np.abs(self._sample_rates), 90))

    @cached_property
    def _sample_rates(self) -> np.ndarray:
        """dP/dt at every sample of the log, computed once."""
        return self.rate_at(self.time_s)

    def _branches(self, rate: np.ndarray) -> np.ndarray:
        threshold = HOLD_SHARE * self.typical_rate()
        return np.where(rate > threshold, "inflate", np.where(rate < -threshold, "deflate", HOLD)).astype(object)

    def branch_at(self, time_s: np.ndarray) -> np.ndarray:
        """``inflate``, ``deflate`` or ``hold`` at each time, from the sign of dP/dt."""
        return self._branches(self.rate_at(time_s))

    @cached_property
    def _cycle_starts_s(self) -> np.ndarray:
        """The times at which an inflation follows a deflation: where each cycle after the first starts."""
        starts, seen_deflate = [], False
        for t, b in zip(self.time_s, self._branches(self._sample_rates)):
            if b == "deflate":
                seen_deflate = True
            elif b == "inflate" and seen_deflate:
                starts.append(t)
                seen_deflate = False
        return np.asarray(starts, dtype=float)

    def cycle_at(self, time_s: np.ndarray) -> np.ndarray:
        """The cycle (1, 2, ...) of each time: a new one starts where an inflation follows a deflation."""
        return 1 + np.searchsorted(self._cycle_starts_s, np.asarray(time_s, dtype=float), side="right")

    def n_cycles(self) -> int:
        """How many cycles the log holds."""
        return 1 + len(self._cycle_starts_s)


def check_covers(log: PressureLog, start_s: float, end_s: float, what: str = "the video") -> None:
    """Raise a :class:`DataError` naming the log unless it covers ``[start_s, end_s]`` on its clock."""
    low, high = log.span_s
    if start_s < low - 1e-9 or end_s > high + 1e-9:
        raise DataError(
            f"the log covers {low:.2f}-{high:.2f} s but {what} runs {start_s:.2f}-{end_s:.2f} s on the log's clock "
            "(frame k at its time in the video + --offset-s)",
            log.source,
        )


def load_pressure_log(path: FileLike) -> PressureLog:
    """Read and check ``LOG.csv``: ``time_s`` and one pressure column (``pressure_bar``, ``_kpa`` or ``_psi``).

    Raises
    ------
    DataError
        Naming the file, row and column: a missing or unknown column, a cell that is not a number, a
        negative pressure, or a time that does not increase.
    """
    path = as_file(path)
    frame = read_cells(path)
    if "time_s" not in frame.columns:
        raise DataError(f"missing column 'time_s' (found: {', '.join(frame.columns)})", path)
    column = pressure_column(frame, path)
    extra = [c for c in frame.columns if c not in ("time_s", column)]
    if extra:
        raise DataError(f"unknown column '{extra[0]}' (a log has time_s and {column})", path)
    time_s = numeric_cells(frame, "time_s", path)
    pressure = pressures_bar_of(frame, column, path)
    for i in range(1, len(time_s)):
        if not time_s[i] > time_s[i - 1]:
            raise DataError(
                f"time {frame['time_s'].iloc[i].strip()} s does not increase (the row before is at "
                f"{frame['time_s'].iloc[i - 1].strip()} s)",
                path,
                i + 1,
                "time_s",
            )
    for i, p in enumerate(pressure, start=1):
        if p < 0:
            raise DataError(f"negative pressure {frame[column].iloc[i - 1].strip()}", path, i, column)
    if len(time_s) < 2:
        raise DataError("a log needs at least two rows", path)
    return PressureLog(time_s, pressure, PRESSURE_COLUMNS[column], path)


def frames_table(log: PressureLog, time_s: np.ndarray, video_name: str) -> pd.DataFrame:
    """For each frame time: ``time_s, pressure_bar, branch, trial`` (the cycle's number, or the video's name)."""
    time_s = np.asarray(time_s, dtype=float)
    log.check_covers(float(time_s.min()), float(time_s.max()))
    cycles = log.cycle_at(time_s)
    trial = [str(c) for c in cycles] if log.n_cycles() > 1 else [video_name] * len(time_s)
    return pd.DataFrame(
        {"time_s": time_s, "pressure_bar": log.pressure_at(time_s), "branch": log.branch_at(time_s), "trial": trial}
    )


def every_step(table: pd.DataFrame, step_bar: float) -> np.ndarray:
    """Row positions of ``table`` to keep one frame per pressure step: in each trial and branch, the frame nearest
    each multiple of ``step_bar`` (within half a step); holds are dropped."""
    keep: list[int] = []
    for _, group in table[table["branch"] != HOLD].groupby(["trial", "branch"], sort=False):
        p = group["pressure_bar"].to_numpy()
        target = np.round(p / step_bar) * step_bar
        for value in np.unique(target):
            at = np.flatnonzero(target == value)
            best = at[np.argmin(np.abs(p[at] - value))]
            keep.append(int(group.index[best]))
    return np.array(sorted(keep), dtype=int)
