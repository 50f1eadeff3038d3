"""What determines a run besides its RunSpec: the sources that a run reads, and the libraries that compute it.

:func:`sources_sha256` hashes the files of :func:`source_files`; :func:`library_versions` names the
versions of :data:`KEY_LIBRARIES`. The results store keys a run by them (:mod:`hexocp.sim.store`),
and a Ray worker compares them with its driver's (:mod:`hexocp.sim.backends`).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

#: Parts of hexocp that no run reads: the subpackages above hexocp.sim in the layers
#: (tests/test_architecture.py fails on an import of them from below), and the modules of
#: hexocp.sim that arrange, store and judge runs rather than make them (tests/sim/test_store.py
#: checks, in a fresh interpreter, that runs of every kind import none of them).
_NOT_READ_BY_A_RUN = (
    "cli",
    "tune",
    "bench",
    *(f"sim/{m}.py" for m in ("backends", "clip", "cluster", "evidence", "experiments", "plots", "provenance",
                              "seeds", "statistics", "store", "tails")),
)  # fmt: skip
#: Files of robot_description that reach a run only through its RunSpec (the gains, the seed).
_DESCRIPTION_NOT_READ = ("tuned", "seeds.toml")
#: Files of solvers/ that the loaded library is not built from: the build cache, the C tests, the
#: example, the Cortex-M7 size report, the record of the instructions per tick.
_SOLVERS_NOT_READ = ("build", "tests", "example", "sizes.json", "instructions.json")
#: Libraries whose versions enter the key: they compute the run.
KEY_LIBRARIES = ("mujoco", "casadi", "osqp", "numpy", "scipy")


def source_files() -> list[tuple[str, Path]]:
    """``(name, path)`` of every file that a run reads: the package ``hexocp`` (but for
    :data:`_NOT_READ_BY_A_RUN`, folders or files), ``robot_description`` (but for :data:`_DESCRIPTION_NOT_READ`) and
    the generated C of ``solvers/`` (but for :data:`_SOLVERS_NOT_READ`), sorted by name."""
    from ..embedded.build import default_dir
    from ..presets import description_dir

    package = Path(__file__).resolve().parents[1]
    roots = (("hexocp", package, _NOT_READ_BY_A_RUN), ("robot_description", description_dir(), _DESCRIPTION_NOT_READ),
             ("solvers", default_dir(), _SOLVERS_NOT_READ))  # fmt: skip
    out = {}
    for label, root, skip in roots:
        if not root.is_dir():
            continue
        for path in root.rglob("*"):
            rel = path.relative_to(root)
            if not path.is_file() or "__pycache__" in rel.parts or path.suffix == ".pyc":
                continue
            if rel.parts[0] in skip or rel.as_posix() in skip:
                continue
            if label == "hexocp" and rel.parts[0] == "robot_description":
                label_rel = ("robot_description", *rel.parts[1:])  # installed: the description inside the package
                if label_rel[1] in _DESCRIPTION_NOT_READ:
                    continue
                out["/".join(label_rel)] = path
                continue
            out["/".join((label, *rel.parts))] = path
    return sorted(out.items())


def sources_sha256() -> str:
    """SHA-256 (hex) of the names and contents of :func:`source_files`."""
    h = hashlib.sha256()
    for name, path in source_files():
        h.update(name.encode() + b"\0" + hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()


def library_versions() -> dict[str, str | None]:
    """The versions of :data:`KEY_LIBRARIES` (None: not installed)."""
    from importlib import metadata

    out = {}
    for name in KEY_LIBRARIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


__all__ = ["KEY_LIBRARIES", "library_versions", "source_files", "sources_sha256"]
