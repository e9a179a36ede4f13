"""Baselines against closed forms, the identical-chamber limit, and the baselines table."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dak
from dak.baselines import (
    MODEL_NAMES,
    EulerSpiralModel,
    arc_points,
    compare_on_validation,
    fit_all,
    fit_constant_curvature,
    fit_euler_spiral,
)
from dak.core.kinematics import joint_positions


@settings(max_examples=100, deadline=None)
@given(theta=st.floats(1, 300), L=st.floats(10, 200))
def test_arc_tip_is_eq3_and_chord_is_2R_sin_half_theta(theta, L):
    tip = arc_points(theta, L, [L])[0]
    t = np.deg2rad(theta)
    R = L / t
    np.testing.assert_allclose(tip, [R * np.sin(t), R * (1 - np.cos(t))], rtol=1e-10, atol=1e-10)
    assert np.linalg.norm(tip) == pytest.approx(2 * R * np.sin(t / 2), rel=1e-10)


def test_arc_at_zero_angle_is_straight():
    pts = arc_points(0.0, 50.0, [0, 10, 50], (1.0, 2.0))
    np.testing.assert_allclose(pts, [[1, 2], [11, 2], [51, 2]])
    near = arc_points(1e-9, 50.0, [50])[0]
    np.testing.assert_allclose(near, [50, 0], atol=1e-8)


def test_arc_points_lie_on_circle_centred_above_the_base():
    theta, L = 80.0, 61.75
    pts = arc_points(theta, L, np.linspace(0, L, 9), (16.75, 10.0))
    R = L / np.deg2rad(theta)
    np.testing.assert_allclose(np.linalg.norm(pts - [16.75, 10.0 + R], axis=1), R, rtol=1e-12)


def test_eb_fit_has_no_intercept_and_matches_lstsq(angles, geometry):
    model = fit_constant_curvature(angles, geometry)
    tip = angles[angles["chamber"] == 7]
    p = tip["pressure_bar"].to_numpy()
    X = np.c_[p, p**2]
    D, C = np.linalg.lstsq(X, tip["phi_deg"].to_numpy(), rcond=None)[0]
    np.testing.assert_allclose(model.coefficients, (D, C), rtol=1e-10)
    assert model.tip_angle(0.0) == 0.0
    assert fit_constant_curvature(angles, geometry, quadratic=False).n_params == 1


def test_euler_spiral_without_curvature_gradient_is_the_arc(geometry):
    # b = 0: constant curvature a(P) s; the quadrature must give the arc's closed form
    a1 = 1.2  # deg per mm per bar
    model = EulerSpiralModel((a1, 0.0), (0.0, 0.0), geometry, None)
    p = 0.7
    theta_tip = a1 * p * geometry.total_length_mm
    s = np.r_[0.0, np.cumsum(geometry.lengths_array())]
    np.testing.assert_allclose(
        model.shape(p), arc_points(theta_tip, geometry.total_length_mm, s, geometry.base_mm), atol=1e-9
    )


def test_euler_spiral_keeps_arc_lengths_between_joints(angles, geometry):
    model = fit_euler_spiral(angles, geometry)
    joints = model.shape(1.1)
    chords = np.linalg.norm(np.diff(joints, axis=0), axis=1)
    assert np.all(chords <= geometry.lengths_array() + 1e-12)  # a chord is never longer than its arc
    assert np.all(chords > 0.99 * geometry.lengths_array())
    assert model.n_params == 4


@settings(max_examples=100, deadline=None)
@given(theta=st.floats(1, 150), n=st.integers(1, 12), link=st.floats(2, 20))
def test_identical_chambers_dak_and_arc_give_the_same_joints(theta, n, link):
    """Section 4.3: with identical cells DAK's joints lie on the E-B arc.

    An arc of N equal links turning through theta has relative angles q = theta / N between
    consecutive chords, and the first chord at q / 2 from the tangent at A0 (Eq. 7 with phi_0 = 0 gives
    q_1 = q / 2, the others q). DAK with those angles and the chord lengths gives exactly the arc's joints.
    """
    L = n * link
    q = theta / n
    phi = q * (np.arange(1, n + 1) - 0.5)
    R = L / np.deg2rad(theta)
    chord = 2 * R * np.sin(np.deg2rad(q) / 2)
    dak_joints = joint_positions(phi, np.full(n, chord), (3.0, 4.0))
    arc_joints = arc_points(theta, L, link * np.arange(n + 1), (3.0, 4.0))
    np.testing.assert_allclose(dak_joints, arc_joints, atol=1e-9 * L)
    rel = dak.relative_angles(phi)
    np.testing.assert_allclose(rel[1:], q)


def test_identical_chambers_with_link_length_equal_arc_length_differ_by_the_chord_sag():
    # with l_i equal to the arc length, DAK's joints are off the arc by at most the chord-arc difference
    theta, n, link = 90.0, 7, 8.5
    q = theta / n
    phi = q * (np.arange(1, n + 1) - 0.5)
    dak_joints = joint_positions(phi, np.full(n, link))
    arc_joints = arc_points(theta, n * link, link * np.arange(n + 1))
    R = n * link / np.deg2rad(theta)
    excess = link - 2 * R * np.sin(np.deg2rad(q) / 2)  # arc minus chord per link
    assert np.abs(dak_joints - arc_joints).max() <= n * excess + 1e-12


@pytest.fixture(scope="module")
def table(angles, geometry, validation):
    return compare_on_validation(fit_all(angles, geometry), validation)


def test_baselines_table_layout(table):
    assert list(table.columns) == [
        "model",
        "pressure_bar",
        "MRE_x",
        "MRE_y",
        "MAE_x",
        "MAE_y",
        "mean_euclid_mm",
        "max_euclid_mm",
        "tip_error_mm",
        "n_params",
    ]
    assert list(table["model"].unique()) == list(MODEL_NAMES)
    assert dict(table.groupby("model")["n_params"].first()) == {
        "eb_cc": 2,
        "linear_cc": 1,
        "euler_spiral": 4,
        "dak_m1": 14,
        "dak_m2": 21,
    }


def test_dak_m2_row_equals_the_validation_summary(table, model_m2, validation):
    summary = dak.validation_summary(dak.validation_table(model_m2, validation))
    mine = table[table["model"] == "dak_m2"].reset_index(drop=True)
    pd.testing.assert_frame_equal(mine[summary.columns], summary)


def test_constant_curvature_is_worse_than_dak_at_every_validation_pressure(table):
    wide = table.pivot(index="pressure_bar", columns="model", values="mean_euclid_mm")
    assert (wide["eb_cc"] > 2 * wide["dak_m2"]).all()


@pytest.mark.slow
@pytest.mark.xdist_group("report")
def test_report_table_is_reproduced_from_the_api(built_report, table):
    written = pd.read_csv(built_report / "tables" / "baselines.csv")
    pd.testing.assert_frame_equal(written, table, check_exact=False, rtol=1e-12)
