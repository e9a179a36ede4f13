"""Two branches and the gap between them: the model's hysteresis, fitted and measured.

A sweep's frames carry a ``branch`` (``inflate``, ``deflate`` or ``hold``: the sign of dP/dt, from
``dak measure`` on a video). :func:`fit_branches` fits each branch on its own frames, with the same
order selection as one-curve data; frames on hold are left out (at the top and bottom of a cycle, where
the branches meet). :func:`hysteresis_table` measures the gap between the branches for each angle and
for the tip: the largest gap with its confidence interval and the pressure where it occurs, and the
area of the loop.

The gap is estimated from one OLS per angle on both branches together,
``phi = sum_k b_k P^k + D sum_k d_k P^k`` (``D = 1`` on the deflation branch), so that the gap is
``sum_k d_k P^k``. Its standard errors are cluster-robust by trial (``cov_type="cluster"``), because the
two branches of one cycle share that cycle's offset (which cancels in the gap) and a cycle's frames are
not independent; with fewer than :data:`dak.stats.trials.MIN_TRIALS` trials they are OLS's, and too
confident, as the table's ``errors`` column says.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from dak.core.exceptions import DataError, UsageError
from dak.core.geometry import Geometry
from dak.core.model import DAKModel
from dak.stats.levels import alpha_of
from dak.stats.regression import powers
from dak.stats.trials import MIN_TRIALS, choose_order_mixed, fit_mixed, mixed_order_statistics, n_trials, trial_sd

#: the branches a model keeps, the default (used when none is asked for) first
BRANCHES = ("inflate", "deflate")
#: pressures at which the gap is evaluated across the branches' common range
N_GRID = 201


def branch_frames(angles: pd.DataFrame, branch: str) -> pd.DataFrame:
    """The rows of one branch."""
    return angles[angles["branch"] == branch]


def fit_branches(angles: pd.DataFrame, geometry: Geometry, order: int | None = 2) -> DAKModel:
    """Fit each branch of a sweep's angles on its own: a :class:`DAKModel` with a curve set per branch.

    Parameters
    ----------
    angles
        Long table with a ``branch`` column (:func:`dak.load_angles` of ``dak measure``'s angles).
    geometry
        The mechanism.
    order
        The order of every angle, or ``None`` to choose each angle's order on each branch: by
        likelihood-ratio tests of the mixed model (:mod:`dak.stats.trials`) when the frames come from
        :data:`~dak.stats.trials.MIN_TRIALS` trials or more, by OLS's nested F-tests otherwise.

    Returns
    -------
    DAKModel
        Its default branch is the inflation's; ``model.branch_model("deflate")`` the other. Each angle's
        statistics add ``tau_deg`` and ``sigma_deg`` (between trials, between frames) when the trials allow.

    Raises
    ------
    DataError
        When no row is on the inflation or deflation branch.
    """
    from dak.stats.regression import fit_curves, fit_statistics
    from dak.stats.selection import fit_orders, selected_model

    present = [b for b in BRANCHES if (angles["branch"] == b).any()]
    if not present:
        raise DataError("no row is on the inflate or deflate branch (all are on hold)")
    models = {}
    for branch in present:
        rows = branch_frames(angles, branch)
        mixed = n_trials(rows) >= MIN_TRIALS
        if order is None and mixed:
            orders = [
                choose_order_mixed(mixed_order_statistics(rows[rows["chamber"] == j]))
                for j in range(1, geometry.n_chambers + 1)
            ]
            model = fit_curves(rows, geometry, orders)
        elif order is None:
            model = selected_model(fit_orders(rows, geometry))
        else:
            model = fit_curves(rows, geometry, order)
        stats = [fit_statistics(r) for r in model.fits]
        if mixed:
            for j, st in enumerate(stats, start=1):
                sub = rows[rows["chamber"] == j]
                tau, sigma = trial_sd(fit_mixed(sub["pressure_bar"], sub["phi_deg"], sub["trial"], model.orders[j - 1]))
                st.update({"tau_deg": tau, "sigma_deg": sigma, "n_trials": n_trials(sub)})
        model.statistics = stats
        models[branch] = model
    return DAKModel.with_branches(models, present[0])


def _joint_design(p: np.ndarray, deflate: np.ndarray, order: int) -> np.ndarray:
    both = powers(p, order)
    return np.hstack([both, both * deflate[:, None]])


def _fit_joint(y: np.ndarray, X: np.ndarray, trials: np.ndarray):
    from statsmodels.regression.linear_model import OLS

    if len(np.unique(trials)) >= MIN_TRIALS:
        codes = pd.factorize(trials)[0]
        return OLS(y, X).fit(cov_type="cluster", cov_kwds={"groups": codes}, use_t=True), "cluster-robust by trial"
    return OLS(y, X).fit(), "OLS (fewer than 3 trials: frames taken as independent, too confident)"


def _common_range(model: DAKModel) -> tuple[float, float]:
    lows, highs = zip(*(model.branch_model(b).pressure_range_bar for b in BRANCHES))
    return max(lows), min(highs)


def gap_curves(angles: pd.DataFrame, model: DAKModel, confidence: float = 0.95, n_grid: int = N_GRID) -> pd.DataFrame:
    """The gap between the branches across their common pressure range, with its confidence band.

    Parameters
    ----------
    angles
        The sweep's angles with a ``branch`` column (the frames ``model`` was fitted on).
    model
        A model with both branches (:func:`fit_branches`); its orders set the joint fits' order (the
        higher of the two branches', per angle; 3 for the tip's coordinates).

    Returns
    -------
    pandas.DataFrame
        ``quantity, unit, order, errors, pressure_bar, gap, ci_lower, ci_upper``: for each angle
        (``phi1`` ..) deflation minus inflation in deg, and for the tip the distance between the two
        tips in mm; ``errors`` says how the standard errors were made.
    """
    alpha = alpha_of(confidence)
    if set(BRANCHES) - set(model.branches):
        raise UsageError("the hysteresis needs a model with both branches (inflate and deflate)")
    low, high = _common_range(model)
    grid = np.linspace(low, high, n_grid)
    used = angles[angles["branch"].isin(BRANCHES)]
    frames = []
    for j in range(1, model.n_chambers + 1):
        sub = used[used["chamber"] == j]
        k = max(model.branch_model(b).orders[j - 1] for b in BRANCHES)
        deflate = (sub["branch"] == "deflate").to_numpy(float)
        result, errors = _fit_joint(
            sub["phi_deg"].to_numpy(),
            _joint_design(sub["pressure_bar"].to_numpy(), deflate, k),
            sub["trial"].to_numpy(),
        )
        L = np.hstack([np.zeros((len(grid), k + 1)), powers(grid, k)])
        test = result.t_test(L)
        ci = np.asarray(test.conf_int(alpha=alpha))
        frames.append(
            pd.DataFrame(
                {"quantity": f"phi{j}", "unit": "deg", "order": k, "errors": errors, "pressure_bar": grid,
                 "gap": np.asarray(test.effect).ravel(), "ci_lower": ci[:, 0], "ci_upper": ci[:, 1]}
            )
        )  # fmt: skip
    frames.append(_tip_curve(used, model.geometry, grid, alpha))
    return pd.concat(frames, ignore_index=True)


def hysteresis_table(angles: pd.DataFrame, model: DAKModel, confidence: float = 0.95) -> pd.DataFrame:
    """The gap between the branches, for each angle and for the tip: its largest value and the loop's area.

    Parameters
    ----------
    angles, model
        As :func:`gap_curves` takes them.

    Returns
    -------
    pandas.DataFrame
        One row per angle and one for the tip: ``quantity, unit, order, max_gap, ci_lower, ci_upper,
        at_pressure_bar, loop_area, errors``. The largest gap is the largest in size over the branches'
        common range, with its confidence interval there. The loop's area is the integral of the gap over
        that range (deg bar for an angle, mm bar for the tip).
    """
    rows = []
    for quantity, curve in gap_curves(angles, model, confidence).groupby("quantity", sort=False):
        i = int(np.argmax(np.abs(curve["gap"].to_numpy())))
        at = curve.iloc[i]
        rows.append(
            {"quantity": quantity, "unit": at.unit, "order": int(at.order), "max_gap": float(at.gap),
             "ci_lower": float(at.ci_lower), "ci_upper": float(at.ci_upper), "at_pressure_bar": float(at.pressure_bar),
             "loop_area": float(np.trapezoid(curve["gap"], curve["pressure_bar"])), "errors": at.errors}
        )  # fmt: skip
    return pd.DataFrame(rows)


def tip_positions(angles: pd.DataFrame, geometry: Geometry) -> pd.DataFrame:
    """Each frame's tip ``x_mm, y_mm`` from its measured angles by Eq. 6, with its pressure, branch and trial."""
    from dak.core.kinematics import joint_positions

    keys = ["trial", "time_s"] if "time_s" in angles.columns else ["trial", "pressure_bar", "branch"]
    wide = angles.pivot_table(index=keys, columns="chamber", values="phi_deg", aggfunc="first")
    meta = angles.drop_duplicates(keys).set_index(keys)[["pressure_bar", "branch"]].loc[wide.index]
    meta = meta.drop(columns=[c for c in keys if c in meta.columns], errors="ignore")
    tip = joint_positions(wide.to_numpy(), geometry.lengths_array(), geometry.base_mm)[:, -1]
    out = wide.index.to_frame(index=False)
    for col in ("pressure_bar", "branch"):
        if col not in out.columns:
            out[col] = meta[col].to_numpy()
    out["x_mm"], out["y_mm"] = tip[:, 0], tip[:, 1]
    return out


def _tip_curve(
    angles: pd.DataFrame, geometry: Geometry, grid: np.ndarray, alpha: float, order: int = 3
) -> pd.DataFrame:
    """The tip's gap: the two coordinates stacked in one regression, so that their errors' covariance is kept;
    the distance between the tips' confidence band by the delta method."""
    tips = tip_positions(angles, geometry)
    p = tips["pressure_bar"].to_numpy()
    deflate = (tips["branch"] == "deflate").to_numpy(float)
    block = _joint_design(p, deflate, order)
    zero = np.zeros_like(block)
    X = np.vstack([np.hstack([block, zero]), np.hstack([zero, block])])
    y = np.concatenate([tips["x_mm"].to_numpy(), tips["y_mm"].to_numpy()])
    trials = np.concatenate([tips["trial"].to_numpy(), tips["trial"].to_numpy()])
    result, errors = _fit_joint(y, X, trials)
    m = order + 1
    dx, dy = result.params[m : 2 * m], result.params[3 * m : 4 * m]
    at = powers(grid, order)
    gx, gy = at @ dx, at @ dy
    gap = np.hypot(gx, gy)
    # the delta method for |g|: its gradient in the gap's coefficients is (gx, gy) / |g| times the powers
    safe = np.where(gap > 0, gap, 1.0)
    L = np.zeros((len(grid), 4 * m))
    L[:, m : 2 * m] = (gx / safe)[:, None] * at
    L[:, 3 * m : 4 * m] = (gy / safe)[:, None] * at
    test = result.t_test(L)
    half = np.asarray(test.conf_int(alpha=alpha))[:, 1] - np.asarray(test.effect).ravel()
    return pd.DataFrame(
        {"quantity": "tip", "unit": "mm", "order": order, "errors": errors, "pressure_bar": grid, "gap": gap,
         "ci_lower": gap - half, "ci_upper": gap + half}
    )  # fmt: skip
