"""Flat vector layouts of the controller's sensors and parameters (DESIGN.md, one tick).

The controller tick is a pure function ``(memory, sensors, parameters) -> (memory', J, status)``
on flat column vectors, the same in Python, in the simulation and in the generated C. A
:class:`VectorLayout` names the slices of one such vector, with units, so that every caller
packs and unpacks them the same way and the code-generation manifest can describe them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import InvalidInputError


@dataclass(frozen=True)
class Field:
    """One named slice of a flat vector.

    Attributes:
        name: field name.
        size: number of values.
        unit: SI unit (``"-"`` for a ratio, a flag or a count).
        doc: what it is.
        default: value used when a vector is packed without this field, the same for each of its
            ``size`` values (None: it must be given).
        bounds: ``(low, high)``: the tick clamps a value outside them into them and flags it
            (``TickStatus.PARAM_INVALID``); None: no bounds.
    """

    name: str
    size: int
    unit: str
    doc: str = ""
    default: float | None = None
    bounds: tuple[float, float] | None = None


@dataclass(frozen=True)
class VectorLayout:
    """An ordered set of fields packed into one flat vector."""

    name: str
    fields: tuple[Field, ...]

    @property
    def size(self) -> int:
        return sum(f.size for f in self.fields)

    def slice(self, name: str) -> slice:
        start = 0
        for f in self.fields:
            if f.name == name:
                return slice(start, start + f.size)
            start += f.size
        raise KeyError(f"{self.name} has no field {name!r}; fields: {[f.name for f in self.fields]}")

    def get(self, vector, name: str):
        """The slice ``name`` of ``vector`` (NumPy array or CasADi column)."""
        return vector[self.slice(name)]

    def pack(self, values: dict | None = None, **kwargs) -> np.ndarray:
        """Flat vector from named values; every field without a default must be given."""
        values = {**(values or {}), **kwargs}
        for f in self.fields:
            if f.name not in values and f.default is not None:
                values[f.name] = np.full(f.size, f.default)
        missing = [f.name for f in self.fields if f.name not in values]
        extra = sorted(set(values) - {f.name for f in self.fields})
        if missing or extra:
            raise InvalidInputError(f"{self.name}: missing fields {missing}, unknown fields {extra}")
        out = np.empty(self.size)
        for f in self.fields:
            v = np.asarray(values[f.name], dtype=float).reshape(-1)
            if v.size != f.size:
                raise InvalidInputError(f"{self.name}.{f.name} needs {f.size} values [{f.unit}], got {v.size}")
            out[self.slice(f.name)] = v
        return out

    def unpack(self, vector) -> dict[str, np.ndarray]:
        vector = np.asarray(vector, dtype=float).reshape(-1)
        if vector.size != self.size:
            raise InvalidInputError(f"{self.name} has {self.size} values, got {vector.size}")
        return {f.name: vector[self.slice(f.name)].copy() for f in self.fields}

    def default(self, name: str) -> float:
        """The default of the field ``name`` (KeyError if it has none)."""
        f = self.field(name)
        if f.default is None:
            raise KeyError(f"{self.name}.{name} has no default")
        return f.default

    def defaults(self) -> dict[str, np.ndarray]:
        """``{name: default}`` of the fields that have one (``size`` values each)."""
        return {f.name: np.full(f.size, f.default, dtype=float) for f in self.fields if f.default is not None}

    def field(self, name: str) -> Field:
        """The :class:`Field` called ``name``."""
        for f in self.fields:
            if f.name == name:
                return f
        raise KeyError(f"{self.name} has no field {name!r}; fields: {[f.name for f in self.fields]}")

    def describe(self) -> list[dict]:
        """Manifest entry: name, offset, size, unit and doc of each field (and its default and
        bounds when it has them)."""
        out, start = [], 0
        for f in self.fields:
            entry = {"name": f.name, "offset": start, "size": f.size, "unit": f.unit, "doc": f.doc}
            if f.default is not None:
                entry["default"] = f.default
            if f.bounds is not None:
                entry["bounds"] = list(f.bounds)
            out.append(entry)
            start += f.size
        return out


#: Sensor vector of one tick (45 values).
SENSORS = VectorLayout(
    "sensors",
    (
        Field("tau", 3, "rad", "IMU attitude [yaw, pitch, roll], ZYX, relative to the world"),
        Field("vtau", 3, "rad/s", "rates of the ZYX angles"),
        Field("atau", 3, "rad/s^2", "accelerations of the ZYX angles"),
        Field("J", 18, "m, m, rad", "measured actuator coordinates [Jx, Jz, Jtheta], leg-major"),
        Field("foot_force", 18, "N", "force of the ground on each foot, in the body frame C, leg-major"),
    ),
)

#: The walking parameters of one tick (paper Tables 2 and 5, Eq. 19): the first 12 values of
#: :data:`PARAMETERS`, the layout of hexocp 0.2.
WALKING_FIELDS = (
    Field("S_x", 1, "m", "step length along x of S"),
    Field("S_y", 1, "m", "step length along y of S"),
    Field("S_theta", 1, "rad", "steering angle per step"),
    Field("T", 1, "s", "gait cycle time"),
    Field("lam", 1, "-", "duty factor lambda"),
    Field("h", 1, "m", "step height"),
    Field("H", 1, "m", "body height"),
    Field("tau_dir", 3, "rad", "desired attitude [yaw, pitch, roll]"),
    Field("T_r", 1, "s", "attitude adjustment time (Eq. 19)"),
    Field("dt", 1, "s", "sample time"),
)

#: The rules that the paper does not state (docs/beyond-the-paper.md), as runtime parameters after
#: the walking ones. Each has the value of the ``hexocp`` variant as its default, bounds (a value
#: outside them is clamped and flagged, TickStatus.PARAM_INVALID), and an explicit "off" value
#: that gives the method as published (the ``paper`` variant, robot_description/variants.toml).
RULE_FIELDS = (
    Field(
        "touchdown_force",
        1,
        "N",
        "early-touchdown hold: a swing foot in its descending half whose foot force exceeds this stops "
        "descending (holds its height in S, keeps its planned x, y) until its touchdown; 0 = off (the paper)",
        default=4000.0,
        bounds=(0.0, 1e6),
    ),
    Field(
        "release_force",
        1,
        "N",
        "a held swing foot whose foot force falls below this searches down again at release_speed; "
        "0 = off (a held foot stays held)",
        default=1000.0,
        bounds=(0.0, 1e6),
    ),
    Field(
        "release_speed", 1, "m/s", "downward speed of a held foot that lost its contact", default=0.1, bounds=(0.0, 1.0)
    ),
    Field(
        "search_depth",
        1,
        "m",
        "WT: depth below the planned touchdown point that the swing keeps searching for the ground, over the "
        "last search_fraction of the swing (a smoothstep); 0 = off: the swing ends at its planned point (the paper)",
        default=0.06,
        bounds=(0.0, 0.2),
    ),
    Field(
        "search_fraction",
        1,
        "-",
        "WT: fraction of the swing time over which the search descends",
        default=0.25,
        bounds=(0.01, 1.0),
    ),
    Field(
        "search_peak_speed",
        1,
        "m/s",
        "WT: peak speed of the search's descent (a shorter swing searches less deep)",
        default=0.1,
        bounds=(1e-3, 1.0),
    ),
    Field(
        "replan_residual",
        1,
        "rad",
        "WT drift restart: a new adjustment cycle starts when the filtered residual IMU - plan of pitch or roll "
        "exceeds this; 0 = off: cycles start only at T_r and at support changes (the paper)",
        default=float(np.radians(0.05)),
        bounds=(0.0, 0.2),
    ),
    Field(
        "replan_min_time",
        1,
        "s",
        "WT: shortest adjustment cycle that a drift may cut short",
        default=0.1,
        bounds=(0.0, 100.0),
    ),
    Field(
        "replan_T_r",
        1,
        "s",
        "WT: adjustment time of a cycle that a drift started (T_r if shorter)",
        default=0.4,
        bounds=(0.01, 100.0),
    ),
    Field(
        "startup_speed",
        1,
        "-",
        "body speed during the first support phase, as a fraction of the walking speed; 1 = off (the paper)",
        default=0.5,
        bounds=(0.05, 1.0),
    ),
    Field(
        "attitude_filter_time",
        1,
        "s",
        "time constant of the low-pass on the residual IMU attitude - plan (the attitude estimate of Eqs. 7, 26, "
        "38, 41); 0 = off: the raw IMU attitude",
        default=0.05,
        bounds=(0.0, 10.0),
    ),
    Field(
        "rate_filter_time",
        1,
        "s",
        "time constant of the low-pass on the residual IMU rates and accelerations - plan (Eqs. 7-8); "
        "0 = off: the raw IMU rates and accelerations",
        default=0.1,
        bounds=(0.0, 10.0),
    ),
    Field(
        "contact_force",
        1,
        "N",
        "WFT contact search: a support foot measuring less normal force is lowered along -z of C; 0 = off",
        default=500.0,
        bounds=(0.0, 1e5),
    ),
    Field(
        "contact_search_speed",
        1,
        "m/s",
        "WFT contact search: lowering speed with no force",
        default=0.1,
        bounds=(0.0, 1.0),
    ),
    Field("contact_search_stroke", 1, "m", "WFT contact search: largest extension", default=0.05, bounds=(0.0, 0.2)),
    Field(
        "wft_internal_only",
        1,
        "-",
        "WFT: 1 = the impedance acts on the internal part of the force error only; 0 = on the whole error (the paper)",
        default=1.0,
        bounds=(0.0, 1.0),
    ),
    Field(
        "wft_fold",
        1,
        "-",
        "WFT: 1 = the corrections are folded into the WT plan at each cycle start; 0 = off (the paper)",
        default=1.0,
        bounds=(0.0, 1.0),
    ),
)

#: Gains of the corrected schemes WF, WV, WFV and WFT (WO and WT ignore them), run-time inputs of
#: their ticks, after the rules, with the documented defaults of hexocp.control.schemes (module
#: docstring, "Gains"). They have no bounds: the tick checks them together
#: (hexocp.control.schemes.gains_ok_expr) and uses every default when one is out of range
#: (TickStatus.PARAM_INVALID). The contact search of WFT is among the rules (contact_force, ...).
GAIN_FIELDS = (
    Field("imp_stiffness", 3, "N/m", "foot impedance (WF, WFV, WFT): stiffness K per axis [x, y, z] of C", 1e5),
    Field("imp_damping", 3, "N s/m", "foot impedance: damping D per axis", 2e4),
    Field("imp_mass", 3, "kg", "foot impedance: virtual mass M per axis (0: first-order model)", 0.0),
    Field("imp_max_correction", 1, "m", "foot impedance: saturation of each correction component", 0.05),
    Field("vm_frequency", 3, "Hz", "virtual model (WV, WFV): natural frequency of [pitch, roll, height]", 3.0),
    Field("vm_damping_ratio", 3, "-", "virtual model: damping ratio of [pitch, roll, height]", 1.0),
    Field("vm_leg_stiffness", 1, "N/m", "virtual model: k_leg, the foot moves by -dF / k_leg", 5e5),
    Field("vm_max_correction", 1, "m", "virtual model: saturation of each vertical correction", 0.05),
    Field("vm_distribution_eps", 1, "-", "virtual model: relative damping of the force distribution", 1e-6),
    Field("qp_mu", 1, "-", "force QP (WF, WFV, WFT): friction coefficient of the pyramid", 0.5),
    Field("qp_f_min", 1, "N", "force QP: lower bound of a support leg's normal force", 100.0),
    Field("qp_f_max", 1, "N", "force QP: upper bound of a support leg's normal force", 20000.0),
    Field("qp_w_normal", 1, "1/N^2", "force QP: weight of the squared normal forces", 1.0),
    Field("qp_w_tangential", 1, "1/N^2", "force QP: weight of the squared tangential forces", 1.0),
    Field("qp_regularisation", 1, "1/N^2", "force QP: weight of |f - f_prev|^2", 1e-3),
)

#: Parameters of one tick: the walking parameters (12), the rules (17), then the gains (25):
#: PARAMETERS.size = 54 values.
PARAMETERS = VectorLayout("parameters", WALKING_FIELDS + RULE_FIELDS + GAIN_FIELDS)
#: Size of the walking part of PARAMETERS (the whole layout of hexocp 0.2).
N_WALKING = sum(f.size for f in WALKING_FIELDS)
#: Size of the walking parameters and the rules (the layout of the first paper-variant release).
N_RULES_END = N_WALKING + sum(f.size for f in RULE_FIELDS)


def as_vector(x, n: int, name: str) -> np.ndarray:
    """``x`` as a finite float vector of ``n`` values, or an InvalidInputError naming it."""
    arr = np.asarray(x, dtype=float).reshape(-1)
    if arr.size != n:
        raise InvalidInputError(f"{name} must have {n} values, got {arr.shape=}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} = {arr.tolist()} is not finite")
    return arr


def with_rule_defaults(vector) -> np.ndarray:
    """A PARAMETERS vector from a walking-only vector (the 12 values of hexocp 0.2) by appending
    the rules' defaults (the ``hexocp`` variant) and the default gains, or from a vector of the
    walking parameters and the rules (N_RULES_END values) by appending the default gains; a whole
    PARAMETERS vector is returned as a copy."""
    vec = np.asarray(vector, dtype=float).reshape(-1)
    if vec.size in (N_WALKING, N_RULES_END):
        start, tail = 0, []
        for f in PARAMETERS.fields:
            if start >= vec.size:
                tail.append(np.full(f.size, f.default, dtype=float))
            start += f.size
        return np.concatenate([vec, *tail])
    return vec.copy()


def as_parameters(params) -> np.ndarray:
    """A PARAMETERS vector from a vector or from anything with ``.vector()`` (a WalkingParameters).

    A walking-only vector (12 values) gets the rules' defaults and the default gains appended, a
    vector of the walking parameters and the rules the default gains (:func:`with_rule_defaults`).
    """
    if hasattr(params, "vector"):
        params = params.vector()
    return as_vector(with_rule_defaults(params), PARAMETERS.size, "params (PARAMETERS layout)")


__all__ = [
    "Field",
    "GAIN_FIELDS",
    "N_RULES_END",
    "N_WALKING",
    "PARAMETERS",
    "RULE_FIELDS",
    "SENSORS",
    "VectorLayout",
    "WALKING_FIELDS",
    "as_parameters",
    "as_vector",
    "with_rule_defaults",
]
