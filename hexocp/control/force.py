"""Feed-forward foot-force distribution (scheme WF): a QP solved by OSQP.

The introduction of the paper reviews the feed-forward force methods of its refs. [12]-[19].
This module implements the minimum-energy form of refs. [16] (Moosavian et al.) and [17]
(Wang et al.). Those papers minimise a weighted sum of squared foot forces. The constraints are
the force and moment balance of the body and a friction condition that prevents slip.

Formulation (written once, as the CasADi Function :func:`force_qp_data_function`):

* **Variables.** ``x = f``, the 18 forces of the ground on the feet, **in the world frame W**
  [N], leg-major (``[f1x, f1y, f1z, f2x, ...]``).
* **Cost** (OSQP form ``1/2 x'Px + q'x``). For each leg, with the unit terrain normal ``n``:
  ``w_n (n.f_i)^2 + w_t |f_i - (n.f_i) n|^2 + rho_reg |f_i - f_prev,i|^2``.
  The first two terms are the weighted minimum-energy cost of refs. [16]/[17]. The tangential
  weight ``w_t`` can be raised to penalise the forces that cause slip (ref. [14]). The last term
  is a small regularisation toward the previous feasible solution ``f_prev`` (from the memory).
  It smooths the forces from tick to tick. It has no effect at a fixed point, where
  ``f = f_prev`` is the minimum-energy solution.
* **Balance (6 equalities).**
  ``sum_i f_i = m (a_des - g)`` with ``g = [0, 0, -9.81]`` m/s^2, which is ``m (g + a)`` in the
  paper's convention with ``g`` pointing up.
  ``sum_i (p_i - c) x f_i = M_des``, where ``p_i`` are the actual foot positions and ``c`` is the
  CoM (``robot.com`` rotated into W by the body attitude), both in W [m]. ``M_des`` [N m] is
  zero by default. Otherwise it is the caller's ``I w_dot_des + w x I w``, about the CoM in W.
* **Friction and normal bounds (5 rows per leg, in the terrain frame).** The tangent vectors are
  ``t1 = unit(e_y x n)`` and ``t2 = n x t1``. Rows:
  ``n.f in [f_min, f_max]``, ``(t1 - mu n).f <= 0``, ``(t1 + mu n).f >= 0``,
  ``(t2 - mu n).f <= 0`` and ``(t2 + mu n).f >= 0``. This is the linearised pyramid
  ``|f.t_k| <= mu f.n``.
* **Swing legs.** The same 5 rows get the bounds ``[0, 0]``. They span R^3, so ``f_i = 0``, and
  the returned force of a swing leg is set to exactly 0. OSQP's ``x`` is only within ``eps`` of
  its constraint set. The support mask only changes bounds, never the sparsity.

The sparsity of P (upper triangle of six 3x3 blocks, 36 nonzeros) and of A (36 x 18, 144
nonzeros) is fixed. The CasADi Function returns the nonzeros in the CSC order that OSQP is set
up with. :class:`ForceQP` (Python) and the embedded C of :mod:`hexocp.embedded.force_qp` both
evaluate this same Function, so Python and C share one formulation.

One tick, the same in Python and in C:
``update_data_vec(q, l, u)``, then ``update_data_mat(P_x, A_x)``, then
``warm_start(x = f_last, y = y_last)``, then ``solve``. The warm start comes from the memory
vector, not from the solver's left-over state. With a fixed rho (``adaptive_rho`` off, see
:class:`ForceSolverSettings`), each solve is therefore a pure function of
``(data, memory)``.
If the status is not ``OSQP_SOLVED``, the forces fall back to the last feasible ones and the
memory is kept. The returned forces are never NaN.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
from functools import cached_property

import casadi as ca
import numpy as np

from ..exceptions import InvalidInputError
from ..model.kinematics import is_finite
from ..model.layout import Field, VectorLayout

#: Gravity [m/s^2] (pointing down, -z of the world frame).
GRAVITY = 9.81
#: OSQP's infinity (``OSQP_INFTY``); bounds at +-this value are inactive.
OSQP_INFTY = 1e30

N_LEGS = 6
#: Number of decision variables (foot forces, world frame) [N].
N_VAR = 3 * N_LEGS
#: Constraint rows per leg: normal force, and 4 faces of the friction pyramid.
ROWS_PER_LEG = 5
#: Number of constraint rows: 3 force + 3 moment balance, then 5 per leg.
N_CON = 6 + ROWS_PER_LEG * N_LEGS
#: Minimum normal component ``n_z / |n|`` accepted (a slope below about 84 deg).
MIN_NORMAL_Z = 0.1

#: Parameters of the force QP (13 values), as passed to ``force_qp_data`` and to the C solve.
FORCE_QP_PARAMS = VectorLayout(
    "force_qp_params",
    (
        Field("mass", 1, "kg", "total mass m of the robot"),
        Field("mu", 1, "-", "friction coefficient of the linearised pyramid"),
        Field("f_min", 1, "N", "lower bound of the normal force of a support leg"),
        Field("f_max", 1, "N", "upper bound of the normal force of a support leg"),
        Field("w_normal", 1, "1/N^2", "weight of squared normal forces (refs. [16], [17])"),
        Field("w_tangential", 1, "1/N^2", "weight of squared tangential forces"),
        Field("regularisation", 1, "1/N^2", "weight of |f - f_prev|^2 (previous feasible solution)"),
        Field("accel", 3, "m/s^2", "desired CoM acceleration a_des, world frame"),
        Field("moment", 3, "N m", "moment demand about the CoM, world frame (I dw_des + w x I w)"),
    ),
)

#: Memory of the force QP (54 values): the last feasible forces and the dual variables.
FORCE_QP_MEMORY = VectorLayout(
    "force_qp_memory",
    (
        Field("forces", N_VAR, "N", "last feasible foot forces, world frame, leg-major"),
        Field("duals", N_CON, "-", "OSQP dual variables y of the last feasible solve"),
    ),
)


class ForceStatus(IntEnum):
    """Status of one force-QP solve (the C function returns the same codes)."""

    SOLVED = 0  #: OSQP_SOLVED: the forces are the new optimum
    INFEASIBLE = 1  #: primal infeasible (e.g. mu too small for the slope, one support leg)
    MAX_ITER = 2  #: max_iter reached before the tolerances were met
    INACCURATE = 3  #: OSQP returned an inaccurate solution or infeasibility certificate
    INVALID_INPUT = 4  #: non-finite input, bad normal or bad parameters (no solve attempted)
    SOLVER_ERROR = 5  #: any other OSQP outcome (error code, non-convex, ...)


#: OSQP status_val -> ForceStatus (osqp_api_constants.h of OSQP 1.x).
_OSQP_STATUS = {
    1: ForceStatus.SOLVED,
    2: ForceStatus.INACCURATE,
    3: ForceStatus.INFEASIBLE,
    4: ForceStatus.INACCURATE,
    7: ForceStatus.MAX_ITER,
}


def force_status_from_osqp(status_val: int) -> ForceStatus:
    """Map OSQP's ``info.status_val`` to a :class:`ForceStatus`."""
    return _OSQP_STATUS.get(int(status_val), ForceStatus.SOLVER_ERROR)


# ---------------------------------------------------------------------------------------------
# Specifications
# ---------------------------------------------------------------------------------------------


def _check_number(name: str, value, lo: float | None = None, hi: float | None = None, strict_lo=False):
    v = float(value)
    if not np.isfinite(v):
        raise InvalidInputError(f"{name}={value!r} must be finite")
    if lo is not None and (v <= lo if strict_lo else v < lo):
        raise InvalidInputError(f"{name}={v!r} must be {'>' if strict_lo else '>='} {lo}")
    if hi is not None and v > hi:
        raise InvalidInputError(f"{name}={v!r} must be <= {hi}")
    return v


@dataclass(frozen=True)
class ForceQPSpec:
    """Constants of the force-distribution QP.

    Attributes:
        mu: friction coefficient of the linearised pyramid [-] (0 <= mu <= 2).
        f_min: lower bound of the normal force of a support leg [N] (keeps contact).
        f_max: upper bound of the normal force of a support leg [N].
        w_normal: weight of the squared normal forces [1/N^2] (refs. [16], [17]).
        w_tangential: weight of the squared tangential forces [1/N^2].
        regularisation: weight of ``|f - f_prev|^2`` toward the previous feasible solution
            [1/N^2]. It is small next to the weights, so it smooths without biasing the optimum.
    """

    mu: float = 0.5
    f_min: float = 100.0
    f_max: float = 20000.0
    w_normal: float = 1.0
    w_tangential: float = 1.0
    regularisation: float = 1e-3

    def __post_init__(self):
        _check_number("mu", self.mu, 0.0, 2.0)
        _check_number("f_min", self.f_min, 0.0)
        _check_number("f_max", self.f_max, 0.0, strict_lo=True)
        if not self.f_min <= self.f_max:
            raise InvalidInputError(f"f_min={self.f_min} N must be <= f_max={self.f_max} N")
        _check_number("w_normal", self.w_normal, 0.0, strict_lo=True)
        _check_number("w_tangential", self.w_tangential, 0.0, strict_lo=True)
        _check_number("regularisation", self.regularisation, 0.0)


@dataclass(frozen=True)
class ForceSolverSettings:
    """OSQP settings of the force QP, identical in Python and in the embedded code.

    Choices, and why:

    * ``polishing=False``: embedded OSQP has no polishing, so Python must not polish either.
    * ``adaptive_rho=False`` (a fixed rho): with it, the solve is a pure function of the data
      and the warm start. An adapted rho would otherwise carry over from tick to tick in the
      workspace. The time-based rule is also unavailable in embedded code, which has no timers.
    * ``eps_abs = eps_rel = 1e-7``: the residuals are in N and N m. The relative term dominates,
      about 1e-7 * m g = 2.5e-3 N, so the balance holds to about 1e-7 of the weight.
    * ``alpha=1.2`` (relaxation), ``rho=0.1``, ``scaling=3``, ``check_termination=5``: tuned on
      the warm-started walking workload of ``benchmarks/bench_force.py`` (iteration counts are
      deterministic, so they are a reliable metric). OSQP's default ``alpha=1.6`` needed 35
      iterations a tick there, and 1.2 needs 15; on independent random states the counts are
      50 and 35 (medians). Three Ruiz passes instead of 10 halve the cost of
      ``update_data_mat``, which rescales the data on every tick, and cost no iterations. Checking
      the termination every 5 iterations, not every 25, lets the warm-started solves stop early.
      Checking every iteration makes each one about twice as expensive.
    * ``max_iter=600``: a hard cap of the iterations. It does not bound the tick to the 1 kHz
      period: a QP of absurd gains run to the cap costs 1.9 million x86-64 instructions in the WF
      tick and 7.2 million in the WFT tick (docs/performance.md, "The ticks of the fuzz seed
      corpus"). On 3000 random support states, slopes up to 20 deg and demands, the solved problems
      took at most 470 iterations from their warm start (15-35 when walking). A primal-infeasible
      problem that is not detected within the cap reports ``MAX_ITER``, which falls back the
      same way.
    """

    eps_abs: float = 1e-7
    eps_rel: float = 1e-7
    eps_prim_inf: float = 1e-5
    eps_dual_inf: float = 1e-5
    max_iter: int = 600
    rho: float = 0.1
    sigma: float = 1e-6
    alpha: float = 1.2
    scaling: int = 3
    check_termination: int = 5
    check_dualgap: bool = True

    def __post_init__(self):
        for name in ("eps_abs", "eps_rel", "eps_prim_inf", "eps_dual_inf", "rho", "sigma"):
            _check_number(name, getattr(self, name), 0.0, strict_lo=True)
        _check_number("alpha", self.alpha, 0.0, 2.0, strict_lo=True)
        for name in ("max_iter", "scaling", "check_termination"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or v < (1 if name != "scaling" else 0):
                raise InvalidInputError(f"{name}={v!r} must be a positive integer")

    def osqp_kwargs(self) -> dict:
        """Keyword arguments of ``osqp.OSQP.setup``."""
        return dict(
            verbose=False,
            polishing=False,
            adaptive_rho=False,
            warm_starting=True,
            eps_abs=self.eps_abs,
            eps_rel=self.eps_rel,
            eps_prim_inf=self.eps_prim_inf,
            eps_dual_inf=self.eps_dual_inf,
            max_iter=int(self.max_iter),
            rho=self.rho,
            sigma=self.sigma,
            alpha=self.alpha,
            scaling=int(self.scaling),
            check_termination=int(self.check_termination),
            check_dualgap=bool(self.check_dualgap),
        )


# ---------------------------------------------------------------------------------------------
# Fixed sparsity and the CasADi data Function
# ---------------------------------------------------------------------------------------------


def _moment_rows(k: int) -> tuple[tuple[int, int, int], ...]:
    """Nonzeros ``(row, sign, lever component)`` of force component k in the moment rows ``r x f``.

    ``(r x f)_x = r_y f_z - r_z f_y``, ``(r x f)_y = r_z f_x - r_x f_z``,
    ``(r x f)_z = r_x f_y - r_y f_x``; returns ``((row, +-1, r index), ...)`` sorted by row.
    """
    table = {0: ((4, +1, 2), (5, -1, 1)), 1: ((3, -1, 2), (5, +1, 0)), 2: ((3, +1, 1), (4, -1, 0))}
    return table[k]


@dataclass(frozen=True)
class QPSparsity:
    """Fixed CSC patterns of P (upper triangle) and A, as OSQP is set up with them."""

    P_indptr: np.ndarray
    P_indices: np.ndarray
    A_indptr: np.ndarray
    A_indices: np.ndarray

    @property
    def P_nnz(self) -> int:
        return int(self.P_indptr[-1])

    @property
    def A_nnz(self) -> int:
        return int(self.A_indptr[-1])


def qp_sparsity() -> QPSparsity:
    """The fixed sparsity: P is block diagonal (3x3 upper per leg), A is 36 x 18."""
    P_indptr, P_indices = [0], []
    A_indptr, A_indices = [0], []
    for i in range(N_LEGS):
        for k in range(3):
            P_indices += [3 * i + r for r in range(k + 1)]
            P_indptr.append(len(P_indices))
            rows = [k] + [m[0] for m in _moment_rows(k)] + [6 + ROWS_PER_LEG * i + r for r in range(5)]
            A_indices += rows
            A_indptr.append(len(A_indices))
    out = [np.asarray(a, dtype=np.int64) for a in (P_indptr, P_indices, A_indptr, A_indices)]
    return QPSparsity(*out)


def terrain_frame(normal):
    """Unit normal and tangents ``(n, t1, t2)`` of the terrain frame (CasADi or floats).

    ``t1 = unit(e_y x n) = unit([n_z, 0, -n_x])`` (the slope's "forward" direction) and
    ``t2 = n x t1``. For an upward normal (n_z > 0) they are well defined.
    """
    n = normal / ca.fmax(ca.norm_2(normal), 1e-300)
    t1 = ca.vertcat(n[2], 0, -n[0])
    t1 = t1 / ca.fmax(ca.norm_2(t1), 1e-300)
    t2 = ca.cross(n, t1)
    return n, t1, t2


def force_qp_data_expr(feet, support, normal, com, params, f_prev):
    """Symbolic QP data ``(P_x, q, A_x, l, u, valid)`` on the fixed sparsity of :func:`qp_sparsity`.

    Args:
        feet: foot positions in W, 18 [m].
        support: support mask, 6 (> 0.5: support leg, otherwise swing).
        normal: terrain normal in W, 3 (upward, any positive length).
        com: CoM in W, 3 [m].
        params: :data:`FORCE_QP_PARAMS`, 13.
        f_prev: previous feasible forces in W, 18 [N].
    """
    p = {f.name: params[FORCE_QP_PARAMS.slice(f.name)] for f in FORCE_QP_PARAMS.fields}
    mass, mu, f_min, f_max = p["mass"], p["mu"], p["f_min"], p["f_max"]
    w_n, w_t, reg = p["w_normal"], p["w_tangential"], p["regularisation"]
    n, t1, t2 = terrain_frame(normal)
    s = [ca.if_else(support[i] > 0.5, 1, 0) for i in range(N_LEGS)]

    # cost: per leg H = w_n n n' + w_t (I - n n') + reg I, P = 2 H (upper triangle), q = -2 reg f_prev
    nnT = n @ n.T
    H = w_n * nnT + w_t * (ca.DM.eye(3) - nnT) + reg * ca.DM.eye(3)
    P_x, A_x = [], []
    for _leg in range(N_LEGS):  # the same block for every leg (one terrain normal)
        for k in range(3):
            P_x += [2 * H[r, k] for r in range(k + 1)]
    q = -2 * reg * f_prev

    # constraints, column by column in CSC order
    rows_of_leg = [n, t1 - mu * n, t1 + mu * n, t2 - mu * n, t2 + mu * n]
    for i in range(N_LEGS):
        r = feet[3 * i : 3 * i + 3] - com
        for k in range(3):
            A_x.append(1.0)
            A_x += [sign * r[comp] for (_row, sign, comp) in _moment_rows(k)]
            A_x += [row[k] for row in rows_of_leg]

    weight = mass * (p["accel"] + ca.DM([0, 0, GRAVITY]))
    l_rows, u_rows = [weight, p["moment"]], [weight, p["moment"]]
    for i in range(N_LEGS):
        l_rows.append(ca.vertcat(s[i] * f_min, -OSQP_INFTY * s[i], 0, -OSQP_INFTY * s[i], 0))
        u_rows.append(ca.vertcat(s[i] * f_max, 0, OSQP_INFTY * s[i], 0, OSQP_INFTY * s[i]))

    norm_n = ca.norm_2(normal)
    valid = ca.logic_and(is_finite(ca.vertcat(feet, support, normal, com, params, f_prev)), 1)
    checks = [
        norm_n > 1e-9,
        normal[2] > MIN_NORMAL_Z * norm_n,
        mass > 0,
        mu >= 0,
        f_min >= 0,
        f_min <= f_max,
        w_n > 0,
        w_t > 0,
        reg >= 0,
    ]
    for c in checks:
        valid = ca.logic_and(valid, c)

    return (
        ca.densify(ca.vertcat(*P_x)),
        ca.densify(q),
        ca.densify(ca.vertcat(*A_x)),
        ca.densify(ca.vertcat(*l_rows)),
        ca.densify(ca.vertcat(*u_rows)),
        valid,
    )


FORCE_QP_DATA_INPUTS = (
    ("feet", N_VAR, "m", "foot positions p_i, world frame, leg-major"),
    ("support", N_LEGS, "-", "support mask (1 support, 0 swing)"),
    ("normal", 3, "-", "terrain normal n, world frame, upward"),
    ("com", 3, "m", "centre of mass c, world frame"),
    ("params", FORCE_QP_PARAMS.size, "mixed", "FORCE_QP_PARAMS"),
    ("f_prev", N_VAR, "N", "previous feasible foot forces (regularisation target), world frame"),
)
FORCE_QP_DATA_OUTPUTS = ("P_x", "q", "A_x", "l", "u", "valid")


def force_qp_data_function() -> ca.Function:
    """CasADi Function ``force_qp_data(feet, support, normal, com, params, f_prev)
    -> (P_x, q, A_x, l, u, valid)``: the QP data in OSQP's CSC order (see the module docstring).
    """
    args = [ca.SX.sym(name, size) for name, size, _unit, _doc in FORCE_QP_DATA_INPUTS]
    outs = force_qp_data_expr(*args)
    return ca.Function(
        "force_qp_data",
        args,
        list(outs),
        [a[0] for a in FORCE_QP_DATA_INPUTS],
        list(FORCE_QP_DATA_OUTPUTS),
    )


# ---------------------------------------------------------------------------------------------
# Problem / Solution
# ---------------------------------------------------------------------------------------------


def _vec(values, size: int, name: str) -> np.ndarray:
    arr = np.asarray(values, dtype=float).reshape(-1)
    if arr.size != size:
        raise InvalidInputError(f"{name} must have {size} values, got shape {np.shape(values)}")
    if not np.all(np.isfinite(arr)):
        k = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise InvalidInputError(f"{name}[{k}] = {arr[k]} is not finite")
    return arr


@dataclass(frozen=True)
class ForceProblem:
    """One tick's input to the force QP (all in the world frame W).

    Attributes:
        feet: actual foot positions p_i (6, 3) [m].
        support: support mask (6,) of bools.
        normal: upward terrain normal n (3,), unnormalised allowed; ``n_z/|n| > 0.1``.
        com: centre of mass c (3,) [m] (``R @ robot.com`` plus the body position).
        accel: desired CoM acceleration a_des (3,) [m/s^2]; zero by default.
        moment: moment demand about the CoM (3,) [N m]; zero by default.
    """

    feet: np.ndarray
    support: np.ndarray
    normal: np.ndarray
    com: np.ndarray
    accel: np.ndarray = field(default_factory=lambda: np.zeros(3))
    moment: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        object.__setattr__(self, "feet", _vec(self.feet, N_VAR, "feet").reshape(N_LEGS, 3))
        sup = np.asarray(self.support).reshape(-1)
        if sup.size != N_LEGS:
            raise InvalidInputError(f"support must have {N_LEGS} values, got {sup.shape=}")
        object.__setattr__(self, "support", _vec(sup, N_LEGS, "support") > 0.5)
        n = _vec(self.normal, 3, "normal")
        norm = float(np.linalg.norm(n))
        if norm <= 1e-9 or n[2] <= MIN_NORMAL_Z * norm:
            raise InvalidInputError(
                f"normal={n.tolist()} must point upward: need |n| > 1e-9 and n_z/|n| > {MIN_NORMAL_Z}"
            )
        object.__setattr__(self, "normal", n)
        object.__setattr__(self, "com", _vec(self.com, 3, "com"))
        object.__setattr__(self, "accel", _vec(self.accel, 3, "accel"))
        object.__setattr__(self, "moment", _vec(self.moment, 3, "moment"))


@dataclass(frozen=True)
class ForceSolution:
    """Result of one force-QP tick.

    Attributes:
        forces: foot forces of the ground on the feet (6, 3) [N], world frame. Swing legs are
            exactly 0. On failure these are the last feasible forces (the fallback).
        status: :class:`ForceStatus`.
        iterations: ADMM iterations of this solve (0 when no solve was attempted).
        osqp_status: OSQP's ``info.status_val`` (0 when no solve was attempted).
        memory: the memory vector after this tick (:data:`FORCE_QP_MEMORY`).
    """

    forces: np.ndarray
    status: ForceStatus
    iterations: int
    osqp_status: int
    memory: np.ndarray

    @property
    def ok(self) -> bool:
        """True when the forces are the new optimum (not a fallback)."""
        return self.status == ForceStatus.SOLVED

    @property
    def fallback(self) -> bool:
        return not self.ok


def initial_memory() -> np.ndarray:
    """Memory before the first tick: no previous forces, zero duals (a cold start)."""
    return np.zeros(FORCE_QP_MEMORY.size)


def _nominal_setup_inputs(mass: float, params: np.ndarray):
    """Inputs used for the OSQP setup (any valid data with the fixed sparsity will do)."""
    feet = np.array(
        [
            [1.5, 0.85, -1.3],
            [0.0, 0.95, -1.3],
            [-1.5, 0.85, -1.3],
            [1.5, -0.85, -1.3],
            [0.0, -0.95, -1.3],
            [-1.5, -0.85, -1.3],
        ]
    )
    return feet.reshape(-1), np.ones(N_LEGS), np.array([0.0, 0.0, 1.0]), np.zeros(3), params, np.zeros(N_VAR)


class ForceQP:
    """The force-distribution QP, solved with Python OSQP (the reference for the embedded C).

    Args:
        mass: total mass m of the robot [kg] (``robot.total_mass``).
        spec: :class:`ForceQPSpec`.
        settings: :class:`ForceSolverSettings` (also used by the code generator).

    Use :meth:`solve` with a :class:`ForceProblem`. It keeps the memory vector between calls.
    Or use :meth:`step` as a pure function of an explicit memory.
    """

    def __init__(self, mass: float, spec: ForceQPSpec | None = None, settings: ForceSolverSettings | None = None):
        self.mass = _check_number("mass", mass, 0.0, strict_lo=True)
        self.spec = spec or ForceQPSpec()
        self.settings = settings or ForceSolverSettings()
        self.sparsity = qp_sparsity()
        self.memory = initial_memory()
        self._solver = self._setup()

    @cached_property
    def data_function(self) -> ca.Function:
        """The CasADi Function ``force_qp_data`` (shared with the embedded C)."""
        return force_qp_data_function()

    def params(self, accel=(0.0, 0.0, 0.0), moment=(0.0, 0.0, 0.0)) -> np.ndarray:
        """The :data:`FORCE_QP_PARAMS` vector of this spec and a demand."""
        s = self.spec
        return FORCE_QP_PARAMS.pack(
            mass=self.mass,
            mu=s.mu,
            f_min=s.f_min,
            f_max=s.f_max,
            w_normal=s.w_normal,
            w_tangential=s.w_tangential,
            regularisation=s.regularisation,
            accel=accel,
            moment=moment,
        )

    def data(self, feet, support, normal, com, params, f_prev):
        """Numeric QP data ``(P_x, q, A_x, l, u, valid)`` from the CasADi Function."""
        out = self.data_function(
            np.asarray(feet, float).reshape(-1),
            np.asarray(support, float).reshape(-1),
            np.asarray(normal, float).reshape(-1),
            np.asarray(com, float).reshape(-1),
            np.asarray(params, float).reshape(-1),
            np.asarray(f_prev, float).reshape(-1),
        )
        P_x, q, A_x, l, u = (np.asarray(o, dtype=float).reshape(-1) for o in out[:5])
        return P_x, q, A_x, l, u, bool(float(out[5]) > 0.5)

    def matrices(self, P_x, A_x):
        """Scipy CSC matrices P (upper triangle) and A on the fixed sparsity."""
        from scipy import sparse

        sp = self.sparsity
        P = sparse.csc_matrix((P_x, sp.P_indices, sp.P_indptr), shape=(N_VAR, N_VAR))
        A = sparse.csc_matrix((A_x, sp.A_indices, sp.A_indptr), shape=(N_CON, N_VAR))
        return P, A

    def new_solver(self, P_x, q, A_x, l, u):
        """A fresh ``osqp.OSQP`` set up with this data and :attr:`settings`."""
        import osqp

        P, A = self.matrices(P_x, A_x)
        solver = osqp.OSQP()
        solver.setup(P, q, A, l, u, **self.settings.osqp_kwargs())
        return solver

    def _setup(self):
        P_x, q, A_x, l, u, valid = self.data(*_nominal_setup_inputs(self.mass, self.params()))
        if not valid:  # pragma: no cover - the spec and mass are validated
            raise InvalidInputError(f"force QP setup data invalid for {self.spec=}, {self.mass=}")
        return self.new_solver(P_x, q, A_x, l, u)

    @property
    def osqp(self):
        """The underlying ``osqp.OSQP`` object (used by the code generator)."""
        return self._solver

    def step(self, memory, feet, support, normal, com, params):
        """One tick as a pure function of the memory: ``-> (forces(18), memory', status, iter, osqp_status)``.

        The inputs are flat arrays of 54 (memory), 18, 6, 3, 3 and 13 values. The CasADi ``valid``
        flag is their only check, exactly as in the C. One difference: a non-finite memory raises
        here, while the C resets it to zero. Use :meth:`solve` for validated inputs.
        """
        memory = np.asarray(memory, dtype=float).reshape(-1)
        if memory.size != FORCE_QP_MEMORY.size:
            raise InvalidInputError(f"memory must have {FORCE_QP_MEMORY.size} values, got {memory.size}")
        f_last = memory[:N_VAR].copy()
        y_last = memory[N_VAR:].copy()
        if not np.all(np.isfinite(memory)):
            raise InvalidInputError("memory holds non-finite values")
        P_x, q, A_x, l, u, valid = self.data(feet, support, normal, com, params, f_last)
        if not valid:
            return f_last, memory.copy(), ForceStatus.INVALID_INPUT, 0, 0
        solver = self._solver
        solver.update(q=q, l=l, u=u, Px=P_x, Ax=A_x)
        solver.warm_start(x=f_last, y=y_last)
        res = solver.solve(raise_error=False)
        status = force_status_from_osqp(res.info.status_val)
        x, y = np.asarray(res.x, dtype=float), np.asarray(res.y, dtype=float)
        if status == ForceStatus.SOLVED and np.all(np.isfinite(x)) and np.all(np.isfinite(y)):
            mask = np.repeat(np.asarray(support, float).reshape(-1) > 0.5, 3)
            forces = np.where(mask, x, 0.0)
            return forces, np.concatenate([forces, y]), status, int(res.info.iter), int(res.info.status_val)
        if status == ForceStatus.SOLVED:  # pragma: no cover - non-finite despite SOLVED
            status = ForceStatus.SOLVER_ERROR
        return f_last, memory.copy(), status, int(res.info.iter), int(res.info.status_val)

    def solve(self, problem: ForceProblem) -> ForceSolution:
        """Solve one tick, update :attr:`memory`, and return the :class:`ForceSolution`."""
        if not isinstance(problem, ForceProblem):
            raise InvalidInputError(f"expected a ForceProblem, got {type(problem).__name__}")
        forces, memory, status, iters, osqp_status = self.step(
            self.memory,
            problem.feet,
            problem.support.astype(float),
            problem.normal,
            problem.com,
            self.params(problem.accel, problem.moment),
        )
        self.memory = memory
        return ForceSolution(forces.reshape(N_LEGS, 3), ForceStatus(status), iters, osqp_status, memory.copy())

    def reset(self) -> None:
        """Forget the previous forces and duals (the next solve is a cold start)."""
        self.memory = initial_memory()


def to_world(points_body, rotation, position=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Points given in the body frame C, expressed in W: ``R p + o`` [m].

    Use it for the feet, ``to_world(C_P, R)`` with shape (6, 3), and for the CoM,
    ``to_world(robot.com, R)``. Here ``R`` is the body attitude (ZYX, Eq. 10) and ``o`` is the
    position of the origin of C in W.
    """
    p = np.asarray(points_body, dtype=float)
    return (np.asarray(rotation, dtype=float) @ p.reshape(-1, 3).T).T.reshape(p.shape) + np.asarray(position, float)


__all__ = [
    "FORCE_QP_DATA_INPUTS",
    "FORCE_QP_DATA_OUTPUTS",
    "FORCE_QP_MEMORY",
    "FORCE_QP_PARAMS",
    "ForceProblem",
    "ForceQP",
    "ForceQPSpec",
    "ForceSolution",
    "ForceSolverSettings",
    "ForceStatus",
    "GRAVITY",
    "MIN_NORMAL_Z",
    "N_CON",
    "N_VAR",
    "OSQP_INFTY",
    "QPSparsity",
    "force_qp_data_expr",
    "force_qp_data_function",
    "force_status_from_osqp",
    "initial_memory",
    "qp_sparsity",
    "terrain_frame",
    "to_world",
]
