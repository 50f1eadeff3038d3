"""The paper's balance metrics, from a recorded time series (Section 4, Tables 3, 4 and 6).

For pitch and for roll, after a settling time (default :data:`DEFAULT_SETTLE_TIME`, 2 s, which
leaves out the start-up transient):

* ``max_abs_te_deg``: the maximum absolute tracking error ``max |angle - reference|`` [deg];
* ``std_deg``: the standard deviation of the tracking error ``angle - reference``
  (population form, ``ddof = 0``) [deg]. With the constant references of the paper's experiments
  (zero pitch and roll) this is the standard deviation of the angle itself, as tabulated there;
  with a varying reference it does not count the commanded motion as a fluctuation.

Samples are taken as they come (one per control tick in the simulation, so uniformly in time).
Angles enter in radians, as everywhere in the API; the results are in degrees, as in the paper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exceptions import InvalidInputError

#: Default settling time left out of the metrics [s].
DEFAULT_SETTLE_TIME = 2.0


@dataclass(frozen=True)
class AxisMetrics:
    """Metrics of one attitude angle.

    Attributes:
        max_abs_te_deg: maximum absolute tracking error [deg].
        std_deg: standard deviation of the tracking error [deg].
        samples: number of samples used (after the settling time).
    """

    max_abs_te_deg: float
    std_deg: float
    samples: int


def _series(name, values, n=None) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim == 0 and n is not None:
        arr = np.full(n, float(arr))
    if arr.ndim != 1 or (n is not None and arr.size != n):
        want = f"({n},)" if n is not None else "1-D"
        raise InvalidInputError(f"{name} must be a scalar or an array of shape {want}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise InvalidInputError(f"{name}[{bad}] = {arr[bad]} is not finite")
    return arr


def tracking_metrics(time, angle, reference=0.0, settle_time: float = DEFAULT_SETTLE_TIME) -> AxisMetrics:
    """Maximum absolute tracking error and standard deviation of one angle, after ``settle_time``.

    Args:
        time: sample times (N,), increasing [s].
        angle: the measured angle (N,) [rad].
        reference: the desired angle, a scalar or (N,) [rad].
        settle_time: samples with ``time < time[0] + settle_time`` are left out [s], >= 0.

    Raises:
        InvalidInputError: shapes differ, a value is not finite, time does not increase, or
            fewer than two samples remain after the settling time.
    """
    t = _series("time", time)
    a = _series("angle", angle, t.size)
    r = _series("reference", reference, t.size)
    if t.size > 1 and not np.all(np.diff(t) > 0):
        bad = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise InvalidInputError(f"time must increase: time[{bad + 1}] = {t[bad + 1]} <= time[{bad}] = {t[bad]}")
    if not (math.isfinite(settle_time) and settle_time >= 0):
        raise InvalidInputError(f"settle_time={settle_time} s must be a finite number >= 0")
    keep = t >= (t[0] if t.size else 0.0) + settle_time
    if np.count_nonzero(keep) < 2:
        span = t[-1] - t[0] if t.size else 0.0
        raise InvalidInputError(
            f"fewer than 2 samples after settle_time={settle_time} s: the series spans {span} s with {t.size} samples"
        )
    err = np.degrees(a[keep] - r[keep])
    return AxisMetrics(float(np.max(np.abs(err))), float(np.std(err)), int(np.count_nonzero(keep)))


def summarize(
    time,
    pitch,
    roll,
    pitch_reference=0.0,
    roll_reference=0.0,
    settle_time: float = DEFAULT_SETTLE_TIME,
    fell: bool = False,
    joint_limit_violations: int = 0,
    real_time_factor: float = float("nan"),
) -> dict:
    """Summary of one run, with the keys of the experiment reports.

    Args:
        time: sample times (N,) [s].
        pitch: measured pitch (N,) [rad].
        roll: measured roll (N,) [rad].
        pitch_reference: desired pitch, scalar or (N,) [rad].
        roll_reference: desired roll, scalar or (N,) [rad].
        settle_time: left out at the start [s].
        fell: whether the robot fell.
        joint_limit_violations: ticks with a joint beyond its limit.
        real_time_factor: simulated over wall-clock time.

    Returns:
        ``{"pitch.max_abs_te_deg", "pitch.std_deg", "roll.max_abs_te_deg", "roll.std_deg",
        "fell", "joint_limit_violations", "real_time_factor", "settle_time", "samples"}``.
    """
    p = tracking_metrics(time, pitch, pitch_reference, settle_time)
    r = tracking_metrics(time, roll, roll_reference, settle_time)
    if (
        isinstance(joint_limit_violations, bool)
        or int(joint_limit_violations) != joint_limit_violations
        or joint_limit_violations < 0
    ):
        raise InvalidInputError(f"joint_limit_violations={joint_limit_violations!r} must be an integer >= 0")
    return {
        "pitch.max_abs_te_deg": p.max_abs_te_deg,
        "pitch.std_deg": p.std_deg,
        "roll.max_abs_te_deg": r.max_abs_te_deg,
        "roll.std_deg": r.std_deg,
        "fell": bool(fell),
        "joint_limit_violations": int(joint_limit_violations),
        "real_time_factor": float(real_time_factor),
        "settle_time": float(settle_time),
        "samples": p.samples,
    }


__all__ = ["DEFAULT_SETTLE_TIME", "AxisMetrics", "summarize", "tracking_metrics"]
