"""The schemes that correct a base plan (hexocp.control.scheme_table): WF, WV, WFV and WFT.

* **WF** = WO + feed-forward foot-force distribution (a QP, :mod:`hexocp.control.force`) + foot
  impedance (:mod:`hexocp.control.impedance`), the authors' ref. [23];
* **WV** = WO + virtual model (ref. [29], :mod:`hexocp.control.virtual_model`);
* **WFV** = WF + WV;
* **WFT** = WT + the force distribution and the impedance on the internal part of the force error,
  plus a contact search, both folded into WT's plan at each cycle start.

:func:`make_controller` returns the plain :class:`~hexocp.control.controller.Controller` for the
base schemes and a :class:`CorrectedController` for these. A corrected tick is the base plan's
``plan`` (feet targets ``C_P`` in the body frame C), the measured geometry, the force QP (OSQP;
WF schemes), the corrections ``dC_P_F`` (impedance ``M x'' + D x' + K x = -e`` of the force error
``e = R^T f - F_meas`` per foot and axis of C; WFT: its internal part, the projection on the null
space of the support legs' force and moment balance, and the contact search) and ``dC_P_V``
(virtual model, vertical in C), then the plan's ``finish`` (IK, Eq. 2; limits; rate limits) twice:
on ``C_P`` for the base plan's memory (``memory.J_cmd``, uncorrected) and on ``C_P + dC_P`` for the
joints sent (``J_out`` of :data:`SCHEME_MEMORY`). Gains are run-time parameters
(:data:`hexocp.model.layout.GAIN_FIELDS`); the status adds :class:`SchemeStatus` to the tick's bits.

The design notes, the reasons for each rule and the measurements behind them are in
docs/schemes.md.

Units: SI ([m], [s], [rad], [N]); 18-vectors are leg-major; angles ``[yaw, pitch, roll]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntFlag
from functools import cached_property, lru_cache

import casadi as ca
import numpy as np

from ..exceptions import InvalidInputError
from ..model import kinematics
from ..model.layout import GAIN_FIELDS, PARAMETERS, SENSORS, Field, VectorLayout
from ..model.rotations import rot_zyx
from ..presets import parameter_vector, variant_of
from ..stage2 import gait, terrain
from ..stage2.gait import GaitSpec
from . import scheme_table
from .controller import (
    BASE_SCHEMES,
    ERROR_BITS,
    MEMORY,
    Controller,
    TickStatus,
    _sanitised_params,
    memory_check_function,
    step_functions,
)
from .corrections import CorrectionContext, correction
from .force import FORCE_QP_MEMORY, FORCE_QP_PARAMS, ForceQP, ForceQPSpec, ForceSolverSettings, ForceStatus
from .impedance import IMPEDANCE_STATE, ImpedanceSpec
from .virtual_model import VirtualModelSpec, axis_gains_expr, axis_inertia

N_LEGS = 6
N_FOOT = 3 * N_LEGS

#: The schemes that a run names (hexocp.control.scheme_table; ERRATA.md names the paper's six).
SCHEMES = scheme_table.SCHEMES


class SchemeStatus(IntFlag):
    """Status bits of the corrected schemes, above the :class:`~hexocp.control.controller.TickStatus` bits."""

    FORCE_QP_FALLBACK = 512  #: the force QP was not solved: zero force error this tick (error)
    FORCE_NONFINITE = 1024  #: a measured foot force was NaN/inf: that component's error set to 0 (error)
    PLANE_DEGENERATE = 2048  #: support plane not fitted: last good normal, no height term (informational)


#: Status bits that mean a corrected tick is not ok.
SCHEME_ERROR_BITS = int(ERROR_BITS | SchemeStatus.FORCE_QP_FALLBACK | SchemeStatus.FORCE_NONFINITE)

#: Extra memory of a :class:`CorrectedController`, next to the base scheme's MEMORY (154 values).
SCHEME_MEMORY = VectorLayout(
    "scheme_memory",
    (
        Field("J_out", N_FOOT, "m, m, rad", "last joints sent (corrected); MEMORY.J_cmd is the uncorrected one"),
        Field("impedance_correction", N_FOOT, "m", "impedance state x = dC_P_F, body frame C, leg-major"),
        Field("impedance_velocity", N_FOOT, "m/s", "impedance state x'"),
        Field("vm_correction", N_FOOT, "m", "last virtual-model correction dC_P_V, body frame C"),
        Field("forces_desired", N_FOOT, "N", "last desired foot forces of the QP, body frame C"),
        Field("normal", 3, "-", "last good support-plane normal, heading frame W"),
        Field("height", 1, "m", "last measured body height above the support plane"),
        Field("contact_search", N_LEGS, "m", "WFT: contact-search extension of each support foot, z of C (<= 0)"),
        Field("force_qp_forces", N_FOOT, "N", "force QP memory: last feasible forces, heading frame W"),
        Field("force_qp_duals", FORCE_QP_MEMORY.size - N_FOOT, "-", "force QP memory: OSQP duals"),
    ),
)
#: The memory of a corrected tick as one vector (the C ticks ``hexocp_<wf|wv|wfv|wft>_step``):
#: the base scheme's MEMORY, then SCHEME_MEMORY (412 values).
SCHEME_TICK_MEMORY = VectorLayout("scheme_tick_memory", MEMORY.fields + SCHEME_MEMORY.fields)
#: Inputs of ``ForceQP.step`` computed by the ``pre`` Function (43 values).
QP_IN = VectorLayout(
    "scheme_qp_in",
    (
        Field("feet", N_FOOT, "m", "measured feet in the heading frame W, relative to the body origin"),
        Field("support", N_LEGS, "-", "support mask (memory_planned.cycle_support)"),
        Field("normal", 3, "-", "support-plane normal in W (last good one if degenerate)"),
        Field("com", 3, "m", "CoM in W, relative to the body origin"),
        Field("params", FORCE_QP_PARAMS.size, "SI", "FORCE_QP_PARAMS, the held feet's wrench out of the demand"),
    ),
)
#: Measured geometry passed from ``pre`` to ``post`` (32 values).
GEOMETRY = VectorLayout(
    "scheme_geometry",
    (
        Field("feet_C", N_FOOT, "m", "measured feet in C, FK of sensors.J"),
        Field("R", 9, "-", "heading rotation R(0, pitch, roll), column-major"),
        Field("normal", 3, "-", "support-plane normal in W"),
        Field("height", 1, "m", "body origin above the support plane"),
        Field("plane_ok", 1, "-", "1 if the support plane was fitted"),
    ),
)
#: Result of ``ForceQP.step`` passed to ``post`` (73 values).
QP_OUT = VectorLayout(
    "scheme_qp_out",
    (
        Field("forces", N_FOOT, "N", "desired forces in W (fallback: the last feasible ones)"),
        Field("ok", 1, "-", "1 if the QP was solved"),
        Field("memory", FORCE_QP_MEMORY.size, "-", "FORCE_QP_MEMORY after the solve"),
    ),
)
_IMP = slice(SCHEME_MEMORY.slice("impedance_correction").start, SCHEME_MEMORY.slice("impedance_velocity").stop)
_QPM = slice(SCHEME_MEMORY.slice("force_qp_forces").start, SCHEME_MEMORY.slice("force_qp_duals").stop)
if _IMP.stop - _IMP.start != IMPEDANCE_STATE.size or _QPM.stop - _QPM.start != FORCE_QP_MEMORY.size:  # pragma: no cover
    raise RuntimeError("SCHEME_MEMORY does not match IMPEDANCE_STATE / FORCE_QP_MEMORY")


def _check_scheme(scheme) -> str:
    names = tuple(s.name for s in scheme_table.TABLE if s.base_name == s.name)  # the table at the call
    if not isinstance(scheme, str) or scheme not in names:
        raise InvalidInputError(f"scheme {scheme!r} is not one of {names}")
    return scheme


def _row_of(base: str, corrections: tuple[str, ...]):
    """The table's row of a base plan with these corrections (Stage 1 ``paper``), or None."""
    return next(
        (r for r in scheme_table.TABLE if r.plan == base and r.stage1 == "paper" and r.corrections == corrections), None
    )


@dataclass(frozen=True)
class SchemeSpec:
    """Which corrections a scheme uses (hexocp.control.scheme_table, hexocp.control.corrections).
    The gains are run-time parameters (``hexocp.model.layout.GAIN_FIELDS`` in the PARAMETERS
    vector; :func:`scheme_gains`).

    Attributes:
        base: the base plan, ``"WO"`` or ``"WT"``.
        force_correction: feed-forward force distribution + foot impedance (WF; refs. [16], [17]).
        virtual_model_correction: virtual model on attitude and height (WV; ref. [29]).
        solver: :class:`~hexocp.control.force.ForceSolverSettings` of OSQP (generated into the
            embedded workspace: not a run-time parameter).
        regulate_height: include the body-height spring of the virtual model.
        gait: the :class:`~hexocp.stage2.gait.GaitSpec` of the base plan.
        corrections: the corrections, in the order the tick applies them (names of
            :data:`hexocp.control.corrections.CORRECTIONS`); by default the row of the table that
            the two flags name (WT with the force correction is WFT: ``internal_force`` and
            ``contact_search``). Given, they set the two flags.
    """

    base: str = "WO"
    force_correction: bool = False
    virtual_model_correction: bool = False
    solver: ForceSolverSettings = field(default_factory=ForceSolverSettings)
    regulate_height: bool = True
    gait: GaitSpec = field(default_factory=GaitSpec)
    corrections: tuple[str, ...] | None = None

    def __post_init__(self):
        from .corrections import CORRECTIONS

        if self.base not in BASE_SCHEMES:
            raise InvalidInputError(f"base={self.base!r} is not one of {BASE_SCHEMES}")
        for name, cls in (("solver", ForceSolverSettings), ("gait", GaitSpec)):
            if not isinstance(getattr(self, name), cls):
                raise InvalidInputError(f"{name} must be a {cls.__name__}, got {type(getattr(self, name)).__name__}")
        for name in ("force_correction", "virtual_model_correction", "regulate_height"):
            object.__setattr__(self, name, bool(getattr(self, name)))
        if self.corrections is None:
            row = next(
                (r for r in scheme_table.TABLE if r.plan == self.base and r.stage1 == "paper"
                 and r.needs_qp == self.force_correction
                 and ("virtual_model" in r.corrections) == self.virtual_model_correction),
                None,
            )  # fmt: skip
            if row is None:
                raise InvalidInputError(
                    f"base={self.base!r} with force_correction={self.force_correction} and "
                    f"virtual_model_correction={self.virtual_model_correction} is none of the schemes {SCHEMES}"
                )
            object.__setattr__(self, "corrections", row.corrections)
        else:
            corrections = tuple(str(c) for c in self.corrections)
            unknown = [c for c in corrections if c not in CORRECTIONS]
            if unknown:
                raise InvalidInputError(f"corrections {unknown} are not of {tuple(CORRECTIONS)}")
            if _row_of(self.base, corrections) is None:
                raise InvalidInputError(f"base={self.base!r} with corrections {corrections} is no scheme of the table")
            object.__setattr__(self, "corrections", corrections)
            object.__setattr__(self, "force_correction", any(c in scheme_table.QP_CORRECTIONS for c in corrections))
            object.__setattr__(self, "virtual_model_correction", "virtual_model" in corrections)

    @classmethod
    def of(cls, scheme: str, **kwargs) -> SchemeSpec:
        """The spec of a scheme of the table, with optional options in ``kwargs``."""
        row = scheme_table.row(_check_scheme(scheme))
        return cls(base=row.plan, corrections=row.corrections, **kwargs)

    @property
    def name(self) -> str:
        """The scheme name (``"WFT"``, ...)."""
        return _row_of(self.base, self.corrections).name

    @property
    def wt_force_correction(self) -> bool:
        """True for WFT: the force correction is the internal-force impedance with the contact
        search, folded into the plan at each cycle start."""
        return any(correction(c).folds for c in self.corrections)

    @property
    def corrected(self) -> bool:
        """True when a correction is on (a :class:`CorrectedController`)."""
        return bool(self.corrections)


@dataclass(frozen=True)
class SchemeGains:
    """The gains of the corrected schemes in one PARAMETERS vector, as the building blocks' specs
    (the contact search of WFT is a rule: the parameters ``contact_force``, ...)."""

    impedance: ImpedanceSpec
    virtual_model: VirtualModelSpec
    force_qp: ForceQPSpec


def scheme_gains(robot, parameters) -> SchemeGains:
    """The gains (``hexocp.model.layout.GAIN_FIELDS``) of a PARAMETERS vector or WalkingParameters.

    Raises:
        InvalidInputError: a gain outside its range (the message names it); the tick would use
            the default gains and flag PARAM_INVALID instead.
    """
    p = PARAMETERS.unpack(parameter_vector(parameters))
    one = {k: float(v[0]) for k, v in p.items() if v.size == 1}
    return SchemeGains(
        impedance=ImpedanceSpec(p["imp_stiffness"], p["imp_damping"], p["imp_mass"], one["imp_max_correction"]),
        virtual_model=VirtualModelSpec.from_inertia(
            robot,
            p["vm_frequency"],
            p["vm_damping_ratio"],
            leg_stiffness=one["vm_leg_stiffness"],
            max_correction=one["vm_max_correction"],
            distribution_eps=one["vm_distribution_eps"],
        ),
        force_qp=ForceQPSpec(
            one["qp_mu"],
            one["qp_f_min"],
            one["qp_f_max"],
            one["qp_w_normal"],
            one["qp_w_tangential"],
            one["qp_regularisation"],
        ),
    )


def gains_ok_expr(par):
    """Symbolic 1 where the gains of ``par`` are inside the ranges :func:`scheme_gains` accepts."""
    g = {f.name: PARAMETERS.get(par, f.name) for f in GAIN_FIELDS}
    tests = []
    for k in range(3):
        K, D, M = g["imp_stiffness"][k], g["imp_damping"][k], g["imp_mass"][k]
        tests += [K >= 0, D >= 0, M >= 0, ca.logic_or(M > 0, D > 0)]
        tests += [g["vm_frequency"][k] > 0, g["vm_damping_ratio"][k] >= 0]
    tests += [g["imp_max_correction"] > 0, g["vm_leg_stiffness"] > 0, g["vm_max_correction"] > 0]
    tests += [g["vm_distribution_eps"] >= 0, g["qp_mu"] >= 0, g["qp_mu"] <= 2, g["qp_f_min"] >= 0]
    tests += [g["qp_f_max"] > 0, g["qp_f_min"] <= g["qp_f_max"], g["qp_w_normal"] > 0, g["qp_w_tangential"] > 0]
    tests += [g["qp_regularisation"] >= 0]
    out = tests[0]
    for t in tests[1:]:
        out = ca.logic_and(out, t)
    return out


# ---------------------------------------------------------------------------------------------
# The symbolic pieces of a corrected tick
# ---------------------------------------------------------------------------------------------


def _legs(flat):
    return ca.reshape(flat, 3, N_LEGS).T


def _flat(legs):
    return ca.vec(legs.T)


def _bit(flag, bit) -> ca.SX:
    return ca.if_else(flag, int(bit), 0)


def _has(status, bit):
    return ca.fmod(ca.floor(status / int(bit)), 2) > 0.5


def _any(x):
    out = x[0]
    for k in range(1, x.numel()):
        out = ca.logic_or(out, x[k])
    return out


def _replace(vector, layout: VectorLayout, name: str, value):
    """``vector`` with the field ``name`` replaced by ``value`` (SX or MX)."""
    sl = layout.slice(name)
    return ca.vertcat(vector[: sl.start], value, vector[sl.stop :])


def _select(c, a, b):
    """``a`` where ``c`` else ``b``: elementwise in SX; in MX a short-circuit copy of one of them."""
    if isinstance(a, ca.MX) or isinstance(b, ca.MX):
        return ca.if_else(c, a, b, True)
    return ca.if_else(c, a, b)


def measured_forces_expr(sens):
    """``(F_meas, fin, F_safe)``: the measured foot forces (``sensors.foot_force``, 18, the ground
    on the foot in C) [N], where each component is finite (``|F| < FINITE_BOUND``), and the forces
    with a non-finite component replaced by 0."""
    F_meas = SENSORS.get(sens, "foot_force")
    fin = ca.fabs(F_meas) < kinematics.FINITE_BOUND
    return F_meas, fin, ca.vertcat(*[ca.if_else(fin[k], F_meas[k], 0.0) for k in range(N_FOOT)])


def held_wrench_params_expr(qp_params, mp, sens, R, feet_W, com_W):
    """The force QP's parameters with the wrench that the held swing feet carry taken out of the
    demand: the QP distributes over the support legs only what the held feet do not bear.

    A swing foot that the early-touchdown hold holds on the ground (MEMORY ``held``; a hexocp rule,
    never in the ``paper`` variant) carries load, 2-2.6 kN on the natural slope (docs/results.md,
    "WF on slope"), which the QP does not see. With its measured force ``f_h = R F_meas,h`` (the
    ground on the foot, ``sensors.foot_force`` in C, rotated into W), the balance of the QP becomes
    ``sum_support f_i = m (a_des - g) - sum_h f_h`` and
    ``sum_support (p_i - c) x f_i = M_des - sum_h (p_h - c) x f_h``. It is passed through the
    parameters ``accel`` (``- sum_h f_h / m``) and ``moment``; the QP itself does not change. A
    non-finite measured component counts as zero.

    Args:
        qp_params: FORCE_QP_PARAMS (13); mp: the planned memory; sens: SENSORS;
        R: heading rotation (3x3); feet_W: measured feet in W (18) [m]; com_W: CoM in W (3) [m].
    """
    held = MEMORY.get(mp, "held")
    _, _, F_safe = measured_forces_expr(sens)
    force, moment = ca.DM.zeros(3), ca.DM.zeros(3)
    for i in range(N_LEGS):
        f_h = ca.if_else(held[i] > 0.5, 1, 0) * (R @ F_safe[3 * i : 3 * i + 3])
        force = force + f_h
        moment = moment + ca.cross(feet_W[3 * i : 3 * i + 3] - com_W, f_h)
    mass = FORCE_QP_PARAMS.get(qp_params, "mass")
    out = _replace(qp_params, FORCE_QP_PARAMS, "accel", FORCE_QP_PARAMS.get(qp_params, "accel") - force / mass)
    return _replace(out, FORCE_QP_PARAMS, "moment", FORCE_QP_PARAMS.get(qp_params, "moment") - moment)


class _CorrectedTick:
    """Builder of the CasADi Functions ``pre``, ``post`` and ``fused`` of one corrected scheme."""

    def __init__(self, robot, spec: SchemeSpec, fns, linked: bool = False, link=None):
        self.robot = robot
        self.spec = spec
        self.fns = fns
        self.linked = linked  # fns are the code generator's calls of other files (hexocp.embedded.linking)
        self._link = link or (lambda f: f)  # the pieces every corrected scheme shares pass through it
        self.axis_inertia = ca.DM(axis_inertia(robot))
        self.com = ca.DM(np.asarray(robot.com, dtype=float))
        self.J_nominal = ca.DM(robot.J_nominal.reshape(-1))

    # -- SX pieces ------------------------------------------------------------------------------
    def gains_expr(self, par):
        """The gains of the parameters (the defaults where a parameter is not finite or a gain is out
        of range, :func:`gains_ok_expr`), as the blocks' parameter vectors: ``{"impedance",
        "virtual_model", "force_qp"}`` and ``"bad"`` (1 for a gain out of range)."""
        par_s, _ = _sanitised_params(par)
        ok = gains_ok_expr(par_s)
        g = {
            f.name: ca.if_else(ok, PARAMETERS.get(par_s, f.name), ca.DM(np.full(f.size, f.default)))
            for f in GAIN_FIELDS
        }
        vm = axis_gains_expr(self.axis_inertia, g["vm_frequency"], g["vm_damping_ratio"])
        return {
            "impedance": ca.vertcat(g["imp_stiffness"], g["imp_damping"], g["imp_mass"], g["imp_max_correction"]),
            "virtual_model": ca.vertcat(vm, g["vm_leg_stiffness"], g["vm_max_correction"], g["vm_distribution_eps"]),
            "force_qp": ca.vertcat(
                self.robot.total_mass,
                *[g[f"qp_{n}"] for n in ("mu", "f_min", "f_max", "w_normal", "w_tangential", "regularisation")],
                ca.DM.zeros(6),  # no acceleration or moment demand
            ),
            "bad": ca.logic_not(ok),
        }

    def cycle_start_expr(self, mem, sens, par):
        """True when ``plan`` starts a new adjustment cycle at this tick, other than the first one.

        The condition of ``hexocp.control.controller`` (step 2): the cycle has run for T_r, or the support
        set changes at this tick, and the IMU and joint sensors are finite.
        """
        par_s, _ = _sanitised_params(par)
        dt = PARAMETERS.get(par_s, "dt")
        t_new = MEMORY.get(mem, "t") + dt
        g = gait.gait_expr(self.spec.gait, t_new, PARAMETERS.get(par_s, "T"), PARAMETERS.get(par_s, "lam"))
        changed = _any(ca.fabs(g["support"] - MEMORY.get(mem, "cycle_support")) > 0.5)
        elapsed = MEMORY.get(mem, "t_r") + dt > MEMORY.get(mem, "T_r") + 1e-9
        started = MEMORY.get(mem, "initialized") > 0.5
        sens_ok = kinematics.is_finite(ca.vertcat(*[SENSORS.get(sens, n) for n in ("tau", "vtau", "atau", "J")]))
        return ca.logic_and(ca.logic_and(started, sens_ok), ca.logic_or(changed, elapsed))

    def fold_expr(self, mem, sens, par):
        """WFT: True when this tick folds the corrections into the plan (a cycle start, with the
        parameter ``wft_fold`` on)."""
        par_s, _ = _sanitised_params(par)
        return ca.logic_and(PARAMETERS.get(par_s, "wft_fold") > 0.5, self.cycle_start_expr(mem, sens, par))

    def substitute_expr(self, mem, extra, sens, par):
        """MEMORY for ``plan``: ``J_cmd`` from ``J_out`` for the legs that swing at this tick, and for
        every leg at a WFT cycle start (module docstring)."""
        par_s, _ = _sanitised_params(par)
        t_new = MEMORY.get(mem, "t") + PARAMETERS.get(par_s, "dt")
        g = gait.gait_expr(self.spec.gait, t_new, PARAMETERS.get(par_s, "T"), PARAMETERS.get(par_s, "lam"))
        J_cmd, J_out = MEMORY.get(mem, "J_cmd"), SCHEME_MEMORY.get(extra, "J_out")
        use_out = [g["support"][i] < 0.5 for i in range(N_LEGS)]
        if self.spec.wt_force_correction:
            start = self.fold_expr(mem, sens, par)
            use_out = [ca.logic_or(u, start) for u in use_out]
        rows = [ca.if_else(use_out[i], J_out[3 * i : 3 * i + 3], J_cmd[3 * i : 3 * i + 3]) for i in range(N_LEGS)]
        return _replace(mem, MEMORY, "J_cmd", ca.vertcat(*rows))

    def substitute_joints_expr(self, mem, extra, sens, par):
        """The ``J_cmd`` of :meth:`substitute_expr` (18 values)."""
        return MEMORY.get(self.substitute_expr(mem, extra, sens, par), "J_cmd")

    def geometry_expr(self, mp, extra, sens):
        """Measured feet in C and W, heading rotation, support, plane normal, CoM in W, height."""
        J = SENSORS.get(sens, "J")
        J = ca.if_else(kinematics.is_finite(J), J, self.J_nominal)
        tau = SENSORS.get(sens, "tau")
        tau = ca.if_else(kinematics.is_finite(tau), tau, ca.DM.zeros(3))
        feet_C = kinematics.fk_expr(self.robot, _legs(J))
        R = rot_zyx(0.0, tau[1], tau[2])
        feet_W = (R @ feet_C.T).T
        sup = MEMORY.get(mp, "cycle_support")
        n, centroid, status, _, _ = terrain.plane_expr(feet_W, sup)
        plane_ok = status == 0
        last = SCHEME_MEMORY.get(extra, "normal")
        last = ca.if_else(last[2] > 0.1, last, ca.DM([0.0, 0.0, 1.0]))
        normal = ca.if_else(plane_ok, n, last)
        height = ca.if_else(plane_ok, -ca.dot(n, centroid), 0.0)
        return _flat(feet_C), ca.vec(R), _flat(feet_W), sup, normal, R @ self.com, height, plane_ok

    def internal_part_expr(self, err, feet_C, s18):
        """The internal part of a force error (18, C): its projection on the null space of the support
        legs' force and moment balance ``A = [[I ...], [(p_i - c)x ...]]`` (about the CoM ``c``).

        ``err - A^T (A A^T + eps I)^-1 A err``, with ``eps = 1e-6`` (in N^2, m^2 N^2: nothing next to
        ``A A^T`` for three feet or more, and a zero projection without support legs). Swing legs
        (``s18 = 0``) have zero columns and get zero.
        """
        blocks = []
        for i in range(N_LEGS):
            r = feet_C[3 * i : 3 * i + 3] - self.com
            cross = ca.vertcat(ca.horzcat(0, -r[2], r[1]), ca.horzcat(r[2], 0, -r[0]), ca.horzcat(-r[1], r[0], 0))
            blocks.append(s18[3 * i] * ca.vertcat(ca.SX.eye(3), cross))
        A = ca.horzcat(*blocks)
        w = ca.solve(A @ A.T + 1e-6 * ca.SX.eye(6), A @ err)
        return s18 * (err - A.T @ w)

    @cached_property
    def _internal_part(self) -> ca.Function:
        """:meth:`internal_part_expr` as a Function called, never inlined (the generated C holds it once)."""
        err, feet_C, s18 = (ca.SX.sym(n, N_FOOT) for n in ("err", "feet_C", "s18"))
        return ca.Function(
            "internal_part",
            [err, feet_C, s18],
            [self.internal_part_expr(err, feet_C, s18)],
            ["err", "feet_C", "s18"],
            ["internal"],
            {"never_inline": True},
        )

    def corrections_expr(
        self, mp, sens, par, extra, feet_C, R_flat, height, plane_ok, forces_W, qp_ok, cycle_start, plan_status
    ):
        """``(dC_P_F, dC_P_V, impedance state', contact search', F_des in C, status bits)``: the
        scheme's corrections (:mod:`hexocp.control.corrections`) applied in the table's order.

        The gains come from ``par`` (:meth:`gains_expr`); a gain out of range raises PARAM_INVALID
        (unless ``plan_status`` has it already).
        """
        par_s, _ = _sanitised_params(par)
        gains = self.gains_expr(par)
        dt = PARAMETERS.get(par_s, "dt")
        sup = MEMORY.get(mp, "cycle_support")
        s18 = ca.vertcat(*[ca.if_else(sup[i] > 0.5, 1, 0) for i in range(N_LEGS) for _ in range(3)])
        R = ca.reshape(R_flat, 3, 3)
        F_des = ca.vertcat(*[R.T @ forces_W[3 * i : 3 * i + 3] for i in range(N_LEGS)])
        F_meas, fin, F_safe = measured_forces_expr(sens)
        ctx = CorrectionContext(
            mp=mp, sens=sens, par=par_s, extra=extra, gains=gains, dt=dt, sup=sup, s18=s18, feet_C=feet_C,
            height=height, plane_ok=plane_ok, F_des=F_des, F_meas=F_meas, fin=fin, F_safe=F_safe, qp_ok=qp_ok,
            cycle_start=cycle_start, tick=self, com=self.com, regulate_height=self.spec.regulate_height,
            impedance=extra[_IMP], contact_search=SCHEME_MEMORY.get(extra, "contact_search"),
            dC_F=ca.DM.zeros(N_FOOT), dC_V=ca.DM.zeros(N_FOOT), state=ca.DM.zeros(IMPEDANCE_STATE.size),
            search=ca.DM.zeros(N_LEGS),
        )  # fmt: skip
        corrections = [correction(c) for c in self.spec.corrections]
        for c in corrections:
            c.apply(ctx)
        bits = _bit(
            ca.logic_and(gains["bad"], ca.logic_not(_has(plan_status, TickStatus.PARAM_INVALID))),
            TickStatus.PARAM_INVALID,
        )
        for c in corrections:
            for name, raised in c.bits(ctx):
                bits = bits + _bit(raised, SchemeStatus[name])
        if any(c.uses_plane(ctx) for c in corrections):
            bits = bits + _bit(ca.logic_not(plane_ok), SchemeStatus.PLANE_DEGENERATE)
        return ctx.dC_F, ctx.dC_V, ctx.state, ctx.search, F_des, bits

    def merge_expr(
        self,
        mem,
        extra,
        sens,
        mem_b,
        st_b,
        J_c,
        st_c,
        state_new,
        search,
        dC_V,
        F_des,
        normal,
        height,
        plane_ok,
        qp_mem_new,
        bits,
    ):
        """Memory, extra memory, joints and status of the tick; a held tick freezes everything."""
        hold, J, status = self.merge_flags_expr(mem, extra, sens, st_b, J_c, st_c, bits)
        return self.merge_assemble(
            mem, extra, mem_b, hold, J, state_new, search, dC_V, F_des, normal, height, plane_ok, qp_mem_new
        ) + (J, status)

    def merge_flags_expr(self, mem, extra, sens, st_b, J_c, st_c, bits):
        """``(hold, J, status)`` of the tick: it holds when either finish call held (IK failed or a
        non-finite sensor); the joints sent are then the last ones."""

        def held(st):
            return ca.logic_or(_has(st, TickStatus.IK_FAILED), _has(st, TickStatus.SENSOR_NONFINITE))

        held_b, held_c = held(st_b), held(st_c)
        hold = ca.logic_or(held_b, held_c)
        first = MEMORY.get(mem, "initialized") < 0.5
        J_prev = ca.if_else(first, SENSORS.get(sens, "J"), SCHEME_MEMORY.get(extra, "J_out"))
        J_prev = ca.if_else(kinematics.is_finite(J_prev), J_prev, self.J_nominal)
        J = ca.if_else(ca.logic_and(hold, ca.logic_not(held_c)), J_prev, J_c)
        status = st_c + _bit(ca.logic_and(held_b, ca.logic_not(held_c)), TickStatus.IK_FAILED) + bits
        return hold, J, status

    @staticmethod
    def merge_assemble(mem, extra, mem_b, hold, J, state_new, search, dC_V, F_des, normal, height, plane_ok, qp_mem):
        """``(memory', extra')``: the base plan's memory and the new extra memory, or on a hold the
        previous ones (with the joints sent). SX or MX; in MX the selections are copies."""
        mem_out = _select(hold, mem, mem_b)
        values = {
            "J_out": J,
            "impedance_correction": state_new[:N_FOOT],
            "impedance_velocity": state_new[N_FOOT:],
            "vm_correction": dC_V,
            "forces_desired": F_des,
            "normal": normal,
            "height": ca.if_else(plane_ok, height, SCHEME_MEMORY.get(extra, "height")),
            "contact_search": search,
        }
        new = ca.vertcat(*[values[f.name] for f in SCHEME_MEMORY.fields[: len(values)]], qp_mem)
        held_extra = _replace(extra, SCHEME_MEMORY, "J_out", J)
        return mem_out, _select(hold, held_extra, new)

    # -- Functions ------------------------------------------------------------------------------
    def _sx(self, name, expr, *sizes):
        args = [ca.SX.sym(f"a{k}", n) for k, n in enumerate(sizes)]
        outs = expr(*args)
        outs = list(outs) if isinstance(outs, tuple) else [outs]
        return ca.Function(name, args, [ca.densify(o) for o in outs])

    def _geometry_packed(self, mp, extra, sens, par):
        feet_C, R, feet_W, sup, normal, com_W, height, plane_ok = self.geometry_expr(mp, extra, sens)
        qp_params = self.gains_expr(par)["force_qp"]
        qp_params = held_wrench_params_expr(qp_params, mp, sens, ca.reshape(R, 3, 3), feet_W, com_W)
        return ca.vertcat(feet_W, sup, normal, com_W, qp_params), ca.vertcat(feet_C, R, normal, height, plane_ok)

    @cached_property
    def _pieces(self):
        M, E, S, P = MEMORY.size, SCHEME_MEMORY.size, SENSORS.size, PARAMETERS.size
        n = self.spec.name.lower()
        return {
            # scheme-independent names where the Function is (WFT's substitute folds at a cycle start)
            "subst": self._sx(
                f"{n if self.spec.wt_force_correction else 'scheme'}_substitute", self.substitute_expr, M, E, S, P
            ),
            "geom": self._sx("scheme_geometry", self._geometry_packed, M, E, S, P),
        }

    def _pre(self, mem, extra, sens, par):
        pc = self._pieces
        mp, C_P, st = self.fns.plan(self._link(pc["subst"])(mem, extra, sens, par), sens, par)
        qp_in, geo = self._link(pc["geom"])(mp, extra, sens, par)
        return [mp, C_P, st, qp_in, geo]

    def _post(self, mem, extra, sens, par, mp, C_P, st, geo, qp_out):
        g = {f.name: GEOMETRY.get(geo, f.name) for f in GEOMETRY.fields}
        forces, qp_ok, qp_mem = QP_OUT.get(qp_out, "forces"), QP_OUT.get(qp_out, "ok"), QP_OUT.get(qp_out, "memory")
        start = self.fold_expr(mem, sens, par) if self.spec.wt_force_correction else 0
        dC_F, dC_V, state_new, search, F_des, bits = self.corrections_expr(
            mp, sens, par, extra, g["feet_C"], g["R"], g["height"], g["plane_ok"], forces, qp_ok, start, st
        )
        mem_b, _, st_b = self.fns.finish(mp, C_P, st, self.substitute_expr(mem, extra, sens, par), sens, par)
        mem_c = _replace(mem, MEMORY, "J_cmd", SCHEME_MEMORY.get(extra, "J_out"))
        _, J_c, st_c = self.fns.finish(mp, C_P + dC_F + dC_V, st, mem_c, sens, par)
        return self.merge_expr(
            mem,
            extra,
            sens,
            mem_b,
            st_b,
            J_c,
            st_c,
            state_new,
            search,
            dC_V,
            F_des,
            g["normal"],
            g["height"],
            g["plane_ok"],
            qp_mem,
            bits,
        )

    @cached_property
    def pre(self) -> ca.Function:
        """``pre(memory, extra, sensors, parameters) -> memory_planned, C_P, status, qp_in, geometry``.

        The base plan and the measured geometry; ``qp_in`` is :data:`QP_IN` (the inputs of
        ``ForceQP.step``), ``geometry`` is :data:`GEOMETRY`.
        """
        args = [
            ca.MX.sym(n, L.size)
            for n, L in (("memory", MEMORY), ("extra", SCHEME_MEMORY), ("sensors", SENSORS), ("parameters", PARAMETERS))
        ]
        return ca.Function(
            f"{self.spec.name.lower()}_pre",
            args,
            self._pre(*args),
            ["memory", "extra", "sensors", "parameters"],
            ["memory_planned", "C_P", "status", "qp_in", "geometry"],
        )

    def _post_function(self, sym) -> ca.Function:
        sizes = (
            ("memory", MEMORY.size),
            ("extra", SCHEME_MEMORY.size),
            ("sensors", SENSORS.size),
            ("parameters", PARAMETERS.size),
            ("memory_planned", MEMORY.size),
            ("C_P", N_FOOT),
            ("plan_status", 1),
            ("geometry", GEOMETRY.size),
            ("qp_out", QP_OUT.size),
        )
        ins = [sym.sym(n, k) for n, k in sizes]
        outs = [ca.densify(o) for o in self._post(*ins)]
        return ca.Function(
            f"{self.spec.name.lower()}_post",
            ins,
            outs,
            [n for n, _ in sizes],
            ["memory_next", "extra_next", "J", "status"],
        )

    @cached_property
    def post(self) -> ca.Function:
        """``post(memory, extra, sensors, parameters, memory_planned, C_P, plan_status, geometry, qp_out)
        -> memory', extra', J, status``: the corrections, the two finish calls, and the merge.

        ``qp_out`` is :data:`QP_OUT`. Built in SX (the finish Function inlined: the fastest to
        evaluate in Python); for the code generator (``linked``) in MX, with the two finish calls
        made to the generated finish, and the corrections and the merge as SX Functions of their own
        (the same operations).
        """
        if self.linked:
            return self._post_linked()
        try:
            return self._post_function(ca.SX)
        except RuntimeError:  # pragma: no cover - a finish that cannot be evaluated in SX
            return self._post_function(ca.MX)

    def _corrections_packed(self, mem, extra, sens, par, mp, C_P, st, geo, qp_out):
        g = {f.name: GEOMETRY.get(geo, f.name) for f in GEOMETRY.fields}
        forces, qp_ok = QP_OUT.get(qp_out, "forces"), QP_OUT.get(qp_out, "ok")
        start = self.fold_expr(mem, sens, par) if self.spec.wt_force_correction else 0
        dC_F, dC_V, state_new, search, F_des, bits = self.corrections_expr(
            mp, sens, par, extra, g["feet_C"], g["R"], g["height"], g["plane_ok"], forces, qp_ok, start, st
        )
        J_subst = self.substitute_joints_expr(mem, extra, sens, par)
        return (
            C_P + dC_F + dC_V,
            J_subst,
            state_new,
            search,
            dC_V,
            F_des,
            g["normal"],
            g["height"],
            g["plane_ok"],
            bits,
        )

    def _post_linked(self) -> ca.Function:
        M, E, S, P, n = MEMORY.size, SCHEME_MEMORY.size, SENSORS.size, PARAMETERS.size, self.spec.name.lower()
        corrections = self._sx(
            f"{n}_corrections", self._corrections_packed, M, E, S, P, M, N_FOOT, 1, GEOMETRY.size, QP_OUT.size
        )
        flags = self._link(self._sx("scheme_merge_flags", self.merge_flags_expr, M, E, S, 1, N_FOOT, 1, 1))
        names = (
            "memory",
            "extra",
            "sensors",
            "parameters",
            "memory_planned",
            "C_P",
            "plan_status",
            "geometry",
            "qp_out",
        )
        sizes = (M, E, S, P, M, N_FOOT, 1, GEOMETRY.size, QP_OUT.size)
        ins = [ca.MX.sym(nm, k) for nm, k in zip(names, sizes, strict=True)]
        mem, extra, sens, par, mp, C_P, st, _, qp_out = ins
        C_corr, J_subst, state_new, search, dC_V, F_des, normal, height, plane_ok, bits = corrections(*ins)
        subst = _replace(mem, MEMORY, "J_cmd", J_subst)
        mem_c = _replace(mem, MEMORY, "J_cmd", SCHEME_MEMORY.get(extra, "J_out"))
        mem_b, _, st_b = self.fns.finish(mp, C_P, st, subst, sens, par)
        _, J_c, st_c = self.fns.finish(mp, C_corr, st, mem_c, sens, par)
        hold, J, status = flags(mem, extra, sens, st_b, J_c, st_c, bits)
        qp_mem = QP_OUT.get(qp_out, "memory")
        mem_out, extra_out = self.merge_assemble(
            mem, extra, mem_b, hold, J, state_new, search, dC_V, F_des, normal, height, plane_ok, qp_mem
        )
        return ca.Function(
            f"{n}_post", ins, [mem_out, extra_out, J, status], list(names), ["memory_next", "extra_next", "J", "status"]
        )

    @cached_property
    def memory_check(self) -> ca.Function:
        """``scheme_memory_check(memory[SCHEME_TICK_MEMORY]) -> memory_safe, bad``: a non-finite
        tick memory (base and extra), or one whose cycle_status is no set of tick bits, restarts from
        zeros (the check of the base tick's memory)."""
        return tick_memory_check_function()

    @cached_property
    def tick(self) -> ca.Function:
        """WV: ``<s>_tick(memory[SCHEME_TICK_MEMORY], sensors, parameters) -> memory', J[18], status``,
        the whole tick on one memory vector (the memory check, :attr:`fused`, MEMORY_INVALID)."""
        if self.spec.force_correction:
            raise InvalidInputError(f"{self.spec.name} solves a QP in its tick: it is composed in C, not one Function")
        mem = ca.MX.sym("memory", SCHEME_TICK_MEMORY.size)
        sens, par = ca.MX.sym("sensors", SENSORS.size), ca.MX.sym("parameters", PARAMETERS.size)
        safe, bad = self._link(self.memory_check)(mem)
        m, e, J, st = self.fused(safe[: MEMORY.size], safe[MEMORY.size :], sens, par)
        return ca.Function(
            f"{self.spec.name.lower()}_tick",
            [mem, sens, par],
            [ca.vertcat(m, e), J, st + bad * int(TickStatus.MEMORY_INVALID)],
            ["memory", "sensors", "parameters"],
            ["memory_next", "J", "status"],
        )

    @cached_property
    def fused(self) -> ca.Function:
        """``fused(memory, extra, sensors, parameters) -> memory', extra', J, status``: a tick without the QP (WV)."""
        args = [
            ca.MX.sym(n, L.size)
            for n, L in (("memory", MEMORY), ("extra", SCHEME_MEMORY), ("sensors", SENSORS), ("parameters", PARAMETERS))
        ]
        mem, extra, sens, par = args
        mp, C_P, st, _, geo = self._pre(*args)
        qp_out = ca.vertcat(ca.DM.zeros(N_FOOT), 1.0, extra[_QPM])
        outs = self.post(mem, extra, sens, par, mp, C_P, st, geo, qp_out)
        return ca.Function(
            f"{self.spec.name.lower()}_step",
            args,
            list(outs),
            ["memory", "extra", "sensors", "parameters"],
            ["memory_next", "extra_next", "J", "status"],
        )


_CACHE: dict[tuple, _CorrectedTick] = {}


def _tick(robot, spec: SchemeSpec, fns) -> _CorrectedTick:
    key = (robot.urdf_sha256, spec, fns)
    if key not in _CACHE:
        _CACHE[key] = _CorrectedTick(robot, spec, fns)
    return _CACHE[key]


def initial_extra(robot, sensors) -> np.ndarray:
    """SCHEME_MEMORY before the first tick, from the measured joints (see
    :func:`hexocp.control.controller.initial_memory`): ``J_out`` the measured joints (J_nominal when
    one is not finite), ``normal`` up, the rest zeros (the impedance at rest, a cold QP start)."""
    from .controller import _measured_joints

    extra = np.zeros(SCHEME_MEMORY.size)
    extra[SCHEME_MEMORY.slice("normal")] = [0.0, 0.0, 1.0]
    extra[SCHEME_MEMORY.slice("J_out")] = _measured_joints(robot, sensors)
    return extra


def initial_extra_function(robot) -> ca.Function:
    """``initial_extra(sensors[45]) -> extra[SCHEME_MEMORY]``: :func:`initial_extra` in CasADi."""
    sens = ca.SX.sym("sensors", SENSORS.size)
    J = SENSORS.get(sens, "J")
    J = ca.if_else(kinematics.is_finite(J), J, ca.DM(np.asarray(robot.J_nominal, dtype=float).reshape(-1)))
    extra = ca.SX.zeros(SCHEME_MEMORY.size)
    extra[SCHEME_MEMORY.slice("normal")] = ca.DM([0.0, 0.0, 1.0])
    extra[SCHEME_MEMORY.slice("J_out")] = J
    return ca.Function("initial_extra", [sens], [ca.densify(extra)], ["sensors"], ["extra"])


@lru_cache(maxsize=1)
def tick_memory_check_function() -> ca.Function:
    """``scheme_memory_check(memory[SCHEME_TICK_MEMORY]) -> memory_safe, bad`` (see
    :func:`hexocp.control.controller.memory_check_function`)."""
    return memory_check_function("scheme_memory_check", SCHEME_TICK_MEMORY.size)


class _LinkedHalves:
    """The ``plan`` and ``finish`` of a base scheme as calls of their generated files."""

    def __init__(self, plan: ca.Function, finish: ca.Function):
        self.plan, self.finish = plan, finish


def linked_tick(robot, scheme: str, link, base_fns) -> _CorrectedTick:
    """The :class:`_CorrectedTick` of ``scheme`` for the code generator: ``base_fns`` are the
    base scheme's :class:`~hexocp.control.controller.StepFunctions` built with ``link``, whose
    ``plan`` and ``finish`` the corrected halves call through ``link``."""
    spec = SchemeSpec.of(scheme)
    halves = _LinkedHalves(link(base_fns.plan), link(base_fns.finish))
    return _CorrectedTick(robot, spec, halves, linked=True, link=link)


# ---------------------------------------------------------------------------------------------
# The controllers
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TickResult:
    """One corrected tick, a function of ``(memory, extra, sensors)`` (:meth:`CorrectedController.evaluate`).

    Attributes:
        memory: the base scheme's MEMORY after the tick (``J_cmd`` uncorrected).
        extra: :data:`SCHEME_MEMORY` after the tick.
        J: joint targets (6, 3) [m, m, rad].
        status: TickStatus | SchemeStatus bits.
        force_status: :class:`~hexocp.control.force.ForceStatus` of the QP (None without WF).
        force_iterations: OSQP iterations of the QP (0 without WF).
    """

    memory: np.ndarray
    extra: np.ndarray
    J: np.ndarray
    status: int
    force_status: ForceStatus | None
    force_iterations: int


_QP_FEET, _QP_SUPPORT = QP_IN.slice("feet"), QP_IN.slice("support")
_QP_NORMAL, _QP_COM = QP_IN.slice("normal"), QP_IN.slice("com")
_QP_PARAMS = QP_IN.slice("params")


def _np(dm) -> np.ndarray:
    """Dense column DM (or array) -> 1-D float array (``nonzeros`` is the fastest conversion of a DM)."""
    if isinstance(dm, np.ndarray):
        return dm.reshape(-1).astype(float, copy=False)
    if isinstance(dm, (int, float)):
        return np.array([float(dm)])
    return np.array(dm.nonzeros(), dtype=float)


class CorrectedController:
    """A WF, WV, WFV or WFT controller: the base plan plus the corrections, with its memory.

    Same interface as :class:`hexocp.control.controller.Controller` (``step``, ``status``, ``ok``, ``reset``,
    ``memory``, ``memory_dict``). It also has the extra memory :attr:`extra`
    (:data:`SCHEME_MEMORY`), and the pure :meth:`evaluate`.

    Args:
        robot: the :class:`hexocp.model.robot.Robot`.
        parameters: a :class:`hexocp.presets.WalkingParameters` or a PARAMETERS vector.
        spec: a :class:`SchemeSpec` with a correction on.
        step_impl: an object with the base scheme's ``plan`` and ``finish`` CasADi Functions (the
            signatures of :class:`hexocp.control.controller.StepFunctions`); by default
            ``step_functions(robot, spec.base, spec.gait)``.
        tick: another implementation of the whole tick ``(memory[SCHEME_TICK_MEMORY], sensors,
            parameters) -> memory', J[18], status``, for example the generated C
            (``hexocp.embedded.load().hexocp_wf_step``); the CasADi halves around Python OSQP by
            default. With it, :attr:`force_status` is None (the C reports the QP through the
            status bits only).
        variant: ``"paper"`` or ``"hexocp"`` (:func:`hexocp.presets.parameter_vector`).
    """

    def __init__(self, robot, parameters, spec: SchemeSpec, step_impl=None, tick=None, variant: str | None = None):
        if not isinstance(spec, SchemeSpec):
            raise InvalidInputError(f"spec must be a SchemeSpec, got {type(spec).__name__}")
        if not spec.corrected:
            raise InvalidInputError(f"scheme {spec.name} has no correction: use hexocp.control.controller.Controller")
        self.robot = robot
        self.spec = spec
        self.scheme = self.spec.name
        self.parameters = parameter_vector(parameters, variant)
        self.variant = variant_of(self.parameters)
        self.gains = scheme_gains(robot, self.parameters)  # raises for a gain out of range
        self._tick_impl = tick  # reset() gives a C tick a memory of its own
        if tick is not None:  # the whole tick is given (e.g. the generated C): no CasADi halves to build
            self._tick, self._qp = None, None
            self.reset()
            return
        fns = step_impl if step_impl is not None else step_functions(robot, self.spec.base, self.spec.gait)
        for name in ("plan", "finish"):
            if not isinstance(getattr(fns, name, None), ca.Function):
                raise InvalidInputError(f"step_impl.{name} must be a casadi.Function, got {getattr(fns, name, None)!r}")
        self._tick = _tick(robot, self.spec, fns)
        if self.spec.force_correction:
            self._qp = ForceQP(robot.total_mass, settings=self.spec.solver)
            self._pre, self._post = self._tick.pre, self._tick.post
        else:
            self._qp = None
            self._fused = self._tick.fused
        self.reset()

    def reset(self, sensors=None) -> None:
        """Forget everything: the next tick starts from the sensors (with ``sensors``: the initial
        memory of :func:`~hexocp.control.controller.initial_memory` and :func:`initial_extra`)."""
        from .controller import initial_memory

        self.memory = initial_memory(self.robot, sensors)
        self.extra = np.zeros(SCHEME_MEMORY.size) if sensors is None else initial_extra(self.robot, sensors)
        if hasattr(self._tick_impl, "instance"):
            # the C tick keeps its OSQP workspace (warm start, step size) in its checked-out
            # memory: a fresh one, so that no earlier run or other controller leaks into this one
            self._tick_impl = self._tick_impl.instance()
        self.status = 0
        self.force_status: ForceStatus | None = None
        self.force_iterations = 0

    def evaluate(self, memory, extra, sensors) -> TickResult:
        """One tick as a function of ``(memory, extra, sensors)``; nothing is stored (see :class:`TickResult`).

        It is pure up to OSQP's workspace: repeating a call changes the desired forces by about
        1e-16 relative (the solver object carries rounding from the previous solve).

        Raises:
            InvalidInputError: wrong sizes, or a non-finite ``memory`` / ``extra`` (they come from
                earlier ticks, which never produce non-finite values).
        """
        sensors = np.asarray(sensors, dtype=float).reshape(-1)
        if sensors.size != SENSORS.size:
            raise InvalidInputError(f"sensors must have {SENSORS.size} values (layout.SENSORS), got {sensors.size}")
        for name, vec, layout in (("memory", memory, MEMORY), ("extra", extra, SCHEME_MEMORY)):
            arr = np.asarray(vec, dtype=float).reshape(-1)
            if arr.size != layout.size:
                raise InvalidInputError(f"{name} must have {layout.size} values ({layout.name}), got {arr.size}")
            if not np.all(np.isfinite(arr)):
                k = int(np.argwhere(~np.isfinite(arr))[0, 0])
                raise InvalidInputError(f"{name}[{k}] = {arr[k]} is not finite")
        par = self.parameters
        if self._tick_impl is not None:
            mem_all, J, status = self._tick_impl(np.concatenate([memory, extra]), sensors, par)
            mem_all = np.asarray(mem_all, dtype=float).reshape(-1)
            mem, ext, f_status, iters = mem_all[: MEMORY.size], mem_all[MEMORY.size :], None, 0
        elif self._qp is None:
            mem, ext, J, status = self._fused(memory, extra, sensors, par)
            f_status, iters = None, 0
        else:
            mp, C_P, st, qp_in, geo = self._pre(memory, extra, sensors, par)
            q = _np(qp_in)
            qp_mem = np.asarray(extra, dtype=float)[_QPM]
            forces, qp_mem_new, f_status, iters, _ = self._qp.step(
                qp_mem, q[_QP_FEET], q[_QP_SUPPORT], q[_QP_NORMAL], q[_QP_COM], q[_QP_PARAMS]
            )
            f_status = ForceStatus(f_status)
            qp_out = np.concatenate([forces, [1.0 if f_status == ForceStatus.SOLVED else 0.0], qp_mem_new])
            mem, ext, J, status = self._post(memory, extra, sensors, par, mp, C_P, st, geo, qp_out)
        return TickResult(_np(mem), _np(ext), _np(J).reshape(N_LEGS, 3), int(_np(status)[0]), f_status, int(iters))

    def evaluate_tick(self, memory, sensors, parameters=None) -> tuple[np.ndarray, np.ndarray, int]:
        """The whole tick on one memory vector (:data:`SCHEME_TICK_MEMORY`), as the C tick composes it:
        ``-> (memory', J[18], status)``.

        A memory with a non-finite entry (or a cycle_status that is no set of tick bits) restarts
        from zeros with MEMORY_INVALID (the memory check
        of :func:`tick_memory_check_function`) instead of raising; then :meth:`evaluate`.
        ``parameters`` replace :attr:`parameters` for this call.
        """
        memory = np.asarray(memory, dtype=float).reshape(-1)
        if memory.size != SCHEME_TICK_MEMORY.size:
            raise InvalidInputError(f"memory must have {SCHEME_TICK_MEMORY.size} values, got {memory.size}")
        safe, bad = tick_memory_check_function()(memory)
        safe, bad = _np(safe), float(bad)
        saved = self.parameters
        if parameters is not None:
            self.parameters = np.asarray(parameters, dtype=float).reshape(-1)
        try:
            r = self.evaluate(safe[: MEMORY.size], safe[MEMORY.size :], sensors)
        finally:
            self.parameters = saved
        status = r.status + (int(TickStatus.MEMORY_INVALID) if bad > 0.5 else 0)
        return np.concatenate([r.memory, r.extra]), r.J.reshape(-1), status

    def step(self, sensors) -> np.ndarray:
        """One tick: returns the joint targets (6, 3); ``self.status`` holds the status bits."""
        r = self.evaluate(self.memory, self.extra, sensors)
        self.memory, self.extra, self.status = r.memory, r.extra, r.status
        self.force_status, self.force_iterations = r.force_status, r.force_iterations
        return r.J

    @property
    def ok(self) -> bool:
        return not (self.status & SCHEME_ERROR_BITS)

    def memory_dict(self) -> dict[str, np.ndarray]:
        """MEMORY and SCHEME_MEMORY fields by name (``J_cmd`` is the uncorrected command, ``J_out`` the sent one)."""
        return {**MEMORY.unpack(self.memory), **SCHEME_MEMORY.unpack(self.extra)}

    @property
    def desired_forces(self) -> np.ndarray:
        """Desired foot forces of the last tick (6, 3) [N], body frame C (zero without WF)."""
        return self.extra[SCHEME_MEMORY.slice("forces_desired")].reshape(N_LEGS, 3).copy()

    @property
    def corrections(self) -> dict[str, np.ndarray]:
        """Last foot corrections (6, 3) [m], body frame C: ``"force"`` (dC_P_F) and ``"virtual_model"`` (dC_P_V)."""
        return {
            "force": self.extra[SCHEME_MEMORY.slice("impedance_correction")].reshape(N_LEGS, 3).copy(),
            "virtual_model": self.extra[SCHEME_MEMORY.slice("vm_correction")].reshape(N_LEGS, 3).copy(),
        }


def make_controller(
    robot,
    parameters,
    scheme: str,
    spec: SchemeSpec | None = None,
    step_impl=None,
    tick=None,
    variant: str | None = None,
):
    """The controller of one of the paper's :data:`SCHEMES`.

    Args:
        robot: the :class:`hexocp.model.robot.Robot`.
        parameters: a :class:`hexocp.presets.WalkingParameters` or a PARAMETERS vector.
        scheme: ``"WO"``, ``"WF"``, ``"WV"``, ``"WT"``, ``"WFV"`` or ``"WFT"``.
        spec: the :class:`SchemeSpec` (gains, gait); by default ``SchemeSpec.of(scheme)``. Its
            ``name`` must be ``scheme``.
        step_impl: WO / WT: the step Function for :class:`~hexocp.control.controller.Controller`; the other
            schemes: an object with ``plan`` and ``finish`` Functions (:class:`CorrectedController`).
        tick: the other schemes: a whole-tick implementation (:class:`CorrectedController`, ``tick``).
        variant: ``"paper"`` (the method as published) or ``"hexocp"``; None: the rule values of a
            whole PARAMETERS vector, else ``"hexocp"`` (:func:`hexocp.presets.parameter_vector`).

    Returns:
        :class:`hexocp.control.controller.Controller` for WO and WT, :class:`CorrectedController` otherwise.

    Raises:
        InvalidInputError: unknown scheme, a spec of another scheme, or bad parameters.
    """
    scheme = _check_scheme(scheme)
    if spec is None:
        spec = SchemeSpec.of(scheme)
    elif not isinstance(spec, SchemeSpec):
        raise InvalidInputError(f"spec must be a SchemeSpec or None, got {type(spec).__name__}")
    if spec.name != scheme:
        raise InvalidInputError(f"spec is for scheme {spec.name!r}, not {scheme!r}")
    if not spec.corrected:
        step = step_impl if step_impl is not None else step_functions(robot, spec.base, spec.gait).step
        return Controller(robot, parameters, spec.base, step=step, variant=variant)
    return CorrectedController(robot, parameters, spec, step_impl, tick, variant=variant)


def status_names(status: int) -> list[str]:
    """Names of the TickStatus and SchemeStatus bits set in ``status``."""
    status = int(status)
    names = [b.name for b in TickStatus if status & b]
    return names + [b.name for b in SchemeStatus if status & b]


__all__ = [
    "SCHEMES",
    "SCHEME_ERROR_BITS",
    "SCHEME_MEMORY",
    "SCHEME_TICK_MEMORY",
    "CorrectedController",
    "SchemeGains",
    "SchemeSpec",
    "SchemeStatus",
    "TickResult",
    "initial_extra",
    "initial_extra_function",
    "linked_tick",
    "make_controller",
    "gains_ok_expr",
    "scheme_gains",
    "status_names",
    "tick_memory_check_function",
]
