"""Eq. 6 and Eq. 7: properties, and Tables 4-7 reproduced."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from dak.core.kinematics import joint_positions, relative_angles

angles_st = arrays(np.float64, st.integers(1, 12), elements=st.floats(-180, 180))


@settings(max_examples=200, deadline=None)
@given(phi=angles_st, data=st.data())
def test_link_lengths_are_kept(phi, data):
    lengths = np.array(data.draw(st.lists(st.floats(0.1, 50), min_size=len(phi), max_size=len(phi))))
    base = data.draw(st.tuples(st.floats(-100, 100), st.floats(-100, 100)))
    joints = joint_positions(phi, lengths, base)
    assert joints.shape == (len(phi) + 1, 2)
    np.testing.assert_allclose(joints[0], base)
    np.testing.assert_allclose(np.linalg.norm(np.diff(joints, axis=0), axis=1), lengths, rtol=1e-9)


@settings(max_examples=200, deadline=None)
@given(q=st.floats(0.5, 40), n=st.integers(2, 12), length=st.floats(1, 20))
def test_equal_relative_angles_put_every_joint_on_one_circle(q, n, length):
    phi = q * np.arange(1, n + 1)
    assert np.allclose(relative_angles(phi), q)
    joints = joint_positions(phi, np.full(n, length))
    # the circumcentre of the first three joints: every other joint is at the same distance
    a, b, c = joints[:3]
    d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    ux = ((a @ a) * (b[1] - c[1]) + (b @ b) * (c[1] - a[1]) + (c @ c) * (a[1] - b[1])) / d
    uy = ((a @ a) * (c[0] - b[0]) + (b @ b) * (a[0] - c[0]) + (c @ c) * (b[0] - a[0])) / d
    radii = np.linalg.norm(joints - [ux, uy], axis=1)
    np.testing.assert_allclose(radii, radii[0], rtol=1e-7)
    # and the radius is the chord relation: l = 2 R sin(q / 2)
    assert radii[0] == pytest.approx(length / (2 * np.sin(np.deg2rad(q) / 2)), rel=1e-7)


@settings(max_examples=100, deadline=None)
@given(n=st.integers(1, 12), base=st.tuples(st.floats(-50, 50), st.floats(-50, 50)))
def test_zero_angles_give_a_straight_line(n, base):
    lengths = np.linspace(1, 3, n)
    joints = joint_positions(np.zeros(n), lengths, base)
    np.testing.assert_allclose(joints[:, 1], base[1])
    np.testing.assert_allclose(joints[:, 0], base[0] + np.r_[0, np.cumsum(lengths)])


def test_broadcasting_over_pressures():
    phi = np.random.default_rng(0).uniform(0, 90, size=(4, 5, 7))
    lengths = np.arange(1, 8, dtype=float)
    joints = joint_positions(phi, lengths, (1.0, 2.0))
    assert joints.shape == (4, 5, 8, 2)
    np.testing.assert_allclose(joints[2, 3], joint_positions(phi[2, 3], lengths, (1.0, 2.0)))


def test_relative_angles_are_eq7():
    np.testing.assert_allclose(relative_angles([[3.0, 5.0, 9.0]]), [[3.0, 2.0, 4.0]])


def test_printed_index_keeps_first_link_horizontal():
    joints = joint_positions([30.0, 60.0], [1.0, 1.0], convention="printed")
    np.testing.assert_allclose(joints[1], [1.0, 0.0])
