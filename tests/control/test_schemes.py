"""The six schemes (hexocp.control.schemes) in open loop on the independent kinematic world (tests/kinematic_world.py).

The measured foot forces are synthetic: the QP's own desired forces of the same tick (found by a dry
run of the pure ``evaluate``, since they do not depend on the measured forces), plus a perturbation
on the support feet. The force error is then exactly minus the perturbation, and the impedance
response can be derived by hand. On ticks with no support change the previous tick's desired forces
are used instead (cheaper; the error then also holds their change over one tick, a few N).
"""

from dataclasses import replace

import numpy as np
import pytest
from kinematic_world import KinematicWorld, kabsch

from hexocp.control.controller import MEMORY, Controller, TickStatus, search_depth
from hexocp.control.force import ForceStatus
from hexocp.control.schemes import (
    SCHEME_ERROR_BITS,
    SCHEME_MEMORY,
    SCHEMES,
    CorrectedController,
    SchemeSpec,
    SchemeStatus,
    make_controller,
    status_names,
)
from hexocp.exceptions import InvalidInputError
from hexocp.model.layout import PARAMETERS, SENSORS
from hexocp.model.rotations import euler_zyx, rotation_matrix
from hexocp.presets import WalkingParameters, load_preset, load_variant, parameter_vector
from hexocp.stage2.gait import GaitSpec, gait_state

#: A quick gait for 2 s tests: T = 2 s, so one swing (1 s) and a support exchange fit in 2 s. S_x and h
#: are small enough for the joint velocity limits (the plan alone reaches 80 % of the Jx limit).
FAST = WalkingParameters(
    S_x=0.1,
    S_y=0.0,
    S_theta=0.0,
    T=2.0,
    lam=0.5,
    h=0.05,
    H=1.3,
    tau_dir=(0.0, 0.0, 0.0),
    T_r=0.5,
    dt=1e-3,
    name="fast",
)
#: 0.5 s standing on six legs, then the tripod: legs 1, 3, 5 swing over [0.5, 1.5) s, then 2, 4, 6.
GAIT = GaitSpec.tripod(start_delay=0.5)
#: Constant force perturbation [N]: measured = desired + this on every support foot, so |dC_P| <= 0.45 mm.
#: It is the same on every foot, so the corrected tripod stays a rigid motion of the stance. A perturbation
#: that differs between feet makes it non-rigid. The kinematic world then tilts the measured support
#: plane by about 0.01 deg. WT refits its slope at the mid-swing cycle start (T_r = 0.5 s), and that moves
#: the slope-frame swing targets by about 0.2 mm in one tick, so the tick is rate limited. This is a
#: property of the WT plan (every swing leg is evaluated in the current cycle's slope frame), not of the
#: corrections. The steady-state test below uses errors that differ between feet.
PERTURBATION = np.tile([30.0, -40.0, 45.0], (6, 1))
K, D = 1e5, 2e4  # ImpedanceSpec defaults [N/m], [N s/m]


def stance_on_plane(robot, slope_deg, H=1.3):
    """Joints of a level body whose feet (nominal x, y) stand on a plane rising by slope_deg along x."""
    beta = np.radians(slope_deg)
    W = robot.fk(robot.J_nominal)
    W[:, 2] = -H / np.cos(beta) + W[:, 0] * np.tan(beta)
    return robot.ik(W), beta


def plane_distance(points, beta, H=1.3):
    """Signed distance of world points from the plane z = -H/cos(beta) + x tan(beta) (positive above)."""
    return (points[:, 2] - (-H / np.cos(beta) + points[:, 0] * np.tan(beta))) * np.cos(beta)


def pack(tau=(0.0, 0.0, 0.0), J=None, vtau=(0.0, 0.0, 0.0), forces=None):
    forces = np.zeros(18) if forces is None else forces
    return SENSORS.pack(tau=tau, vtau=vtau, atau=np.zeros(3), J=J, foot_force=forces)


def dry_run(ctl, sensors):
    """This tick's desired forces (6, 3) in C and support mask, without committing the tick."""
    r = ctl.evaluate(ctl.memory, ctl.extra, sensors)
    return r.extra[SCHEME_MEMORY.slice("forces_desired")].reshape(6, 3), r.memory[MEMORY.slice("cycle_support")] > 0.5


def walk(
    robot,
    scheme,
    ticks,
    params=FAST,
    gait=GAIT,
    slope_deg=0.0,
    perturbation=PERTURBATION,
    exact=False,
    swing_forces=None,
):
    """Open-loop walk on the kinematic world; a log of joints, status, corrections and touchdowns."""
    ctl = make_controller(robot, params, scheme, SchemeSpec.of(scheme, gait=gait))
    wf = isinstance(ctl, CorrectedController) and ctl.spec.force_correction
    J, beta = stance_on_plane(robot, slope_deg)
    world = KinematicWorld(robot, J, np.eye(3), np.zeros(3), np.ones(6, bool))
    tau = world.attitude
    log = {k: [] for k in ("J", "status", "support", "corr_F", "corr_V", "state", "tau")}
    log["touchdown"] = []
    support = np.ones(6, bool)
    for k in range(ticks):
        sensors = pack(tau, J)
        if wf:
            t_new = ctl.memory[MEMORY.slice("t")][0] + params.dt  # the controller's own clock arithmetic
            next_support = gait_state(t_new, params.T, params.lam, gait).support
            if exact or k == 0 or np.any(next_support != support):
                desired, sup = dry_run(ctl, sensors)
            else:
                desired, sup = ctl.desired_forces, support
            F = np.where(sup[:, None], desired + perturbation, 0.0 if swing_forces is None else swing_forces)
            sensors[SENSORS.slice("foot_force")] = F.ravel()
        J = ctl.step(sensors)
        support = ctl.memory[MEMORY.slice("cycle_support")] > 0.5
        landed = support & ~world.support
        feet = world.apply(J, support)
        if landed.any():
            log["touchdown"].append((k, landed.copy(), feet[landed].copy()))
        tau = world.attitude
        log["J"].append(J.copy())
        log["status"].append(ctl.status)
        log["support"].append(support.copy())
        log["tau"].append(tau)
        if isinstance(ctl, CorrectedController):
            c = ctl.corrections
            log["corr_F"].append(c["force"])
            log["corr_V"].append(c["virtual_model"])
            log["state"].append(ctl.extra[SCHEME_MEMORY.slice("impedance_correction").start :][:36].copy())
    out = {k: (np.array(v) if k != "touchdown" else v) for k, v in log.items()}
    return out, ctl, beta


# ---------------------------------------------------------------------------------------------
# construction and bad input
# ---------------------------------------------------------------------------------------------


def test_make_controller_kinds(robot):
    params = load_preset("table2")
    kinds = {s: type(make_controller(robot, params, s)) for s in SCHEMES}
    assert kinds["WO"] is Controller and kinds["WT"] is Controller
    assert all(kinds[s] is CorrectedController for s in ("WF", "WV", "WFV", "WFT"))
    flags = {
        s: (SchemeSpec.of(s).base, SchemeSpec.of(s).force_correction, SchemeSpec.of(s).virtual_model_correction)
        for s in SCHEMES
    }
    assert flags == {
        "WO": ("WO", False, False),
        "WF": ("WO", True, False),
        "WV": ("WO", False, True),
        "WT": ("WT", False, False),
        "WFV": ("WO", True, True),
        "WFT": ("WT", True, False),
    }
    assert all(SchemeSpec.of(s).name == s for s in SCHEMES)


@pytest.mark.parametrize("name", ["WX", "wf", "", None, "WVW"])
def test_unknown_scheme_is_rejected(robot, name):
    with pytest.raises(InvalidInputError, match=r"scheme .* is not one of \('WO', 'WF', 'WV', 'WT', 'WFV', 'WFT'\)"):
        make_controller(robot, load_preset("table2"), name)


def test_bad_specs_are_rejected(robot):
    with pytest.raises(InvalidInputError, match="spec is for scheme 'WF', not 'WV'"):
        make_controller(robot, load_preset("table2"), "WV", SchemeSpec.of("WF"))
    with pytest.raises(InvalidInputError, match="none of the schemes"):
        SchemeSpec(base="WT", virtual_model_correction=True)  # WT + virtual model is not one of the paper's
    with pytest.raises(InvalidInputError, match="base='WX'"):
        SchemeSpec(base="WX")
    with pytest.raises(InvalidInputError, match="parameters must have 54 values"):
        make_controller(robot, np.zeros(5), "WF")
    ctl = make_controller(robot, load_preset("table2"), "WF")
    with pytest.raises(InvalidInputError, match="sensors must have 45 values"):
        ctl.step(np.zeros(44))


# ---------------------------------------------------------------------------------------------
# every scheme stands and walks
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("scheme", SCHEMES)
def test_every_scheme_stands_and_walks(robot, scheme):
    """2 s (0.5 s on six legs, then a tripod swing, a touchdown and the next lift-off): ok and in limits."""
    log, ctl, _ = walk(robot, scheme, 2000)
    status = log["status"].astype(int)
    assert not np.any(status & SCHEME_ERROR_BITS), {n for s in np.unique(status) for n in status_names(s)}
    J = log["J"]
    assert np.all(np.isfinite(J))
    assert np.all(J >= robot.J_min - 1e-12) and np.all(J <= robot.J_max + 1e-12)
    assert np.all(np.abs(np.diff(J, axis=0)) <= robot.Jdot_max * FAST.dt * (1 + 1e-9))
    sup = log["support"]
    LIFTOFF = int(np.argmax(~sup[:, 0]))  # first tick of the first swing (t = 0.5 s, up to the clock's rounding)
    ((TOUCHDOWN, landed, _),) = log["touchdown"]
    assert abs(LIFTOFF - 500) <= 1 and abs(TOUCHDOWN - 1500) <= 1 and landed.tolist() == [1, 0, 1, 0, 1, 0]
    assert sup[LIFTOFF - 1].all() and not sup[LIFTOFF][[0, 2, 4]].any() and sup[LIFTOFF][[1, 3, 5]].all()
    assert not sup[TOUCHDOWN][[1, 3, 5]].any()  # and 2, 4, 6 lift off
    if not isinstance(ctl, CorrectedController):
        return
    swing = ~sup
    # swing legs get no correction, and their impedance state is zero
    assert np.all(log["corr_F"][swing] == 0.0) and np.all(log["corr_V"][swing] == 0.0)
    state = log["state"].reshape(-1, 2, 6, 3)
    assert np.all(state[:, 0][swing] == 0.0) and np.all(state[:, 1][swing] == 0.0)
    if ctl.spec.wt_force_correction:
        # WFT: the perturbation is the same on every foot, a net wrench that no distribution over the
        # support legs can change (it has no internal part): no impedance correction, no contact search
        assert np.max(np.abs(log["corr_F"])) < 1e-9
        assert np.all(ctl.extra[SCHEME_MEMORY.slice("contact_search")] == 0.0)
    elif ctl.spec.force_correction:
        # a leg that touches down starts from a zero state: one implicit-Euler step of e = -perturbation,
        # x = -dt e / (D + dt K) (impedance.py, M = 0), for legs 1, 3, 5 at the touchdown tick
        x_td = log["corr_F"][TOUCHDOWN][[0, 2, 4]]
        np.testing.assert_allclose(x_td, FAST.dt * PERTURBATION[[0, 2, 4]] / (D + FAST.dt * K), rtol=1e-9, atol=1e-15)
        # legs 2, 4, 6 stood for 1.5 s (7.5 D/K): close to the steady state -e/K = perturbation/K
        np.testing.assert_allclose(log["corr_F"][TOUCHDOWN - 1][[1, 3, 5]], PERTURBATION[[1, 3, 5]] / K, atol=2e-5)
        # at lift-off the swing starts where the corrected foot is, so the commanded foot moves on at the
        # plan's speed (<= 0.1 mm per tick); dropping the correction (> 0.3 mm here) would be a jump
        assert np.max(np.abs(log["corr_F"][LIFTOFF - 1][[0, 2, 4]])) > 3e-4  # 0.45 mm (1 - exp(-2.5))
        step = robot.fk(J[LIFTOFF]) - robot.fk(J[LIFTOFF - 1])
        assert np.max(np.linalg.norm(step[[0, 2, 4]], axis=1)) < 1.5e-4


# ---------------------------------------------------------------------------------------------
# WF: force distribution + impedance
# ---------------------------------------------------------------------------------------------


def test_wf_with_exact_forces_is_wo(robot):
    """Measured = desired forces on the support legs (anything on swing legs): no correction, WF's joints = WO's.

    Both controllers get the same sensors every tick (the base plan may read the foot forces too).
    """
    gait = GaitSpec.tripod(start_delay=0.2)  # lift-off at tick 200, touchdown and lift-off at tick 1200
    wf = make_controller(robot, FAST, "WF", SchemeSpec.of("WF", gait=gait))
    wo = make_controller(robot, FAST, "WO", SchemeSpec.of("WO", gait=gait))
    J = robot.J_nominal.copy()
    world = KinematicWorld(robot, J, np.eye(3), np.zeros(3), np.ones(6, bool))
    rng = np.random.default_rng(7)
    worst = {"J": 0.0, "state": 0.0}
    touchdowns = []
    for k in range(1300):
        sensors = pack(world.attitude, J)
        desired, sup = dry_run(wf, sensors)
        swing = rng.uniform(-50.0, 50.0, (6, 3))  # the swing feet "measure" something: masked, no effect
        sensors[SENSORS.slice("foot_force")] = np.where(sup[:, None], desired, swing).ravel()
        J = wf.step(sensors)
        J_wo = wo.step(sensors)
        assert wf.ok and wo.ok
        worst["J"] = max(worst["J"], np.max(np.abs(J - J_wo)))
        worst["state"] = max(
            worst["state"],
            np.max(np.abs(wf.extra[SCHEME_MEMORY.slice("impedance_correction")])),
            np.max(np.abs(wf.extra[SCHEME_MEMORY.slice("impedance_velocity")])),
        )
        support = wf.memory[MEMORY.slice("cycle_support")] > 0.5
        if np.any(support & ~world.support):
            touchdowns.append(k)
        world.apply(J, support)
    assert worst["state"] <= 1e-12
    assert worst["J"] <= 1e-12
    assert [abs(k - 1200) <= 1 for k in touchdowns] == [True]
    np.testing.assert_allclose(wf.memory, wo.memory, atol=1e-12)  # the base memory evolves as WO's
    assert np.all(wf.desired_forces[[0, 2, 4], 2] > 5e3)  # the QP did carry the body (tripod 1, 3, 5)


@pytest.mark.parametrize("variant", ["hexocp", "paper"])
def test_the_force_distribution_leaves_to_the_support_legs_what_a_held_foot_does_not_bear(robot, variant):
    """Leg 1 meets the ground in the descending half of its swing and measures 5 kN up and 300 N
    sideways (above the 4 kN hold); the hexocp variant holds it. The force QP then asks the support
    legs for the weight less the held foot's measured wrench. The oracle is numpy on the measured
    joints and attitude, in C: the support legs' desired forces plus the held foot's measured force
    carry the weight ``R^T [0, 0, m g]`` with no moment about the CoM; the held foot has no desired
    force and no correction. In the ``paper`` variant nothing is held and the support legs carry
    the weight alone."""
    gait = GaitSpec.tripod(start_delay=0.5)  # legs 1, 3, 5 swing over [0.5, 1.5) s; descending after 1.0 s
    ctl = make_controller(robot, FAST, "WF", SchemeSpec.of("WF", gait=gait), variant=variant)
    J = robot.J_nominal.copy()
    world = KinematicWorld(robot, J, np.eye(3), np.zeros(3), np.ones(6, bool))
    held_ticks, mg, f_held = 0, robot.total_mass * 9.81, np.array([200.0, -300.0, 5e3])
    for k in range(1500):  # up to the touchdown at 1.5 s
        sensors = pack(world.attitude, J)
        desired, sup = dry_run(ctl, sensors)
        F = np.where(sup[:, None], desired + PERTURBATION, 0.0)
        F[0] = f_held if 1000 <= k else 0.0  # leg 1 touches the ground early
        sensors[SENSORS.slice("foot_force")] = F.ravel()
        J = ctl.step(sensors)
        assert ctl.ok, (k, status_names(ctl.status))
        support = ctl.memory[MEMORY.slice("cycle_support")] > 0.5
        held = ctl.memory[MEMORY.slice("held")] > 0.5
        world.apply(J, support)
        if k < 1100 or support[0]:
            continue
        assert held[0] == (variant == "hexocp") and not held[1:].any()
        Fd, x = ctl.desired_forces, ctl.corrections["force"]
        assert np.all(Fd[~support] == 0.0) and np.all(x[~support] == 0.0)
        P = robot.fk(sensors[SENSORS.slice("J")]) - np.asarray(robot.com)
        tau = sensors[SENSORS.slice("tau")]
        R = rotation_matrix([0.0, tau[1], tau[2]])  # the body in its heading frame
        borne = Fd + (F * held[:, None])  # the desired forces and the held feet's measured ones
        np.testing.assert_allclose(borne.sum(axis=0), R.T @ [0.0, 0.0, mg], atol=1e-4 * mg)
        np.testing.assert_allclose(np.cross(P, borne).sum(axis=0), 0.0, atol=5.0)
        held_ticks += int(held[0])
    assert held_ticks == 400 if variant == "hexocp" else held_ticks == 0, held_ticks


def test_desired_forces_balance_the_weight_in_the_body_frame(robot):
    """Standing on a level floor with the body pitched 5 deg and rolled -3 deg (and any yaw): the desired forces,
    returned in C, carry the weight m g along the gravity direction seen from C, ``R^T [0, 0, m g]``, with no
    moment about the CoM (numpy, from the FK of the measured joints and robot.com), and they lie inside the
    friction pyramid of the floor, whose normal in C is ``R^T e_z``."""
    tau = np.array([0.7, np.radians(5.0), np.radians(-3.0)])
    R = rotation_matrix([0.0, tau[1], tau[2]])  # the body in its heading frame (yaw only turns the floor plan)
    floor = robot.fk(robot.J_nominal)  # feet on the level floor at z = -1.3 below the body origin
    J = robot.ik(floor @ R)  # the same feet seen from the tilted body, R^T w
    out = {}
    for yaw in (tau[0], 0.0):
        ctl = make_controller(robot, load_preset("table2"), "WF", SchemeSpec.of("WF", gait=GAIT))
        ctl.step(pack(tau=(yaw, tau[1], tau[2]), J=J))
        assert ctl.ok and ctl.force_status == ForceStatus.SOLVED
        out[yaw] = ctl.desired_forces
    F = out[tau[0]]
    np.testing.assert_allclose(F, out[0.0], atol=1e-6)  # yaw drops out (heading frame)
    mg = robot.total_mass * 9.81
    np.testing.assert_allclose(F.sum(axis=0), R.T @ [0.0, 0.0, mg], rtol=0, atol=1e-7 * mg * 10)
    P, c = robot.fk(J), np.asarray(robot.com)
    np.testing.assert_allclose(np.cross(P - c, F).sum(axis=0), 0.0, atol=1e-2)
    n = R.T @ [0.0, 0.0, 1.0]
    normal = F @ n
    tangential = np.linalg.norm(F - np.outer(normal, n), axis=1)
    assert np.all(normal >= 100.0 - 1e-3) and np.all(tangential <= np.sqrt(2) * 0.5 * normal + 1e-3)


def test_constant_force_error_gives_steady_state_dF_over_K(robot):
    """Standing, constant sensors. Leg 2 measures 1 kN less than desired along z of C, and leg 6 measures
    500 N more along x. Impedance M x'' + D x' + K x = -e with e = F_des - F_meas (hand-derived).

    * leg 2: e_z = +1000 N, so x_z = -e_z/K = -10 mm. The foot extends (-z of C) to get more force.
    * leg 6: e_x = -500 N, so x_x = +5 mm. The foot yields along the excess force (+x).

    Implicit Euler, M = 0: ``x_n = -(e/K)(1 - r^n)``, ``r = D / (D + dt K)``.
    """
    dt = 0.01  # a coarse tick, so that 300 ticks are 15 time constants D/K (0.2 s)
    params = WalkingParameters(
        S_x=0.0, S_y=0.0, S_theta=0.0, T=10.0, lam=0.5, h=0.0, H=1.3, tau_dir=(0.0, 0.0, 0.0), T_r=1.0, dt=dt
    )
    ctl = make_controller(robot, params, "WF", SchemeSpec.of("WF", gait=GaitSpec.tripod(start_delay=100.0)))
    dF = np.zeros((6, 3))
    dF[1, 2], dF[5, 0] = -1000.0, 500.0  # measured - desired
    n = 300
    for _ in range(n):
        sensors = pack(J=robot.J_nominal)
        desired, sup = dry_run(ctl, sensors)
        assert sup.all()
        sensors[SENSORS.slice("foot_force")] = (desired + dF).ravel()
        J = ctl.step(sensors)
        assert ctl.ok, status_names(ctl.status)
    x = ctl.corrections["force"]
    r = D / (D + dt * K)
    np.testing.assert_allclose(x, dF / K * (1 - r**n), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(x[1], [0.0, 0.0, -0.010], atol=1e-7)
    np.testing.assert_allclose(x[5], [0.005, 0.0, 0.0], atol=1e-7)
    # the correction is in the joints: FK of the command = the stance + the correction
    np.testing.assert_allclose(robot.fk(J) - robot.fk(robot.J_nominal), x, atol=1e-12)


def test_nan_foot_force_is_flagged_and_does_not_poison_the_state(robot):
    ctl = make_controller(robot, load_preset("table2"), "WF", SchemeSpec.of("WF", gait=GAIT))
    J = robot.J_nominal.copy()
    for _ in range(50):
        sensors = pack(J=J)
        desired, _ = dry_run(ctl, sensors)
        sensors[SENSORS.slice("foot_force")] = (desired + 100.0).ravel()
        J = ctl.step(sensors)
    assert ctl.ok
    before = ctl.corrections["force"]
    sensors = pack(J=J)
    desired, _ = dry_run(ctl, sensors)
    forces = desired + 100.0
    forces[0, 2] = np.nan
    forces[3, 0] = np.inf
    sensors[SENSORS.slice("foot_force")] = forces.ravel()
    J_bad = ctl.step(sensors)
    assert ctl.status & SchemeStatus.FORCE_NONFINITE and not ctl.ok
    assert ctl.status & ~int(SchemeStatus.FORCE_NONFINITE) & SCHEME_ERROR_BITS == 0
    assert np.all(np.isfinite(J_bad)) and np.all(np.isfinite(ctl.extra)) and np.all(np.isfinite(ctl.memory))
    after = ctl.corrections["force"]
    # the non-finite components see zero error: first-order decay x' = D x / (D + dt K); the others e = -100 N
    r = D / (D + 1e-3 * K)
    assert after[0, 2] == pytest.approx(r * before[0, 2], rel=1e-12)
    assert after[3, 0] == pytest.approx(r * before[3, 0], rel=1e-12)
    assert after[1, 2] == pytest.approx(r * before[1, 2] + 1e-3 * 100.0 / (D + 1e-3 * K), rel=1e-9)
    # recovery
    sensors = pack(J=J_bad)
    desired, _ = dry_run(ctl, sensors)
    sensors[SENSORS.slice("foot_force")] = (desired + 100.0).ravel()
    ctl.step(sensors)
    assert ctl.ok
    # WV does not use the foot forces: no flag
    wv = make_controller(robot, load_preset("table2"), "WV")
    wv.step(pack(J=robot.J_nominal, forces=np.full(18, np.nan)))
    assert wv.ok and wv.status == 0


def test_bad_memory_is_rejected(robot):
    ctl = make_controller(robot, load_preset("table2"), "WFT")
    extra = ctl.extra.copy()
    extra[3] = np.nan
    with pytest.raises(InvalidInputError, match=r"extra\[3\] = nan is not finite"):
        ctl.evaluate(ctl.memory, extra, pack(J=robot.J_nominal))
    with pytest.raises(InvalidInputError, match="memory must have"):
        ctl.evaluate(ctl.memory[:10], ctl.extra, pack(J=robot.J_nominal))


def test_force_qp_failure_falls_back(robot):
    """f_max = 200 N per foot cannot carry 24.5 kN: the QP fails, the error is zero, the status says so."""
    params = replace(load_preset("table2"), gains={"qp_f_min": 100.0, "qp_f_max": 200.0})  # run-time gains
    ctl = make_controller(robot, params, "WF", SchemeSpec.of("WF", gait=GAIT))
    J = robot.J_nominal.copy()
    for _ in range(3):
        J = ctl.step(pack(J=J, forces=np.tile([0.0, 0.0, 4000.0], 6)))
        assert ctl.force_status != ForceStatus.SOLVED
        assert ctl.status & SchemeStatus.FORCE_QP_FALLBACK and not ctl.ok
        assert np.all(np.isfinite(J))
        assert np.all(ctl.corrections["force"] == 0.0)
    wo = make_controller(robot, load_preset("table2"), "WO", SchemeSpec.of("WO", gait=GAIT))
    J_wo = robot.J_nominal.copy()
    for _ in range(3):
        J_wo = wo.step(pack(J=J_wo))
    np.testing.assert_array_equal(J, J_wo)  # no correction: the base plan


def test_nan_imu_holds_and_freezes_everything(robot):
    ctl = make_controller(robot, load_preset("table2"), "WFV", SchemeSpec.of("WFV", gait=GAIT))
    J = robot.J_nominal.copy()
    for _ in range(20):
        J = ctl.step(pack(tau=(0.0, 0.01, 0.0), J=J, forces=np.tile([0.0, 0.0, 4000.0], 6)))
    memory, extra = ctl.memory.copy(), ctl.extra.copy()
    J_held = ctl.step(pack(tau=(0.0, np.nan, 0.0), J=J, forces=np.tile([0.0, 0.0, 4000.0], 6)))
    assert ctl.status & TickStatus.SENSOR_NONFINITE and not ctl.ok
    np.testing.assert_array_equal(J_held, J)
    np.testing.assert_array_equal(ctl.memory, memory)
    np.testing.assert_array_equal(ctl.extra, extra)


# ---------------------------------------------------------------------------------------------
# WV: virtual model
# ---------------------------------------------------------------------------------------------


def _first_tick(robot, scheme, tau=(0.0, 0.0, 0.0), vtau=(0.0, 0.0, 0.0)):
    ctl = make_controller(robot, load_preset("table2"), scheme, SchemeSpec.of(scheme, gait=GAIT))
    J = ctl.step(pack(tau=tau, J=robot.J_nominal, vtau=vtau))
    return ctl, J


@pytest.mark.parametrize(
    "axis, tau, vtau",
    [
        ("pitch", (0.0, np.radians(1.0), 0.0), (0.0, 0.0, 0.0)),  # nose 1 deg down
        ("pitch", (0.0, 0.0, 0.0), (0.0, 0.05, 0.0)),  # nose going down at 0.05 rad/s (the damper)
        ("roll", (0.0, 0.0, np.radians(1.0)), (0.0, 0.0, 0.0)),  # left side 1 deg up
    ],
)
def test_wv_attitude_error_rotates_the_body_back(robot, axis, tau, vtau):
    """Six support legs, first tick (no rate limit). The world feet are fixed, so the body turns by the rigid
    motion that maps the WV feet onto the WO feet (kinematic_world.kabsch).

    Hand derivation (virtual_model.py; feet at x = +-1.5, 0 m and y = +-0.85, +-0.95 m, the CoM at x = y = 0):
    sum x = sum y = sum xy = 0, so the wrench decouples. A moment M_y needs dF_i = -x_i M_y / sum x^2,
    and the feet move by dz_i = -dF_i / k_leg = x_i M_y / (k_leg sum x^2). Relative to the feet, the body
    pitches by M_y / (k_leg sum x^2), with M_y = k_pitch (0 - beta) + d_pitch (0 - vbeta). Roll is the same,
    with y and M_x = k_roll (0 - gamma) + d_roll (0 - vgamma): dz_i = -y_i M_x / (k_leg sum y^2), and the body
    rolls by M_x / (k_leg sum y^2) (ZYX: a positive roll lifts the left side).
    """
    wv, J_wv = _first_tick(robot, "WV", tau, vtau)
    _, J_wo = _first_tick(robot, "WO", tau, vtau)
    vm = wv.gains.virtual_model
    P_wv, P_wo = robot.fk(J_wv), robot.fk(J_wo)
    R, _, _ = kabsch(P_wv, P_wo)  # WV body attitude relative to the WO body (= the measured attitude)
    turned = euler_zyx(R)
    x, y = P_wo[:, 0], P_wo[:, 1]
    dz = P_wv[:, 2] - P_wo[:, 2]
    assert np.all(wv.corrections["force"] == 0.0)
    np.testing.assert_allclose(wv.corrections["virtual_model"][:, 2], dz, atol=1e-12)
    if axis == "pitch":
        M_y = vm.k_pitch * (0 - tau[1]) + vm.d_pitch * (0 - vtau[1])
        expected = M_y / (vm.leg_stiffness * np.sum(x**2))
        assert expected < 0  # nose up
        assert turned[1] == pytest.approx(expected, rel=0.02)
        assert abs(turned[2]) < 1e-3 * abs(expected) and abs(turned[0]) < 1e-3 * abs(expected)
        assert np.all(dz[[0, 3]] < -1e-3) and np.all(dz[[2, 5]] > 1e-3)  # front legs extend, rear legs shorten
        np.testing.assert_allclose(dz[[1, 4]], 0.0, atol=1e-9)
    else:
        M_x = vm.k_roll * (0 - tau[2])
        expected = M_x / (vm.leg_stiffness * np.sum(y**2))
        assert expected < 0  # left side comes down
        assert turned[2] == pytest.approx(expected, rel=0.02)
        assert abs(turned[1]) < 1e-3 * abs(expected)
        assert np.all(dz[:3] > 1e-3) and np.all(dz[3:] < -1e-3)  # left legs shorten, right legs extend


def test_wv_zero_error_gives_zero_correction(robot):
    wv, J_wv = _first_tick(robot, "WV")
    _, J_wo = _first_tick(robot, "WO")
    assert np.max(np.abs(wv.corrections["virtual_model"])) <= 1e-12
    assert np.max(np.abs(J_wv - J_wo)) <= 1e-12
    assert wv.memory_dict()["height"][0] == pytest.approx(1.3, abs=1e-12)  # body height above the feet plane


def test_wv_height_error_lifts_the_body(robot):
    """The feet stand 1 cm too high (H_meas = 1.29 m for H = 1.3 m): every support foot extends by the same
    dz = -k_height (H - H_meas) / (n k_leg) (the force distribution of a pure F_z is uniform)."""
    wv = make_controller(robot, load_preset("table2"), "WV", SchemeSpec.of("WV", gait=GAIT))
    stance = robot.fk(robot.J_nominal)
    stance[:, 2] += 0.01
    J = wv.step(pack(J=robot.ik(stance)))
    vm = wv.gains.virtual_model
    dz = wv.corrections["virtual_model"][:, 2]
    np.testing.assert_allclose(dz, -vm.k_height * 0.01 / (6 * vm.leg_stiffness), rtol=1e-5)
    np.testing.assert_allclose(robot.fk(J)[:, 2] - stance[:, 2], dz, atol=1e-12)
    off = make_controller(robot, load_preset("table2"), "WV", SchemeSpec.of("WV", gait=GAIT, regulate_height=False))
    off.step(pack(J=robot.ik(stance)))
    assert np.max(np.abs(off.corrections["virtual_model"])) <= 1e-12


def test_wv_closed_loop_statics_on_the_kinematic_world(robot):
    """The kinematic world turns the body with the commanded feet at once, like a ground as stiff as k_leg. A nose-down
    start beta_0 then settles at beta_0 / (1 + g), with the loop gain g = k_pitch / (k_leg sum x^2) (the statics
    ``(k_leg G G' + K) q = K q_des`` of virtual_model.py; six legs, sum x^2 = 9 m^2). No damping (vtau = 0: the
    world has no body dynamics, so a finite-difference rate would close an algebraic loop)."""
    beta0 = np.radians(0.02)  # small: the alternating first corrections stay below the 0.32 mm per tick rate limit
    ctl = make_controller(robot, load_preset("table2"), "WV", SchemeSpec.of("WV", gait=GAIT))
    J = robot.J_nominal.copy()
    R0 = rotation_matrix([0.0, beta0, 0.0])
    world = KinematicWorld(robot, J, R0, np.zeros(3), np.ones(6, bool))
    for _ in range(40):
        J = ctl.step(pack(tau=world.attitude, J=J))
        assert ctl.ok, status_names(ctl.status)
        world.apply(J, np.ones(6, bool))
    vm = ctl.gains.virtual_model
    g = vm.k_pitch / (vm.leg_stiffness * 9.0)
    assert world.attitude[1] == pytest.approx(beta0 / (1 + g), rel=1e-3)
    assert abs(world.attitude[2]) < 1e-9 and abs(world.attitude[0]) < 1e-9


# ---------------------------------------------------------------------------------------------
# WFT: the WT plan (slope-frame swing)
# ---------------------------------------------------------------------------------------------


def test_wft_lands_on_the_slope_like_wt(robot, capsys):
    """10 deg slope, level body: WFT's first touchdown lands where WT's does; WF's (WO plan) does not."""
    dist, feet = {}, {}
    for scheme in ("WT", "WFT", "WF"):
        log, _, beta = walk(robot, scheme, 1510, slope_deg=10.0)
        ((k, landed, f),) = log["touchdown"]
        assert abs(k - 1500) <= 1 and landed.tolist() == [True, False, True, False, True, False]
        dist[scheme], feet[scheme] = plane_distance(f, beta), f
        if scheme != "WF":  # WF's body-frame swing (the WO plan) rate-limits on the slope; it is only the contrast
            assert not np.any(log["status"].astype(int) & SCHEME_ERROR_BITS), scheme
    with capsys.disabled():
        print(
            "\ntouchdown distance from the 10 deg plane [mm], legs 1, 3, 5:",
            {s: np.round(1e3 * d, 3).tolist() for s, d in dist.items()},
        )
    # this world reports no swing force: WT's swing searches on below the plane, along its normal
    t3 = (1 - FAST.lam) * FAST.T
    assert np.max(np.abs(dist["WT"] + float(search_depth(t3)))) < 1e-3
    # The force error -p is the same on every foot: a net wrench, with no internal part, so WFT's impedance
    # (internal forces only) does not move the feet, and WFT lands exactly where WT does. An impedance on the
    # whole error would have moved the support tripod by p/K in C (WF), and the landing by
    # (p_z cos(beta) - p_x sin(beta))/K (1 - exp(-7.5)) = 0.37 mm.
    assert np.max(np.abs(feet["WFT"] - feet["WT"])) < 1e-8
    assert dist["WF"][0] < -5e-3  # the front foot lands early, inside the slope (paper Fig. 6)


def _standing(robot, scheme, T_r, dt=0.01, variant=None, **rules):
    """A controller that stands on six legs (the tripod starts after 100 s), with a coarse tick; the
    rules of ``variant`` (default hexocp), some replaced by ``rules``."""
    params = WalkingParameters(
        S_x=0.0, S_y=0.0, S_theta=0.0, T=10.0, lam=0.5, h=0.0, H=1.3, tau_dir=(0.0, 0.0, 0.0), T_r=T_r, dt=dt
    )
    vec = parameter_vector(params, variant)
    for name, value in rules.items():
        vec[PARAMETERS.slice(name)] = value
    return make_controller(robot, vec, scheme, SchemeSpec.of(scheme, gait=GaitSpec.tripod(start_delay=100.0)))


def _squeeze_and_net(robot, squeeze=400.0, net=(0.0, 0.0, -300.0)):
    """Measured - desired forces (6, 3): legs 1 and 4 push toward each other along the line between them
    with ``squeeze`` [N] (an internal force: no net force, no moment), and every foot adds ``net`` [N]
    (a net force, with no internal part). Returns (dF, dF_internal)."""
    P = robot.fk(robot.J_nominal)
    u = (P[3] - P[0]) / np.linalg.norm(P[3] - P[0])  # from foot 1 to foot 4
    internal = np.zeros((6, 3))
    internal[0], internal[3] = squeeze * u, -squeeze * u  # the ground pushes foot 1 toward 4 and 4 toward 1
    return internal + np.asarray(net), internal


def test_wft_impedance_acts_on_the_internal_forces_only(robot):
    """Standing, constant sensors, measured = desired + dF with dF an internal squeeze of feet 1 and 4 plus
    a net force on every foot. WF answers the whole error (x -> dF/K); WFT only its internal part
    (x -> dF_internal/K: feet 1 and 4 yield along the squeeze by 4 mm, the others do not move).
    Implicit Euler, M = 0: ``x_n = (dF/K)(1 - r^n)``, ``r = D / (D + dt K)``; 300 ticks of 10 ms, and T_r = 4 s,
    so no cycle start after the first tick."""
    dF, internal = _squeeze_and_net(robot)
    n, dt = 300, 0.01
    r = D / (D + dt * K)
    for scheme, expected in (("WF", dF), ("WFT", internal)):
        ctl = _standing(robot, scheme, T_r=4.0, dt=dt)
        for _ in range(n):
            sensors = pack(J=robot.J_nominal)
            desired, sup = dry_run(ctl, sensors)
            assert sup.all()
            sensors[SENSORS.slice("foot_force")] = (desired + dF).ravel()
            J = ctl.step(sensors)
            assert ctl.ok, status_names(ctl.status)
        x = ctl.corrections["force"]
        np.testing.assert_allclose(x, expected / K * (1 - r**n), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(robot.fk(J) - robot.fk(robot.J_nominal), x, atol=1e-12)
    assert np.max(np.abs(x[[1, 2, 4, 5]])) < 1e-9 and np.linalg.norm(x[0]) > 3.9e-3


def test_wft_folds_the_corrections_into_the_plan_at_a_cycle_start(robot):
    """Standing WFT with the internal squeeze of feet 1 and 4 and T_r = 1 s (cycle starts every 100 ticks).

    At a cycle start the command is anchored at the corrected command and the impedance restarts from zero:
    the memory's J_cmd becomes the last command sent, the correction state is one implicit-Euler step from
    zero, and the command moves on by exactly that step. Anchoring at the uncorrected command would drop
    the correction (a 4 mm jump back); folding it without the restart would add it twice (4 mm forward).
    """
    dF, internal = _squeeze_and_net(robot)
    dt = 0.01
    ctl = _standing(robot, "WFT", T_r=1.0, dt=dt)
    starts, J_prev, x_prev, total = 0, None, None, np.zeros((6, 3))
    for _ in range(350):
        sensors = pack(J=robot.J_nominal)
        desired, _ = dry_run(ctl, sensors)
        sensors[SENSORS.slice("foot_force")] = (desired + dF).ravel()
        J = ctl.step(sensors)
        assert ctl.ok, status_names(ctl.status)
        x = ctl.corrections["force"]
        if J_prev is not None and ctl.memory[MEMORY.slice("t_r")][0] == 0.0:  # a cycle start
            starts += 1
            assert np.linalg.norm(x_prev[0]) > 3.5e-3  # a correction of about 4 mm was there
            step = dt * internal / (D + dt * K)  # one step of -e_internal from a zero state
            np.testing.assert_allclose(x, step, rtol=1e-9, atol=1e-10)  # 1e-10: the projection's 1e-6 regularisation
            np.testing.assert_allclose(ctl.memory[MEMORY.slice("J_cmd")], J_prev.ravel(), atol=1e-12)
            np.testing.assert_allclose(robot.fk(J) - robot.fk(J_prev), step, atol=1e-10)
            total += x_prev
        J_prev, x_prev = J.copy(), x.copy()
    assert starts == 3
    # the folded corrections accumulate in the plan: the command is the stance + every folded correction
    np.testing.assert_allclose(robot.fk(J) - robot.fk(robot.J_nominal), total + x, atol=1e-9)


def test_wft_contact_search_lowers_a_support_foot_without_contact(robot):
    """Standing WFT; foot 2 measures no force (it does not touch the ground), the others their desired forces.

    Foot 2 is lowered along -z of C at v_s = 0.1 m/s (ContactSearchSpec) while it measures less than
    F_c = 500 N: at half of F_c at v_s / 2, and not at all above F_c, and never raised (the extension
    is kept). WF has no contact search (its impedance answers the whole error instead).
    """
    dt, v_s, F_c = 0.01, 0.1, 500.0
    ctl = _standing(robot, "WFT", T_r=4.0, dt=dt)
    search = SCHEME_MEMORY.slice("contact_search")
    measured = []
    for k in range(60):
        sensors = pack(J=robot.J_nominal)
        desired, _ = dry_run(ctl, sensors)
        F = desired.copy()
        F[1] = 0.0 if k < 20 else [0.0, 0.0, 0.5 * F_c] if k < 40 else [0.0, 0.0, 2.0 * F_c]
        sensors[SENSORS.slice("foot_force")] = F.ravel()
        J = ctl.step(sensors)
        assert ctl.ok, status_names(ctl.status)
        measured.append(ctl.extra[search].copy())
    s = np.array(measured)
    expected = -dt * v_s * np.minimum(np.arange(1, 61), 20) - dt * v_s / 2 * np.clip(np.arange(1, 61) - 20, 0, 20)
    np.testing.assert_allclose(s[:, 1], expected, atol=1e-12)  # 20 mm, then 10 mm more, then held at -30 mm
    assert np.all(s[:, [0, 2, 3, 4, 5]] == 0.0)
    # the extension is in the command: foot 2 is 30 mm lower in C than the stance, plus its impedance correction
    x = ctl.corrections["force"]
    low = robot.fk(J)[1] - robot.fk(robot.J_nominal)[1]
    np.testing.assert_allclose(low, x[1] + [0.0, 0.0, -0.03], atol=1e-12)
    wf = _standing(robot, "WF", T_r=4.0, dt=dt)
    sensors = pack(J=robot.J_nominal)
    desired, _ = dry_run(wf, sensors)
    desired[1] = 0.0
    sensors[SENSORS.slice("foot_force")] = desired.ravel()
    wf.step(sensors)
    assert np.all(wf.extra[search] == 0.0)


@pytest.mark.parametrize("switch", ["wft_internal_only", "contact_force", "wft_fold"])
def test_wft_rules_switch_alone(robot, switch):
    """Each WFT rule, alone off in the hexocp variant, and alone on in the paper variant.

    * ``wft_internal_only``: 1 answers the internal squeeze only, 0 the whole error (x -> dF/K, as WF);
    * ``contact_force``: 500 N lowers foot 2, which measures nothing; 0 leaves it (no contact search);
    * ``wft_fold``: 1 restarts the impedance at each cycle start (T_r = 1 s), 0 lets it grow on (as WF).
    """
    dF, internal = _squeeze_and_net(robot)
    dt, n = 0.01, 150
    r = D / (D + dt * K)
    on = load_variant("hexocp")[switch]
    search = SCHEME_MEMORY.slice("contact_search")
    for variant, value in (("hexocp", on), ("hexocp", 0.0), ("paper", 0.0), ("paper", on)):
        ctl = _standing(robot, "WFT", T_r=1.0, dt=dt, variant=variant, **{switch: value})
        since_start = 0  # ticks of the impedance since the last cycle start (the step at it included)
        for _ in range(n):
            sensors = pack(J=robot.J_nominal)
            desired, _ = dry_run(ctl, sensors)
            F = desired + dF
            if switch == "contact_force":
                F[1] = 0.0
            sensors[SENSORS.slice("foot_force")] = F.ravel()
            ctl.step(sensors)
            assert ctl.ok, status_names(ctl.status)
            since_start = 1 if ctl.memory[MEMORY.slice("t_r")][0] == 0.0 else since_start + 1
        x = ctl.corrections["force"]
        assert since_start < 100
        folds = ctl.parameters[PARAMETERS.slice("wft_fold")][0] > 0.5
        if switch == "wft_internal_only":
            # the impedance restarted at the last cycle start if folding is on (hexocp), never if off (paper)
            ticks = since_start if folds else n
            expected = (internal if value else dF) / K * (1 - r**ticks)
            np.testing.assert_allclose(x, expected, rtol=1e-6, atol=1e-9)
        elif switch == "contact_force":
            assert (ctl.extra[search][1] < -1e-3) == bool(value), (variant, value)
            assert np.all(ctl.extra[search][[0, 2, 3, 4, 5]] == 0.0)
        else:
            ticks = since_start if value else n
            err = internal if variant == "hexocp" else dF
            np.testing.assert_allclose(x[0], err[0] / K * (1 - r**ticks), rtol=1e-6, atol=1e-9)


def test_rotation_convention_of_the_kinematic_check():
    """The Kabsch fit recovers a known nose-up rotation of the feet (guards the sign logic above)."""
    P = np.array([[1.5, 0.85, -1.3], [0.0, 0.95, -1.3], [-1.5, 0.85, -1.3]])
    R_true = rotation_matrix([0.0, -0.01, 0.0])
    R, _, res = kabsch(P, P @ R_true.T)
    np.testing.assert_allclose(euler_zyx(R), [0.0, -0.01, 0.0], atol=1e-12)
    assert res < 1e-12
