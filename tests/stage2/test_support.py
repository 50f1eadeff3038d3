"""Support legs (Eqs. 35, 39-42): kinematic replay, displacement against integration, turn matrix."""

import numpy as np
import pytest
from conftest import random_joints
from scipy.integrate import quad, solve_ivp
from scipy.spatial.transform import Rotation

from hexocp.exceptions import InvalidInputError
from hexocp.model.layout import PARAMETERS, WALKING_FIELDS
from hexocp.presets import load_preset
from hexocp.stage1.attitude import attitude_coeffs, attitude_eval
from hexocp.stage2.support import (
    body_displacement,
    body_twist,
    cycle_attitude_function,
    displacement_function,
    support_anchor,
    support_feet,
    turn_matrix_expr,
)


def R(angles):
    return Rotation.from_euler("ZYX", angles).as_matrix()


def params(**kw):
    base = load_preset("table2").as_dict()
    base.update(kw)
    return PARAMETERS.pack({f.name: base[f.name] for f in WALKING_FIELDS})


def test_eq35_twist_of_table2():
    """Table 2: v = S_x / (lam T) = 0.55 / 5 = 0.11 m/s (Eq. 35)."""
    np.testing.assert_allclose(body_twist(0.55, 0.0, 0.0, 10.0, 0.5), [0.11, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(body_twist(0.3, -0.1, 0.2, 8.0, 0.75), [0.05, -0.1 / 6, 0.2 / 6], atol=1e-15)
    with pytest.raises(InvalidInputError, match=r"lam\*T = 0"):
        body_twist(0.5, 0, 0, 10.0, 0.0)


@pytest.mark.parametrize("S_theta", [0.0, 0.3])
def test_kinematic_replay_support_feet_fixed_in_world(robot, rng, S_theta):
    """Body moved along its planned pose (Eq. 8 attitude, W_Q of Eq. 40) on a slope: the support
    feet of Eq. (42), reconstructed as R(t) C_P(t) + W_Q(t), stay at their Eq. (41) anchors, 1e-9 m."""
    p = params(S_theta=S_theta, S_y=0.12, T_r=2.5)
    q = PARAMETERS.unpack(p)
    T_r = float(q["T_r"][0])
    omega = S_theta / (float(q["lam"][0]) * float(q["T"][0]))
    slope = np.array([0.4, -0.15, 0.06])
    tau_ini = np.array([0.4, 0.05, -0.03])  # IMU attitude: yaw 0.4 rad in the IMU world
    coeffs = attitude_coeffs(tau_ini, [0.02, -0.04, 0.03], [0.0, 0.1, -0.05], [0.4, -0.02, 0.02], T_r)
    C_P0 = robot.fk(random_joints(robot, rng, 1, shrink=0.5)[0])
    R0 = R([0.0, *tau_ini[1:]])  # yaw measured from the cycle's start heading
    W_P0 = support_anchor(C_P0, [0.0, *tau_ini[1:]])
    np.testing.assert_allclose(W_P0, C_P0 @ R0.T, atol=1e-12)  # Eq. (41)
    attitude_W = cycle_attitude_function()
    worst = 0.0
    for t in np.linspace(0.0, T_r, 41):
        tau = attitude_eval(coeffs, t)[0]
        tau_W = np.asarray(attitude_W(tau, tau_ini[0], omega, t)).ravel()
        W_Q = body_displacement(slope, p, t)[0]
        C_P = support_feet(W_P0, tau_W, W_Q)
        if t == 0.0:
            np.testing.assert_allclose(C_P, C_P0, atol=1e-12)
        world = C_P @ R(tau_W).T + W_Q
        worst = max(worst, np.max(np.abs(world - W_P0)))
    assert worst < 1e-9


def test_displacement_is_the_integral_of_the_world_velocity():
    """W_Q(t) = int W_V dt, with W_V(t) = Rz(omega t) R(0, beta_S, gamma_S) [vx, vy, 0] (Eqs. 39-40),
    integrated by solve_ivp (1e-10 m); for omega = 0 it is W_V t; W_V is parallel to the slope."""
    slope = np.array([1.0, -0.2, 0.1])
    n = R([0.0, *slope[1:]]) @ [0, 0, 1]
    f = displacement_function()
    for S_theta in (0.0, 0.4, -0.25):
        p = params(S_theta=S_theta, S_y=-0.08)
        q = PARAMETERS.unpack(p)
        t_sup = float(q["lam"][0] * q["T"][0])
        v = np.array([q["S_x"][0], q["S_y"][0], 0.0]) / t_sup
        omega = S_theta / t_sup
        u = R([0.0, *slope[1:]]) @ v

        def W_V(t, _y, omega=omega, u=u):
            return R([omega * t, 0, 0]) @ u

        sol = solve_ivp(W_V, (0, 4.0), np.zeros(3), method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
        for t in (0.0, 0.7, 2.5, 4.0):
            W_Q, W_V_t, twist = (np.asarray(x).ravel() for x in f(slope, p, t))
            np.testing.assert_allclose(W_Q, sol.sol(t), atol=1e-10)
            np.testing.assert_allclose(W_V_t, W_V(t, None), atol=1e-14)
            np.testing.assert_allclose(twist, [v[0], v[1], omega], atol=1e-15)
            if omega == 0:
                np.testing.assert_allclose(W_Q, u * t, atol=1e-14)  # Eq. (40) as printed
                assert abs(W_Q @ n) < 1e-12  # straight walking stays parallel to the slope
            # finite difference of W_Q is W_V
            h = 1e-5
            fd = (np.asarray(f(slope, p, t + h)[0]) - np.asarray(f(slope, p, t - h)[0])).ravel() / (2 * h)
            np.testing.assert_allclose(fd, W_V_t, atol=1e-9)
        assert abs(W_V(0, None) @ n) < 1e-15  # Eq. (39): the body moves along the slope


def test_turn_matrix_is_the_mean_rotation_and_continuous_at_zero():
    """V(phi) = (1/phi) int_0^phi Rz(s) ds (scipy quad, 1e-13), V(0) = I, smooth across the series switch."""
    import casadi as ca

    x = ca.SX.sym("phi")
    V = ca.Function("V", [x], [turn_matrix_expr(x)])
    for phi in (-0.6, -1e-2, 2e-3, 0.2, 1.0):
        mean = (
            np.array([[quad(lambda s, i=i, j=j: R([s, 0, 0])[i, j], 0, phi)[0] for j in range(2)] for i in range(2)])
            / phi
        )
        np.testing.assert_allclose(np.asarray(V(phi)), mean, atol=1e-13)
    np.testing.assert_allclose(np.asarray(V(0.0)), np.eye(2), atol=0)
    below, above = np.asarray(V(1e-3 - 1e-12)), np.asarray(V(1e-3 + 1e-12))
    np.testing.assert_allclose(below, above, atol=1e-15)
    assert np.all(np.isfinite(np.asarray(V(1e-300))))


def test_numeric_wrappers_reject_bad_input(robot):
    P = robot.fk(robot.J_nominal)
    with pytest.raises(InvalidInputError, match=r"W_P0"):
        support_feet(np.full((6, 3), np.nan), np.zeros(3), np.zeros(3))
    with pytest.raises(InvalidInputError, match=r"tau must have 3"):
        support_anchor(P, np.zeros(2))
    with pytest.raises(InvalidInputError, match=r"PARAMETERS"):
        body_displacement(np.zeros(3), np.zeros(5), 1.0)
