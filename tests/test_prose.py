"""Every number the prose states is read from the report's tables, so the text fails here when it goes stale.

Each entry of ``QUOTES`` is a phrase of the README or of a notebook's markdown, with ``{fact}`` fields;
each fact is computed below from ``reports/tables/`` of the one build of the test run (``built_report``).
The phrase, with the facts filled in, must appear verbatim. Numbers in the prose that are inputs (the
paper's printed values, the geometry, tolerances) are not results and are not listed.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats
from targets import C_SPEED_TARGETS_S, C_SPEEDUP_TARGET, SHAPE_TO_SINCOS_RATIO_TARGET, SPEED_TARGETS_S

from dak.gripper import DEFAULT_BASE_GAP_MM
from dak.io.config import NOTEBOOKS_DIR, ROOT

pytestmark = pytest.mark.slow


def _latex_list(angles: list[str]) -> str:
    r"""``["phi2", "phi3", "phi5"]`` as the notebooks write it: ``$\varphi_2$, $\varphi_3$ and $\varphi_5$``."""
    items = [f"$\\varphi_{a[3:]}$" for a in angles]
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _semi_axes(rows: pd.DataFrame) -> pd.Series:
    """Semi-major axis (mm) of each row's 95 % region (chi-square, 2 degrees of freedom)."""
    scale = math.sqrt(stats.chi2.ppf(0.95, 2))
    largest = [
        np.linalg.eigvalsh(np.array([[r.x_sd**2, r.xy_cov], [r.xy_cov, r.y_sd**2]])).max()
        for r in rows.itertuples(index=False)
    ]
    return pd.Series(scale * np.sqrt(np.clip(largest, 0, None)), index=rows.index)


def facts(tables: Path) -> dict[str, str]:
    """Every quoted result, formatted as the prose prints it."""
    read = {p.stem: pd.read_csv(p) for p in tables.glob("*.csv")}
    out: dict[str, str] = {}

    rest = read["table3_rest_point"].set_index("data")
    with_rest = rest.loc[rest.index.str.startswith("13")].iloc[0]
    without = rest.loc[rest.index.str.startswith("12")].iloc[0]
    out["t3_cells"] = f"{int(with_rest['within one unit of last digit'])} of {int(with_rest['cells'])}"
    out["t3_cells_12"] = f"{int(without['within one unit of last digit'])} of {int(without['cells'])}"
    out["t3_last"] = str(int(with_rest["cells"]))

    t3 = read["table3"].set_index(["angle", "model"])
    out["phi6_b1"] = f"{t3.loc[('phi6', 'M2'), 'b1']:.4f}"
    out["s_m2_phi5"] = f"{t3.loc[('phi5', 'M2'), 'S']:.2f}"
    ratio = t3["S"].unstack("model")
    ratio = ratio["M1"] / ratio["M2"]
    out["s_ratio_max"] = f"{ratio.max():.1f} ({ratio.idxmax()})"
    out["s_ratio_round"] = f"{ratio.max():.0f}"
    out["s_ratio_angle"] = f"$\\varphi_{ratio.idxmax()[3:]}$"
    out["adj_r2_m1_min"] = f"{t3['adj_r2'].xs('M1', level='model').min():.3f}"

    claims = read["claims"].set_index("claim_id")
    pi = read["prediction_intervals"]
    m2 = pi[pi["model"] == "M2"].assign(half=lambda f: (f["pi_upper"] - f["pi_lower"]) / 2)
    widest = m2.loc[m2["half"].idxmax()]
    out["pi_max"] = f"{claims.loc['m2_pi95_bound', 'reproduced_value']:.1f} deg ({widest['angle']})"
    out["pi_max_latex"] = f"{widest['half']:.1f} deg ($\\varphi_{widest['angle'][3:]}$)"
    n_obs = len(pd.read_csv(ROOT / "data" / "table2_angles.csv"))  # points per angle (the input, with the rest point)
    dof = n_obs - 3  # M2 has three coefficients
    out["t975"] = f"t(0.975, {dof}) = {stats.t.ppf(0.975, dof):.2f}"
    out["t975_latex"] = f"$t_{{0.975,{dof}}} = {stats.t.ppf(0.975, dof):.2f}$"
    phi_max = claims.loc["phi_max", "reproduced_value"]
    out["angle_bound"] = f"{phi_max:.2f} deg, is {2.5 / phi_max * 100:.1f}%"
    validation = read["validation"]
    out["max_re"] = f"almost {validation[['RE_x', 'RE_y']].to_numpy().max():.0f}%"
    out["re_step"] = f"{100 * 0.01 / validation[['Ax_meas', 'Ay_meas']].abs().to_numpy().min():.1f} points"
    holds = all(claims.loc[c, "verdict"] == "reproduced" for c in ("mre_bound", "mae_bound"))
    out["bounds"] = "hold" if holds else "do not hold"

    selection = read["model_selection"]
    chosen = selection[selection["chosen"]].set_index("angle")["order"]
    out["ftest_counts"] = f"keeps M2 for {(chosen == 2).sum()} angles and prefers a cubic for {(chosen == 3).sum()}"
    out["keeps_quadratic"] = _latex_list(list(chosen[chosen == 2].index))
    cubic_all = [
        a
        for a in chosen[chosen == 3].index
        if selection[(selection["angle"] == a) & (selection["order"] == 3)][["best_aic", "best_bic", "best_press"]].all(
            axis=None
        )
    ]
    out["cubic_everywhere"] = _latex_list(cubic_all)
    out["p_m2_m1"] = f"{math.ceil(selection.loc[selection['order'] == 2, 'f_pvalue'].max() * 100) / 100:.2f}"
    stability = read["model_selection_stability"]
    out["picks_change"] = f"{int(stability['changes'].sum())} angles"

    uncertainty = read["position_uncertainty"]
    wide = uncertainty.pivot_table(
        index=["pressure_bar", "joint", "correlation"], columns="method", values=["x_sd", "y_sd"]
    )
    agree = max((wide[f"{a}_sd"]["mc"] / wide[f"{a}_sd"]["delta"] - 1).abs().max() for a in ("x", "y"))
    out["mc_delta"] = f"{100 * agree:.0f}%"
    delta = uncertainty[uncertainty["method"] == "delta"]
    axes = delta.assign(a=_semi_axes(delta))
    ind, cor = axes[axes["correlation"] == "independent"], axes[axes["correlation"] == "correlated"]
    tip = int(delta["joint"].max())
    out["axis_a1"] = f"{ind.loc[ind['joint'] == 1, 'a'].mean():.1f} mm"
    out["axis_tip"] = f"{ind.loc[ind['joint'] == tip, 'a'].max():.1f} mm"
    out["axis_tip_corr"] = f"{cor.loc[cor['joint'] == tip, 'a'].max():.1f} mm"
    tip_sd = delta[delta["joint"] == tip].set_index(["pressure_bar", "correlation"])[["x_sd", "y_sd"]].unstack()
    tip_ratio = np.hypot(tip_sd["x_sd"]["correlated"], tip_sd["y_sd"]["correlated"]) / np.hypot(
        tip_sd["x_sd"]["independent"], tip_sd["y_sd"]["independent"]
    )
    out["tip_ratio"] = f"{tip_ratio.min():.1f} to {tip_ratio.max():.1f} times"
    inside = delta.groupby("correlation")["measured_inside_95"].sum()
    n = int(len(delta) / 2)
    out["inside_ind"] = f"{int(inside['independent'])} of {n}"
    out["inside_cor"] = f"{int(inside['correlated'])} of {n}"

    cov = read["shape_coverage"].set_index(["method", "evaluation", "nominal"])
    cal95 = cov.loc[("calibrated", "leave-one-pressure-out", 0.95)]
    fit95 = cov.loc[("angle_fit", "leave-one-pressure-out", 0.95)]
    n_markers = int(cal95["n"])
    lo, hi = (stats.binom.ppf(q, n_markers, 0.95) for q in (0.025, 0.975))
    out["cal95"] = f"{int(cal95['covered'])} of {n_markers}"
    out["cal95_words"] = f"{int(cal95['covered'])} of the {n_markers}"
    out["fit95"] = f"{int(fit95['covered'])} of {n_markers}"
    out["band95"] = f"{lo:.0f}-{hi:.0f}"
    out["cal_radius"] = f"{cal95['mean_radius_mm']:.1f} mm"
    out["fit_radius"] = f"{fit95['mean_radius_mm']:.1f} mm"
    lopo = cov.xs(("calibrated", "leave-one-pressure-out"), level=("method", "evaluation"))
    inside = all(
        stats.binom.ppf(0.025, n_markers, q) <= r["covered"] <= stats.binom.ppf(0.975, n_markers, q)
        for q, r in lopo.iterrows()
    )
    out["other_levels"] = "fall inside their bands too" if inside else "do not all fall inside their bands"
    validation_markers = pd.read_csv(ROOT / "data" / "validation_markers.csv")
    residuals = _residuals(validation_markers, read["validation"])
    out["rms_a1"] = f"{residuals.loc[1]:.1f} mm"
    out["rms_tip"] = f"{residuals.loc[residuals.index.max()]:.1f} mm"

    baselines = read["baselines"]
    overall = baselines.groupby("model").agg(
        mean=("mean_euclid_mm", "mean"), worst=("max_euclid_mm", "max"), n=("n_params", "first")
    )
    arcs = overall.loc[["eb_cc", "linear_cc"]]
    out["arcs"] = (
        f"{arcs['mean'].min():.1f}-{arcs['mean'].max():.1f} mm on average and up to {arcs['worst'].max():.1f} mm"
    )
    out["m2_mean"] = f"DAK M2 ({int(overall.loc['dak_m2', 'n'])} parameters) by {overall.loc['dak_m2', 'mean']:.1f} mm"
    gap = overall.loc["euler_spiral", "mean"] - overall.loc["dak_m2", "mean"]
    out["spiral"] = f"{int(overall.loc['euler_spiral', 'n'])} parameters comes within {math.ceil(gap * 10) / 10:.1f} mm"
    out["m2_about"] = f"about {overall.loc['dak_m2', 'mean']:.1f} mm on average"
    out["param_counts"] = (
        f"with **{int(overall.loc['euler_spiral', 'n'])}** parameters (curvature linear along the finger, "
        f"its coefficients quadratic in pressure)\ncomes within a fraction of a millimetre of DAK M2's "
        f"**{int(overall.loc['dak_m2', 'n'])}**"
    )
    per_p = baselines.pivot(index="pressure_bar", columns="model", values="mean_euclid_mm")
    out["spiral_beats"] = (
        "beats it at some pressures" if (per_p["euler_spiral"] < per_p["dak_m2"]).any() else "never beats it"
    )
    worse = overall.loc["dak_m1", "mean"] > overall.loc["euler_spiral", "mean"]
    out["m1_vs_spiral"] = (
        f"DAK M1, with {int(overall.loc['dak_m1', 'n'])}\nparameters, is {'worse' if worse else 'better'} than the {int(overall.loc['euler_spiral', 'n'])}-parameter spiral"
    )

    opening = read["gripper_opening"]
    closed, rest_gap = opening["tip_gap_mm"].iloc[-1], opening["tip_gap_mm"].iloc[0]
    p_high = opening["pressure_bar"].iloc[-1]
    out["gripper"] = (
        f"closes the tips to {closed:.1f} mm at {p_high:g} bar (objects down to the paper's 5 mm) and opens them to {rest_gap:.1f} mm at rest"
    )
    base_gap = DEFAULT_BASE_GAP_MM  # the mount notebook 07 uses
    out["reach"] = (
        f"about {(base_gap - closed) / 2:.0f} mm towards the centre, so the span of openings is\nabout {rest_gap - closed:.0f} mm"
    )
    return out


def _residuals(markers: pd.DataFrame, validation: pd.DataFrame) -> pd.Series:
    """RMS distance (mm) of the markers from the model's estimates, by joint (from ``validation.csv``)."""
    d = np.hypot(validation["Ax_meas"] - validation["Ax_est"], validation["Ay_meas"] - validation["Ay_est"])
    return pd.Series(d.to_numpy(), index=validation["joint"]).groupby(level=0).apply(lambda x: np.sqrt(np.mean(x**2)))


QUOTES: dict[str, list[str]] = {
    "README.md": [
        "Table 3 is reproduced ({t3_cells} cells within one unit of the\n  last printed digit)",
        "The {t3_last}th cell, `119.050`, is {phi6_b1} printed",
        "the largest ratio is {s_ratio_max}; 8.54 is phi6's",
        "prediction half-width of M2 reaches {pi_max}; {t975}, not 2",
        "moves RE\n  by up to {re_step}",
        "The conclusions' bounds (MRE < 5 %, MAE < 1.5 mm) {bounds}.",
        "the F-test {ftest_counts}, but the picks change for {picks_change} when the rest point is dropped",
        "(Monte Carlo and delta method agree to {mc_delta})",
        "semi-major axes run from {axis_a1} at A1 to {axis_tip} at the tip (up to {axis_tip_corr} if\n  the errors are fully correlated), and only {inside_ind} measured markers falls inside its region",
        "miss the markers by {arcs}; {m2_mean}",
        "A variable-curvature Euler spiral\n  with {spiral} of DAK M2 on average",
        "gives regions that hold {cal95} markers at 95 % out of\n  sample (leave one pressure out; a correct region shows {band95} on 28 independent points), against {fit95}\n  for the angle-fit regions; their mean equal-area radius is {cal_radius}, against {fit_radius}.",
    ],
    "data/README.md": [
        "| 13 points, with (P, phi) = (0, 0) | {t3_cells}; the {t3_last}th is `119.050`, which is {phi6_b1} printed",
        "| 12 points, Table 2 as printed | {t3_cells_12} (e.g. M1's adjusted R² of phi1",
    ],
    "02-regression.ipynb": ["the fit gives {phi6_b1}, i.e. 119.05"],
    "04-validation.ipynb": [
        "the largest ratio is for {s_ratio_angle}, about {s_ratio_round}, because M2's $S$ for {s_ratio_angle} ({s_m2_phi5} deg)",
        "{t975_latex}, and the leverage",
        "The exact largest half-width of M2 is about {pi_max_latex}, not 2.5",
        "the largest angle, {angle_bound}",
        "reach {max_re} relative",
        "M1's $\\varphi_1$ has {adj_r2_m1_min}.",
    ],
    "05-uncertainty.ipynb": [
        "with $p < {p_m2_m1}$",
        "the F-test keeps the quadratic for {keeps_quadratic}",
        "for {cubic_everywhere} a cubic term is significant and lowers AIC, BIC and PRESS alike",
        "Monte Carlo and the delta method agree to about {mc_delta}",
        "their semi-major axes run from {axis_a1} at $A_1$ to {axis_tip} at the tip",
        "make the tip's region {tip_ratio} as large, up to {axis_tip_corr}",
        "({inside_ind} with independent errors, {inside_cor} fully correlated)",
        "is already off by {rms_a1} RMS, more than half of the tip's {rms_tip}",
        "Out of sample the calibrated 95% regions hold {cal95_words} markers, at the lower edge of what a correct 95% region\nshows on 28 independent points ({band95}), and the 50%, 80% and 90% regions {other_levels}; the angle-fit regions hold {fit95}\nat 95%",
        "the calibrated regions have a mean radius of {cal_radius} at 95%, against {fit_radius} for the angle-fit ones",
    ],
    "06-baselines.ipynb": [
        "DAK with M2 is accurate to {m2_about}",
        "{param_counts}",
        "and {spiral_beats}",
        "{m1_vs_spiral}",
    ],
    "07-gripper.ipynb": ["{gripper}", "each finger reaches only {reach}"],
}


def _text(name: str) -> str:
    if name.endswith(".ipynb"):
        nb = json.loads((NOTEBOOKS_DIR / name).read_text())
        return "\n\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    return (ROOT / name).read_text()


@pytest.fixture(scope="module")
def quoted(built_report):
    return facts(built_report / "tables")


#: a fact's anchor, a word of the phrase next to it, must lie within this many characters of it in the text
ANCHOR_REACH = 100


def _stale(text: str, template: str, quoted: dict[str, str]) -> list[str]:
    """The facts of ``template`` that ``text`` does not state: each fact's value must appear within
    :data:`ANCHOR_REACH` characters of its anchor, the nearest word of four letters or more before it in the
    phrase (after it, for a fact that opens the phrase; none for a phrase that is one fact). The rest of the
    phrase may be reworded freely."""
    import re
    import string

    pieces = list(string.Formatter().parse(template))
    stale = []
    for k, (_, field, _, _) in enumerate(pieces):
        if field is None:
            continue
        value = " ".join(quoted[field].split())
        before = re.findall(r"[A-Za-z]{4,}", pieces[k][0])
        after = re.findall(r"[A-Za-z]{4,}", pieces[k + 1][0]) if k + 1 < len(pieces) else []
        anchor, side = (before[-1], -1) if before else ((after[0], 1) if after else (None, 0))
        found = False
        for at in (m.start() for m in re.finditer(re.escape(value), text)):
            if anchor is None:
                found = True
            elif side < 0:
                found = anchor in text[max(0, at - ANCHOR_REACH) : at]
            else:
                found = anchor in text[at + len(value) : at + len(value) + ANCHOR_REACH]
            if found:
                break
        if not found:
            stale.append(f"{field} = {value!r}" + (f" near {anchor!r}" if anchor else ""))
    return stale


@pytest.mark.xdist_group("report")
@pytest.mark.parametrize("source", list(QUOTES))
def test_every_quoted_result_matches_the_tables(source, quoted):
    """Every number a sentence quotes is the tables' (each beside a word of its phrase, so that the sentence may be
    reworded but not its number)."""
    text = " ".join(_text(source).split())  # line breaks and indentation are layout, not content
    stale = [line for template in QUOTES[source] for line in _stale(text, template, quoted)]
    assert not stale, f"{source} no longer says what the tables say:\n" + "\n".join(stale)


def test_a_stale_number_is_caught_and_a_reworded_sentence_is_not():
    facts_ = {"n": "12 of 13"}
    template = "Table 3 is reproduced ({n} cells within one unit)"
    assert _stale("Table 3 is reproduced (12 of 13 cells within one unit)", template, facts_) == []
    assert _stale("As Table 3 shows, the fit is reproduced: 12 of 13 cells agree", template, facts_) == []
    assert _stale("Table 3 is reproduced (11 of 13 cells within one unit)", template, facts_) != []
    assert _stale("12 of 13 apples. " + "x" * 200 + " reproduced", template, facts_) != []


@pytest.mark.xdist_group("report")
def test_the_documented_speed_targets_are_the_benchmarks_targets():
    """The speeds quoted in the user guide (Python API, photographs, controller, video) state the targets of ``benchmarks/targets.py``."""
    guide = ROOT / "docs" / "guide"
    readme = " ".join(
        " ".join(
            (guide / f"{page}.md").read_text() for page in ("python", "photographs", "controller", "video")
        ).split()
    )

    def fmt(s: float) -> str:
        return f"{s * 1e6:g} µs" if s < 1e-3 else f"{s:g} s"

    for name, seconds in SPEED_TARGETS_S.items():
        assert f"target {fmt(seconds)}" in readme, name
    assert f"target {SHAPE_TO_SINCOS_RATIO_TARGET:g} ×" in readme
    for name, seconds in C_SPEED_TARGETS_S.items():
        assert f"`dak_{name}` " in readme and f"(target {fmt(seconds)}" in readme, name
    assert f"(target {C_SPEEDUP_TARGET:g} ×)" in readme
