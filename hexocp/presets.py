"""Walking presets (the paper's Tables 2 and 5 as validated :class:`WalkingParameters`) and the
variants of the method (named value sets of the rule parameters).

The presets live in ``robot_description/presets.toml``, the variants in
``robot_description/variants.toml``, both shipped as the package data ``hexocp.robot_description``
next to the URDF (found the same way as :func:`hexocp.model.robot.default_urdf_path`).
:meth:`WalkingParameters.vector` packs a preset and a variant into the controller's
:data:`hexocp.model.layout.PARAMETERS` vector; :func:`parameter_vector` does the same for anything
a controller accepts.

**Variants.** The tick's parameters are the walking parameters followed by the rules that the
paper does not state (:data:`hexocp.model.layout.RULE_FIELDS`), each with an explicit "off" value:

* ``paper``: the method as published, with only the safety layer (every rule off);
* ``hexocp``: hexocp's default (the layout's defaults), the rules of docs/beyond-the-paper.md.

The gains of the corrected schemes (:data:`hexocp.model.layout.GAIN_FIELDS`) come last; a preset
may set them (:data:`GAINS`), and a variant leaves them alone.

TOML is read with :mod:`tomllib` (Python >= 3.11) or, on Python 3.10, the ``tomli`` package.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .exceptions import InvalidInputError, OptionalDependencyError
from .model.layout import GAIN_FIELDS, N_RULES_END, N_WALKING, PARAMETERS, RULE_FIELDS, with_rule_defaults
from .model.robot import default_urdf_path
from .stage1.attitude import check_tr

PRESETS_FILE = "presets.toml"
VARIANTS_FILE = "variants.toml"
#: The named variants of the method (robot_description/variants.toml).
VARIANTS = ("paper", "hexocp")
#: The variant of every controller unless another is named.
DEFAULT_VARIANT = "hexocp"
_FIELDS = ("S_x", "S_y", "S_theta", "T", "lam", "h", "H", "tau_dir", "T_r", "dt")
_RULES = tuple(f.name for f in RULE_FIELDS)
#: The gains of the corrected schemes in PARAMETERS (hexocp.model.layout.GAIN_FIELDS), optional keys
#: of a preset.
GAINS = tuple(f.name for f in GAIN_FIELDS)


@dataclass(frozen=True)
class WalkingParameters:
    """User-defined walking parameters (paper Tables 2 and 5, Eq. 19), SI units.

    Attributes:
        S_x: step length along x of the slope frame S [m].
        S_y: step length along y of S [m].
        S_theta: steering angle per step [rad], |S_theta| < pi.
        T: gait cycle time [s], > 0.
        lam: duty factor lambda [-], in (0, 1).
        h: step height [m], >= 0.
        H: body height [m], > 0.
        tau_dir: desired attitude ``[yaw, pitch, roll]`` [rad], |pitch|, |roll| < pi/2.
        T_r: attitude adjustment time [s], in ``[dt, lam T]`` (Eq. 19).
        dt: sample time [s], > 0 and below the swing time ``(1 - lam) T``.
        gains: the gains of the corrected schemes that differ from their defaults,
            ``{name: value}`` for names of :data:`GAINS` (``hexocp.model.layout.GAIN_FIELDS``, with
            units); stored as sorted ``(name, values)`` pairs. The tick checks their ranges
            (:func:`hexocp.control.schemes.scheme_gains`).
        name: preset name.
        description: free text.
    """

    S_x: float
    S_y: float
    S_theta: float
    T: float
    lam: float
    h: float
    H: float
    tau_dir: tuple[float, float, float]
    T_r: float
    dt: float
    gains: tuple = ()
    name: str = ""
    description: str = field(default="", compare=False)

    def __post_init__(self):
        object.__setattr__(self, "gains", _gain_pairs(self.gains))
        for name in ("S_x", "S_y", "S_theta", "T", "lam", "h", "H", "T_r", "dt"):
            value = getattr(self, name)
            try:
                value = float(value)
            except (TypeError, ValueError) as exc:
                raise InvalidInputError(f"{name} = {value!r} is not a number") from exc
            if not np.isfinite(value):
                raise InvalidInputError(f"{name} = {value} is not finite")
            object.__setattr__(self, name, value)
        tau = np.asarray(self.tau_dir, dtype=float).reshape(-1)
        if tau.size != 3 or not np.all(np.isfinite(tau)):
            raise InvalidInputError(f"tau_dir = {list(np.atleast_1d(self.tau_dir))} must be 3 finite angles [rad]")
        object.__setattr__(self, "tau_dir", tuple(float(v) for v in tau))
        if not self.T > 0:
            raise InvalidInputError(f"cycle time T = {self.T} s must be > 0")
        if not 0 < self.lam < 1:
            raise InvalidInputError(f"duty factor lam = {self.lam} must lie in (0, 1)")
        if not self.H > 0:
            raise InvalidInputError(f"body height H = {self.H} m must be > 0")
        if not self.h >= 0:
            raise InvalidInputError(f"step height h = {self.h} m must be >= 0")
        if not abs(self.S_theta) < np.pi:
            raise InvalidInputError(f"steering angle S_theta = {self.S_theta} rad must satisfy |S_theta| < pi")
        for k, axis in ((1, "pitch"), (2, "roll")):
            if not abs(self.tau_dir[k]) < np.pi / 2:
                raise InvalidInputError(f"tau_dir {axis} = {self.tau_dir[k]} rad must satisfy |{axis}| < pi/2")
        if not self.dt > 0:
            raise InvalidInputError(f"sample time dt = {self.dt} s must be > 0")
        if not self.dt < self.swing_time:
            raise InvalidInputError(
                f"sample time dt = {self.dt} s must be below the swing time (1 - lam) T = {self.swing_time} s"
            )
        check_tr(self.T_r, self.dt, self.lam, self.T)  # Eq. (19): TimeDomainError names the bound

    @property
    def support_time(self) -> float:
        """Support duration ``lam T`` [s] (the upper bound of Eq. 19)."""
        return self.lam * self.T

    @property
    def swing_time(self) -> float:
        """Swing duration ``t3 = (1 - lam) T`` [s] (Eq. 25)."""
        return (1.0 - self.lam) * self.T

    @property
    def twist(self) -> np.ndarray:
        """Body twist ``[vx, vy, omega]`` of Eq. (35) [m/s, m/s, rad/s]."""
        return np.array([self.S_x, self.S_y, self.S_theta]) / self.support_time

    def __getattr__(self, name):
        # the gains read as attributes too (p.imp_stiffness), like every other PARAMETERS field
        if name in GAINS:
            return self.gain(name)
        raise AttributeError(f"{type(self).__name__!s} has no attribute {name!r}")

    def gain(self, name: str) -> np.ndarray:
        """The value of the gain ``name`` (its default unless set)."""
        if name not in GAINS:
            raise InvalidInputError(f"unknown gain {name!r}; gains: {list(GAINS)}")
        return np.array(dict(self.gains).get(name, PARAMETERS.defaults()[name]), dtype=float)

    def vector(self, variant: str | None = None) -> np.ndarray:
        """The flat :data:`hexocp.model.layout.PARAMETERS` vector: these walking parameters, the
        rule values of ``variant`` (:data:`VARIANTS`; None: :data:`DEFAULT_VARIANT`) and the gains."""
        rules = load_variant(variant or DEFAULT_VARIANT)
        gains = {g: self.gain(g) for g in GAINS}
        return PARAMETERS.pack({**{n: getattr(self, n) for n in _FIELDS}, **rules, **gains})

    @classmethod
    def from_vector(cls, vector, name: str = "") -> WalkingParameters:
        """Inverse of :meth:`vector` (validated; the gains are kept, the rule values are not)."""
        values = PARAMETERS.unpack(with_rule_defaults(vector))
        kwargs = {n: (tuple(values[n]) if n == "tau_dir" else float(values[n][0])) for n in _FIELDS}
        return cls(**kwargs, gains={g: values[g] for g in GAINS}, name=name)

    def as_dict(self) -> dict:
        """Plain dict (for JSON / the manifest): the walking parameters, and every gain by name."""
        out = asdict(self)
        out.pop("gains")
        out["tau_dir"] = list(self.tau_dir)
        out.update({g: self.gain(g).tolist() if self.gain(g).size > 1 else float(self.gain(g)[0]) for g in GAINS})
        return out


def _gain_pairs(gains) -> tuple:
    """Sorted ``(name, values)`` pairs of the gains that differ from their defaults."""
    items = dict(gains).items()
    defaults = PARAMETERS.defaults()
    out = []
    for name, value in items:
        if name not in GAINS:
            raise InvalidInputError(f"unknown gain {name!r}; gains: {list(GAINS)}")
        size = defaults[name].size
        try:
            v = np.broadcast_to(np.asarray(value, dtype=float), (size,))
        except ValueError:
            raise InvalidInputError(f"gain {name} = {value!r} needs {size} values") from None
        if not np.all(np.isfinite(v)):
            raise InvalidInputError(f"gain {name} = {np.asarray(value).tolist()} is not finite")
        if not np.array_equal(v, defaults[name]):
            out.append((name, tuple(float(x) for x in v)))
    return tuple(sorted(out))


def description_dir() -> Path:
    """The ``robot_description`` folder (source checkout or installed ``hexocp.robot_description``)."""
    return default_urdf_path().parent


def presets_path() -> Path:
    """Path of the packaged ``presets.toml``."""
    return description_dir() / PRESETS_FILE


def _toml_module():
    try:
        import tomllib
    except ImportError:  # Python 3.10
        try:
            import tomli as tomllib
        except ImportError as exc:
            raise OptionalDependencyError(
                "reading the walking presets needs tomllib (Python >= 3.11) or tomli on Python 3.10: pip install tomli"
            ) from exc
    return tomllib


def _read(path: Path | None) -> dict:
    path = Path(path) if path is not None else presets_path()
    if not path.is_file():
        raise InvalidInputError(f"presets file not found: {str(path)!r}")
    toml = _toml_module()
    try:
        with path.open("rb") as fh:
            data = toml.load(fh)
    except toml.TOMLDecodeError as exc:
        raise InvalidInputError(f"presets file {str(path)!r} is not valid TOML: {exc}") from exc
    return data


def variants_path() -> Path:
    """Path of the packaged ``variants.toml``."""
    return description_dir() / VARIANTS_FILE


def variant_names(path: str | Path | None = None) -> list[str]:
    """Names of the variants in ``path`` (default: the packaged variants.toml)."""
    return sorted(name for name, table in _read(path or variants_path()).items() if isinstance(table, dict))


def load_variant(name: str, path: str | Path | None = None) -> dict[str, float]:
    """The rule values of variant ``name`` (``"paper"``, ``"hexocp"``): ``{field: value}`` for every
    field of :data:`hexocp.model.layout.RULE_FIELDS`.

    Raises:
        InvalidInputError: unknown variant (naming the known ones), missing or unknown keys, a value
            that is not a finite number or lies outside its field's bounds.
    """
    key = (str(name), str(path))
    if key in _VARIANT_CACHE:
        return dict(_VARIANT_CACHE[key])
    data = _read(path or variants_path())
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    if name not in tables:
        raise InvalidInputError(f"unknown variant {name!r}; available: {sorted(tables)}")
    table = dict(tables[name])
    table.pop("description", None)
    missing = [f for f in _RULES if f not in table]
    unknown = sorted(set(table) - set(_RULES))
    if missing or unknown:
        raise InvalidInputError(f"variant {name!r}: missing keys {missing}, unknown keys {unknown}")
    out = {}
    for f in RULE_FIELDS:
        value = table[f.name]
        try:
            value = float(value)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"variant {name!r}: {f.name} = {value!r} is not a number [{f.unit}]") from exc
        lo, hi = f.bounds
        if not (np.isfinite(value) and lo <= value <= hi):
            raise InvalidInputError(f"variant {name!r}: {f.name} = {value} [{f.unit}] is outside [{lo}, {hi}]")
        out[f.name] = value
    _VARIANT_CACHE[key] = out
    return dict(out)


_VARIANT_CACHE: dict[tuple[str, str], dict[str, float]] = {}


def check_variant(variant) -> str:
    """``variant`` if it is one of :data:`VARIANTS`, else an InvalidInputError naming them."""
    if variant not in VARIANTS:
        raise InvalidInputError(f"variant {variant!r} is not one of {VARIANTS}")
    return variant


def parameter_vector(parameters, variant: str | None = None) -> np.ndarray:
    """The PARAMETERS vector a controller runs with.

    Args:
        parameters: a :class:`WalkingParameters`, a walking-only vector (12 values, the layout of
            hexocp 0.2), a vector of the walking parameters and the rules (N_RULES_END values: the
            default gains are appended) or a whole PARAMETERS vector.
        variant: ``"paper"`` or ``"hexocp"``: its rule values replace those of ``parameters``;
            None keeps the rule values of a whole vector and gives the others
            :data:`DEFAULT_VARIANT`'s.

    Raises:
        InvalidInputError: an unknown variant, or a vector of another size.
    """
    if variant is not None:
        check_variant(variant)
    if hasattr(parameters, "vector"):
        return parameters.vector(variant)
    vec = np.array(parameters, dtype=float).reshape(-1)  # a copy: the caller's vector is not changed
    if vec.size not in (N_WALKING, N_RULES_END, PARAMETERS.size):
        raise InvalidInputError(
            f"parameters must have {PARAMETERS.size} values (layout.PARAMETERS), {N_RULES_END} (walking and "
            f"rules) or {N_WALKING} (walking only), got {vec.size}"
        )
    if vec.size == N_WALKING:
        variant = variant or DEFAULT_VARIANT
    vec = with_rule_defaults(vec)
    if variant is not None:
        for name, value in load_variant(variant).items():
            vec[PARAMETERS.slice(name)] = value
    return vec


def variant_of(vector) -> str | None:
    """The name of the variant whose rule values ``vector`` (PARAMETERS) has, or None (a mix)."""
    vec = np.asarray(vector, dtype=float).reshape(-1)
    for name in VARIANTS:
        if all(vec[PARAMETERS.slice(k)][0] == v for k, v in load_variant(name).items()):
            return name
    return None


def preset_names(path: str | Path | None = None) -> list[str]:
    """Names of the presets in ``path`` (default: the packaged presets.toml)."""
    return sorted(name for name, table in _read(path).items() if isinstance(table, dict))


def load_preset(name: str, path: str | Path | None = None) -> WalkingParameters:
    """Load and validate the preset ``name`` (``"table2"``, ``"table5"``, ...).

    Raises:
        InvalidInputError: unknown preset (naming the known ones), missing or unknown keys.
        TimeDomainError: T_r outside ``[dt, lam T]`` (Eq. 19).
        OptionalDependencyError: Python 3.10 without tomli.
    """
    data = _read(path)
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    if name not in tables:
        raise InvalidInputError(f"unknown preset {name!r}; available: {sorted(tables)}")
    table = dict(tables[name])
    description = str(table.pop("description", ""))
    missing = [f for f in _FIELDS if f not in table]
    unknown = sorted(set(table) - set(_FIELDS) - set(GAINS))
    if missing or unknown:
        raise InvalidInputError(f"preset {name!r}: missing keys {missing}, unknown keys {unknown}")
    gains = {g: table.pop(g) for g in GAINS if g in table}
    return WalkingParameters(**table, gains=gains, name=name, description=description)


__all__ = [
    "DEFAULT_VARIANT",
    "GAINS",
    "PRESETS_FILE",
    "VARIANTS",
    "VARIANTS_FILE",
    "check_variant",
    "load_variant",
    "parameter_vector",
    "variant_names",
    "variant_of",
    "variants_path",
    "WalkingParameters",
    "description_dir",
    "load_preset",
    "preset_names",
    "presets_path",
]
