"""The MuJoCo model built from the URDF: structure, kinematics, actuators, sensors, IMU processing."""

import math
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.signal import lfilter
from scipy.spatial.transform import Rotation

from hexocp import InvalidInputError, OptionalDependencyError
from hexocp.model.rotations import euler_zyx, rotation_matrix
from hexocp.sim import (
    FilteredDifferentiator,
    NoiseSpec,
    SimConfig,
    Simulation,
    body_rates,
    build_model,
    quat_to_zyx,
    zyx_accelerations,
    zyx_rates,
)
from hexocp.sim._mujoco import require_mujoco
from hexocp.sim.appearance import VISUAL_GROUP

mujoco = pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def hexapod(robot):
    return build_model(robot, "flat")


@pytest.fixture(scope="module")
def rocking(robot):
    """A smooth, kinematically consistent rocking motion (feet fixed in the world, Eq. 42 with W_Q = 0).

    Pitch 1.5 deg at 0.5 Hz and roll 1.5 deg at 0.8 Hz about the body origin, for 3 s; the
    controller's support-leg law ``J = IK(R(t)^T P_0)``. Returns the records per tick.
    """
    sim = Simulation(robot, terrain="flat")
    P0 = robot.fk(sim.J_initial)
    amp = math.radians(1.5)
    rec = {k: [] for k in ("t", "tau", "vtau", "atau", "quat", "xmat", "cmd")}
    vtau0 = sim.sensor_dict()["vtau"]
    for k in range(3000):
        t = (k + 1) * sim.dt
        cmd = np.array([0.0, amp * math.sin(math.pi * t), amp * math.sin(1.6 * math.pi * t)])
        sim.step(robot.ik(P0 @ rotation_matrix(cmd)))
        y = sim.sensor_dict()
        rec["t"].append(sim.time)
        rec["tau"].append(y["tau"])
        rec["vtau"].append(y["vtau"])
        rec["atau"].append(y["atau"])
        rec["quat"].append(sim.data.qpos[3:7].copy())
        rec["xmat"].append(sim.data.xmat[sim.hexapod.body_id].reshape(3, 3).copy())
        rec["cmd"].append(cmd)
    out = {k: np.array(v) for k, v in rec.items()}
    out["sim"], out["vtau0"] = sim, vtau0
    return out


def _urdf_masses(robot):
    root = ET.parse(robot.urdf_path).getroot()
    return sum(float(link.find("inertial/mass").get("value")) for link in root.findall("link"))


# -- structure ----------------------------------------------------------------------------------
def test_model_compiles_with_free_base_and_18_actuated_joints(hexapod, robot):
    m = hexapod.model
    free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    assert len(free) == 1 and m.jnt_bodyid[free[0]] == hexapod.body_id
    assert m.body(hexapod.body_id).name == "body"
    assert m.nu == 18 and m.njnt == 19 and m.nq == 7 + 18 and m.nv == 6 + 18
    for k, name in enumerate(hexapod.joint_names):  # leg-major [x, z, swing] = J order
        leg = robot.legs[k // 3]
        assert name == (leg.joints[1], leg.joints[2], leg.joints[0])[k % 3]
        assert m.actuator_trntype[k] == mujoco.mjtTrn.mjTRN_JOINT
        assert m.joint(int(m.actuator_trnid[k, 0])).name == name
        assert m.actuator_gear[k, 0] == 1.0


def test_total_mass_is_2500_kg(hexapod, robot):
    """The MuJoCo import keeps every URDF link's mass (no link lost to fusestatic)."""
    assert hexapod.total_mass == pytest.approx(2500.0, rel=1e-3)
    assert hexapod.total_mass == pytest.approx(_urdf_masses(robot), rel=1e-12)
    assert hexapod.model.body_mass[0] == 0.0  # the world carries nothing of the robot


def test_foot_spheres_from_urdf(hexapod):
    np.testing.assert_array_equal(hexapod.foot_radius, np.full(6, 0.1))


def test_mujoco_kinematics_equal_eq1(hexapod, robot, rng):
    """Foot positions of MuJoCo's URDF import with q = K J equal Eq. (1) (Pinocchio/CasADi FK)."""
    m = hexapod.model
    d = mujoco.MjData(m)
    for _ in range(20):
        J = robot.J_nominal + 0.5 * (robot.J_max - robot.J_min) * rng.uniform(-1, 1, (6, 3))
        d.qpos[:] = 0.0
        d.qpos[3] = 1.0
        d.qpos[hexapod.qpos_index] = hexapod.K * J.reshape(-1)
        mujoco.mj_kinematics(m, d)
        np.testing.assert_allclose(d.xpos[hexapod.foot_body_ids], robot.fk(J), atol=1e-12)


def test_actuators_are_position_loops_with_urdf_effort_limits(hexapod):
    m, cfg = hexapod.model, hexapod.config
    root = ET.parse(hexapod.robot.urdf_path).getroot()
    effort = {
        j.get("name"): float(j.find("limit").get("effort"))
        for j in root.findall("joint")
        if j.find("limit") is not None
    }
    for k, name in enumerate(hexapod.joint_names):
        slide = m.jnt_type[m.joint(name).id] == mujoco.mjtJoint.mjJNT_SLIDE
        kp, kv = (cfg.kp_prismatic, cfg.kv_prismatic) if slide else (cfg.kp_swing, cfg.kv_swing)
        assert m.actuator_gainprm[k, 0] == kp
        np.testing.assert_array_equal(m.actuator_biasprm[k, :3], [0.0, -kp, -kv])
        np.testing.assert_array_equal(m.actuator_forcerange[k], [-effort[name], effort[name]])
        assert m.actuator_forcelimited[k]
        q_limits = hexapod.K[k] * np.array([hexapod.J_min[k], hexapod.J_max[k]])
        np.testing.assert_allclose(m.jnt_range[m.joint(name).id], q_limits, rtol=1e-15)


def test_robot_collides_with_the_ground_only(hexapod):
    m = hexapod.model
    robot_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] != 0 and m.geom_group[g] != VISUAL_GROUP]
    assert len(robot_geoms) == 7  # the body box and six foot spheres
    for g in robot_geoms:  # the body box also meets the deformable ground (conaffinity 2), the feet do not
        expected = (3, 0) if m.geom_bodyid[g] == hexapod.body_id else (1, 0)
        assert (m.geom_contype[g], m.geom_conaffinity[g]) == expected
    for g in range(m.ngeom):  # the URDF's visual geometry (hexocp.sim.appearance) collides with nothing
        if m.geom_group[g] == VISUAL_GROUP:
            assert (m.geom_contype[g], m.geom_conaffinity[g]) == (0, 0)
    for g in range(m.ngeom):
        if m.geom_bodyid[g] == 0:
            assert (m.geom_contype[g], m.geom_conaffinity[g]) == (0, 1)


# -- sensors ------------------------------------------------------------------------------------
def test_foot_force_sensor_equals_contact_forces(robot):
    """The net contact sensor of each foot equals the sum of mj_contactForce over its contacts (on a
    rigid ground: on soil and foam the law's force is added, tests/sim/test_ground.py)."""
    sim = Simulation(robot, terrain="slope:5", seed=1)
    for _ in range(200):
        sim.step(sim.J_initial)
    m, d, hx = sim.model, sim.data, sim.hexapod
    mujoco.mj_forward(m, d)  # contact list and forces of the same state as the sensor data
    expected = np.zeros((6, 3))
    for i in range(d.ncon):
        c = d.contact[i]
        f6 = np.zeros(6)
        mujoco.mj_contactForce(m, d, i, f6)
        f_world = c.frame.reshape(3, 3).T @ f6[:3]  # force of geom1 on geom2, world frame
        for leg, body in enumerate(hx.foot_body_ids):
            if m.geom_bodyid[c.geom2] == body:
                expected[leg] += f_world
            elif m.geom_bodyid[c.geom1] == body:
                expected[leg] -= f_world
    got = d.sensordata[hx.sensor_slices["foot_force"]].reshape(6, 3)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-6)
    assert np.all(expected[:, 2] > 3000.0)  # all six feet carry about 4.1 kN


def test_accelerometer_reads_gravity_at_rest(robot):
    """The IMU's accelerometer: specific force +g along the body's up axis, on level and tilted bodies."""
    for terrain, attitude in (("flat", "level"), ("slope:8", "terrain")):
        sim = Simulation(robot, terrain=terrain, initial_attitude=attitude)
        for _ in range(100):
            sim.step(sim.J_initial)
        st = sim.state
        up_in_C = rotation_matrix(st.attitude).T @ np.array([0.0, 0.0, 9.81])
        np.testing.assert_allclose(st.imu_acceleration, up_in_C, atol=1e-3)


def test_imu_attitude_equals_free_joint_quaternion(rocking):
    """tau (framequat at the imu site) = the free joint's quaternion converted by SciPy, and by euler_zyx."""
    scipy_zyx = Rotation.from_quat(rocking["quat"], scalar_first=True).as_euler("ZYX")
    np.testing.assert_allclose(rocking["tau"], scipy_zyx, atol=1e-12)
    ours = np.array([euler_zyx(R) for R in rocking["xmat"]])
    np.testing.assert_allclose(rocking["tau"], ours, atol=1e-12)
    assert np.degrees(np.abs(rocking["tau"][:, 1:]).max()) > 1.4  # the motion happened


def test_vtau_matches_finite_differences_of_tau(rocking):
    """vtau (gyro through the ZYX relation) = central differences of tau, within 1 % of the peak rate."""
    tau, vtau, dt = rocking["tau"], rocking["vtau"], rocking["sim"].dt
    fd = (tau[2:] - tau[:-2]) / (2 * dt)
    err = np.abs(fd[500:] - vtau[501:-1]).max(axis=0)
    peak = np.abs(vtau[500:]).max(axis=0)
    assert peak[1] > 0.05 and peak[2] > 0.1  # [rad/s]: pitch 1.5 deg at 0.5 Hz, roll at 0.8 Hz
    assert np.all(err[1:] < 0.01 * peak[1:]), (err, peak)
    assert err[0] < 1e-4  # yaw stays still


def test_atau_is_the_filtered_difference_of_vtau(rocking):
    """atau = first-order low-pass (20 Hz) of the backward difference of vtau, re-implemented with lfilter."""
    sim, vtau, atau = rocking["sim"], rocking["vtau"], rocking["atau"]
    dt, fc = sim.dt, sim.config.atau_cutoff_hz
    alpha = dt / (dt + 1 / (2 * math.pi * fc))
    raw = np.diff(np.vstack([rocking["vtau0"], vtau]), axis=0) / dt
    ref = lfilter([alpha], [1, alpha - 1], raw, axis=0)
    np.testing.assert_allclose(atau, ref, rtol=1e-9, atol=1e-9)


def test_atau_tracks_the_commanded_angular_acceleration(rocking):
    """After 0.5 s the pitch/roll accelerations follow the analytic ones of the rocking command (RMS < 10 %)."""
    t = rocking["t"][500:]
    amp = math.radians(1.5)
    for axis, w in ((1, math.pi), (2, 1.6 * math.pi)):
        analytic = -amp * w**2 * np.sin(w * t)
        err = rocking["atau"][500:, axis] - analytic
        assert np.sqrt(np.mean(err**2)) < 0.1 * np.sqrt(np.mean(analytic**2))


# -- ZYX kinematic relation (pure) ----------------------------------------------------------------
def test_zyx_rates_invert_the_body_rate_relation(rng):
    """body_rates = the angular velocity of R(tau(t)) from finite differences; zyx_rates inverts it."""
    h = 1e-6
    for _ in range(50):
        tau = rng.uniform([-np.pi, -1.2, -np.pi], [np.pi, 1.2, np.pi])
        rate = rng.normal(size=3)
        R = rotation_matrix(tau)
        R_dot = (rotation_matrix(tau + h * rate) - rotation_matrix(tau - h * rate)) / (2 * h)
        W = R.T @ R_dot  # [w]x in the body frame
        omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(body_rates(tau, rate), omega, atol=1e-8)
        np.testing.assert_allclose(zyx_rates(tau, omega), rate, atol=1e-7)


def test_zyx_accelerations_match_finite_differences(rng):
    h = 1e-5
    for _ in range(30):
        tau = rng.uniform([-np.pi, -1.2, -np.pi], [np.pi, 1.2, np.pi])
        rate, acc = rng.normal(size=3), rng.normal(size=3)
        # along tau(t) = tau + rate t + acc t^2 / 2, the body rate's derivative at t = 0:
        w = [body_rates(tau + rate * s + 0.5 * acc * s * s, rate + acc * s) for s in (-h, h)]
        omega_dot = (w[1] - w[0]) / (2 * h)
        np.testing.assert_allclose(zyx_accelerations(tau, rate, omega_dot), acc, atol=1e-6)


def test_quat_to_zyx_equals_scipy(rng):
    q = rng.normal(size=(100, 4))
    ref = Rotation.from_quat(q, scalar_first=True).as_euler("ZYX")
    np.testing.assert_allclose([quat_to_zyx(qi) for qi in q], ref, atol=1e-12)


def test_filtered_differentiator_of_a_ramp():
    """The derivative of a ramp of slope 2 converges to 2 with the filter's time constant."""
    f = FilteredDifferentiator(0.001, 20.0, size=1)
    f.reset([0.0])
    for k in range(1, 200):
        out = f.update([2.0 * k * 0.001])
    assert out[0] == pytest.approx(2.0, rel=1e-6)


# -- noise, targets, limits -----------------------------------------------------------------------
def test_noise_is_seeded_and_has_the_stated_spread(robot):
    a = Simulation(robot, noise=True, seed=5)
    b = Simulation(robot, noise=True, seed=5)
    c = Simulation(robot, noise=True, seed=6)
    err, ya, yb, yc = [], [], [], []
    for _ in range(1000):
        for s in (a, b, c):
            s.step(s.J_initial)
        ya.append(a.sensors())
        yb.append(b.sensors())
        yc.append(c.sensors())
        err.append(ya[-1][:3] - a.state.attitude)
    ya, yb, yc = map(np.array, (ya, yb, yc))
    np.testing.assert_array_equal(ya, yb)
    assert np.abs(ya - yc).max() > 0
    std = np.std(np.array(err), axis=0)
    assert std == pytest.approx(np.full(3, NoiseSpec().attitude), rel=0.1)
    force_std = np.std(ya[:, 27:] - ya[:, 27:].mean(axis=0), axis=0)
    assert np.median(force_std) == pytest.approx(NoiseSpec().foot_force, rel=0.15)


def test_targets_are_rate_limited_to_the_urdf_velocities(robot):
    sim = Simulation(robot)
    J = sim.J_initial.copy()
    J[0, 2] += 0.1  # leg 1 swing: a 0.1 rad step
    for _ in range(10):
        sim.step(J)
    step = robot.Jdot_max[0, 2] * sim.dt
    assert sim.state.J_target[0, 2] == pytest.approx(sim.J_initial[0, 2] + 10 * step, abs=1e-12)
    assert sim.rate_limited_ticks == 10


def test_joint_pressed_past_its_limit_is_counted(robot):
    sim = Simulation(robot, config=SimConfig(rate_limit=False))
    J = sim.J_initial.copy()
    J[1, 1] = robot.J_min[1, 1] - 0.01  # leg 2 Jz, 10 mm of stroke into its end stop
    for _ in range(300):
        sim.step(J)
    assert sim.target_limit_violations == 300
    assert sim.joint_limit_violations > 0 and sim.min_joint_margin < -1e-3
    assert sim.state.J[1, 1] == pytest.approx(robot.J_min[1, 1], abs=0.5e-3)  # a stiff end stop


def test_bad_targets_raise(robot):
    sim = Simulation(robot)
    J = sim.J_initial.copy()
    J[2, 1] = np.nan
    with pytest.raises(InvalidInputError, match=r"J_target\[7\] = nan \(leg 3, Jz\)"):
        sim.step(J)
    with pytest.raises(InvalidInputError, match="needs 18 values"):
        sim.step(np.zeros(17))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"timestep": 0.002}, "timestep=0.002"),
        ({"substeps": 0}, "substeps=0"),
        ({"kp_prismatic": -1.0}, "kp_prismatic=-1.0"),
        ({"fall_tilt_deg": 95.0}, "fall_tilt_deg=95.0"),
    ],
)
def test_bad_config_raises(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        SimConfig(**kwargs)


def test_bad_seed_raises(robot):
    with pytest.raises(InvalidInputError, match="seed=-1"):
        Simulation(robot, seed=-1)


def test_missing_mujoco_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # makes `import mujoco` raise ImportError
    with pytest.raises(OptionalDependencyError, match=r"pip install hexocp\[sim\]"):
        require_mujoco()
