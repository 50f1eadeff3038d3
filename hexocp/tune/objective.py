"""The objective of a tuning trial: one number from the paper's four figures, penalties included.

For each training run r (one seed), with the paper's figures of Tables 3, 4 and 6 in degrees,

    f_r = (max|TE_pitch| + max|TE_roll|) + 2 (std_pitch + std_roll)
          + LIMIT_PENALTY  if the run had a joint-limit violation
          + RATE_PENALTY * (share of ticks whose target the rate limiter cut)

and ``f_r = FALL_PENALTY`` if the robot fell. The trial's objective is the mean of ``f_r`` over
the training seeds (never the evaluation seeds).

Why these terms:

* the maxima and the standard deviations are the paper's own measures; the deviations are
  weighted twice because they are about a third of the maxima in every table, so both count
  about equally;
* a fall ends the run early, and its figures until then can look good: it scores
  FALL_PENALTY = 30 deg, above any walking figure (a tilt of 20 deg is a fall);
* a joint past its limit is a cylinder at its stop on the real robot: LIMIT_PENALTY = 5 deg,
  more than the whole spread between the schemes;
* the rate limiter (the URDF velocity limits) is the controller's safety layer. A scheme whose
  targets it cuts on most ticks does not run as designed, though its figures, which already
  include the cut, stay honest. The share is therefore reported for every trial and penalised
  only mildly, RATE_PENALTY = 0.2 deg for a scheme cut on every tick (about a fifth of the sum of
  WV's four figures in Table 4): enough to prefer gains that the drives can follow when the
  figures are close, not enough to outweigh a real difference.
"""

from __future__ import annotations

import numpy as np

from ..control.controller import TickStatus

#: Objective of a run in which the robot fell [deg].
FALL_PENALTY = 30.0
#: Added when a joint went past its limit [deg].
LIMIT_PENALTY = 5.0
#: Added per unit share of rate-limited ticks [deg].
RATE_PENALTY = 0.2
#: The paper's figures, in the order of Tables 3, 4 and 6 [deg].
FIGURES = ("pitch.max_abs_te_deg", "pitch.std_deg", "roll.max_abs_te_deg", "roll.std_deg")


def rate_limited_share(metrics: dict) -> float:
    """Share of a run's ticks whose controller status has RATE_LIMITED [-]."""
    ticks = int(metrics.get("ticks", 0))
    if ticks <= 0:
        return 0.0
    counts = metrics.get("controller_status_counts", {})
    limited = sum(n for s, n in counts.items() if int(s) & TickStatus.RATE_LIMITED)
    return limited / ticks


def run_objective(metrics: dict) -> float:
    """``f_r`` of one run's metrics (module docstring) [deg]."""
    if metrics.get("fell"):
        return FALL_PENALTY
    p_max, p_std, r_max, r_std = (float(metrics[k]) for k in FIGURES)
    f = (p_max + r_max) + 2.0 * (p_std + r_std)
    if int(metrics.get("joint_limit_violations", 0)) > 0:
        f += LIMIT_PENALTY
    return f + RATE_PENALTY * rate_limited_share(metrics)


def trial_objective(runs: list[dict]) -> dict:
    """The trial's objective (mean of ``f_r``) and what the trial log reports of its runs."""
    f = [run_objective(m) for m in runs]
    return {
        "objective": float(np.mean(f)),
        **{k: float(np.mean([m[k] for m in runs])) for k in FIGURES},
        "falls": int(sum(bool(m.get("fell")) for m in runs)),
        "joint_limit_violations": int(sum(int(m.get("joint_limit_violations", 0)) for m in runs)),
        "rate_limited_share": float(np.mean([rate_limited_share(m) for m in runs])),
    }


__all__ = [
    "FALL_PENALTY",
    "FIGURES",
    "LIMIT_PENALTY",
    "RATE_PENALTY",
    "rate_limited_share",
    "run_objective",
    "trial_objective",
]
