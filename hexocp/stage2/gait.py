"""Gait scheduler: support mask and leg phases from the cycle time T and duty factor lambda.

Convention (all times in [s]):

* gait time ``t_g = t - start_delay``, where t is the controller's gait clock (0 at start-up);
* while ``t_g <= 0`` the robot stands: every leg supports (so at t = 0 all six legs are down);
* leg i lifts off at ``t_g = offset_i T`` (mod T): its phase is
  ``phi_i = frac(t_g / T - offset_i + lambda)`` in [0, 1), with phi = 0 at touchdown and
  phi = lambda at lift-off;
* the leg **supports while phi_i < lambda** and **swings for phi_i in [lambda, 1)** (half-open
  intervals: at a switching instant the lifting leg already swings and the landing leg already
  supports);
* time in the swing ``t_swing = (phi_i - lambda) T in [0, t3)``, ``t3 = (1 - lambda) T`` (Eq. 25);
  time in the support ``t_support = min(phi_i T, t) in [0, lambda T)`` (since touchdown, or since
  start-up if that is later); each is 0 in the other phase;
* while standing, ``phase = 0``, ``t_swing = 0`` and ``t_support = max(t, 0)``;
* a leg whose scheduled swing began before the start (possible with custom offsets) keeps standing
  until its first lift-off after the start, so every swing starts at t_swing = 0.

The tripod (default) lifts legs {1, 3, 5} at t_g = 0 and {2, 4, 6} half a cycle later. With
lambda = 0.5 and the half-open intervals exactly three legs support at every instant, the
switching instants included (up to the rounding of t/T there). Other offsets give 4- and 5-leg
support states (:meth:`GaitSpec.tetrapod`, :meth:`GaitSpec.wave`, or any six values).

Start-up: the first lifting group starts from wherever its feet stand. If all feet stand at the
nominal stance, the other group then supports for a full lambda T before its first lift-off and
travels a whole step S_x (not S_x/2) behind the stance: the controller should move the body at
half speed until that first lift-off, or start from the steady-state stance.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..exceptions import InvalidInputError, SupportSetError
from ..model.kinematics import is_finite
from ..model.layout import PARAMETERS

N_LEGS = 6
#: T below this is treated as invalid by the symbolic form [s].
T_FLOOR = 1e-6
#: Rounding tolerance, as a fraction of T, when testing that a lift-off lies after the start [-].
LIFTOFF_TOL = 1e-9


@dataclass(frozen=True)
class GaitSpec:
    """Lift-off offsets of the six legs.

    Attributes:
        offsets: lift-off instant of each leg as a fraction of the cycle, in [0, 1) (legs 1..6).
        start_delay: standing time before the first lift-off [s], >= 0.
        name: a label.
    """

    offsets: tuple[float, ...] = (0.0, 0.5, 0.0, 0.5, 0.0, 0.5)
    start_delay: float = 0.0
    name: str = "tripod"

    def __post_init__(self):
        offsets = tuple(float(o) for o in self.offsets)
        if len(offsets) != N_LEGS:
            raise InvalidInputError(f"GaitSpec.offsets needs {N_LEGS} values, got {len(offsets)}")
        for i, o in enumerate(offsets):
            if not (np.isfinite(o) and 0.0 <= o < 1.0):
                raise InvalidInputError(f"GaitSpec.offsets[leg {i + 1}] = {o} must lie in [0, 1)")
        delay = float(self.start_delay)
        if not (np.isfinite(delay) and delay >= 0.0):
            raise InvalidInputError(f"GaitSpec.start_delay = {delay} s must be finite and >= 0")
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "start_delay", delay)

    @classmethod
    def tripod(cls, start_delay: float = 0.0) -> GaitSpec:
        """Legs {1, 3, 5} and {2, 4, 6} half a cycle apart (use lambda >= 0.5)."""
        return cls((0.0, 0.5, 0.0, 0.5, 0.0, 0.5), start_delay, "tripod")

    @classmethod
    def tetrapod(cls, start_delay: float = 0.0) -> GaitSpec:
        """Pairs {1, 5}, {2, 6}, {3, 4} a third of a cycle apart (4 support legs at lambda = 2/3)."""
        return cls((0.0, 1 / 3, 2 / 3, 2 / 3, 0.0, 1 / 3), start_delay, "tetrapod")

    @classmethod
    def wave(cls, start_delay: float = 0.0) -> GaitSpec:
        """One leg at a time, rear to front on each side (5 support legs at lambda = 5/6)."""
        return cls((2 / 6, 1 / 6, 0.0, 5 / 6, 4 / 6, 3 / 6), start_delay, "wave")

    def support_counts(self, lam: float) -> tuple[int, int]:
        """(min, max) number of support legs over a cycle, after the start-up."""
        lam = _check_lam(lam)
        events = np.sort(np.mod(np.r_[self.offsets, np.add(self.offsets, 1 - lam)], 1.0))
        events = events[np.r_[True, np.diff(events) > 1e-9]]  # coinciding switches count once
        if events.size > 1 and events[0] + 1.0 - events[-1] < 1e-9:
            events = events[:-1]
        mids = 0.5 * (events + np.r_[events[1:], events[0] + 1.0])
        counts = [int(np.sum(_support_numpy(self.offsets, m, lam))) for m in mids]
        return min(counts), max(counts)

    def check(self, lam: float) -> None:
        """Raise :class:`SupportSetError` if fewer than 3 legs ever support at duty factor lam."""
        lo, _ = self.support_counts(lam)
        if lo < 3:
            raise SupportSetError(
                f"gait {self.name!r} with lambda = {lam} has only {lo} support legs at times: at least 3 are needed"
            )


def _check_lam(lam) -> float:
    lam = float(lam)
    if not (np.isfinite(lam) and 0.0 < lam < 1.0):
        raise InvalidInputError(f"duty factor lambda = {lam} must lie in (0, 1)")
    return lam


def _support_numpy(offsets, cycle_fraction, lam):
    phi = np.mod(cycle_fraction - np.asarray(offsets) + lam, 1.0)
    return phi < lam


def gait_expr(spec: GaitSpec, t, T, lam):
    """Symbolic gait state at gait clock ``t`` [s] for cycle time T [s] and duty factor lam.

    Returns:
        dict of (6, 1) expressions ``support`` (1/0), ``phase`` [-], ``t_swing`` [s],
        ``t_support`` [s], and the scalar ``status`` (0 OK; 1 if t, T or lam is not finite,
        T <= 0, or lam not in (0, 1): then every leg supports and the phases are 0).
    """
    valid = ca.logic_and(ca.logic_and(is_finite(ca.vertcat(t, T, lam)), T > T_FLOOR), ca.logic_and(lam > 0, lam < 1))
    T_s = ca.if_else(valid, T, 1.0)
    lam_s = ca.if_else(valid, lam, 0.5)
    t_s = ca.if_else(valid, t, 0.0)
    t_g = t_s - spec.start_delay
    walking = ca.logic_and(valid, t_g > 0)
    x = t_g / T_s - ca.DM(spec.offsets) + lam_s
    phi = x - ca.floor(x)
    phi = ca.fmin(ca.fmax(phi, 0.0), 1.0 - 1e-15)  # frac in [0, 1) despite rounding
    scheduled = phi >= lam_s  # in the swing part of the periodic schedule
    since_liftoff = (phi - lam_s) * T_s
    # a swing whose lift-off lies before the start never began: the leg keeps standing
    began = since_liftoff <= t_g + LIFTOFF_TOL * T_s
    swing = ca.vertcat(*[ca.logic_and(walking, ca.logic_and(scheduled[i], began[i])) for i in range(N_LEGS)])
    t_clock = ca.fmax(t_s, 0)
    support = ca.vertcat(*[ca.if_else(swing[i], 0, 1) for i in range(N_LEGS)])
    phase = ca.vertcat(*[ca.if_else(walking, phi[i], 0) for i in range(N_LEGS)])
    t_swing = ca.vertcat(*[ca.if_else(swing[i], since_liftoff[i], 0) for i in range(N_LEGS)])
    t_support = ca.vertcat(
        *[
            ca.if_else(
                swing[i], 0, ca.if_else(ca.logic_and(walking, phi[i] < lam_s), ca.fmin(phi[i] * T_s, t_clock), t_clock)
            )
            for i in range(N_LEGS)
        ]
    )
    return {
        "support": support,
        "phase": phase,
        "t_swing": t_swing,
        "t_support": t_support,
        "status": ca.if_else(valid, 0, 1),
    }


def events_expr(spec: GaitSpec, t, dt, T, lam):
    """Symbolic ``(liftoff, touchdown)`` (6, 1) flags: the leg changed state between ``t - dt`` and ``t``."""
    now = gait_expr(spec, t, T, lam)["support"]
    before = gait_expr(spec, t - dt, T, lam)["support"]
    liftoff = ca.vertcat(*[ca.logic_and(before[i] > 0.5, now[i] < 0.5) for i in range(N_LEGS)])
    touchdown = ca.vertcat(*[ca.logic_and(before[i] < 0.5, now[i] > 0.5) for i in range(N_LEGS)])
    return liftoff, touchdown


def gait_function(spec: GaitSpec | None = None) -> ca.Function:
    """``gait(t, params) -> support[6], phase[6], t_swing[6], t_support[6], liftoff[6], touchdown[6], status``.

    ``t`` is the gait clock [s]; T, lam and dt are read from the PARAMETERS layout. ``liftoff`` /
    ``touchdown`` are 1 at the first tick of a swing / support phase (state change since t - dt).
    """
    spec = spec or GaitSpec()
    t = ca.SX.sym("t")
    params = ca.SX.sym("params", PARAMETERS.size)
    T, lam, dt = (PARAMETERS.get(params, n) for n in ("T", "lam", "dt"))
    g = gait_expr(spec, t, T, lam)
    liftoff, touchdown = events_expr(spec, t, dt, T, lam)
    names = ["support", "phase", "t_swing", "t_support", "liftoff", "touchdown", "status"]
    outs = [g["support"], g["phase"], g["t_swing"], g["t_support"], liftoff, touchdown, g["status"]]
    return ca.Function(f"gait_{spec.name}", [t, params], outs, ["t", "params"], names)


@dataclass(frozen=True)
class GaitState:
    """Numeric gait state at one instant (arrays of 6, legs 1..6)."""

    t: float
    support: np.ndarray
    phase: np.ndarray
    t_swing: np.ndarray
    t_support: np.ndarray

    @property
    def n_support(self) -> int:
        return int(np.sum(self.support))


_FUNCTIONS: dict[GaitSpec, ca.Function] = {}


def _state_function(spec: GaitSpec) -> ca.Function:
    if spec not in _FUNCTIONS:
        t, T, lam = ca.SX.sym("t"), ca.SX.sym("T"), ca.SX.sym("lam")
        g = gait_expr(spec, t, T, lam)
        _FUNCTIONS[spec] = ca.Function(
            "gait_state", [t, T, lam], [g["support"], g["phase"], g["t_swing"], g["t_support"]]
        )
    return _FUNCTIONS[spec]


def gait_state(t: float, T: float, lam: float, spec: GaitSpec | None = None) -> GaitState:
    """Numeric gait state at gait clock ``t`` [s].

    Raises:
        InvalidInputError: t not finite, T <= 0, or lam not in (0, 1), naming the value and limit.
    """
    spec = spec or GaitSpec()
    t, T = float(t), float(T)
    if not np.isfinite(t):
        raise InvalidInputError(f"gait clock t = {t} s is not finite")
    if not (np.isfinite(T) and T > 0):
        raise InvalidInputError(f"cycle time T = {T} s must be finite and > 0")
    lam = _check_lam(lam)
    support, phase, t_sw, t_st = (np.asarray(v).ravel() for v in _state_function(spec)(t, T, lam))
    return GaitState(t, support.astype(bool), phase, t_sw, t_st)


__all__ = [
    "GaitSpec",
    "GaitState",
    "events_expr",
    "gait_expr",
    "gait_function",
    "gait_state",
]
