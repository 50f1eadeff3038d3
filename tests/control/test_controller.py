"""The control tick (WO / WT) in open loop on an independent kinematic world (tests/kinematic_world.py)."""

import numpy as np
import pytest
from kinematic_world import KinematicWorld

from hexocp.control.controller import ERROR_BITS, MEMORY, SEARCH_DEPTH, Controller, TickStatus
from hexocp.model.layout import PARAMETERS, SENSORS
from hexocp.model.rotations import rotation_matrix
from hexocp.presets import load_preset
from hexocp.stage1.attitude import eval_expr


def stance_on_plane(robot, slope_deg, tau0=(0.0, 0.0, 0.0), H=1.3):
    """Joints of a body at attitude tau0 whose feet (nominal x, y) stand on a plane rising by slope_deg along x.

    The plane lies at perpendicular distance H below the body origin (the slope frame's -H, Eq. 32).
    """
    beta = np.radians(slope_deg)
    R0 = rotation_matrix(tau0)
    P_level = robot.fk(robot.J_nominal)
    W = P_level @ R0.T
    W[:, 2] = -H / np.cos(beta) + W[:, 0] * np.tan(beta)
    return robot.ik(W @ R0), R0, beta


def plane_distance(points, beta, H=1.3):
    """Signed distance of world points from the plane z = -H/cos(beta) + x tan(beta) (positive above)."""
    return (points[:, 2] - (-H / np.cos(beta) + points[:, 0] * np.tan(beta))) * np.cos(beta)


def walk(robot, scheme, slope_deg, ticks, tau0=(0.0, 0.0, 0.0), preset="table2", params=None, attitude="paper"):
    params = load_preset(preset) if params is None else params
    J, R0, beta = stance_on_plane(robot, slope_deg, tau0)
    ctl = Controller(robot, params, scheme, attitude=attitude)
    world = KinematicWorld(robot, J, R0, np.zeros(3), np.ones(6, bool))
    tau, vtau, atau = world.attitude, np.zeros(3), np.zeros(3)
    log = {
        "J": [],
        "status": [],
        "tau": [],
        "plan": [],
        "touchdown": [],
        "residual": [],
        "cycle_start": [],
        "ocp_status": [],
        "tau_target": [],
        "coeffs": [],
        "support": [],
    }
    for _ in range(ticks):
        sensors = SENSORS.pack(tau=tau, vtau=vtau, atau=atau, J=J, foot_force=np.zeros(18))
        J = ctl.step(sensors)
        m = ctl.memory_dict()
        support = m["cycle_support"] > 0.5
        landed = support & ~world.support
        feet = world.apply(J, support)
        if landed.any():
            log["touchdown"].append((landed.copy(), feet[landed].copy()))
        new_tau = world.attitude
        new_vtau = (new_tau - tau) / params.dt  # the IMU of this world: finite differences
        atau = (new_vtau - vtau) / params.dt
        tau, vtau = new_tau, new_vtau
        coeffs = m["coeffs"].reshape(3, 7).T
        plan = np.asarray(eval_expr(coeffs, min(m["t_r"][0], m["T_r"][0]))[0]).ravel()
        plan[0] += m["yaw0"][0]
        log["J"].append(J.copy())
        log["status"].append(ctl.status)
        log["tau"].append(tau)
        log["plan"].append(plan)
        log["residual"].append(world.residual)
        log["cycle_start"].append(m["t_r"][0] == 0.0)
        log["ocp_status"].append(m["ocp_status"][0])
        log["support"].append(support)
        log["tau_target"].append(m["tau_target"].copy())
        log["coeffs"].append(m["coeffs"].copy())
    return {k: (np.array(v) if k != "touchdown" else v) for k, v in log.items()}, world, beta


def check_walk(robot, log):
    J = log["J"]
    status = log["status"].astype(int)
    assert not np.any(status & ERROR_BITS), {TickStatus(int(s)) for s in np.unique(status)}
    assert np.all(J >= robot.J_min - 1e-9) and np.all(J <= robot.J_max + 1e-9)
    # the plan itself respects the velocity limits (the rate limiter never acts, 1e-9 slack)
    step = np.abs(np.diff(J, axis=0))
    assert np.all(step <= robot.Jdot_max * 1e-3 * (1 + 1e-9))
    # the commanded support feet are a rigid motion of world-fixed points (Kabsch residual, m)
    assert np.max(log["residual"]) < 1e-9
    # the body attitude is the planned one (Eqs. 4, 42), 1e-9 rad
    err = np.abs(np.angle(np.exp(1j * (log["tau"] - log["plan"]))))
    assert np.max(err) < 1e-9


@pytest.mark.parametrize("slope_deg", [0.0, 10.0])
def test_one_cycle_walk_wt(robot, slope_deg):
    """WT, Table 2, one gait cycle (10 s), flat and 10 deg slope: ok status, limits, plan followed."""
    log, _, _ = walk(robot, "WT", slope_deg, 10_000, tau0=(0.0, np.radians(1.5), np.radians(-1.0)))
    check_walk(robot, log)
    # the initial 1.5 / -1 deg error is regulated to the desired level attitude within the first T_r;
    # 1e-5 rad (6e-4 deg), since the next cycles restart from rates estimated from this world's
    # finite-difference IMU, which lags the motion by half a tick
    T_r = load_preset("table2").T_r
    after = log["tau"][int(T_r * 1000) + 5 :, 1:]
    assert np.max(np.abs(after)) < 1e-5
    assert np.max(np.abs(log["tau"][0, 1:])) > np.radians(0.9)


@pytest.mark.slow
@pytest.mark.parametrize("slope_deg", [0.0, 10.0])
def test_three_cycle_walk_wt(robot, slope_deg):
    """The issue's open-loop kinematic walk: three gait cycles with the Table 2 preset."""
    log, _, _ = walk(robot, "WT", slope_deg, 30_000, tau0=(0.0, np.radians(1.5), np.radians(-1.0)))
    check_walk(robot, log)


def test_slope_landing_wt_on_plane_wo_off(robot, capsys):
    """10 deg slope, level body: WT's swing lands on the slope plane, WO's at the body-frame height (Fig. 6).

    This world reports no foot force, so WT's swing does not stop at the plane: it searches on
    to SEARCH_DEPTH below it, along the plane's normal (tests/test_controller_touchdown.py stops it).
    """
    out = {}
    for scheme in ("WT", "WO"):
        log, _, beta = walk(robot, scheme, 10.0, 5_100)
        landed, feet = log["touchdown"][0]
        out[scheme] = plane_distance(feet, beta)
    with capsys.disabled():
        print("\nfirst touchdown distance from the 10 deg slope plane [mm], legs 1, 3, 5:")
        print("  WT", np.round(1e3 * out["WT"], 3), " WO", np.round(1e3 * out["WO"], 1))
    assert np.max(np.abs(out["WT"] + SEARCH_DEPTH)) < 1e-3
    # WO lands inside the slope at the front leg (early landing) and above it at the rear leg
    assert out["WO"][0] < -0.2 and out["WO"][1] > 0.15


def test_nan_attitude_holds_last_command(robot):
    ctl = Controller(robot, load_preset("table2"), "WT")
    J = robot.J_nominal.copy()
    for _ in range(50):
        J = ctl.step(SENSORS.pack(tau=np.zeros(3), vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=np.zeros(18)))
    memory = ctl.memory.copy()
    bad = SENSORS.pack(tau=[0.0, np.nan, 0.0], vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=np.zeros(18))
    J_held = ctl.step(bad)
    assert ctl.status == TickStatus.SENSOR_NONFINITE
    np.testing.assert_array_equal(J_held, J)
    np.testing.assert_array_equal(ctl.memory[MEMORY.slice("t")], memory[MEMORY.slice("t")])  # frozen clock
    # recovery: the next good tick continues from the held command
    J_next = ctl.step(SENSORS.pack(tau=np.zeros(3), vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=np.zeros(18)))
    assert ctl.ok and np.max(np.abs(J_next - J)) <= np.max(robot.Jdot_max) * 1e-3


@pytest.mark.parametrize("cycle_status", [1.8e159, -1.0, 0.5, 16384.0, 4.0, 0.0])
def test_a_cycle_status_that_is_no_set_of_bits_restarts_the_memory(robot, cycle_status):
    """The tick adds the memory's cycle_status to its status: one that is not an integer in
    [0, 16384) (a fuzzed memory gave 1.8e159) restarts the memory with MEMORY_INVALID, and the
    status stays a set of the named bits; a valid one (0, DOMAIN_EMPTY = 4) does not."""
    ctl = Controller(robot, load_preset("table2"), "WT")
    J = robot.J_nominal.copy()
    sensors = SENSORS.pack(tau=np.zeros(3), vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=np.zeros(18))
    for _ in range(20):
        J = ctl.step(sensors)
    ctl.memory[MEMORY.slice("cycle_status")] = cycle_status
    J_next = ctl.step(sensors)
    valid = cycle_status in (0.0, 4.0)
    assert bool(ctl.status & TickStatus.MEMORY_INVALID) == (not valid), ctl.status
    assert 0 <= int(ctl.status) < 16384 and float(ctl.status) == int(ctl.status), ctl.status
    assert np.all(np.isfinite(J_next))
    if not valid:  # restarted from the sensors: the clock starts again
        assert ctl.memory[MEMORY.slice("t_r")][0] < 0.01


def test_unreachable_feet_hold_last_command(robot):
    ctl = Controller(robot, load_preset("table2"), "WT")
    J = robot.J_nominal.copy()
    sensors = SENSORS.pack(tau=np.zeros(3), vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=np.zeros(18))
    J = ctl.step(sensors)
    anchors = ctl.memory[MEMORY.slice("anchors")].reshape(6, 3)
    anchors[1] = robot.legs[1].l  # leg 2's world anchor on its own swing axis: unreachable
    ctl.memory[MEMORY.slice("anchors")] = anchors.ravel()
    J_held = ctl.step(sensors)
    assert ctl.status & TickStatus.IK_FAILED
    assert np.all(np.isfinite(J_held))
    np.testing.assert_array_equal(J_held, J)


@pytest.mark.parametrize(
    "field, value, bit",
    [
        ("T_r", 0.0, TickStatus.PARAM_INVALID),
        ("T_r", -1.0, TickStatus.PARAM_INVALID),
        ("T_r", 99.0, TickStatus.PARAM_INVALID),
        ("T", np.nan, TickStatus.PARAM_INVALID),
        ("lam", 1.5, TickStatus.PARAM_INVALID),
    ],
)
def test_bad_parameters_give_status_and_finite_targets(robot, field, value, bit):
    params = load_preset("table2").vector()
    params[PARAMETERS.slice(field)] = value
    for scheme in ("WT", "WO"):
        ctl = Controller(robot, params, scheme)
        J = robot.J_nominal.copy()
        for _ in range(20):
            J = ctl.step(
                SENSORS.pack(tau=np.zeros(3), vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=np.zeros(18))
            )
            assert ctl.status & bit
            assert np.all(np.isfinite(J))
            assert np.all(J >= robot.J_min - 1e-9) and np.all(J <= robot.J_max + 1e-9)


def test_domain_empty_is_reported(robot):
    """A start outside the joint limits empties the domain: status, attitude held, targets clamped and finite."""
    ctl = Controller(robot, load_preset("table2"), "WT")
    J = robot.J_nominal.copy()
    J[1, 1] = robot.J_max[1, 1] + 0.02  # leg 2 (in support at the start) beyond its Jz stroke
    out = ctl.step(SENSORS.pack(tau=np.zeros(3), vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=np.zeros(18)))
    assert ctl.status & TickStatus.DOMAIN_EMPTY
    assert ctl.status & TickStatus.JOINT_LIMIT_CLAMPED
    assert np.all(np.isfinite(out)) and np.all(out <= robot.J_max + 1e-12)
