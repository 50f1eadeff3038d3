"""Stage 1, the adjustable attitude domain (Eqs. 9-17 as redefined in ERRATA.md) and its safe target.

**Domain** (ERRATA.md, "The adjustable-attitude domain"). One angle at a time: axis k, the other
two held at their initial values,

* ``R1(D) = R(tau_ini + D e_k)`` (Eq. 10, ZYX);
* for every support leg, ``J_i(D) = IK(R1(D)^T (W_P_i0 - W_Q))`` with ``W_P_i0 = R(tau_ini) C_P_i0``,
  ``C_P_i0 = FK(J_i)`` (Eqs. 1, 41) and ``W_Q = W_V T_r`` (Eq. 11);
* ``g(D)`` = the smallest normalised margin to any joint limit of any support leg (an unreachable
  foot is a negative margin);
* ``dmax`` = first root of g for D > 0, ``dmin`` = first root for D < 0 (Eq. 16). With four or more
  support legs all of them enter g, which equals the intersection of Eq. (17) over the triples.

The angles of ``tau_ini`` are those of the body in the frame W of the adjustment cycle, and
``v_world`` is the body velocity expressed in that same W.

**Margins.** For ``J = [Jx, Jz, Jtheta]`` and limits ``[lo, hi]`` the normalised margins are
``(J - lo)/(hi - lo)`` and ``(hi - J)/(hi - lo)``. Only the sign of g decides its roots, and
``g >= 0`` holds exactly when every support joint is inside its box, so the online code evaluates
that conjunction directly, with each limit written as an inequality on the foot ``(x, y, z)`` in
B_i (corrected Eq. 2, no atan2 and no division): ``Kx Jx_lo <= x <= Kx Jx_hi``;
``L1^2 + (L2 + Kz Jz_lo)^2 <= y^2 + z^2 <= L1^2 + (L2 + Kz Jz_hi)^2`` (which also excludes an
unreachable foot, y^2 + z^2 < L1^2); and ``sin(Jtheta - lo) >= 0``, ``sin(hi - Jtheta) >= 0`` from
``q sin Jtheta = N = L1 z + r y``, ``q cos Jtheta = Dn = L1 y - r z`` (``q = y^2 + z^2``), which is exact
while ``hi - lo < 180 deg`` (checked when the functions are built). A joint within
:data:`MARGIN_TOL` of its range outside a limit counts as inside.

**Online form** (:func:`domain_function`): a fixed amount of work. Per axis and direction, a bracket
scan outward from 0 on :data:`GRID_STEPS` points of :data:`GRID_STEP` up to :data:`SEARCH_LIMIT`
(35 deg), then :data:`BISECTION_STEPS` bisection steps in the first bracket with ``g < 0``, which
gives :data:`RESOLUTION` (< 0.005 deg). The bound returned is the inner end of the final bracket,
so it is conservative by at most the resolution. If g has no root within the limit the limit is
returned (``|d| == SEARCH_LIMIT``; the status stays OK). A root between two grid points that is
followed by a recovery before the next grid point (an excursion shorter than 2.5 deg) is not seen.

**Beyond the paper** (ERRATA.md, "Two findings"): :func:`safe_target_function` scales a target
``tau_dir`` (already clamped per axis by Eq. 18) back along ``tau_dir - tau_ini`` by ``s in [0, 1]``
until the planned Eq. (8) trajectory from ``(tau_ini, vtau_ini, atau_ini)`` keeps every support joint
at least :data:`SAFE_MARGIN` (normalised) inside its limits at :data:`N_CHECK` times in (0, T_r],
with ``W_Q(t) = W_V t`` (Eq. 42). The margin is what keeps the trajectory inside between two check
times: with a margin of 0 the tests find joints that cross a limit between check times; with 1 %
the smallest margin seen on a 201-point grid stays above 0.7 %.

Units: angles [rad], positions [m], velocities [m/s], times [s].
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from functools import lru_cache

import casadi as ca
import numpy as np

from ..exceptions import DomainEmptyError, InvalidInputError, KinematicsError, SupportSetError, TimeDomainError
from ..model.kinematics import as_legs, fk_expr, is_finite
from ..model.layout import as_vector
from ..model.rotations import rot_x, rot_y, rot_z, rot_zyx_vec, rotation_matrix
from .attitude import normalised_coeffs

#: Search limit of the bracket scan on each side [rad] (35 deg).
SEARCH_LIMIT = float(np.radians(35.0))
#: Number of grid points of the bracket scan on each side.
GRID_STEPS = 14
#: Spacing of the bracket scan [rad] (2.5 deg).
GRID_STEP = SEARCH_LIMIT / GRID_STEPS
#: Bisection steps inside the first bracket.
BISECTION_STEPS = 9
#: Resolution of the domain bounds [rad] (2.5 deg / 2^9 = 0.0049 deg).
RESOLUTION = GRID_STEP / 2**BISECTION_STEPS
#: A normalised margin of at least -MARGIN_TOL counts as inside the limits.
MARGIN_TOL = 1e-9
#: Check times of the safe target: t_m = m T_r / N_CHECK, m = 1..N_CHECK.
N_CHECK = 8
#: Bisection steps on the scale s of the safe target (resolution 1/256).
SCALE_STEPS = 8
#: Normalised margin the safe target keeps at its check times (1 % of each joint's range), so
#: that the trajectory between two check times stays inside the limits.
SAFE_MARGIN = 0.01
#: Fewest support legs for a domain (Eq. 14 needs three feet).
MIN_SUPPORT = 3


class DomainStatus(IntEnum):
    """Status of :func:`domain_function` and :func:`safe_target_function` (first that applies)."""

    OK = 0
    NONFINITE_INPUT = 1  #: NaN, inf or |value| >= 1e9 in an input; outputs are zeros
    BAD_T_R = 2  #: T_r <= 0; outputs are zeros
    BAD_SUPPORT_MASK = 3  #: a support mask entry is neither 0 nor 1
    TOO_FEW_LEGS = 4  #: fewer than three support legs
    EMPTY = 5  #: the start (J, or the pose after W_Q with no attitude change) breaks a joint limit
    UNSAFE_AT_ZERO_SCALE = 6  #: safe target only: even s = 0 comes within SAFE_MARGIN along the trajectory


_REASONS = {
    DomainStatus.OK: "ok",
    DomainStatus.NONFINITE_INPUT: "an input is not finite",
    DomainStatus.BAD_T_R: "T_r must be > 0",
    DomainStatus.BAD_SUPPORT_MASK: "a support mask entry is neither 0 nor 1",
    DomainStatus.TOO_FEW_LEGS: f"fewer than {MIN_SUPPORT} support legs",
    DomainStatus.EMPTY: "the domain is empty: the start breaks a joint limit",
    DomainStatus.UNSAFE_AT_ZERO_SCALE: (
        "even holding tau_ini (s = 0) the planned trajectory comes within the safety margin of a joint limit"
    ),
}


# ---------------------------------------------------------------------------------------------
# joint limits of one leg as foot-space inequalities (corrected Eq. 2, Eq. 12)
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _LegBox:
    """Joint box of one leg, shrunk by a normalised margin, as thresholds on its foot in B_i."""

    L1: float
    L1sq: float
    l: tuple[float, float, float]
    x_lo: float  # Kx Jx_lo
    x_hi: float
    q_lo: float  # L1^2 + (L2 + Kz Jz_lo)^2, bound on y^2 + z^2
    q_hi: float
    c_lo: float  # cos / sin of the swing limits
    s_lo: float
    c_hi: float
    s_hi: float


def _leg_box(leg, margin: float) -> _LegBox:
    """The limits ``[lo + margin range, hi - margin range]`` of ``leg`` (margin normalised, may be < 0)."""
    lo, hi = np.asarray(leg.J_min, dtype=float), np.asarray(leg.J_max, dtype=float)
    rng = hi - lo
    lo, hi = lo + margin * rng, hi - margin * rng
    if not hi[2] - lo[2] < np.pi:
        raise InvalidInputError(
            f"leg {leg.index}: swing range {np.degrees(hi[2] - lo[2]):.6g} deg must be < 180 deg "
            "(sine form of the limits)"
        )
    r_lo, r_hi = leg.L2 + leg.Kz * lo[1], leg.L2 + leg.Kz * hi[1]
    if not r_lo > 0:
        raise InvalidInputError(
            f"leg {leg.index}: L2 + Kz Jz_min = {r_lo:.6g} m must be > 0 (foot below the swing axis)"
        )
    return _LegBox(
        L1=leg.L1,
        L1sq=leg.L1**2,
        l=tuple(leg.l),
        x_lo=leg.Kx * lo[0],
        x_hi=leg.Kx * hi[0],
        q_lo=leg.L1**2 + r_lo**2,
        q_hi=leg.L1**2 + r_hi**2,
        c_lo=float(np.cos(lo[2])),
        s_lo=float(np.sin(lo[2])),
        c_hi=float(np.cos(hi[2])),
        s_hi=float(np.sin(hi[2])),
    )


def _inside_b(box: _LegBox, x, y, z):
    """Symbolic 1 where the foot ``(x, y, z)`` in B_i (Eq. 3) has every joint inside ``box``.

    ``Jx = x/Kx``; ``Jz = (r - L2)/Kz`` with ``r^2 = y^2 + z^2 - L1^2``, so the Jz limits (which also
    imply reachability, r > 0) bound ``y^2 + z^2``; ``q sin(Jtheta - lo) = N cos(lo) - Dn sin(lo)`` and
    ``q sin(hi - Jtheta) = Dn sin(hi) - N cos(hi)`` with ``N = L1 z + r y``, ``Dn = L1 y - r z`` and
    ``q = y^2 + z^2 > 0`` (the corrected Eq. 2 without its atan2).
    """
    yz2 = y * y + z * z
    r = ca.sqrt(ca.fabs(yz2 - box.L1sq))  # finite garbage when unreachable; the Jz test fails then
    N = box.L1 * z + r * y
    Dn = box.L1 * y - r * z
    tests = [
        x >= box.x_lo,
        x <= box.x_hi,
        yz2 >= box.q_lo,
        yz2 <= box.q_hi,
        N * box.c_lo - Dn * box.s_lo >= 0,
        Dn * box.s_hi - N * box.c_hi >= 0,
    ]
    out = tests[0]
    for t in tests[1:]:
        out = ca.logic_and(out, t)
    return out


def _inside_c(box: _LegBox, P):
    return _inside_b(box, P[0] - box.l[0], P[1] - box.l[1], P[2] - box.l[2])


def _all_inside(boxes, free, feet):
    """1 where every support leg is inside its box; ``free[i]`` is 1 for a leg not in support."""
    out = None
    for box, f, P in zip(boxes, free, feet, strict=True):
        ok = ca.logic_or(_inside_c(box, P), f)
        out = ok if out is None else ca.logic_and(out, ok)
    return out


def support_inside_expr(robot, P, support, margin: float = 0.0):
    """Symbolic 1 where every support leg of feet ``P`` (6, 3) in C is inside its joint limits.

    Args:
        P: foot positions in the body frame C, (6, 3) [m].
        support: (6,) 0/1 mask of the support legs.
        margin: normalised margin to keep from each limit (a fraction of the joint's range) [-].
    """
    boxes = [_leg_box(leg, margin) for leg in robot.legs]
    free = [support[i] <= 0.5 for i in range(len(boxes))]
    return _all_inside(boxes, free, [P[i, :].T for i in range(len(boxes))])


# ---------------------------------------------------------------------------------------------
# common input handling of the symbolic functions
# ---------------------------------------------------------------------------------------------


def _inputs(robot, tau_ini, J, support, v_world, T_r, extra=()):
    """Sanitised inputs, input status, start check and support flags (shared by both functions)."""
    finite = is_finite(ca.vertcat(tau_ini, J, support, v_world, T_r, *extra))
    tau = ca.if_else(is_finite(tau_ini), tau_ini, ca.DM.zeros(3))  # tau_safe holds it on a bad status
    Jm = ca.if_else(finite, ca.reshape(J, 3, 6).T, ca.DM(robot.J_nominal))
    v = ca.if_else(finite, v_world, ca.DM.zeros(3))
    T = ca.if_else(finite, ca.fmax(T_r, 0), 0)
    sup = [support[i] > 0.5 for i in range(6)]
    free = [ca.logic_not(s) for s in sup]
    binary = 1
    n_sup = 0
    for i in range(6):
        binary = ca.logic_and(binary, ca.logic_or(support[i] == 0, support[i] == 1))
        n_sup = n_sup + sup[i]
    # the measured joints of every support leg inside their limits
    start_ok = 1
    for i, leg in enumerate(robot.legs):
        lo = np.asarray(leg.J_min) - MARGIN_TOL * (np.asarray(leg.J_max) - np.asarray(leg.J_min))
        hi = np.asarray(leg.J_max) + MARGIN_TOL * (np.asarray(leg.J_max) - np.asarray(leg.J_min))
        inside = 1
        for k in range(3):
            inside = ca.logic_and(inside, ca.logic_and(Jm[i, k] >= lo[k], Jm[i, k] <= hi[k]))
        start_ok = ca.logic_and(start_ok, ca.logic_or(inside, free[i]))
    pre = ca.if_else(
        ca.logic_not(finite),
        int(DomainStatus.NONFINITE_INPUT),
        ca.if_else(
            ca.logic_not(T_r > 0),
            int(DomainStatus.BAD_T_R),
            ca.if_else(
                ca.logic_not(binary),
                int(DomainStatus.BAD_SUPPORT_MASK),
                ca.if_else(n_sup < MIN_SUPPORT, int(DomainStatus.TOO_FEW_LEGS), 0),
            ),
        ),
    )
    return tau, Jm, v, T, free, pre, start_ok


# ---------------------------------------------------------------------------------------------
# the online domain (Eqs. 9-17)
# ---------------------------------------------------------------------------------------------


def _axis_forms(tau, D):
    """Per axis k and leg i: ``R1(d)^T D_i = e + cos(d) a + sin(d) b`` exactly (Eq. 10).

    ``R1(d) = R(tau + d e_k)``; returns ``forms[k][i] = (e, a, b)`` (lists of 3 scalars, 0 where
    the term vanishes), the foot in C at the end of the cycle.
    """
    alpha, beta, gamma = tau[0], tau[1], tau[2]
    Rzt, Ryt, Rxt = rot_z(alpha).T, rot_y(beta).T, rot_x(gamma).T
    M = Rxt @ Ryt  # yaw: R1^T = Rx^T Ry^T Rz(-d) Rz(alpha)^T
    forms = [[], [], []]
    for Di in D:
        d = Rzt @ Di
        # yaw: Rz(-d) d = cos [dx, dy, 0] + sin [dy, -dx, 0] + [0, 0, dz]
        e, a, b = M[:, 2] * d[2], M[:, 0] * d[0] + M[:, 1] * d[1], M[:, 0] * d[1] - M[:, 1] * d[0]
        forms[0].append(([e[j] for j in range(3)], [a[j] for j in range(3)], [b[j] for j in range(3)]))
        u = Ryt @ d
        # pitch: Rx^T Ry(-d) u, with Ry(-d) u = cos [ux, 0, uz] + sin [-uz, 0, ux] + [0, uy, 0]
        e, a, b = Rxt[:, 1] * u[1], Rxt[:, 0] * u[0] + Rxt[:, 2] * u[2], Rxt[:, 2] * u[0] - Rxt[:, 0] * u[2]
        forms[1].append(([e[j] for j in range(3)], [a[j] for j in range(3)], [b[j] for j in range(3)]))
        w = Rxt @ u
        # roll: Rx(-d) w = cos [0, wy, wz] + sin [0, wz, -wy] + [wx, 0, 0]
        forms[2].append(([w[0], 0, 0], [0, w[1], w[2]], [0, w[2], -w[1]]))
    return forms


def _inside_at(boxes, free, forms_k, cd, sd):
    """All support legs inside at ``cos(d) = cd``, ``sin(d) = sd`` (every foot ``e + cd a + sd b``)."""
    feet = [[e[j] + cd * a[j] + sd * b[j] for j in range(3)] for e, a, b in forms_k]
    return _all_inside(boxes, free, feet)


def _first_root(inside, sign):
    """First root of g on the side ``sign`` (+1/-1) [rad]: bracket scan, then bisection.

    ``inside(cd, sd)`` is 1 where every support leg is inside at ``cos(d) = cd``, ``sin(d) = sd``.
    ``sign`` may be symbolic (a kernel serves both sides). The bisection tracks ``cos`` and ``sin``
    of the inner end by exact rotations through the constant half-widths, so it needs no
    trigonometric call.
    """
    outside = []
    for j in range(1, GRID_STEPS + 1):
        d = j * GRID_STEP  # cos is even and sin odd: the point sign * d
        outside.append(ca.logic_not(inside(np.cos(d), sign * np.sin(d))))
    lim = SEARCH_LIMIT  # inner end of the first bracket that ends outside
    a, ca_, sa_ = sign * lim, ca.SX(np.cos(lim)), sign * np.sin(lim)
    found = 0
    for j in range(GRID_STEPS, 0, -1):
        d, o = (j - 1) * GRID_STEP, outside[j - 1]
        a, ca_, sa_ = a + o * (sign * d - a), ca_ + o * (np.cos(d) - ca_), sa_ + o * (sign * np.sin(d) - sa_)
        found = ca.logic_or(found, o)
    for n in range(BISECTION_STEPS):
        half = GRID_STEP / 2 ** (n + 1)
        ch, sh = np.cos(half), sign * np.sin(half)
        cm, sm = ca_ * ch - sa_ * sh, sa_ * ch + ca_ * sh  # cos, sin of a + sign half
        ins = inside(cm, sm)
        a, ca_, sa_ = a + ins * (sign * half), ca_ + ins * (cm - ca_), sa_ + ins * (sm - sa_)
    return ca.if_else(found, a, sign * lim)


#: Values of one axis' foot forms ``(e, a, b)`` of the six legs, flattened (leg-major).
_FORM_SIZE = 6 * 9


def _flat_forms(forms_k):
    return ca.vertcat(*[v for e, a, b in forms_k for v in (*e, *a, *b)])


def _unflat_forms(v):
    return [
        ([v[9 * i + j] for j in range(3)], [v[9 * i + 3 + j] for j in range(3)], [v[9 * i + 6 + j] for j in range(3)])
        for i in range(6)
    ]


@lru_cache(maxsize=8)
def _domain_kernels(robot) -> tuple[ca.Function, ca.Function]:
    """The two kernels of :func:`domain_expr`, called (never inlined) so that the generated C holds
    each once: ``domain_inside(forms[54], free[6], cd, sd) -> ok`` (every support leg inside at one
    rotation) and ``domain_first_root(forms[54], free[6], sign) -> bound`` (one side of one axis)."""
    boxes = [_leg_box(leg, -MARGIN_TOL) for leg in robot.legs]
    forms, free = ca.SX.sym("forms", _FORM_SIZE), ca.SX.sym("free", 6)
    cd, sd, sign = ca.SX.sym("cd"), ca.SX.sym("sd"), ca.SX.sym("sign")
    fk = _unflat_forms(forms)
    ok = _inside_at(boxes, [free[i] for i in range(6)], fk, cd, sd)
    inside = ca.Function(
        "domain_inside", [forms, free, cd, sd], [ok], ["forms", "free", "cd", "sd"], ["ok"], {"never_inline": True}
    )
    root = _first_root(lambda c, s: inside(forms, free, c, s), sign)
    first_root = ca.Function(
        "domain_first_root", [forms, free, sign], [root], ["forms", "free", "sign"], ["bound"], {"never_inline": True}
    )
    return inside, first_root


def domain_expr(robot, tau_ini, J, support, v_world, T_r):
    """Symbolic domain ``(dmin (3), dmax (3), status)`` of Eqs. (9)-(17) as defined in ERRATA.md.

    Args:
        tau_ini: initial attitude [yaw, pitch, roll] in W [rad].
        J: measured actuator coordinates, 18 leg-major values [m, m, rad].
        support: (6,) 0/1 mask of the support legs.
        v_world: body velocity in W [m/s] (Eq. 11: ``W_Q = W_V T_r``).
        T_r: adjustment time [s].
    """
    tau, Jm, v, T, free, pre, start_ok = _inputs(robot, tau_ini, J, support, v_world, T_r)
    R0 = rot_zyx_vec(tau)
    P0 = fk_expr(robot, Jm)  # Eq. (1), once per leg
    WQ = v * T  # Eq. (11)
    D = [R0 @ P0[i, :].T - WQ for i in range(6)]  # W_P_i0 - W_Q (Eq. 41)
    forms = [_flat_forms(f) for f in _axis_forms(tau, D)]
    inside, first_root = _domain_kernels(robot)
    free_v = ca.vertcat(*free)
    g0_ok = inside(forms[1], free_v, 1.0, 0.0)  # no attitude change
    status = ca.if_else(pre != 0, pre, ca.if_else(ca.logic_and(start_ok, g0_ok), 0, int(DomainStatus.EMPTY)))
    ok = status == 0
    dmin = ca.vertcat(*[first_root(forms[k], free_v, -1) for k in range(3)])
    dmax = ca.vertcat(*[first_root(forms[k], free_v, +1) for k in range(3)])
    return ca.cse(ca.if_else(ok, dmin, 0)), ca.cse(ca.if_else(ok, dmax, 0)), status


@lru_cache(maxsize=8)
def _domain_function_cached(robot) -> ca.Function:
    tau_ini = ca.SX.sym("tau_ini", 3)
    J = ca.SX.sym("J", 18)
    support = ca.SX.sym("support", 6)
    v_world = ca.SX.sym("v_world", 3)
    T_r = ca.SX.sym("T_r")
    out = ca.cse(ca.vertcat(*domain_expr(robot, tau_ini, J, support, v_world, T_r)))
    return ca.Function(
        "domain",
        [tau_ini, J, support, v_world, T_r],
        [out[0:3], out[3:6], out[6]],
        ["tau_ini", "J", "support", "v_world", "T_r"],
        ["dmin", "dmax", "status"],
        {"never_inline": True},  # a call in the controller's cycle start: the generated C holds it once
    )


def domain_function(robot) -> ca.Function:
    """CasADi Function ``domain(tau_ini(3), J(18), support(6), v_world(3), T_r) -> dmin(3), dmax(3), status``.

    The adjustable attitude domain of Eqs. (9)-(17) as defined in ERRATA.md: ``dmin``/``dmax`` [rad]
    are the first roots of g on each side, per angle [yaw, pitch, roll], found by a bracket scan
    on a 2.5 deg grid to :data:`SEARCH_LIMIT` (35 deg) and 9 bisection steps (resolution
    :data:`RESOLUTION`, conservative). If there is no root within 35 deg the bound is +-35 deg
    (status OK). ``status`` is a :class:`DomainStatus`; unless it is OK, ``dmin = dmax = 0``.
    Fixed work, SX, no branches at run time: ready for code generation as ``hexocp_domain``.
    """
    return _domain_function_cached(robot)


# ---------------------------------------------------------------------------------------------
# the safe target (combined axes and the whole trajectory)
# ---------------------------------------------------------------------------------------------


def check_times() -> np.ndarray:
    """Normalised check times ``t_m / T_r = m / N_CHECK``, m = 1..N_CHECK, of the safe target [-]."""
    return np.arange(1, N_CHECK + 1) / N_CHECK


def _safe_prepare_expr(robot, tau_ini, vtau_ini, atau_ini, tau_dir, J, support, v_world, T_r):
    """What every scale test of :func:`safe_target_expr` reads: ``(tau, Dtau, checks, free, pre,
    start_ok)`` with ``checks`` a list over the check times of ``(p, q, feet_w)``, the attitude
    ``p + s q`` of the scale s and the support feet in W at that time."""
    tau, Jm, v, T, free, pre, start_ok = _inputs(
        robot, tau_ini, J, support, v_world, T_r, extra=(vtau_ini, atau_ini, tau_dir)
    )
    finite = pre != int(DomainStatus.NONFINITE_INPUT)
    vt = ca.if_else(finite, vtau_ini, ca.DM.zeros(3))
    at = ca.if_else(finite, atau_ini, ca.DM.zeros(3))
    Dtau = ca.if_else(finite, tau_dir, tau) - tau
    Tpos = ca.fmax(T, 1e-6)
    zero = ca.DM.zeros(3)
    c_free = normalised_coeffs(tau, vt, at, tau, Tpos)  # Eq. (8) with tau_dir = tau_ini
    c_unit = normalised_coeffs(zero, zero, zero, Dtau, Tpos)  # the part linear in tau_dir - tau_ini
    R0 = rot_zyx_vec(tau)
    P0 = fk_expr(robot, Jm)
    W0 = [R0 @ P0[i, :].T for i in range(6)]
    checks = []
    for sig in check_times():
        p = sum(c_free[k] * sig**k for k in range(7))
        q = sum(c_unit[k] * sig**k for k in range(7))
        checks.append((p, q, ca.vertcat(*[Wi - v * (T * sig) for Wi in W0])))
    return tau, Dtau, checks, ca.vertcat(*free), pre, start_ok


def _safe_search(check, tau, Dtau, checks, free, pre, start_ok):
    """The scale search of :func:`safe_target_expr` on the prepared quantities (SX or MX):
    ``check(p, q, feet_w, free, s)`` is :func:`_safe_kernel`."""

    def passes(s):
        out = None
        for p, q, feet_w in checks:
            ok = check(p, q, feet_w, free, s)
            out = ok if out is None else ca.logic_and(out, ok)
        return out

    ok0, ok1 = passes(0), passes(1)
    a = 0
    for n in range(SCALE_STEPS):
        half = 0.5 ** (n + 1)
        a = a + passes(a + half) * half
    s = ca.if_else(ok1, 1, a)
    status = ca.if_else(
        pre != 0,
        pre,
        ca.if_else(start_ok, ca.if_else(ok0, 0, int(DomainStatus.UNSAFE_AT_ZERO_SCALE)), int(DomainStatus.EMPTY)),
    )
    s = ca.if_else(status == 0, s, 0)
    return tau + s * Dtau, s, status


def safe_target_expr(robot, tau_ini, vtau_ini, atau_ini, tau_dir, J, support, v_world, T_r):
    """Symbolic safe target ``(tau_safe (3), scale, status)``.

    ``tau_safe = tau_ini + s (tau_dir - tau_ini)`` with s = 1 if that passes, otherwise the result
    of :data:`SCALE_STEPS` bisection steps on [0, 1] (a passing s, within 1/256 of a failing one).
    A scale s passes when, along the Eq. (8) polynomial from ``(tau_ini, vtau_ini, atau_ini)`` to
    ``tau_ini + s (tau_dir - tau_ini)`` over ``T_r``, every support leg keeps a normalised margin of at
    least :data:`SAFE_MARGIN` at ``t_m = m T_r / N_CHECK`` (m = 1..8), with the support feet
    ``C_P_i(t) = R(tau(t))^T (W_P_i0 - W_V t)`` (Eq. 42). If even s = 0 fails, ``s = 0`` and the
    status is UNSAFE_AT_ZERO_SCALE; on any other non-OK status ``s = 0`` and ``tau_safe = tau_ini``
    (zeros if an input is not finite).
    """
    prepared = _safe_prepare_expr(robot, tau_ini, vtau_ini, atau_ini, tau_dir, J, support, v_world, T_r)
    return _safe_search(_safe_kernel(robot), *prepared)


@lru_cache(maxsize=8)
def _safe_kernel(robot) -> ca.Function:
    """``safe_check(p[3], q[3], feet_w[18], free[6], s) -> ok``: every support leg keeps
    :data:`SAFE_MARGIN` at one check time of the scale ``s`` (attitude ``p + s q``, feet ``feet_w`` in
    W); called, never inlined, so that the generated C holds it once."""
    boxes = [_leg_box(leg, SAFE_MARGIN) for leg in robot.legs]
    p, q, feet_w = ca.SX.sym("p", 3), ca.SX.sym("q", 3), ca.SX.sym("feet_w", 18)
    free, s = ca.SX.sym("free", 6), ca.SX.sym("s")
    RT = rot_zyx_vec(p + s * q).T
    ok = _all_inside(boxes, [free[i] for i in range(6)], [RT @ feet_w[3 * i : 3 * i + 3] for i in range(6)])
    return ca.Function(
        "safe_check", [p, q, feet_w, free, s], [ok], ["p", "q", "feet_w", "free", "s"], ["ok"], {"never_inline": True}
    )


@lru_cache(maxsize=8)
def _safe_target_function_cached(robot) -> ca.Function:
    names = ["tau_ini", "vtau_ini", "atau_ini", "tau_dir", "J", "support", "v_world", "T_r"]
    sizes = [3, 3, 3, 3, 18, 6, 3, 1]
    sx = [ca.SX.sym(n, k) for n, k in zip(names, sizes, strict=True)]
    tau, Dtau, checks, free, pre, start_ok = _safe_prepare_expr(robot, *sx)
    outs = [tau, Dtau, *[v for c in checks for v in c], free, pre, start_ok]
    prepare = ca.Function("safe_prepare", sx, ca.cse(outs))
    # the search in MX: its 80 calls of the kernel pass the prepared vectors by pointer
    mx = [ca.MX.sym(n, k) for n, k in zip(names, sizes, strict=True)]
    o = prepare(*mx)
    n = len(checks)
    checks_mx = [tuple(o[2 + 3 * m + j] for j in range(3)) for m in range(n)]
    tau_safe, scale, status = _safe_search(_safe_kernel(robot), o[0], o[1], checks_mx, *o[2 + 3 * n :])
    return ca.Function(
        "safe_target",
        mx,
        [tau_safe, scale, status],
        names,
        ["tau_safe", "scale", "status"],
        {"never_inline": True},  # called in the controller's cycle start: the generated C holds it once
    )


def safe_target_function(robot) -> ca.Function:
    """CasADi Function ``safe_target(tau_ini, vtau_ini, atau_ini, tau_dir, J(18), support(6), v_world, T_r)
    -> tau_safe(3), scale, status`` (combined axes and the whole trajectory; see :func:`safe_target_expr`).
    """
    return _safe_target_function_cached(robot)


# ---------------------------------------------------------------------------------------------
# numeric wrappers
# ---------------------------------------------------------------------------------------------


def support_mask(support) -> np.ndarray:
    """(6,) 0/1 float mask from a mask or from leg numbers 1..6.

    A sequence of six values that are all 0 or 1 (or booleans) is a mask; a set, or any other
    sequence, is read as leg numbers, e.g. ``{1, 3, 5}``.

    Raises:
        SupportSetError: a leg number outside 1..6, or fewer than three support legs.
    """
    if not isinstance(support, (set, frozenset)):
        arr = np.asarray(support)
        if arr.shape == (6,) and np.all((arr == 0) | (arr == 1)):
            mask = arr.astype(float)
            _check_count(mask, support)
            return mask
    try:
        legs = sorted({int(n) for n in support})
    except (TypeError, ValueError) as exc:
        raise SupportSetError(f"support = {support!r} is neither a 0/1 mask of 6 legs nor leg numbers 1..6") from exc
    bad = [n for n in legs if not 1 <= n <= 6]
    if bad:
        raise SupportSetError(f"support = {support!r}: leg numbers {bad} are outside 1..6")
    mask = np.zeros(6)
    mask[np.array(legs, dtype=int) - 1] = 1.0
    _check_count(mask, support)
    return mask


def _check_count(mask, support):
    n = int(mask.sum())
    if n < MIN_SUPPORT:
        raise SupportSetError(
            f"support = {support!r} has {n} support legs, at least {MIN_SUPPORT} are needed for a domain (Eq. 14)"
        )


def _vec3(x, name) -> np.ndarray:
    return as_vector(x, 3, name)


def _check_T_r(T_r) -> float:
    T_r = float(T_r)
    if not (np.isfinite(T_r) and T_r > 0):
        raise TimeDomainError(f"T_r = {T_r} s must be finite and > 0")
    return T_r


def _empty_reason(robot, tau_ini, J, mask, v_world, T_r) -> str:
    """Which support joint breaks its limit at the start (numeric ``robot.ik``)."""
    for i in np.flatnonzero(mask):
        leg = robot.legs[i]
        lo, hi = np.asarray(leg.J_min), np.asarray(leg.J_max)
        for k, name in enumerate(("Jx", "Jz", "Jtheta")):
            if not lo[k] - MARGIN_TOL <= J[i, k] <= hi[k] + MARGIN_TOL:
                return f"leg {leg.index}: start {name} = {J[i, k]:.6g} is outside its limits [{lo[k]:.6g}, {hi[k]:.6g}]"
    R0 = rotation_matrix(tau_ini)
    P = robot.fk(J)
    P1 = (P @ R0.T - v_world * T_r) @ R0  # rows: R0^T (R0 P_i - W_Q)
    P1[mask == 0] = P[mask == 0]
    try:
        robot.ik(P1)
    except KinematicsError as exc:
        return f"after W_Q = W_V T_r = {(v_world * T_r).tolist()} m with no attitude change: {exc}"
    return _REASONS[DomainStatus.EMPTY]


@dataclass(frozen=True)
class DomainResult:
    """Adjustable attitude domain (Eq. 16) per angle [yaw, pitch, roll].

    Attributes:
        dmin: lower bounds ``Delta tau_min`` (3) [rad], <= 0.
        dmax: upper bounds ``Delta tau_max`` (3) [rad], >= 0.
        status: the :class:`DomainStatus`.
        reason: a sentence that explains the status.
    """

    dmin: np.ndarray
    dmax: np.ndarray
    status: DomainStatus
    reason: str

    @property
    def ok(self) -> bool:
        return self.status == DomainStatus.OK

    @property
    def at_search_limit(self) -> np.ndarray:
        """(2, 3) booleans: bound equals the search limit (no root within 35 deg), rows dmin, dmax."""
        return np.vstack([np.abs(self.dmin) >= SEARCH_LIMIT - 1e-12, np.abs(self.dmax) >= SEARCH_LIMIT - 1e-12])


def adjustable_domain(robot, tau_ini, J, support, v_world, T_r, *, strict: bool = False) -> DomainResult:
    """Numeric adjustable attitude domain (Eqs. 9-17, ERRATA.md) through :func:`domain_function`.

    Args:
        tau_ini: initial attitude [yaw, pitch, roll] in W [rad].
        J: actuator coordinates (6, 3) or 18 leg-major values [m, m, rad].
        support: 0/1 mask of six legs, or leg numbers such as ``{1, 3, 5}``.
        v_world: body velocity in W [m/s].
        T_r: adjustment time [s], > 0.
        strict: raise :class:`DomainEmptyError` instead of returning an EMPTY status.

    Raises:
        InvalidInputError: a non-finite value or a wrong shape (the message names it).
        SupportSetError: fewer than three support legs, or a bad leg number.
        TimeDomainError: T_r not finite or not > 0.
        DomainEmptyError: only with ``strict``, when the start breaks a joint limit.
    """
    tau_ini = _vec3(tau_ini, "tau_ini")
    J = as_legs(J, "J")
    mask = support_mask(support)
    v_world = _vec3(v_world, "v_world")
    T_r = _check_T_r(T_r)
    dmin, dmax, status = domain_function(robot)(tau_ini, J.reshape(-1), mask, v_world, T_r)
    status = DomainStatus(int(status))
    reason = _REASONS[status]
    if status == DomainStatus.EMPTY:
        reason = _empty_reason(robot, tau_ini, J, mask, v_world, T_r)
        if strict:
            raise DomainEmptyError(f"adjustable attitude domain is empty: {reason}")
    return DomainResult(np.asarray(dmin).ravel(), np.asarray(dmax).ravel(), status, reason)


@dataclass(frozen=True)
class SafeTargetResult:
    """Target after the combined-axis and trajectory checks.

    Attributes:
        tau_safe: ``tau_ini + scale (tau_dir - tau_ini)`` (3) [rad].
        scale: s in [0, 1].
        status: the :class:`DomainStatus`.
        reason: a sentence that explains the status.
    """

    tau_safe: np.ndarray
    scale: float
    status: DomainStatus
    reason: str

    @property
    def ok(self) -> bool:
        return self.status == DomainStatus.OK


def safe_target(robot, tau_ini, vtau_ini, atau_ini, tau_dir, J, support, v_world, T_r) -> SafeTargetResult:
    """Numeric safe target through :func:`safe_target_function` (inputs as :func:`adjustable_domain`).

    Args:
        vtau_ini, atau_ini: IMU rates [rad/s] and accelerations [rad/s^2] of the angles.
        tau_dir: target attitude, already clamped per axis by Eq. (18) [rad].

    Raises:
        InvalidInputError, SupportSetError, TimeDomainError: as :func:`adjustable_domain`.
    """
    names = ("tau_ini", "vtau_ini", "atau_ini", "tau_dir")
    vecs = [_vec3(x, n) for x, n in zip((tau_ini, vtau_ini, atau_ini, tau_dir), names, strict=True)]
    J = as_legs(J, "J")
    mask = support_mask(support)
    v_world = _vec3(v_world, "v_world")
    T_r = _check_T_r(T_r)
    tau_safe, s, status = safe_target_function(robot)(*vecs, J.reshape(-1), mask, v_world, T_r)
    status = DomainStatus(int(status))
    reason = _REASONS[status]
    if status == DomainStatus.EMPTY:
        reason = _empty_reason(robot, vecs[0], J, mask, np.zeros(3), T_r)
    return SafeTargetResult(np.asarray(tau_safe).ravel(), float(s), status, reason)


__all__ = [
    "BISECTION_STEPS",
    "DomainResult",
    "DomainStatus",
    "GRID_STEP",
    "GRID_STEPS",
    "MARGIN_TOL",
    "MIN_SUPPORT",
    "N_CHECK",
    "RESOLUTION",
    "SAFE_MARGIN",
    "SCALE_STEPS",
    "SEARCH_LIMIT",
    "SafeTargetResult",
    "adjustable_domain",
    "check_times",
    "domain_expr",
    "domain_function",
    "safe_target",
    "safe_target_expr",
    "safe_target_function",
    "support_inside_expr",
]
