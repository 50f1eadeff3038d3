"""Foot impedance (admittance) model of the feed-forward force scheme WF.

The paper's WF and WFV schemes (Section 4; its ref. [23], and the position-based impedance of
refs. [28], [29]) turn the error of each foot force into a foot position correction, "so that the
legs rise or stretch directly to adapt to the local profile of the terrain". For every foot and
every axis (body frame C), the correction ``x`` [m] obeys the admittance

    ``M x'' + D x' + K x = -e``,  with  ``e = F_des - F_meas``  [N],

where F is the force of the ground on the foot (DESIGN.md). The sign: to get more ground force
along +z, the foot must be pushed further into the ground, along -z. So the correction is
opposite to the force error. In steady state ``x = -e / K``.

**Discretisation: implicit (backward) Euler**, which is unconditionally stable for
``M, D, K >= 0`` (``M + dt D + dt^2 K > 0``). The velocity ``v = x'`` and the correction ``x`` are
the states:

    ``v' = (M v - dt (e + K x)) / (M + dt D + dt^2 K)``,   ``x' = x + dt v'``.

With ``M = 0`` this reduces to the first-order ``x' = (D x - dt e) / (D + dt K)``. The
correction is saturated at ``+-max_correction`` per axis. Then ``v'`` is recomputed as
``(x' - x) / dt``, so that the state never winds up.

Default gains, for the 2.5 t robot (about 8 kN per leg on a tripod):

* ``K = 1e5 N/m``: a 1 kN force error gives 10 mm of correction.
* ``D = 2e4 N s/m``: a time constant D/K of 0.2 s in free air.
* ``M = 0``: no virtual mass (optional).

Coupled to a ground of stiffness ``k_g`` through the measured force (one-tick delay), the loop
gives ``x_{k+1} = (D - dt k_g) / (D + dt K) x_k + ...``. It is stable for
``k_g < 2 D / dt + K`` = 4e7 N/m at dt = 1 ms. Its time constant on a 1e6 N/m ground is
``D / (K + k_g)``, about 18 ms.

The state is 36 values, ``[x (18), v (18)]``, leg-major. A swing leg should be given a zero error:
its correction then relaxes to zero with the time constant D/K.

**Contact search** (:class:`ContactSearchSpec`, :func:`contact_search_step_expr`; used by WFT, see
``hexocp.control.schemes``). A support foot whose measured normal force is below the contact force
``F_c`` does not stand on the ground, so no force distribution can load it. It is lowered along
-z of C, at ``v_s (F_c - F_n) / F_c`` (``v_s`` with no force, 0 at ``F_c``), and never raised:
the extension ``s <= 0`` is kept for the rest of the support phase (WFT folds it into its plan at
each cycle start), down to ``-max_extension``.
It is a guarded move, not a spring, so it does not give the foot back when the load comes on
(a spring ``K`` returns it to the plan once the force error is gone, and the body then drops onto
the foot after all). Being monotone it cannot oscillate, on any ground: on a ground of stiffness
``k_g``, with the force seen one tick after the command, it overshoots ``F_c`` by at most
``v_s dt k_g`` (2 kN on a rigid 2e7 N/m at 0.1 m/s and 1 ms), and by as much again for every
further tick of delay (the drive's position loop). Default gains, and why:

* ``F_c = 500 N``: 16 times the force sensors' noise (30 N), so noise does not confirm a contact,
  and 6 % of a tripod foot's share (8.2 kN), so the search makes contact without moving load: the
  load transfer stays with the gait.
* ``v_s = 0.1 m/s``: a foot that lands one foam plate (20 mm) short finds the ground in 0.2 s,
  before the lifting tripod has given up half its load (0.5-0.8 s on the soft terrain); it uses a
  third of the speed of the Jz cylinder at the foot (0.08 m/s x Kz = 0.32 m/s).
* ``max_extension = 0.05 m``: the impedance's saturation.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..exceptions import InvalidInputError
from ..model.kinematics import is_finite
from ..model.layout import Field, VectorLayout

N_LEGS = 6
N_FOOT = 3 * N_LEGS

#: Parameters of the impedance step (10 values).
IMPEDANCE_PARAMS = VectorLayout(
    "impedance_params",
    (
        Field("stiffness", 3, "N/m", "K per axis [x, y, z] of C, for every foot"),
        Field("damping", 3, "N s/m", "D per axis"),
        Field("mass", 3, "kg", "virtual mass M per axis (0: first-order model)"),
        Field("max_correction", 1, "m", "saturation of each correction component"),
    ),
)

#: State of the impedance model (36 values).
IMPEDANCE_STATE = VectorLayout(
    "impedance_state",
    (
        Field("correction", N_FOOT, "m", "foot position corrections x, body frame C, leg-major"),
        Field("velocity", N_FOOT, "m/s", "their rates v"),
    ),
)


#: Parameters of the contact search (3 values).
CONTACT_SEARCH_PARAMS = VectorLayout(
    "contact_search_params",
    (
        Field("contact_force", 1, "N", "normal force F_c above which a support foot stands on the ground"),
        Field("speed", 1, "m/s", "lowering speed v_s with no force"),
        Field("max_extension", 1, "m", "largest extension (saturation)"),
    ),
)


def _triple(name, value) -> tuple[float, float, float]:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (3,))
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise InvalidInputError(f"{name}={np.asarray(value).tolist()} must be finite and >= 0 (per axis x, y, z)")
    return tuple(float(v) for v in arr)


@dataclass(frozen=True)
class ImpedanceSpec:
    """Gains of the foot admittance ``M x'' + D x' + K x = -(F_des - F_meas)``.

    Attributes:
        stiffness: K per axis [N/m] (a scalar is broadcast to x, y and z).
        damping: D per axis [N s/m].
        mass: virtual mass M per axis [kg]; 0 gives the first-order model.
        max_correction: saturation of each correction component [m] (> 0).
    """

    stiffness: tuple = (1e5, 1e5, 1e5)
    damping: tuple = (2e4, 2e4, 2e4)
    mass: tuple = (0.0, 0.0, 0.0)
    max_correction: float = 0.05

    def __post_init__(self):
        for name in ("stiffness", "damping", "mass"):
            object.__setattr__(self, name, _triple(name, getattr(self, name)))
        for k, axis in enumerate("xyz"):
            if self.damping[k] + self.stiffness[k] <= 0 and self.mass[k] <= 0:
                raise InvalidInputError(f"axis {axis}: stiffness, damping and mass are all 0; the model is undefined")
            if self.mass[k] == 0 and self.damping[k] == 0:
                raise InvalidInputError(
                    f"axis {axis}: damping={self.damping[k]} must be > 0 when mass=0 (a pure spring has no dynamics)"
                )
        m = float(self.max_correction)
        if not np.isfinite(m) or m <= 0:
            raise InvalidInputError(f"max_correction={self.max_correction!r} m must be finite and > 0")
        object.__setattr__(self, "max_correction", m)

    def params(self) -> np.ndarray:
        """The :data:`IMPEDANCE_PARAMS` vector."""
        return IMPEDANCE_PARAMS.pack(
            stiffness=self.stiffness, damping=self.damping, mass=self.mass, max_correction=self.max_correction
        )

    def steady_state(self, force_error) -> np.ndarray:
        """Steady-state correction ``-e / K`` (18,) [m] (inf where K = 0), before saturation."""
        e = np.asarray(force_error, dtype=float).reshape(N_LEGS, 3)
        with np.errstate(divide="ignore"):
            return (-e / np.asarray(self.stiffness)).reshape(-1)


@dataclass(frozen=True)
class ContactSearchSpec:
    """Gains of the contact search of a support foot (module docstring, "Contact search").

    Attributes:
        contact_force: F_c [N] (> 0): a support foot measuring less normal force is lowered.
        speed: v_s [m/s] (> 0): its lowering speed with no force (0 at F_c).
        max_extension: saturation of the extension [m] (> 0).
    """

    contact_force: float = 500.0
    speed: float = 0.1
    max_extension: float = 0.05

    def __post_init__(self):
        for name in ("contact_force", "speed", "max_extension"):
            v = float(getattr(self, name))
            if not np.isfinite(v) or v <= 0:
                raise InvalidInputError(f"{name}={getattr(self, name)!r} must be finite and > 0")
            object.__setattr__(self, name, v)

    def params(self) -> np.ndarray:
        """The :data:`CONTACT_SEARCH_PARAMS` vector."""
        return CONTACT_SEARCH_PARAMS.pack(
            contact_force=self.contact_force, speed=self.speed, max_extension=self.max_extension
        )


def contact_search_step_expr(extension, normal_force, support, dt, params):
    """Symbolic step of the contact search: ``-> extension'`` (6) [m], ``<= 0``, along z of C.

    ``s' = max(s - dt v_s min((F_c - F_n)^+ / F_c, 1), -max_extension)`` on a support leg
    (``support > 0.5``), 0 on a swing leg. A non-finite force (or ``dt``) holds the extension.
    ``F_c <= 0`` switches the search off (the extension is held: 0 from a zero start); in the
    controller's tick the three values are the parameters ``contact_force``,
    ``contact_search_speed`` and ``contact_search_stroke`` (:data:`hexocp.model.layout.RULE_FIELDS`).

    Args:
        extension: the extensions s (6) [m].
        normal_force: the measured normal force F_n of each foot (6) [N].
        support: support mask (6).
        dt: sample time [s].
        params: :data:`CONTACT_SEARCH_PARAMS` (3).
    """
    F_c, v_s, s_max = params[0], params[1], params[2]
    rows = []
    for i in range(N_LEGS):
        ok = ca.logic_and(is_finite(ca.vertcat(normal_force[i], dt)), dt > 0)
        deficit = ca.if_else(F_c > 0, ca.fmin(ca.fmax(F_c - normal_force[i], 0.0) / ca.fmax(F_c, 1e-300), 1.0), 0.0)
        lowered = ca.fmax(extension[i] - ca.if_else(ok, dt * v_s * deficit, 0.0), -s_max)
        rows.append(ca.if_else(support[i] > 0.5, lowered, 0.0))
    return ca.vertcat(*rows)


def impedance_step_expr(state, force_error, dt, params):
    """Symbolic implicit-Euler step: ``-> (state', correction, valid)``.

    Args:
        state: :data:`IMPEDANCE_STATE` (36).
        force_error: ``F_des - F_meas`` per foot (18) [N], body frame C, leg-major.
        dt: sample time [s] (> 0).
        params: :data:`IMPEDANCE_PARAMS` (10).

    Invalid input (non-finite values, ``dt <= 0``, or a non-positive denominator) holds the state.
    The output correction is then the held one, so it is never NaN.
    """
    x, v = state[:N_FOOT], state[N_FOOT:]
    K = ca.repmat(params[0:3], N_LEGS, 1)
    D = ca.repmat(params[3:6], N_LEGS, 1)
    M = ca.repmat(params[6:9], N_LEGS, 1)
    x_max = params[9]
    den = M + dt * D + dt**2 * K
    valid = ca.logic_and(is_finite(ca.vertcat(state, force_error, dt, params)), dt > 0)
    valid = ca.logic_and(valid, x_max > 0)
    for k in range(3):
        valid = ca.logic_and(valid, den[k] > 0)
    safe_den = ca.if_else(valid, den, 1)
    safe_dt = ca.if_else(valid, dt, 1)
    v_new = (M * v - safe_dt * (force_error + K * x)) / safe_den
    x_new = ca.fmin(ca.fmax(x + safe_dt * v_new, -x_max), x_max)
    v_new = (x_new - x) / safe_dt
    x_out = ca.if_else(valid, x_new, x)
    v_out = ca.if_else(valid, v_new, v)
    return ca.vertcat(x_out, v_out), x_out, valid


def impedance_step_function() -> ca.Function:
    """CasADi Function ``impedance_step(state[36], force_error[18], dt, params[10])
    -> (state'[36], correction[18], valid)``."""
    state = ca.SX.sym("state", IMPEDANCE_STATE.size)
    err = ca.SX.sym("force_error", N_FOOT)
    dt = ca.SX.sym("dt")
    params = ca.SX.sym("params", IMPEDANCE_PARAMS.size)
    outs = impedance_step_expr(state, err, dt, params)
    return ca.Function(
        "impedance_step",
        [state, err, dt, params],
        list(outs),
        ["state", "force_error", "dt", "params"],
        ["state_next", "correction", "valid"],
    )


_STEP = None


def _step_function() -> ca.Function:
    global _STEP
    if _STEP is None:
        _STEP = impedance_step_function()
    return _STEP


def impedance_step(state, force_error, dt: float, spec: ImpedanceSpec) -> tuple[np.ndarray, np.ndarray]:
    """Numeric step: ``(state (36), F_des - F_meas (6,3) or (18,) [N], dt [s]) -> (state', correction (6,3) [m])``.

    Raises:
        InvalidInputError: wrong sizes, non-finite values, or ``dt <= 0``.
    """
    state = np.asarray(state, dtype=float).reshape(-1)
    err = np.asarray(force_error, dtype=float).reshape(-1)
    if state.size != IMPEDANCE_STATE.size:
        raise InvalidInputError(f"state must have {IMPEDANCE_STATE.size} values, got {state.size}")
    if err.size != N_FOOT:
        raise InvalidInputError(f"force_error must have {N_FOOT} values (6 legs x 3), got {err.size}")
    if not (np.all(np.isfinite(state)) and np.all(np.isfinite(err))):
        raise InvalidInputError("state and force_error must be finite")
    if not (np.isfinite(dt) and dt > 0):
        raise InvalidInputError(f"dt={dt!r} s must be finite and > 0")
    s_new, corr, _valid = _step_function()(state, err, float(dt), spec.params())
    return np.asarray(s_new, dtype=float).reshape(-1), np.asarray(corr, dtype=float).reshape(N_LEGS, 3)


def transition_matrix(spec: ImpedanceSpec, dt: float, axis: int = 2, ground_stiffness: float = 0.0) -> np.ndarray:
    """2x2 matrix of the unsaturated step for one axis, ``[x', v'] = T [x, v]`` (zero error input).

    With ``ground_stiffness = k_g`` > 0, the measured force closes the loop. A foot pushed by ``x``
    (negative: into the ground) meets a ground force ``F_meas = F_0 - k_g x``, measured one tick
    late, so ``e = k_g x`` about ``F_des = F_0``. The spectral radius then tells whether the loop
    is stable.
    """
    K, D, M = spec.stiffness[axis], spec.damping[axis], spec.mass[axis]
    den = M + dt * D + dt**2 * K
    # v' = (M v - dt (K + k_g) x) / den ;  x' = x + dt v'
    a_vx, a_vv = -dt * (K + ground_stiffness) / den, M / den
    return np.array([[1 + dt * a_vx, dt * a_vv], [a_vx, a_vv]])


def initial_state() -> np.ndarray:
    """Impedance state before the first tick (no correction, at rest)."""
    return np.zeros(IMPEDANCE_STATE.size)


__all__ = [
    "CONTACT_SEARCH_PARAMS",
    "ContactSearchSpec",
    "IMPEDANCE_PARAMS",
    "IMPEDANCE_STATE",
    "ImpedanceSpec",
    "contact_search_step_expr",
    "impedance_step",
    "impedance_step_expr",
    "impedance_step_function",
    "initial_state",
    "transition_matrix",
]
