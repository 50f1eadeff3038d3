"""Terrains of the simulated experiments (paper, Section 4), seeded and reproducible.

The kinds, named as on the command line:

* ``"flat"``: a rigid horizontal plane at z = 0.
* ``"soft"``: the artificial soft terrain of Section 4.2. A rigid floor carries a base of two EPE
  plates (0.04 m of foam, 15 m x 6 m); 30 extra EPE plates (1 m x 1 m x 0.02 m) and two plywood
  boards (1.2 m x 0.8 m x 0.018 m) are dropped at random places ahead of the start, each resting
  flat on the highest plate under it, up to five foam layers (0.10 m). The foam follows the
  crushable-foam law of :mod:`hexocp.sim.soil` (preset ``"epe"``), with the strain taken over the
  whole stack under the foot; the plywood and the floor are rigid MuJoCo contacts.
* ``"slope"``: the natural soft ground of Section 4.3, plastic soil (Bekker-Wong, preset
  ``"lete_sand"``, :data:`hexocp.sim.soil.DEFAULT_SOIL`) rising along the walking direction x at
  a slope drawn from [3, 6] deg, with a
  cross slope drawn from [-1, 1] deg, and gentle undulations: twelve mounds 15-50 mm high and
  1.3-4 m across ahead of the start.
* ``"soil:NAME"`` and ``"soil:NAME:DEG"``: a plane of the soil preset NAME
  (:data:`hexocp.sim.soil.SOILS`), level or rising at DEG degrees along +x, |DEG| <= 30.
* ``"slope:DEG"``: a rigid plane rising at DEG degrees along +x (uphill straight ahead for
  DEG > 0, where the robot pitches nose-up, that is negative pitch), |DEG| <= 30.

The geometry of ``soft`` and ``slope`` for a seed is that of hexocp 0.2 (the same plates and
mounds); only the ground's law changed.

The plates are axis-aligned (no random yaw) and the mounds are caps of spheres, so
:meth:`Terrain.height` and :meth:`Terrain.sphere_center_height` are exact for the geometry that
MuJoCo collides with, and the deformable pieces (:meth:`Terrain.ground_pieces`) are exact for the
law of :mod:`hexocp.sim.ground`.

The robot starts at the origin facing +x; no plate or mound reaches |x| < 1.8 m, where it
stands.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..exceptions import InvalidInputError
from .contact import EPE_PLATE_THICKNESS, PLYWOOD, RIGID, ContactMaterial, foam
from .ground import BOX, PLANE, SPHERE, GroundPieces
from .soil import DEFAULT_FOAM, DEFAULT_SOIL, SOILS, foam_preset, soil_preset

#: Terrain kinds of :class:`TerrainSpec` (``"rigid_slope"`` is what ``"slope:DEG"`` parses to,
#: ``"soil"`` what ``"soil:NAME[:DEG]"`` parses to).
TERRAIN_KINDS = ("flat", "soft", "slope", "rigid_slope", "soil")
#: Largest |slope| of a rigid slope [deg].
MAX_SLOPE_DEG = 30.0
#: Range of the natural slope angle drawn for ``"slope"`` [deg].
NATURAL_SLOPE_RANGE_DEG = (3.0, 6.0)
#: Range of the natural cross slope drawn for ``"slope"`` [deg].
NATURAL_CROSS_SLOPE_RANGE_DEG = (-1.0, 1.0)

# Geometry of the artificial soft terrain (paper, Section 4.2) [m].
_SOFT_X = (-3.0, 12.0)  #: extent of the foam base along x
_SOFT_Y = (-3.0, 3.0)  #: extent of the foam base along y
_BASE_LAYERS = 2
_MAX_LAYERS = 5
_N_FOAM_PLATES = 30
_FOAM_PLATE = (1.0, 1.0, EPE_PLATE_THICKNESS)
_N_PLYWOOD = 2
_PLYWOOD_PLATE = (1.2, 0.8, 0.018)
_START_CLEAR_X = 1.8  #: no extra plate reaches |x| < this, where the robot starts
_PLACEMENT_TRIES = 50

# Mounds of the natural slope [m].
_N_MOUNDS = 12
_MOUND_RADIUS = (15.0, 40.0)
_MOUND_RISE = (0.015, 0.05)
_MOUND_X = (2.5, 12.0)
_MOUND_Y = (-2.5, 2.5)
_MAX_SINKAGE = 0.06  #: deepest sinkage of a foot in the soil, for the mounds' clearance of the start

_GEOM_PREFIX = "terrain_"


@dataclass(frozen=True)
class TerrainSpec:
    """Which terrain, and its seed.

    Attributes:
        kind: one of :data:`TERRAIN_KINDS`.
        slope_deg: slope of a ``"rigid_slope"`` or ``"soil"`` along +x [deg], |slope_deg| <= 30;
            0 otherwise.
        seed: seed of the random geometry (plates, natural slope), an integer >= 0.
        material: the soil preset of ``"soil"`` and ``"slope"`` (:data:`hexocp.sim.soil.SOILS`),
            or the foam preset of ``"soft"`` (:data:`hexocp.sim.soil.FOAMS`); ``""`` is the
            default (``"lete_sand"``, ``"epe"``); ignored by the rigid kinds.
    """

    kind: str = "flat"
    slope_deg: float = 0.0
    seed: int = 0
    material: str = ""

    def __post_init__(self):
        if self.kind not in TERRAIN_KINDS:
            raise InvalidInputError(f"unknown terrain kind {self.kind!r}; known: {list(TERRAIN_KINDS)}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise InvalidInputError(f"terrain seed={self.seed!r} must be an integer >= 0")
        slope = float(self.slope_deg)
        if not math.isfinite(slope) or abs(slope) > MAX_SLOPE_DEG:
            raise InvalidInputError(f"slope angle {self.slope_deg} deg is out of range: |slope| <= {MAX_SLOPE_DEG} deg")
        if self.kind not in ("rigid_slope", "soil") and slope != 0.0:
            raise InvalidInputError(
                f"slope_deg={self.slope_deg} is only meaningful for kinds 'rigid_slope' and 'soil', not {self.kind!r}"
            )
        if self.material:
            if self.kind in ("slope", "soil"):
                soil_preset(self.material)
            elif self.kind == "soft":
                foam_preset(self.material)
            else:
                raise InvalidInputError(
                    f"material={self.material!r} is not meaningful for the rigid kind {self.kind!r}"
                )
        elif self.kind == "soil":
            raise InvalidInputError(f"terrain kind 'soil' needs a soil preset: material one of {sorted(SOILS)}")

    @classmethod
    def parse(cls, name: str, seed: int = 0) -> TerrainSpec:
        """Spec from a terrain name: ``"flat"``, ``"soft"``, ``"slope"``, ``"slope:DEG"``,
        ``"soil:NAME"`` or ``"soil:NAME:DEG"``.

        Raises:
            InvalidInputError: unknown name or soil, a DEG that is not a number, or |DEG| > 30.
        """
        if isinstance(name, TerrainSpec):
            return name
        if not isinstance(name, str):
            raise InvalidInputError(f"terrain name must be a string, got {name!r}")
        text = name.strip().lower()
        if text in ("flat", "soft", "slope"):
            return cls(kind=text, seed=seed)
        if text.startswith("slope:"):
            return cls(kind="rigid_slope", slope_deg=_degrees(name, text.split(":", 1)[1]), seed=seed)
        if text.startswith("soil:"):
            parts = text.split(":")
            if len(parts) > 3 or not parts[1].strip():
                raise InvalidInputError(f"terrain {name!r}: write 'soil:NAME' or 'soil:NAME:DEG'")
            deg = _degrees(name, parts[2]) if len(parts) == 3 else 0.0
            return cls(kind="soil", slope_deg=deg, seed=seed, material=parts[1].strip())
        raise InvalidInputError(
            f"unknown terrain {name!r}; known: 'flat', 'soft', 'slope', 'slope:DEG', 'soil:NAME', 'soil:NAME:DEG' "
            f"(|DEG| <= 30, NAME one of {sorted(SOILS)})"
        )

    @property
    def name(self) -> str:
        """The name that :meth:`parse` reads back (``"slope:10"`` for a 10 deg rigid slope)."""
        if self.kind == "rigid_slope":
            return f"slope:{self.slope_deg:g}"
        if self.kind == "soil":
            return f"soil:{self.material}" + (f":{self.slope_deg:g}" if self.slope_deg else "")
        return self.kind


def _degrees(name: str, value: str) -> float:
    value = value.strip().removesuffix("deg").strip()
    try:
        return float(value)
    except ValueError as exc:
        raise InvalidInputError(f"terrain {name!r}: slope angle {value!r} is not a number of degrees") from exc


def _rng(seed: int, stream: int) -> np.random.Generator:
    """Independent, reproducible random stream ``stream`` of ``seed``."""
    return np.random.default_rng([int(seed), stream])


def _set_deformable(geom) -> None:
    """Deformable terrain geom: the feet (contype 1) do not collide with it, the body box (contype 3)
    does (conaffinity 2); the force on the feet is the law's (:mod:`hexocp.sim.ground`)."""
    geom.contype = 0
    geom.conaffinity = 2
    geom.condim = 3
    geom.priority = 1


def _set_contact(geom, material: ContactMaterial) -> None:
    """Terrain geom: collides with the robot only (contype 0, conaffinity 1), its material wins."""
    geom.contype = 0
    geom.conaffinity = 1
    geom.condim = 3
    geom.priority = 1
    geom.solref = list(material.solref)
    geom.solimp = list(material.solimp)
    geom.friction = list(material.friction)


class Terrain(ABC):
    """A terrain: its geometry in MuJoCo, and its height for tests and the fall detector."""

    def __init__(self, spec: TerrainSpec):
        self.spec = spec

    @property
    def name(self) -> str:
        return self.spec.name

    @abstractmethod
    def height(self, x, y) -> np.ndarray:
        """Height of the undeformed ground surface at ``(x, y)`` [m] (arrays broadcast)."""

    def height_at(self, x: float, y: float) -> float:
        """:meth:`height` at one point, as a float [m] (the fall detector's fast path)."""
        return float(self.height(x, y))

    @abstractmethod
    def sphere_center_height(self, x: float, y: float, radius: float) -> float:
        """Height [m] of the centre of a sphere of ``radius`` [m] resting at ``(x, y)`` untouched."""

    @abstractmethod
    def add_to(self, spec) -> None:
        """Add the terrain's geoms (and assets) to the world body of a ``mujoco.MjSpec``."""

    @abstractmethod
    def geometry(self) -> dict[str, np.ndarray]:
        """Every number that defines the geometry (for reproducibility checks)."""

    def ground_pieces(self) -> GroundPieces | None:
        """The deformable pieces and their laws (:mod:`hexocp.sim.ground`); None for a rigid terrain."""
        return None


class FlatTerrain(Terrain):
    """Rigid horizontal plane z = 0."""

    material = RIGID

    def height(self, x, y):
        return np.zeros(np.broadcast(np.asarray(x, float), np.asarray(y, float)).shape)

    def sphere_center_height(self, x, y, radius):
        return float(radius)

    def add_to(self, spec):
        from ._mujoco import require_mujoco

        mujoco = require_mujoco()
        geom = spec.worldbody.add_geom(
            name=_GEOM_PREFIX + "floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[60, 60, 0.1]
        )
        _set_contact(geom, self.material)

    def geometry(self):
        return {"plane_normal": np.array([0.0, 0.0, 1.0])}


class RigidSlope(Terrain):
    """Rigid plane through the origin rising at ``slope_deg`` along +x: ``z = x tan(slope)``."""

    material = RIGID

    @property
    def angle(self) -> float:
        """Slope angle [rad] (positive: uphill along +x)."""
        return math.radians(self.spec.slope_deg)

    @property
    def normal(self) -> np.ndarray:
        """Upward unit normal of the plane ``(-sin, 0, cos)``."""
        return np.array([-math.sin(self.angle), 0.0, math.cos(self.angle)])

    def height(self, x, y):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return x * math.tan(self.angle)

    def sphere_center_height(self, x, y, radius):
        return float(x * math.tan(self.angle) + radius / math.cos(self.angle))

    def add_to(self, spec):
        from ._mujoco import require_mujoco

        mujoco = require_mujoco()
        half = -0.5 * self.angle  # rotation about y by -angle takes z to (-sin, 0, cos)
        geom = spec.worldbody.add_geom(
            name=_GEOM_PREFIX + "slope",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[60, 60, 0.1],
            quat=[math.cos(half), 0.0, math.sin(half), 0.0],
        )
        _set_contact(geom, self.material)

    def geometry(self):
        return {"plane_normal": self.normal}


@dataclass(frozen=True)
class Plate:
    """An axis-aligned box of the soft terrain [m]: centre ``(x, y)``, half sizes, bottom and top."""

    x: float
    y: float
    half_x: float
    half_y: float
    bottom: float
    top: float
    material: ContactMaterial

    def covers(self, x, y):
        """Mask of the points on the closed top face."""
        return (np.abs(x - self.x) <= self.half_x) & (np.abs(y - self.y) <= self.half_y)

    def overlaps(self, other: Plate) -> bool:
        """Footprints share interior area."""
        return abs(self.x - other.x) < self.half_x + other.half_x and abs(self.y - other.y) < self.half_y + other.half_y


class SoftTerrain(Terrain):
    """Artificial soft terrain of EPE foam plates and plywood boards on a rigid floor (Section 4.2)."""

    def __init__(self, spec: TerrainSpec):
        super().__init__(spec)
        self.plates = self._generate(_rng(spec.seed, 1))

    @staticmethod
    def _generate(rng) -> tuple[Plate, ...]:
        (x0, x1), (y0, y1) = _SOFT_X, _SOFT_Y
        base_top = _BASE_LAYERS * EPE_PLATE_THICKNESS
        plates = [
            Plate(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.0, base_top, foam(base_top))
        ]
        max_foam_top = _MAX_LAYERS * EPE_PLATE_THICKNESS
        kinds = [("foam", _FOAM_PLATE)] * _N_FOAM_PLATES + [("plywood", _PLYWOOD_PLATE)] * _N_PLYWOOD
        for kind, (sx, sy, thick) in kinds:
            hx, hy = 0.5 * sx, 0.5 * sy
            for _ in range(_PLACEMENT_TRIES):
                cx = rng.uniform(_START_CLEAR_X + hx, x1 - hx)
                cy = rng.uniform(y0 + hy, y1 - hy)
                probe = Plate(cx, cy, hx, hy, 0.0, 0.0, RIGID)
                bottom = max(p.top for p in plates if p.overlaps(probe))
                top = bottom + thick
                if kind == "foam" and top <= max_foam_top + 1e-12:
                    plates.append(Plate(cx, cy, hx, hy, bottom, top, foam(top)))
                    break
                if kind == "plywood" and bottom <= max_foam_top + 1e-12:
                    plates.append(Plate(cx, cy, hx, hy, bottom, top, PLYWOOD))
                    break
        return tuple(plates)

    def height(self, x, y):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        out = np.zeros(x.shape)
        for p in self.plates:
            out = np.where(p.covers(x, y), np.maximum(out, p.top), out)
        return out

    def height_at(self, x, y):
        best = 0.0
        for p in self.plates:
            if abs(x - p.x) <= p.half_x and abs(y - p.y) <= p.half_y and p.top > best:
                best = p.top
        return best

    def sphere_center_height(self, x, y, radius):
        best = float(radius)  # the rigid floor
        for p in self.plates:
            dx = max(abs(x - p.x) - p.half_x, 0.0)
            dy = max(abs(y - p.y) - p.half_y, 0.0)
            rho2 = dx * dx + dy * dy
            if rho2 < radius * radius:
                best = max(best, p.top + math.sqrt(radius * radius - rho2))
        return best

    def add_to(self, spec):
        from ._mujoco import require_mujoco

        mujoco = require_mujoco()
        floor = spec.worldbody.add_geom(
            name=_GEOM_PREFIX + "floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[60, 60, 0.1]
        )
        _set_contact(floor, RIGID)
        for k, p in enumerate(self.plates):
            half_z = 0.5 * (p.top - p.bottom)
            geom = spec.worldbody.add_geom(
                name=f"{_GEOM_PREFIX}plate_{k:02d}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[p.half_x, p.half_y, half_z],
                pos=[p.x, p.y, p.bottom + half_z],
                rgba=[0.9, 0.8, 0.2, 1] if p.material is not PLYWOOD else [0.7, 0.5, 0.3, 1],
            )
            if p.material is PLYWOOD:
                _set_contact(geom, p.material)
            else:
                _set_deformable(geom)

    def geometry(self):
        return {"plates": np.array([[p.x, p.y, p.half_x, p.half_y, p.bottom, p.top] for p in self.plates])}

    @property
    def foam(self):
        """The foam law of the EPE plates (:data:`hexocp.sim.soil.FOAMS`)."""
        return foam_preset(self.spec.material or DEFAULT_FOAM)

    def ground_pieces(self):
        """Each foam plate as a box; its thickness is the whole foam stack under its top (the floor is at z = 0)."""
        rows = [[BOX, p.x - p.half_x, p.y - p.half_y, p.bottom, p.x + p.half_x, p.y + p.half_y, p.top, 0, p.top]
                for p in self.plates if p.material is not PLYWOOD]  # fmt: skip
        return GroundPieces(np.array(rows, dtype=float), (self.foam,))


@dataclass(frozen=True)
class Mound:
    """A gentle mound of the natural slope: the cap of a large buried sphere [m].

    Attributes:
        x: centre of the sphere along x.
        y: centre of the sphere along y.
        z: centre of the sphere along z (far below the ground).
        radius: sphere radius (15-40 m, so that the cap is flat: its rim meets the plane at
            about ``footprint / radius`` rad).
        rise: height of the cap's top above the slope plane, along the plane's normal.
        footprint: radius of the circle where the cap meets the plane, ``sqrt(2 radius rise - rise^2)``.
    """

    x: float
    y: float
    z: float
    radius: float
    rise: float
    footprint: float


class NaturalSlope(Terrain):
    """Natural soft ground (Section 4.3): a soil plane with a small slope, and gentle mounds.

    The ground is the plane ``z = x tan(slope) + y tan(cross_slope)`` with, ahead of the start,
    twelve mounds rising 15-50 mm over 1.3-4 m (caps of buried spheres of radius 15-40 m; their rims
    meet the plane at 1.5-4.7 deg). Planes and spheres keep MuJoCo's collisions analytic (one
    contact per foot) and the resting height of a foot exact: a MuJoCo height field made each
    foot touch several of its prisms, and doubled the cost of a step. The soil contact
    (:data:`hexocp.sim.contact.SOIL`) gives the sinkage.

    Limitation: beyond its rim a mound's sphere runs on under the soil surface, within a foot's
    sinkage for some 0.3-0.6 m; a foot sinking there touches both the plane and the sphere, so
    the soil is stiffer in that band around each mound.
    """

    def __init__(self, spec: TerrainSpec):
        super().__init__(spec)
        self.soil = soil_preset(spec.material or DEFAULT_SOIL)
        rng = _rng(spec.seed, 2)
        self.slope_deg = float(rng.uniform(*NATURAL_SLOPE_RANGE_DEG))
        self.cross_slope_deg = float(rng.uniform(*NATURAL_CROSS_SLOPE_RANGE_DEG))
        self._gx = math.tan(math.radians(self.slope_deg))
        self._gy = math.tan(math.radians(self.cross_slope_deg))
        mounds = []
        while len(mounds) < _N_MOUNDS:
            radius = float(rng.uniform(*_MOUND_RADIUS))
            rise = float(rng.uniform(*_MOUND_RISE))
            x, y = float(rng.uniform(*_MOUND_X)), float(rng.uniform(*_MOUND_Y))
            footprint = math.sqrt(2.0 * radius * rise - rise * rise)
            # beyond its rim the buried sphere stays within a foot's sinkage under the soil surface
            skirt = math.sqrt(footprint**2 + 2.0 * radius * _MAX_SINKAGE) - footprint
            if x - footprint - skirt < _START_CLEAR_X:
                continue
            # the centre lies on the plane's normal through (x, y), so that the cap is round in the plane
            centre = np.array([x, y, self._plane(x, y)]) + (rise - radius) * self.normal
            mounds.append(Mound(*(float(v) for v in centre), radius, rise, footprint))
        self.mounds = tuple(mounds)

    def _plane(self, x, y):
        return x * self._gx + y * self._gy

    @property
    def normal(self) -> np.ndarray:
        """Upward unit normal of the slope plane."""
        n = np.array([-self._gx, -self._gy, 1.0])
        return n / np.linalg.norm(n)

    def height(self, x, y):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        z = self._plane(x, y)
        for m in self.mounds:
            rho2 = (x - m.x) ** 2 + (y - m.y) ** 2
            cap = m.z + np.sqrt(np.maximum(m.radius**2 - rho2, 0.0))
            z = np.maximum(z, np.where(rho2 < m.radius**2, cap, -np.inf))
        return z

    def height_at(self, x, y):
        z = self._plane(x, y)
        for m in self.mounds:
            rho2 = (x - m.x) ** 2 + (y - m.y) ** 2
            if rho2 < m.radius**2:
                z = max(z, m.z + math.sqrt(m.radius**2 - rho2))
        return float(z)

    def sphere_center_height(self, x, y, radius):
        best = self._plane(x, y) + radius * math.sqrt(1.0 + self._gx**2 + self._gy**2)
        for m in self.mounds:
            reach2 = (m.radius + radius) ** 2
            rho2 = (x - m.x) ** 2 + (y - m.y) ** 2
            if rho2 < reach2:
                best = max(best, m.z + math.sqrt(reach2 - rho2))
        return float(best)

    def add_to(self, spec):
        from ._mujoco import require_mujoco

        mujoco = require_mujoco()
        n = self.normal
        angle = math.acos(n[2])
        axis = np.array([-n[1], n[0], 0.0])  # z x n
        norm = np.linalg.norm(axis)
        axis = axis / norm if norm > 0 else np.array([1.0, 0.0, 0.0])
        quat = [math.cos(0.5 * angle), *(math.sin(0.5 * angle) * axis)]
        plane = spec.worldbody.add_geom(
            name=_GEOM_PREFIX + "soil",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[60, 60, 0.1],
            quat=quat,
            rgba=[0.45, 0.35, 0.25, 1],
        )
        _set_deformable(plane)
        for k, m in enumerate(self.mounds):
            geom = spec.worldbody.add_geom(
                name=f"{_GEOM_PREFIX}mound_{k:02d}",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[m.radius, 0.0, 0.0],
                pos=[m.x, m.y, m.z],
                rgba=[0.5, 0.4, 0.3, 1],
            )
            _set_deformable(geom)

    def ground_pieces(self):
        """The soil plane and the mounds' spheres, all of :attr:`soil`."""
        n = self.normal
        rows = [[PLANE, *n, 0.0, 0.0, 0.0, 0, 0.0]]
        rows += [[SPHERE, m.x, m.y, m.z, m.radius, 0.0, 0.0, 0, 0.0] for m in self.mounds]
        return GroundPieces(np.array(rows, dtype=float), (self.soil,))

    def geometry(self):
        return {
            "slope_deg": np.array([self.slope_deg, self.cross_slope_deg]),
            "mounds": np.array([[m.x, m.y, m.z, m.radius, m.rise] for m in self.mounds]),
        }


class SoilPlane(RigidSlope):
    """A plane of soil (``"soil:NAME[:DEG]"``) through the origin, rising at ``slope_deg`` along +x."""

    def __init__(self, spec: TerrainSpec):
        super().__init__(spec)
        self.soil = soil_preset(spec.material)

    def add_to(self, spec):
        from ._mujoco import require_mujoco

        mujoco = require_mujoco()
        half = -0.5 * self.angle
        geom = spec.worldbody.add_geom(
            name=_GEOM_PREFIX + "soil",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[60, 60, 0.1],
            quat=[math.cos(half), 0.0, math.sin(half), 0.0],
            rgba=[0.45, 0.35, 0.25, 1],
        )
        _set_deformable(geom)

    def ground_pieces(self):
        return GroundPieces(np.array([[PLANE, *self.normal, 0.0, 0.0, 0.0, 0, 0.0]]), (self.soil,))


_KINDS = {"flat": FlatTerrain, "soft": SoftTerrain, "slope": NaturalSlope, "rigid_slope": RigidSlope, "soil": SoilPlane}


def make_terrain(terrain: str | TerrainSpec | Terrain = "flat", seed: int = 0) -> Terrain:
    """The terrain of a name (``"flat"``, ``"soft"``, ``"slope"``, ``"slope:DEG"``, ``"soil:NAME[:DEG]"``) or spec.

    Args:
        terrain: a name, a :class:`TerrainSpec`, or an already built :class:`Terrain` (returned as is).
        seed: seed of the random geometry when ``terrain`` is a name.

    Raises:
        InvalidInputError: unknown name, or a slope angle out of range.
    """
    if isinstance(terrain, Terrain):
        return terrain
    spec = terrain if isinstance(terrain, TerrainSpec) else TerrainSpec.parse(terrain, seed=seed)
    return _KINDS[spec.kind](spec)


__all__ = [
    "MAX_SLOPE_DEG",
    "NATURAL_CROSS_SLOPE_RANGE_DEG",
    "NATURAL_SLOPE_RANGE_DEG",
    "TERRAIN_KINDS",
    "FlatTerrain",
    "NaturalSlope",
    "Plate",
    "RigidSlope",
    "SoftTerrain",
    "SoilPlane",
    "Terrain",
    "TerrainSpec",
    "make_terrain",
]
