"""Settings of the simulation: physics, actuators (the cylinders' position loops), noise, fall detector.

The numbers and the reasoning behind them (2.5 t robot, 1 kHz control):

* **Time step.** 0.5 ms physics step, 2 substeps per 1 ms control tick. The stiffest mode,
  a lifted foot on its z joint (shank + foot + armature, about 35 kg, on 1e7 N/m), is at
  85 Hz: ``omega dt = 0.27``, well inside the stable range of MuJoCo's semi-implicit step.
* **Integrator** ``implicitfast``: the actuators' velocity gains and the joint damping are
  integrated implicitly, so large ``kv`` stays stable.
* **Solver**: Newton, 50 iterations, tolerance 1e-10, elliptic friction cones with
  ``impratio`` 10, and 3 iterations of the no-slip post-solver. MuJoCo's friction constraints
  are soft: without the no-slip pass a standing 2.5 t robot creeps down a 10 deg rigid slope at
  0.14 mm/s and down the 3.2 deg soil of ``"slope"`` (seed 0) at 2.3 mm/s (a tenth of that with
  ``impratio`` 100); with it, at 0.35 um/s and 6 um/s (0.3 mm a minute), for some 5 us per tick.
* **Position loop** (MuJoCo position actuators on the URDF joints, target ``q = K J``):
  ``kp`` = 1e7 N/m along the prismatic (foot-space) joints, so that a foot carrying a static
  4.1 kN (the robot's weight on six feet) gives way by 0.41 mm, 0.8 mm on a tripod: < 1 mm.
  This is 1.6e8 N/m at the cylinder (``K^2 kp``). ``kv`` = 5e4 N s/m damps the body's
  vertical bounce on its six legs (24 Hz) with a damping ratio of 0.36 (both measured after a
  push: each swing is 0.3 of the last), and adds a velocity lag of ``kv / kp`` = 5 ms to a
  moving target. The swing joint: ``kp`` = 2e6 N m/rad, a
  lateral foot stiffness of about 1.2e6 N/m at 1.3 m, ``kv`` = 2e4 N m s/rad.
* **Force limits** are the URDF effort limits (foot space, MuJoCo's ``actfrcrange`` and the
  actuator ``forcerange``): 40 kN along the prismatic joints (160 kN at the cylinder),
  60 kN m on the swing joint.
* **Armature** (the reflected inertia of the ball-screw drive train): 20 kg in foot space on the
  prismatic joints (320 kg at the cylinder: a 0.8e-3 kg m^2 rotor on a 10 mm/rev screw), 20 kg m^2
  on the swing joint; joint damping (screw and seal friction) 1e3 N s/m and 1e3 N m s/rad.
* **Cylinder speed**: with ``rate_limit`` the commanded target moves at most ``Jdot_max dt``
  per tick (the drives' velocity saturation; the URDF's velocity limits); every clipped tick is
  counted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from ..exceptions import InvalidInputError


def _check_positive(owner: str, name: str, value, allow_zero: bool = False) -> None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (value >= 0 if allow_zero else value > 0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise InvalidInputError(f"{owner}.{name}={value!r} must be a finite number {bound}")


@dataclass(frozen=True)
class NoiseSpec:
    """Standard deviations of the zero-mean Gaussian sensor noise (drawn from the simulation's seed).

    Attributes:
        attitude: IMU attitude angles [rad] (0.05 deg, an industrial MEMS AHRS).
        gyro: IMU angular velocity, per body axis [rad/s] (0.2 deg/s).
        joint_prismatic: cylinder stroke encoders Jx, Jz [m].
        joint_swing: swing angle encoder J_theta [rad].
        foot_force: each component of the 3-D foot force sensors [N].
    """

    attitude: float = math.radians(0.05)
    gyro: float = math.radians(0.2)
    joint_prismatic: float = 1e-5
    joint_swing: float = 1e-4
    foot_force: float = 30.0

    def __post_init__(self):
        for f in fields(self):
            _check_positive("NoiseSpec", f.name, getattr(self, f.name), allow_zero=True)


@dataclass(frozen=True)
class SimConfig:
    """Physics, actuator, sensor and fall-detector settings (module docstring: values and reasons).

    Attributes:
        timestep: physics step [s].
        substeps: physics steps per control tick (the tick is ``timestep * substeps``).
        kp_prismatic: position gain of the Jx, Jz loops, in foot space [N/m].
        kv_prismatic: velocity gain of the Jx, Jz loops, in foot space [N s/m].
        kp_swing: position gain of the J_theta loop [N m/rad].
        kv_swing: velocity gain of the J_theta loop [N m s/rad].
        armature_prismatic: reflected drive inertia of the prismatic joints, foot space [kg].
        armature_swing: reflected drive inertia of the swing joint [kg m^2].
        damping_prismatic: passive joint damping, foot space [N s/m].
        damping_swing: passive joint damping [N m s/rad].
        solver_iterations: constraint solver iterations [-].
        solver_tolerance: constraint solver tolerance [-].
        impratio: ratio of frictional to normal constraint impedance (elliptic cones) [-].
        noslip_iterations: iterations of MuJoCo's no-slip post-solver (0: off) [-].
        rate_limit: clip the commanded targets to the URDF velocity limits.
        atau_cutoff_hz: cut-off of the first-order low-pass filter on the finite difference
            of the ZYX rates that gives ``atau`` [Hz].
        noise: sensor noise used when the simulation runs with ``noise=True``.
        fall_tilt_deg: a |pitch| or |roll| above this is a fall [deg].
        fall_clearance: a body origin closer than this to the ground below it is a fall [m].
        settle_time: time simulated by ``reset()`` with the initial targets before the clock
            is set to 0, so that the robot starts at rest on its (soft) ground [s].
        visual_geometry: add the URDF's visual geometry, the terrain's colours, a sky and a light
            (:mod:`hexocp.sim.appearance`) for the video and the viewer; they take no part in
            the physics, which is the same, bit for bit, without them.
    """

    timestep: float = 0.0005
    substeps: int = 2
    kp_prismatic: float = 1.0e7
    kv_prismatic: float = 5.0e4
    kp_swing: float = 2.0e6
    kv_swing: float = 2.0e4
    armature_prismatic: float = 20.0
    armature_swing: float = 20.0
    damping_prismatic: float = 1.0e3
    damping_swing: float = 1.0e3
    solver_iterations: int = 50
    solver_tolerance: float = 1e-10
    impratio: float = 10.0
    noslip_iterations: int = 3
    rate_limit: bool = True
    atau_cutoff_hz: float = 20.0
    noise: NoiseSpec = field(default_factory=NoiseSpec)
    fall_tilt_deg: float = 20.0
    fall_clearance: float = 0.8
    settle_time: float = 1.0
    visual_geometry: bool = True

    def __post_init__(self):
        for name in (
            "timestep",
            "kp_prismatic",
            "kv_prismatic",
            "kp_swing",
            "kv_swing",
            "solver_tolerance",
            "impratio",
            "atau_cutoff_hz",
            "fall_tilt_deg",
            "fall_clearance",
        ):
            _check_positive("SimConfig", name, getattr(self, name))
        for name in ("armature_prismatic", "armature_swing", "damping_prismatic", "damping_swing", "settle_time"):
            _check_positive("SimConfig", name, getattr(self, name), allow_zero=True)
        if self.timestep > 0.001:
            raise InvalidInputError(f"SimConfig.timestep={self.timestep} s must be <= 0.001 s (1 ms)")
        for name, low in (("substeps", 1), ("solver_iterations", 1), ("noslip_iterations", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise InvalidInputError(f"SimConfig.{name}={value!r} must be an integer >= {low}")
        if not isinstance(self.visual_geometry, bool):
            raise InvalidInputError(f"SimConfig.visual_geometry={self.visual_geometry!r} must be True or False")
        if not isinstance(self.noise, NoiseSpec):
            raise InvalidInputError(f"SimConfig.noise must be a NoiseSpec, got {type(self.noise).__name__}")
        if self.fall_tilt_deg >= 90:
            raise InvalidInputError(f"SimConfig.fall_tilt_deg={self.fall_tilt_deg} must be < 90 deg")

    @property
    def control_dt(self) -> float:
        """Control tick ``timestep * substeps`` [s]."""
        return self.timestep * self.substeps


__all__ = ["NoiseSpec", "SimConfig"]
