"""``hexocp demo``: the Quick start's main job.

It prints the model read from the URDF, then a forward/inverse kinematics example.
"""

from __future__ import annotations

import numpy as np


def add_arguments(parser) -> None:
    parser.add_argument("--urdf", default=None, help="URDF file (default: the packaged hexapod.urdf)")


def run(args) -> int:
    from ..robot import load_robot
    from .info import format_table

    robot = load_robot(args.urdf)
    print("== hexocp info ==")
    print(format_table(robot.summary()))
    print("\n== FK / IK example (Eq. 1 and corrected Eq. 2) ==")
    J = robot.J_nominal.copy()
    J[0] = [0.05, 0.20, np.radians(10.0)]
    P = robot.fk(J)
    J_back = robot.ik(P)
    with np.printoptions(precision=4, suppress=True):
        print("J (leg 1) =", J[0], " [Jx m, Jz m, Jθ rad]")
        print("P (leg 1) =", P[0], " [m in C]")
        print(f"max |ik(fk(J)) - J| = {np.max(np.abs(J_back - J)):.2e}")
    return 0
