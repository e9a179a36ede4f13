"""The gripper: openings, their inverse, size at contact, and the fast model paths."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dak
from dak.gripper import Finger, Gripper, OpeningError, opposed_pair
from dak.core.exceptions import ExtrapolationWarning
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


def test_never_returns_a_pressure_outside_the_calibrated_range(gripper):
    lo, hi = gripper.reachable_range_mm()
    p = gripper.pressure_for_opening(np.array([lo, hi]))
    assert p.min() >= 0.0 and p.max() <= 1.2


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
    pairs = [Gripper(model_m2, fingers=f).opening(p).narrowest_gap_mm
             for f in ([left, right], [left, staggered], [right, staggered])]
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
