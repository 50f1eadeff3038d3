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
        default: the field's value when none is given (a tuple of ``size`` numbers), or None for a
            field that must always be given.
    """

    name: str
    size: int
    unit: str
    doc: str = ""
    default: tuple[float, ...] | None = None

    def __post_init__(self):
        if self.default is not None:
            d = tuple(float(v) for v in np.broadcast_to(np.asarray(self.default, dtype=float), (self.size,)))
            object.__setattr__(self, "default", d)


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
        """Flat vector from named values; every field must be given."""
        values = {**(values or {}), **kwargs}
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

    def describe(self) -> list[dict]:
        """Manifest entry: name, offset, size, unit, doc (and default) of each field."""
        out, start = [], 0
        for f in self.fields:
            entry = {"name": f.name, "offset": start, "size": f.size, "unit": f.unit, "doc": f.doc}
            if f.default is not None:
                entry["default"] = list(f.default)
            out.append(entry)
            start += f.size
        return out

    def defaults(self) -> dict[str, np.ndarray]:
        """``{name: default}`` of the fields that have one."""
        return {f.name: np.array(f.default) for f in self.fields if f.default is not None}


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

#: Gains of the corrected schemes WF, WV, WFV and WFT (WO and WT ignore them), run-time inputs of
#: their ticks with the documented defaults of hexocp.control.schemes (module docstring, "Gains").
GAIN_FIELDS = (
    Field("imp_stiffness", 3, "N/m", "foot impedance (WF, WFV, WFT): stiffness K per axis [x, y, z] of C", 1e5),
    Field("imp_damping", 3, "N s/m", "foot impedance: damping D per axis", 2e4),
    Field("imp_mass", 3, "kg", "foot impedance: virtual mass M per axis (0: first-order model)", 0.0),
    Field("imp_max_correction", 1, "m", "foot impedance: saturation of each correction component", 0.05),
    Field("search_contact_force", 1, "N", "contact search (WFT): normal force of a foot on the ground", 500.0),
    Field("search_speed", 1, "m/s", "contact search: lowering speed with no force", 0.1),
    Field("search_max_extension", 1, "m", "contact search: largest extension", 0.05),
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

#: Walking parameters of one tick (paper Tables 2 and 5, Eq. 19), then the gains of the corrected
#: schemes (GAIN_FIELDS); PARAMETERS.size values.
PARAMETERS = VectorLayout(
    "parameters",
    (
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
        *GAIN_FIELDS,
    ),
)


def as_vector(x, n: int, name: str) -> np.ndarray:
    """``x`` as a finite float vector of ``n`` values, or an InvalidInputError naming it."""
    arr = np.asarray(x, dtype=float).reshape(-1)
    if arr.size != n:
        raise InvalidInputError(f"{name} must have {n} values, got {arr.shape=}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} = {arr.tolist()} is not finite")
    return arr


def as_parameters(params) -> np.ndarray:
    """A PARAMETERS vector from a vector or from anything with ``.vector()`` (a WalkingParameters)."""
    if hasattr(params, "vector"):
        params = params.vector()
    return as_vector(params, PARAMETERS.size, "params (PARAMETERS layout)")


__all__ = ["Field", "GAIN_FIELDS", "PARAMETERS", "SENSORS", "VectorLayout", "as_parameters", "as_vector"]
