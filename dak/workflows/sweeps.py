"""What notebook 11 reports about a video sweep, computed here so that it is tested: the frames measured, their
accuracy against the angles drawn, the orders chosen, the tip against the drawn branches, what hysteresis costs a
controller, and how the intervals of a cycle-blind fit and of a mixed model by cycle cover.

Each function takes the angles of a sweep (``pressure_bar, chamber, phi_deg, trial, branch``, as ``dak fit`` reads
them) and the model :func:`dak.stats.hysteresis.fit_branches` fitted to them; the comparisons with a truth take the
example sweep's (:mod:`dak.examples.sweep`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from dak.core.exceptions import DataError
from dak.core.geometry import Geometry
from dak.core.model import DAKModel


def sweep_summary(angles: pd.DataFrame, measured: Any = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """``(summary, frames by trial and branch)``: how many frames, measured, skipped and cycles; ``measured`` is
    ``dak measure``'s result on the video (:func:`dak.workflows.measuring.sweep_files`), or None for angles alone."""
    if measured is None:
        keys = ["trial", "time_s"] if "time_s" in angles.columns else ["trial", "pressure_bar", "branch"]
        frames = angles.drop_duplicates(keys)
        summary = pd.DataFrame({"frames": [len(frames)], "cycles": [angles["trial"].nunique()]})
    else:
        frames = measured.quality
        summary = pd.DataFrame(
            {"frames": [measured.n_frames], "measured": [int((frames["status"] == "measured").sum())],
             "skipped": [len(measured.skipped)], "whole-frame searches": [measured.full_searches],
             "cycles": [angles["trial"].nunique()]}
        )  # fmt: skip
    return summary, frames.groupby(["trial", "branch"]).size().unstack("branch")


def accuracy_against_drawn(
    angles: pd.DataFrame, frames: pd.DataFrame, true_frames: pd.DataFrame
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """``(accuracy, branches)``: each angle's largest and RMS error over the frames against the angles drawn
    (``true_frames``: ``frame, branch, phi1_deg ..``), and the branch the log gave each frame against the one drawn."""
    true = true_frames.set_index("frame")
    wide = angles.pivot_table(index="frame", columns="chamber", values="phi_deg")
    error = wide.to_numpy() - true.loc[wide.index, [f"phi{j}_deg" for j in wide.columns]].to_numpy()
    accuracy = pd.DataFrame(
        {"angle": [f"phi{j}" for j in wide.columns], "frames": len(wide),
         "max_abs_error_deg": np.abs(error).max(axis=0), "rms_error_deg": np.sqrt((error**2).mean(axis=0))}
    )  # fmt: skip
    logged = frames.set_index("frame")["branch"]
    branches = pd.crosstab(
        logged.rename("branch from the log"), true.loc[logged.index, "branch"].rename("branch drawn")
    )
    return accuracy, branches


def order_selection(angles: pd.DataFrame, model: DAKModel) -> pd.DataFrame:
    """Each branch's and angle's orders 1-3 by likelihood-ratio tests of the mixed model
    (:func:`dak.stats.trials.mixed_order_statistics`): ``branch, angle, order, llf, lr_stat, lr_pvalue, tau_deg,
    sigma_deg``. It needs :data:`dak.stats.trials.MIN_TRIALS` cycles or more."""
    from dak.stats.trials import mixed_order_statistics

    n = model.geometry.n_chambers
    selection = pd.concat(
        [mixed_order_statistics(angles[(angles["branch"] == b) & (angles["chamber"] == j)]).assign(branch=b, angle=f"phi{j}")
         for b in model.branches for j in range(1, n + 1)],
        ignore_index=True,
    )  # fmt: skip
    return selection[["branch", "angle", "order", "llf", "lr_stat", "lr_pvalue", "tau_deg", "sigma_deg"]]


def orders_by_branch(model: DAKModel) -> pd.DataFrame:
    """Each angle's order (rows ``phi1 ..``), one column per branch."""
    names = [f"phi{j}" for j in range(1, model.geometry.n_chambers + 1)]
    return pd.DataFrame({b: model.branch_model(b).orders for b in model.branches}, index=names)


def tip_accuracy(
    model: DAKModel,
    drawn: Mapping[str, Any],
    geometry: Geometry,
    pressure_bar: Sequence[float] = (0.3, 0.6, 0.9),
    drawn_range_bar: tuple[float, float] = (0.0, 1.0),
) -> pd.DataFrame:
    """The fitted tip against the drawn one: ``branch, pressure_bar, tip_error_mm``, for each branch of ``model``
    and each pressure of ``pressure_bar``; ``drawn`` holds each branch's drawn coefficients (``(N, K + 1)``, as ``truth.json``)."""
    rows = []
    for b in model.branches:
        truth = DAKModel(np.array(drawn[b]), geometry, drawn_range_bar)
        for p in pressure_bar:
            error = float(np.linalg.norm(model.shape(p, branch=b)[-1] - truth.shape(p)[-1]))
            rows.append({"branch": b, "pressure_bar": p, "tip_error_mm": error})
    return pd.DataFrame(rows)


def with_drawn_hysteresis(table: pd.DataFrame) -> pd.DataFrame:
    """:func:`dak.stats.hysteresis.hysteresis_table`'s rows with the example sweep's drawn largest gap and loop area
    beside each angle's (:func:`dak.examples.sweep.drawn_hysteresis`; NaN for the tip's row)."""
    from dak.examples.sweep import drawn_hysteresis

    gap, area = drawn_hysteresis()
    return table.assign(drawn_max_gap=list(gap) + [np.nan], drawn_loop_area=list(area) + [np.nan])


def controller_comparison(
    model: DAKModel,
    angles: pd.DataFrame,
    geometry: Geometry,
    base_gap_mm: float,
    shares: Sequence[float] = (0.25, 0.5, 0.75),
) -> pd.DataFrame:
    """What hysteresis costs a controller: for target openings at ``shares`` of the deflation branch's reachable
    range, the pressure each controller sets (the inflation branch, one curve through both branches, the
    deflation branch) and the opening the deflating gripper then has: ``target_gap_mm, controller, pressure_bar,
    gap_got_mm, error_mm``.

    Raises
    ------
    OpeningError, DataError
        When the two fingers at ``base_gap_mm`` make no gripper (their opening turns, or the fit cannot be made).
    """
    from dak.gripper import Gripper
    from dak.stats.regression import fit_curves

    gripper = Gripper(model, base_gap_mm=base_gap_mm)
    one_curve = fit_curves(angles[angles["branch"] != "hold"], geometry, 2)
    controllers = {"inflation branch": (model, None), "one curve, both branches": (one_curve, None),
                   "deflation branch": (model, "deflate")}  # fmt: skip
    low_mm, high_mm = gripper.for_branch("deflate").reachable_range_mm()
    rows = []
    for share in shares:
        width = float(np.round(low_mm + share * (high_mm - low_mm), 1))
        for name, (controller, branch) in controllers.items():
            p_set = Gripper(controller, base_gap_mm=base_gap_mm).pressure_for_opening(width, branch=branch)
            got = float(gripper.opening(p_set, branch="deflate").tip_gap_mm)
            rows.append({"target_gap_mm": width, "controller": name, "pressure_bar": p_set, "gap_got_mm": got,
                         "error_mm": got - width})  # fmt: skip
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class HeldOut:
    """Each cycle held out in turn (:func:`dak.stats.trials.leave_one_trial_out`), both branches.

    Attributes
    ----------
    table
        One row per branch and cycle held out.
    means
        ``ols_coverage, mixed_coverage, ols_half_width_deg, mixed_half_width_deg`` averaged by branch.
    ols_coverage, mixed_coverage
        The share of held-out frames inside each interval, over all.
    width_ratio
        The mixed interval's mean half-width over the OLS interval's.
    """

    table: pd.DataFrame
    means: pd.DataFrame
    ols_coverage: float
    mixed_coverage: float
    width_ratio: float


def held_out_cycles(angles: pd.DataFrame, model: DAKModel, chamber: int) -> HeldOut:
    """:class:`HeldOut` for angle ``chamber``'s frames (it needs :data:`dak.stats.trials.MIN_TRIALS` + 1 cycles)."""
    from dak.stats.trials import leave_one_trial_out

    table = pd.concat(
        [leave_one_trial_out(angles[(angles["branch"] == b) & (angles["chamber"] == chamber)],
                             model.branch_model(b).orders[chamber - 1]).assign(branch=b)
         for b in model.branches],
        ignore_index=True,
    )  # fmt: skip
    means = table.groupby("branch")[["ols_coverage", "mixed_coverage", "ols_half_width_deg", "mixed_half_width_deg"]]
    ratio = table["mixed_half_width_deg"].mean() / table["ols_half_width_deg"].mean()
    return HeldOut(
        table, means.mean(), float(table["ols_coverage"].mean()), float(table["mixed_coverage"].mean()), float(ratio)
    )


def ci_coverage(n_sweeps: int = 40, cycles: int = 4, chamber: int | None = None, at_bar: float = 0.5) -> pd.DataFrame:
    """How often the 95 % confidence interval of the inflation branch's mean angle covers the drawn curve, over
    ``n_sweeps`` example sweeps of ``cycles`` cycles each (:func:`dak.examples.sweep.sweep_angles`, seeded 0 ..
    ``n_sweeps - 1``): OLS on the frames, and the mixed model by cycle. ``chamber`` is the angle (the tip's, the
    last, by default). Returns ``errors, sweeps, coverage, mean_half_width_deg``."""
    from dak.examples.sweep import branch_coefficients, sweep_angles
    from dak.stats.regression import fit_polynomial, prediction_frame
    from dak.stats.trials import fit_mixed, mixed_prediction

    drawn = branch_coefficients()["inflate"]
    j = len(drawn) if chamber is None else int(chamber)
    curve = float(np.polynomial.polynomial.polyval(at_bar, drawn[j - 1]))
    rows = []
    for seed in range(n_sweeps):
        sweep = sweep_angles(cycles, seed=seed, offsets_seed=100 + seed)
        tip = sweep[(sweep["chamber"] == j) & (sweep["branch"] == "inflate")]
        ols = prediction_frame(fit_polynomial(tip["pressure_bar"], tip["phi_deg"], 2), [at_bar])
        mixed = mixed_prediction(fit_mixed(tip["pressure_bar"], tip["phi_deg"], tip["trial"], 2), [at_bar])
        for name, band in (("OLS on the frames", ols), ("mixed model by trial", mixed)):
            low, high = band["ci_lower"].iloc[0], band["ci_upper"].iloc[0]
            rows.append(
                {"errors": name, "seed": seed, "covers": low <= curve <= high, "half_width_deg": (high - low) / 2}
            )
    return (
        pd.DataFrame(rows)
        .groupby("errors")
        .agg(sweeps=("seed", "size"), coverage=("covers", "mean"), mean_half_width_deg=("half_width_deg", "mean"))
        .reset_index()
    )


@dataclass(frozen=True)
class OneCycle:
    """One cycle's fit of an angle against all the cycles' (:func:`one_cycle`).

    Attributes
    ----------
    at_bar, fit_deg, half_width_deg
        The pressure, the one cycle's OLS fit there and its 95 % confidence half-width.
    mixed_refusal
        Why a mixed model cannot be fitted on one cycle (its one line).
    n_cycles, tau_deg, sigma_deg
        The cycles, and the SDs between and within them of the mixed model on all (NaN with too few cycles).
    """

    at_bar: float
    fit_deg: float
    half_width_deg: float
    mixed_refusal: str
    n_cycles: int
    tau_deg: float
    sigma_deg: float


def one_cycle(angles: pd.DataFrame, model: DAKModel, chamber: int, at_bar: float = 0.5) -> OneCycle:
    """What one cycle's interval knows: the first cycle of ``model``'s branch fitted alone by OLS, at ``at_bar``
    (within the calibrated range), and the SD between cycles that only all of them show."""
    from dak.stats.regression import fit_polynomial, prediction_frame
    from dak.stats.trials import MIN_TRIALS, fit_mixed, trial_sd

    every = angles[(angles["branch"] == model.branch) & (angles["chamber"] == chamber)]
    one = every[every["trial"] == angles["trial"].iloc[0]]
    order = model.orders[chamber - 1]
    try:
        fit_mixed(one["pressure_bar"], one["phi_deg"], one["trial"], order)
        refusal = ""
    except DataError as exc:
        refusal = str(exc)
    at = float(np.clip(at_bar, *model.pressure_range_bar))
    single = prediction_frame(fit_polynomial(one["pressure_bar"], one["phi_deg"], order), [at])
    half = float((single["ci_upper"].iloc[0] - single["ci_lower"].iloc[0]) / 2)
    tau = sigma = float("nan")
    if every["trial"].nunique() >= MIN_TRIALS:
        tau, sigma = trial_sd(fit_mixed(every["pressure_bar"], every["phi_deg"], every["trial"], order))
    return OneCycle(
        at, float(single["fit"].iloc[0]), half, refusal, int(every["trial"].nunique()), float(tau), float(sigma)
    )
