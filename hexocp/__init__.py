"""hexocp: balance attitude trajectory optimisation for legged robots.

An implementation of Chen et al., "Attitude Trajectory Optimization to Ensure Balance Hexapod
Locomotion", with the corrections of ERRATA.md, written once in CasADi and generated as C.

Stage 1 (body attitude): :mod:`hexocp.attitude` (Eqs. 4-8, 18, 19), :mod:`hexocp.domain`
(Eqs. 9-17 as ERRATA.md defines them), :mod:`hexocp.tr_bound`, :mod:`hexocp.domain_tables`.
Stage 2 (legs): :mod:`hexocp.terrain` (Eqs. 20-21), :mod:`hexocp.swing` (Eqs. 22-38),
:mod:`hexocp.support` (Eqs. 39-42), :mod:`hexocp.gait`. The tick: :mod:`hexocp.controller`.
WF / WV: :mod:`hexocp.force`, :mod:`hexocp.impedance`, :mod:`hexocp.virtual_model`,
:mod:`hexocp.schemes`. Stage 1 as an optimal-control problem: :mod:`hexocp.attitude_ocp`.
Embedded C: :mod:`hexocp.codegen`; simulation: :mod:`hexocp.sim` (needs ``hexocp[sim]``).
"""

from .attitude import TrStatus, attitude_coeffs, attitude_eval, check_tr, clamp_tau_dir
from .attitude_ocp import (
    AttitudeOCPSpec,
    OCPSolution,
    OCPStatus,
    online_solver_function,
    paper_plan,
    solve_offline,
    solve_online,
)
from .controller import (
    ATTITUDE_MODES,
    ATTITUDE_OCP_SPEC,
    ERROR_BITS,
    MEMORY,
    Controller,
    TickStatus,
    step_function,
    step_functions,
)
from .domain import (
    DomainResult,
    DomainStatus,
    SafeTargetResult,
    adjustable_domain,
    domain_function,
    safe_target,
    safe_target_function,
)
from .domain_tables import DomainGrid, domain_table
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
from .force import ForceQP, ForceQPSpec, ForceSolution, ForceStatus
from .gait import GaitSpec, gait_function, gait_state
from .impedance import ContactSearchSpec, ImpedanceSpec, impedance_step
from .kinematics import IKStatus, fk_function, ik_function
from .layout import PARAMETERS, SENSORS
from .presets import WalkingParameters, load_preset, preset_names
from .robot import Leg, Robot, default_urdf_path, load_robot
from .rotations import euler_zyx, rotation_matrix
from .schemes import SCHEMES, CorrectedController, SchemeSpec, make_controller
from .support import support_anchor, support_feet
from .swing import SwingPlan, plan_swing, swing_eval_function, swing_plan_function
from .terrain import SlopeStatus, fit_plane, slope_angles, slope_function
from .tr_bound import TrBound, tr_lower_bound
from .virtual_model import VirtualModelSpec, virtual_model

__version__ = "0.1.0"

__all__ = [
    "ATTITUDE_MODES",
    "ATTITUDE_OCP_SPEC",
    "AttitudeOCPSpec",
    "OCPSolution",
    "OCPStatus",
    "online_solver_function",
    "paper_plan",
    "solve_offline",
    "solve_online",
    "SCHEMES",
    "CorrectedController",
    "SchemeSpec",
    "make_controller",
    "CodegenError",
    "Controller",
    "DomainEmptyError",
    "DomainGrid",
    "DomainResult",
    "DomainStatus",
    "ERROR_BITS",
    "ForceQP",
    "ForceQPSpec",
    "ForceSolution",
    "ForceStatus",
    "GaitSpec",
    "HexocpError",
    "IKStatus",
    "ContactSearchSpec",
    "ImpedanceSpec",
    "InvalidInputError",
    "JointLimitError",
    "KinematicsError",
    "Leg",
    "MEMORY",
    "OptionalDependencyError",
    "PARAMETERS",
    "Robot",
    "RobotDescriptionError",
    "SENSORS",
    "SafeTargetResult",
    "SlopeStatus",
    "SupportSetError",
    "SwingPlan",
    "TickStatus",
    "TimeDomainError",
    "TrBound",
    "TrStatus",
    "UnreachableError",
    "VirtualModelSpec",
    "WalkingParameters",
    "__version__",
    "adjustable_domain",
    "attitude_coeffs",
    "attitude_eval",
    "check_tr",
    "clamp_tau_dir",
    "default_urdf_path",
    "domain_function",
    "domain_table",
    "euler_zyx",
    "fit_plane",
    "fk_function",
    "gait_function",
    "gait_state",
    "ik_function",
    "impedance_step",
    "load_preset",
    "load_robot",
    "plan_swing",
    "preset_names",
    "rotation_matrix",
    "safe_target",
    "safe_target_function",
    "slope_angles",
    "slope_function",
    "step_function",
    "step_functions",
    "support_anchor",
    "support_feet",
    "swing_eval_function",
    "swing_plan_function",
    "tr_lower_bound",
    "virtual_model",
]
