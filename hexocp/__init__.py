"""hexocp: balance attitude trajectory optimisation for legged robots.

An implementation of Chen et al., "Attitude Trajectory Optimization to Ensure Balance Hexapod
Locomotion", with the corrections of ERRATA.md, written once in CasADi and generated as C.
"""

from .exceptions import (
    CodegenError,
    DomainEmptyError,
    HexocpError,
    InvalidInputError,
    JointLimitError,
    KinematicsError,
    OptionalDependencyError,
    RobotDescriptionError,
    SupportSetError,
    TimeDomainError,
    UnreachableError,
)
from .kinematics import IKStatus, fk_function, ik_function
from .robot import Leg, Robot, default_urdf_path, load_robot
from .rotations import euler_zyx, rotation_matrix

__version__ = "0.1.0"

__all__ = [
    "CodegenError",
    "DomainEmptyError",
    "HexocpError",
    "IKStatus",
    "InvalidInputError",
    "JointLimitError",
    "KinematicsError",
    "Leg",
    "OptionalDependencyError",
    "Robot",
    "RobotDescriptionError",
    "SupportSetError",
    "TimeDomainError",
    "UnreachableError",
    "__version__",
    "default_urdf_path",
    "euler_zyx",
    "fk_function",
    "ik_function",
    "load_robot",
    "rotation_matrix",
]
