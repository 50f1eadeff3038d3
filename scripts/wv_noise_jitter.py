"""Why WV is rate limited: the sensor noise, through the virtual model's gains, moves the support
feet's targets faster than the vertical drives may move.

Two measurements, printed side by side::

    .venv/bin/python scripts/wv_noise_jitter.py [--seed 1000] [--duration 6]

1. **Open loop.** The virtual model (:func:`hexocp.control.virtual_model.virtual_model_function`)
   with the default gains (:meth:`VirtualModelSpec.from_inertia`), at the nominal pose on the
   tripod of legs 1, 3, 5, fed 4,000 draws of the simulation's IMU noise alone
   (:class:`hexocp.sim.config.NoiseSpec`: attitude and gyro; the targets and the true attitude
   zero). Printed: the change of each support foot's vertical correction from one draw to the
   next (one tick at 1 kHz), and of its vertical drive ``J[1]`` through the inverse kinematics,
   against the drive's velocity limit from the URDF.
2. **Closed loop.** WV on ``soft`` with and without sensor noise (the C tick): the ticks whose
   status has ``RATE_LIMITED``.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from hexocp.control.controller import TickStatus
from hexocp.control.virtual_model import VirtualModelSpec, virtual_model_function
from hexocp.model.robot import load_robot
from hexocp.sim.closed_loop import RunSpec, run
from hexocp.sim.config import NoiseSpec

TICK = 1e-3  # [s]
DRAWS = 4000
TRIPOD = np.array([1, 0, 1, 0, 1, 0], dtype=float)


def open_loop(robot, seed: int) -> None:
    spec, noise = VirtualModelSpec.from_inertia(robot), NoiseSpec()
    f = virtual_model_function()
    P0 = np.asarray(robot.fk(robot.J_nominal))
    J0 = np.asarray(robot.ik(P0))
    rng = np.random.default_rng(seed)
    dz, dJ = [], []
    for _ in range(DRAWS):
        a, g = rng.normal(0, noise.attitude, 2), rng.normal(0, noise.gyro, 2)
        measured = np.array([a[0], a[1], 0.0, g[0], g[1], 0.0])
        out = f(measured, np.zeros(6), P0.reshape(-1), TRIPOD, np.zeros(3), spec.params())
        z = np.asarray(out[2]).reshape(6, 3)[:, 2]
        P = P0.copy()
        P[:, 2] += z
        dz.append(z)
        dJ.append(np.asarray(robot.ik(P))[:, 1] - J0[:, 1])
    speed_z, speed_J = np.diff(dz, axis=0) / TICK, np.diff(dJ, axis=0) / TICK
    limit = float(robot.Jdot_max[:, 1].min())
    legs = np.flatnonzero(TRIPOD)
    print(f"gains: k_pitch {spec.k_pitch:.3e} N m/rad, d_pitch {spec.d_pitch:.3e} N m s/rad, k_roll "
          f"{spec.k_roll:.3e}, d_roll {spec.d_roll:.3e}; noise: attitude {math.degrees(noise.attitude):.3f} deg, "
          f"gyro {math.degrees(noise.gyro):.3f} deg/s")  # fmt: skip
    print(f"pitch moment std from the attitude noise {spec.k_pitch * noise.attitude:.0f} N m, "
          f"from the gyro noise {spec.d_pitch * noise.gyro:.0f} N m")  # fmt: skip
    for i in legs:
        print(f"leg {i + 1}: foot z speed std {speed_z[:, i].std():.3f} m/s, J[1] speed std "
              f"{speed_J[:, i].std():.3f} m/s, above the J[1] limit {limit:.3f} m/s on "
              f"{np.mean(np.abs(speed_J[:, i]) > limit):.0%} of ticks")  # fmt: skip


def closed_loop(robot, seed: int, duration: float) -> None:
    for noise in (True, False):
        result = run(RunSpec("WV", "soft", "table2", duration, seed=seed, noise=noise, variant="paper"), robot=robot)
        counts = result.metrics["controller_status_counts"]
        limited = sum(n for bits, n in counts.items() if int(bits) & int(TickStatus.RATE_LIMITED))
        print(f"WV (paper), soft, seed {seed}, {duration:g} s, noise {'on ' if noise else 'off'}: "
              f"{limited} of {round(duration / TICK)} ticks RATE_LIMITED")  # fmt: skip


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--duration", type=float, default=6.0)
    args = parser.parse_args(argv)
    robot = load_robot()
    open_loop(robot, args.seed)
    closed_loop(robot, args.seed, args.duration)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
