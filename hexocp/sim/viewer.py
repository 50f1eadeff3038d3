"""MuJoCo's interactive viewer on the closed loop, in real time, with pause and step.

``hexocp view --scheme WT --terrain soft`` opens ``mujoco.viewer.launch_passive`` on the
simulation's model and data, and steps the controller and the simulation from this thread at the
pace of the wall clock (:class:`Pacer`). The viewer draws what the video draws: the URDF's visual
geometry, the terrain's colours, the caption, optional force arrows and decorations
(:mod:`hexocp.sim.video`); the camera follows the body.

Keys (besides MuJoCo's own: mouse to turn and zoom, ``3`` to show the collision geoms, ...):

* ``Space``: pause / resume;
* ``Right``: when paused, one control tick (1 ms);
* ``Page Down``: when paused, 100 ticks (0.1 s).

It needs a display (X11 or Wayland) and GLFW; ``xvfb-run`` provides one for a test. The viewer
calls ``mj_forward`` on the data when it opens, so a run in the viewer is not bit for bit the run
of ``hexocp simulate`` (the metrics are close, not equal).
"""

from __future__ import annotations

import importlib
import math
import threading
import time
from dataclasses import dataclass

from ..exceptions import InvalidInputError, RenderingError
from ._mujoco import has_display, require_mujoco
from .appearance import COLLISION_GROUP, VISUAL_GROUP
from .video import CameraSpec, ForceArrows, overlays, run_title

#: GLFW key codes of the viewer's commands.
KEY_SPACE, KEY_RIGHT, KEY_PAGE_DOWN = 32, 262, 267
#: Ticks that Page Down steps.
PAGE_TICKS = 100
#: At most this much simulated time per viewer update [s]: where the simulation or the drawing
#: cannot keep up, the viewer runs slower than real time instead of ever further behind.
MAX_LAG = 0.25
#: Viewer updates per second of wall time.
SYNC_HZ = 60.0


@dataclass
class Pacer:
    """How many control ticks to run at each viewer update: real time, paused, or stepped.

    Attributes:
        dt: control tick [s].
        speed: simulated seconds per wall-clock second (1: real time).
        paused: no tick runs, except those asked for by :meth:`key`.
        pending: ticks asked for while paused.
    """

    dt: float
    speed: float = 1.0
    paused: bool = False
    pending: int = 0
    _origin: float | None = None  # wall time at which the simulated time 0 would have been

    def __post_init__(self):
        if not (math.isfinite(self.speed) and 0.01 <= self.speed <= 100):
            raise InvalidInputError(f"viewer speed={self.speed} must lie within [0.01, 100]")

    def key(self, keycode: int, sim_time: float, now: float) -> None:
        """A key press (GLFW key code) at wall time ``now`` [s]."""
        if keycode == KEY_SPACE:
            self.paused = not self.paused
            self.pending = 0
            if not self.paused:
                self._origin = now - sim_time / self.speed  # resume without a jump
        elif self.paused and keycode == KEY_RIGHT:
            self.pending += 1
        elif self.paused and keycode == KEY_PAGE_DOWN:
            self.pending += PAGE_TICKS

    def ticks_due(self, sim_time: float, now: float) -> int:
        """Ticks to run now, at simulated time ``sim_time`` and wall time ``now`` [s]."""
        if self.paused:
            n, self.pending = self.pending, 0
            return n
        if self._origin is None:
            self._origin = now - sim_time / self.speed
        lag = (now - self._origin) * self.speed - sim_time
        n = int(lag / self.dt)
        limit = int(round(MAX_LAG / self.dt))
        if n > limit:  # behind real time: run MAX_LAG and let the clock slip
            self._origin = now - (sim_time + limit * self.dt) / self.speed
            n = limit
        return max(n, 0)


def view(
    spec,
    robot=None,
    speed: float = 1.0,
    duration: float | None = None,
    forces: bool = False,
    decorations=(),
    camera: CameraSpec | None = None,
) -> dict:
    """Open the viewer on the closed loop of ``spec`` (a :class:`~hexocp.sim.closed_loop.RunSpec`).

    Args:
        spec: the run; its ``duration`` is ignored, see ``duration``.
        robot: the robot (the packaged URDF when ``None``).
        speed: simulated seconds per wall-clock second.
        duration: close the viewer after this much simulated time [s]; ``None``: when the
            window is closed.
        forces: draw the foot forces as arrows.
        decorations: callables ``(scene, sim)`` that add user geoms (:mod:`hexocp.sim.video`).
        camera: the camera's distance and direction (it follows the body).

    Returns:
        ``ticks``, ``sim_time_s``, ``wall_s``, ``syncs`` (viewer updates), ``fell``, and what
        ran: ``label`` (scheme and variant) and ``implementation`` (``"c"`` or ``"casadi"``).

    Raises:
        RenderingError: no display.
        InvalidInputError: a bad speed or duration.
    """
    if not has_display():
        raise RenderingError(
            "the viewer needs a display (DISPLAY or WAYLAND_DISPLAY is not set); without one, run it "
            "under xvfb-run (Debian: apt-get install xvfb), or record a video: hexocp simulate --video FILE.mp4"
        )
    if duration is not None and not (math.isfinite(duration) and duration > 0):
        raise InvalidInputError(f"viewer duration={duration} s must be > 0")
    mujoco = require_mujoco()
    mujoco_viewer = importlib.import_module("mujoco.viewer")

    from ..model.robot import load_robot
    from .closed_loop import make_controller
    from .simulator import Simulation

    robot = robot or load_robot()
    camera = camera or CameraSpec()
    sim = Simulation(robot, terrain=spec.terrain, seed=spec.seed, noise=spec.noise, record=False)
    ctl, implementation = make_controller(robot, spec)
    pacer = Pacer(sim.dt, speed)
    decorations = list(decorations) + ([ForceArrows()] if forces else [])
    title = run_title(spec)
    y = [sim.sensors()]
    syncs = 0

    def key_callback(keycode):
        pacer.key(int(keycode), sim.time, time.perf_counter())

    start = time.perf_counter()
    before = set(threading.enumerate())
    handle = mujoco_viewer.launch_passive(
        sim.model, sim.data, key_callback=key_callback, show_left_ui=False, show_right_ui=False
    )
    window_threads = set(threading.enumerate()) - before
    with handle:
        handle.cam.type = int(mujoco.mjtCamera.mjCAMERA_TRACKING)
        handle.cam.trackbodyid = sim.hexapod.body_id
        handle.cam.distance = camera.distance
        handle.cam.azimuth = camera.azimuth_deg
        handle.cam.elevation = camera.elevation_deg
        handle.opt.geomgroup[VISUAL_GROUP] = 1
        handle.opt.geomgroup[COLLISION_GROUP] = 0
        while handle.is_running() and (duration is None or sim.time < duration - 0.5 * sim.dt):
            frame_start = time.perf_counter()
            n = pacer.ticks_due(sim.time, frame_start)
            if duration is not None:
                n = min(n, int(round((duration - sim.time) / sim.dt)))
            with handle.lock():
                for _ in range(n):
                    sim.step(ctl.step(y[0]))
                    y[0] = sim.sensors()
                scene = handle.user_scn
                scene.ngeom = 0
                for deco in decorations:
                    deco(scene, sim)
                texts = overlays(sim, title + ("  [paused]" if pacer.paused else ""))
            if hasattr(handle, "set_texts"):  # MuJoCo >= 3.3; it takes the lock itself
                handle.set_texts([(None, gridpos, left, right) for gridpos, left, right in texts])
            handle.sync()
            syncs += 1
            rest = 1.0 / SYNC_HZ - (time.perf_counter() - frame_start)
            if rest > 0:
                time.sleep(rest)
    for thread in window_threads:  # let the window close before the interpreter may exit
        thread.join(timeout=10.0)
    wall = time.perf_counter() - start
    ticks = int(round(sim.time / sim.dt))
    return {
        "ticks": ticks,
        "sim_time_s": sim.time,
        "wall_s": wall,
        "syncs": syncs,
        "fell": sim.fell,
        "label": spec.label(),
        "implementation": implementation,
    }


__all__ = ["KEY_PAGE_DOWN", "KEY_RIGHT", "KEY_SPACE", "PAGE_TICKS", "Pacer", "view"]
