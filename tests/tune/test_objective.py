"""The tuning objective, computed by hand for made-up runs."""

import pytest

from hexocp.control.controller import TickStatus
from hexocp.tune.objective import (
    FALL_PENALTY,
    LIMIT_PENALTY,
    RATE_PENALTY,
    rate_limited_share,
    run_objective,
    trial_objective,
)

RL = int(TickStatus.RATE_LIMITED)


def metrics(p=(0.5, 0.1), r=(0.8, 0.2), fell=False, limits=0, counts=None, ticks=1000):
    return {
        "pitch.max_abs_te_deg": p[0],
        "pitch.std_deg": p[1],
        "roll.max_abs_te_deg": r[0],
        "roll.std_deg": r[1],
        "fell": fell,
        "joint_limit_violations": limits,
        "controller_status_counts": counts or {},
        "ticks": ticks,
    }


def test_the_figures_and_the_penalties():
    assert run_objective(metrics()) == pytest.approx(0.5 + 0.8 + 2 * (0.1 + 0.2))
    assert run_objective(metrics(fell=True)) == FALL_PENALTY
    assert run_objective(metrics(limits=3)) == pytest.approx(1.9 + LIMIT_PENALTY)
    # 250 ticks with RATE_LIMITED alone and 250 with it among other bits; 100 without it
    counts = {str(RL): 250, str(RL | int(TickStatus.JOINT_LIMIT_CLAMPED)): 250, str(int(TickStatus.DOMAIN_EMPTY)): 100}
    assert rate_limited_share(metrics(counts=counts)) == 0.5
    assert run_objective(metrics(counts=counts)) == pytest.approx(1.9 + 0.5 * RATE_PENALTY)
    assert rate_limited_share(metrics(ticks=0)) == 0.0


def test_a_trial_is_the_mean_over_its_runs():
    runs = [metrics(), metrics(fell=True)]
    out = trial_objective(runs)
    assert out["objective"] == pytest.approx((1.9 + FALL_PENALTY) / 2)
    assert out["falls"] == 1 and out["pitch.max_abs_te_deg"] == pytest.approx(0.5)
