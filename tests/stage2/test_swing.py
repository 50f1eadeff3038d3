"""Swing legs (Eqs. 22-38, corrected): boundary conditions, derivatives, exact landing, continuity
with the support phase in joint space, and the WT / WO landing on a slope (paper Fig. 6).

Expected values are re-derived here in NumPy/SciPy from the definitions (rotations from
scipy.spatial.transform, cross products, a vertical line through the hip, solve_ivp), not from
hexocp.stage2.swing.
"""

import casadi as ca
import numpy as np
import pytest
from conftest import random_joints
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from hexocp.exceptions import InvalidInputError
from hexocp.model.layout import PARAMETERS, WALKING_FIELDS
from hexocp.presets import load_preset
from hexocp.stage2.support import body_displacement, support_anchor, support_feet
from hexocp.stage2.swing import (
    SwingStatus,
    plan_swing,
    swing_eval_function,
    swing_plan_function,
)
from hexocp.stage2.terrain import slope_function

EZ = np.array([0.0, 0.0, 1.0])


def R(angles):
    """ZYX rotation Rz(yaw) Ry(pitch) Rx(roll), independently of hexocp.model.rotations."""
    return Rotation.from_euler("ZYX", angles).as_matrix()


def params_vec(**kw):
    base = load_preset("table2").as_dict()
    base.update(kw)
    return PARAMETERS.pack({k: base[k] for k in (f.name for f in WALKING_FIELDS)})


def expected_boundary(robot, leg, C_P1, tau, slope, p, scheme):
    """The seven boundary values of Eqs. (26)-(37), from first principles."""
    g = robot.legs[leg]
    q = PARAMETERS.unpack(p)
    Sx, Sy, St, T, lam, h, H = (float(q[n][0]) for n in ("S_x", "S_y", "S_theta", "T", "lam", "h", "H"))
    v = np.array([Sx, Sy, 0.0]) / (lam * T)
    w = np.array([0.0, 0.0, St / (lam * T)])
    if scheme == "WT":
        R_S = R([tau[0], slope[1], slope[2]])
        p1 = R_S.T @ R(tau) @ C_P1
    else:
        R_S = np.eye(3)
        p1 = np.array(C_P1, dtype=float)
    # hypothetical stance: on the world vertical through the hip-plane point l + (0, L1, 0), at z_S = -H
    b = np.array(g.l) + [0.0, g.L1, 0.0]
    down = R_S.T @ EZ
    P_S = b + (-H - b[2]) / down[2] * down
    phi = St / 2
    Rz = R([phi, 0, 0])[:2, :2]
    V = np.eye(2) if phi == 0 else np.array([[np.sin(phi), np.cos(phi) - 1], [1 - np.cos(phi), np.sin(phi)]]) / phi
    p3 = np.r_[Rz @ P_S[:2] + V @ [Sx / 2, Sy / 2], P_S[2]]
    v1 = -v - np.cross(w, p1)
    a1 = -np.cross(w, v1)  # d/dt of (-v - w x p) for a world-fixed foot
    v3 = -v - np.cross(w, p3)
    a3 = -np.cross(w, v3)
    p2 = np.r_[(p1[:2] + p3[:2]) / 2, max(p1[2], p3[2]) + h]
    return {"p1": p1, "v1": v1, "a1": a1, "p2": p2, "p3": p3, "v3": v3, "a3": a3}, (1 - lam) * T


def random_case(robot, rng):
    leg = int(rng.integers(6))
    C_P1 = robot.fk(random_joints(robot, rng, 1, shrink=0.6)[0])[leg]
    tau = np.r_[rng.uniform(-np.pi, np.pi), rng.uniform(-0.15, 0.15, 2)]
    slope = np.r_[tau[0], rng.uniform(-0.2, 0.2, 2)]
    p = params_vec(
        S_x=rng.uniform(-0.4, 0.6),
        S_y=rng.uniform(-0.2, 0.2),
        S_theta=rng.uniform(-0.35, 0.35),
        T=rng.uniform(4, 12),
        lam=rng.uniform(0.5, 0.8),
        h=rng.uniform(0.05, 0.25),
        H=rng.uniform(1.1, 1.5),
        T_r=1.0,
    )
    return leg, C_P1, tau, slope, p


@pytest.mark.parametrize("scheme", ["WT", "WO"])
def test_seven_boundary_conditions(robot, rng, scheme):
    """p, v, a at t1 = 0 and t3, and p at t2 = t3/2, equal Eqs. (26)-(37) in S within 1e-9."""
    for _ in range(25):
        leg, C_P1, tau, slope, p = random_case(robot, rng)
        plan = plan_swing(robot, leg + 1, C_P1, tau, slope, p, scheme)
        exp, t3 = expected_boundary(robot, leg, C_P1, tau, slope, p, scheme)
        assert plan.t3 == pytest.approx(t3, abs=1e-12)
        p0, v0, a0 = plan.at(0.0)
        pm, _, _ = plan.at(t3 / 2)
        pe, ve, ae = plan.at(t3)
        for got, key in ((p0, "p1"), (v0, "v1"), (a0, "a1"), (pm, "p2"), (pe, "p3"), (ve, "v3"), (ae, "a3")):
            np.testing.assert_allclose(got, exp[key], atol=1e-9, err_msg=f"{scheme} {key}")


def test_eq23_eq24_match_finite_differences(robot, rng):
    """Velocity (Eq. 23) and acceleration (Eq. 24) equal central differences of Eq. (22), 1e-7."""
    for _ in range(10):
        leg, C_P1, tau, slope, p = random_case(robot, rng)
        plan = plan_swing(robot, leg + 1, C_P1, tau, slope, p)
        h = 1e-5
        for t in rng.uniform(0.05, 0.95, 5) * plan.t3:
            (pm, vm, _), (_, v0, a0), (pp, vp, _) = plan.at(t - h), plan.at(t), plan.at(t + h)
            np.testing.assert_allclose((pp - pm) / (2 * h), v0, atol=1e-7)
            np.testing.assert_allclose((vp - vm) / (2 * h), a0, atol=1e-7)


def test_physical_coefficients_give_eq22(robot, rng):
    """a_k = c_k / t3^k evaluates Eq. (22) in physical time like the normalised form, 1e-12 m."""
    leg, C_P1, tau, slope, p = random_case(robot, rng)
    plan = plan_swing(robot, leg + 1, C_P1, tau, slope, p)
    a = plan.physical_coeffs
    for t in np.linspace(0, plan.t3, 7):
        np.testing.assert_allclose(sum(a[k] * t**k for k in range(7)), plan.at(t)[0], atol=1e-12)


def test_eq38_undoes_eq26_at_liftoff(robot, rng):
    """At t = 0 the swing foot in C is the lift-off foot C_P1 (Eq. 38 = inverse of Eq. 26), 1e-12 m."""
    for _ in range(10):
        leg, C_P1, tau, slope, p = random_case(robot, rng)
        plan = plan_swing(robot, leg + 1, C_P1, tau, slope, p)
        np.testing.assert_allclose(plan.body(0.0, tau, slope), C_P1, atol=1e-12)
        # and at every t, C_P = R_C^T R_S S_P with the actual attitude
        t = 0.3 * plan.t3
        np.testing.assert_allclose(
            plan.body(t, tau, slope), R(tau).T @ R([tau[0], *slope[1:]]) @ plan.at(t)[0], atol=1e-12
        )


# ---------------------------------------------------------------------------------------------
# Eq. (33): exact landing point against an integrated constant body twist
# ---------------------------------------------------------------------------------------------


def _twist_landing(P_S, v, omega, duration):
    """Body-relative position at touchdown of a world-fixed foot that is at P_S at mid-stance.

    In S the foot moves with dp/dt = -v - omega e_z x p; integrate backwards over half a support.
    """

    def rhs(_, p):
        return -v - np.cross([0.0, 0.0, omega], p)

    sol = solve_ivp(rhs, (duration, 0.0), P_S, method="DOP853", rtol=1e-12, atol=1e-13)
    return sol.y[:, -1], rhs


def test_exact_landing_equals_integrated_twist_and_printed_eq33_misses(robot, capsys):
    """Eq. (33) corrected = integration of (v, omega) for lam T / 2 (1e-9 m); Eq. (34), (36) hold.

    The printed Eq. (33), Rz(phi) P_S + [Sx/2, Sy/2], misses by > 10 mm at S_theta = 20 deg.
    """
    S_theta = np.deg2rad(20.0)
    p = params_vec(S_theta=S_theta, S_y=0.1)
    q = PARAMETERS.unpack(p)
    Sx, Sy, T, lam = (float(q[n][0]) for n in ("S_x", "S_y", "T", "lam"))
    v = np.array([Sx, Sy, 0.0]) / (lam * T)
    omega = S_theta / (lam * T)
    slope = np.array([0.0, -0.1, 0.05])
    worst_printed = 0.0
    for leg in range(6):
        C_P1 = robot.fk(robot.J_nominal)[leg]
        plan = plan_swing(robot, leg + 1, C_P1, np.zeros(3), slope, p)
        P_S = _hypothetical(robot, leg, slope, float(q["H"][0]))
        p_int, rhs = _twist_landing(P_S, v, omega, lam * T / 2)
        p3 = plan.boundary["p3"]
        np.testing.assert_allclose(p3, p_int, atol=1e-9)
        # Eq. (34): the landing velocity is the ground's velocity in S
        np.testing.assert_allclose(plan.boundary["v3"], rhs(0, p3), atol=1e-12)
        # Eq. (36): closed-form acceleration vs a central difference along the integrated path
        d = 1e-4
        p_plus = solve_ivp(rhs, (0, d), p3, method="DOP853", rtol=1e-13, atol=1e-14).y[:, -1]
        p_minus = solve_ivp(rhs, (0, -d), p3, method="DOP853", rtol=1e-13, atol=1e-14).y[:, -1]
        a_fd = (rhs(0, p_plus) - rhs(0, p_minus)) / (2 * d)
        np.testing.assert_allclose(plan.boundary["a3"], a_fd, atol=1e-9)
        phi = S_theta / 2
        printed = np.r_[R([phi, 0, 0])[:2, :2] @ P_S[:2] + [Sx / 2, Sy / 2], P_S[2]]
        worst_printed = max(worst_printed, np.linalg.norm(printed - p_int))
    with capsys.disabled():
        print(
            f"\n  Eq. (33) at S_theta = 20 deg: printed form misses the integrated one by {worst_printed * 1e3:.1f} mm"
        )
    assert worst_printed > 0.010


def _hypothetical(robot, leg, slope, H):
    """Foot vertically below the hip-plane point l + (0, L1, 0), at z_S = -H (Eqs. 28-32 by geometry)."""
    g = robot.legs[leg]
    b = np.array(g.l) + [0.0, g.L1, 0.0]
    down = R([0.0, slope[1], slope[2]]).T @ EZ
    return b + (-H - b[2]) / down[2] * down


# ---------------------------------------------------------------------------------------------
# A full Table 2 swing in joint space, continuous with the support phase (Eq. 42)
# ---------------------------------------------------------------------------------------------


def _attitude(t):
    """Actual (= planned) body attitude, a smooth sway of about 1 deg [rad]."""
    return np.array([0.0, 0.02 * np.sin(2 * np.pi * t / 3.0), 0.015 * np.cos(2 * np.pi * t / 2.3)])


def _ik_many(robot, P_list):
    f = robot.ik_function.map(len(P_list))
    J, status = f(ca.horzcat(*[ca.DM(P) for P in P_list]))
    return np.asarray(J).reshape(6, len(P_list), 3).transpose(1, 0, 2), np.asarray(status).reshape(6, -1).T


def test_table2_swing_within_limits_and_continuous_with_support(robot, capsys):
    """Table 2, flat ground, body sway: the WT swing of leg 1 stays within the joint limits, and
    the joint targets jump by at most Jdot_max * dt per tick at lift-off and at touchdown, with
    the support ticks before lift-off and after touchdown computed by Eq. (42)."""
    p = load_preset("table2")
    dt, t3, leg = p.dt, p.swing_time, 0
    slope = np.zeros(3)
    nominal = robot.fk(robot.J_nominal)

    def W_Q(t):
        return body_displacement(slope, p, t)[0]

    def support_tick(t, anchor):
        anchors = support_anchor(nominal, _attitude(t), W_Q(t))
        anchors[leg] = anchor
        return support_feet(anchors, _attitude(t), W_Q(t))

    t_lift = 7.0
    # the foot landed a step earlier; at lift-off it is half a step behind its hip (steady state)
    F = W_Q(t_lift) + [robot.l[leg, 0] - p.S_x / 2, robot.l[leg, 1] + robot.L1[leg], -p.H]
    C_P1 = support_tick(t_lift, F)[leg]  # = FK of the joints at lift-off (perfect tracking)
    plan = plan_swing(robot, leg + 1, C_P1, _attitude(t_lift), slope, p)
    n = int(round(t3 / dt))
    swing = []
    for k in range(n + 1):
        P = nominal.copy()
        P[leg] = plan.body(k * dt, _attitude(t_lift + k * dt), slope)
        swing.append(P)
    t_down = t_lift + n * dt
    F_down = support_anchor(np.tile(swing[-1][leg], (6, 1)), _attitude(t_down), W_Q(t_down))[0]
    before = [support_tick(t_lift - k * dt, F) for k in range(50, 0, -1)]
    after = [support_tick(t_down + k * dt, F_down) for k in range(1, 51)]
    J, status = _ik_many(robot, before + swing + after)
    assert np.all(status == 0), "IK failed or a joint limit was broken"
    Jl = J[:, leg]
    assert np.all(Jl >= robot.J_min[leg] - 1e-12) and np.all(Jl <= robot.J_max[leg] + 1e-12)
    steps = np.abs(np.diff(Jl, axis=0))
    limit = robot.Jdot_max[leg] * dt
    lift = steps[40:60]  # ticks around lift-off (index 50 = first swing tick)
    down = steps[50 + n - 10 : 50 + n + 10]  # ticks around touchdown
    with capsys.disabled():
        print(
            f"\n  Table 2 swing, leg 1: max joint step / (Jdot_max dt) at lift-off {np.max(lift / limit):.3f}, "
            f"touchdown {np.max(down / limit):.3f}, whole swing {np.max(steps / limit):.3f}"
        )
    assert np.all(lift <= limit) and np.all(down <= limit)
    assert np.all(steps <= limit)  # in fact the whole swing respects the velocity limits
    # the foot leaves and reaches the ground with the ground's velocity: world foot still within 1 um
    R_down, R_lift = R(_attitude(t_down - dt)), R(_attitude(t_lift + dt))
    assert np.linalg.norm(W_Q(t_down - dt) + R_down @ swing[-2][leg] - F_down) < 1e-6
    assert np.linalg.norm(W_Q(t_lift + dt) + R_lift @ swing[1][leg] - F) < 1e-6
    # and the foot lands one step ahead in the world: S_x/lam (the body travel per cycle)
    np.testing.assert_allclose(F_down - F, [p.S_x / p.lam, 0, 0], atol=1e-9)


# ---------------------------------------------------------------------------------------------
# WT vs WO on a 10 deg slope with the body commanded level (paper Fig. 6)
# ---------------------------------------------------------------------------------------------


def test_wt_lands_on_slope_wo_lands_at_body_height(robot, capsys):
    """Level body on a 10 deg uphill slope: WT lands on the plane (< 1 mm) for any attitude; WO lands
    at the body-frame height -H, off the plane by x3 sin(beta) + H (1 - cos(beta))."""
    p = load_preset("table2")
    beta = np.deg2rad(-10.0)  # uphill straight ahead
    n = R([0.0, beta, 0.0]) @ EZ
    H = p.H

    def on_plane(x, y):  # the slope at normal distance H below the body origin: n . P = -H
        return np.array([x, y, (-H - n[0] * x - n[1] * y) / n[2]])

    xy = robot.l[:, :2] + np.c_[np.zeros(6), robot.L1]
    feet = np.array([on_plane(x, y) for x, y in xy])
    support = np.array([0, 1, 0, 1, 0, 1.0])
    slope, status = slope_function()(feet.reshape(-1), support, 0.0)
    slope = np.asarray(slope).ravel()
    assert int(status) == 0
    np.testing.assert_allclose(slope, [0.0, beta, 0.0], atol=1e-12)
    t3 = p.swing_time
    W_Q3 = body_displacement(slope, p, t3)[0]
    assert abs(n @ W_Q3) < 1e-12  # the body moves parallel to the slope
    rows = []
    for leg in (0, 2, 4):
        lift = on_plane(xy[leg, 0] - p.S_x / 2, xy[leg, 1])  # body level at the origin: C_P1 = world
        for tau in (np.zeros(3), np.array([0.0, 0.05, -0.03])):
            wt = plan_swing(robot, leg + 1, R(tau).T @ lift, tau, slope, p, "WT")
            land = W_Q3 + R(tau) @ wt.body(t3, tau, slope)
            d_wt = n @ land + H
            assert abs(d_wt) < 1e-3
            if not tau.any():  # and the level-body WT swing is within the joint limits throughout
                Ps = [
                    np.vstack(
                        [robot.fk(robot.J_nominal)[:leg], wt.body(t, tau, slope), robot.fk(robot.J_nominal)[leg + 1 :]]
                    )
                    for t in np.linspace(0, t3, 101)
                ]
                assert np.all(_ik_many(robot, Ps)[1] == 0)
        wo = plan_swing(robot, leg + 1, lift, np.zeros(3), slope, p, "WO")
        land_C = wo.body(t3, np.zeros(3), slope)
        x3 = robot.l[leg, 0] + p.S_x / 2
        np.testing.assert_allclose(land_C, [x3, xy[leg, 1], -H], atol=1e-12)  # body-frame height
        d_wo = n @ (W_Q3 + land_C) + H
        expected = x3 * np.sin(beta) + H * (1 - np.cos(beta))
        assert d_wo == pytest.approx(expected, abs=1e-9)
        rows.append((leg + 1, d_wt, d_wo))
    with capsys.disabled():
        print("\n  10 deg slope, level body: signed distance of the landing point from the slope [mm]")
        for leg, d_wt, d_wo in rows:
            print(f"    leg {leg}: WT {d_wt * 1e3:+.2e}   WO {d_wo * 1e3:+.1f}")
    assert rows[0][2] < -0.25  # front leg, WO: 0.29 m inside the slope (early landing)
    assert rows[1][2] > 0.2  # rear leg, WO: 0.23 m above the slope (late landing)


# ---------------------------------------------------------------------------------------------
# Bad input: status and finite output; numeric wrappers raise
# ---------------------------------------------------------------------------------------------


def test_plan_function_flags_bad_input_with_finite_output(robot):
    f = swing_plan_function(robot)
    P = robot.fk(robot.J_nominal).reshape(-1)
    p = params_vec()
    c, t3, st = f(P, np.zeros(3), np.zeros(3), p)
    assert np.all(np.asarray(st) == 0) and float(t3) == pytest.approx(5.0)
    bad_P = P.copy()
    bad_P[4] = np.nan  # leg 2
    cases = [
        ((bad_P, np.zeros(3), np.zeros(3), p), [0, 1, 0, 0, 0, 0]),
        ((P, [np.inf, 0, 0], np.zeros(3), p), [1] * 6),
        ((P, np.zeros(3), np.zeros(3), params_vec(lam=1.0)), [2] * 6),
        ((P, np.zeros(3), np.zeros(3), params_vec(H=-1.0)), [2] * 6),
        ((P, np.zeros(3), [0, np.deg2rad(70), 0], p), [3] * 6),
    ]
    for args, expected in cases:
        c, t3, st = f(*args)
        assert np.asarray(st).ravel().tolist() == expected
        assert np.all(np.isfinite(np.asarray(c))) and np.isfinite(float(t3))
    # a held plan keeps the foot still: leg 2 holds the nominal foot
    c, _, _ = f(bad_P, np.zeros(3), np.zeros(3), p)
    np.testing.assert_allclose(np.asarray(c)[0, 3:6], robot.fk(robot.J_nominal)[1], atol=1e-12)
    assert np.all(np.asarray(c)[1:, 3:6] == 0)


def test_eval_function_is_finite_on_bad_input(robot):
    plan, t3, _ = swing_plan_function(robot)(
        robot.fk(robot.J_nominal).reshape(-1), np.zeros(3), np.zeros(3), params_vec()
    )
    g = swing_eval_function("WT")
    C_P, *_, st = g(plan, t3, np.full(6, 1.0), [np.nan, 0, 0], np.zeros(3))
    assert np.all(np.isfinite(np.asarray(C_P))) and np.all(np.asarray(st) == 0)
    coeffs = np.asarray(plan).copy()
    coeffs[3, 0] = np.nan
    t_sw = np.array([1.0, np.inf, 1, 1, 1, 1])
    C_P, S_P, S_v, S_a, st = g(coeffs, t3, t_sw, np.zeros(3), np.zeros(3))
    assert np.asarray(st).ravel().tolist() == [1, 1, 0, 0, 0, 0]
    for out in (C_P, S_P, S_v, S_a):
        assert np.all(np.isfinite(np.asarray(out)))


def test_eval_function_matches_numeric_plan_and_wo_is_identity(robot, rng):
    leg, C_P1, tau, slope, p = random_case(robot, rng)
    P = robot.fk(robot.J_nominal)
    P[leg] = C_P1
    for scheme in ("WT", "WO"):
        coeffs, t3, _ = swing_plan_function(robot, scheme)(P.reshape(-1), tau, slope, p)
        t_sw = np.full(6, 0.4 * float(t3))
        C_P, S_P, _, _, _ = swing_eval_function(scheme)(coeffs, t3, t_sw, tau, slope)
        plan = plan_swing(robot, leg + 1, C_P1, tau, slope, p, scheme)
        np.testing.assert_allclose(np.asarray(S_P).reshape(6, 3)[leg], plan.at(t_sw[0])[0], atol=1e-12)
        np.testing.assert_allclose(np.asarray(C_P).reshape(6, 3)[leg], plan.body(t_sw[0], tau, slope), atol=1e-12)
        if scheme == "WO":
            np.testing.assert_allclose(np.asarray(C_P), np.asarray(S_P), atol=0)


def test_numeric_plan_raises_naming_value_and_limit(robot):
    P = robot.fk(robot.J_nominal)[0]
    with pytest.raises(InvalidInputError, match=r"^duty factor lam = 1\.0 must lie in \(0, 1\)$"):
        plan_swing(robot, 1, P, np.zeros(3), np.zeros(3), params_vec(lam=1.0))
    with pytest.raises(InvalidInputError, match=r"^step height h = -0\.1 m must be >= 0$"):
        plan_swing(robot, 1, P, np.zeros(3), np.zeros(3), params_vec(h=-0.1))
    with pytest.raises(InvalidInputError, match=r"below 0\.5"):
        plan_swing(robot, 1, P, np.zeros(3), [0, np.deg2rad(70), 0], params_vec())
    with pytest.raises(InvalidInputError, match=r"not finite"):
        plan_swing(robot, 1, [np.nan, 0, 0], np.zeros(3), np.zeros(3), params_vec())
    with pytest.raises(InvalidInputError, match=r"leg = 7"):
        plan_swing(robot, 7, P, np.zeros(3), np.zeros(3), params_vec())
    with pytest.raises(InvalidInputError, match=r"scheme"):
        plan_swing(robot, 1, P, np.zeros(3), np.zeros(3), params_vec(), scheme="WX")
    assert SwingStatus.OK == 0
