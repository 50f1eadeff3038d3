"""The soil and foam laws acting in MuJoCo: a sphere foot under static loads, the time step, the
whole robot on a soil slope, footprints and sensors."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from hexocp.sim import Simulation
from hexocp.sim.ground import BOX, PLANE, DeformableGround, GroundPieces
from hexocp.sim.soil import FOAMS, SOILS

mujoco = pytest.importorskip("mujoco")

R = 0.1
G = 9.81


def _static_sinkage_oracle(soil, load):
    """Sinkage [m] of a sphere of radius R under ``load`` [N] on virgin soil: a root find of the
    point law integrated over the cap by scipy quadrature (independent of hexocp.sim.soil)."""

    def force(d):
        a = math.sqrt(d * (2 * R - d)) if d < R else R
        k = soil.k_c / a + soil.k_phi

        def p(rho):
            z = d - (R - math.sqrt(R * R - rho * rho))
            return k * z**soil.n * 2 * math.pi * rho if z > 0 else 0.0

        return quad(p, 0.0, a, limit=200, epsrel=1e-10)[0]

    return brentq(lambda d: force(d) - load, 1e-5, 0.5, xtol=1e-10)


def _foot_on_soil(soil, load, timestep, seconds=4.0, pieces=None, z0=0.0):
    """A sphere foot of mass load/g on a vertical slide joint over a soil plane; gravity ramped over
    the first second, with a dashpot on the joint (2e4 N s/m, no force at rest) so that the load is
    quasi-static, as a bevameter applies it (a drop would overshoot, and plastic sinkage keeps the
    overshoot), then held. Returns the
    sinkage at the end [m], the sinkage 0.5 s earlier, and the law's final normal force [N]."""
    spec = mujoco.MjSpec()
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    body = spec.worldbody.add_body(name="foot", pos=[0, 0, R + z0])
    body.add_joint(name="z", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1], damping=2e4)
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[R, 0, 0], mass=load / G, contype=0, conaffinity=0)
    model = spec.compile()
    data = mujoco.MjData(model)
    if pieces is None:
        pieces = GroundPieces(np.array([[PLANE, 0, 0, 1, 0, 0, 0, 0, 0]], dtype=float), (soil,))
    fid = model.body("foot").id
    ground = DeformableGround(pieces, data, [fid], [R], timestep)
    g0 = model.opt.gravity.copy()
    n, n_ramp = int(round(seconds / timestep)), int(round(1.0 / timestep))
    mujoco.mj_forward(model, data)
    history = []
    for k in range(n):
        model.opt.gravity[:] = g0 * min((k + 1) / n_ramp, 1.0)
        ground.apply()
        mujoco.mj_step2(model, data)
        mujoco.mj_step1(model, data)
        history.append(R + z0 - data.xpos[fid, 2])
    return history[-1], history[-int(round(0.5 / timestep))], float(ground.normal_force[0])


@pytest.mark.parametrize(
    "soil", [SOILS["sandy_loam"], pytest.param(SOILS["lete_sand"], marks=pytest.mark.slow)], ids=lambda s: s.name
)
def test_sphere_foot_static_sinkage_matches_the_law(soil):
    """8, 10, 12 kN: the sinkage grows with the load, is at rest, and matches the cap integral's
    root within 5 %; 0.5 ms and 0.25 ms agree within 2 %."""
    sinks = []
    for load in (8e3, 10e3, 12e3):
        s, s_before, fn = _foot_on_soil(soil, load, 0.0005)
        s_fine, _, _ = _foot_on_soil(soil, load, 0.00025)
        oracle = _static_sinkage_oracle(soil, load)
        print(
            f"{soil.name} {load / 1e3:.0f} kN: sinkage {1e3 * s:.2f} mm "
            f"(0.25 ms: {1e3 * s_fine:.2f}), law {1e3 * oracle:.2f} mm"
        )
        assert s == pytest.approx(oracle, rel=0.05)
        assert s_fine == pytest.approx(s, rel=0.02)
        assert abs(s - s_before) < 2e-5  # at rest: < 0.02 mm in the last 0.5 s
        assert fn == pytest.approx(load, rel=0.01)  # the law's force carries the load
        sinks.append(s)
    assert sinks[0] < sinks[1] < sinks[2]


def test_sphere_foot_leaves_a_footprint_when_lifted():
    """Loaded to 8 kN, then pulled up: the law's force drops to zero at the residual depth, which
    stays (the footprint), and is the law's z_u - p_u / k_u at the cap's centre."""
    soil = SOILS["sandy_loam"]
    spec = mujoco.MjSpec()
    spec.option.timestep = 0.0005
    body = spec.worldbody.add_body(name="foot", pos=[0, 0, R])
    body.add_joint(name="z", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1])
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[R, 0, 0], mass=8e3 / G, contype=0, conaffinity=0)
    model = spec.compile()
    data = mujoco.MjData(model)
    fid = model.body("foot").id
    ground = DeformableGround(
        GroundPieces(np.array([[PLANE, 0, 0, 1, 0, 0, 0, 0, 0]], float), (soil,)), data, [fid], [R], 0.0005
    )
    g0 = model.opt.gravity.copy()
    mujoco.mj_forward(model, data)
    for k in range(6000):  # load: gravity ramped over 1 s, held 2 s
        model.opt.gravity[:] = g0 * min((k + 1) / 2000, 1.0)
        ground.apply()
        mujoco.mj_step2(model, data)
        mujoco.mj_step1(model, data)
    dmax = float(ground.delta_max[0])
    model.opt.gravity[:] = 0.0
    data.qvel[0] = 0.02  # lift it slowly, 2 cm/s, for 0.5 s
    for _ in range(1000):
        ground.apply()
        mujoco.mj_step2(model, data)
        data.qvel[0] = 0.02
        mujoco.mj_step1(model, data)
    a = math.sqrt(dmax * (2 * R - dmax)) if dmax < R else R  # sunk past the radius: the cap is the hemisphere
    p_u = (soil.k_c / a + soil.k_phi) * dmax**soil.n
    residual = dmax - p_u / soil.k_0
    assert ground.normal_force[0] == 0.0
    prints = ground.footprints()
    assert len(prints["foot"]) == 1 and prints["foot"][0] == 1
    assert prints["delta_max"][0] == pytest.approx(dmax, rel=1e-12)
    assert prints["residual_depth"][0] == pytest.approx(residual, rel=1e-9)
    assert 0.9 * dmax < residual < dmax  # plastic: most of the sinkage stays


def test_footprint_closes_when_the_foot_leaves_and_reopens_when_it_returns():
    """A foot on x and z slides: loaded to 8 kN, lifted, moved 0.3 m aside and back, loaded again
    with 6 kN. Aside, its print is closed and kept; back over it, the print is reopened: the foot
    meets the soil at the print's plastic surface (no force above the residual depth), and under
    the smaller load it stays above its former deepest point (Wong: reloading below p_u is elastic)."""
    soil = SOILS["sandy_loam"]
    spec = mujoco.MjSpec()
    spec.option.timestep = 0.0005
    body = spec.worldbody.add_body(name="foot", pos=[0, 0, R])
    body.add_joint(name="x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0], damping=2e4)
    body.add_joint(name="z", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1], damping=2e4)
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[R, 0, 0], mass=1.0, contype=0, conaffinity=0)
    model = spec.compile()
    data = mujoco.MjData(model)
    fid = model.body("foot").id
    ground = DeformableGround(
        GroundPieces(np.array([[PLANE, 0, 0, 1, 0, 0, 0, 0, 0]], float), (soil,)), data, [fid], [R], 0.0005
    )
    mujoco.mj_forward(model, data)

    def hold(load, seconds, x=None, z=None):
        for k in range(int(seconds / 0.0005)):
            data.xfrc_applied[fid] = 0.0
            ground.apply()
            data.xfrc_applied[fid, 2] -= load * min((k + 1) / 2000, 1.0)  # the load, ramped over 1 s
            if x is not None:
                data.qpos[0], data.qvel[0] = x, 0.0
            if z is not None:
                data.qpos[1], data.qvel[1] = z, 0.0
            mujoco.mj_step2(model, data)
            mujoco.mj_step1(model, data)

    hold(8e3, 3.0)
    dmax = float(ground.delta_max[0])
    hold(0.0, 0.1, z=0.05)  # lifted 5 cm above the original surface
    hold(0.0, 0.1, x=0.3, z=0.05)  # moved aside: the print is closed and kept
    closed = ground.footprints(include_open=False)
    assert len(closed["foot"]) == 1 and closed["delta_max"][0] == pytest.approx(dmax)
    hold(0.0, 0.1, x=0.0, z=-0.9 * dmax)  # back over it, lowered into it (above its residual depth)
    assert ground.normal_force[0] == 0.0 and ground.delta_max[0] == pytest.approx(dmax)
    assert len(ground.footprints(include_open=False)["foot"]) == 0  # reopened
    hold(6e3, 3.0, x=0.0)
    assert ground.delta_max[0] == pytest.approx(dmax, abs=1e-6)  # 6 kN < 8 kN: on the elastic line (< 1 um more)
    assert dmax - 0.002 < R - data.xpos[fid, 2] < dmax


# -- the whole robot -----------------------------------------------------------------------------------
def _stand(sim, seconds):
    for _ in range(int(round(seconds / sim.dt))):
        sim.step(sim.J_initial)


def test_robot_on_a_soil_slope_downhill_feet_sink_more(robot):
    """soil:sandy_loam:5, the body parallel to the slope: the centre of mass lies downhill of the
    feet's centre, so the rear (downhill) feet carry more and sink more than the front ones; the
    sensors read the law's forces, which carry the weight."""
    sim = Simulation(robot, terrain="soil:sandy_loam:5", initial_attitude="terrain")
    _stand(sim, 1.0)
    sink = sim.ground.sinkage
    f = sim.state.foot_forces
    print(f"sinkage [mm] {np.round(1e3 * sink, 1)}, Fz [N] {np.round(f[:, 2])}")
    front, rear = sink[[0, 3]].mean(), sink[[2, 5]].mean()
    assert rear > front + 0.003  # [m]
    assert f[[2, 5], 2].mean() > f[[0, 3], 2].mean()
    weight = sim.hexapod.total_mass * G
    np.testing.assert_allclose(f.sum(axis=0), [0, 0, weight], atol=0.01 * weight)
    np.testing.assert_allclose(f, sim.ground.force, atol=1e-9)  # no MuJoCo contact on the soil


@pytest.mark.parametrize("terrain, plastic", [("soil:sandy_loam:5", True), ("slope:5", False)])
def test_tilt_stays_when_the_load_moves(robot, terrain, plastic):
    """On a 5 deg slope, the body parallel to it: a 20 kN push down on the nose for 1 s, then
    released. On soil the front feet keep their extra sinkage and the body stays pitched nose-down
    (towards positive pitch) by > 0.3 deg; on the rigid slope it comes back within 0.02 deg."""
    sim = Simulation(robot, terrain=terrain, initial_attitude="terrain")
    _stand(sim, 0.5)
    pitch0 = sim.state.attitude[1]
    body = sim.hexapod.body_id
    nose = np.array([1.5, 0.0, 0.0])
    force = np.array([0.0, 0.0, -20e3])
    sim.data.xfrc_applied[body, :3] = force
    sim.data.xfrc_applied[body, 3:] = np.cross(nose, force)
    _stand(sim, 1.0)
    sim.data.xfrc_applied[body] = 0.0
    _stand(sim, 1.0)
    change = math.degrees(sim.state.attitude[1] - pitch0)
    print(f"{terrain}: pitch change after the load has gone {change:.3f} deg")
    if plastic:
        assert change > 0.3
        prints = sim.footprints()
        assert len(prints["foot"]) == 6 and np.all(np.isnan(prints["time"]))  # six open footprints
    else:
        assert abs(change) < 0.02
        assert len(sim.footprints()["foot"]) == 0


@pytest.mark.parametrize("load", [2e3, 4e3])
def test_sphere_foot_on_a_foam_stack_matches_the_law(load):
    """A five-plate EPE stack (0.1 m): the sphere's static sinkage matches the foam's loading law
    integrated over the cap (scipy quadrature, root find) within 5 %."""
    foam, t = FOAMS["epe"], 0.1
    from hexocp.sim.soil import foam_stress

    box = GroundPieces(np.array([[BOX, -1, -1, 0.0, 1, 1, t, 0, t]], dtype=float), (foam,))

    def force(d):
        def p(rho):
            z = d - (R - math.sqrt(R * R - rho * rho))
            return float(foam_stress(z / t, foam)) * 2 * math.pi * rho if z > 0 else 0.0

        return quad(p, 0.0, math.sqrt(d * (2 * R - d)), limit=200)[0]

    oracle = brentq(lambda d: force(d) - load, 1e-5, 0.9 * t)
    # the foot starts just touching the top of the stack
    s, s_before, fn = _foot_on_soil(None, load, 0.0005, pieces=box, z0=t)
    print(f"foam {load / 1e3:.0f} kN: sinkage {1e3 * s:.2f} mm, law {1e3 * oracle:.2f} mm")
    assert s == pytest.approx(oracle, rel=0.05)
    assert fn == pytest.approx(load, rel=0.01)


def test_robot_on_foam_sensors_read_the_law(robot):
    """soft: standing on the two-plate base, the sensors' forces are the law's (no MuJoCo contact
    on the foam) and carry the weight; the foam gives way by 30-40 mm of its 40 mm under the
    0.1 m sphere (densified: the foot pressure far exceeds the foam's plateau)."""
    sim = Simulation(robot, terrain="soft", seed=0)
    _stand(sim, 1.0)
    f = sim.state.foot_forces
    weight = sim.hexapod.total_mass * G
    assert f[:, 2].sum() == pytest.approx(weight, rel=0.01)
    np.testing.assert_allclose(f, sim.ground.force + sim._contact_force_view, atol=1e-9)
    assert np.all((sim.ground.sinkage > 0.030) & (sim.ground.sinkage < 0.040))
