"""The control tick: one pure CasADi Function ``(memory, sensors, parameters) -> (memory', J, status)``.

This is DESIGN.md's data flow of one tick, for the schemes WO (no attitude regulation, body-frame
swing) and WT (the paper's method):

1. gait (``hexocp.stage2.gait``): support mask and swing times at the new gait clock ``t + dt``;
2. a new **adjustment cycle** starts when the previous one has run for T_r, when the support set
   changes (a lift-off or a touchdown), and on the first tick; WT also starts one, of
   ``min(T_r, replan_T_r)``, when the attitude drifts from its plan by more than ``replan_residual``
   (a hexocp rule, off in the ``paper`` variant; the plan then starts from the commanded rates, not
   the measured ones). At a cycle start
   (:func:`cycle_start_expr`, computed only on those ticks through a CasADi ``Switch``):

   * the world frame W is laid at the body: yaw 0 along the heading, ``tau_ini = [0, pitch, roll]``
     from the IMU, and the support feet are anchored in W (Eq. 41) from the last *commanded* joints
     (so the command stays continuous; the measured joints on the first tick);
   * WT: the support plane is fitted through the support feet placed with the measured joints and
     IMU attitude, and the slope angles (Eqs. 20-21) are kept if good, else the last good ones;
     the adjustable domain (Eqs. 9-17 as in ERRATA.md), the Eq. (18) clamp, and the combined-axis
     and whole-trajectory scaling of ``hexocp.stage1.domain.safe_target_function`` give the end attitude,
     and Eq. (8) the coefficients of the attitude polynomial;
   * WO: the attitude is held (a constant polynomial at ``tau_ini``) and the body moves along its own
     x-y plane, so the support feet slide backwards in C at the body speed;
   * legs that lift off at this tick get their swing polynomial (Eqs. 22-37; WT in the slope frame,
     WO in the body frame);

3. every tick: the planned attitude (Eqs. 4-6), the body displacement (Eqs. 39-40), the support
   feet (Eq. 42), the swing feet (Eq. 38), then the **correction hook** (see below), then the
   inverse kinematics (Eq. 2, corrected) and the safety layer. Swing feet touch down through
   three hexocp rules (parameters, see below): an early-touchdown hold at ``touchdown_force``, a
   downward search of a held foot that lost its contact (``release_force``, ``release_speed``), and
   for WT a search below the planned touchdown point over the end of the swing (``search_depth``).
   In the ``paper`` variant all three are off and a swing foot ends at its planned point.

**Rules as parameters.** Every rule that the paper does not state is a runtime field of the
parameter vector (:data:`hexocp.model.layout.RULE_FIELDS`, after the walking parameters), so that
the generated C switches between the variants ``paper`` and ``hexocp``
(robot_description/variants.toml, :func:`hexocp.presets.load_variant`) without regeneration. A
value outside its field's bounds is clamped into them and raises ``PARAM_INVALID``. The module
constants below are the ``hexocp`` values (the fields' defaults), with the reasons for them.

**Correction hook.** The tick is split into :func:`plan_function` (memory, sensors, parameters ->
memory', feet targets C_P[18], status) and :func:`finish_function` (memory', C_P[18] + dC_P[18],
status -> memory'', J[18], status). WO and WT add nothing (``dC_P = 0``) and are composed into one
Function by :func:`step_function`. The WF / WV schemes (force distribution + foot impedance, virtual
model) compute ``dC_P`` between the two halves, from the sensors' foot forces and the attitude.

**Safety layer.** A non-finite sensor value, or an inverse kinematics that fails (unreachable foot),
holds the last safe command and freezes the memory (the robot stops). A target outside a joint
limit is clamped into the limits. Every target is rate limited to ``Jdot_max dt`` per tick. The
status is a bit set (:class:`TickStatus`); :data:`ERROR_BITS` are the ones that mean "not ok".

**Start-up.** With all six feet at the stance, the group that supports first would travel a whole
step S_x behind the stance before its first lift-off (beyond the Jx limit for Table 2). The body
therefore moves at ``startup_speed`` (0.5 in ``hexocp``; 1 = off in ``paper``) during the first
support phase (``t < lam T``), after which the feet are in their steady-state positions.

Units: [m], [s], [rad]; vectors are leg-major 18-vectors; angles ``[yaw, pitch, roll]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntFlag
from functools import cached_property

import casadi as ca
import numpy as np

from ..exceptions import InvalidInputError
from ..model import kinematics
from ..model.layout import PARAMETERS, RULE_FIELDS, SENSORS, Field, VectorLayout
from ..presets import parameter_vector, variant_of
from ..stage1 import attitude, domain
from ..stage1.attitude_ocp import AttitudeOCPSpec
from ..stage2 import gait, support, swing, terrain
from . import scheme_table
from .plans import plan_of

N_LEGS = 6
#: (hexocp values; the runtime parameters are the PARAMETERS fields of the same meaning.)
#:
#: Time constant of the first-order low-pass filter on the IMU attitude [s], used for the initial
#: attitude of each adjustment cycle (Eqs. 7, 41) and for the swing transform (Eqs. 26, 38). The
#: feet hang 1.3 m below the body, so an attitude noise of 0.05 deg moves a foot by 1.1 mm, more
#: than the 0.32 mm a Jz cylinder may move in one tick, and WT would "correct" the noise of each
#: cycle's first sample; 50 ms cuts white noise about 10 times and lags a 1 Hz sway by 17 deg.
ATTITUDE_FILTER_TIME = PARAMETERS.default("attitude_filter_time")
#: Time constant of the low-pass filters on the IMU attitude rates and accelerations that start each
#: adjustment cycle (Eqs. 7-8: vtau_ini, atau_ini) [s]. The accelerations of a 2.5 t body come from
#: differentiated gyro signals: with the simulated IMU (gyro noise 0.2 deg/s) the raw atau has a
#: standard deviation of 23 deg/s^2, i.e. A = atau T_r^2 = 28 deg at T_r = 1.1 s, and Eq. (8) turns
#: that into planned excursions of about 0.3 deg. 0.1 s cuts the noise about 3 times.
RATE_FILTER_TIME = PARAMETERS.default("rate_filter_time")
#: Foot force [N] above which a descending swing foot (second half of its swing) counts as landed
#: early: it stops descending (its height in its slope frame is held) but keeps its planned x and y
#: until its scheduled touchdown, so that it still lands where the next support phase needs it
#: (stopping it altogether left it up to 0.2 m behind, beyond the Jx stroke before its lift-off). About half of a
#: tripod foot's share of the weight (8.2 kN), so that a foot meeting soft ground a little before
#: its planned depth still completes its descent, and 130 times the force sensors' noise (30 N).
#: This is a hexocp addition, the same for every scheme: without it a position-controlled swing
#: foot that meets a plate early keeps pushing down along its planned path and lifts the 2.5 t
#: body (with up to the 40 kN cylinder force), which hides every scheme's attitude regulation.
#: (Measured on ``soft``, 20 s, seed 0: thresholds of 0.4, 2 and 4 kN; 4 kN gave the smallest
#: errors for both WO and WT.)
TOUCHDOWN_FORCE = PARAMETERS.default("touchdown_force")
#: Foot force [N] below which a held swing foot (see TOUCHDOWN_FORCE) counts as having lost its
#: contact, for example when its planned x, y carried it off the edge of a plate: it then searches
#: downwards again at SEARCH_SPEED until it carries this force. Without it a foot held on a plate
#: edge walked off the edge and ended its swing in the air, up to 60 mm above the ground (seed 4 of
#: ``soft``: the body rolled 1.6 deg onto it after the tripod exchange, under WO and WT alike).
TOUCHDOWN_RELEASE_FORCE = PARAMETERS.default("release_force")
#: Depth below its planned touchdown point to which a swing foot keeps searching for the ground [m],
#: over the last SEARCH_FRACTION of its swing (a smoothstep added to the planned height, so the
#: foot still arrives with zero vertical speed). The planned touchdown lies on the support plane
#: (WT) or at the stance height in the body frame (WO); over plates of 0.02 m the ground under a
#: foot can be up to three plates (0.06 m) lower than that plane. A foot that meets the ground
#: before is held there by the early-touchdown rule, so on even ground nothing changes but the
#: moment of contact. Without it a foot that ended its swing above the ground left its tripod on
#: two feet at the exchange (seed 0 of ``soft``: 1.0 deg of roll in 0.4 s). WT only: it is part of
#: WT's terrain-adapted swing (Stage 2). WO keeps the paper's body-frame swing, with no terrain
#: adaptation: with the search, WO no longer showed the early landing of Fig. 6 on ``slope``
#: (pitch max |TE| 1.9 -> 0.8 deg), which is what WO is there to show.
SEARCH_DEPTH = PARAMETERS.default("search_depth")
#: Fraction of the swing time over which the search of SEARCH_DEPTH is added [-].
SEARCH_FRACTION = PARAMETERS.default("search_fraction")
#: Peak speed of that added descent [m/s]: a shorter swing searches less deep (search_depth).
SEARCH_PEAK_SPEED = PARAMETERS.default("search_peak_speed")
#: Downward speed of a held foot that lost its contact [m/s] (0.1 mm per 1 ms tick).
SEARCH_SPEED = PARAMETERS.default("release_speed")
#: WT: an adjustment cycle also starts early when the attitude drifts away from its plan: when the
#: filtered residual ``tau_IMU - tau_plan`` (memory ``tau_bias``, ATTITUDE_FILTER_TIME) of pitch or
#: roll exceeds this bound [rad], once the cycle has run REPLAN_MIN_TIME. The paper replans every
#: T_r only, so a tilt that the terrain causes inside a cycle (a tripod sinking into the foam as it
#: takes the load after an exchange, up to 0.65 deg within 0.5 s) waits up to T_r for its
#: correction; replanning from the IMU state (Eqs. 7-8) at once corrects it within the same
#: adjustment time. The bound is about 7 times the filtered residual's noise with the simulated IMU.
REPLAN_RESIDUAL = PARAMETERS.default("replan_residual")
#: Shortest adjustment cycle that a drift may cut short [s].
REPLAN_MIN_TIME = PARAMETERS.default("replan_min_time")
#: Adjustment time of a cycle that a drift started [s] (T_r if that is shorter): the correction
#: of a drift is small, and Eq. (8)'s polynomial over the full T_r = 1.1 s of Table 2 starts so
#: slowly (10 u^3) that it removes under 1 % of the error before the next drift restart.
REPLAN_T_R = PARAMETERS.default("replan_T_r")
#: Base schemes of this module (hexocp.control.scheme_table); the corrected schemes are built on them.
BASE_SCHEMES = scheme_table.BASE_SCHEMES
#: Stage 1 of a plan: ``"paper"`` (domain, Eq. 18 clamp, safe target) or ``"ocp"`` (hexocp.stage1.attitude_ocp).
ATTITUDE_MODES = scheme_table.STAGE1
#: The attitude OCP that Stage 1 ``"ocp"`` solves at every cycle start (see hexocp.stage1.attitude_ocp):
#: N = 4 samples and the KS Gauss-Newton Hessian (half the work per iteration of N = 8), with the
#: velocity bound at the samples lowered to 0.80 Jdot_max. Between 4 samples the rate of an optimum
#: (several samples on the bound) rose up to 16 % above the samples' value: with 0.92 one of 119
#: random optima reached 1.064 Jdot_max on a 10x denser grid, with 0.85 exactly 1.0, with 0.80 at
#: most 0.931 (194 optima). The iteration cap bounds the cycle-start tick.
ATTITUDE_OCP_SPEC = AttitudeOCPSpec(N=4, velocity_factor=0.80, hessian="gauss-newton", max_iter=20)


class TickStatus(IntFlag):
    """Bits of the tick status (0 = ok)."""

    SENSOR_NONFINITE = 1  #: NaN/inf in the IMU or joint sensors: command held, memory frozen
    PARAM_INVALID = 2  #: a parameter was out of range (T_r into Eq. 19, bad gait values, a rule into its bounds)
    DOMAIN_EMPTY = 4  #: the adjustable domain is empty at this cycle's start: attitude held
    SLOPE_DEGENERATE = 8  #: support plane not fitted (too few / collinear feet): last good plane kept
    IK_FAILED = 16  #: a target foot is unreachable: command held, memory frozen
    JOINT_LIMIT_CLAMPED = 32  #: a target joint was outside its limits and was clamped
    RATE_LIMITED = 64  #: a target joint moved faster than its velocity limit and was rate limited
    SWING_PLAN = 128  #: a swing plan was not ok (non-finite input, bad parameter, steep slope)
    TARGET_SCALED = 256  #: informational: the safe target scaled tau_dir back (ERRATA findings)
    ATTITUDE_OCP_FALLBACK = 4096  #: informational: Stage 1 ``ocp`` did not converge; the paper's clamp was used
    MEMORY_INVALID = 8192  #: memory not finite, or its cycle_status no set of bits: restarted from the sensors


#: Status bits that mean the tick is not ok (TARGET_SCALED is informational).
ERROR_BITS = int((TickStatus(511) | TickStatus.MEMORY_INVALID) & ~TickStatus.TARGET_SCALED)

#: Memory of the controller between ticks.
MEMORY = VectorLayout(
    "memory",
    (
        Field("t", 1, "s", "gait clock of the last tick"),
        Field("initialized", 1, "-", "0 before the first tick"),
        Field("t_r", 1, "s", "time in the current adjustment cycle"),
        Field("T_r", 1, "s", "adjustment time of the current cycle (clamped into Eq. 19)"),
        Field("yaw0", 1, "rad", "IMU yaw at the cycle start (heading of W)"),
        Field("coeffs", 21, "rad/s^k", "attitude polynomial a0..a6 per angle (7x3, column-major), in W"),
        Field("anchors", 18, "m", "world anchors W_P_i0 of the feet (Eq. 41), leg-major"),
        Field("cycle_support", 6, "-", "support mask of the current cycle"),
        Field("slope", 3, "rad", "slope angles of the current cycle [0, beta_S, gamma_S] in W"),
        Field("swing_coeffs", 126, "m", "normalised swing polynomials (7x18, column-major, Eq. 25)"),
        Field("swing_slope", 18, "rad", "slope angles each swing was planned in (at its lift-off), leg-major"),
        Field("t3", 1, "s", "swing duration (1 - lam) T"),
        Field("J_cmd", 18, "m, m, rad", "last commanded actuator coordinates"),
        Field("cycle_status", 1, "-", "TickStatus bits raised at the cycle start"),
        Field("dmin", 3, "rad", "adjustable domain of the cycle, lower (Eq. 16)"),
        Field("dmax", 3, "rad", "adjustable domain of the cycle, upper (Eq. 16)"),
        Field("tau_target", 3, "rad", "end attitude of the cycle's polynomial, in W"),
        Field("tau_estimate", 3, "rad", "attitude estimate: plan + filtered residual (Eqs. 7, 26, 38, 41)"),
        Field("tau_bias", 3, "rad", "low-pass filtered residual IMU attitude - planned attitude"),
        Field("vtau_estimate", 3, "rad/s", "attitude rate estimate: plan + filtered residual (Eq. 7)"),
        Field("vtau_bias", 3, "rad/s", "low-pass filtered residual IMU rate - planned rate"),
        Field("atau_estimate", 3, "rad/s^2", "attitude acceleration estimate: plan + filtered residual (Eq. 7)"),
        Field("atau_bias", 3, "rad/s^2", "low-pass filtered residual IMU acceleration - planned acceleration"),
        Field("held", 6, "-", "1 for a swing foot that met the ground early (it stops descending)"),
        Field("held_z", 6, "m", "height in its slope frame S at which a held swing foot stopped"),
        Field(
            "ocp_status", 1, "-", "Stage 1 'ocp': hexocp.stage1.attitude_ocp.OCPStatus of the cycle start (0 otherwise)"
        ),
        Field("ocp_iterations", 1, "-", "Stage 1 'ocp': SQP iterations of the cycle start (0 otherwise)"),
    ),
)
#: The memory fields written by the attitude estimate (contiguous in MEMORY).
ESTIMATE_FIELDS = ("tau_estimate", "tau_bias", "vtau_estimate", "vtau_bias", "atau_estimate", "atau_bias")


def _legs(flat):
    return ca.reshape(flat, 3, N_LEGS).T


def _flat(legs):
    return ca.vec(legs.T)


def _bit(flag, bit: TickStatus):
    return ca.if_else(flag, int(bit), 0)


def _any(x):
    out = x[0]
    for k in range(1, x.numel()):
        out = ca.logic_or(out, x[k])
    return out


def _support_continuation(c, t3, t):
    """The support motion of a swing foot continued past lift-off: the first three terms
    ``c0 + c1 s + c2 s^2`` of its normalised Eq. (22) polynomial, which are its lift-off position,
    velocity and acceleration (Eqs. 26-27) [m]."""
    s = ca.fmin(ca.fmax(t / ca.fmax(t3, swing.T3_FLOOR), 0.0), 1.0)
    return (c[0, :] + c[1, :] * s + c[2, :] * s**2).T


def search_depth(t3, depth=SEARCH_DEPTH, fraction=SEARCH_FRACTION, peak_speed=SEARCH_PEAK_SPEED):
    """Depth [m] that a WT swing of duration ``t3`` [s] searches below its planned touchdown:
    ``depth`` (parameter ``search_depth``), less for a swing so short that its smoothstep (peak
    speed 1.5 depth / (fraction t3)) would descend faster than ``peak_speed`` (0.06 m for Table 2's
    5 s swing with the hexocp values; 0 with ``depth = 0``)."""
    return ca.fmin(depth, peak_speed * fraction * t3 / 1.5)


def _identity(f):
    return f


def _wrap(angle):
    return ca.atan2(ca.sin(angle), ca.cos(angle))


@dataclass(frozen=True)
class _Symbols:
    mem: ca.SX
    sens: ca.SX
    par: ca.SX


def _symbols() -> _Symbols:
    return _Symbols(
        ca.SX.sym("memory", MEMORY.size), ca.SX.sym("sensors", SENSORS.size), ca.SX.sym("parameters", PARAMETERS.size)
    )


def _sanitised_params(par):
    """Parameters with T_r clamped into Eq. (19), gait values made safe and every rule parameter
    clamped into its bounds; (vector, invalid flag)."""
    p = {f.name: PARAMETERS.get(par, f.name) for f in PARAMETERS.fields}
    finite = kinematics.is_finite(par)
    good = ca.logic_and(finite, ca.logic_and(p["T"] > 0, ca.logic_and(p["lam"] > 0, p["lam"] < 1)))
    good = ca.logic_and(good, ca.logic_and(p["dt"] > 0, p["H"] > 0))
    safe = {
        "T": ca.if_else(good, p["T"], 10.0),
        "lam": ca.if_else(good, p["lam"], 0.5),
        "dt": ca.if_else(good, p["dt"], 1e-3),
    }
    T_r = ca.if_else(kinematics.is_finite(p["T_r"]), p["T_r"], safe["lam"] * safe["T"])
    T_r_safe = ca.fmin(ca.fmax(T_r, safe["dt"]), safe["lam"] * safe["T"])
    tr_bad = ca.logic_or(ca.logic_not(good), attitude.tr_status_expr(p["T_r"], p["dt"], p["lam"], p["T"]) != 0)
    vec = ca.vertcat(*[p[f.name] for f in PARAMETERS.fields])
    vec = ca.if_else(finite, vec, ca.DM(_FALLBACK_PARAMS))
    for name in ("T", "lam", "dt"):
        vec[PARAMETERS.slice(name)] = safe[name]
    vec[PARAMETERS.slice("T_r")] = T_r_safe
    bad = tr_bad
    for f in RULE_FIELDS:
        lo, hi = f.bounds
        value = vec[PARAMETERS.slice(f.name)]
        clamped = ca.fmin(ca.fmax(value, lo), hi)
        bad = ca.logic_or(bad, ca.logic_and(finite, clamped != value))
        vec[PARAMETERS.slice(f.name)] = clamped
    return vec, bad


#: Parameters used when the given ones are not finite (standing still).
_FALLBACK_PARAMS = PARAMETERS.pack(  # the rules and the gains: their defaults
    S_x=0.0, S_y=0.0, S_theta=0.0, T=10.0, lam=0.5, h=0.0, H=1.3, tau_dir=[0, 0, 0], T_r=1.0, dt=1e-3
)


class _Tick:
    """Builder of the symbolic tick for one robot and base scheme."""

    def __init__(
        self, robot, scheme: str, gait_spec: gait.GaitSpec | None = None, attitude_mode: str = "paper", link=None
    ):
        if scheme not in BASE_SCHEMES:
            raise InvalidInputError(f"scheme {scheme!r} is not one of {BASE_SCHEMES}")
        check_attitude_mode(scheme, attitude_mode)
        self.robot = robot
        self.scheme = scheme
        self.base_plan = plan_of(scheme_table.row(scheme).plan)
        self.attitude_mode = attitude_mode
        self.gait_spec = gait_spec or gait.GaitSpec()
        self.domain_fn = (link or _identity)(domain.domain_function(robot))
        self.safe_fn = domain.safe_target_function(robot)
        self.swing_plan_fn = swing.swing_plan_function(robot, self.base_plan.swing_frame)

    # -- pieces shared by both halves --------------------------------------------------------
    def _gait(self, t, par):
        p = {n: PARAMETERS.get(par, n) for n in ("T", "lam")}
        return gait.gait_expr(self.gait_spec, t, p["T"], p["lam"])

    def _speed_scale(self, t_new, par):
        """``startup_speed`` during the first support phase (start-up, module docstring), else 1."""
        lam_T = PARAMETERS.get(par, "lam") * PARAMETERS.get(par, "T")
        return ca.if_else(t_new - self.gait_spec.start_delay < lam_T, PARAMETERS.get(par, "startup_speed"), 1.0)

    def _scaled_params(self, par, scale):
        out = ca.SX(par)
        for name in ("S_x", "S_y", "S_theta"):
            out[PARAMETERS.slice(name)] = scale * PARAMETERS.get(par, name)
        return out

    def sensors_ok(self, sens):
        return kinematics.is_finite(ca.vertcat(*[SENSORS.get(sens, n) for n in ("tau", "vtau", "atau", "J")]))

    def _twist(self, par, t_new):
        """Eq. (35) body twist ``(vx, vy, omega)`` with the start-up speed scale."""
        scaled = self._scaled_params(par, self._speed_scale(t_new, par))
        return support.twist_expr(
            PARAMETERS.get(scaled, "S_x"),
            PARAMETERS.get(scaled, "S_y"),
            PARAMETERS.get(scaled, "S_theta"),
            PARAMETERS.get(par, "T"),
            PARAMETERS.get(par, "lam"),
        )

    def planned_attitude(self, mem, par, t_new, t_r, rates: bool = False):
        """Planned attitude in W at cycle time ``t_r`` (Eq. 4 and the steering term) [rad].

        With ``rates``, also the planned rates and accelerations (Eqs. 5-6) [rad/s, rad/s^2].
        """
        coeffs = ca.reshape(MEMORY.get(mem, "coeffs"), attitude.ORDER + 1, 3)
        T_r = MEMORY.get(mem, "T_r")
        tau_plan, vtau, atau = attitude.eval_expr(coeffs, ca.fmin(t_r, T_r))
        _, _, omega = self._twist(par, t_new)
        tau_W = support.cycle_attitude_expr(tau_plan, 0.0, omega, t_r)
        if not rates:
            return tau_W
        moving = t_r < T_r  # the polynomial holds its end value after T_r
        vtau = ca.if_else(moving, vtau, ca.DM.zeros(3))
        atau = ca.if_else(moving, atau, ca.DM.zeros(3))
        return tau_W, vtau + ca.vertcat(omega, 0, 0), atau

    def estimate(self, mem, sens, par):
        """The attitude estimate of this tick (module docstring, "Attitude estimate"); memory out.

        ``tau_est = tau_pred + b`` with ``tau_pred`` the planned attitude of the last tick's command
        and ``b`` a first-order low-pass (``attitude_filter_time``) of the residual
        ``tau_IMU - tau_pred``: sensor noise is filtered, but the planned motion is not delayed.
        The rates and accelerations are estimated the same way, from the planned ones (Eqs. 5-6)
        and a low-pass of their residual (``rate_filter_time``). A filter time of 0 (the ``paper``
        variant) gives the raw IMU value as the estimate, exactly; ``b`` is then the raw residual.
        """
        par, _ = _sanitised_params(par)
        dt = PARAMETERS.get(par, "dt")
        first = MEMORY.get(mem, "initialized") < 0.5
        # the attitude the last tick's command planned: what the IMU should read now
        tau_W, v_pred, a_pred = self.planned_attitude(mem, par, MEMORY.get(mem, "t"), MEMORY.get(mem, "t_r"), True)
        pred = ca.vertcat(MEMORY.get(mem, "yaw0") + tau_W[0], tau_W[1], tau_W[2])
        tau = SENSORS.get(sens, "tau")
        residual = ca.vertcat(_wrap(tau[0] - pred[0]), tau[1] - pred[1], tau[2] - pred[2])
        T_f, T_rf = PARAMETERS.get(par, "attitude_filter_time"), PARAMETERS.get(par, "rate_filter_time")
        gain = dt / (T_f + dt)
        bias_prev = MEMORY.get(mem, "tau_bias")
        bias = ca.if_else(first, ca.DM.zeros(3), bias_prev + gain * (residual - bias_prev))
        estimate = ca.if_else(ca.logic_or(first, T_f <= 0), tau, pred + bias)
        estimate[0] = _wrap(estimate[0])
        values = {"tau_estimate": estimate, "tau_bias": bias}
        gain_r = dt / (T_rf + dt)
        for name, planned in (("vtau", v_pred), ("atau", a_pred)):
            raw, prev = SENSORS.get(sens, name), MEMORY.get(mem, f"{name}_bias")
            b = ca.if_else(first, ca.DM.zeros(3), prev + gain_r * ((raw - planned) - prev))
            values[f"{name}_bias"] = b
            values[f"{name}_estimate"] = ca.if_else(ca.logic_or(first, T_rf <= 0), raw, planned + b)
        new = ca.vertcat(*[values[n] for n in ESTIMATE_FIELDS])
        old = ca.vertcat(*[MEMORY.get(mem, n) for n in ESTIMATE_FIELDS])
        return ca.if_else(self.sensors_ok(sens), new, old)

    # -- the cycle-start condition ------------------------------------------------------------
    def _cycle_reasons(self, mem, par, g):
        """(scheduled, drift): a scheduled cycle start (first tick, support change, T_r elapsed),
        and the base plan's drift away from the plan (:meth:`hexocp.control.plans.BasePlan.drift`).

        ``par`` are the sanitised parameters and ``g`` the gait at ``t + dt``.
        """
        changed = _any(ca.fabs(g["support"] - MEMORY.get(mem, "cycle_support")) > 0.5)
        t_r_next = MEMORY.get(mem, "t_r") + PARAMETERS.get(par, "dt")
        elapsed = t_r_next > MEMORY.get(mem, "T_r") + 1e-9
        first = MEMORY.get(mem, "initialized") < 0.5
        scheduled = ca.logic_or(first, ca.logic_or(changed, elapsed))
        return scheduled, ca.SX(self.base_plan.drift(MEMORY.get(mem, "tau_bias"), par, t_r_next))

    def cycle_flag(self, s: _Symbols):
        par, _ = _sanitised_params(s.par)
        g = self._gait(MEMORY.get(s.mem, "t") + PARAMETERS.get(par, "dt"), par)
        scheduled, drift = self._cycle_reasons(s.mem, par, g)
        return ca.logic_and(ca.logic_or(scheduled, drift), self.sensors_ok(s.sens))

    # -- the cycle start (Stage 1 and swing planning) -----------------------------------------
    def ocp_inputs(self, mem, mem_cycle, par):
        """The inputs of :func:`hexocp.stage1.attitude_ocp.online_solver_function` at this cycle start.

        Read from ``mem_cycle``, the memory that the paper's cycle start (:meth:`cycle_start`) made
        of ``mem`` in the same tick, so that the support plane and the joints' FK are not fitted
        twice: the same data as the paper's domain. ``tau_ini`` (yaw 0 in W), the rates and
        accelerations the plan starts from, the goal (``tau_dir``, yaw relative to W), the last
        commanded joints, the support mask, the body velocity scaled to the horizon of the next
        support change, T_r, and as warm start the previous cycle's end attitude (``mem``) carried
        into this cycle's W (its yaw less the heading change; ``tau_ini`` on the first tick).
        """
        par, _ = _sanitised_params(par)
        t_new = MEMORY.get(mem, "t") + PARAMETERS.get(par, "dt")
        g = self._gait(t_new, par)
        tau = MEMORY.get(mem_cycle, "tau_estimate")
        tau_ini = ca.vertcat(0, tau[1], tau[2])
        sup, T_r = MEMORY.get(mem_cycle, "cycle_support"), MEMORY.get(mem_cycle, "T_r")
        v_check = self._horizon_velocity(par, t_new, g, sup, MEMORY.get(mem_cycle, "slope"), T_r)
        first = MEMORY.get(mem, "initialized") < 0.5
        prev = MEMORY.get(mem, "tau_target")
        turn = _wrap(MEMORY.get(mem_cycle, "yaw0") - MEMORY.get(mem, "yaw0"))
        warm = ca.if_else(first, tau_ini, ca.vertcat(prev[0] - turn, prev[1], prev[2]))
        rates = [MEMORY.get(mem_cycle, n) for n in ("vtau_estimate", "atau_estimate")]
        return [tau_ini, *rates, self._goal(par, tau), MEMORY.get(mem_cycle, "J_cmd"), sup, v_check, T_r, warm]

    def ocp_patch(self, mem, tau_end, ocp_status, iterations):
        """Stage 1 ``"ocp"``: the paper's cycle-start memory ``mem`` with the OCP's end attitude.

        With status OK, ``tau_end`` replaces the paper's target: the Eq. (8) coefficients are
        recomputed from the cycle's estimate, and DOMAIN_EMPTY and TARGET_SCALED (which describe
        the paper's target) are cleared. Otherwise the paper's memory is kept and
        ATTITUDE_OCP_FALLBACK raised. The OCP status and iterations are stored either way.
        """
        solved = ocp_status == 0
        tau = MEMORY.get(mem, "tau_estimate")
        tau_ini = ca.vertcat(0, tau[1], tau[2])
        v, a, T_r = MEMORY.get(mem, "vtau_estimate"), MEMORY.get(mem, "atau_estimate"), MEMORY.get(mem, "T_r")
        coeffs = ca.vec(attitude.coeffs_expr(tau_ini, v, a, tau_end, T_r))  # Eq. (8)
        status = MEMORY.get(mem, "cycle_status")
        for bit in (TickStatus.DOMAIN_EMPTY, TickStatus.TARGET_SCALED):
            status = status - int(bit) * ca.fmod(ca.floor(status / int(bit)), 2)
        out = ca.SX(mem)
        updates = {
            "coeffs": ca.if_else(solved, coeffs, MEMORY.get(mem, "coeffs")),
            "tau_target": ca.if_else(solved, tau_end, MEMORY.get(mem, "tau_target")),
            "cycle_status": ca.if_else(
                solved, status, MEMORY.get(mem, "cycle_status") + int(TickStatus.ATTITUDE_OCP_FALLBACK)
            ),
            "ocp_status": ocp_status,
            "ocp_iterations": iterations,
        }
        for name, value in updates.items():
            out[MEMORY.slice(name)] = value
        return out

    def _cycle_base(self, s: _Symbols) -> dict:
        """What every cycle start reads: sanitised parameters, the gait at ``t + dt``, the joints
        it anchors from (measured on the first tick, else the last command) and ``tau_ini``."""
        mem = s.mem
        par, _ = _sanitised_params(s.par)
        dt, T_r = PARAMETERS.get(par, "dt"), PARAMETERS.get(par, "T_r")
        t_new = MEMORY.get(mem, "t") + dt
        g = self._gait(t_new, par)
        first = MEMORY.get(mem, "initialized") < 0.5
        J_meas = SENSORS.get(s.sens, "J")
        tau = MEMORY.get(mem, "tau_estimate")
        # a drift restart keeps the commanded motion's rates (the plan's, without the residual):
        # the estimated rates would make the new plan carry on with the drift it is to correct
        scheduled, _ = self._cycle_reasons(mem, par, g)
        rates = {}
        for name in ("vtau", "atau"):
            est = MEMORY.get(mem, f"{name}_estimate")
            rates[name] = ca.if_else(scheduled, est, est - MEMORY.get(mem, f"{name}_bias"))
        T_r = ca.if_else(scheduled, T_r, ca.fmin(T_r, PARAMETERS.get(par, "replan_T_r")))
        return {
            "par": par,
            "dt": dt,
            "T_r": T_r,
            "t_new": t_new,
            "g": g,
            "sup": g["support"],
            "first": first,
            "J_meas": J_meas,
            "J_ref": ca.if_else(first, J_meas, MEMORY.get(mem, "J_cmd")),
            "tau": tau,
            "tau_ini": ca.vertcat(0, tau[1], tau[2]),
            "vtau": rates["vtau"],
            "atau": rates["atau"],
        }

    def _stage1(self, s: _Symbols, base: dict | None = None):
        """WT's cycle-start quantities: the support plane fitted through the measured feet (Eqs.
        20-21), the rates, T_r, the goal and the horizon velocity of the domain's checks."""
        robot = self.robot
        mem = s.mem
        b = self._cycle_base(s) if base is None else base
        par, T_r, t_new, g, sup = b["par"], b["T_r"], b["t_new"], b["g"], b["sup"]
        first, J_meas, J_ref, tau, tau_ini = b["first"], b["J_meas"], b["J_ref"], b["tau"], b["tau_ini"]
        feet_meas = _flat(support.anchor_expr(kinematics.fk_expr(robot, _legs(J_meas)), tau_ini, ca.DM.zeros(3)))
        slope_new, slope_status = terrain.slope_expr(feet_meas, sup, 0.0)
        last = ca.if_else(first, ca.DM.zeros(3), MEMORY.get(mem, "slope"))
        slope = terrain.select_last_good(slope_status, slope_new, last)
        return {
            "first": first,
            "J_ref": J_ref,
            "sup": sup,
            "tau_ini": tau_ini,
            "yaw0": tau[0],
            "T_r": T_r,
            "vtau": b["vtau"],
            "atau": b["atau"],
            "slope": slope,
            "slope_status": slope_status,
            "v_check": self._horizon_velocity(par, t_new, g, sup, slope, T_r),
            "goal": self._goal(par, tau),
        }

    def _horizon_velocity(self, par, t_new, g, sup, slope, T_r):
        """Body velocity in W (Eq. 35 on the slope) scaled to the horizon of Stage 1's checks [m/s].

        The support set changes (and a new cycle starts) after t_event: the body moves the
        current support feet only that far, so the checks use W_Q = W_V min(T_r, t_event).
        """
        dt = PARAMETERS.get(par, "dt")
        vx, vy, _ = self._twist(par, t_new)
        v_world = support.world_velocity_expr(slope, vx, vy)
        lam_T = PARAMETERS.get(par, "lam") * PARAMETERS.get(par, "T")
        t3_gait = PARAMETERS.get(par, "T") - lam_T
        remaining = [
            ca.if_else(sup[i] > 0.5, lam_T - g["t_support"][i], t3_gait - g["t_swing"][i]) for i in range(N_LEGS)
        ]
        t_event = ca.fmax(ca.mmin(ca.vertcat(*remaining)), dt)
        return v_world * ca.fmin(1.0, t_event / T_r)

    @staticmethod
    def _goal(par, tau):
        """Stage 1's goal in W: ``tau_dir`` with its yaw relative to the IMU's (0 when steering) [rad]."""
        tau_dir = PARAMETERS.get(par, "tau_dir")
        steering = ca.fabs(PARAMETERS.get(par, "S_theta")) > 0
        yaw_goal = ca.if_else(steering, 0.0, _wrap(tau_dir[0] - tau[0]))
        return ca.vertcat(yaw_goal, tau_dir[1], tau_dir[2])

    def cycle_start(self, s: _Symbols):
        """Memory at the start of a new adjustment cycle (module docstring, step 2)."""
        robot = self.robot
        mem = s.mem
        base = self._cycle_base(s)
        par, dt, T_r, sup, first = base["par"], base["dt"], base["T_r"], base["sup"], base["first"]
        J_ref, tau, tau_ini = base["J_ref"], base["tau"], base["tau_ini"]
        C_P0 = kinematics.fk_expr(robot, _legs(J_ref))
        vtau, atau = base["vtau"], base["atau"]
        yaw0 = tau[0]
        anchors = _flat(support.anchor_expr(C_P0, tau_ini, ca.DM.zeros(3)))
        att = self.base_plan.cycle_attitude(self, s, base)  # the base plan's Stage 1
        slope, target, coeffs, dmin, dmax = (att[k] for k in ("slope", "target", "coeffs", "dmin", "dmax"))
        status = 0
        for bit, raised in att["flags"]:
            status = status + _bit(raised, TickStatus[bit])
        # swing plans for the legs that lift off now
        was = MEMORY.get(mem, "cycle_support")
        lifting = [ca.logic_and(ca.logic_or(first, was[i] > 0.5), sup[i] < 0.5) for i in range(N_LEGS)]
        new_c, t3, sw_status = self.swing_plan_fn(_flat(C_P0), tau, slope, par)
        old_c = ca.reshape(MEMORY.get(mem, "swing_coeffs"), attitude.ORDER + 1, 3 * N_LEGS)
        cols, swing_slopes = [], []
        old_slopes = _legs(MEMORY.get(mem, "swing_slope"))
        for i in range(N_LEGS):
            cols.append(ca.if_else(lifting[i], new_c[:, 3 * i : 3 * i + 3], old_c[:, 3 * i : 3 * i + 3]))
            swing_slopes.append(ca.if_else(lifting[i], slope.T, old_slopes[i, :]))
        swing_bad = _any(ca.vertcat(*[ca.logic_and(lifting[i], sw_status[i] != 0) for i in range(N_LEGS)]))
        status = status + _bit(swing_bad, TickStatus.SWING_PLAN)
        values = {
            "t": MEMORY.get(mem, "t"),
            "initialized": MEMORY.get(mem, "initialized"),
            "t_r": -dt,  # the tick adds dt: the cycle's first tick is at t_r = 0
            "T_r": T_r,
            "yaw0": yaw0,
            "coeffs": ca.vec(coeffs),
            "anchors": anchors,
            "cycle_support": sup,
            "slope": slope,
            "swing_coeffs": ca.vec(ca.horzcat(*cols)),
            "swing_slope": _flat(ca.vertcat(*swing_slopes)),
            "t3": t3,
            "J_cmd": J_ref,
            "cycle_status": status,
            "dmin": dmin,
            "dmax": dmax,
            "tau_target": target,
            "tau_estimate": MEMORY.get(mem, "tau_estimate"),
            # the new plan starts at the estimate: its residuals restart from zero
            "tau_bias": ca.DM.zeros(3),
            "held": MEMORY.get(mem, "held"),
            "held_z": MEMORY.get(mem, "held_z"),
            "ocp_status": 0,
            "ocp_iterations": 0,
            "vtau_estimate": vtau,  # the rates this cycle's plan starts from (Stage 1 "ocp" reads them)
            "atau_estimate": atau,
            "vtau_bias": ca.DM.zeros(3),
            "atau_bias": ca.DM.zeros(3),
        }
        return ca.vertcat(*[values[f.name] for f in MEMORY.fields])

    # -- every tick -----------------------------------------------------------------------------
    def plan(self, s: _Symbols):
        """Feet targets of this tick, before corrections: (memory', C_P[18], status)."""
        mem, sens = s.mem, s.sens
        par, par_bad = _sanitised_params(s.par)
        dt = PARAMETERS.get(par, "dt")
        t_new = MEMORY.get(mem, "t") + dt
        t_r = MEMORY.get(mem, "t_r") + dt
        g = self._gait(t_new, par)
        vx, vy, omega = self._twist(par, t_new)
        slope = MEMORY.get(mem, "slope")
        W_Q, _ = support.displacement_expr(slope, vx, vy, omega, t_r)
        tau_W = self.planned_attitude(mem, par, t_new, t_r)
        C_sup = support.support_expr(_legs(MEMORY.get(mem, "anchors")), tau_W, W_Q)
        tau_f = MEMORY.get(mem, "tau_estimate")
        # Eqs. (22), (38): each swing leg in the slope frame it was planned in (at its lift-off)
        coeffs_sw = ca.reshape(MEMORY.get(mem, "swing_coeffs"), attitude.ORDER + 1, 3 * N_LEGS)
        slopes_sw = _legs(MEMORY.get(mem, "swing_slope"))
        sup = MEMORY.get(mem, "cycle_support")
        # early touchdown: a descending swing foot that meets the ground stops descending (its
        # height in its slope frame S is held) and keeps its planned x, y until its touchdown
        force = _legs(SENSORS.get(sens, "foot_force"))
        held_prev, z_prev = MEMORY.get(mem, "held"), MEMORY.get(mem, "held_z")
        t3 = MEMORY.get(mem, "t3")
        r = {n: PARAMETERS.get(par, n) for n in ("search_depth", "search_fraction", "search_peak_speed")}
        depth = search_depth(t3, r["search_depth"], r["search_fraction"], r["search_peak_speed"])
        f_touch, f_release = PARAMETERS.get(par, "touchdown_force"), PARAMETERS.get(par, "release_force")
        hold_on = f_touch > 0  # touchdown_force = 0: no hold (the paper)
        rows, held, held_z = [], [], []
        for i in range(N_LEGS):
            p_i, _, _ = swing.eval_expr(coeffs_sw[:, 3 * i : 3 * i + 3], t3, g["t_swing"][i])
            p_i = self.base_plan.swing_point(p_i, g["t_swing"][i], t3, depth, r["search_fraction"])
            # the ground's upward push on the foot (z of C): a sideways force, such as the side
            # face of a board that the foot runs into, is no touchdown and no contact
            f_i = force[i, :].T
            f_up = ca.if_else(kinematics.is_finite(f_i), f_i[2], 0.0)
            swinging = sup[i] < 0.5
            descending = g["t_swing"][i] >= 0.5 * t3
            touch = ca.logic_and(ca.logic_and(swinging, descending), ca.logic_and(hold_on, f_up > f_touch))
            held_i = ca.logic_and(ca.logic_and(swinging, hold_on), ca.logic_or(held_prev[i] > 0.5, touch))
            lost = ca.if_else(f_up < f_release, PARAMETERS.get(par, "release_speed") * dt, 0.0)
            z_i = ca.if_else(held_prev[i] > 0.5, z_prev[i] - lost, p_i[2])
            # a rising swing foot caught on an obstacle's edge (a sideways force above the touchdown
            # force) stops advancing: it keeps the support motion it had at lift-off, and rises
            f_side = ca.if_else(kinematics.is_finite(f_i), ca.norm_2(f_i[0:2]), 0.0)
            caught = ca.logic_and(
                ca.logic_and(swinging, ca.logic_not(descending)), ca.logic_and(hold_on, f_side > f_touch)
            )
            p_lin = _support_continuation(coeffs_sw[:, 3 * i : 3 * i + 3], t3, g["t_swing"][i])
            p_i = ca.vertcat(
                ca.if_else(caught, p_lin[0], p_i[0]),
                ca.if_else(caught, p_lin[1], p_i[1]),
                ca.if_else(held_i, ca.fmax(z_i, p_i[2]), p_i[2]),
            )
            C_sw_i = swing.to_body_expr(p_i, tau_f, slopes_sw[i, :].T, self.base_plan.swing_frame).T
            rows.append(ca.if_else(sup[i] > 0.5, C_sup[i, :], C_sw_i))
            held.append(held_i)
            held_z.append(ca.if_else(held_i, z_i, 0.0))
        C_P = ca.vertcat(*rows)
        cycle_status = MEMORY.get(mem, "cycle_status")
        status = cycle_status + _bit(par_bad, TickStatus.PARAM_INVALID)
        mem_out = ca.SX(mem)
        mem_out[MEMORY.slice("t")] = t_new
        mem_out[MEMORY.slice("t_r")] = t_r
        mem_out[MEMORY.slice("held")] = ca.vertcat(*held)
        mem_out[MEMORY.slice("held_z")] = ca.vertcat(*held_z)
        return mem_out, _flat(C_P), status

    def finish(self, mem_planned, C_P, status, mem_prev, sens, par):
        """IK and the safety layer: ``(J[18], status, hold)``; ``hold`` freezes the memory."""
        robot = self.robot
        par_s, _ = _sanitised_params(par)
        dt = PARAMETERS.get(par_s, "dt")
        J_ik, ik_status = kinematics.ik_expr(robot, _legs(C_P))
        J_prev = MEMORY.get(mem_prev, "J_cmd")
        first = MEMORY.get(mem_prev, "initialized") < 0.5
        J_prev = ca.if_else(first, SENSORS.get(sens, "J"), J_prev)
        J_prev = ca.if_else(kinematics.is_finite(J_prev), J_prev, ca.DM(robot.J_nominal.reshape(-1)))
        failed = _any(
            ca.logic_or(ik_status == kinematics.IKStatus.UNREACHABLE, ik_status == kinematics.IKStatus.NONFINITE)
        )
        lo, hi = ca.DM(robot.J_min.reshape(-1)), ca.DM(robot.J_max.reshape(-1))
        J_raw = _flat(J_ik)
        J_cl = ca.fmin(ca.fmax(J_raw, lo), hi)
        clamped = _any(ca.fabs(J_cl - J_raw) > kinematics.LIMIT_TOL)
        step = ca.DM(robot.Jdot_max.reshape(-1)) * dt
        J_rl = ca.fmin(ca.fmax(J_cl, J_prev - step), J_prev + step)
        # the first tick may start anywhere: it is not rate limited against the sensors
        J_rl = ca.if_else(first, J_cl, J_rl)
        limited = _any(ca.fabs(J_rl - J_cl) > 1e-12)
        sens_ok = self.sensors_ok(sens)
        hold = ca.logic_or(ca.logic_not(sens_ok), failed)
        J_out = ca.if_else(hold, J_prev, J_rl)
        status = status + _bit(failed, TickStatus.IK_FAILED) + _bit(clamped, TickStatus.JOINT_LIMIT_CLAMPED)
        status = status + _bit(ca.logic_and(limited, ca.logic_not(hold)), TickStatus.RATE_LIMITED)
        status = ca.if_else(sens_ok, status, int(TickStatus.SENSOR_NONFINITE))
        # the memory follows (StepFunctions.finish): the planned one, or on a hold the previous one
        # (frozen; a held first tick keeps initialized = 0 so the next good tick starts a cycle)
        return J_out, status, hold


#: ``cycle_status`` of a valid memory is a sum of distinct tick bits: an integer in [0, STATUS_BOUND).
STATUS_BOUND = 2 * int(TickStatus.MEMORY_INVALID)


def memory_check_function(name: str, size: int) -> ca.Function:
    """``<name>(memory[size]) -> memory_safe, bad``: a memory with a non-finite entry, or whose
    ``cycle_status`` is no set of tick bits (not an integer in [0, :data:`STATUS_BOUND`)), restarts
    from zeros.

    ``memory`` starts with the fields of :data:`MEMORY` (the controller's memory, or the scheme
    tick's, which appends its own). The finiteness check is one sum (NaN and inf propagate through
    it, and so does an overflow); the tick adds ``cycle_status`` to its status, so a corrupted one
    would otherwise become a status that is no set of bits (a fuzzed memory gave 1.8e159). The
    restart is a short-circuit selection (a copy in the generated C).
    """
    if size < MEMORY.size:
        raise InvalidInputError(f"memory size {size} must be at least MEMORY.size = {MEMORY.size}")
    m = ca.SX.sym("memory", size)
    cs = m[MEMORY.slice("cycle_status")]
    ok = ca.logic_and(ca.fabs(ca.sum1(m)) < 1e300, ca.logic_and(cs >= 0, cs < STATUS_BOUND))
    ok = ca.logic_and(ok, ca.floor(cs) == cs)
    check = ca.Function(name.replace("memory_check", "memory_ok"), [m], [ok])
    mx = ca.MX.sym("memory", size)
    ok = check(mx)
    safe = ca.if_else(ok, mx, ca.MX.zeros(size), True)
    return ca.Function(name, [mx], [safe, 1 - ok])


def check_attitude_mode(scheme: str, attitude_mode: str) -> None:
    """Raise InvalidInputError unless ``attitude_mode`` is one of ATTITUDE_MODES and the scheme table
    has a row of ``scheme`` with it (Stage 1 ``"ocp"``: WT_OCP, :func:`hexocp.control.scheme_table.info`)."""
    scheme_table.info(scheme, attitude_mode)


def _name(scheme: str, what: str, attitude_mode: str = "paper") -> str:
    base = scheme.lower() if attitude_mode == "paper" else f"{scheme.lower()}_{attitude_mode}"
    return f"{base}_{what}"


class StepFunctions:
    """The CasADi Functions of one scheme's tick (built once per robot, scheme and Stage 1 mode).

    The memory check, the estimate, the keep branch and the finish do not depend on the scheme:
    they are named ``tick_*`` (the code generator holds each once for every scheme, and checks
    that the Functions it links under one name are the same).

    ``attitude_mode`` ``"ocp"`` (WT only) names the Functions ``wt_ocp_*`` and solves
    :data:`ATTITUDE_OCP_SPEC` with the online solver of :mod:`hexocp.stage1.attitude_ocp` at every cycle
    start, falling back to the paper's clamp when it does not converge.

    ``link`` is applied to every shared sub-function where a Function composes it (the domain, the
    cycle start, the attitude OCP, the plan and finish halves): the identity for the reference
    Functions; the code generator's :class:`hexocp.embedded.linking.Linker`, which calls each of
    them in the generated C from a file of its own.
    """

    def __init__(
        self,
        robot,
        scheme: str = "WT",
        gait_spec: gait.GaitSpec | None = None,
        attitude_mode: str = "paper",
        link=None,
        paper: StepFunctions | None = None,
    ):
        self.robot = robot
        self.scheme = scheme
        self.attitude_mode = attitude_mode
        self._link = link or _identity
        self._tick = _Tick(robot, scheme, gait_spec, attitude_mode, self._link)
        # Stage 1 "ocp" differs from "paper" in the cycle start only: every other piece is the
        # paper mode's own Function object (``paper``, built with the same link), so that the
        # generated C holds it once
        if attitude_mode == "paper":
            self._paper = None
        elif paper is not None:
            self._paper = paper
        elif link is None:
            self._paper = step_functions(robot, scheme, gait_spec)
        else:
            self._paper = StepFunctions(robot, scheme, gait_spec, "paper", link)

    def _name(self, what: str) -> str:
        return _name(self.scheme, what, self.attitude_mode)

    @cached_property
    def cycle(self) -> ca.Function:
        """``<s>_cycle(memory, sensors, parameters) -> memory`` at a cycle start."""
        s = _symbols()
        if self.attitude_mode == "paper":
            return ca.Function(self._name("cycle"), [s.mem, s.sens, s.par], [self._tick.cycle_start(s)])
        from ..stage1.attitude_ocp import online_solver_function  # builds the sqpmethod solver: only when used

        # the paper's cycle start (shared with wt_step: its target is the fallback), the OCP on the
        # same data, then the OCP's end attitude patched into the paper's memory
        patch_in = [ca.SX.sym("memory", MEMORY.size), ca.SX.sym("tau_end", 3), ca.SX.sym("status"), ca.SX.sym("it")]
        patch = ca.Function(self._name("ocp_patch"), patch_in, [self._tick.ocp_patch(*patch_in)])
        solver = self._link(online_solver_function(self.robot, ATTITUDE_OCP_SPEC))
        mx = [
            ca.MX.sym("memory", MEMORY.size),
            ca.MX.sym("sensors", SENSORS.size),
            ca.MX.sym("parameters", PARAMETERS.size),
        ]
        mem_cycle = self._link(self.paper_cycle)(*mx)
        out = solver(*self.ocp_inputs(mx[0], mem_cycle, mx[2]))
        return ca.Function(self._name("cycle"), mx, [patch(mem_cycle, out[0], out[2], out[3])])

    @property
    def paper_cycle(self) -> ca.Function:
        """The paper's cycle start ``(memory, sensors, parameters) -> memory`` (for Stage 1
        ``"ocp"``, the one whose memory its inputs are read from and its target falls back to)."""
        return self.cycle if self._paper is None else self._paper.cycle

    @cached_property
    def ocp_inputs(self) -> ca.Function:
        """Stage 1 ``"ocp"``: ``<s>_ocp_inputs(memory, memory_cycle, parameters)`` -> the 9 inputs
        of :func:`hexocp.stage1.attitude_ocp.online_solver_function` at a cycle start, from the memory
        after the estimate and the memory that :attr:`paper_cycle` made of it (see
        :meth:`_Tick.ocp_inputs`)."""
        mem, mem_cycle, par = (
            ca.SX.sym("memory", MEMORY.size),
            ca.SX.sym("memory_cycle", MEMORY.size),
            ca.SX.sym("parameters", PARAMETERS.size),
        )
        return ca.Function(self._name("ocp_inputs"), [mem, mem_cycle, par], self._tick.ocp_inputs(mem, mem_cycle, par))

    @cached_property
    def sanitize(self) -> ca.Function:
        """``<s>_memory_check(memory) -> memory_safe, bad``: a non-finite memory restarts from zeros.

        The check is one sum (NaN and inf propagate through it, and so does an overflow), and the
        restart a short-circuit selection (a copy in the generated C).
        """
        if self._paper is not None:
            return self._paper.sanitize
        return memory_check_function("tick_memory_check", MEMORY.size)

    @cached_property
    def estimator(self) -> ca.Function:
        """``<s>_estimate(memory, sensors, parameters) -> memory``: the attitude estimate of the tick."""
        if self._paper is not None:
            return self._paper.estimator
        s = _symbols()
        block = ca.Function("tick_estimate_block", [s.mem, s.sens, s.par], [self._tick.estimate(s.mem, s.sens, s.par)])
        mx = [
            ca.MX.sym("memory", MEMORY.size),
            ca.MX.sym("sensors", SENSORS.size),
            ca.MX.sym("parameters", PARAMETERS.size),
        ]
        first, last = MEMORY.slice(ESTIMATE_FIELDS[0]).start, MEMORY.slice(ESTIMATE_FIELDS[-1]).stop
        out = ca.vertcat(mx[0][:first], block(*mx), mx[0][last:])
        return ca.Function("tick_estimate", mx, [out])

    @cached_property
    def keep(self) -> ca.Function:
        if self._paper is not None:
            return self._paper.keep
        m = [ca.MX.sym(n, k) for n, k in (("i0", MEMORY.size), ("i1", SENSORS.size), ("i2", PARAMETERS.size))]
        return ca.Function("tick_keep", m, [m[0]])  # MX: one copy in the generated C

    @cached_property
    def flag(self) -> ca.Function:
        if self._paper is not None:
            return self._paper.flag
        s = _symbols()
        return ca.Function(self._name("cycle_flag"), [s.mem, s.sens, s.par], [self._tick.cycle_flag(s)])

    @cached_property
    def plan_tick(self) -> ca.Function:
        """``<s>_plan_tick(memory, sensors, parameters) -> memory', C_P[18], status`` after the cycle switch."""
        if self._paper is not None:
            return self._paper.plan_tick
        s = _symbols()
        return ca.Function(self._name("plan_tick"), [s.mem, s.sens, s.par], list(self._tick.plan(s)))

    @cached_property
    def plan(self) -> ca.Function:
        """``<s>_plan(memory, sensors, parameters) -> memory', C_P[18], status``: before corrections.

        Runs the cycle start when due (a ``Switch``, so ordinary ticks do not pay for it).
        """
        mem, sens, par = (
            ca.MX.sym("memory", MEMORY.size),
            ca.MX.sym("sensors", SENSORS.size),
            ca.MX.sym("parameters", PARAMETERS.size),
        )
        link = self._link
        mem_s, bad = link(self.sanitize)(mem)
        mem_s = link(self.estimator)(mem_s, sens, par)
        switch = ca.Function.if_else(self._name("cycle_switch"), link(self.cycle), link(self.keep))
        mem_c = switch(link(self.flag)(mem_s, sens, par), mem_s, sens, par)
        m1, C_P, status = link(self.plan_tick)(mem_c, sens, par)
        status = status + bad * int(TickStatus.MEMORY_INVALID)
        return ca.Function(
            self._name("plan"),
            [mem, sens, par],
            [m1, C_P, status],
            ["memory", "sensors", "parameters"],
            ["memory_planned", "C_P", "status"],
        )

    @cached_property
    def finish(self) -> ca.Function:
        """``<s>_finish(memory_planned, C_P[18], plan_status, memory, sensors, parameters)``.

        Returns ``memory', J[18], status``: the IK and the safety layer of the tick.
        """
        if self._paper is not None:
            return self._paper.finish
        s = _symbols()
        mp, cp, st = ca.SX.sym("memory_planned", MEMORY.size), ca.SX.sym("C_P", 18), ca.SX.sym("status")
        safety = ca.Function(
            "tick_safety",
            [mp, cp, st, s.mem, s.sens, s.par],
            list(self._tick.finish(mp, cp, st, s.mem, s.sens, s.par)),
        )
        mx = [
            ca.MX.sym(n, k)
            for n, k in (
                ("memory_planned", MEMORY.size),
                ("C_P", 18),
                ("plan_status", 1),
                ("memory", MEMORY.size),
                ("sensors", SENSORS.size),
                ("parameters", PARAMETERS.size),
            )
        ]
        mem_p, mem_prev = mx[0], mx[3]
        J, status, hold = safety(*mx)
        # short-circuit selections: plain copies in the generated C, not one branch per entry
        base = ca.if_else(hold, mem_prev, mem_p, True)
        initialized = ca.if_else(hold, mem_prev[MEMORY.slice("initialized")], 1, True)
        j, i = MEMORY.slice("J_cmd"), MEMORY.slice("initialized")
        mem_next = ca.vertcat(base[: i.start], initialized, base[i.stop : j.start], J, base[j.stop :])
        return ca.Function(
            "tick_finish",
            mx,
            [mem_next, J, status],
            ["memory_planned", "C_P", "plan_status", "memory", "sensors", "parameters"],
            ["memory_next", "J", "status"],
        )

    @cached_property
    def step(self) -> ca.Function:
        """``<s>_step(memory, sensors, parameters) -> memory', J[18], status``: the whole tick (dC_P = 0)."""
        mem, sens, par = (
            ca.MX.sym("memory", MEMORY.size),
            ca.MX.sym("sensors", SENSORS.size),
            ca.MX.sym("parameters", PARAMETERS.size),
        )
        m1, C_P, st = self._link(self.plan)(mem, sens, par)
        m2, J, st2 = self._link(self.finish)(m1, C_P, st, self._link(self.sanitize)(mem)[0], sens, par)
        return ca.Function(
            self._name("step"),
            [mem, sens, par],
            [m2, J, st2],
            ["memory", "sensors", "parameters"],
            ["memory_next", "J", "status"],
        )


_CACHE: dict[tuple, StepFunctions] = {}
_N_SENSORS = SENSORS.size


def step_functions(
    robot, scheme: str = "WT", gait_spec: gait.GaitSpec | None = None, attitude_mode: str = "paper"
) -> StepFunctions:
    """The (cached) tick Functions of ``scheme`` (``"WO"`` or ``"WT"``) and Stage 1 mode for ``robot``."""
    key = (robot.urdf_sha256, scheme, gait_spec or gait.GaitSpec(), attitude_mode)
    if key not in _CACHE:
        _CACHE[key] = StepFunctions(robot, scheme, gait_spec, attitude_mode)
    return _CACHE[key]


def linked_step_functions(robot, scheme: str, attitude_mode: str, link):
    """The :class:`~hexocp.control.controller.StepFunctions` of a scheme built with ``link``
    (one per linker, scheme and Stage 1 mode)."""
    memo = getattr(link, "memo", None)
    key = ("step_functions", scheme, attitude_mode)
    if memo is not None and key in memo:
        return memo[key]
    paper = None if attitude_mode == "paper" else linked_step_functions(robot, scheme, "paper", link)
    fns = StepFunctions(robot, scheme, attitude_mode=attitude_mode, link=link, paper=paper)
    if memo is not None:
        memo[key] = fns
    return fns


def step_function(robot, scheme: str = "WT", attitude_mode: str = "paper") -> ca.Function:
    """``<scheme>_step(memory, sensors, parameters) -> memory', J[18], status`` (CasADi Function)."""
    return step_functions(robot, scheme, attitude_mode=attitude_mode).step


def _measured_joints(robot, sensors) -> np.ndarray:
    """The measured joints of ``sensors``, or J_nominal when one of them is not finite (or beyond
    kinematics.FINITE_BOUND): the convention of the tick's safety layer for a held command."""
    J = np.asarray(sensors, dtype=float).reshape(-1)[SENSORS.slice("J")]
    good = np.all(np.isfinite(J)) and np.all(np.abs(J) < kinematics.FINITE_BOUND)
    return J.copy() if good else np.asarray(robot.J_nominal, dtype=float).reshape(-1).copy()


def initial_memory(robot=None, sensors=None) -> np.ndarray:
    """Memory before the first tick (MEMORY), made from the measured joints.

    ``initialized`` is 0, so the first tick starts an adjustment cycle from the sensors: it sets
    the gait clock, the world frame, the anchors, the plans and the estimates itself, and reads
    nothing else of the memory but ``t``, ``held`` and ``held_z`` (all 0 here). ``J_cmd`` holds the
    measured joints (J_nominal when one is not finite), the command that the memory describes
    until the first tick. Without ``sensors``: all zeros (the first tick is the same).

    Args:
        robot: the :class:`hexocp.model.robot.Robot` (needed with ``sensors``).
        sensors: a SENSORS vector (45 values).
    """
    memory = np.zeros(MEMORY.size)
    if sensors is None:
        return memory
    if robot is None:
        raise InvalidInputError("initial_memory(robot, sensors): the robot is needed for J_nominal")
    sensors = np.asarray(sensors, dtype=float).reshape(-1)
    if sensors.size != SENSORS.size:
        raise InvalidInputError(f"sensors must have {SENSORS.size} values (layout.SENSORS), got {sensors.size}")
    memory[MEMORY.slice("J_cmd")] = _measured_joints(robot, sensors)
    return memory


def initial_memory_function(robot) -> ca.Function:
    """``initial_memory(sensors[45]) -> memory[MEMORY]``: :func:`initial_memory` as a CasADi Function
    (the same definition, written again symbolically; the C is tested against the NumPy form)."""
    sens = ca.SX.sym("sensors", SENSORS.size)
    J = SENSORS.get(sens, "J")
    J = ca.if_else(kinematics.is_finite(J), J, ca.DM(np.asarray(robot.J_nominal, dtype=float).reshape(-1)))
    memory = ca.SX.zeros(MEMORY.size)
    memory[MEMORY.slice("J_cmd")] = J
    return ca.Function("initial_memory", [sens], [ca.densify(memory)], ["sensors"], ["memory"])


class Controller:
    """Python wrapper of one scheme's tick, with its memory.

    Args:
        robot: the :class:`hexocp.model.robot.Robot`.
        parameters: a :class:`hexocp.presets.WalkingParameters` or a PARAMETERS vector.
        scheme: ``"WO"`` or ``"WT"``.
        step: an alternative implementation of the step Function with the same signature (for
            example the generated C loaded by :func:`hexocp.embedded.load`); the CasADi Function by
            default.
        attitude: Stage 1 of WT, ``"paper"`` or ``"ocp"`` (:data:`ATTITUDE_MODES`).
        variant: ``"paper"`` (the method as published) or ``"hexocp"`` (:data:`hexocp.presets.VARIANTS`):
            its rule values replace those of ``parameters``; None keeps those of a whole PARAMETERS
            vector and gives a :class:`~hexocp.presets.WalkingParameters` or a walking-only
            vector the default ``"hexocp"`` (:func:`hexocp.presets.parameter_vector`).
    """

    def __init__(
        self, robot, parameters, scheme: str = "WT", step=None, attitude: str = "paper", variant: str | None = None
    ):
        if scheme not in BASE_SCHEMES:
            raise InvalidInputError(
                f"scheme {scheme!r} is not one of {BASE_SCHEMES} (WF/WV schemes: hexocp.control.schemes)"
            )
        check_attitude_mode(scheme, attitude)
        self.robot = robot
        self.scheme = scheme
        self.attitude = attitude
        self.parameters = parameter_vector(parameters, variant)
        #: the variant whose rule values the parameters hold (None: a mix of both)
        self.variant = variant_of(self.parameters)
        self._step = step or step_function(robot, scheme, attitude)
        self.memory = initial_memory()
        self.status = 0

    def reset(self, sensors=None) -> None:
        """Forget everything; with ``sensors``, start from :func:`initial_memory` of them."""
        self.memory = initial_memory(self.robot, sensors)
        self.status = 0

    def step(self, sensors) -> np.ndarray:
        """One tick: returns the actuator targets (6, 3); ``self.status`` holds the TickStatus bits."""
        sensors = np.asarray(sensors, dtype=float).reshape(-1)
        if sensors.size != _N_SENSORS:
            raise InvalidInputError(f"sensors must have {_N_SENSORS} values (layout.SENSORS), got {sensors.size}")
        mem, J, status = self._step(self.memory, sensors, self.parameters)
        self.memory = np.asarray(mem, dtype=float).ravel()
        self.status = int(np.asarray(status).ravel()[0])
        return np.asarray(J, dtype=float).reshape(N_LEGS, 3)

    @property
    def ok(self) -> bool:
        return not (self.status & ERROR_BITS)

    def memory_dict(self) -> dict[str, np.ndarray]:
        return MEMORY.unpack(self.memory)


__all__ = [
    "ATTITUDE_MODES",
    "ATTITUDE_OCP_SPEC",
    "BASE_SCHEMES",
    "Controller",
    "ERROR_BITS",
    "MEMORY",
    "StepFunctions",
    "TickStatus",
    "initial_memory",
    "initial_memory_function",
    "linked_step_functions",
    "memory_check_function",
    "step_function",
    "step_functions",
]
