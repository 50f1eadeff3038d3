"""Stage 2, support legs: body twist (Eq. 35), body displacement (Eqs. 39-40), support feet (41-42).

During one attitude adjustment cycle ``t_r in [0, T_r]`` the support feet are fixed in the world
frame W, which is fixed at the start of the cycle: origin at the body origin C, z up, x along the
heading of C (so yaws in W are measured from the cycle's start heading, ERRATA.md Eq. 42).

* Eq. (35): body twist in the slope frame S, ``v = [S_x, S_y] / (lam T)``, ``omega = S_theta / (lam T)``.
* Eq. (39): ``W_V = W_R_S [vx, vy, 0]`` with ``W_R_S = R(0, beta_S, gamma_S)`` (yaw 0 in W).
* Eq. (40): ``W_Q(t_r) = int_0^t_r W_V dt``. For steering (omega != 0) the velocity turns with the
  body about the world z axis, ``W_V(t) = Rz(omega t) W_V(0)``, which integrates in closed form to
  ``W_Q = [t V(omega t) u_xy ; t u_z]`` with ``u = W_V(0)`` and the turn matrix
  ``V(phi) = [[sin phi, -(1 - cos phi)], [1 - cos phi, sin phi]] / phi`` (V = I at phi = 0).
  For omega = 0 this is exactly Eq. (40), ``W_Q = W_V t_r``.
* Eq. (41) generalised (anchor): ``W_P_i = R(tau) C_P_i + W_Q``; at the cycle start ``W_Q = 0`` and
  tau is the IMU attitude with yaw 0 (Eq. 41). The same expression anchors a foot that touches
  down during the cycle.
* Eq. (42), corrected (ERRATA.md): ``C_P_i(t_r) = R(t_r)^T (W_P_i0 - W_Q(t_r))`` with R from the
  planned attitude in W, :func:`cycle_attitude_expr`.

Steering term: the planned attitude in W is ``[yaw(t_r) - yaw_0 + omega t_r, pitch(t_r), roll(t_r)]``
where ``yaw(t_r)`` comes from the Eq. (4) polynomial and yaw_0 is the heading at the cycle start.
Either the Stage 1 yaw polynomial regulates only the deviation from the steering motion (pass
omega from Eq. 35), or it carries the steering itself (pass omega = 0); never both.

Units: [m], [s], [rad]. Multi-leg quantities are ``(6, 3)`` leg-major in Python and 18-vectors
``[leg1 x, y, z, leg2 x, ...]`` in the CasADi Functions.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..exceptions import InvalidInputError
from ..model.layout import PARAMETERS, as_parameters, as_vector
from ..model.rotations import rot_zyx, rotation_matrix

#: Below |phi| < PHI_SERIES [rad] the turn matrix V(phi) uses its Taylor series (error < 1e-17).
PHI_SERIES = 1e-3
#: lam*T below this is floored in the symbolic Eq. (35) [s] (no division by zero).
SUPPORT_TIME_FLOOR = 1e-6

N_LEGS = 6


def _legs(flat):
    """(6, 3) leg-major matrix from an 18-vector (CasADi)."""
    return ca.reshape(flat, 3, N_LEGS).T


def _flat(legs):
    """Leg-major 18-vector from a (6, 3) matrix (CasADi)."""
    return ca.vec(legs.T)


def twist_expr(S_x, S_y, S_theta, T, lam):
    """Eq. (35): body twist ``(vx [m/s], vy [m/s], omega [rad/s])`` in S from the gait parameters.

    ``lam * T`` is floored at :data:`SUPPORT_TIME_FLOOR` so the expression stays finite.
    """
    t_support = ca.fmax(lam * T, SUPPORT_TIME_FLOOR)
    return S_x / t_support, S_y / t_support, S_theta / t_support


def turn_sincos_expr(phi):
    """``(sin(phi)/phi, (1 - cos(phi))/phi)`` [-], finite at phi = 0 (series below PHI_SERIES)."""
    small = ca.fabs(phi) < PHI_SERIES
    safe = ca.if_else(small, 1.0, phi)
    phi2 = phi * phi
    sinc = ca.if_else(small, 1 - phi2 / 6 + phi2 * phi2 / 120, ca.sin(safe) / safe)
    cosc = ca.if_else(small, phi / 2 - phi * phi2 / 24 + phi * phi2 * phi2 / 720, (1 - ca.cos(safe)) / safe)
    return sinc, cosc


def turn_matrix_expr(phi):
    """Turn matrix ``V(phi) = [[sin, -(1 - cos)], [1 - cos, sin]] / phi`` (2x2), V(0) = I.

    ``t V(omega t) v`` is the displacement after time t of a point moving with velocity v in a
    frame turning at omega (ERRATA.md Eq. 33; Eq. 40 with steering).
    """
    sinc, cosc = turn_sincos_expr(phi)
    return ca.vertcat(ca.horzcat(sinc, -cosc), ca.horzcat(cosc, sinc))


def world_velocity_expr(slope, vx, vy):
    """Eq. (39): ``W_V = R(0, beta_S, gamma_S) [vx, vy, 0]`` [m/s] (yaw measured in W, i.e. 0).

    Args:
        slope: ``[alpha_S, beta_S, gamma_S]`` [rad]; alpha_S is not used (W's x is the heading).
    """
    return rot_zyx(0, slope[1], slope[2]) @ ca.vertcat(vx, vy, 0)


def displacement_expr(slope, vx, vy, omega, t_r):
    """Eq. (40) with the steering term: body displacement ``W_Q(t_r)`` and velocity ``W_V(t_r)`` [m, m/s].

    ``W_Q = [t V(omega t) u_xy ; t u_z]`` and ``W_V = Rz(omega t) u`` with ``u`` from Eq. (39).
    """
    u = world_velocity_expr(slope, vx, vy)
    phi = omega * t_r
    V = turn_matrix_expr(phi)
    q_xy = t_r * (V @ u[0:2])
    c, s = ca.cos(phi), ca.sin(phi)
    w_v = ca.vertcat(c * u[0] - s * u[1], s * u[0] + c * u[1], u[2])
    return ca.vertcat(q_xy, t_r * u[2]), w_v


def cycle_attitude_expr(tau_plan, yaw0, omega, t_r):
    """Planned attitude in W: ``[yaw - yaw0 + omega t_r, pitch, roll]`` [rad] (Eq. 42, steering term).

    Args:
        tau_plan: planned ``[yaw, pitch, roll]`` from Eq. (4) [rad], yaw in the IMU's world.
        yaw0: heading at the cycle start (the IMU yaw at t_r = 0) [rad].
        omega: steering yaw rate of Eq. (35) [rad/s], or 0 if the yaw polynomial steers.
        t_r: time in the adjustment cycle [s].
    """
    return ca.vertcat(tau_plan[0] - yaw0 + omega * t_r, tau_plan[1], tau_plan[2])


def anchor_expr(C_P, tau, W_Q):
    """Eq. (41), generalised: world anchor ``W_P = R(tau) C_P + W_Q`` [m] of a support foot.

    Args:
        C_P: foot in C, a 3-vector or a (6, 3) matrix [m].
        tau: body attitude in W ``[yaw, pitch, roll]`` [rad] (at the cycle start: yaw 0, IMU pitch, roll).
        W_Q: body displacement in W [m] (0 at the cycle start).
    """
    R = rot_zyx(tau[0], tau[1], tau[2])
    if C_P.shape == (3, 1):
        return R @ C_P + W_Q
    return (R @ C_P.T + ca.repmat(W_Q, 1, C_P.shape[0])).T


def support_expr(W_P0, tau, W_Q):
    """Eq. (42), corrected: support feet in C, ``C_P = R(tau)^T (W_P0 - W_Q)`` [m].

    Args:
        W_P0: world anchors, a 3-vector or (6, 3) matrix [m] (Eq. 41).
        tau: planned attitude in W at this tick [rad] (:func:`cycle_attitude_expr`).
        W_Q: body displacement in W at this tick [m] (:func:`displacement_expr`).
    """
    R = rot_zyx(tau[0], tau[1], tau[2])
    if W_P0.shape == (3, 1):
        return R.T @ (W_P0 - W_Q)
    return (R.T @ (W_P0.T - ca.repmat(W_Q, 1, W_P0.shape[0]))).T


# ---------------------------------------------------------------------------------------------
# CasADi Functions (flat leg-major 18-vectors, parameters as the PARAMETERS layout)
# ---------------------------------------------------------------------------------------------


def displacement_function() -> ca.Function:
    """``support_displacement(slope[3], params[PARAMETERS], t_r) -> W_Q[3], W_V[3], twist[3]`` (Eqs. 35, 39, 40).

    ``twist = [vx, vy, omega]`` [m/s, m/s, rad/s] of Eq. (35); ``params`` is the PARAMETERS layout.
    """
    slope = ca.SX.sym("slope", 3)
    params = ca.SX.sym("params", PARAMETERS.size)
    t_r = ca.SX.sym("t_r")
    p = {n: PARAMETERS.get(params, n) for n in ("S_x", "S_y", "S_theta", "T", "lam")}
    vx, vy, om = twist_expr(p["S_x"], p["S_y"], p["S_theta"], p["T"], p["lam"])
    W_Q, W_V = displacement_expr(slope, vx, vy, om, t_r)
    return ca.Function(
        "support_displacement",
        [slope, params, t_r],
        [W_Q, W_V, ca.vertcat(vx, vy, om)],
        ["slope", "params", "t_r"],
        ["W_Q", "W_V", "twist"],
    )


def anchor_function() -> ca.Function:
    """``support_anchor(C_P[18], tau[3], W_Q[3]) -> W_P[18]`` (Eq. 41 generalised)."""
    C_P = ca.SX.sym("C_P", 3 * N_LEGS)
    tau = ca.SX.sym("tau", 3)
    W_Q = ca.SX.sym("W_Q", 3)
    return ca.Function(
        "support_anchor", [C_P, tau, W_Q], [_flat(anchor_expr(_legs(C_P), tau, W_Q))], ["C_P", "tau", "W_Q"], ["W_P"]
    )


def support_function() -> ca.Function:
    """``support_legs(W_P0[18], tau[3], W_Q[3]) -> C_P[18]`` (Eq. 42 corrected)."""
    W_P0 = ca.SX.sym("W_P0", 3 * N_LEGS)
    tau = ca.SX.sym("tau", 3)
    W_Q = ca.SX.sym("W_Q", 3)
    return ca.Function(
        "support_legs", [W_P0, tau, W_Q], [_flat(support_expr(_legs(W_P0), tau, W_Q))], ["W_P0", "tau", "W_Q"], ["C_P"]
    )


def cycle_attitude_function() -> ca.Function:
    """``cycle_attitude(tau_plan[3], yaw0, omega, t_r) -> tau_W[3]`` (planned attitude in W)."""
    tau = ca.SX.sym("tau_plan", 3)
    yaw0, om, t_r = ca.SX.sym("yaw0"), ca.SX.sym("omega"), ca.SX.sym("t_r")
    return ca.Function(
        "cycle_attitude",
        [tau, yaw0, om, t_r],
        [cycle_attitude_expr(tau, yaw0, om, t_r)],
        ["tau_plan", "yaw0", "omega", "t_r"],
        ["tau_W"],
    )


_DISPLACEMENT = displacement_function()
_ANCHOR = anchor_function()
_SUPPORT = support_function()


# ---------------------------------------------------------------------------------------------
# NumPy wrappers
# ---------------------------------------------------------------------------------------------


_vec = as_vector
_params = as_parameters


def body_twist(S_x: float, S_y: float, S_theta: float, T: float, lam: float) -> np.ndarray:
    """Numeric Eq. (35): ``[vx, vy, omega]`` [m/s, m/s, rad/s].

    Raises:
        InvalidInputError: lam*T is not positive, or a value is not finite.
    """
    S_x, S_y, S_theta, T, lam = _vec([S_x, S_y, S_theta, T, lam], 5, "[S_x, S_y, S_theta, T, lam]")
    if not lam * T > 0:
        raise InvalidInputError(f"the support time lam*T = {lam * T} s must be > 0")
    return np.array([S_x, S_y, S_theta]) / (lam * T)


def body_displacement(slope, params, t_r: float) -> tuple[np.ndarray, np.ndarray]:
    """Numeric Eqs. (39)-(40): ``(W_Q, W_V)`` [m, m/s] at ``t_r`` [s] of a cycle.

    Args:
        slope: ``[alpha_S, beta_S, gamma_S]`` [rad].
        params: a :class:`~hexocp.presets.WalkingParameters` or a PARAMETERS vector.
        t_r: time since the cycle start [s].
    """
    W_Q, W_V, _ = _DISPLACEMENT(_vec(slope, 3, "slope"), _params(params), float(_vec(t_r, 1, "t_r")[0]))
    return np.asarray(W_Q).ravel(), np.asarray(W_V).ravel()


def support_anchor(C_P, tau, W_Q=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Numeric Eq. (41): world anchors (6, 3) [m] of feet ``C_P`` (6, 3) at attitude ``tau`` in W."""
    out = _ANCHOR(_vec(C_P, 18, "C_P"), _vec(tau, 3, "tau"), _vec(W_Q, 3, "W_Q"))
    return np.asarray(out).reshape(N_LEGS, 3)


def support_feet(W_P0, tau, W_Q) -> np.ndarray:
    """Numeric Eq. (42): support feet in C (6, 3) [m] for anchors ``W_P0`` (6, 3), attitude tau in W."""
    out = _SUPPORT(_vec(W_P0, 18, "W_P0"), _vec(tau, 3, "tau"), _vec(W_Q, 3, "W_Q"))
    return np.asarray(out).reshape(N_LEGS, 3)


def cycle_rotation(tau_plan, yaw0: float, omega: float, t_r: float) -> np.ndarray:
    """Numeric ``R(t_r)`` of Eq. (42): the planned attitude in W as a rotation matrix."""
    tau = _vec(tau_plan, 3, "tau_plan")
    return rotation_matrix([tau[0] - yaw0 + omega * t_r, tau[1], tau[2]])


__all__ = [
    "PHI_SERIES",
    "anchor_expr",
    "anchor_function",
    "body_displacement",
    "body_twist",
    "cycle_attitude_expr",
    "cycle_attitude_function",
    "cycle_rotation",
    "displacement_expr",
    "displacement_function",
    "support_anchor",
    "support_expr",
    "support_feet",
    "support_function",
    "turn_matrix_expr",
    "turn_sincos_expr",
    "twist_expr",
    "world_velocity_expr",
]
