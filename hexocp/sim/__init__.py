"""Closed-loop MuJoCo simulation of the hexapod, built from the same URDF (needs ``hexocp[sim]``).

* :class:`Simulation` (:mod:`.simulator`): one :meth:`~Simulation.step` per 1 kHz control tick,
  :meth:`~Simulation.sensors` in ``hexocp.model.layout.SENSORS`` order, ground truth in
  :attr:`~Simulation.state`, fall detector, joint-limit statistics, real-time factor.
* :func:`build_model` (:mod:`.model`): the MuJoCo model, from the URDF through ``mujoco.MjSpec``.
* :class:`TerrainSpec`, :func:`make_terrain` (:mod:`.terrain`): ``flat``, ``soft``, ``slope``,
  ``slope:DEG``, ``soil:NAME[:DEG]``; the rigid contact materials in :mod:`.contact`.
* :mod:`.soil`: the ground as material laws, plastic soil (Bekker-Wong) and crushable foam, with
  cited presets (:data:`SOILS`, :data:`FOAMS`); :mod:`.ground`: those laws acting on the feet
  (:class:`DeformableGround`, footprints through :meth:`Simulation.footprints`).
* :class:`SimConfig` (:mod:`.config`): physics, actuator, noise and fall-detector settings.
* :func:`summarize` (:mod:`.metrics`): the paper's metrics of a recorded run.
* :class:`VideoSpec`, :class:`VideoRecorder`, :class:`FrameRenderer` (:mod:`.video`): an offscreen
  video of a run (``hexocp[video]``); decorations ``(scene, sim) -> None`` add user geoms with
  :func:`add_geom` and :func:`add_arrow`. :func:`view` (:mod:`.viewer`): MuJoCo's viewer on the
  closed loop. What they draw: :mod:`.appearance`; side-by-side clips: :mod:`.clip`.

Importing this package does not need MuJoCo; building a model does, and raises
:class:`~hexocp.exceptions.OptionalDependencyError` ("pip install hexocp[sim]") without it.
"""

from .config import NoiseSpec, SimConfig
from .contact import PLYWOOD, RIGID, SOIL, ContactMaterial, foam
from .ground import FOOTPRINT_COLUMNS, DeformableGround, GroundPieces
from .imu import FilteredDifferentiator, body_rates, quat_to_zyx, zyx_accelerations, zyx_rates
from .initial import StandingPose, ground_attitude, standing_pose
from .metrics import DEFAULT_SETTLE_TIME, AxisMetrics, summarize, tracking_metrics
from .model import HexapodModel, build_model, build_spec
from .simulator import SimState, Simulation
from .soil import (
    FOAMS,
    SOILS,
    FoamParameters,
    SoilParameters,
    bekker_pressure,
    foam_preset,
    foam_stress,
    plate_pressure,
    soil_preset,
    sphere_force_foam,
    sphere_force_soil,
)
from .terrain import (
    MAX_SLOPE_DEG,
    TERRAIN_KINDS,
    FlatTerrain,
    NaturalSlope,
    RigidSlope,
    SoftTerrain,
    SoilPlane,
    Terrain,
    TerrainSpec,
    make_terrain,
)
from .video import CameraSpec, ForceArrows, FrameRenderer, VideoRecorder, VideoSpec, add_arrow, add_geom
from .viewer import view

__all__ = [
    "DEFAULT_SETTLE_TIME",
    "FOAMS",
    "FOOTPRINT_COLUMNS",
    "SOILS",
    "DeformableGround",
    "FoamParameters",
    "GroundPieces",
    "SoilParameters",
    "SoilPlane",
    "bekker_pressure",
    "foam_preset",
    "foam_stress",
    "plate_pressure",
    "soil_preset",
    "sphere_force_foam",
    "sphere_force_soil",
    "MAX_SLOPE_DEG",
    "PLYWOOD",
    "RIGID",
    "SOIL",
    "TERRAIN_KINDS",
    "AxisMetrics",
    "CameraSpec",
    "ContactMaterial",
    "FilteredDifferentiator",
    "FlatTerrain",
    "ForceArrows",
    "FrameRenderer",
    "HexapodModel",
    "NaturalSlope",
    "NoiseSpec",
    "RigidSlope",
    "SimConfig",
    "SimState",
    "Simulation",
    "SoftTerrain",
    "StandingPose",
    "Terrain",
    "TerrainSpec",
    "VideoRecorder",
    "VideoSpec",
    "add_arrow",
    "add_geom",
    "body_rates",
    "build_model",
    "build_spec",
    "foam",
    "ground_attitude",
    "make_terrain",
    "quat_to_zyx",
    "standing_pose",
    "summarize",
    "tracking_metrics",
    "view",
    "zyx_accelerations",
    "zyx_rates",
]
