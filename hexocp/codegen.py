"""Embedded C from the CasADi formulation (DESIGN.md, "Embedded C (solvers/)").

One declarative :data:`REGISTRY` (:mod:`hexocp.codegen_registry`, entries of
:class:`~hexocp.codegen_spec.FunctionSpec`) lists the functions that the robot's 1 kHz controller
links.
:func:`generate` turns the available entries into ``hexocp.c`` / ``hexocp.h`` with ONE CasADi
:class:`casadi.CodeGenerator` (``casadi_real`` = double, ``casadi_int`` = int, locals kept in the
work vector ``w`` so that the whole scratch memory is static and given by the ``*_work``
functions), plus ``CMakeLists.txt``, ``example/main.c``, ``tests/test_hexocp.c``, ``README.md``
and ``manifest.json``. The output is deterministic (sorted keys, no timestamps, no absolute
paths), so :func:`check` can compare a fresh generation byte for byte with ``solvers/``.

:func:`load` compiles the sources once (cache keyed by their hash, in ``<dir>/build/`` or the
user cache), loads them with ctypes through CasADi's standard C API (``f``, ``f_work``,
``f_n_in``, ``f_sparsity_in``, ...) and returns a :class:`GeneratedLibrary` whose functions take
and return NumPy arrays, with every buffer allocated once.

Every C function takes dense columns; an ``(n,)`` port is a column of n doubles, an ``(r, c)``
port is stored column-major (CasADi's order). Leg-major 18-vectors are
``[leg1 x, y, z, leg2 x, y, z, ...]``.
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from .codegen_registry import REGISTRY, attitude_ocp_spec, available_specs, spec_by_name, step_spec
from .codegen_spec import (
    COEFF_GUARD_BOUND,
    DEFAULT_SET,
    GUARD_BOUND,
    FunctionSpec,
    HostileCase,
    Port,
    conform,
    guard,
    total_instructions,
)
from .exceptions import CodegenError, InvalidInputError

#: Base name of the generated C source and of its one header.
LIB_NAME = "hexocp"
#: Options of the one CodeGenerator (recorded, with the CasADi version, in the manifest).
CODEGEN_OPTIONS: dict = {
    "casadi_int": "int",
    "casadi_real": "double",
    "with_header": True,
    "verbose": True,
    "avoid_stack": True,  # SX locals go to w: the *_work sizes are the whole scratch memory
}
#: Strict flags for all hand-written C (example, C tests, bench harness).
STRICT_FLAGS: tuple[str, ...] = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")
#: The one relaxation allowed for the CasADi-generated sources: they leave iw/w/mem unused
#: (acados issue #13, casadi issue #1741).
GENERATED_EXTRA_FLAGS: tuple[str, ...] = ("-Wno-unused-parameter",)
#: sizeof(void*) used for the byte counts of sz_arg / sz_res in the manifest (64-bit target).
POINTER_BYTES = 8
MANIFEST_FORMAT = 1


# ---------------------------------------------------------------------------------------------
# generation
# ---------------------------------------------------------------------------------------------


def repo_root() -> Path:
    """The source checkout (the folder holding ``robot_description/``), else the working dir."""
    root = Path(__file__).resolve().parents[1]
    return root if (root / "robot_description").is_dir() else Path.cwd()


def default_dir() -> Path:
    """``solvers/`` next to ``robot_description/``."""
    return repo_root() / "solvers"


def options_sha256() -> str:
    """SHA-256 of the generator's options, flags and CasADi version."""
    blob = json.dumps(
        {"casadi": ca.__version__, "options": CODEGEN_OPTIONS, "strict": STRICT_FLAGS, "extra": GENERATED_EXTRA_FLAGS},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()


_SZ_RE = re.compile(r"#define (\w+)_SZ_(ARG|RES|IW|W) (\d+)")


def work_sizes_from_header(text: str) -> dict[str, dict[str, int]]:
    """``{function: {sz_arg, sz_res, sz_iw, sz_w}}`` from the ``*_SZ_*`` defines of the header.

    These are the values the ``*_work`` functions return (tested against the compiled C).
    """
    out: dict[str, dict[str, int]] = {}
    for name, what, n in _SZ_RE.findall(text):
        out.setdefault(name, {})[f"sz_{what.lower()}"] = int(n)
    return out


def _work_bytes(sz: Mapping[str, int]) -> dict[str, int]:
    b = {
        "sz_arg": sz["sz_arg"] * POINTER_BYTES,
        "sz_res": sz["sz_res"] * POINTER_BYTES,
        "sz_iw": sz["sz_iw"] * 4,  # casadi_int = int
        "sz_w": sz["sz_w"] * 8,  # casadi_real = double
    }
    b["total"] = sum(b.values())
    return b


@dataclass(frozen=True)
class Generated:
    """One generated function: its spec, the CasADi Function, and its nominal input sets."""

    spec: FunctionSpec
    function: ca.Function
    nominal: dict

    def outputs(self, inputs) -> list[np.ndarray]:
        """CasADi outputs for one input set, as arrays shaped like the ports."""
        res = self.function.call([_to_casadi(x, p) for x, p in zip(inputs, self.spec.inputs, strict=True)])
        return [_to_port(np.asarray(r, dtype=float), p) for r, p in zip(res, self.spec.outputs, strict=True)]


def _to_casadi(x, port: Port) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if len(port.shape) == 2 and arr.ndim == 2:
        return arr
    return arr.reshape(port.rows, port.cols, order="F")


def _to_port(arr: np.ndarray, port: Port) -> np.ndarray:
    return arr.reshape(port.shape, order="F") if len(port.shape) == 2 else arr.reshape(-1)


def build_all(robot=None, registry: Iterable[FunctionSpec] | None = None) -> list[Generated]:
    """Build the CasADi Functions of every available registry entry (sorted by name)."""
    if robot is None:
        from .robot import load_robot

        robot = load_robot()
    out = []
    for spec in sorted(available_specs(registry), key=lambda s: s.name):
        f = spec.function(robot)
        nominal = {k: tuple(v) for k, v in spec.nominal(robot).items()}
        if DEFAULT_SET not in nominal:
            raise CodegenError(f"{spec.name}: nominal() must define the input set {DEFAULT_SET!r}")
        for k, v in nominal.items():
            if len(v) != len(spec.inputs):
                raise CodegenError(f"{spec.name}: nominal set {k!r} has {len(v)} inputs, expected {len(spec.inputs)}")
        out.append(Generated(spec, f, nominal))
    return out


def _manifest(robot, gens: Sequence[Generated], header: str, files: Mapping[str, bytes]) -> dict:
    from .layout import PARAMETERS, SENSORS

    sizes = work_sizes_from_header(header)
    functions = []
    for g in gens:
        sz = sizes.get(g.spec.name)
        if sz is None or len(sz) != 4:
            raise CodegenError(f"{g.spec.name}: work sizes not found in {LIB_NAME}.h")
        wb = _work_bytes(sz)
        io = 8 * sum(p.size for p in g.spec.inputs + g.spec.outputs)
        functions.append({
            "name": g.spec.name,
            "doc": g.spec.doc,
            "inputs": [p.describe() for p in g.spec.inputs],
            "outputs": [p.describe() for p in g.spec.outputs],
            "status": g.spec.status,
            "status_error_bits": g.spec.error_bits,
            "n_instructions": int(g.function.n_instructions()),
            "n_instructions_total": total_instructions(g.function),
            "work": dict(sz),
            "work_bytes": wb,
            "io_bytes": io,
            "static_bytes": wb["total"] + io,
        })
    return {
        "format": MANIFEST_FORMAT,
        "library": LIB_NAME,
        "header": f"{LIB_NAME}.h",
        "sources": [f"{LIB_NAME}.c"],
        "robot": {"name": robot.name, "urdf": Path(robot.urdf_path).name, "urdf_sha256": robot.urdf_sha256},
        "generator": {
            "casadi_version": ca.__version__,
            "options": CODEGEN_OPTIONS,
            "options_sha256": options_sha256(),
        },
        "compile": {
            "strict_flags": list(STRICT_FLAGS),
            "generated_extra_flags": list(GENERATED_EXTRA_FLAGS),
            "libraries": ["m"],
        },
        "conventions": {
            "casadi_real": "double",
            "casadi_int": "int",
            "storage": "dense columns; (r, c) ports column-major; 18-vectors leg-major",
            "units": "SI (m, s, rad, N)",
            "sizeof_pointer_assumed": POINTER_BYTES,
        },
        "layouts": {"sensors": SENSORS.describe(), "parameters": PARAMETERS.describe()},
        "functions": functions,
        "total_static_bytes": sum(f["static_bytes"] for f in functions),
        "files": {name: hashlib.sha256(data).hexdigest() for name, data in sorted(files.items())},
    }


#: Sub-folder of the embedded OSQP force QP (scheme WF): OSQP's ``src/``, ``inc/`` names are generic.
FORCE_QP_DIR = "force_qp"


def _force_qp_files(robot) -> dict[str, bytes]:
    """The embedded OSQP force QP (:func:`hexocp.force_codegen.generate_force_qp`), by relative path."""
    from .force_codegen import generate_force_qp

    with tempfile.TemporaryDirectory(prefix="hexocp-fqp-") as tmp:
        root = Path(tmp) / FORCE_QP_DIR
        paths = generate_force_qp(root, mass=robot.total_mass)
        return {f"{FORCE_QP_DIR}/{p.relative_to(root).as_posix()}": p.read_bytes() for p in paths}


def render(robot=None, registry: Iterable[FunctionSpec] | None = None) -> dict[str, bytes]:
    """Every generated file, ``{relative path: content}``, without writing ``solvers/``."""
    from . import codegen_templates as tpl

    if robot is None:
        from .robot import load_robot

        robot = load_robot()
    gens = build_all(robot, registry)
    if not gens:
        raise CodegenError("the registry has no available function")
    with tempfile.TemporaryDirectory(prefix="hexocp-cg-") as tmp:
        cg = ca.CodeGenerator(LIB_NAME, dict(CODEGEN_OPTIONS))
        for g in gens:
            cg.add(g.function)
        cg.generate(tmp + os.sep)
        files = {f"{LIB_NAME}.c": (Path(tmp) / f"{LIB_NAME}.c").read_bytes(),
                 f"{LIB_NAME}.h": (Path(tmp) / f"{LIB_NAME}.h").read_bytes()}
    header = files[f"{LIB_NAME}.h"].decode()
    sizes = work_sizes_from_header(header)
    files.update(_force_qp_files(robot))
    force_sources = sorted(k for k in files if k.startswith(f"{FORCE_QP_DIR}/"))
    files["CMakeLists.txt"] = (tpl.cmake_lists(gens) + tpl.force_qp_cmake(force_sources)).encode()
    files["example/main.c"] = tpl.example_main(robot, gens, sizes).encode()
    files["tests/test_hexocp.c"] = tpl.c_tests(robot, gens, sizes).encode()
    files["README.md"] = tpl.readme(gens).encode()
    manifest = _manifest(robot, gens, header, files)
    files["manifest.json"] = (json.dumps(manifest, indent=2, sort_keys=True) + "\n").encode()
    return files


def generate(out_dir=None, robot=None, registry: Iterable[FunctionSpec] | None = None) -> list[Path]:
    """Generate the embedded C into ``out_dir`` (default ``solvers/``).

    Only files whose content changed are rewritten; files listed in an older manifest but no
    longer produced are removed; any other file in ``out_dir`` (e.g. ``build/``) is left alone.

    Returns:
        The paths of all generated files, sorted.
    """
    out = Path(out_dir) if out_dir is not None else default_dir()
    files = render(robot, registry)
    old = _manifest_files(out)
    paths = []
    for rel, data in sorted(files.items()):
        path = out / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if not path.is_file() or path.read_bytes() != data:
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_bytes(data)
            os.replace(tmp, path)
        paths.append(path)
    for rel in sorted(set(old) - set(files)):
        (out / rel).unlink(missing_ok=True)
    return paths


def _manifest_files(directory: Path) -> list[str]:
    try:
        manifest = json.loads((Path(directory) / "manifest.json").read_text())
    except (OSError, ValueError):
        return []
    return [*manifest.get("files", {}), "manifest.json"]


def check(out_dir=None, robot=None, registry: Iterable[FunctionSpec] | None = None) -> list[str]:
    """Stale files of ``out_dir`` (default ``solvers/``) against a fresh generation.

    Returns:
        Sorted relative paths that are missing, differ byte for byte, or are listed in the
        committed manifest but no longer generated; empty when ``out_dir`` is fresh.
    """
    out = Path(out_dir) if out_dir is not None else default_dir()
    files = render(robot, registry)
    stale = [rel for rel, data in files.items() if not (out / rel).is_file() or (out / rel).read_bytes() != data]
    stale += [rel for rel in _manifest_files(out) if rel not in files]
    return sorted(set(stale))


# ---------------------------------------------------------------------------------------------
# compilation and loading
# ---------------------------------------------------------------------------------------------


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


def compile_command(sources: Sequence[Path], output: Path, *, shared: bool, opt: str = "-O2",
                    include: Sequence[Path] = (), generated: bool = True, extra: Sequence[str] = ()) -> list[str]:
    """The compiler command line with the project's flags.

    Args:
        generated: True when ``sources`` are CasADi-generated (adds ``-Wno-unused-parameter``).
    """
    cmd = [*require_compiler(), *STRICT_FLAGS, *(GENERATED_EXTRA_FLAGS if generated else ()), opt]
    if shared:
        cmd += ["-fPIC", "-shared"]
    cmd += [f"-I{p}" for p in include] + [*extra, *map(str, sources), "-o", str(output), "-lm"]
    return cmd


def run_compiler(cmd: Sequence[str]) -> None:
    """Run a compiler command; :class:`CodegenError` with its output if it fails."""
    proc = subprocess.run(list(cmd), capture_output=True, text=True)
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


def _sources(directory: Path) -> tuple[Path, Path]:
    src, hdr = directory / f"{LIB_NAME}.c", directory / f"{LIB_NAME}.h"
    if not src.is_file() or not hdr.is_file():
        raise CodegenError(f"{src} / {hdr} not found: run `hexocp codegen --out {directory}` first")
    return src, hdr


def _atomic_build(target: Path, cmd_for: Callable[[Path], list[str]]) -> Path:
    """Run ``cmd_for(tmp)`` and move ``tmp`` to ``target`` (safe against concurrent builds)."""
    if not target.is_file():
        tmp = target.with_name(f"{target.name}.{os.getpid()}.tmp")
        run_compiler(cmd_for(tmp))
        os.replace(tmp, target)
    return target


def build_object(directory=None, opt: str = "-O2", cache_dir=None) -> Path:
    """Compile ``<dir>/hexocp.c`` (position independent) once per source hash and flags.

    Args:
        directory: the generated folder (default ``solvers/``).
        opt: optimisation flag.
        cache_dir: where to keep the object (default ``<dir>/build/``, else the user cache).
    """
    directory = Path(directory) if directory is not None else default_dir()
    src, hdr = _sources(directory)
    cc = require_compiler()
    flags = [*STRICT_FLAGS, *GENERATED_EXTRA_FLAGS, opt, "-fPIC"]
    h = hashlib.sha256()
    for part in (src.read_bytes(), hdr.read_bytes(), shlex.join([*cc, *flags]).encode()):
        h.update(hashlib.sha256(part).digest())
    cache = Path(cache_dir) if cache_dir is not None else build_dir(directory)
    cache.mkdir(parents=True, exist_ok=True)
    obj = cache / f"{LIB_NAME}-{h.hexdigest()[:16]}.o"
    return _atomic_build(obj, lambda tmp: [*cc, *flags, f"-I{directory}", "-c", str(src), "-o", str(tmp)])


def build_shared(directory=None, opt: str = "-O2", cache_dir=None) -> Path:
    """The shared library of ``<dir>/hexocp.c`` (from :func:`build_object`), built once."""
    obj = build_object(directory, opt, cache_dir)
    lib = obj.with_name(f"lib{obj.stem}.so")
    return _atomic_build(lib, lambda tmp: [*require_compiler(), "-shared", str(obj), "-o", str(tmp), "-lm"])


_CINT = ctypes.c_int
_PINT = ctypes.POINTER(ctypes.c_int)


class CFunction:
    """One generated C function called from Python, with its buffers allocated once.

    ``f(*inputs)`` copies the inputs (array-likes of the port sizes; an ``(r, c)`` port as an
    ``(r, c)`` array) into preallocated buffers, calls the C, and returns new arrays shaped like
    the output ports: one array, or a tuple when there are several outputs.

    A flat float64 array of the port's size (what a 1 kHz loop passes) is copied straight into
    its buffer; anything else goes through the general conversion. Both give the same values.
    """

    #: The fast path's dtype (numpy's dtype objects of the builtin types are singletons: ``is`` works).
    _FLOAT64 = np.dtype(np.float64)

    def __init__(self, cdll: ctypes.CDLL, entry: Mapping):
        self.name = entry["name"]
        self.entry = entry
        self.inputs = [Port(p["name"], tuple(p["shape"]), p["unit"]) for p in entry["inputs"]]
        self.outputs = [Port(p["name"], tuple(p["shape"]), p["unit"]) for p in entry["outputs"]]
        get = lambda suffix, res, args=None: _sym(cdll, f"{self.name}{suffix}", res, args)  # noqa: E731
        n_in, n_out = get("_n_in", _CINT)(), get("_n_out", _CINT)()
        if (n_in, n_out) != (len(self.inputs), len(self.outputs)):
            raise CodegenError(f"{self.name}: C has {n_in} inputs / {n_out} outputs, manifest {len(self.inputs)} / "
                               f"{len(self.outputs)}: the build is stale")
        name_in = get("_name_in", ctypes.c_char_p, [_CINT])
        name_out = get("_name_out", ctypes.c_char_p, [_CINT])
        sp_in = get("_sparsity_in", _PINT, [_CINT])
        sp_out = get("_sparsity_out", _PINT, [_CINT])
        for kind, ports, nm, sp in (("input", self.inputs, name_in, sp_in), ("output", self.outputs, name_out, sp_out)):
            for i, p in enumerate(ports):
                got = nm(i).decode()
                s = sp(i)
                rows, cols, dense = s[0], s[1], s[2] == 1
                if got != p.name or (rows, cols) != (p.rows, p.cols) or not dense:
                    raise CodegenError(f"{self.name}: C {kind} {i} is {got!r} ({rows}x{cols}, dense={dense}), "
                                       f"manifest says {p.name!r} {p.shape}")
        sz = [ctypes.c_int() for _ in range(4)]
        if get("_work", _CINT, [_PINT] * 4)(*[ctypes.byref(s) for s in sz]) != 0:
            raise CodegenError(f"{self.name}_work failed")
        self.work = dict(zip(("sz_arg", "sz_res", "sz_iw", "sz_w"), (s.value for s in sz), strict=True))
        if self.work != dict(entry["work"]):
            raise CodegenError(f"{self.name}: {self.name}_work gives {self.work}, manifest {dict(entry['work'])}")
        self._incref, self._decref = get("_incref", None), get("_decref", None)
        self._checkout = get("_checkout", _CINT)
        self._release = get("_release", None, [_CINT])
        self._incref()
        self._mem = self._checkout()
        self._in = [np.zeros(p.size) for p in self.inputs]
        self._out = [np.zeros(p.size) for p in self.outputs]
        self._arg = (ctypes.c_void_p * max(self.work["sz_arg"], 1))()
        self._res = (ctypes.c_void_p * max(self.work["sz_res"], 1))()
        for i, b in enumerate(self._in):
            self._arg[i] = b.ctypes.data
        for i, b in enumerate(self._out):
            self._res[i] = b.ctypes.data
        self._iw = (ctypes.c_int * max(self.work["sz_iw"], 1))()
        self._w = (ctypes.c_double * max(self.work["sz_w"], 1))()
        fn = _sym(cdll, self.name, _CINT, [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, _CINT])
        # ctypes objects rather than ints: ctypes passes them as they are, without converting each call
        self._args = (*(ctypes.c_void_p(ctypes.addressof(b)) for b in (self._arg, self._res, self._iw, self._w)),
                      _CINT(self._mem))
        self._fn = fn
        self._fortran = [len(p.shape) == 2 for p in self.inputs]
        self._shape_out = [p.shape if len(p.shape) == 2 else None for p in self.outputs]
        self._flat_shape = [(p.size,) for p in self.inputs]  # the fast path's input shape
        self._flat_out = not any(self._shape_out)

    def __call__(self, *inputs):
        if len(inputs) != len(self._in):
            raise InvalidInputError(f"{self.name} takes {len(self._in)} inputs "
                                    f"({[p.name for p in self.inputs]}), got {len(inputs)}")
        f8 = self._FLOAT64
        for i, (buf, x, flat) in enumerate(zip(self._in, inputs, self._flat_shape, strict=True)):
            # fast path: a flat float64 array is its own ravel and its own column-major reshape
            if x.__class__ is np.ndarray and x.dtype is f8 and x.shape == flat:
                buf[:] = x
            else:
                self._copy_input(i, x)
        if self._fn(*self._args) != 0:
            raise CodegenError(f"{self.name} returned an error code")
        if self._flat_out:
            out = [b.copy() for b in self._out]
        else:
            out = [b.reshape(s, order="F").copy() if s else b.copy()
                   for b, s in zip(self._out, self._shape_out, strict=True)]
        return out[0] if len(out) == 1 else tuple(out)

    def _copy_input(self, i: int, x) -> None:
        """Convert input ``i`` (any array-like of the port's size; ``(r, c)`` column-major) into its buffer."""
        buf, port = self._in[i], self.inputs[i]
        try:
            if self._fortran[i]:
                x = np.asarray(x, dtype=float)
                if x.ndim == 2 and x.shape != port.shape:
                    raise ValueError
                buf[:] = x.reshape(-1, order="F")
            else:
                buf[:] = np.ravel(x)
        except ValueError:
            raise InvalidInputError(f"{self.name}: input {port.name!r} needs shape {port.shape} [{port.unit}], "
                                    f"got {np.shape(x)=}") from None

    def __repr__(self):
        sig = ", ".join(f"{p.name}{list(p.shape)}" for p in self.inputs)
        res = ", ".join(f"{p.name}{list(p.shape)}" for p in self.outputs)
        return f"<CFunction {self.name}({sig}) -> {res}>"

    def __del__(self):  # pragma: no cover - interpreter shutdown order
        try:
            self._release(self._mem)
            self._decref()
        except Exception:
            pass


def _sym(cdll, name, restype, argtypes=None):
    try:
        fn = getattr(cdll, name)
    except AttributeError as exc:
        raise CodegenError(f"symbol {name!r} missing from {cdll._name}: the build is stale") from exc
    fn.restype = restype
    fn.argtypes = argtypes or []
    return fn


class GeneratedLibrary:
    """The compiled generated C, loaded with ctypes.

    Attributes:
        path: the shared library.
        directory: the generated folder it was built from.
        manifest: the parsed ``manifest.json``.
        functions: ``{name: CFunction}``; each is also an attribute (``lib.hexocp_fk(J)``).
    """

    def __init__(self, path: Path, directory: Path, manifest: Mapping):
        self.path, self.directory, self.manifest = Path(path), Path(directory), manifest
        self._cdll = ctypes.CDLL(str(path))
        if _sym(self._cdll, f"{LIB_NAME}_casadi_int_size", _CINT)() != ctypes.sizeof(ctypes.c_int):
            raise CodegenError("casadi_int is not int in the compiled library")
        if _sym(self._cdll, f"{LIB_NAME}_casadi_real_size", _CINT)() != ctypes.sizeof(ctypes.c_double):
            raise CodegenError("casadi_real is not double in the compiled library")
        self.functions = {e["name"]: CFunction(self._cdll, e) for e in manifest["functions"]}

    def __getattr__(self, name):
        functions = self.__dict__.get("functions", {})
        if name in functions:
            return functions[name]
        raise AttributeError(f"{name!r}: the generated library has {sorted(functions)}")

    def __dir__(self):
        return [*super().__dir__(), *self.functions]

    def __repr__(self):
        return f"<GeneratedLibrary {self.path.name}: {', '.join(self.functions)}>"


def load(dir=None, opt: str = "-O2", cache_dir=None) -> GeneratedLibrary:  # noqa: A002 - the public name is `dir`
    """Compile (if needed) and load the generated C of ``dir`` (default ``solvers/``).

    The build is cached by the hash of the sources and flags in ``cache_dir`` (default
    ``<dir>/build/``, git-ignored; the user cache if that is not writable).

    Raises:
        CodegenError: no C compiler, no generated sources, compilation failure, or a library
            that does not match its manifest.
    """
    directory = Path(dir) if dir is not None else default_dir()
    try:
        manifest = json.loads((directory / "manifest.json").read_text())
    except (OSError, ValueError) as exc:
        raise CodegenError(f"cannot read {directory / 'manifest.json'}: {exc}; run `hexocp codegen`") from exc
    return GeneratedLibrary(build_shared(directory, opt=opt, cache_dir=cache_dir), directory, manifest)


__all__ = [
    "CODEGEN_OPTIONS",
    "CFunction",
    "COEFF_GUARD_BOUND",
    "DEFAULT_SET",
    "FunctionSpec",
    "GENERATED_EXTRA_FLAGS",
    "GUARD_BOUND",
    "Generated",
    "GeneratedLibrary",
    "HostileCase",
    "LIB_NAME",
    "Port",
    "REGISTRY",
    "STRICT_FLAGS",
    "attitude_ocp_spec",
    "available_specs",
    "build_all",
    "build_dir",
    "build_object",
    "build_shared",
    "check",
    "compile_command",
    "conform",
    "default_dir",
    "find_compiler",
    "generate",
    "guard",
    "load",
    "options_sha256",
    "render",
    "require_compiler",
    "run_compiler",
    "spec_by_name",
    "step_spec",
    "total_instructions",
    "work_sizes_from_header",
]
