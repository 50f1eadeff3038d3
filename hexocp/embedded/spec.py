"""The declarative registry entry of one generated C function (see :mod:`hexocp.embedded`).

A :class:`FunctionSpec` names a CasADi Function, its dense input and output :class:`Port` s with
units, its random samples (C-vs-CasADi tests), nominal input sets (C tests, example, bench),
hostile cases (fuzz tests) and status output. :func:`conform` gives the built Function exactly
those names and shapes; :func:`guard` is the input guard of the functions without a status.
"""

from __future__ import annotations

import importlib
import importlib.util
import re
from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..exceptions import CodegenError

#: Name of the bench input set whose cases carry no suffix (``hexocp_fk.c``).
DEFAULT_SET = "default"
#: Inputs of magnitude >= this are replaced before use by the guarded builders [SI units].
GUARD_BOUND = 1e9
#: Magnitude bound of polynomial coefficients accepted by ``hexocp_attitude_eval``.
COEFF_GUARD_BOUND = 1e100


@dataclass(frozen=True)
class Port:
    """One dense input or output of a generated function.

    Attributes:
        name: C-visible name (``name_in(i)`` / ``name_out(i)``).
        shape: ``(n,)`` for a column of n values, ``(r, c)`` for a matrix stored column-major.
        unit: SI unit(s) of the values, e.g. ``"m"``, ``"m, m, rad"``, ``"-"``.
        doc: one line.
        layout: for flat controller vectors, the :class:`hexocp.model.layout.VectorLayout` naming its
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
            e.g. ``hexocp.control.controller.ERROR_BITS``); None: any non-zero status is bad.
        requires: ``"module:attribute"`` that must exist for the entry to be generated.
        doc: one line for the manifest and README.
        tolerant: names of inputs whose non-finite entries are replaced by a documented default
            instead of being flagged (e.g. the OCP's warm start); outputs must stay finite.
        build_linked: optional ``(robot, link) -> casadi.Function``: the Function that is generated,
            with its shared sub-functions passed through ``link`` (:mod:`hexocp.embedded.linking`);
            ``build(robot)`` by default. It computes the same outputs as ``build``.
        composed: optional ``(robot, link) -> hexocp.embedded.ticks.ComposedTick``: a function
            composed in C from CasADi-generated halves (:mod:`hexocp.embedded.ticks`). ``build``
            then returns its Python reference: ``inputs (list) -> outputs (list)``.
        committed_nominal: the nominal input sets are written into the committed C tests; False
            for the ticks, whose C tests run from the initial memory (no Python-made constants).
        tolerance: agreement of the C with the reference (absolute or relative), 1e-12 for a CasADi
            Function; looser for a composed tick whose reference solves its QP with Python OSQP.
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
    build_linked: Callable | None = None
    composed: Callable | None = None
    committed_nominal: bool = True
    tolerance: float = 1e-12

    def __post_init__(self):
        if not re.fullmatch(r"hexocp_[a-z0-9_]+", self.name):
            raise CodegenError(f"function name {self.name!r} must match hexocp_[a-z0-9_]+")
        names = [p.name for p in self.inputs + self.outputs]
        if len(set(p.name for p in self.inputs)) != len(self.inputs) or len(set(p.name for p in self.outputs)) != len(
            self.outputs
        ):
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

    def function(self, robot):
        """The reference: ``build(robot)`` conformed to the ports (a Python callable for a composed tick)."""
        f = self.build(robot)
        return f if self.composed is not None else conform(f, self)

    def linked_function(self, robot, link) -> ca.Function:
        """The Function that is generated, its shared sub-functions passed through ``link``."""
        if self.composed is not None:
            raise CodegenError(f"{self.name} is composed in C (hexocp.embedded.ticks), not one CasADi Function")
        f = self.build(robot) if self.build_linked is None else self.build_linked(robot, link)
        return conform(f, self)

    @staticmethod
    def reference_call(function, inputs) -> list:
        """Outputs of the reference ``function`` (from :meth:`function`) on a list of inputs."""
        return function.call(inputs) if isinstance(function, ca.Function) else function(inputs)

    @property
    def c_file(self) -> str:
        """The generated C source of this function (``solvers/<name>.c``)."""
        return f"{self.name}.c"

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


__all__ = [
    "COEFF_GUARD_BOUND",
    "DEFAULT_SET",
    "GUARD_BOUND",
    "FunctionSpec",
    "HostileCase",
    "Port",
    "conform",
    "guard",
    "total_instructions",
]
