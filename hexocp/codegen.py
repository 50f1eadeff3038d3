"""Embedded C from the CasADi formulation (DESIGN.md, "Embedded C (solvers/)").

One declarative :data:`REGISTRY` lists the functions that the robot's 1 kHz controller links.
:func:`generate` turns the available entries into ``hexocp.c`` / ``hexocp.h`` with ONE CasADi
:class:`casadi.CodeGenerator` (``casadi_real`` = double, ``casadi_int`` = int, locals kept in the
work vector ``w`` so that the whole scratch memory is static and given by the ``*_work``
functions), plus ``CMakeLists.txt``, ``example/main.c``, ``tests/test_hexocp.c``, ``README.md``
and ``manifest.json``. The output is deterministic (sorted keys, no timestamps, no absolute
paths), so :func:`check` can compare a fresh generation byte for byte with ``solvers/``.

:func:`load` compiles the sources once (cache keyed by their hash, in ``<dir>/build/`` or the
user cache), loads them with ctypes through CasADi's standard C API (``f``, ``f_work``,
``f_n_in``, ``f_sparsity_in``, ...) and returns a :class:`GeneratedLibrary` whose functions take
and return NumPy arrays, with every buffer allocated once.

Every C function takes dense columns; an ``(n,)`` port is a column of n doubles, an ``(r, c)``
port is stored column-major (CasADi's order). Leg-major 18-vectors are
``[leg1 x, y, z, leg2 x, y, z, ...]``.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import importlib
import importlib.util
import json
import os
import re
import shlex
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from .exceptions import CodegenError, InvalidInputError

#: Base name of the generated C source and of its one header.
LIB_NAME = "hexocp"
#: Options of the one CodeGenerator (recorded, with the CasADi version, in the manifest).
CODEGEN_OPTIONS: dict = {
    "casadi_int": "int",
    "casadi_real": "double",
    "with_header": True,
    "verbose": True,
    "avoid_stack": True,  # SX locals go to w: the *_work sizes are the whole scratch memory
}
#: Strict flags for all hand-written C (example, C tests, bench harness).
STRICT_FLAGS: tuple[str, ...] = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")
#: The one relaxation allowed for the CasADi-generated sources: they leave iw/w/mem unused
#: (acados issue #13, casadi issue #1741).
GENERATED_EXTRA_FLAGS: tuple[str, ...] = ("-Wno-unused-parameter",)
#: Name of the bench input set whose cases carry no suffix (``hexocp_fk.c``).
DEFAULT_SET = "default"
#: Inputs of magnitude >= this are replaced before use by the guarded builders [SI units].
GUARD_BOUND = 1e9
#: Magnitude bound of polynomial coefficients accepted by ``hexocp_attitude_eval``.
COEFF_GUARD_BOUND = 1e100
#: sizeof(void*) used for the byte counts of sz_arg / sz_res in the manifest (64-bit target).
POINTER_BYTES = 8
MANIFEST_FORMAT = 1


# ---------------------------------------------------------------------------------------------
# registry
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Port:
    """One dense input or output of a generated function.

    Attributes:
        name: C-visible name (``name_in(i)`` / ``name_out(i)``).
        shape: ``(n,)`` for a column of n values, ``(r, c)`` for a matrix stored column-major.
        unit: SI unit(s) of the values, e.g. ``"m"``, ``"m, m, rad"``, ``"-"``.
        doc: one line.
        layout: for flat controller vectors, the :class:`hexocp.layout.VectorLayout` naming its
            slices (described in the manifest).
    """

    name: str
    shape: tuple[int, ...]
    unit: str
    doc: str = ""
    layout: object | None = field(default=None, compare=False)

    def __post_init__(self):
        shape = (self.shape,) if isinstance(self.shape, int) else tuple(int(s) for s in self.shape)
        object.__setattr__(self, "shape", shape)
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", self.name):
            raise CodegenError(f"port name {self.name!r} is not a C identifier")
        if len(shape) not in (1, 2) or min(shape) < 1:
            raise CodegenError(f"port {self.name!r}: {shape=} must be (n,) or (r, c) with positive sizes")
        if not self.unit:
            raise CodegenError(f"port {self.name!r} has no unit (use '-' for dimensionless)")
        if self.layout is not None and getattr(self.layout, "size", None) != self.size:
            raise CodegenError(f"port {self.name!r}: layout size {self.layout.size} != port size {self.size}")

    @property
    def rows(self) -> int:
        return self.shape[0]

    @property
    def cols(self) -> int:
        return self.shape[1] if len(self.shape) == 2 else 1

    @property
    def size(self) -> int:
        return self.rows * self.cols

    def describe(self) -> dict:
        out = {"name": self.name, "shape": list(self.shape), "size": self.size, "unit": self.unit, "doc": self.doc}
        if self.layout is not None:
            out["fields"] = self.layout.describe()
        return out


@dataclass(frozen=True)
class HostileCase:
    """A bad input set for the fuzz tests.

    Attributes:
        label: what is wrong with it.
        inputs: one value per input port.
        flagged: True if the status output must be non-zero (only for functions with a status).
    """

    label: str
    inputs: tuple
    flagged: bool = True


@dataclass(frozen=True)
class FunctionSpec:
    """One generated C function: adding a function to the controller is one of these.

    Attributes:
        name: C name (``hexocp_...``).
        build: ``robot -> casadi.Function`` with the inputs and outputs of ``inputs`` /
            ``outputs`` in order (same sizes; names and shapes are conformed on generation).
        inputs, outputs: the dense ports, with units.
        sample: ``(robot, rng) -> tuple`` of random, mostly valid inputs (one value per port),
            used by the C-vs-CasADi tests.
        nominal: ``robot -> {set name: tuple of inputs}``: deterministic, valid input sets for the
            C tests, the example and the benchmark. The set :data:`DEFAULT_SET` is mandatory;
            another set ``s`` appears in the bench as ``<name>_<s>.<impl>``.
        python: optional ``robot -> callable(*inputs)``: the numeric Python path (benchmarked).
        hostile: optional ``(robot, rng) -> iterable of HostileCase`` beyond the generic ones
            (NaN, inf, huge values in each input).
        status: name of the status output (0 = OK), or None.
        error_bits: for a bit-set status, the bits that mean "not ok" (others are informational,
            e.g. ``hexocp.controller.ERROR_BITS``); None: any non-zero status is bad.
        requires: ``"module:attribute"`` that must exist for the entry to be generated.
        doc: one line for the manifest and README.
        tolerant: names of inputs whose non-finite entries are replaced by a documented default
            instead of being flagged (e.g. the OCP's warm start); outputs must stay finite.
    """

    name: str
    build: Callable
    inputs: tuple[Port, ...]
    outputs: tuple[Port, ...]
    sample: Callable
    nominal: Callable
    python: Callable | None = None
    hostile: Callable | None = None
    status: str | None = None
    error_bits: int | None = None
    requires: str | None = None
    doc: str = ""
    tolerant: tuple[str, ...] = ()

    def __post_init__(self):
        if not re.fullmatch(r"hexocp_[a-z0-9_]+", self.name):
            raise CodegenError(f"function name {self.name!r} must match hexocp_[a-z0-9_]+")
        names = [p.name for p in self.inputs + self.outputs]
        if len(set(p.name for p in self.inputs)) != len(self.inputs) or len(
            set(p.name for p in self.outputs)
        ) != len(self.outputs):
            raise CodegenError(f"{self.name}: duplicate port names in {names}")
        if self.status is not None and self.status not in [p.name for p in self.outputs]:
            raise CodegenError(f"{self.name}: status {self.status!r} is not an output ({names})")
        if not set(self.tolerant) <= {p.name for p in self.inputs}:
            raise CodegenError(f"{self.name}: tolerant inputs {self.tolerant} are not all inputs ({names})")

    def available(self) -> bool:
        """True unless ``requires`` names a module or attribute that does not exist yet."""
        if self.requires is None:
            return True
        module, _, attr = self.requires.partition(":")
        if importlib.util.find_spec(module) is None:
            return False
        try:
            mod = importlib.import_module(module)
        except Exception as exc:  # a module that exists but is broken must not be skipped quietly
            raise CodegenError(f"{self.name}: {module} exists but does not import: {exc!r}") from exc
        return not attr or hasattr(mod, attr)

    def function(self, robot) -> ca.Function:
        """The CasADi Function that is generated: ``build(robot)`` conformed to the ports."""
        return conform(self.build(robot), self)

    def status_index(self) -> int | None:
        names = [p.name for p in self.outputs]
        return None if self.status is None else names.index(self.status)

    def status_bad(self, status) -> np.ndarray:
        """Per entry of a status output: True where it means "not ok" (see ``error_bits``)."""
        status = np.asarray(status, dtype=float)
        if self.error_bits is None:
            return status != 0
        finite = np.isfinite(status)
        bits = np.where(finite, status, 0).astype(np.int64) & int(self.error_bits)
        return ~finite | (bits != 0)


def _sym_like(f: ca.Function, name: str, rows: int, cols: int):
    return (ca.SX if f.is_a("SXFunction") else ca.MX).sym(name, rows, cols)


def conform(f: ca.Function, spec: FunctionSpec) -> ca.Function:
    """Wrap ``f`` as ``spec.name`` with dense ports named and shaped as in ``spec``.

    A port may differ from ``f``'s only by a vector orientation ((1, n) against (n, 1)).

    Raises:
        CodegenError: the counts or sizes of the inputs/outputs do not match.
    """
    if f.n_in() != len(spec.inputs) or f.n_out() != len(spec.outputs):
        raise CodegenError(
            f"{spec.name}: builder returned {f.name()} with {f.n_in()} inputs / {f.n_out()} outputs, "
            f"the registry expects {len(spec.inputs)} / {len(spec.outputs)}"
        )

    def fit(x, want, port, what):
        got = (x.size1(), x.size2())
        if got == want:
            return x
        if x.numel() == want[0] * want[1] and min(got) == 1 and min(want) == 1:
            return ca.reshape(x, *want)
        raise CodegenError(f"{spec.name}: {what} {port.name!r} has shape {got}, the registry expects {port.shape}")

    syms, args = [], []
    for i, port in enumerate(spec.inputs):
        s = _sym_like(f, port.name, port.rows, port.cols)
        syms.append(s)
        args.append(fit(s, (f.size1_in(i), f.size2_in(i)), port, "input"))
    outs = f.call(args)
    outs = [ca.densify(fit(o, (p.rows, p.cols), p, "output")) for o, p in zip(outs, spec.outputs, strict=True)]
    return ca.Function(spec.name, syms, outs, [p.name for p in spec.inputs], [p.name for p in spec.outputs])


def total_instructions(f: ca.Function) -> int:
    """Instructions of ``f`` including those of every Function it calls (each branch of a Switch).

    Equal to ``f.n_instructions()`` for an SX Function; for an MX Function (which counts a call
    as one instruction) it is the size of the whole generated algorithm.
    """
    if f.is_a("SXFunction"):
        return int(f.n_instructions())
    if f.is_a("MXFunction"):
        total = 0
        for k in range(f.n_instructions()):
            if f.instruction_id(k) == ca.OP_CALL:
                total += total_instructions(f.instruction_MX(k).which_function())
            else:
                total += 1
        return total
    return sum(total_instructions(g) for g in f.find_functions(1))  # Switch, Map, ...


def guard(x, bound: float, fallback):
    """Symbolic ``x`` with every entry that is NaN, infinite or ``|x| >= bound`` replaced.

    The functions without a status output (FK, attitude polynomial) use it so that bad input
    gives finite, safe values (DESIGN.md). It is the identity on valid input.

    Args:
        x: SX column.
        bound: magnitude limit, in the unit of x.
        fallback: replacement value(s), scalar or same size as x.
    """
    fallback = ca.DM(fallback) if not isinstance(fallback, (int, float)) else fallback
    return ca.if_else(ca.fabs(x) < bound, x, fallback)


# -- builders of the registry entries ----------------------------------------------------------


def _legs_to_vec(M):
    """(6, 3) leg-major matrix -> 18-vector [leg1 x, y, z, ...]."""
    return ca.vec(M.T)


def _vec_to_legs(v):
    return ca.reshape(v, 3, 6).T


def _nominal_vec(robot) -> np.ndarray:
    return np.asarray(robot.J_nominal, dtype=float).reshape(-1)


def _build_fk(robot) -> ca.Function:
    J = ca.SX.sym("J", 18)
    Jg = guard(J, GUARD_BOUND, _nominal_vec(robot))
    P = robot.fk_function(_vec_to_legs(Jg))
    return ca.Function("hexocp_fk", [J], [_legs_to_vec(P)], ["J"], ["P"])


def _build_ik(robot) -> ca.Function:
    P = ca.SX.sym("P", 18)
    J, status = robot.ik_function(_vec_to_legs(P))
    return ca.Function("hexocp_ik", [P], [_legs_to_vec(J), status], ["P"], ["J", "status"])


def _build_attitude_coeffs(robot) -> ca.Function:
    from .attitude import coeffs_function

    names = ("tau_ini", "vtau_ini", "atau_ini", "tau_dir")
    args = [ca.SX.sym(n, 3) for n in names]
    T_r = ca.SX.sym("T_r")
    f = coeffs_function()
    coeffs = f(*[guard(a, GUARD_BOUND, 0.0) for a in args], guard(T_r, GUARD_BOUND, 0.0))
    return ca.Function("hexocp_attitude_coeffs", [*args, T_r], [coeffs], [*names, "T_r"], ["coeffs"])


def _build_attitude_eval(robot) -> ca.Function:
    from .attitude import ORDER, eval_function

    coeffs = ca.SX.sym("coeffs", ORDER + 1, 3)
    t_r = ca.SX.sym("t_r")
    cg = ca.reshape(guard(ca.vec(coeffs), COEFF_GUARD_BOUND, 0.0), ORDER + 1, 3)
    outs = eval_function()(cg, guard(t_r, GUARD_BOUND, 0.0))
    return ca.Function("hexocp_attitude_eval", [coeffs, t_r], list(outs), ["coeffs", "t_r"], ["tau", "vtau", "atau"])


def _build_domain(robot) -> ca.Function:
    from .domain import domain_function

    return domain_function(robot)


def _build_slope(robot) -> ca.Function:
    from .terrain import slope_function

    return slope_function()


# -- samplers (random inputs for the tests) and nominal input sets (C tests, example, bench) ---


def _random_J(robot, rng, widen=1.1) -> np.ndarray:
    mid, half = robot.J_nominal, 0.5 * (robot.J_max - robot.J_min) * widen
    return (mid + half * rng.uniform(-1.0, 1.0, size=(6, 3))).reshape(-1)


def _fk_num(robot, J) -> np.ndarray:
    return np.asarray(robot.fk_function(np.asarray(J, dtype=float).reshape(6, 3)), dtype=float).reshape(-1)


def _sample_fk(robot, rng):
    return (_random_J(robot, rng),)


def _sample_ik(robot, rng):
    u = rng.uniform()
    if u < 0.85:  # feet of joints inside the box (status 0), or of joints up to 30 % beyond it
        return (_fk_num(robot, _random_J(robot, rng, widen=0.98 if u < 0.5 else 1.3)),)
    # anywhere around the hips: some unreachable (status 1), most beyond the limits (status 2)
    return ((np.asarray(robot.l) + rng.uniform(-1.0, 1.0, size=(6, 3)) * [0.6, 0.6, 1.5]).reshape(-1),)


def _random_plan(rng):
    tau_ini = rng.uniform(-0.5, 0.5, 3)
    return (
        tau_ini,
        rng.uniform(-1.0, 1.0, 3),
        rng.uniform(-5.0, 5.0, 3),
        tau_ini + rng.uniform(-0.3, 0.3, 3),
        float(np.exp(rng.uniform(np.log(1e-3), np.log(5.0)))),
    )


def _sample_attitude_coeffs(robot, rng):
    return _random_plan(rng)


def _sample_attitude_eval(robot, rng):
    from .attitude import attitude_coeffs

    plan = _random_plan(rng)
    return (attitude_coeffs(*plan), float(rng.uniform(0.0, plan[4])))


def _nominal_plan():
    return (
        np.array([0.0, 0.02, -0.01]),
        np.array([0.0, 0.05, -0.03]),
        np.array([0.0, 0.1, 0.05]),
        np.array([0.0, -0.05, 0.04]),
        0.8,
    )


def _nominal_fk(robot):
    return {DEFAULT_SET: (_nominal_vec(robot),)}


def _nominal_ik(robot):
    return {DEFAULT_SET: (_fk_num(robot, _nominal_vec(robot)),)}


def _nominal_attitude_coeffs(robot):
    return {DEFAULT_SET: _nominal_plan()}


def _nominal_attitude_eval(robot):
    from .attitude import attitude_coeffs

    return {DEFAULT_SET: (attitude_coeffs(*_nominal_plan()), 0.3)}


def _hostile_ik(robot, rng):
    P = _fk_num(robot, _nominal_vec(robot)).reshape(6, 3)
    hip = P.copy()
    hip[2] = robot.l[2]  # foot of leg 3 at its hip: y^2 + z^2 < L1^2
    yield HostileCase("foot at the hip (unreachable)", (hip.reshape(-1),))
    far = P.copy()
    far[:, 2] -= 5.0  # every foot 5 m lower: beyond the Jz limit
    yield HostileCase("feet 5 m too low (joint limit)", (far.reshape(-1),))


def _hostile_attitude_coeffs(robot, rng):
    plan = list(_nominal_plan())
    for T_r in (0.0, -0.5, -1e12, 1e-300, 1e12):
        yield HostileCase(f"T_r = {T_r}", (*plan[:4], T_r), flagged=False)


def _hostile_attitude_eval(robot, rng):
    coeffs, _ = _nominal_attitude_eval(robot)[DEFAULT_SET]
    for t_r in (-1e12, 1e12, -1.0):
        yield HostileCase(f"t_r = {t_r}", (coeffs, t_r), flagged=False)
    yield HostileCase("coeffs 1e200", (np.full((7, 3), 1e200), 1.0), flagged=False)


def _support_masks(rng):
    """Random support masks with at least three legs, one of each side (a tripod or more)."""
    while True:
        m = (rng.uniform(size=6) < 0.6).astype(float)
        if m.sum() >= 3 and m[:3].any() and m[3:].any():
            return m


def _any_mask(rng):
    """A support mask: a valid one (>= 3 legs, both sides) 85 % of the time, else 0-2 legs."""
    if rng.uniform() < 0.85:
        return _support_masks(rng)
    mask = np.zeros(6)
    mask[rng.choice(6, size=int(rng.integers(0, 3)), replace=False)] = 1.0
    return mask


def _sample_domain(robot, rng):
    J = _random_J(robot, rng, widen=0.7)
    return (
        rng.uniform(-0.1, 0.1, 3),
        J,
        _any_mask(rng),
        rng.uniform(-0.3, 0.3, 3) * [1, 1, 0.2],
        float(rng.uniform(0.05, 2.0)),
    )


def _tripod():
    return np.array([1.0, 0.0, 1.0, 0.0, 1.0, 0.0])


def _nominal_domain(robot):
    return {DEFAULT_SET: (np.array([0.0, 0.02, -0.01]), _nominal_vec(robot), _tripod(), np.array([0.2, 0.0, 0.0]), 0.8)}


def _hostile_domain(robot, rng):
    base = list(_nominal_domain(robot)[DEFAULT_SET])
    for label, mask in (("no support leg", np.zeros(6)), ("one support leg", np.eye(6)[0]),
                        ("two support legs", np.array([1.0, 0, 0, 1.0, 0, 0]))):
        yield HostileCase(label, (base[0], base[1], mask, base[3], base[4]))
    for T_r in (0.0, -1.0):
        yield HostileCase(f"T_r = {T_r}", (*base[:4], T_r))


def _feet_world(robot, rng):
    P = _fk_num(robot, _random_J(robot, rng, widen=0.6)).reshape(6, 3)
    ang = rng.uniform(-0.3, 0.3, 3)
    from .rotations import rotation_matrix

    return (P @ rotation_matrix(ang).T).reshape(-1)


def _sample_slope(robot, rng):
    return (_feet_world(robot, rng), _any_mask(rng), float(rng.uniform(-np.pi, np.pi)))


def _nominal_slope(robot):
    return {DEFAULT_SET: (_fk_num(robot, _nominal_vec(robot)), _tripod(), 0.0)}


def _hostile_slope(robot, rng):
    feet = _fk_num(robot, _nominal_vec(robot))
    for label, mask in (("no support leg", np.zeros(6)), ("two support legs", np.array([1.0, 0, 0, 1.0, 0, 0]))):
        yield HostileCase(label, (feet, mask, 0.0))
    line = feet.reshape(6, 3).copy()
    line[:, 1] = 0.0  # every foot on the x axis: collinear
    line[:, 0] = np.linspace(-1.5, 1.5, 6)
    yield HostileCase("collinear support feet", (line.reshape(-1), np.ones(6), 0.0))


def _python_fk(robot):
    return robot.fk


def _python_ik(robot):
    return robot.ik


def _python_attitude_coeffs(robot):
    from .attitude import attitude_coeffs

    return attitude_coeffs


def _python_attitude_eval(robot):
    from .attitude import attitude_eval

    return attitude_eval


def _python_domain(robot):
    from .domain import adjustable_domain

    return lambda tau_ini, J, support, v_world, T_r: adjustable_domain(robot, tau_ini, J, support, v_world, T_r)


def _python_slope(robot):
    from .terrain import slope_angles

    return slope_angles


_J = Port("J", 18, "m, m, rad", "actuator coordinates [Jx, Jz, Jtheta], leg-major")
_P = Port("P", 18, "m", "foot positions in the body frame C, leg-major")
_ANGLES = "rad ([yaw, pitch, roll])"

#: Every function the controller can link; entries whose ``requires`` is missing are skipped.
REGISTRY: tuple[FunctionSpec, ...] = (
    FunctionSpec("hexocp_fk", _build_fk, (_J,), (_P,), _sample_fk, _nominal_fk, _python_fk,
                 doc="Eq. (1) forward kinematics; entries NaN, inf or beyond 1e9 are replaced by J_nominal"),
    FunctionSpec("hexocp_ik", _build_ik, (_P,), (_J, Port("status", 6, "-", "per leg: 0 ok, 1 unreachable, "
                 "2 joint limit, 3 non-finite (hexocp.IKStatus)")), _sample_ik, _nominal_ik, _python_ik,
                 hostile=_hostile_ik, status="status", doc="corrected Eq. (2) inverse kinematics"),
    FunctionSpec("hexocp_attitude_coeffs", _build_attitude_coeffs,
                 (Port("tau_ini", 3, _ANGLES, "IMU attitude"), Port("vtau_ini", 3, "rad/s", "attitude rates"),
                  Port("atau_ini", 3, "rad/s^2", "attitude accelerations"), Port("tau_dir", 3, _ANGLES, "target"),
                  Port("T_r", 1, "s", "adjustment time (floored at 1e-6 s)")),
                 (Port("coeffs", (7, 3), "rad/s^k (row k)", "column j: a0..a6 of angle j, physical time"),),
                 _sample_attitude_coeffs, _nominal_attitude_coeffs, _python_attitude_coeffs,
                 hostile=_hostile_attitude_coeffs, doc="Eq. (8) closed form; bad inputs replaced by 0"),
    FunctionSpec("hexocp_attitude_eval", _build_attitude_eval,
                 (Port("coeffs", (7, 3), "rad/s^k (row k)", "from hexocp_attitude_coeffs"),
                  Port("t_r", 1, "s", "time since the cycle start")),
                 (Port("tau", 3, _ANGLES), Port("vtau", 3, "rad/s"), Port("atau", 3, "rad/s^2")),
                 _sample_attitude_eval, _nominal_attitude_eval, _python_attitude_eval,
                 hostile=_hostile_attitude_eval, doc="Eqs. (4)-(6) planned attitude, rate and acceleration"),
    FunctionSpec("hexocp_domain", _build_domain,
                 (Port("tau_ini", 3, _ANGLES), _J, Port("support", 6, "-", "1 support leg, 0 swing leg"),
                  Port("v_world", 3, "m/s", "body velocity in W"), Port("T_r", 1, "s", "adjustment time")),
                 (Port("dmin", 3, "rad", "lower bounds of the angle changes"), Port("dmax", 3, "rad", "upper bounds"),
                  Port("status", 1, "-", "hexocp.domain.DomainStatus, 0 ok")),
                 _sample_domain, _nominal_domain, _python_domain, hostile=_hostile_domain, status="status",
                 requires="hexocp.domain:domain_function", doc="Eqs. (9)-(17) adjustable attitude domain"),
    FunctionSpec("hexocp_slope", _build_slope,
                 (Port("feet_world", 18, "m", "feet in W, leg-major"), Port("support", 6, "-", "1 support leg"),
                  Port("yaw", 1, "rad")),
                 (Port("slope", 3, "rad ([alpha_S, beta_S, gamma_S])", "slope angles"),
                  Port("status", 1, "-", "hexocp.terrain.SlopeStatus, 0 ok")),
                 _sample_slope, _nominal_slope, _python_slope, hostile=_hostile_slope, status="status",
                 requires="hexocp.terrain:slope_function", doc="Eqs. (20)-(21) slope of the support plane"),
)


# -- the controller tick (hexocp.controller): a ready entry for the lead ------------------------

#: Ticks of the standing-walking trace whose memories feed the step's samples and input sets.
STEP_TRACE_TICKS = 12000


@functools.lru_cache(maxsize=4)
def _step_trace(robot, scheme: str, preset: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Memories (n, m), measured joints (n, 18) and parameters of a closed-loop CasADi trace.

    Rigid ground, perfect position tracking (the joints measured at a tick are the previous
    targets), IMU level: the same trace as the generated example.
    """
    from .controller import initial_memory, step_function
    from .layout import SENSORS
    from .presets import load_preset

    f, par = step_function(robot, scheme), load_preset(preset).vector()
    mem, J = initial_memory(), np.asarray(robot.J_nominal, dtype=float).reshape(-1)
    mems, joints = [], []
    for _ in range(STEP_TRACE_TICKS):
        mems.append(mem)
        joints.append(J)
        sensors = SENSORS.pack(tau=np.zeros(3), vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=np.zeros(18))
        m, Jn, _ = f(mem, sensors, par)
        mem, J = np.asarray(m, dtype=float).reshape(-1), np.asarray(Jn, dtype=float).reshape(-1)
    return np.array(mems), np.array(joints), par


def _step_sensors(tau, J, rng=None):
    from .layout import SENSORS

    z = np.zeros(3)
    if rng is None:
        return SENSORS.pack(tau=tau, vtau=z, atau=z, J=J, foot_force=np.zeros(18))
    return SENSORS.pack(tau=tau + rng.uniform(-0.05, 0.05, 3), vtau=rng.uniform(-0.2, 0.2, 3),
                        atau=rng.uniform(-1, 1, 3), J=J + rng.normal(0, 1e-3, 18),
                        foot_force=rng.uniform(0, 8000, 18))


def _sample_step(scheme, preset, robot, rng):
    """A memory of the trace; half the time its own sensors, else random sensors, T_r and tau_dir."""
    from .layout import PARAMETERS

    mems, joints, par = _step_trace(robot, scheme, preset)
    k = int(rng.integers(len(mems)))
    if rng.uniform() < 0.5:
        return (mems[k], _step_sensors(np.zeros(3), joints[k]), par)
    par = par.copy()
    par[PARAMETERS.slice("T_r")] = rng.uniform(0.05, 3.0)
    par[PARAMETERS.slice("tau_dir")] = rng.uniform(-0.1, 0.1, 3)
    return (mems[k], _step_sensors(np.zeros(3), joints[k], rng), par)


def _nominal_step(scheme, preset, robot):
    mems, joints, par = _step_trace(robot, scheme, preset)
    return {
        DEFAULT_SET: (mems[500], _step_sensors(np.zeros(3), joints[500]), par),  # an ordinary tick
        "cycle_start": (mems[0], _step_sensors(np.zeros(3), joints[0]), par),  # the first tick starts a cycle
    }


def step_spec(scheme: str = "WT", preset: str = "table2", attitude_mode: str = "paper") -> FunctionSpec:
    """A registry entry ``hexocp_<scheme>_step`` for :func:`hexocp.controller.step_function`.

    Not registered here: add ``step_spec("WT")`` (and ``step_spec("WO")``) to :data:`REGISTRY`.
    Inputs ``memory`` (MEMORY), ``sensors`` (SENSORS), ``parameters`` (PARAMETERS); outputs
    ``memory_next``, ``J_target[18]``, ``status`` (TickStatus bits, ERROR_BITS are the bad ones).
    Input sets: ``default`` (an ordinary tick of the walking trace) and ``cycle_start`` (the
    first tick); samples: memories of the trace with random sensors, T_r and tau_dir.
    """
    from .controller import ERROR_BITS, MEMORY
    from .layout import PARAMETERS, SENSORS

    stage1 = "" if attitude_mode == "paper" else f"_{attitude_mode}"
    return FunctionSpec(
        f"hexocp_{scheme.lower()}{stage1}_step",
        functools.partial(_build_step, scheme, attitude_mode),
        (Port("memory", MEMORY.size, "SI (see fields)", "controller memory of the last tick", layout=MEMORY),
         Port("sensors", SENSORS.size, "SI (see fields)", "IMU, joints, foot forces", layout=SENSORS),
         Port("parameters", PARAMETERS.size, "SI (see fields)", "walking parameters", layout=PARAMETERS)),
        (Port("memory_next", MEMORY.size, "SI (see fields)", "memory for the next tick", layout=MEMORY),
         Port("J_target", 18, "m, m, rad", "actuator targets, leg-major"),
         Port("status", 1, "-", "hexocp.controller.TickStatus bits")),
        functools.partial(_sample_step, scheme, preset),
        functools.partial(_nominal_step, scheme, preset),
        status="status", error_bits=int(ERROR_BITS), requires="hexocp.controller:step_function",
        doc=f"one {scheme}{' (Stage 1: ' + attitude_mode + ')' if stage1 else ''} control tick "
        "(memory, sensors, parameters) -> (memory', J, status)",
    )


def _build_step(scheme, attitude_mode, robot) -> ca.Function:
    from .controller import step_function

    return step_function(robot, scheme, attitude_mode)


# -- the online attitude OCP (hexocp.attitude_ocp) with the controller's spec ---------------------

def _ocp_spec():
    from .controller import ATTITUDE_OCP_SPEC

    return ATTITUDE_OCP_SPEC


def _build_attitude_ocp(robot) -> ca.Function:
    from .attitude_ocp import online_solver_function

    return online_solver_function(robot, _ocp_spec())


def _ocp_inputs(state, warm):
    return (*state.args(), np.asarray(warm, dtype=float))


def _sample_attitude_ocp(robot, rng):
    from .attitude_ocp import random_state

    st = random_state(robot, rng, hard=bool(rng.uniform() < 0.5))
    return _ocp_inputs(st, st.tau_ini if rng.uniform() < 0.5 else st.tau_dir)


def _nominal_attitude_ocp(robot):
    from .attitude_ocp import random_state

    easy = random_state(robot, np.random.default_rng(3), hard=False)
    hard = random_state(robot, np.random.default_rng(4), hard=True)
    return {DEFAULT_SET: _ocp_inputs(easy, easy.tau_ini), "clamp_infeasible": _ocp_inputs(hard, hard.tau_ini)}


def _python_attitude_ocp(robot):
    """IPOPT from Python (hexocp.attitude_ocp.solve_offline) on the same inputs."""
    from .attitude_ocp import OCPState, solve_offline

    spec = _ocp_spec()

    def solve(tau_ini, vtau_ini, atau_ini, tau_dir, J, support, v_world, T_r, warm):
        st = OCPState(tau_ini, vtau_ini, atau_ini, tau_dir, np.reshape(J, (6, 3)), support, v_world, float(T_r))
        return solve_offline(robot, st, spec)

    return solve


def _hostile_attitude_ocp(robot, rng):
    base = list(_nominal_attitude_ocp(robot)[DEFAULT_SET])
    for label, mask in (("two support legs", np.array([1.0, 0, 0, 1.0, 0, 0])), ("mask 0.5", np.full(6, 0.5))):
        yield HostileCase(label, (*base[:5], mask, *base[6:]))
    for T_r in (0.0, -1.0, 100.0):
        yield HostileCase(f"T_r = {T_r}", (*base[:7], T_r, base[8]))
    J = np.asarray(base[4], dtype=float).copy()
    J[1] = robot.J_max[0, 1] + 0.05  # leg 1 (support) Jz beyond its limit
    yield HostileCase("support joint beyond its limit", (*base[:4], J, *base[5:]))


def attitude_ocp_spec() -> FunctionSpec:
    """The registry entry ``hexocp_attitude_ocp``: the online solver of the controller's OCP."""
    from .attitude_ocp import INPUT_NAMES, OCPStatus

    sizes = {"J": 18, "support": 6, "T_r": 1, "warm": _ocp_spec().n_x}
    units = {"tau_ini": _ANGLES, "vtau_ini": "rad/s", "atau_ini": "rad/s^2", "tau_dir": _ANGLES, "J": "m, m, rad",
             "support": "-", "v_world": "m/s", "T_r": "s", "warm": _ANGLES}
    return FunctionSpec(
        "hexocp_attitude_ocp",
        _build_attitude_ocp,
        tuple(Port(n, sizes.get(n, 3), units[n]) for n in INPUT_NAMES),
        (Port("tau_end", 3, _ANGLES, "end attitude of Eq. (8) (tau_ini unless status 0)"),
         Port("T_r_out", 1, "s", "T_r clipped into Eq. (19)"),
         Port("status", 1, "-", f"hexocp.attitude_ocp.OCPStatus, 0 ok ({len(OCPStatus)} values)"),
         Port("iterations", 1, "-", "SQP iterations")),
        _sample_attitude_ocp, _nominal_attitude_ocp, _python_attitude_ocp, hostile=_hostile_attitude_ocp,
        status="status", requires="hexocp.attitude_ocp:online_solver_function",
        doc="Stage 1 as an OCP: sqpmethod + qrqp on the controller's spec (hexocp.controller.ATTITUDE_OCP_SPEC)",
        tolerant=("warm",),  # a non-finite warm start is replaced by tau_ini (hexocp.attitude_ocp)
    )


#: the controller ticks of WO and WT (hexocp.controller), generated as hexocp_wo_step / hexocp_wt_step,
#: WT with Stage 1 "ocp" as hexocp_wt_ocp_step, and the OCP alone as hexocp_attitude_ocp
REGISTRY = REGISTRY + (step_spec("WO"), step_spec("WT"), attitude_ocp_spec(), step_spec("WT", attitude_mode="ocp"))


def available_specs(registry: Iterable[FunctionSpec] | None = None) -> tuple[FunctionSpec, ...]:
    """The entries of ``registry`` (default :data:`REGISTRY`) whose requirements exist."""
    specs = tuple(REGISTRY if registry is None else registry)
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise CodegenError(f"duplicate function names in the registry: {names}")
    return tuple(s for s in specs if s.available())


def spec_by_name(name: str, registry: Iterable[FunctionSpec] | None = None) -> FunctionSpec:
    for s in REGISTRY if registry is None else registry:
        if s.name == name:
            return s
    raise KeyError(name)


# ---------------------------------------------------------------------------------------------
# generation
# ---------------------------------------------------------------------------------------------


def repo_root() -> Path:
    """The source checkout (the folder holding ``robot_description/``), else the working dir."""
    root = Path(__file__).resolve().parents[1]
    return root if (root / "robot_description").is_dir() else Path.cwd()


def default_dir() -> Path:
    """``solvers/`` next to ``robot_description/``."""
    return repo_root() / "solvers"


def options_sha256() -> str:
    """SHA-256 of the generator's options, flags and CasADi version."""
    blob = json.dumps(
        {"casadi": ca.__version__, "options": CODEGEN_OPTIONS, "strict": STRICT_FLAGS, "extra": GENERATED_EXTRA_FLAGS},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()


_SZ_RE = re.compile(r"#define (\w+)_SZ_(ARG|RES|IW|W) (\d+)")


def work_sizes_from_header(text: str) -> dict[str, dict[str, int]]:
    """``{function: {sz_arg, sz_res, sz_iw, sz_w}}`` from the ``*_SZ_*`` defines of the header.

    These are the values the ``*_work`` functions return (tested against the compiled C).
    """
    out: dict[str, dict[str, int]] = {}
    for name, what, n in _SZ_RE.findall(text):
        out.setdefault(name, {})[f"sz_{what.lower()}"] = int(n)
    return out


def _work_bytes(sz: Mapping[str, int]) -> dict[str, int]:
    b = {
        "sz_arg": sz["sz_arg"] * POINTER_BYTES,
        "sz_res": sz["sz_res"] * POINTER_BYTES,
        "sz_iw": sz["sz_iw"] * 4,  # casadi_int = int
        "sz_w": sz["sz_w"] * 8,  # casadi_real = double
    }
    b["total"] = sum(b.values())
    return b


@dataclass(frozen=True)
class Generated:
    """One generated function: its spec, the CasADi Function, and its nominal input sets."""

    spec: FunctionSpec
    function: ca.Function
    nominal: dict

    def outputs(self, inputs) -> list[np.ndarray]:
        """CasADi outputs for one input set, as arrays shaped like the ports."""
        res = self.function.call([_to_casadi(x, p) for x, p in zip(inputs, self.spec.inputs, strict=True)])
        return [_to_port(np.asarray(r, dtype=float), p) for r, p in zip(res, self.spec.outputs, strict=True)]


def _to_casadi(x, port: Port) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if len(port.shape) == 2 and arr.ndim == 2:
        return arr
    return arr.reshape(port.rows, port.cols, order="F")


def _to_port(arr: np.ndarray, port: Port) -> np.ndarray:
    return arr.reshape(port.shape, order="F") if len(port.shape) == 2 else arr.reshape(-1)


def build_all(robot=None, registry: Iterable[FunctionSpec] | None = None) -> list[Generated]:
    """Build the CasADi Functions of every available registry entry (sorted by name)."""
    if robot is None:
        from .robot import load_robot

        robot = load_robot()
    out = []
    for spec in sorted(available_specs(registry), key=lambda s: s.name):
        f = spec.function(robot)
        nominal = {k: tuple(v) for k, v in spec.nominal(robot).items()}
        if DEFAULT_SET not in nominal:
            raise CodegenError(f"{spec.name}: nominal() must define the input set {DEFAULT_SET!r}")
        for k, v in nominal.items():
            if len(v) != len(spec.inputs):
                raise CodegenError(f"{spec.name}: nominal set {k!r} has {len(v)} inputs, expected {len(spec.inputs)}")
        out.append(Generated(spec, f, nominal))
    return out


def _manifest(robot, gens: Sequence[Generated], header: str, files: Mapping[str, bytes]) -> dict:
    from .layout import PARAMETERS, SENSORS

    sizes = work_sizes_from_header(header)
    functions = []
    for g in gens:
        sz = sizes.get(g.spec.name)
        if sz is None or len(sz) != 4:
            raise CodegenError(f"{g.spec.name}: work sizes not found in {LIB_NAME}.h")
        wb = _work_bytes(sz)
        io = 8 * sum(p.size for p in g.spec.inputs + g.spec.outputs)
        functions.append({
            "name": g.spec.name,
            "doc": g.spec.doc,
            "inputs": [p.describe() for p in g.spec.inputs],
            "outputs": [p.describe() for p in g.spec.outputs],
            "status": g.spec.status,
            "status_error_bits": g.spec.error_bits,
            "n_instructions": int(g.function.n_instructions()),
            "n_instructions_total": total_instructions(g.function),
            "work": dict(sz),
            "work_bytes": wb,
            "io_bytes": io,
            "static_bytes": wb["total"] + io,
        })
    return {
        "format": MANIFEST_FORMAT,
        "library": LIB_NAME,
        "header": f"{LIB_NAME}.h",
        "sources": [f"{LIB_NAME}.c"],
        "robot": {"name": robot.name, "urdf": Path(robot.urdf_path).name, "urdf_sha256": robot.urdf_sha256},
        "generator": {
            "casadi_version": ca.__version__,
            "options": CODEGEN_OPTIONS,
            "options_sha256": options_sha256(),
        },
        "compile": {
            "strict_flags": list(STRICT_FLAGS),
            "generated_extra_flags": list(GENERATED_EXTRA_FLAGS),
            "libraries": ["m"],
        },
        "conventions": {
            "casadi_real": "double",
            "casadi_int": "int",
            "storage": "dense columns; (r, c) ports column-major; 18-vectors leg-major",
            "units": "SI (m, s, rad, N)",
            "sizeof_pointer_assumed": POINTER_BYTES,
        },
        "layouts": {"sensors": SENSORS.describe(), "parameters": PARAMETERS.describe()},
        "functions": functions,
        "total_static_bytes": sum(f["static_bytes"] for f in functions),
        "files": {name: hashlib.sha256(data).hexdigest() for name, data in sorted(files.items())},
    }


#: Sub-folder of the embedded OSQP force QP (scheme WF): OSQP's ``src/``, ``inc/`` names are generic.
FORCE_QP_DIR = "force_qp"


def _force_qp_files(robot) -> dict[str, bytes]:
    """The embedded OSQP force QP (:func:`hexocp.force_codegen.generate_force_qp`), by relative path."""
    from .force_codegen import generate_force_qp

    with tempfile.TemporaryDirectory(prefix="hexocp-fqp-") as tmp:
        root = Path(tmp) / FORCE_QP_DIR
        paths = generate_force_qp(root, mass=robot.total_mass)
        return {f"{FORCE_QP_DIR}/{p.relative_to(root).as_posix()}": p.read_bytes() for p in paths}


def render(robot=None, registry: Iterable[FunctionSpec] | None = None) -> dict[str, bytes]:
    """Every generated file, ``{relative path: content}``, without writing ``solvers/``."""
    from . import codegen_templates as tpl

    if robot is None:
        from .robot import load_robot

        robot = load_robot()
    gens = build_all(robot, registry)
    if not gens:
        raise CodegenError("the registry has no available function")
    with tempfile.TemporaryDirectory(prefix="hexocp-cg-") as tmp:
        cg = ca.CodeGenerator(LIB_NAME, dict(CODEGEN_OPTIONS))
        for g in gens:
            cg.add(g.function)
        cg.generate(tmp + os.sep)
        files = {f"{LIB_NAME}.c": (Path(tmp) / f"{LIB_NAME}.c").read_bytes(),
                 f"{LIB_NAME}.h": (Path(tmp) / f"{LIB_NAME}.h").read_bytes()}
    header = files[f"{LIB_NAME}.h"].decode()
    sizes = work_sizes_from_header(header)
    files.update(_force_qp_files(robot))
    force_sources = sorted(k for k in files if k.startswith(f"{FORCE_QP_DIR}/"))
    files["CMakeLists.txt"] = (tpl.cmake_lists(gens) + tpl.force_qp_cmake(force_sources)).encode()
    files["example/main.c"] = tpl.example_main(robot, gens, sizes).encode()
    files["tests/test_hexocp.c"] = tpl.c_tests(robot, gens, sizes).encode()
    files["README.md"] = tpl.readme(gens).encode()
    manifest = _manifest(robot, gens, header, files)
    files["manifest.json"] = (json.dumps(manifest, indent=2, sort_keys=True) + "\n").encode()
    return files


def generate(out_dir=None, robot=None, registry: Iterable[FunctionSpec] | None = None) -> list[Path]:
    """Generate the embedded C into ``out_dir`` (default ``solvers/``).

    Only files whose content changed are rewritten; files listed in an older manifest but no
    longer produced are removed; any other file in ``out_dir`` (e.g. ``build/``) is left alone.

    Returns:
        The paths of all generated files, sorted.
    """
    out = Path(out_dir) if out_dir is not None else default_dir()
    files = render(robot, registry)
    old = _manifest_files(out)
    paths = []
    for rel, data in sorted(files.items()):
        path = out / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if not path.is_file() or path.read_bytes() != data:
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_bytes(data)
            os.replace(tmp, path)
        paths.append(path)
    for rel in sorted(set(old) - set(files)):
        (out / rel).unlink(missing_ok=True)
    return paths


def _manifest_files(directory: Path) -> list[str]:
    try:
        manifest = json.loads((Path(directory) / "manifest.json").read_text())
    except (OSError, ValueError):
        return []
    return [*manifest.get("files", {}), "manifest.json"]


def check(out_dir=None, robot=None, registry: Iterable[FunctionSpec] | None = None) -> list[str]:
    """Stale files of ``out_dir`` (default ``solvers/``) against a fresh generation.

    Returns:
        Sorted relative paths that are missing, differ byte for byte, or are listed in the
        committed manifest but no longer generated; empty when ``out_dir`` is fresh.
    """
    out = Path(out_dir) if out_dir is not None else default_dir()
    files = render(robot, registry)
    stale = [rel for rel, data in files.items() if not (out / rel).is_file() or (out / rel).read_bytes() != data]
    stale += [rel for rel in _manifest_files(out) if rel not in files]
    return sorted(set(stale))


# ---------------------------------------------------------------------------------------------
# compilation and loading
# ---------------------------------------------------------------------------------------------


def find_compiler() -> list[str] | None:
    """The C compiler command: ``$CC``, else ``cc``, ``gcc`` or ``clang`` on the PATH."""
    env = os.environ.get("CC")
    if env:
        cmd = shlex.split(env)
        return cmd if shutil.which(cmd[0]) else None
    for name in ("cc", "gcc", "clang"):
        path = shutil.which(name)
        if path:
            return [path]
    return None


def require_compiler() -> list[str]:
    """:func:`find_compiler`, or :class:`CodegenError` if there is none."""
    cc = find_compiler()
    if cc is None:
        raise CodegenError(
            "no C compiler found (set $CC or install gcc/clang); the generated C cannot be built "
            "- fall back to the CasADi Functions"
        )
    return cc


def compile_command(sources: Sequence[Path], output: Path, *, shared: bool, opt: str = "-O2",
                    include: Sequence[Path] = (), generated: bool = True, extra: Sequence[str] = ()) -> list[str]:
    """The compiler command line with the project's flags.

    Args:
        generated: True when ``sources`` are CasADi-generated (adds ``-Wno-unused-parameter``).
    """
    cmd = [*require_compiler(), *STRICT_FLAGS, *(GENERATED_EXTRA_FLAGS if generated else ()), opt]
    if shared:
        cmd += ["-fPIC", "-shared"]
    cmd += [f"-I{p}" for p in include] + [*extra, *map(str, sources), "-o", str(output), "-lm"]
    return cmd


def run_compiler(cmd: Sequence[str]) -> None:
    """Run a compiler command; :class:`CodegenError` with its output if it fails."""
    proc = subprocess.run(list(cmd), capture_output=True, text=True)
    if proc.returncode != 0:
        raise CodegenError(f"compilation failed ({shlex.join(cmd)}):\n{proc.stdout}{proc.stderr}")


def build_dir(directory: Path) -> Path:
    """Cache of compiled objects for ``directory``: ``<dir>/build/`` (git-ignored for
    ``solvers/``), or ``$XDG_CACHE_HOME/hexocp`` when that is not writable."""
    build = directory / "build"
    try:
        build.mkdir(parents=True, exist_ok=True)
        if os.access(build, os.W_OK):
            return build
    except OSError:
        pass
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "hexocp"
    base.mkdir(parents=True, exist_ok=True)
    return base


def _sources(directory: Path) -> tuple[Path, Path]:
    src, hdr = directory / f"{LIB_NAME}.c", directory / f"{LIB_NAME}.h"
    if not src.is_file() or not hdr.is_file():
        raise CodegenError(f"{src} / {hdr} not found: run `hexocp codegen --out {directory}` first")
    return src, hdr


def _atomic_build(target: Path, cmd_for: Callable[[Path], list[str]]) -> Path:
    """Run ``cmd_for(tmp)`` and move ``tmp`` to ``target`` (safe against concurrent builds)."""
    if not target.is_file():
        tmp = target.with_name(f"{target.name}.{os.getpid()}.tmp")
        run_compiler(cmd_for(tmp))
        os.replace(tmp, target)
    return target


def build_object(directory=None, opt: str = "-O2", cache_dir=None) -> Path:
    """Compile ``<dir>/hexocp.c`` (position independent) once per source hash and flags.

    Args:
        directory: the generated folder (default ``solvers/``).
        opt: optimisation flag.
        cache_dir: where to keep the object (default ``<dir>/build/``, else the user cache).
    """
    directory = Path(directory) if directory is not None else default_dir()
    src, hdr = _sources(directory)
    cc = require_compiler()
    flags = [*STRICT_FLAGS, *GENERATED_EXTRA_FLAGS, opt, "-fPIC"]
    h = hashlib.sha256()
    for part in (src.read_bytes(), hdr.read_bytes(), shlex.join([*cc, *flags]).encode()):
        h.update(hashlib.sha256(part).digest())
    cache = Path(cache_dir) if cache_dir is not None else build_dir(directory)
    cache.mkdir(parents=True, exist_ok=True)
    obj = cache / f"{LIB_NAME}-{h.hexdigest()[:16]}.o"
    return _atomic_build(obj, lambda tmp: [*cc, *flags, f"-I{directory}", "-c", str(src), "-o", str(tmp)])


def build_shared(directory=None, opt: str = "-O2", cache_dir=None) -> Path:
    """The shared library of ``<dir>/hexocp.c`` (from :func:`build_object`), built once."""
    obj = build_object(directory, opt, cache_dir)
    lib = obj.with_name(f"lib{obj.stem}.so")
    return _atomic_build(lib, lambda tmp: [*require_compiler(), "-shared", str(obj), "-o", str(tmp), "-lm"])


_CINT = ctypes.c_int
_PINT = ctypes.POINTER(ctypes.c_int)


class CFunction:
    """One generated C function called from Python, with its buffers allocated once.

    ``f(*inputs)`` copies the inputs (array-likes of the port sizes; an ``(r, c)`` port as an
    ``(r, c)`` array) into preallocated buffers, calls the C, and returns new arrays shaped like
    the output ports: one array, or a tuple when there are several outputs.

    A flat float64 array of the port's size (what a 1 kHz loop passes) is copied straight into
    its buffer; anything else goes through the general conversion. Both give the same values.
    """

    #: The fast path's dtype (numpy's dtype objects of the builtin types are singletons: ``is`` works).
    _FLOAT64 = np.dtype(np.float64)

    def __init__(self, cdll: ctypes.CDLL, entry: Mapping):
        self.name = entry["name"]
        self.entry = entry
        self.inputs = [Port(p["name"], tuple(p["shape"]), p["unit"]) for p in entry["inputs"]]
        self.outputs = [Port(p["name"], tuple(p["shape"]), p["unit"]) for p in entry["outputs"]]
        get = lambda suffix, res, args=None: _sym(cdll, f"{self.name}{suffix}", res, args)  # noqa: E731
        n_in, n_out = get("_n_in", _CINT)(), get("_n_out", _CINT)()
        if (n_in, n_out) != (len(self.inputs), len(self.outputs)):
            raise CodegenError(f"{self.name}: C has {n_in} inputs / {n_out} outputs, manifest {len(self.inputs)} / "
                               f"{len(self.outputs)}: the build is stale")
        name_in = get("_name_in", ctypes.c_char_p, [_CINT])
        name_out = get("_name_out", ctypes.c_char_p, [_CINT])
        sp_in = get("_sparsity_in", _PINT, [_CINT])
        sp_out = get("_sparsity_out", _PINT, [_CINT])
        for kind, ports, nm, sp in (("input", self.inputs, name_in, sp_in), ("output", self.outputs, name_out, sp_out)):
            for i, p in enumerate(ports):
                got = nm(i).decode()
                s = sp(i)
                rows, cols, dense = s[0], s[1], s[2] == 1
                if got != p.name or (rows, cols) != (p.rows, p.cols) or not dense:
                    raise CodegenError(f"{self.name}: C {kind} {i} is {got!r} ({rows}x{cols}, dense={dense}), "
                                       f"manifest says {p.name!r} {p.shape}")
        sz = [ctypes.c_int() for _ in range(4)]
        if get("_work", _CINT, [_PINT] * 4)(*[ctypes.byref(s) for s in sz]) != 0:
            raise CodegenError(f"{self.name}_work failed")
        self.work = dict(zip(("sz_arg", "sz_res", "sz_iw", "sz_w"), (s.value for s in sz), strict=True))
        if self.work != dict(entry["work"]):
            raise CodegenError(f"{self.name}: {self.name}_work gives {self.work}, manifest {dict(entry['work'])}")
        self._incref, self._decref = get("_incref", None), get("_decref", None)
        self._checkout = get("_checkout", _CINT)
        self._release = get("_release", None, [_CINT])
        self._incref()
        self._mem = self._checkout()
        self._in = [np.zeros(p.size) for p in self.inputs]
        self._out = [np.zeros(p.size) for p in self.outputs]
        self._arg = (ctypes.c_void_p * max(self.work["sz_arg"], 1))()
        self._res = (ctypes.c_void_p * max(self.work["sz_res"], 1))()
        for i, b in enumerate(self._in):
            self._arg[i] = b.ctypes.data
        for i, b in enumerate(self._out):
            self._res[i] = b.ctypes.data
        self._iw = (ctypes.c_int * max(self.work["sz_iw"], 1))()
        self._w = (ctypes.c_double * max(self.work["sz_w"], 1))()
        fn = _sym(cdll, self.name, _CINT, [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, _CINT])
        # ctypes objects rather than ints: ctypes passes them as they are, without converting each call
        self._args = (*(ctypes.c_void_p(ctypes.addressof(b)) for b in (self._arg, self._res, self._iw, self._w)),
                      _CINT(self._mem))
        self._fn = fn
        self._fortran = [len(p.shape) == 2 for p in self.inputs]
        self._shape_out = [p.shape if len(p.shape) == 2 else None for p in self.outputs]
        self._flat_shape = [(p.size,) for p in self.inputs]  # the fast path's input shape
        self._flat_out = not any(self._shape_out)

    def __call__(self, *inputs):
        if len(inputs) != len(self._in):
            raise InvalidInputError(f"{self.name} takes {len(self._in)} inputs "
                                    f"({[p.name for p in self.inputs]}), got {len(inputs)}")
        f8 = self._FLOAT64
        for i, (buf, x, flat) in enumerate(zip(self._in, inputs, self._flat_shape, strict=True)):
            # fast path: a flat float64 array is its own ravel and its own column-major reshape
            if x.__class__ is np.ndarray and x.dtype is f8 and x.shape == flat:
                buf[:] = x
            else:
                self._copy_input(i, x)
        if self._fn(*self._args) != 0:
            raise CodegenError(f"{self.name} returned an error code")
        if self._flat_out:
            out = [b.copy() for b in self._out]
        else:
            out = [b.reshape(s, order="F").copy() if s else b.copy()
                   for b, s in zip(self._out, self._shape_out, strict=True)]
        return out[0] if len(out) == 1 else tuple(out)

    def _copy_input(self, i: int, x) -> None:
        """Convert input ``i`` (any array-like of the port's size; ``(r, c)`` column-major) into its buffer."""
        buf, port = self._in[i], self.inputs[i]
        try:
            if self._fortran[i]:
                x = np.asarray(x, dtype=float)
                if x.ndim == 2 and x.shape != port.shape:
                    raise ValueError
                buf[:] = x.reshape(-1, order="F")
            else:
                buf[:] = np.ravel(x)
        except ValueError:
            raise InvalidInputError(f"{self.name}: input {port.name!r} needs shape {port.shape} [{port.unit}], "
                                    f"got {np.shape(x)=}") from None

    def __repr__(self):
        sig = ", ".join(f"{p.name}{list(p.shape)}" for p in self.inputs)
        res = ", ".join(f"{p.name}{list(p.shape)}" for p in self.outputs)
        return f"<CFunction {self.name}({sig}) -> {res}>"

    def __del__(self):  # pragma: no cover - interpreter shutdown order
        try:
            self._release(self._mem)
            self._decref()
        except Exception:
            pass


def _sym(cdll, name, restype, argtypes=None):
    try:
        fn = getattr(cdll, name)
    except AttributeError as exc:
        raise CodegenError(f"symbol {name!r} missing from {cdll._name}: the build is stale") from exc
    fn.restype = restype
    fn.argtypes = argtypes or []
    return fn


class GeneratedLibrary:
    """The compiled generated C, loaded with ctypes.

    Attributes:
        path: the shared library.
        directory: the generated folder it was built from.
        manifest: the parsed ``manifest.json``.
        functions: ``{name: CFunction}``; each is also an attribute (``lib.hexocp_fk(J)``).
    """

    def __init__(self, path: Path, directory: Path, manifest: Mapping):
        self.path, self.directory, self.manifest = Path(path), Path(directory), manifest
        self._cdll = ctypes.CDLL(str(path))
        if _sym(self._cdll, f"{LIB_NAME}_casadi_int_size", _CINT)() != ctypes.sizeof(ctypes.c_int):
            raise CodegenError("casadi_int is not int in the compiled library")
        if _sym(self._cdll, f"{LIB_NAME}_casadi_real_size", _CINT)() != ctypes.sizeof(ctypes.c_double):
            raise CodegenError("casadi_real is not double in the compiled library")
        self.functions = {e["name"]: CFunction(self._cdll, e) for e in manifest["functions"]}

    def __getattr__(self, name):
        functions = self.__dict__.get("functions", {})
        if name in functions:
            return functions[name]
        raise AttributeError(f"{name!r}: the generated library has {sorted(functions)}")

    def __dir__(self):
        return [*super().__dir__(), *self.functions]

    def __repr__(self):
        return f"<GeneratedLibrary {self.path.name}: {', '.join(self.functions)}>"


def load(dir=None, opt: str = "-O2", cache_dir=None) -> GeneratedLibrary:  # noqa: A002 - the public name is `dir`
    """Compile (if needed) and load the generated C of ``dir`` (default ``solvers/``).

    The build is cached by the hash of the sources and flags in ``cache_dir`` (default
    ``<dir>/build/``, git-ignored; the user cache if that is not writable).

    Raises:
        CodegenError: no C compiler, no generated sources, compilation failure, or a library
            that does not match its manifest.
    """
    directory = Path(dir) if dir is not None else default_dir()
    try:
        manifest = json.loads((directory / "manifest.json").read_text())
    except (OSError, ValueError) as exc:
        raise CodegenError(f"cannot read {directory / 'manifest.json'}: {exc}; run `hexocp codegen`") from exc
    return GeneratedLibrary(build_shared(directory, opt=opt, cache_dir=cache_dir), directory, manifest)


__all__ = [
    "CODEGEN_OPTIONS",
    "CFunction",
    "DEFAULT_SET",
    "FunctionSpec",
    "GENERATED_EXTRA_FLAGS",
    "Generated",
    "GeneratedLibrary",
    "HostileCase",
    "LIB_NAME",
    "Port",
    "REGISTRY",
    "STRICT_FLAGS",
    "available_specs",
    "build_all",
    "build_dir",
    "build_object",
    "build_shared",
    "check",
    "compile_command",
    "conform",
    "default_dir",
    "find_compiler",
    "generate",
    "guard",
    "load",
    "options_sha256",
    "render",
    "require_compiler",
    "run_compiler",
    "spec_by_name",
    "step_spec",
    "total_instructions",
    "work_sizes_from_header",
]
