"""Gait scheduler: support masks, phases and events against an independent interval computation."""

import numpy as np
import pytest

from hexocp.exceptions import InvalidInputError, SupportSetError
from hexocp.model.layout import PARAMETERS, WALKING_FIELDS
from hexocp.presets import load_preset
from hexocp.stage2.gait import GaitSpec, gait_function, gait_state

TRIPOD_A, TRIPOD_B = np.array([1, 0, 1, 0, 1, 0], bool), np.array([0, 1, 0, 1, 0, 1], bool)


def params(T=10.0, lam=0.5, dt=0.001):
    base = load_preset("table2").as_dict()
    base.update(T=T, lam=lam, dt=dt)
    return PARAMETERS.pack({f.name: base[f.name] for f in WALKING_FIELDS})


def swing_reference(offsets, t_g, T, lam):
    """Independent reference: leg i swings on [o_i T + k T, o_i T + k T + (1 - lam) T) for k >= 0.

    Returns (swinging mask, time since lift-off) from the explicit list of lift-off instants.
    """
    swinging, since = np.zeros(6, bool), np.zeros(6)
    if t_g <= 0:
        return swinging, since
    for i, o in enumerate(offsets):
        k = np.arange(-1, int(t_g / T) + 2)
        starts = (o + k) * T
        starts = starts[(starts >= 0) & (starts <= t_g)]
        if starts.size and t_g - starts.max() < (1 - lam) * T:
            swinging[i], since[i] = True, t_g - starts.max()
    return swinging, since


def test_tripod_has_exactly_three_support_legs(rng):
    """Tripod, lam = 0.5: {1,3,5} and {2,4,6} alternate, exactly 3 support legs at random times and
    at the switching instants t = k T/2 (half-open phases: the landing group already supports)."""
    f = gait_function()
    p = params()
    times = np.r_[rng.uniform(1e-6, 40.0, 500), np.arange(1, 9) * 5.0]
    for t in times:
        support = np.asarray(f(t, p)[0]).ravel().astype(bool)
        assert support.sum() == 3, t
        assert np.array_equal(support, TRIPOD_A) or np.array_equal(support, TRIPOD_B)
        swinging, _ = swing_reference(GaitSpec().offsets, t, 10.0, 0.5)
        np.testing.assert_array_equal(support, ~swinging)
    # the first group to lift is {1,3,5}; at t = 5 s (a switching instant) {1,3,5} has just landed
    assert np.array_equal(np.asarray(f(0.001, p)[0]).ravel().astype(bool), TRIPOD_B)
    assert np.array_equal(np.asarray(f(5.0, p)[0]).ravel().astype(bool), TRIPOD_A)


def test_all_six_legs_down_at_start():
    """At t = 0 the robot stands on six legs; with a start-up delay it stands until the delay ends."""
    assert gait_state(0.0, 10.0, 0.5).n_support == 6
    spec = GaitSpec.tripod(start_delay=1.5)
    for t in (0.0, 0.7, 1.5):
        s = gait_state(t, 10.0, 0.5, spec)
        assert s.n_support == 6 and np.all(s.t_swing == 0) and np.all(s.t_support == t)
    assert gait_state(1.5 + 1e-3, 10.0, 0.5, spec).n_support == 3


@pytest.mark.parametrize(
    ("spec", "lam", "counts"),
    [
        (GaitSpec.tetrapod(), 2 / 3, {4}),
        (GaitSpec.wave(), 5 / 6, {5}),
        (GaitSpec((0.0, 1 / 3, 2 / 3, 0.5, 5 / 6, 1 / 6), name="custom"), 0.75, {4, 5}),
        (GaitSpec.tripod(), 0.6, {3, 6}),
    ],
)
def test_custom_offsets_give_four_and_five_leg_support(spec, lam, counts, rng):
    """Masks, swing times and support times equal the interval reference at random (non-switching)
    times; the support counts occurring are the expected ones and agree with support_counts()."""
    T = 8.0
    seen = set()
    for t in rng.uniform(0.0, 5 * T, 400):
        s = gait_state(t, T, lam, spec)
        swinging, since = swing_reference(spec.offsets, t, T, lam)
        np.testing.assert_array_equal(s.support, ~swinging)
        np.testing.assert_allclose(s.t_swing, since, atol=1e-9)
        assert np.all((s.t_swing >= 0) & (s.t_swing < (1 - lam) * T))
        assert np.all(s.t_support[s.support] < lam * T + 1e-9)
        np.testing.assert_allclose((s.t_support + s.t_swing)[~s.support], s.t_swing[~s.support])
        # phase: 0 at touchdown, lam at lift-off
        np.testing.assert_allclose(s.phase[~s.support], lam + s.t_swing[~s.support] / T, atol=1e-12)
        seen.add(s.n_support)
    assert seen == counts
    assert spec.support_counts(lam) == (min(counts), max(counts))


def test_events_flag_each_liftoff_and_touchdown_once_per_cycle():
    """Over two cycles at 1 kHz, each leg lifts off and lands exactly twice, at the reference instants."""
    f = gait_function(GaitSpec.tetrapod())
    T, lam, dt = 6.0, 2 / 3, 0.001
    p = params(T, lam, dt)
    F = f.map(int(2 * T / dt))
    ticks = np.arange(1, int(2 * T / dt) + 1) * dt
    out = F(ticks[None, :], np.tile(p[:, None], (1, ticks.size)))
    liftoff, touchdown = np.asarray(out[4]), np.asarray(out[5])
    offsets = np.array(GaitSpec.tetrapod().offsets)
    for i in range(6):
        lift_t = ticks[liftoff[i] > 0.5]
        down_t = ticks[touchdown[i] > 0.5]
        assert lift_t.size == 2 and down_t.size == 2
        expected_lift = np.sort(np.r_[offsets[i] * T, offsets[i] * T + T])
        expected_lift = np.where(expected_lift == 0, dt, expected_lift)  # standing at t = 0
        np.testing.assert_allclose(lift_t, expected_lift, atol=dt + 1e-9)
        np.testing.assert_allclose(down_t, expected_lift + (1 - lam) * T, atol=dt + 1e-9)


def test_invalid_parameters_give_status_and_standing():
    f = gait_function()
    for T, lam, t in ((np.nan, 0.5, 3.0), (10.0, 1.0, 3.0), (0.0, 0.5, 3.0), (10.0, 0.5, np.inf)):
        out = [np.asarray(x).ravel() for x in f(t, params(T, lam))]
        assert out[6][0] == 1
        np.testing.assert_array_equal(out[0], np.ones(6))
        for x in out:
            assert np.all(np.isfinite(x))


def test_numeric_and_spec_validation():
    with pytest.raises(InvalidInputError, match=r"lambda = 1\.2 must lie in \(0, 1\)"):
        gait_state(1.0, 10.0, 1.2)
    with pytest.raises(InvalidInputError, match=r"T = -1\.0 s"):
        gait_state(1.0, -1.0, 0.5)
    with pytest.raises(InvalidInputError, match=r"offsets\[leg 3\] = 1\.0 must lie in \[0, 1\)"):
        GaitSpec((0, 0.5, 1.0, 0.5, 0, 0.5))
    with pytest.raises(InvalidInputError, match=r"needs 6 values"):
        GaitSpec((0, 0.5))
    with pytest.raises(InvalidInputError, match=r"start_delay = -1\.0"):
        GaitSpec.tripod(start_delay=-1.0)
    with pytest.raises(SupportSetError, match=r"lambda = 0\.4 has only 0 support legs"):
        GaitSpec.tripod().check(0.4)
    GaitSpec.tripod().check(0.5)
