"""The MuJoCo model of the hexapod, built from the project's URDF through ``mujoco.MjSpec``.

There is no second, hand-written robot model: :func:`build_spec` parses
``robot_description/hexapod.urdf`` with MuJoCo's URDF importer (links, joints, limits,
inertias, the collision box of the body and the collision spheres of the feet), then adds:

* a free joint ``base`` on the root link (the body C);
* per URDF joint, a position actuator (the electric cylinder's position loop), with gains,
  armature and damping from :class:`~hexocp.sim.config.SimConfig` and the force range of the
  URDF effort limit; the actuators are ordered like the controller's ``J``: leg-major
  ``[Jx, Jz, Jtheta]``, each acting on the URDF (foot-space) coordinate ``q = K J``;
* an ``imu`` site at the body origin with ``framequat``, ``gyro`` and ``accelerometer`` sensors;
* per foot a site at the sphere centre and a ``contact`` sensor: the net force that the world
  (every terrain geom belongs to the world body) exerts on the foot body, in the world frame;
* the terrain's geoms (:mod:`hexocp.sim.terrain`) and the solver options.

Compiler options: MuJoCo's URDF importer discards the ``<visual>`` geoms at parse time
(``discardvisual``). With ``SimConfig.visual_geometry`` (the default),
:func:`hexocp.sim.appearance.add_robot_visuals` adds them back, in a geom group of their own,
without collisions and without mass, and ``discardvisual`` is then switched off for the compiler,
which would drop them again; the terrain gets its colours, a sky and a light. The physics is the
same, bit for bit, with or without them. The importer's ``fusestatic`` would merge each ``foot_i``
link (attached by the fixed ``foot_i_hinge``) into its shank; it is switched off so that the foot
frames stay bodies of their own, the targets of the foot sites and contact sensors. Collisions:
the robot's geoms have ``contype`` 1 and ``conaffinity`` 0, the terrain's the reverse, so that the
robot collides with the ground only (feet, and the body box as a fall indicator) and never with
itself. The deformable ground's geoms (soil, foam) have ``conaffinity`` 2 and the body box
``contype`` 3: the body box meets them, the feet do not; the force on the feet there is the soil or
foam law's (:mod:`hexocp.sim.ground`, applied by the simulator).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import RobotDescriptionError
from ..model.robot import N_LEGS, Robot, load_robot
from . import appearance
from ._mujoco import require_mujoco
from .config import SimConfig
from .terrain import Terrain, make_terrain

#: Name of the free joint added on the body.
BASE_JOINT = "base"
#: Name of the IMU site (at the body origin, axes of C).
IMU_SITE = "imu"
#: ``solref`` / ``solimp`` of the joint limits (the cylinders' end stops, stiff): a Jz target 10 mm
#: of stroke beyond its limit holds the joint 0.13 mm of stroke past it (MuJoCo's default limit
#: softness, 0.02 s, let it 5.8 mm past).
END_STOP_SOLREF = (0.004, 1.0)
END_STOP_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)


def foot_body_name(i: int) -> str:
    """MuJoCo body of foot ``i`` (1-based), the URDF link ``foot_i``."""
    return f"foot_{i}"


def _joint_order(robot: Robot) -> list[str]:
    """URDF joint names in the controller's order: leg-major ``[x, z, swing]`` (J = [Jx, Jz, Jtheta])."""
    names = []
    for leg in robot.legs:
        swing, jx, jz = leg.joints
        names += [jx, jz, swing]
    return names


def build_spec(robot: Robot, terrain: Terrain, config: SimConfig):
    """The ``mujoco.MjSpec`` of robot, actuators, sensors and terrain (module docstring).

    Raises:
        RobotDescriptionError: the URDF lacks a joint or foot link that the robot names.
    """
    mujoco = require_mujoco()
    spec = mujoco.MjSpec.from_file(str(robot.urdf_path))
    spec.compiler.fusestatic = False
    spec.modelname = f"{robot.name}_{terrain.name.replace(':', '_')}"

    opt = spec.option
    opt.timestep = config.timestep
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.iterations = config.solver_iterations
    opt.tolerance = config.solver_tolerance
    opt.impratio = config.impratio
    opt.noslip_iterations = config.noslip_iterations

    root = spec.worldbody.first_body()
    if root is None:
        raise RobotDescriptionError(f"URDF {str(robot.urdf_path)!r} has no root link")
    root.add_freejoint(name=BASE_JOINT)
    root.add_site(name=IMU_SITE, pos=[0.0, 0.0, 0.0], quat=[1.0, 0.0, 0.0, 0.0])

    for geom in spec.geoms:  # the URDF's collision geoms: the body box and the foot spheres
        geom.contype = 1
        geom.conaffinity = 0
        geom.condim = 3
    for geom in root.geoms:  # the body box also meets the deformable ground (conaffinity 2), the feet do not
        geom.contype = 3

    joints = {j.name: j for j in spec.joints}
    prismatic = mujoco.mjtJoint.mjJNT_SLIDE
    for name in _joint_order(robot):
        if name not in joints:
            raise RobotDescriptionError(f"MuJoCo's import of {str(robot.urdf_path)!r} has no joint {name!r}")
        joint = joints[name]
        slide = joint.type == prismatic
        joint.armature = config.armature_prismatic if slide else config.armature_swing
        joint.damping = [config.damping_prismatic if slide else config.damping_swing, 0.0, 0.0]
        joint.solref_limit = list(END_STOP_SOLREF)  # the cylinders' end stops: stiff
        joint.solimp_limit = list(END_STOP_SOLIMP)
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(
            kp=config.kp_prismatic if slide else config.kp_swing,
            kv=config.kv_prismatic if slide else config.kv_swing,
        )
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = np.array(joint.actfrcrange, dtype=float)

    site = mujoco.mjtObj.mjOBJ_SITE
    spec.add_sensor(name="imu_quat", type=mujoco.mjtSensor.mjSENS_FRAMEQUAT, objtype=site, objname=IMU_SITE)
    spec.add_sensor(name="imu_gyro", type=mujoco.mjtSensor.mjSENS_GYRO, objtype=site, objname=IMU_SITE)
    spec.add_sensor(name="imu_accel", type=mujoco.mjtSensor.mjSENS_ACCELEROMETER, objtype=site, objname=IMU_SITE)
    bodies = {b.name: b for b in spec.bodies}
    force_bit = 1 << int(mujoco.mjtConDataField.mjCONDATA_FORCE)
    netforce = 3  # reduce="netforce": the sum over the contacts, in the world frame
    for i in range(1, N_LEGS + 1):
        foot = foot_body_name(i)
        if foot not in bodies:
            raise RobotDescriptionError(f"MuJoCo's import of {str(robot.urdf_path)!r} has no foot link {foot!r}")
        bodies[foot].add_site(name=f"{foot}_site")
        spec.add_sensor(
            name=f"{foot}_force",
            type=mujoco.mjtSensor.mjSENS_CONTACT,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            objname="world",
            reftype=mujoco.mjtObj.mjOBJ_BODY,
            refname=foot,
            intprm=[force_bit, netforce, 1],
        )

    terrain.add_to(spec)
    if config.visual_geometry:
        spec.compiler.discardvisual = False  # else the compiler drops geoms without collisions
        appearance.add_robot_visuals(spec, robot)
        appearance.paint_terrain(spec, terrain)
        appearance.add_scenery(spec)
    return spec


def _collides(model, g: int) -> bool:
    """Geom ``g`` takes part in collisions (the visual geoms do not)."""
    return bool(model.geom_contype[g] or model.geom_conaffinity[g])


@dataclass(frozen=True, eq=False)
class HexapodModel:
    """A compiled model and the indices that map it to the controller's vectors.

    Attributes:
        model: the ``mujoco.MjModel``.
        robot: the robot it was built from.
        terrain: its terrain.
        config: its settings.
        joint_names: URDF joints in the controller's order (leg-major ``[x, z, swing]``).
        qpos_index: ``qpos`` address of each of those joints (18,).
        dof_index: ``qvel`` address of each (18,).
        K: foot-space over actuator coordinate, ``q = K J`` (18,): ``[Kx, Kz, 1]`` per leg.
        J_min: lower actuator limits, flat (18,) [m, m, rad].
        J_max: upper actuator limits, flat (18,).
        Jdot_max: actuator velocity limits, flat (18,) [m/s, m/s, rad/s].
        body_id: MuJoCo id of the body C.
        body_geom_ids: collision geoms of the body (its box).
        foot_body_ids: ids of the six foot bodies.
        foot_radius: radius of each foot sphere (6,) [m], read from the URDF's collision geoms.
        sensor_slices: ``sensordata`` slices ``imu_quat``, ``imu_gyro``, ``imu_accel``,
            ``foot_force`` (18 values, leg-major, world frame).
    """

    model: object
    robot: Robot
    terrain: Terrain
    config: SimConfig
    joint_names: tuple[str, ...]
    qpos_index: np.ndarray
    dof_index: np.ndarray
    K: np.ndarray
    J_min: np.ndarray
    J_max: np.ndarray
    Jdot_max: np.ndarray
    body_id: int
    body_geom_ids: np.ndarray
    foot_body_ids: np.ndarray
    foot_radius: np.ndarray
    sensor_slices: dict

    @property
    def total_mass(self) -> float:
        """Mass of the robot (the subtree of the body) [kg]."""
        return float(self.model.body_subtreemass[self.body_id])

    @property
    def n_actuated(self) -> int:
        return len(self.joint_names)


def build_model(
    robot: Robot | None = None,
    terrain: str | Terrain = "flat",
    seed: int = 0,
    config: SimConfig | None = None,
) -> HexapodModel:
    """Build and compile the MuJoCo model.

    Args:
        robot: the robot (the packaged URDF when ``None``).
        terrain: terrain name (``"flat"``, ``"soft"``, ``"slope"``, ``"slope:DEG"``) or object.
        seed: seed of the terrain's random geometry.
        config: settings (defaults when ``None``).

    Raises:
        InvalidInputError: unknown terrain, slope out of range, bad settings.
        OptionalDependencyError: ``mujoco`` is not installed.
    """
    mujoco = require_mujoco()
    robot = robot if robot is not None else load_robot()
    config = config if config is not None else SimConfig()
    terrain = make_terrain(terrain, seed=seed)
    model = build_spec(robot, terrain, config).compile()

    names = tuple(_joint_order(robot))
    qpos_index = np.array([model.joint(n).qposadr[0] for n in names])
    dof_index = np.array([model.joint(n).dofadr[0] for n in names])
    for k, n in enumerate(names):
        if model.actuator(k).name != n:
            raise RobotDescriptionError(f"actuator {k} is {model.actuator(k).name!r}, expected {n!r}")
    K = np.stack([robot.Kx, robot.Kz, np.ones(N_LEGS)], axis=1).reshape(-1)
    body_id = int(model.jnt_bodyid[model.joint(BASE_JOINT).id])
    foot_ids = np.array([model.body(foot_body_name(i)).id for i in range(1, N_LEGS + 1)])
    radius = []
    for fid in foot_ids:
        spheres = [
            g
            for g in range(model.ngeom)
            if model.geom_bodyid[g] == fid
            and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE
            and _collides(model, g)
        ]
        if len(spheres) != 1:
            raise RobotDescriptionError(
                f"foot body {model.body(fid).name!r} needs one collision sphere, has {len(spheres)}"
            )
        radius.append(float(model.geom_size[spheres[0], 0]))

    def _slice(name):
        sid = model.sensor(name).id
        adr, dim = int(model.sensor_adr[sid]), int(model.sensor_dim[sid])
        return slice(adr, adr + dim)

    first, last = _slice(f"{foot_body_name(1)}_force"), _slice(f"{foot_body_name(N_LEGS)}_force")
    if last.stop - first.start != 3 * N_LEGS:
        raise RobotDescriptionError("foot force sensors are not contiguous")
    slices = {
        "imu_quat": _slice("imu_quat"),
        "imu_gyro": _slice("imu_gyro"),
        "imu_accel": _slice("imu_accel"),
        "foot_force": slice(first.start, last.stop),
    }
    for arr in (qpos_index, dof_index, K, foot_ids):
        arr.setflags(write=False)
    return HexapodModel(
        model=model,
        robot=robot,
        terrain=terrain,
        config=config,
        joint_names=names,
        qpos_index=qpos_index,
        dof_index=dof_index,
        K=K,
        J_min=np.asarray(robot.J_min, dtype=float).reshape(-1).copy(),
        J_max=np.asarray(robot.J_max, dtype=float).reshape(-1).copy(),
        Jdot_max=np.asarray(robot.Jdot_max, dtype=float).reshape(-1).copy(),
        body_id=body_id,
        body_geom_ids=np.array(
            [g for g in range(model.ngeom) if model.geom_bodyid[g] == body_id and _collides(model, g)]
        ),
        foot_body_ids=foot_ids,
        foot_radius=np.array(radius),
        sensor_slices=slices,
    )


__all__ = ["BASE_JOINT", "IMU_SITE", "HexapodModel", "build_model", "build_spec", "foot_body_name"]
