"""Stage 2, swing legs: the slope-frame swing trajectory of Eqs. (22)-(38), corrected (ERRATA.md).

The swing of leg i is a sixth-order polynomial per axis r of the slope frame S (Eq. 22), over the
swing time ``t in [0, t3]``, ``t3 = (1 - lam) T``, through seven boundary values (Eq. 25):

* start (Eq. 26): ``S_P1 = W_R_S^T W_R_C C_P1``, C_P1 from Eq. (1) of the actual joints at
  lift-off, W_R_C from the actual attitude, ``W_R_S = R(alpha', beta_S, gamma_S)``;
* start velocity and acceleration (Eq. 27): the derivatives of the support motion just before
  lift-off. hexocp uses the commanded support motion, a foot fixed in the world seen from S, which
  moves with the body twist (v, omega) of Eq. (35): ``v1 = -v - omega x S_P1`` and
  ``a1 = [-omega vy - omega^2 x1, omega vx - omega^2 y1, 0]``. Body pitch and roll rates do not
  enter because S does not pitch or roll with the body; Eq. (38) adds them in C;
* hypothetical stance (Eqs. 28-32): ``k = -(H + l_z) / (cos beta_S cos gamma_S)``,
  ``B_P = [-k sin beta_S, k cos beta_S sin gamma_S + L1, -(H + l_z)]`` (L1 signed, Eq. 31),
  ``S_P_S = B_P + l`` (so ``S_P_Sz = -H``): the foot vertically below its hip-plane point;
* landing (Eq. 33, exact for a constant twist, ERRATA.md): ``S_P3 = Rz(phi) P_S + V(phi) [S_x/2,
  S_y/2]`` with ``phi = S_theta/2`` and V the turn matrix (V = I at phi = 0;
  :func:`hexocp.stage2.support.turn_matrix_expr`). The printed Eq. (33), without V, is exact only for
  S_theta = 0 (24 mm off at S_theta = 20 deg, S_x = 0.55 m);
* landing velocity (Eq. 34): ``v3 = [-vx + omega y3, -vy - omega x3, 0]``;
* landing acceleration (Eq. 36, closed form): ``a3 = [-omega vy - omega^2 x3, omega vx - omega^2 y3, 0]``;
* mid point (Eq. 37, corrected): ``S_P2 = [(x1 + x3)/2, (y1 + y3)/2, max(z1, z3) + h]`` at
  ``t2 = t3/2``: the clearance h is relative to the higher end point, not the absolute -H + h.

Eq. (25) is solved in closed form in normalised time ``s = t / t3`` (one fixed, well-conditioned
matrix). With ``V = v t3`` and ``A = a t3^2`` per axis and
``e1 = p3 - p1 - V1 - A1/2``, ``e2 = V3 - V1 - A1``, ``e3 = A3 - A1``, ``e4 = p2 - p1 - V1/2 - A1/8``:

    c0 = p1, c1 = V1, c2 = A1/2,
    c3 = -22 e1 + 6 e2 - e3/2 + 64 e4,      c4 = 81 e1 - 23 e2 + 2 e3 - 192 e4,
    c5 = -90 e1 + 27 e2 - 5 e3/2 + 192 e4,  c6 = 32 e1 - 10 e2 + e3 - 64 e4,

and the physical coefficients of Eq. (22) are ``a_k = c_k / t3^k``. (With V3 = A3 = 0 and p2 the
mid point this reduces to the closed form of Eq. 8 in ERRATA.md.) Eqs. (22)-(24) evaluate
``p = sum c_k s^k``, ``v = sum k c_k s^(k-1) / t3``, ``a = sum k (k-1) c_k s^(k-2) / t3^2``; s is
clamped to [0, 1] (the foot holds its landing point after t3).

Eq. (38): ``C_P = W_R_C^T W_R_S S_P`` with the actual attitude at each tick. The yaw of S is the
body's (Eq. 21: alpha_S = alpha'), so the first entry of ``slope`` is not used here and
``W_R_C^T W_R_S = (Ry(beta) Rx(gamma))^T Ry(beta_S) Rx(gamma_S)``.

Schemes: ``"WT"`` is the method above. ``"WO"`` is the baseline of the paper's Fig. 6: the same
polynomial designed in the body frame C without terrain or body attitude (slope angles zero,
``S_P1 = C_P1``, landing at the hypothetical stance on flat ground ``[l_x, l_y + L1, -H]`` plus the
step, Eq. 38 the identity); on a slope it lands at the body-frame height, off the ground.

Units: [m], [s], [rad]. Leg geometry (l_i, signed L1) comes from :class:`hexocp.model.robot.Robot`.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from functools import cache

import casadi as ca
import numpy as np

from ..exceptions import InvalidInputError
from ..model.kinematics import is_finite
from ..model.layout import PARAMETERS, as_parameters, as_vector
from ..model.rotations import rot_z, rot_zyx
from .support import turn_matrix_expr, twist_expr

ORDER = 6
N_LEGS = 6
#: Eq. (30) needs cos(beta_S) cos(gamma_S) >= this [-] (a tilt of at most 60 deg).
COS_TILT_MIN = 0.5
#: t3 below this is floored [s] (no division by zero).
T3_FLOOR = 1e-6
SCHEMES = ("WT", "WO")
#: Rows of the normalised Eq. (25): c3..c6 from (e1, e2, e3, e4) (exact rationals).
_M25 = ((-22.0, 6.0, -0.5, 64.0), (81.0, -23.0, 2.0, -192.0), (-90.0, 27.0, -2.5, 192.0), (32.0, -10.0, 1.0, -64.0))


class SwingStatus(IntEnum):
    """Per-leg status of a swing plan."""

    OK = 0
    NONFINITE = 1  #: a non-finite input (or |value| >= 1e9)
    BAD_PARAMETER = 2  #: T <= 0, lam not in (0, 1), H <= 0 or h < 0
    STEEP_SLOPE = 3  #: cos(beta_S) cos(gamma_S) < COS_TILT_MIN (WT only)


def _check_scheme(scheme: str) -> str:
    if scheme not in SCHEMES:
        raise InvalidInputError(f"scheme = {scheme!r} must be one of {SCHEMES}")
    return scheme


# ---------------------------------------------------------------------------------------------
# Boundary values (Eqs. 26-37)
# ---------------------------------------------------------------------------------------------


def slope_rotation_expr(tau, slope):
    """``W_R_C^T W_R_S`` (3x3) of Eqs. (26) and (38), with the yaw of S equal to the body's."""
    R_C = rot_zyx(tau[0], tau[1], tau[2])
    R_S = rot_zyx(tau[0], slope[1], slope[2])
    return R_C.T @ R_S


def start_expr(C_P1, tau, slope):
    """Eq. (26): start point in S, ``S_P1 = W_R_S^T W_R_C C_P1`` [m]."""
    return slope_rotation_expr(tau, slope).T @ C_P1


def world_fixed_motion_expr(p, vx, vy, omega):
    """Velocity and acceleration in S of a foot fixed in the world (Eqs. 27, 34, 36) [m/s, m/s^2].

    ``v = -[vx, vy, 0] - omega e_z x p`` and ``a = [-omega vy - omega^2 x, omega vx - omega^2 y, 0]``.
    """
    v = ca.vertcat(-vx + omega * p[1], -vy - omega * p[0], 0)
    a = ca.vertcat(-omega * vy - omega**2 * p[0], omega * vx - omega**2 * p[1], 0)
    return v, a


def hypothetical_foot_expr(l, L1, beta_S, gamma_S, H):
    """Eqs. (28)-(32): hypothetical stance foot ``S_P_S`` [m] of a leg with base l [m] and signed L1 [m]."""
    cc = ca.cos(beta_S) * ca.cos(gamma_S)
    depth = H + l[2]
    k = -depth / cc
    return ca.vertcat(-k * ca.sin(beta_S) + l[0], k * ca.cos(beta_S) * ca.sin(gamma_S) + L1 + l[1], -depth + l[2])


def landing_expr(P_S, S_x, S_y, S_theta, vx, vy, omega):
    """Eqs. (33) exact, (34), (36): landing position, velocity and acceleration in S."""
    phi = 0.5 * S_theta
    xy = rot_z(phi)[0:2, 0:2] @ P_S[0:2] + turn_matrix_expr(phi) @ ca.vertcat(0.5 * S_x, 0.5 * S_y)
    p3 = ca.vertcat(xy, P_S[2])
    v3, a3 = world_fixed_motion_expr(p3, vx, vy, omega)
    return p3, v3, a3


def mid_expr(p1, p3, h):
    """Eq. (37), corrected: ``[(x1 + x3)/2, (y1 + y3)/2, max(z1, z3) + h]`` [m]."""
    return ca.vertcat(0.5 * (p1[0] + p3[0]), 0.5 * (p1[1] + p3[1]), ca.fmax(p1[2], p3[2]) + h)


# ---------------------------------------------------------------------------------------------
# Polynomial (Eqs. 22-25)
# ---------------------------------------------------------------------------------------------


def coeffs_expr(p1, v1, a1, p2, p3, v3, a3, t3):
    """Eq. (25) in normalised time: coefficients ``c`` (7, 3), column r for axis r; ``a_k = c_k / t3^k``."""
    V1, A1, V3, A3 = v1 * t3, a1 * t3**2, v3 * t3, a3 * t3**2
    e = (p3 - p1 - V1 - 0.5 * A1, V3 - V1 - A1, A3 - A1, p2 - p1 - 0.5 * V1 - 0.125 * A1)
    rows = [p1, V1, 0.5 * A1] + [sum(m * ek for m, ek in zip(row, e, strict=True)) for row in _M25]
    return ca.horzcat(*rows).T


def eval_expr(c, t3, t):
    """Eqs. (22)-(24): position, velocity and acceleration (3 each) at swing time t [s].

    ``s = t / t3`` is clamped to [0, 1]; t3 is floored at :data:`T3_FLOOR`.
    """
    t3 = ca.fmax(t3, T3_FLOOR)
    s = ca.fmin(ca.fmax(t / t3, 0.0), 1.0)
    p = sum(c[k, :] * s**k for k in range(ORDER + 1))
    v = sum(k * c[k, :] * s ** (k - 1) for k in range(1, ORDER + 1)) / t3
    a = sum(k * (k - 1) * c[k, :] * s ** (k - 2) for k in range(2, ORDER + 1)) / t3**2
    return p.T, v.T, a.T


def physical_coeffs(c, t3):
    """Physical-time coefficients ``a_k = c_k / t3^k`` of Eq. (22) (CasADi or NumPy)."""
    return ca.vertcat(*[c[k, :] / t3**k for k in range(ORDER + 1)])


def to_body_expr(S_P, tau, slope, scheme: str = "WT"):
    """Eq. (38): ``C_P = W_R_C^T W_R_S S_P`` [m] (identity for WO)."""
    if _check_scheme(scheme) == "WO":
        return S_P
    return slope_rotation_expr(tau, slope) @ S_P


# ---------------------------------------------------------------------------------------------
# One leg, one plan: Eqs. (25)-(37) with status and finite fall-back
# ---------------------------------------------------------------------------------------------


def _param(params, name):
    return PARAMETERS.get(params, name)


def plan_leg_expr(l, L1, C_P1, tau, slope, params, p_fallback, scheme: str = "WT"):
    """Swing plan of one leg at lift-off.

    Args:
        l: leg base l_i in C (3) [m]; L1: signed L1 [m] (Eq. 31).
        C_P1: foot in C at lift-off (3) [m], from Eq. (1) of the actual joints.
        tau: actual attitude ``[yaw, pitch, roll]`` [rad] (Eq. 26).
        slope: ``[alpha_S, beta_S, gamma_S]`` [rad] (Eq. 21).
        params: PARAMETERS vector (S_x, S_y, S_theta, T, lam, h, H are used).
        p_fallback: a safe foot position (3) [m] used when C_P1 is not finite.
        scheme: ``"WT"`` or ``"WO"``.

    Returns:
        dict: ``coeffs`` (7, 3) normalised, ``t3``, ``status`` (:class:`SwingStatus`) and the
        seven boundary values ``p1, v1, a1, p2, p3, v3, a3``. On a non-OK status the
        coefficients hold the foot still (at S_P1 when it is finite, else at C_P1 or p_fallback).
    """
    wt = _check_scheme(scheme) == "WT"
    names = ("S_x", "S_y", "S_theta", "T", "lam", "h", "H")
    defaults = (0.0, 0.0, 0.0, 1.0, 0.5, 0.0, 1.0)
    p = {n: _param(params, n) for n in names}
    fin_C, fin_tau, fin_slope = is_finite(C_P1), is_finite(tau), is_finite(slope)
    fin_par = is_finite(ca.vertcat(*p.values()))
    finite = ca.logic_and(ca.logic_and(fin_C, fin_par), ca.logic_and(fin_tau, fin_slope))
    C_P1 = ca.if_else(fin_C, C_P1, p_fallback)
    tau = ca.if_else(fin_tau, tau, ca.DM.zeros(3))
    slope = ca.if_else(fin_slope, slope, ca.DM.zeros(3))
    p = {n: ca.if_else(fin_par, p[n], d) for n, d in zip(names, defaults, strict=True)}
    good_par = ca.logic_and(ca.logic_and(p["T"] > 0, p["H"] > 0), ca.logic_and(p["h"] >= 0, p["lam"] > 0))
    good_par = ca.logic_and(good_par, p["lam"] < 1)
    T = ca.if_else(good_par, p["T"], 1.0)
    lam = ca.if_else(good_par, p["lam"], 0.5)
    H = ca.if_else(good_par, p["H"], 1.0)
    if wt:
        beta, gamma = slope[1], slope[2]
        steep = ca.cos(beta) * ca.cos(gamma) < COS_TILT_MIN
        beta, gamma = ca.if_else(steep, 0.0, beta), ca.if_else(steep, 0.0, gamma)
        p1 = start_expr(C_P1, tau, slope)
    else:
        beta = gamma = 0.0
        steep = 0
        p1 = C_P1
    status = ca.if_else(
        ca.logic_not(finite),
        int(SwingStatus.NONFINITE),
        ca.if_else(
            ca.logic_not(good_par),
            int(SwingStatus.BAD_PARAMETER),
            ca.if_else(steep, int(SwingStatus.STEEP_SLOPE), int(SwingStatus.OK)),
        ),
    )
    t3 = ca.fmax((1 - lam) * T, T3_FLOOR)
    vx, vy, om = twist_expr(p["S_x"], p["S_y"], p["S_theta"], T, lam)
    v1, a1 = world_fixed_motion_expr(p1, vx, vy, om)
    P_S = hypothetical_foot_expr(l, L1, beta, gamma, H)
    p3, v3, a3 = landing_expr(P_S, p["S_x"], p["S_y"], p["S_theta"], vx, vy, om)
    p2 = mid_expr(p1, p3, p["h"])
    c = coeffs_expr(p1, v1, a1, p2, p3, v3, a3, t3)
    hold = ca.vertcat(p1.T, ca.DM.zeros(ORDER, 3))
    c = ca.if_else(status == 0, c, hold)
    bounds = {"p1": p1, "v1": v1, "a1": a1, "p2": p2, "p3": p3, "v3": v3, "a3": a3}
    return {"coeffs": c, "t3": t3, "status": status, **bounds}


# ---------------------------------------------------------------------------------------------
# CasADi Functions
# ---------------------------------------------------------------------------------------------


def _fallback(robot) -> np.ndarray:
    return np.asarray(robot.fk(robot.J_nominal), dtype=float)


def swing_plan_function(robot, scheme: str = "WT") -> ca.Function:
    """``swing_plan_<wt|wo>(C_P1[18], tau[3], slope[3], params[PARAMETERS]) -> coeffs[7x18], t3, status[6]``.

    All six legs are planned (fixed work); the controller keeps the columns ``3i..3i+2`` of the
    legs that lift off at this tick. ``coeffs`` are normalised (``a_k = c_k / t3^k``).
    """
    scheme = _check_scheme(scheme)
    C_P1 = ca.SX.sym("C_P1", 3 * N_LEGS)
    tau, slope = ca.SX.sym("tau", 3), ca.SX.sym("slope", 3)
    params = ca.SX.sym("params", PARAMETERS.size)
    fallback = _fallback(robot)
    kernel = _plan_leg_kernel(scheme)
    cols, status, t3 = [], [], None
    for i, leg in enumerate(robot.legs):
        coeffs, t3, st = kernel(ca.DM(leg.l), leg.L1, ca.DM(fallback[i]), C_P1[3 * i : 3 * i + 3], tau, slope, params)
        cols.append(coeffs)
        status.append(st)
    return ca.Function(
        f"swing_plan_{scheme.lower()}",
        [C_P1, tau, slope, params],
        [ca.horzcat(*cols), t3, ca.vertcat(*status)],
        ["C_P1", "tau", "slope", "params"],
        ["coeffs", "t3", "status"],
    )


def swing_eval_function(scheme: str = "WT") -> ca.Function:
    """``swing_eval_<wt|wo>(coeffs[7x18], t3, t_swing[6], tau[3], slope[3])`` -> C_P, S_P, S_v, S_a [18], status[6].

    Eqs. (22)-(24) in S and Eq. (38) to C with the actual attitude ``tau`` at this tick (WO: C = S,
    tau and slope unused). A non-finite tau or slope uses the identity rotation; a non-finite
    coefficient, t3 or t_swing gives ``C_P = 0`` and status 1 for that leg.
    """
    scheme = _check_scheme(scheme)
    c = ca.SX.sym("coeffs", ORDER + 1, 3 * N_LEGS)
    t3 = ca.SX.sym("t3")
    t_sw = ca.SX.sym("t_swing", N_LEGS)
    tau, slope = ca.SX.sym("tau", 3), ca.SX.sym("slope", 3)
    rot_ok = ca.logic_and(is_finite(tau), is_finite(slope))
    tau_s = ca.if_else(rot_ok, tau, ca.DM.zeros(3))
    slope_s = ca.if_else(rot_ok, slope, ca.DM.zeros(3))
    C_P, S_P, S_v, S_a, status = [], [], [], [], []
    for i in range(N_LEGS):
        ci = c[:, 3 * i : 3 * i + 3]
        ok = ca.logic_and(is_finite(ci), is_finite(ca.vertcat(t3, t_sw[i])))
        ci = ca.if_else(ok, ci, ca.DM.zeros(ORDER + 1, 3))
        p, v, a = eval_expr(ci, ca.if_else(ok, t3, 1.0), ca.if_else(ok, t_sw[i], 0.0))
        S_P.append(p)
        S_v.append(v)
        S_a.append(a)
        C_P.append(to_body_expr(p, tau_s, slope_s, scheme))
        status.append(ca.if_else(ok, 0, int(SwingStatus.NONFINITE)))
    return ca.Function(
        f"swing_eval_{scheme.lower()}",
        [c, t3, t_sw, tau, slope],
        [ca.vertcat(*C_P), ca.vertcat(*S_P), ca.vertcat(*S_v), ca.vertcat(*S_a), ca.vertcat(*status)],
        ["coeffs", "t3", "t_swing", "tau", "slope"],
        ["C_P", "S_P", "S_v", "S_a", "status"],
    )


@cache
def _plan_leg_kernel(scheme: str) -> ca.Function:
    """``swing_plan_leg_<wt|wo>(l, L1, p_fallback, C_P1, tau, slope, params) -> coeffs[7x3], t3, status``:
    one leg of :func:`swing_plan_function`, called (never inlined) so that the generated C holds it once."""
    l, L1, fb = ca.SX.sym("l", 3), ca.SX.sym("L1"), ca.SX.sym("p_fallback", 3)
    C_P1, tau, slope = ca.SX.sym("C_P1", 3), ca.SX.sym("tau", 3), ca.SX.sym("slope", 3)
    params = ca.SX.sym("params", PARAMETERS.size)
    out = plan_leg_expr(l, L1, C_P1, tau, slope, params, fb, scheme)
    return ca.Function(
        f"swing_plan_leg_{scheme.lower()}",
        [l, L1, fb, C_P1, tau, slope, params],
        [out["coeffs"], out["t3"], out["status"]],
        ["l", "L1", "p_fallback", "C_P1", "tau", "slope", "params"],
        ["coeffs", "t3", "status"],
        {"never_inline": True},
    )


@cache
def swing_leg_plan_function(scheme: str = "WT") -> ca.Function:
    """Per-leg plan with the geometry as inputs (robot independent).

    ``swing_leg_plan(l[3], L1, p_fallback[3], C_P1[3], tau[3], slope[3], params[PARAMETERS])
    -> coeffs[7x3], t3, status, p1, v1, a1, p2, p3, v3, a3``.
    """
    scheme = _check_scheme(scheme)
    l, L1, fb = ca.SX.sym("l", 3), ca.SX.sym("L1"), ca.SX.sym("p_fallback", 3)
    C_P1, tau, slope = ca.SX.sym("C_P1", 3), ca.SX.sym("tau", 3), ca.SX.sym("slope", 3)
    params = ca.SX.sym("params", PARAMETERS.size)
    out = plan_leg_expr(l, L1, C_P1, tau, slope, params, fb, scheme)
    names = ["coeffs", "t3", "status", "p1", "v1", "a1", "p2", "p3", "v3", "a3"]
    return ca.Function(
        f"swing_leg_plan_{scheme.lower()}",
        [l, L1, fb, C_P1, tau, slope, params],
        [out[n] for n in names],
        ["l", "L1", "p_fallback", "C_P1", "tau", "slope", "params"],
        names,
    )


@cache
def _leg_eval_function(scheme: str) -> ca.Function:
    c, t3, t = ca.SX.sym("coeffs", ORDER + 1, 3), ca.SX.sym("t3"), ca.SX.sym("t")
    tau, slope = ca.SX.sym("tau", 3), ca.SX.sym("slope", 3)
    p, v, a = eval_expr(c, t3, t)
    return ca.Function("swing_leg_eval", [c, t3, t, tau, slope], [p, v, a, to_body_expr(p, tau, slope, scheme)])


# ---------------------------------------------------------------------------------------------
# NumPy wrappers
# ---------------------------------------------------------------------------------------------


_vec = as_vector
_params = as_parameters


@dataclass(frozen=True)
class SwingPlan:
    """A planned swing of one leg (numeric).

    Attributes:
        leg: leg number 1..6.
        scheme: ``"WT"`` or ``"WO"``.
        coeffs: normalised coefficients (7, 3) of Eq. (25); ``a_k = c_k / t3^k``.
        t3: swing duration (1 - lam) T [s].
        boundary: the seven boundary values ``p1, v1, a1, p2, p3, v3, a3`` (in S; in C for WO).
    """

    leg: int
    scheme: str
    coeffs: np.ndarray
    t3: float
    boundary: dict

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration in S (C for WO) at swing time t [s] (Eqs. 22-24)."""
        p, v, a, _ = _leg_eval_function(self.scheme)(self.coeffs, self.t3, float(t), np.zeros(3), np.zeros(3))
        return np.asarray(p).ravel(), np.asarray(v).ravel(), np.asarray(a).ravel()

    def body(self, t: float, tau, slope) -> np.ndarray:
        """Foot in C [m] at swing time t [s] with the actual attitude tau and slope (Eq. 38)."""
        f = _leg_eval_function(self.scheme)
        out = f(self.coeffs, self.t3, float(t), _vec(tau, 3, "tau"), _vec(slope, 3, "slope"))
        return np.asarray(out[3]).ravel()

    @property
    def physical_coeffs(self) -> np.ndarray:
        """Coefficients ``a_k`` (7, 3) of Eq. (22) in physical time [m/s^k]."""
        return self.coeffs / self.t3 ** np.arange(ORDER + 1)[:, None]


def plan_swing(robot, leg: int, C_P1, tau, slope, params, scheme: str = "WT") -> SwingPlan:
    """Numeric swing plan of leg ``leg`` (1..6) at lift-off (Eqs. 25-37).

    Args:
        robot: the :class:`~hexocp.model.robot.Robot`.
        leg: leg number 1..6.
        C_P1: foot in C at lift-off (3) [m].
        tau: actual attitude [rad]; slope: ``[alpha_S, beta_S, gamma_S]`` [rad].
        params: :class:`~hexocp.presets.WalkingParameters` or a PARAMETERS vector.
        scheme: ``"WT"`` or ``"WO"``.

    Raises:
        InvalidInputError: a non-finite value, a bad parameter, or a slope too steep for Eq. (30).
    """
    scheme = _check_scheme(scheme)
    if leg not in range(1, N_LEGS + 1):
        raise InvalidInputError(f"leg = {leg} must be 1..6")
    C_P1, tau, slope, params = _vec(C_P1, 3, "C_P1"), _vec(tau, 3, "tau"), _vec(slope, 3, "slope"), _params(params)
    g = robot.legs[leg - 1]
    out = swing_leg_plan_function(scheme)(g.l, g.L1, _fallback(robot)[leg - 1], C_P1, tau, slope, params)
    status = int(out[2])
    if status == SwingStatus.BAD_PARAMETER:
        p = {k: float(v[0]) for k, v in PARAMETERS.unpack(params).items() if v.size == 1}
        checks = (
            (p["T"] > 0, f"cycle time T = {p['T']} s must be > 0"),
            (0 < p["lam"] < 1, f"duty factor lam = {p['lam']} must lie in (0, 1)"),
            (p["H"] > 0, f"body height H = {p['H']} m must be > 0"),
            (p["h"] >= 0, f"step height h = {p['h']} m must be >= 0"),
        )
        raise InvalidInputError("; ".join(msg for ok, msg in checks if not ok))
    if status == SwingStatus.STEEP_SLOPE:
        cc = np.cos(slope[1]) * np.cos(slope[2])
        raise InvalidInputError(
            f"slope pitch {slope[1]:.4g} rad, roll {slope[2]:.4g} rad: cos(beta_S) cos(gamma_S) = {cc:.4g} "
            f"is below {COS_TILT_MIN} (Eq. 30)"
        )
    if status != SwingStatus.OK:
        raise InvalidInputError(f"swing plan of leg {leg} failed with status {SwingStatus(status).name}")
    names = ("p1", "v1", "a1", "p2", "p3", "v3", "a3")
    boundary = {n: np.asarray(v).ravel() for n, v in zip(names, out[3:], strict=True)}
    return SwingPlan(leg, scheme, np.asarray(out[0]), float(out[1]), boundary)


def hypothetical_foot(robot, leg: int, slope, H: float) -> np.ndarray:
    """Numeric Eqs. (28)-(32): hypothetical stance foot of leg 1..6 in S [m]."""
    if leg not in range(1, N_LEGS + 1):
        raise InvalidInputError(f"leg = {leg} must be 1..6")
    slope = _vec(slope, 3, "slope")
    H = float(_vec(H, 1, "H")[0])
    if not H > 0:
        raise InvalidInputError(f"body height H = {H} m must be > 0")
    g = robot.legs[leg - 1]
    return np.asarray(_HYPO(g.l, g.L1, slope[1], slope[2], H)).ravel()


def _hypo_function() -> ca.Function:
    l, L1, b, g, H = ca.SX.sym("l", 3), ca.SX.sym("L1"), ca.SX.sym("b"), ca.SX.sym("g"), ca.SX.sym("H")
    return ca.Function("hypothetical_foot", [l, L1, b, g, H], [hypothetical_foot_expr(l, L1, b, g, H)])


_HYPO = _hypo_function()


__all__ = [
    "COS_TILT_MIN",
    "ORDER",
    "SCHEMES",
    "SwingPlan",
    "SwingStatus",
    "coeffs_expr",
    "eval_expr",
    "hypothetical_foot",
    "hypothetical_foot_expr",
    "landing_expr",
    "mid_expr",
    "physical_coeffs",
    "plan_leg_expr",
    "plan_swing",
    "slope_rotation_expr",
    "start_expr",
    "swing_eval_function",
    "swing_leg_plan_function",
    "swing_plan_function",
    "to_body_expr",
    "world_fixed_motion_expr",
]
