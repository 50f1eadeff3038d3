"""Compiling the generated C: the compiler, the project's flags, and a build cache keyed by hash.

A generated folder holds one C source per function (``manifest.json``, ``sources``), each with
the flags of its group: ``generated`` (CasADi: the strict flags and ``-Wno-unused-parameter``),
``strict`` (hand-written and template C) and ``osqp`` (OSQP's own sources, see :mod:`.force_qp`).
:func:`build_objects` compiles each source once per content hash (of the source, every header of
the folder, and the command), two at a time, into ``<dir>/build/`` (git-ignored for ``solvers/``)
or the user cache. :func:`build_static` archives them (a program links only the objects it calls),
:func:`build_shared` links them into the shared library that :func:`hexocp.embedded.load` opens.
"""

from __future__ import annotations

import hashlib
import json
import os
import shlex
import shutil
import subprocess
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ..exceptions import CodegenError
from .options import GENERATED_EXTRA_FLAGS, LIB_NAME, STRICT_FLAGS

#: Compile jobs at once (the development and CI machines have two cores).
JOBS = 2
#: Flags of the host builds (the shared library that Python loads, and the archive the tests link):
#: position independent code, and 16 memories for each composed tick, since several loaded
#: libraries (ctypes opens one copy per path) check out one each (:mod:`.ticks`).
HOST_FLAGS = ("-fPIC", "-DHEXOCP_TICK_MAX_MEM=16")


def repo_root() -> Path:
    """The source checkout (the folder holding ``robot_description/``), else the working dir."""
    root = Path(__file__).resolve().parents[2]
    return root if (root / "robot_description").is_dir() else Path.cwd()


def default_dir() -> Path:
    """``solvers/`` next to ``robot_description/``."""
    return repo_root() / "solvers"


def find_compiler() -> list[str] | None:
    """The C compiler command: ``$CC``, else ``cc``, ``gcc`` or ``clang`` on the PATH."""
    env = os.environ.get("CC")
    if env:
        cmd = shlex.split(env)
        return cmd if shutil.which(cmd[0]) else None
    for name in ("cc", "gcc", "clang"):
        path = shutil.which(name)
        if path:
            return [path]
    return None


def require_compiler() -> list[str]:
    """:func:`find_compiler`, or :class:`CodegenError` if there is none."""
    cc = find_compiler()
    if cc is None:
        raise CodegenError(
            "no C compiler found (set $CC or install gcc/clang); the generated C cannot be built "
            "- fall back to the CasADi Functions"
        )
    return cc


def group_flags(group: str) -> tuple[str, ...]:
    """The warning flags of a source group (``generated``, ``strict`` or ``osqp``)."""
    if group == "strict":
        return STRICT_FLAGS
    if group == "generated":
        return (*STRICT_FLAGS, *GENERATED_EXTRA_FLAGS)
    if group == "osqp":
        from .force_qp import OSQP_FLAGS

        return OSQP_FLAGS
    raise CodegenError(f"unknown source group {group!r}")


def compile_command(
    sources: Sequence[Path],
    output: Path,
    *,
    shared: bool,
    opt: str = "-O2",
    include: Sequence[Path] = (),
    generated: bool = True,
    extra: Sequence[str] = (),
) -> list[str]:
    """The compiler command line with the project's flags.

    Args:
        generated: True when ``sources`` are CasADi-generated (adds ``-Wno-unused-parameter``).
    """
    cmd = [*require_compiler(), *STRICT_FLAGS, *(GENERATED_EXTRA_FLAGS if generated else ()), opt]
    if shared:
        cmd += ["-fPIC", "-shared"]
    cmd += [f"-I{p}" for p in include] + [*extra, *map(str, sources), "-o", str(output), "-lm"]
    return cmd


def run_compiler(cmd: Sequence[str], cwd=None) -> None:
    """Run a compiler command (in ``cwd``); :class:`CodegenError` with its output if it fails."""
    proc = subprocess.run(list(cmd), capture_output=True, text=True, cwd=cwd)
    if proc.returncode != 0:
        raise CodegenError(f"compilation failed ({shlex.join(cmd)}):\n{proc.stdout}{proc.stderr}")


def build_dir(directory: Path) -> Path:
    """Cache of compiled objects for ``directory``: ``<dir>/build/`` (git-ignored for
    ``solvers/``), or ``$XDG_CACHE_HOME/hexocp`` when that is not writable."""
    build = directory / "build"
    try:
        build.mkdir(parents=True, exist_ok=True)
        if os.access(build, os.W_OK):
            return build
    except OSError:
        pass
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "hexocp"
    base.mkdir(parents=True, exist_ok=True)
    return base


def read_manifest(directory: Path) -> dict:
    """The ``manifest.json`` of a generated folder."""
    path = Path(directory) / "manifest.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise CodegenError(f"cannot read {path}: {exc}; run `hexocp codegen --out {directory}` first") from exc


def sources(directory: Path) -> list[tuple[Path, str]]:
    """``[(source, flags group)]`` of a generated folder, from its manifest."""
    directory = Path(directory)
    out = [(directory / s["path"], s["flags"]) for s in read_manifest(directory)["sources"]]
    missing = [str(p) for p, _ in out if not p.is_file()]
    if missing:
        raise CodegenError(f"{missing[:3]} not found: run `hexocp codegen --out {directory}` first")
    return out


def include_dirs(directory: Path) -> list[Path]:
    """The include directories of a generated folder (from its manifest)."""
    directory = Path(directory)
    return [directory / d for d in read_manifest(directory).get("include_dirs", ["."])]


def _headers_digest(directory: Path) -> bytes:
    h = hashlib.sha256()
    for inc in include_dirs(directory):
        for p in sorted(inc.glob("*.h")):
            h.update(p.name.encode())
            h.update(hashlib.sha256(p.read_bytes()).digest())
    return h.digest()


def _atomic_build(target: Path, cmd_for: Callable[[Path], list[str]], cwd=None) -> Path:
    """Run ``cmd_for(tmp)`` and move ``tmp`` to ``target`` (safe against concurrent builds)."""
    if not target.is_file():
        tmp = target.with_name(f"{target.name}.{os.getpid()}.{id(cmd_for)}.tmp")
        run_compiler(cmd_for(tmp.resolve()), cwd=cwd)
        os.replace(tmp, target)
    return target


def build_objects(
    directory=None,
    opt: str = "-O2",
    cache_dir=None,
    *,
    cc: Sequence[str] | None = None,
    extra: Sequence[str] = HOST_FLAGS,
    jobs: int = JOBS,
) -> list[Path]:
    """Compile every source of ``directory`` (default ``solvers/``) once per content hash.

    Args:
        opt: optimisation flag.
        cache_dir: where the objects go (default ``<dir>/build/``, else the user cache).
        cc: the compiler command (default :func:`require_compiler`), e.g. a cross compiler.
        extra: more flags for every source (:data:`HOST_FLAGS` by default).
        jobs: compilations at once.

    Returns:
        The object files, in the order of the manifest's sources.
    """
    directory = Path(directory) if directory is not None else default_dir()
    cc = list(cc) if cc is not None else require_compiler()
    # relative paths, compiled in the folder: the command, the cache key and the objects do not
    # depend on where the folder is (solvers/ and a fresh generation share one cache)
    incs = [f"-I{d}" for d in read_manifest(directory).get("include_dirs", ["."])]
    headers = _headers_digest(directory)
    cache = Path(cache_dir) if cache_dir is not None else build_dir(directory)
    cache = cache / "obj"
    cache.mkdir(parents=True, exist_ok=True)

    def one(item):
        src, group = item
        rel = src.relative_to(directory).as_posix()
        cmd = [*cc, *group_flags(group), opt, *extra, *incs, "-c", rel]
        h = hashlib.sha256(src.read_bytes() + headers + shlex.join(cmd).encode()).hexdigest()[:16]
        obj = cache / f"{src.stem}-{h}.o"
        return _atomic_build(obj, lambda tmp: [*cmd, "-o", str(tmp)], cwd=directory)

    items = sources(directory)
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        return list(pool.map(one, items))


def _archive_name(objects: Sequence[Path], stem: str, suffix: str) -> str:
    h = hashlib.sha256("\n".join(p.name for p in objects).encode()).hexdigest()[:16]
    return f"{stem}-{h}{suffix}"


def build_static(directory=None, opt: str = "-O2", cache_dir=None, **kwargs) -> Path:
    """The static library ``lib<hexocp>-<hash>.a`` of every object (built once)."""
    objects = build_objects(directory, opt, cache_dir, **kwargs)
    lib = objects[0].parent.parent / _archive_name(objects, f"lib{LIB_NAME}", ".a")
    ar = shutil.which("ar")
    if ar is None:
        raise CodegenError("`ar` not found: cannot archive the objects")
    return _atomic_build(lib, lambda tmp: [ar, "rcs", str(tmp), *map(str, objects)])


def build_shared(directory=None, opt: str = "-O2", cache_dir=None) -> Path:
    """The shared library of every source of ``directory`` (for ctypes), built once per hash."""
    objects = build_objects(directory, opt, cache_dir)
    lib = objects[0].parent.parent / _archive_name(objects, f"lib{LIB_NAME}", ".so")
    return _atomic_build(lib, lambda tmp: [*require_compiler(), "-shared", *map(str, objects), "-o", str(tmp), "-lm"])


__all__ = [
    "JOBS",
    "HOST_FLAGS",
    "build_dir",
    "build_objects",
    "build_shared",
    "build_static",
    "compile_command",
    "default_dir",
    "find_compiler",
    "group_flags",
    "include_dirs",
    "read_manifest",
    "require_compiler",
    "run_compiler",
    "sources",
]
