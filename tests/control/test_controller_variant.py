"""The ``paper`` variant (the method as published) and each hexocp rule as a runtime switch, on
the independent kinematic world (tests/kinematic_world.py).

The world reports the ground: a foot at or below the plane of the stance reads a 5 kN force (or a
force given per leg), every other foot zero. The oracles are the world's geometry, the gait
(:func:`hexocp.stage2.gait.gait_state`), and the swing's landing point computed here in NumPy from
Eqs. (28)-(33) and (38), not through the controller's code.
"""

import numpy as np
import pytest
from test_controller import plane_distance
from world_run import DT, WorldRun

from hexocp.control.controller import ERROR_BITS, MEMORY, Controller, TickStatus
from hexocp.model.layout import PARAMETERS, RULE_FIELDS, SENSORS
from hexocp.presets import load_preset, load_variant, parameter_vector
from hexocp.stage2.gait import gait_state

PAPER = load_variant("paper")
HEXOCP = load_variant("hexocp")


def params_with(variant="paper", **rules):
    """Table 2 with a variant's rules, some of them replaced."""
    vec = parameter_vector(load_preset("table2"), variant)
    for name, value in rules.items():
        vec[PARAMETERS.slice(name)] = value
    return vec


def _rot(beta, gamma):
    """Ry(beta) Rx(gamma) in NumPy (the pitch-roll part of the ZYX rotation)."""
    cb, sb, cg, sg = np.cos(beta), np.sin(beta), np.cos(gamma), np.sin(gamma)
    Ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    Rx = np.array([[1, 0, 0], [0, cg, -sg], [0, sg, cg]])
    return Ry @ Rx


def landing_point_S(robot, leg, slope, params):
    """Eqs. (28)-(33) with S_theta = 0: the hypothetical stance below the hip, plus half a step [m]."""
    p = PARAMETERS.unpack(params)
    beta, gamma = slope[1], slope[2]
    l, L1 = robot.legs[leg].l, robot.legs[leg].L1
    k = -(p["H"][0] + l[2]) / (np.cos(beta) * np.cos(gamma))
    P_S = np.array([-k * np.sin(beta) + l[0], k * np.cos(beta) * np.sin(gamma) + L1 + l[1], -p["H"][0]])
    return P_S + [p["S_x"][0] / 2, p["S_y"][0] / 2, 0.0]


def test_variants_differ_in_the_rules_only():
    paper, hexocp = params_with("paper"), params_with("hexocp")
    walking = PARAMETERS.slice("dt").stop
    np.testing.assert_array_equal(paper[:walking], hexocp[:walking])
    changed = [f.name for f in RULE_FIELDS if paper[PARAMETERS.slice(f.name)][0] != hexocp[PARAMETERS.slice(f.name)][0]]
    assert set(changed) >= {"touchdown_force", "search_depth", "replan_residual", "rate_filter_time"}


def _drift(k):
    """IMU roll offset at tick k: 0, then a ramp to 0.2 deg over ticks 1500-1700 [rad]."""
    return (0.0, 0.0, np.radians(0.2) * min(max((k - 1_500) / 200, 0.0), 1.0))


@pytest.mark.parametrize("scheme", ["WT", "WO"])
def test_paper_cycles_start_only_at_T_r_and_support_changes(robot, scheme):
    """Paper variant, 12 s of Table 2 (two exchanges), with an IMU roll offset that ramps to 0.2 deg
    over 1.5-1.7 s (a drift that the hexocp variant restarts on; the ramp keeps the raw-IMU swing
    transform within the rate limits): the cycle starts are exactly the first tick, every T_r after
    the last start, and the support changes of the gait."""
    params = params_with("paper")
    T_r = load_preset("table2").T_r
    run = WorldRun(robot, scheme, params)
    starts, expected, last, support_prev = [], [], None, None
    for k in range(12_000):
        m = run.step(tau_offset=_drift(k))
        assert not run.ctl.status & ERROR_BITS, TickStatus(run.ctl.status)
        support = gait_state(m["t"][0], 10.0, 0.5).support
        due = last is None or (k - last) * DT > T_r + 1e-9 or not np.array_equal(support, support_prev)
        if due:
            expected.append(k)
            last = k
        support_prev = support
        if m["t_r"][0] == 0.0:
            starts.append(k)
    assert starts == expected
    # the first tick, every 1101 ticks (t_r + dt > T_r = 1.1 s), and the exchanges at t = 5 s, 10 s
    # (the gait clock is a sum of dt: it passes 5 s on tick 4999 and 10 s on tick 10000)
    assert starts == [0, 1101, 2202, 3303, 4404, 4999, 6100, 7201, 8302, 9403, 10000, 11101]
    # the hexocp variant restarts on the same drift
    run = WorldRun(robot, "WT", params_with("hexocp"))
    n = sum(run.step(tau_offset=_drift(k))["t_r"][0] == 0.0 for k in range(2_200))
    assert n > 3  # the first tick, 1.1 s, 2.2 s, and restarts


def test_paper_swing_ends_exactly_at_its_planned_point_and_no_foot_is_held(robot):
    """WT (paper) on a 10 deg slope; the world reports 5 kN under every foot on or below the plane, and
    2-6 kN on leg 1 over the second half of its swing (an early contact).

    No foot is ever held; each swing tick commands exactly its polynomial (Eq. 38, 1e-9 m), the
    polynomial ends at the landing point of Eqs. (28)-(33) (1e-9 m), and the feet land on the slope
    plane (1e-9 m: the last swing tick is dt before the polynomial's end, where the landing velocity
    of Eq. 34 keeps the foot fixed in the world and normal to the plane it is zero).
    """
    params = params_with("paper")
    run = WorldRun(robot, "WT", params, slope_deg=10.0)
    robot_fk = robot.fk
    worst_poly, checked, last = 0.0, 0, None
    for k in range(5_200):
        g = gait_state((k + 1) * DT, 10.0, 0.5)
        early = {0: 2000.0 + 4000.0 * (k % 7) / 6} if (not g.support[0] and g.t_swing[0] >= 2.5) else None
        m = run.step(force=early)
        assert not run.ctl.status & ERROR_BITS
        assert np.all(m["held"] == 0.0) and np.all(m["held_z"] == 0.0)
        if not g.support[0]:  # leg 1 swings: its command is the polynomial of its memory (Eq. 38)
            c = m["swing_coeffs"].reshape(18, 7).T[:, 0:3]  # normalised coefficients of leg 1, (7, 3)
            s = min(g.t_swing[0] / m["t3"][0], 1.0)
            p_S = (s ** np.arange(7)) @ c
            R = _rot(*m["tau_estimate"][1:]).T @ _rot(*m["swing_slope"][1:3])
            worst_poly = max(worst_poly, float(np.max(np.abs(robot_fk(run.J)[0] - R @ p_S))))
            checked += 1
            last = (m, R, p_S, s)
    assert checked >= 4_999 and worst_poly < 1e-9
    m, R, p_S, s = last
    # the last swing tick is at t_swing = t3 - dt (the leg supports from t3 on, where it was commanded)
    assert s == pytest.approx(1.0 - DT / m["t3"][0], abs=1e-12)
    end = np.ones(7) @ m["swing_coeffs"].reshape(18, 7).T[:, 0:3]
    np.testing.assert_allclose(end, landing_point_S(robot, 0, m["swing_slope"][0:3], params), atol=1e-9)
    landed, feet = run.touchdowns[0]
    assert landed.tolist() == [True, False, True, False, True, False]
    np.testing.assert_allclose(plane_distance(feet, run.beta), 0.0, atol=1e-9)


@pytest.mark.parametrize("scheme", ["WO", "WT"])
def test_hold_switch(robot, scheme):
    """touchdown_force: 0 (paper) never holds a foot that meets the ground early; 4 kN alone (the paper
    variant otherwise) holds it: its height stops, 1e-9 m per tick."""
    for value, expect_held in ((0.0, False), (HEXOCP["touchdown_force"], True)):
        run = WorldRun(robot, scheme, params_with("paper", touchdown_force=value), ground=False)
        for _ in range(3_000):  # leg 1 descends from 2.5 s
            run.step()
        heights = []
        for _ in range(50):
            m = run.step(force={0: 5000.0})
            heights.append(run.feet[0, 2])
            assert bool(m["held"][0]) == expect_held
        z = np.diff(heights)
        if expect_held:
            np.testing.assert_allclose(z[1:], 0.0, atol=1e-9)
        else:
            assert np.all(z < -1e-5)  # it keeps descending along its plan


def test_release_switch(robot):
    """release_force: with the hold on, 0 keeps a held foot that lost its contact where it is; 1 kN
    lets it search down at release_speed (1e-9 m per tick)."""
    for release, slope in ((0.0, 0.0), (HEXOCP["release_force"], -HEXOCP["release_speed"] * DT)):
        params = params_with("paper", touchdown_force=HEXOCP["touchdown_force"], release_force=release)
        run = WorldRun(robot, "WT", params, ground=False)
        for _ in range(3_000):
            run.step()
        for _ in range(50):  # a contact: held (while its plan descends below it)
            run.step(force={0: 5000.0})
        heights = []
        for _ in range(100):
            m = run.step(force={0: 0.0})  # contact lost
            heights.append(run.feet[0, 2])
            assert m["held"][0] == 1.0
        np.testing.assert_allclose(np.diff(heights)[1:], slope, atol=1e-9)


@pytest.mark.parametrize("slope_deg", [0.0, 10.0])
def test_search_switch(robot, slope_deg):
    """search_depth: 0 (paper) lands WT's forceless swing on the plane (1e-9 m); 0.06 m alone lands it
    0.06 m below (1e-6 m, along the normal)."""
    for depth, atol in ((0.0, 1e-9), (HEXOCP["search_depth"], 1e-6)):
        run = WorldRun(robot, "WT", params_with("paper", search_depth=depth), slope_deg, ground=False)
        for _ in range(5_100):
            run.step()
        _, feet = run.touchdowns[0]
        np.testing.assert_allclose(plane_distance(feet, run.beta), -depth, atol=atol)


def test_restart_switch(robot):
    """replan_residual: 0 (paper) starts no cycle on a 0.2 deg IMU drift; 0.05 deg alone starts one
    within 30 ms, of replan_T_r."""
    for residual, expect in ((0.0, False), (HEXOCP["replan_residual"], True)):
        run = WorldRun(robot, "WT", params_with("paper", replan_residual=residual))
        for _ in range(1_500):
            m = run.step()
        restart = None
        for k in range(300):
            m = run.step(tau_offset=(0.0, 0.0, np.radians(0.2)))
            if m["t_r"][0] == 0.0:
                restart = k
                break
        if expect:
            assert restart is not None and restart < 30
            assert m["T_r"][0] == pytest.approx(HEXOCP["replan_T_r"], abs=1e-12)
        else:
            assert restart is None


@pytest.mark.parametrize("scheme", ["WO", "WT"])
def test_startup_switch(robot, scheme):
    """startup_speed: 1 (paper) moves the support feet backwards in C at the full body speed
    S_x / (lam T) from the first tick; 0.5 alone at half of it (1e-9 m/s), in the first support phase."""
    v = load_preset("table2").S_x / 5.0
    for scale in (1.0, HEXOCP["startup_speed"]):
        run = WorldRun(robot, scheme, params_with("paper", startup_speed=scale))
        xs = []
        for _ in range(1_000):
            run.step()
            xs.append(robot.fk(run.J)[1, 0])  # leg 2 supports over the first 5 s
        speed = np.diff(xs[500:]) / DT
        np.testing.assert_allclose(speed, -scale * v, atol=1e-9)


def test_attitude_filter_switch(robot):
    """attitude_filter_time: 0 (paper) makes the estimate the raw IMU attitude, exactly; 0.05 s alone
    low-passes a step of the IMU residual (first order: 1 - (T/(T + dt))^n of it after n ticks)."""
    step = np.radians(0.03)  # below the hexocp drift bound, no restart either way
    for T_f in (0.0, HEXOCP["attitude_filter_time"]):
        run = WorldRun(robot, "WT", params_with("paper", attitude_filter_time=T_f))
        for _ in range(1_500):
            m = run.step()
        for n in range(1, 21):
            m = run.step(tau_offset=(0.0, step, 0.0))
            measured = run.sensors[SENSORS.slice("tau")]
            if T_f == 0.0:
                np.testing.assert_array_equal(m["tau_estimate"][1:], measured[1:])
            else:
                r = T_f / (T_f + DT)
                np.testing.assert_allclose(m["tau_bias"][1], step * (1 - r**n), rtol=1e-6, atol=1e-12)


def test_rate_filter_switch(robot):
    """rate_filter_time: 0 (paper) makes the rate estimate the raw IMU rate, exactly; 0.1 s alone
    low-passes a step of the rate residual."""
    offset = np.radians(0.5)
    for T_f in (0.0, HEXOCP["rate_filter_time"]):
        run = WorldRun(robot, "WT", params_with("paper", rate_filter_time=T_f))
        for _ in range(1_500):
            run.step()
        for n in range(1, 11):
            m = run.step(vtau_offset=(0.0, offset, 0.0))
            measured = run.sensors[SENSORS.slice("vtau")]
            if T_f == 0.0:
                np.testing.assert_array_equal(m["vtau_estimate"], measured)
            else:
                r = T_f / (T_f + DT)
                assert m["vtau_bias"][1] == pytest.approx(offset * (1 - r**n), rel=1e-3)


@pytest.mark.parametrize(
    "name, value",
    [
        ("touchdown_force", -1.0),
        ("search_depth", 1.0),
        ("replan_residual", -0.1),
        ("startup_speed", 0.0),
        ("attitude_filter_time", -1.0),
        ("wft_fold", 2.0),
    ],
)
def test_out_of_range_rule_is_clamped_and_flagged(robot, name, value):
    """A rule value outside its bounds raises PARAM_INVALID and runs as the clamped value: the same
    joints as the bound itself."""
    lo, hi = PARAMETERS.field(name).bounds
    bad, bound = params_with("hexocp", **{name: value}), params_with("hexocp", **{name: min(max(value, lo), hi)})
    J = robot.J_nominal.copy()
    a, b = Controller(robot, bad, "WT"), Controller(robot, bound, "WT")
    for _ in range(30):
        y = SENSORS.pack(tau=np.zeros(3), vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=np.zeros(18))
        Ja, Jb = a.step(y), b.step(y)
        assert a.status & TickStatus.PARAM_INVALID and not b.status & TickStatus.PARAM_INVALID
        np.testing.assert_array_equal(Ja, Jb)
        J = Ja


def test_controller_variant_argument(robot):
    p = load_preset("table2")
    assert Controller(robot, p, "WT").variant == "hexocp"
    ctl = Controller(robot, p, "WT", variant="paper")
    assert ctl.variant == "paper"
    np.testing.assert_array_equal(ctl.parameters, parameter_vector(p, "paper"))
    assert Controller(robot, params_with("paper", search_depth=0.01), "WT").variant is None  # a mix
    np.testing.assert_array_equal(
        Controller(robot, p.vector()[: PARAMETERS.slice("dt").stop], "WO").parameters, p.vector()
    )  # a walking-only vector gets the hexocp rules
    assert MEMORY.size > 0


@pytest.fixture(scope="module")
def c_lib():
    """The committed solvers/ compiled (cached by source hash, shared with the simulation)."""
    from generated_c import need_tool

    from hexocp.embedded import build
    from hexocp.embedded.loader import load

    need_tool("C compiler", build.find_compiler())
    return load(cache_dir=build.build_dir(build.default_dir()))


@pytest.mark.parametrize("scheme, variant", [("WO", "paper"), ("WT", "paper"), ("WT", "hexocp")])
def test_c_tick_switched_by_parameters_equals_casadi(robot, c_lib, scheme, variant):
    """The generated C of the tick (solvers/, the same for every variant), given the variant's
    parameters only, equals the CasADi tick to 1e-12 at every tick of a closed-loop trace on the
    kinematic world: 6 s of Table 2 (the start, T_r cycles, a support exchange), with the ground's
    forces (and an early contact of leg 1) and a small IMU noise."""
    from generated_c import TOL, max_error

    params = params_with(variant)
    c_step = getattr(c_lib, f"hexocp_{scheme.lower()}_step")
    run = WorldRun(robot, scheme, params)
    rng = np.random.default_rng(14)
    worst, statuses = 0.0, set()
    for k in range(6_000):
        early = {0: 3000.0 + 3000.0 * rng.uniform()} if 3_000 <= k < 3_200 else None
        memory = run.ctl.memory.copy()
        run.step(tau_offset=rng.normal(0.0, 1e-5, 3), force=early)
        ref = run.ctl._step(memory, run.sensors, params)
        out = c_step(memory, run.sensors, params)
        c_out = [np.ravel(np.asarray(o, dtype=float)) for o in out]
        worst = max(worst, max_error(c_out, [np.ravel(np.asarray(r, dtype=float)) for r in ref]))
        np.testing.assert_array_equal(np.asarray(ref[1], dtype=float).reshape(6, 3), run.J)
        statuses.add(run.ctl.status)
    assert worst <= TOL, worst
    assert statuses <= {0, int(TickStatus.TARGET_SCALED)}, statuses
