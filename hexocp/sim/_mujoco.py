"""Import guard for the optional MuJoCo back-end (the ``hexocp[sim]`` extra), and its OpenGL back-end.

MuJoCo picks its OpenGL back-end from ``MUJOCO_GL`` once, when ``mujoco`` is first imported.
Without a display, its default (GLFW) cannot render, so :func:`require_mujoco` first calls
:func:`select_gl_backend`, which sets ``MUJOCO_GL`` to ``egl`` or ``osmesa`` when there is no
display and the variable is not set: EGL when its library and a vendor (Mesa's software
renderer or a GPU driver) are installed, else OSMesa. A ``MUJOCO_GL`` set by the user is kept.
The choice only matters for rendering (:mod:`hexocp.sim.video`); the physics does not use OpenGL.
"""

from __future__ import annotations

import ctypes.util
import os
import sys
from pathlib import Path

from ..exceptions import OptionalDependencyError

#: Folders where libglvnd looks for EGL vendors (the JSON files that name a driver).
EGL_VENDOR_DIRS = ("/usr/share/glvnd/egl_vendor.d", "/etc/glvnd/egl_vendor.d")
#: The Debian packages of each headless back-end.
DEBIAN_PACKAGES = {"egl": "libegl1 libegl-mesa0 libgl1-mesa-dri", "osmesa": "libosmesa6"}


def has_display(environ=None) -> bool:
    """An X11 or Wayland display is set in the environment."""
    environ = os.environ if environ is None else environ
    return bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"))


def _egl_vendor_present(environ) -> bool:
    dirs = environ.get("__EGL_VENDOR_LIBRARY_DIRS")
    folders = dirs.split(":") if dirs else EGL_VENDOR_DIRS
    return any(Path(d).is_dir() and any(Path(d).glob("*.json")) for d in folders)


def select_gl_backend(environ=None, find_library=ctypes.util.find_library, platform: str = sys.platform) -> str | None:
    """Choose MuJoCo's OpenGL back-end before ``mujoco`` is imported (module docstring).

    Args:
        environ: the environment to read and update (``os.environ`` when ``None``).
        find_library: how to look a shared library up (``ctypes.util.find_library``).
        platform: ``sys.platform``.

    Returns:
        The value of ``MUJOCO_GL`` after the call (``None``: unset, MuJoCo's default, GLFW).
    """
    environ = os.environ if environ is None else environ
    if environ.get("MUJOCO_GL"):
        return environ["MUJOCO_GL"]
    if not platform.startswith("linux") or has_display(environ):
        return None
    wanted = environ.get("PYOPENGL_PLATFORM", "").lower()  # PyOpenGL must agree with MuJoCo
    egl = find_library("EGL") is not None and _egl_vendor_present(environ)
    osmesa = find_library("OSMesa") is not None
    if egl and wanted in ("", "egl"):
        choice = "egl"
    elif osmesa and wanted in ("", "osmesa"):
        choice = "osmesa"
    else:
        return None
    environ["MUJOCO_GL"] = choice
    return choice


def require_mujoco():
    """Return the ``mujoco`` module, or raise a clear error when it is not installed.

    The first call picks the OpenGL back-end (:func:`select_gl_backend`) before the import.

    Raises:
        OptionalDependencyError: ``mujoco`` cannot be imported; the message says how to install it.
    """
    if "mujoco" not in sys.modules:
        select_gl_backend()
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise OptionalDependencyError(
            "the MuJoCo simulation needs the 'mujoco' package, which is not installed: pip install hexocp[sim]"
        ) from exc
    return mujoco


__all__ = ["DEBIAN_PACKAGES", "EGL_VENDOR_DIRS", "has_display", "require_mujoco", "select_gl_backend"]
