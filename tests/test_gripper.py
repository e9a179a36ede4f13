"""The gripper: openings, their inverse, size at contact, and the fast model paths."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dak
from dak.core.exceptions import ExtrapolationWarning
from dak.gripper import Finger, Gripper, OpeningError, opposed_pair
from dak.synthetic import make_geometry


@pytest.fixture(scope="module")
def gripper(model_m2):
    return Gripper(model_m2)


@settings(max_examples=300, deadline=None)
@given(p=st.floats(0.0, 1.2))
def test_round_trip_scalar(gripper, p):
    width = float(gripper.opening(p).tip_gap_mm)
    assert abs(gripper.pressure_for_opening(width) - p) <= 1e-9


@settings(max_examples=50, deadline=None)
@given(p=st.lists(st.floats(0.0, 1.2), min_size=1, max_size=50))
def test_round_trip_array(gripper, p):
    p = np.array(p)
    widths = gripper.opening(p).tip_gap_mm
    np.testing.assert_allclose(gripper.pressure_for_opening(widths), p, atol=1e-9, rtol=0)


@settings(max_examples=50, deadline=None)
@given(p=st.floats(0.0, 1.2))
def test_round_trip_narrowest(gripper, p):
    width = float(gripper.opening(p).narrowest_gap_mm)
    assert abs(float(gripper.pressure_for_opening(width, kind="narrowest")) - p) <= 1e-9


def test_scalar_and_array_inverse_agree(gripper):
    w = np.linspace(*gripper.reachable_range_mm(), 37)
    scalar = np.array([gripper.pressure_for_opening(float(x)) for x in w])
    np.testing.assert_allclose(scalar, gripper.pressure_for_opening(w), atol=1e-12)


@pytest.mark.parametrize("target", [150.0, 1.0, np.nan, -5.0])
def test_bad_targets_raise_a_clear_error(gripper, target):
    lo, hi = gripper.reachable_range_mm()
    with pytest.raises(OpeningError) as info:
        gripper.pressure_for_opening(target)
    message = str(info.value)
    if np.isnan(target):
        assert "NaN" in message
    elif target < 0:
        assert "negative" in message
    else:
        assert f"{lo:.3f}-{hi:.3f} mm" in message and "0-1.2 bar" in message
    with pytest.raises(OpeningError):
        gripper.pressure_for_opening(np.array([30.0, target]))


def test_the_ends_of_the_reachable_range_map_to_the_ends_of_the_pressure_range(gripper):
    """The widest opening is the rest pressure and the narrowest the highest, by both paths, to 1e-9 bar."""
    lo, hi = gripper.reachable_range_mm()
    low, high = gripper.model.pressure_range_bar
    np.testing.assert_allclose(gripper.pressure_for_opening(np.array([hi, lo])), [low, high], atol=1e-9)
    assert abs(gripper.pressure_for_opening(float(hi)) - low) <= 1e-9
    assert abs(gripper.pressure_for_opening(float(lo)) - high) <= 1e-9


def test_mirror_symmetric_pair_is_base_gap_minus_twice_the_reach(model_m2):
    base_gap = 104.0
    gripper = Gripper(model_m2, base_gap_mm=base_gap)
    p = np.linspace(0, 1.2, 49)
    joints = model_m2.shape(p)
    reach = joints[..., 1] - model_m2.geometry.base_mm[1]  # displacement towards the centre line
    op = gripper.opening(p)
    np.testing.assert_allclose(op.tip_gap_mm, base_gap - 2 * reach[:, -1], atol=1e-9)
    np.testing.assert_allclose(op.narrowest_gap_mm, base_gap - 2 * reach.max(axis=1), atol=1e-9)


def test_pad_thickness_narrows_the_gap(model_m2):
    thin, thick = Gripper(model_m2), Gripper(model_m2, pad_thickness_mm=2.0)
    p = np.array([0.2, 0.7])
    phi_tip = np.deg2rad(model_m2.angles(p)[:, -1])
    expected = thin.opening(p).tip_gap_mm - 2 * 2.0 * np.cos(phi_tip)
    np.testing.assert_allclose(thick.opening(p).tip_gap_mm, expected, atol=1e-9)
    w = float(thick.opening(0.5).tip_gap_mm)
    assert abs(thick.pressure_for_opening(w) - 0.5) < 1e-9


def test_opening_is_vectorised(gripper):
    op = gripper.opening(np.full((3, 4), 0.5))
    assert op.tip_gap_mm.shape == (3, 4) and op.narrowest_gap_mm.shape == (3, 4)
    assert np.ndim(gripper.opening(0.5).tip_gap_mm) == 0


def test_object_size_at_contact_is_the_gap_at_contact(gripper):
    p = np.array([0.25, 0.8])
    np.testing.assert_array_equal(gripper.object_size_at_contact(p), gripper.opening(p).narrowest_gap_mm)


def test_non_monotone_opening_is_refused():
    # a finger whose tip angle rises then falls back: the opening turns inside the range
    coef = np.array([[0.0, 240.0, -200.0]])
    model = dak.DAKModel(coef, make_geometry(1, 40.0), (0.0, 1.2))
    gripper = Gripper(model, base_gap_mm=100.0)
    with pytest.raises(OpeningError, match="not monotone"):
        gripper.pressure_for_opening(80.0)


def test_three_fingers_take_the_narrowest_pair(model_m2):
    left, right = opposed_pair(100.0)
    staggered = Finger((60.0, 15.0), -90.0, -1)  # a second finger on the right, mounted higher and wider
    p = np.array([0.0, 0.6, 1.1])
    three = Gripper(model_m2, fingers=[left, right, staggered]).opening(p)
    pairs = [
        Gripper(model_m2, fingers=f).opening(p).narrowest_gap_mm
        for f in ([left, right], [left, staggered], [right, staggered])
    ]
    np.testing.assert_allclose(three.narrowest_gap_mm, np.minimum.reduce(pairs))
    np.testing.assert_allclose(three.tip_gap_mm, Gripper(model_m2, fingers=[left, right]).opening(p).tip_gap_mm)


def test_opening_band_brackets_the_opening(gripper):
    w, lo, hi = gripper.opening_band([0.3, 0.9])
    np.testing.assert_allclose(w, gripper.opening(np.array([0.3, 0.9])).tip_gap_mm)
    assert np.all(lo < w) and np.all(w < hi)


def test_gripper_needs_two_fingers(model_m2):
    with pytest.raises(ValueError, match="two fingers"):
        Gripper(model_m2, fingers=opposed_pair()[:1])


# -- the fast model paths behind the benchmarks --------------------------------------------------
def test_scalar_shape_matches_array_shape(model_m2):
    for p in np.linspace(0, 1.2, 61):
        np.testing.assert_allclose(model_m2.shape(float(p)), model_m2.shape(np.array([p]))[0], rtol=0, atol=1e-12)


def test_array_shape_is_eq6_exactly(model_m2):
    p = np.random.default_rng(3).uniform(0, 1.2, (5, 11))
    expected = dak.joint_positions(model_m2.angles(p), model_m2.geometry.lengths_array(), model_m2.geometry.base_mm)
    assert np.array_equal(model_m2.shape(p), expected)


def test_scalar_shape_checks_the_range(model_m2):
    with pytest.raises(ValueError, match="NaN"):
        model_m2.shape(float("nan"))
    with pytest.raises(ValueError, match="outside"):
        model_m2.shape(1.25, extrapolate=False)
    with pytest.warns(ExtrapolationWarning):
        model_m2.shape(1.25)


# -- tables for the grasp ------------------------------------------------------------------------
def test_grasp_plan(gripper):
    plan = gripper.grasp_plan({"cherry tomato": 25.0, "plum": 50.0, "melon": 150.0}, clearance_mm=10.0)
    assert list(plan["object"]) == ["cherry tomato", "plum"]
    assert "melon" in plan.attrs["unreachable"] and "outside the reachable" in plan.attrs["unreachable"]["melon"]
    for row in plan.itertuples():
        assert row.approach_pressure_bar == gripper.pressure_for_opening(row.size_mm + 10.0)
        assert row.contact_pressure_bar == gripper.pressure_for_opening(row.size_mm)
        assert row.contact_pressure_low_bar < row.contact_pressure_bar < row.contact_pressure_high_bar
        # the band's edges reach the size exactly at the range's ends (up to the grid's interpolation)
        _, lo, hi = gripper.opening_band(np.array([row.contact_pressure_low_bar, row.contact_pressure_high_bar]))
        assert min(abs(lo[0] - row.size_mm), abs(hi[0] - row.size_mm)) < 0.05
        assert min(abs(lo[1] - row.size_mm), abs(hi[1] - row.size_mm)) < 0.05


def test_grasp_plan_when_the_opening_grows_with_pressure(model_m2):
    """Fingers mounted to bend apart: the opening rises with pressure, which the plan must not assume away."""
    left, right = opposed_pair(20.0)
    apart = Gripper(model_m2, fingers=[Finger(left.base_mm, -90.0, -1), Finger(right.base_mm, -90.0, +1)])
    widths = apart.opening(np.linspace(0, 1.2, 5)).tip_gap_mm
    assert np.all(np.diff(widths) > 0)
    size = float(np.mean(widths[1:3]))
    plan = apart.grasp_plan({"object": size}, clearance_mm=5.0)
    row = plan.iloc[0]
    assert row.approach_pressure_bar > row.contact_pressure_bar  # more opening needs more pressure here
    assert row.contact_pressure_low_bar < row.contact_pressure_bar < row.contact_pressure_high_bar


def test_opening_and_size_tables(gripper):
    p = np.array([0.2, 0.7])
    table = gripper.opening_table(p)
    np.testing.assert_array_equal(table["tip_gap_mm"], gripper.opening(p).tip_gap_mm)
    assert (table["tip_gap_lower_mm"] < table["tip_gap_mm"]).all() and (
        table["tip_gap_mm"] < table["tip_gap_upper_mm"]
    ).all()
    sizes = gripper.size_recognition(p)
    np.testing.assert_array_equal(sizes["object_size_mm"], gripper.object_size_at_contact(p))
    assert list(sizes.columns) == ["contact_pressure_bar", "object_size_mm", "size_lower_mm", "size_upper_mm"]
