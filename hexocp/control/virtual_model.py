"""Virtual model of the WV baseline: a virtual spring-damper on the body attitude and height.

Section 4 of the paper compares its method with a virtual-model controller ("WV", the model of
its ref. [29], Shi et al., Eqs. 2-16; see also refs. [25]-[28]). A virtual spring-damper
between the desired and the actual body pose produces a virtual wrench on the body. The support
legs realise that wrench through foot position compensations ``Delta^C P_i``.

**Virtual wrench** (body frame C, small angles, Euler rates used as body rates):

* ``M_y = k_pitch (beta_des - beta) + d_pitch (vbeta_des - vbeta)`` [N m]
* ``M_x = k_roll (gamma_des - gamma) + d_roll (vgamma_des - vgamma)`` [N m]
* ``F_z = k_height (H_des - H) + d_height (vH_des - vH)`` [N]

**Mapping to the feet** (the force-based mapping of refs. [28]/[29]):

1. Vertical force changes ``dF`` of the support legs realise the wrench with the smallest norm.
   With the lever arms ``r_i = C_P_i - c`` about the CoM, the 3 x 6 map is
   ``G = [[s_i], [s_i r_iy], [-s_i r_ix]]``, with ``s_i`` the support mask, so that
   ``G dF = [F_z, M_x, M_y]``. The solution is ``dF = G' (G G' + eps I)^-1 w``, with
   ``eps = distribution_eps * (1 + trace(G G') / 3)``. The small damping keeps it finite for
   collinear or fewer than three support feet.
2. A leg compliance turns each force change into a vertical foot displacement in C:
   ``Delta^C P_i = [0, 0, -dF_i / k_leg]``. A foot pushed down, into a ground of stiffness
   ``k_leg``, carries ``dF_i`` more. Each displacement is saturated at ``+-max_correction``.
   Swing legs get 0.

Signs (ZYX, DESIGN.md): a positive pitch is nose down. A nose too low gives ``M_y < 0``, so the
front feet extend (``Delta z < 0``) and the rear feet retract. A positive roll lifts the left
side. A roll above its target gives ``M_x < 0``, so the left feet retract (``Delta z > 0``).

**Gains** (:meth:`VirtualModelSpec.from_inertia`): each axis is a second-order system, with the
inertia of the whole robot about its CoM at the nominal pose (Pinocchio, from the URDF) and with
the total mass for the height. ``k = I w_n^2`` and ``d = 2 zeta w_n I``.

* ``f_n = 3 Hz``: well below the 1 kHz loop, and below the rocking mode of the body on its
  tripod (about 4 Hz, for ``k_leg = 5e5 N/m`` and the 1.5 m lever arms).
* ``zeta = 1`` (critical damping): the paper blames the WV scheme for its sudden attitude
  changes, so there is no overshoot on top.
* ``k_leg = 5e5 N/m``: a soft-terrain contact, about 16 mm of sinkage under the 8.2 kN load of
  a tripod leg.

On a ground of stiffness ``k_g``, the statics of the closed loop are
``(k_leg G G' + K) q = K q_des`` in ``q = [H, gamma, beta]``. With ``k_g = k_leg`` the loop does
not track fully, like the paper's WV ("complete attitude tracking was still not satisfied").
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..exceptions import InvalidInputError
from ..model.kinematics import is_finite
from ..model.layout import Field, VectorLayout

N_LEGS = 6

#: Measured / target body state (6 values each).
BODY_STATE = VectorLayout(
    "virtual_model_body_state",
    (
        Field("pitch", 1, "rad", "pitch beta (ZYX)"),
        Field("roll", 1, "rad", "roll gamma (ZYX)"),
        Field("height", 1, "m", "body height H above the support plane"),
        Field("pitch_rate", 1, "rad/s", "rate of beta"),
        Field("roll_rate", 1, "rad/s", "rate of gamma"),
        Field("height_rate", 1, "m/s", "rate of H"),
    ),
)

#: Parameters of the virtual model (9 values).
VIRTUAL_MODEL_PARAMS = VectorLayout(
    "virtual_model_params",
    (
        Field("k_pitch", 1, "N m/rad", "virtual pitch stiffness"),
        Field("d_pitch", 1, "N m s/rad", "virtual pitch damping"),
        Field("k_roll", 1, "N m/rad", "virtual roll stiffness"),
        Field("d_roll", 1, "N m s/rad", "virtual roll damping"),
        Field("k_height", 1, "N/m", "virtual height stiffness"),
        Field("d_height", 1, "N s/m", "virtual height damping"),
        Field("leg_stiffness", 1, "N/m", "k_leg: leg/contact compliance 1/k_leg maps dF to Delta z"),
        Field("max_correction", 1, "m", "saturation of each vertical foot correction"),
        Field("distribution_eps", 1, "-", "relative damping of the force distribution"),
    ),
)


def body_inertia(robot) -> tuple[float, np.ndarray]:
    """Total mass [kg] and 3x3 inertia [kg m^2] of the robot about its CoM, in C, at the nominal pose."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, robot.q_from_J(robot.J_nominal))
    total = model.inertias[0]  # the body (the fixed root link), already in C
    total = pin.Inertia(total.mass, total.lever.copy(), total.inertia.copy())
    for j in range(1, model.njoints):
        total = total + data.oMi[j].act(model.inertias[j])
    return float(total.mass), np.asarray(total.inertia, dtype=float)


def axis_inertia(robot) -> np.ndarray:
    """The inertia of the three virtual axes ``[I_yy, I_xx, m]`` (pitch, roll, height) [kg m^2, kg m^2, kg]."""
    mass, inertia = body_inertia(robot)
    return np.array([inertia[1, 1], inertia[0, 0], mass])


def axis_gains_expr(inertia, frequency, damping_ratio):
    """``[k_pitch, d_pitch, k_roll, d_roll, k_height, d_height]`` of natural frequencies ``frequency``
    [Hz] and damping ratios ``damping_ratio`` on the axis inertias ``inertia`` (:func:`axis_inertia`):
    ``k = I w^2``, ``d = 2 zeta w I`` with ``w = 2 pi f`` (numbers or CasADi)."""
    out = []
    for a in range(3):
        w = 2 * np.pi * frequency[a]
        out += [inertia[a] * w**2, 2 * damping_ratio[a] * w * inertia[a]]
    return ca.vertcat(*out)


def _positive(name, value, allow_zero=False) -> float:
    v = float(value)
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise InvalidInputError(f"{name}={value!r} must be finite and {'>=' if allow_zero else '>'} 0")
    return v


@dataclass(frozen=True)
class VirtualModelSpec:
    """Gains of the WV virtual model (see the module docstring for how they are chosen).

    Attributes:
        k_pitch: pitch stiffness [N m/rad]. d_pitch: pitch damping [N m s/rad].
        k_roll: roll stiffness [N m/rad]. d_roll: roll damping [N m s/rad].
        k_height: height stiffness [N/m]. d_height: height damping [N s/m].
        leg_stiffness: k_leg, the stiffness through which a force change becomes a foot
            displacement ``-dF / k_leg`` [N/m].
        max_correction: saturation of each vertical foot correction [m].
        distribution_eps: relative damping of the least-norm force distribution [-].
    """

    k_pitch: float
    d_pitch: float
    k_roll: float
    d_roll: float
    k_height: float
    d_height: float
    leg_stiffness: float = 5e5
    max_correction: float = 0.05
    distribution_eps: float = 1e-6

    def __post_init__(self):
        for name in ("k_pitch", "d_pitch", "k_roll", "d_roll", "k_height", "d_height", "distribution_eps"):
            object.__setattr__(self, name, _positive(name, getattr(self, name), allow_zero=True))
        for name in ("leg_stiffness", "max_correction"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))

    @classmethod
    def from_inertia(cls, robot, frequency_hz=3.0, damping_ratio=1.0, **kwargs) -> VirtualModelSpec:
        """Gains ``k = I w_n^2``, ``d = 2 zeta w_n I`` from the URDF inertia (pitch I_yy, roll I_xx, height m).

        Args:
            robot: the :class:`hexocp.model.robot.Robot`.
            frequency_hz: natural frequency f_n of each virtual axis [Hz]: one value, or three
                (pitch, roll, height).
            damping_ratio: zeta [-]: one value, or three.
            **kwargs: ``leg_stiffness``, ``max_correction``, ``distribution_eps``.
        """
        f = [_positive("frequency_hz", v) for v in np.broadcast_to(np.asarray(frequency_hz, dtype=float), (3,))]
        z = [_positive("damping_ratio", v, True) for v in np.broadcast_to(np.asarray(damping_ratio, dtype=float), (3,))]
        k = np.asarray(axis_gains_expr(ca.DM(axis_inertia(robot)), ca.DM(f), ca.DM(z))).reshape(-1)
        return cls(*(float(v) for v in k), **kwargs)

    def params(self) -> np.ndarray:
        """The :data:`VIRTUAL_MODEL_PARAMS` vector."""
        return VIRTUAL_MODEL_PARAMS.pack({f.name: getattr(self, f.name) for f in VIRTUAL_MODEL_PARAMS.fields})


def virtual_model_expr(measured, target, feet, support, com, params):
    """Symbolic virtual model: ``-> (wrench [F_z, M_x, M_y], dF (6), correction (18), valid)``.

    Args:
        measured: :data:`BODY_STATE` (6) of the body.
        target: :data:`BODY_STATE` (6) desired.
        feet: foot positions in C (18) [m], leg-major.
        support: support mask (6) (> 0.5: support).
        com: CoM in C (3) [m].
        params: :data:`VIRTUAL_MODEL_PARAMS` (9).

    Invalid (non-finite) input gives a zero wrench and zero corrections, and ``valid = 0``.
    """
    p = {f.name: params[VIRTUAL_MODEL_PARAMS.slice(f.name)] for f in VIRTUAL_MODEL_PARAMS.fields}
    e = target - measured
    M_y = p["k_pitch"] * e[0] + p["d_pitch"] * e[3]
    M_x = p["k_roll"] * e[1] + p["d_roll"] * e[4]
    F_z = p["k_height"] * e[2] + p["d_height"] * e[5]
    wrench = ca.vertcat(F_z, M_x, M_y)

    s = [ca.if_else(support[i] > 0.5, 1, 0) for i in range(N_LEGS)]
    cols = []
    for i in range(N_LEGS):
        r = feet[3 * i : 3 * i + 3] - com
        cols.append(s[i] * ca.vertcat(1, r[1], -r[0]))
    G = ca.horzcat(*cols)
    GGt = G @ G.T
    eps = p["distribution_eps"] * (1 + ca.trace(GGt) / 3) + 1e-12
    dF = G.T @ ca.solve(GGt + eps * ca.DM.eye(3), wrench)
    x_max = p["max_correction"]
    dz = ca.fmin(ca.fmax(-dF / p["leg_stiffness"], -x_max), x_max)
    corr = ca.vertcat(*[ca.vertcat(0, 0, dz[i]) for i in range(N_LEGS)])

    valid = ca.logic_and(is_finite(ca.vertcat(measured, target, feet, support, com, params)), 1)
    valid = ca.logic_and(valid, p["leg_stiffness"] > 0)
    valid = ca.logic_and(valid, x_max > 0)
    zero3, zero6, zero18 = ca.DM.zeros(3), ca.DM.zeros(N_LEGS), ca.DM.zeros(3 * N_LEGS)
    return (
        ca.if_else(valid, wrench, zero3),
        ca.if_else(valid, dF, zero6),
        ca.if_else(valid, corr, zero18),
        valid,
    )


def virtual_model_function() -> ca.Function:
    """CasADi Function ``virtual_model(measured[6], target[6], feet[18], support[6], com[3], params[9])
    -> (wrench[3], delta_force[6], correction[18], valid)``."""
    args = [
        ca.SX.sym("measured", BODY_STATE.size),
        ca.SX.sym("target", BODY_STATE.size),
        ca.SX.sym("feet", 3 * N_LEGS),
        ca.SX.sym("support", N_LEGS),
        ca.SX.sym("com", 3),
        ca.SX.sym("params", VIRTUAL_MODEL_PARAMS.size),
    ]
    return ca.Function(
        "virtual_model",
        args,
        list(virtual_model_expr(*args)),
        ["measured", "target", "feet", "support", "com", "params"],
        ["wrench", "delta_force", "correction", "valid"],
    )


_FUNCTION = None


def virtual_model(measured, target, feet, support, com, spec: VirtualModelSpec):
    """Numeric virtual model: ``-> (wrench (3), dF (6), correction (6, 3))``.

    Args:
        measured, target: :data:`BODY_STATE` (6): pitch, roll [rad], height [m] and their rates.
        feet: foot positions in C, (6, 3) or (18,) [m].
        support: support mask (6,).
        com: CoM in C (3,) [m] (``robot.com``).
        spec: :class:`VirtualModelSpec`.

    Returns:
        ``wrench = [F_z, M_x, M_y]`` [N, N m, N m], vertical force changes dF [N], and the
        corrections ``Delta^C P`` (6, 3) [m].

    Raises:
        InvalidInputError: wrong sizes or non-finite values.
    """
    global _FUNCTION
    arrays = {}
    for name, value, size in (
        ("measured", measured, 6),
        ("target", target, 6),
        ("feet", feet, 18),
        ("support", support, 6),
        ("com", com, 3),
    ):
        arr = np.asarray(value, dtype=float).reshape(-1)
        if arr.size != size:
            raise InvalidInputError(f"{name} must have {size} values, got shape {np.shape(value)}")
        if not np.all(np.isfinite(arr)):
            raise InvalidInputError(f"{name}={arr.tolist()} must be finite")
        arrays[name] = arr
    if _FUNCTION is None:
        _FUNCTION = virtual_model_function()
    w, dF, corr, _valid = _FUNCTION(*arrays.values(), spec.params())
    return (
        np.asarray(w, dtype=float).reshape(-1),
        np.asarray(dF, dtype=float).reshape(-1),
        np.asarray(corr, dtype=float).reshape(N_LEGS, 3),
    )


__all__ = [
    "axis_gains_expr",
    "axis_inertia",
    "BODY_STATE",
    "VIRTUAL_MODEL_PARAMS",
    "VirtualModelSpec",
    "body_inertia",
    "virtual_model",
    "virtual_model_expr",
    "virtual_model_function",
]
