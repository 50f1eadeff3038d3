"""Import guard for the optional MuJoCo back-end (the ``hexocp[sim]`` extra)."""

from __future__ import annotations

from ..exceptions import OptionalDependencyError


def require_mujoco():
    """Return the ``mujoco`` module, or raise a clear error when it is not installed.

    Raises:
        OptionalDependencyError: ``mujoco`` cannot be imported; the message says how to install it.
    """
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise OptionalDependencyError(
            "the MuJoCo simulation needs the 'mujoco' package, which is not installed: pip install hexocp[sim]"
        ) from exc
    return mujoco


__all__ = ["require_mujoco"]
