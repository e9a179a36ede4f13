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


@pytest.mark.parametrize("kind", ["tip", "narrowest"])
def test_the_ends_of_the_range_and_their_neighbours_invert_on_every_path(gripper, kind):
    """The opening at the range's ends, computed for one pressure or among others, inverts to its pressure.

    The reachable range comes from the table's grid, the opening of one pressure from another call whose last
    digit depends on the CPU's kernels (issue 29: ``p = 1.1999999999999997`` was refused under
    ``OPENBLAS_CORETYPE=Prescott``).
    """
    low, high = gripper.model.pressure_range_bar
    ends = [low, np.nextafter(low, high), np.nextafter(high, low), high]
    column = "tip_gap_mm" if kind == "tip" else "narrowest_gap_mm"
    for p in ends:  # one at a time (0-d) and among others (a grid's rows): two arithmetic paths
        alone = float(getattr(gripper.opening(p), column))
        among = getattr(gripper.opening(np.array([p, 0.5 * (low + high), p])), column)
        assert abs(float(gripper.pressure_for_opening(alone, kind=kind)) - p) <= 1e-9, p
        np.testing.assert_allclose(gripper.pressure_for_opening(among, kind=kind)[[0, 2]], [p, p], atol=1e-9)


def test_a_width_a_hair_outside_the_range_is_its_end_and_a_width_beyond_is_refused(gripper):
    from dak.gripper.inverse import EDGE_MM

    lo, hi = gripper.reachable_range_mm()
    low, high = gripper.model.pressure_range_bar
    at_ends = {lo: high, hi: low} if gripper.pressure_for_opening(lo) > gripper.pressure_for_opening(hi) else {}
    for width, edge in [(lo - 0.5 * EDGE_MM, lo), (hi + 0.5 * EDGE_MM, hi)]:
        assert gripper.pressure_for_opening(width) == gripper.pressure_for_opening(edge)
        assert gripper.pressure_for_opening(np.array([width]))[0] == pytest.approx(gripper.pressure_for_opening(edge))
    assert set(at_ends) == {lo, hi}  # the paper's finger closes as it bends: the smallest opening at the top
    for width in (lo - 10 * EDGE_MM, hi + 10 * EDGE_MM):
        with pytest.raises(OpeningError, match="outside the reachable"):
            gripper.pressure_for_opening(width)
        with pytest.raises(OpeningError, match="outside the reachable"):
            gripper.pressure_for_opening(np.array([width]))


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
        assert f"{lo:.4g}-{hi:.4g} mm" in message and "0-1.2 bar" in message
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


# -- independent computations the gripper's results are checked against ---------------------------
def _hand_angles_and_sd(angles, order: int, p: float) -> tuple[np.ndarray, np.ndarray]:
    """Each angle's least-squares fit at ``p`` and the sd of a new observation, S sqrt(1 + h), by numpy alone."""
    mean, sd = [], []
    for j in sorted(angles["chamber"].unique()):
        sub = angles[angles["chamber"] == j]
        X = np.vander(sub["pressure_bar"].to_numpy(), order + 1, increasing=True)
        y = sub["phi_deg"].to_numpy()
        b, ssr, *_ = np.linalg.lstsq(X, y, rcond=None)
        s2 = float(ssr[0]) / (len(y) - order - 1)
        x = np.vander([p], order + 1, increasing=True)[0]
        h = x @ np.linalg.inv(X.T @ X) @ x
        mean.append(x @ b)
        sd.append(np.sqrt(s2 * (1 + h)))
    return np.array(mean), np.array(sd)


def _hand_fingers(phi_deg: np.ndarray, geometry, base_gap_mm: float = 100.0, tip_error_mm=None) -> np.ndarray:
    """The two opposed fingers' joints in the gripper frame, ``(..., 2, N + 1, 2)``, from Eq. 6 written out here.

    Each finger hangs down from (-+gap/2, 0) and bends towards the other; ``tip_error_mm`` (``(..., N + 1, 2)``,
    in the finger's own frame) moves both fingers alike, mirrored, as one model error would.
    """
    phi = np.deg2rad(np.atleast_2d(phi_deg))
    L = geometry.lengths_array()
    uv = np.concatenate(
        [np.zeros(phi.shape[:-1] + (1, 2)), np.cumsum(np.stack([L * np.cos(phi), L * np.sin(phi)], -1), axis=-2)],
        axis=-2,
    )
    if tip_error_mm is not None:
        uv = uv + tip_error_mm
    u, v = uv[..., 0], uv[..., 1]
    left = np.stack([-base_gap_mm / 2 + v, -u], axis=-1)  # u down (-y), v towards +x
    right = np.stack([base_gap_mm / 2 - v, -u], axis=-1)  # u down, v towards -x
    return np.stack([left, right], axis=-3)


def _point_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point ``(..., P, 2)`` to each segment ``a-b`` ``(..., S, 2)``: ``(..., P, S)``."""
    d = b - a
    rel = points[..., :, None, :] - a[..., None, :, :]
    t = np.clip(np.einsum("...psk,...sk->...ps", rel, d) / np.einsum("...sk,...sk->...s", d, d)[..., None, :], 0, 1)
    return np.linalg.norm(rel - t[..., None] * d[..., None, :, :], axis=-1)


def _hand_narrowest(fingers: np.ndarray) -> np.ndarray:
    """Smallest distance between the two fingers' polylines (no crossing): joint to segment, both ways."""
    a, b = fingers[..., 0, :, :], fingers[..., 1, :, :]
    one = _point_segment(a, b[..., :-1, :], b[..., 1:, :]).min(axis=(-1, -2))
    two = _point_segment(b, a[..., :-1, :], a[..., 1:, :]).min(axis=(-1, -2))
    return np.minimum(one, two)


def _monte_carlo_gaps(
    angles, geometry, p: float, n: int = 40_000, tau_mm: float = 0.0, seed: int = 5, scale: float = 1.0
):
    """Tip and narrowest gaps under angle errors (independent, ``scale`` times their prediction sd) and a shared tip error."""
    mean, sd = _hand_angles_and_sd(angles, 2, p)
    rng = np.random.default_rng(seed)
    phi = mean + scale * sd * rng.standard_normal((n, len(mean)))
    error = None
    if tau_mm:
        error = np.zeros((n, geometry.n_chambers + 1, 2))
        error[:, -1, :] = tau_mm * rng.standard_normal((n, 2))  # the tip's error, as the gripper projects it
    fingers = _hand_fingers(phi, geometry, tip_error_mm=error)
    tip = np.linalg.norm(fingers[:, 0, -1] - fingers[:, 1, -1], axis=-1)
    return tip, _hand_narrowest(fingers)


def test_object_size_at_contact_is_the_narrowest_distance_between_the_fingers(gripper, angles, geometry):
    """Near rest the narrowest gap is between middle joints, once curled between the tips: both computed by hand."""
    for p in (0.0, 0.25, 0.8):  # at rest the fingers lean apart a little: the narrowest gap is then not the tips
        phi, _ = _hand_angles_and_sd(angles, 2, p)
        expected = _hand_narrowest(_hand_fingers(phi, geometry))[0]
        assert float(gripper.object_size_at_contact(p).size_mm) == pytest.approx(expected, abs=1e-9)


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


@pytest.mark.parametrize("p", [0.3, 0.9])
def test_opening_band_is_the_spread_of_the_gap_under_the_angle_errors(gripper, angles, geometry, p):
    """The 95% band's half-width is 1.96 times the tip gap's sd, measured by Monte Carlo on the angle errors."""
    tip, _ = _monte_carlo_gaps(angles, geometry, p)
    w, lo, hi = gripper.opening_band(p)
    phi, _ = _hand_angles_and_sd(angles, 2, p)
    hand = _hand_fingers(phi, geometry)[0]
    assert float(w) == pytest.approx(np.linalg.norm(hand[0, -1] - hand[1, -1]), abs=1e-9)
    assert float(w - lo) == pytest.approx(float(hi - w), rel=1e-12)
    assert float(hi - w) == pytest.approx(1.959964 * tip.std(), rel=0.03)


def test_calibrated_band_adds_the_shape_error_moving_both_fingertips_alike(model_m2, angles, geometry, validation):
    calibrated = dak.with_shape_error(model_m2, validation)
    tau = calibrated.shape_error.sd_mm
    assert tau > 0.5  # large enough that forgetting the term would show
    p = 0.6
    tip, _ = _monte_carlo_gaps(angles, geometry, p, tau_mm=tau)
    w, lo, hi = Gripper(calibrated).opening_band(p)
    assert float(hi - w) == pytest.approx(1.959964 * tip.std(), rel=0.03)


@pytest.mark.parametrize(("p", "scale", "rel"), [(0.8, 1.0, 0.04), (0.0, 0.01, 0.02)])
def test_size_interval_is_the_spread_of_the_narrowest_gap(gripper, angles, geometry, p, scale, rel):
    """``object_size_at_contact(pressure_bar, confidence)`` is first order in the angle errors; Monte Carlo checks it.

    Curled (0.8 bar), the narrowest gap is the tip gap and the first-order band holds at the full angle errors.
    At rest the narrowest gap sits between middle joints and is a minimum over joints, so it is not smooth: at
    the full errors Monte Carlo's spread is about 9% wider than the first-order band. There the gradient
    itself is checked, on errors a hundredth as large, where first order is exact.
    """
    _, narrowest = _monte_carlo_gaps(angles, geometry, p, scale=scale)
    size, lo, hi = gripper.object_size_at_contact(p, confidence=0.95)
    phi, _ = _hand_angles_and_sd(angles, 2, p)
    assert float(size) == pytest.approx(_hand_narrowest(_hand_fingers(phi, geometry))[0], abs=1e-9)
    assert float(hi - size) == pytest.approx(1.959964 * narrowest.std() / scale, rel=rel)


def test_gripper_needs_two_fingers(model_m2):
    with pytest.raises(ValueError, match="two fingers"):
        Gripper(model_m2, fingers=opposed_pair()[:1])


def test_the_tip_gap_is_between_the_fingers_the_gripper_names(model_m2):
    """Three fingers: the fingertip gap is between ``tip_pair``, its inverse too; the narrowest gap is over every pair."""
    fingers = (Finger((0.0, 90.0), -90.0, +1), *opposed_pair(100.0))  # a third finger first, far behind the pair
    gripper, pair = Gripper(model_m2, fingers=fingers, tip_pair=(1, 2)), Gripper(model_m2)
    p = np.array([0.2, 0.7])
    tips = gripper.fingertips(p)
    np.testing.assert_allclose(gripper.opening(p).tip_gap_mm, np.linalg.norm(tips[:, 1] - tips[:, 2], axis=-1))
    np.testing.assert_allclose(gripper.opening(p).tip_gap_mm, pair.opening(p).tip_gap_mm, atol=1e-12)
    assert np.all(gripper.opening(p).narrowest_gap_mm <= pair.opening(p).narrowest_gap_mm + 1e-12)
    assert gripper.pressure_for_opening(40.0) == pytest.approx(pair.pressure_for_opening(40.0), abs=1e-12)
    assert gripper.gap_constants == pair.gap_constants
    with pytest.raises(ValueError, match="tip_pair"):
        Gripper(model_m2, fingers=fingers, tip_pair=(0, 3))


# -- the fast model paths behind the benchmarks --------------------------------------------------
def test_scalar_shape_matches_array_shape(model_m2):
    for p in np.linspace(0, 1.2, 61):
        np.testing.assert_allclose(model_m2.shape(float(p)), model_m2.shape(np.array([p]))[0], rtol=0, atol=1e-12)


def test_array_shape_is_eq6(model_m2):
    """Eq. 6 written out here, link by link, in plain Python: A_i = A_{i-1} + l_i (cos phi_i, sin phi_i)."""
    import math

    p = np.random.default_rng(3).uniform(0, 1.2, (5, 11))
    shapes = model_m2.shape(p)
    lengths, base = model_m2.geometry.lengths_array(), model_m2.geometry.base_mm
    for index in np.ndindex(p.shape):
        x, y = base
        expected = [(x, y)]
        for length, phi in zip(lengths, model_m2.angles(float(p[index]))):
            x, y = x + length * math.cos(math.radians(phi)), y + length * math.sin(math.radians(phi))
            expected.append((x, y))
        np.testing.assert_allclose(shapes[index], expected, rtol=0, atol=1e-12)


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


def test_opening_and_size_tables(gripper, angles, geometry):
    """Every column against the hand computations above: the gaps from Eq. 6, the bands from Monte Carlo."""
    p = np.array([0.2, 0.7])
    table = gripper.opening_table(p)
    sizes = gripper.size_recognition(p)
    assert list(sizes.columns) == ["contact_pressure_bar", "object_size_mm", "size_lower_mm", "size_upper_mm"]
    for k, pressure in enumerate(p):
        phi, _ = _hand_angles_and_sd(angles, 2, pressure)
        hand = _hand_fingers(phi, geometry)[0]
        tip, narrowest = _monte_carlo_gaps(angles, geometry, pressure)
        row, size = table.iloc[k], sizes.iloc[k]
        assert row["tip_gap_mm"] == pytest.approx(np.linalg.norm(hand[0, -1] - hand[1, -1]), abs=1e-9)
        assert row["tip_gap_upper_mm"] - row["tip_gap_mm"] == pytest.approx(1.959964 * tip.std(), rel=0.03)
        assert row["tip_gap_mm"] - row["tip_gap_lower_mm"] == pytest.approx(1.959964 * tip.std(), rel=0.03)
        assert size["object_size_mm"] == pytest.approx(_hand_narrowest(hand[None])[0], abs=1e-9)
        assert size["size_upper_mm"] - size["object_size_mm"] == pytest.approx(1.959964 * narrowest.std(), rel=0.04)


def test_the_smallest_base_gap_is_where_the_opening_stops_turning(model_m2):
    from dak.gripper.gripper import smallest_base_gap_mm

    smallest = smallest_base_gap_mm(model_m2)
    assert 80 < smallest < 100  # the paper's fingers, 100 mm apart by default, do not meet
    assert Gripper(model_m2, base_gap_mm=smallest + 0.05).is_monotone()
    assert not Gripper(model_m2, base_gap_mm=smallest - 0.5).is_monotone()
    with pytest.raises(OpeningError) as info:
        Gripper(model_m2, base_gap_mm=60.0).pressure_for_opening(30.0)
    message = str(info.value)
    assert "not monotone" in message and "at a 60 mm base gap the fingers meet or cross" in message
    assert f"a base gap of {np.ceil(smallest):g} mm or more keeps the opening monotone" in message


def test_a_finger_that_first_bends_outward_by_a_hair_still_inverts_its_narrowest_gap():
    """A fitted b0 a tenth of a degree below zero left the narrowest gap at the bases' distance for the first
    pressures, a plateau the monotonicity check took for a turn: every report on such data lost its gripper."""
    from dak.core.model import DAKModel

    model = DAKModel(np.array([[-0.1, 182.0, -64.0]]), make_geometry(1, 60.0), (0.0, 0.6))
    gripper = Gripper(model, base_gap_mm=130.0)
    low_mm, high_mm = gripper.reachable_range_mm("narrowest")
    assert high_mm == pytest.approx(130.0) and low_mm < 20
    p = np.linspace(0.05, 0.6, 12)
    np.testing.assert_allclose(
        gripper.pressure_for_opening(gripper.opening(p).narrowest_gap_mm, kind="narrowest"), p, atol=1e-6
    )
    assert gripper.pressure_for_opening(high_mm, kind="narrowest") < 0.001  # the plateau's end, at rest
