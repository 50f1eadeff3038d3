"""Embedded C from the CasADi formulation (DESIGN.md, "Embedded C (solvers/)").

One declarative :data:`~hexocp.embedded.registry.REGISTRY` (entries of
:class:`~hexocp.embedded.spec.FunctionSpec`) lists the functions that the robot's 1 kHz controller
links. :func:`generate` writes **one C file per function**, ``hexocp_<name>.c`` with its header
``hexocp_<name>.h``, each from its own CasADi :class:`casadi.CodeGenerator` (``casadi_real`` =
double, ``casadi_int`` = int, locals kept in the work vector ``w`` so that the whole scratch memory
is static and given by the ``*_work`` functions). A sub-function that several files call (the
domain, the attitude OCP, the plan and finish halves of a scheme, ...) is generated once, in a file
of its own, and called from the others (:mod:`.linking`). The ticks of the corrected schemes are
composed in C from their CasADi halves and the embedded OSQP solve (:mod:`.ticks`).

Beside them: the umbrella header ``hexocp.h``, the typed controller API
(``hexocp_controller.h/.c``, :mod:`.c_api`), the embedded OSQP force QP (``force_qp/``),
``CMakeLists.txt``, ``example/main.c``, ``tests/test_hexocp.c``, ``README.md`` and
``manifest.json``. The output is deterministic (sorted keys, no timestamps, no absolute paths),
so :func:`check` can compare a fresh generation byte for byte with ``solvers/``.

Compiling is :mod:`.build`; loading into Python is :mod:`.loader`.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from ..exceptions import CodegenError
from .build import default_dir
from .bulk_copies import bulk_copies
from .c_api import SCHEMES as CONTROLLER_SCHEMES
from .linking import Linker
from .options import (
    CODEGEN_OPTIONS,
    GENERATED_EXTRA_FLAGS,
    LIB_NAME,
    MANIFEST_FORMAT,
    POINTER_BYTES,
    STRICT_FLAGS,
    options_sha256,
)
from .registry import SHARED, available_specs
from .spec import DEFAULT_SET, FunctionSpec, Port, total_instructions

_SZ_RE = re.compile(r"#define (\w+)_SZ_(ARG|RES|IW|W) (\d+)")
#: Sub-folder of the embedded OSQP force QP (scheme WF): OSQP's ``src/``, ``inc/`` names are generic.
FORCE_QP_DIR = "force_qp"
#: Source groups and their flags (see :data:`hexocp.embedded.options` and :mod:`.force_qp`).
SOURCE_GROUPS = ("generated", "strict", "osqp")


def work_sizes_from_header(text: str) -> dict[str, dict[str, int]]:
    """``{function: {sz_arg, sz_res, sz_iw, sz_w}}`` from the ``*_SZ_*`` defines of a header.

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
    """One generated function: its spec, the reference Function, and its nominal input sets."""

    spec: FunctionSpec
    function: ca.Function
    nominal: dict

    def outputs(self, inputs) -> list[np.ndarray]:
        """Reference outputs for one input set, as arrays shaped like the ports."""
        ins = [_to_casadi(x, p) for x, p in zip(inputs, self.spec.inputs, strict=True)]
        res = self.spec.reference_call(self.function, ins)
        return [_to_port(np.asarray(r, dtype=float), p) for r, p in zip(res, self.spec.outputs, strict=True)]


def _to_casadi(x, port: Port) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if len(port.shape) == 2 and arr.ndim == 2:
        return arr
    return arr.reshape(port.rows, port.cols, order="F")


def _to_port(arr: np.ndarray, port: Port) -> np.ndarray:
    return arr.reshape(port.shape, order="F") if len(port.shape) == 2 else arr.reshape(-1)


def _default_robot(robot):
    if robot is None:
        from ..model.robot import load_robot

        robot = load_robot()
    return robot


def build_all(robot=None, registry: Iterable[FunctionSpec] | None = None, nominal: bool = True) -> list[Generated]:
    """The reference Functions of every available registry entry (sorted by name).

    Args:
        nominal: also evaluate every entry's nominal input sets (the tests and the benchmark; the
            generated files only need those of the entries with ``committed_nominal``).
    """
    robot = _default_robot(robot)
    out = []
    for spec in sorted(available_specs(registry), key=lambda s: s.name):
        f = spec.function(robot)
        sets = {}
        if nominal or spec.committed_nominal:
            sets = {k: tuple(v) for k, v in spec.nominal(robot).items()}
            if DEFAULT_SET not in sets:
                raise CodegenError(f"{spec.name}: nominal() must define the input set {DEFAULT_SET!r}")
            for k, v in sets.items():
                if len(v) != len(spec.inputs):
                    raise CodegenError(
                        f"{spec.name}: nominal set {k!r} has {len(v)} inputs, expected {len(spec.inputs)}"
                    )
        out.append(Generated(spec, f, sets))
    return out


@dataclass(frozen=True)
class Unit:
    """One generated C file ``<name>.c`` / ``<name>.h`` of one CasADi Function.

    Attributes:
        name: its C name (``hexocp_...``), also the file's base name.
        function: the Function generated (its shared sub-functions are calls to other units).
        public: True for a registry function, False for a shared sub-function.
    """

    name: str
    function: ca.Function
    public: bool


def _units(robot, gens: Sequence[Generated], linker: Linker) -> tuple[list[Unit], dict]:
    """The CasADi-generated files, and ``{name: ComposedTick}`` of the ticks composed in C."""
    units, composed = {}, {}
    for g in gens:
        if g.spec.composed is None:
            units[g.spec.name] = Unit(g.spec.name, g.spec.linked_function(robot, linker), True)
        else:
            tick = g.spec.composed(robot, linker)
            composed[g.spec.name] = tick
            for name, f in tick.units.items():
                units[name] = Unit(name, f, False)
    for name, f in linker.units.items():
        units.setdefault(name, Unit(name, f, False))
    return [units[k] for k in sorted(units)], composed


def _generate_unit(unit: Unit, directory: Path) -> dict[str, bytes]:
    cg = ca.CodeGenerator(unit.name, dict(CODEGEN_OPTIONS))
    cg.add(unit.function)
    cg.generate(str(directory) + os.sep)
    c_name = f"{unit.name}.c"
    source = bulk_copies((directory / c_name).read_text(), c_name)
    return {c_name: source.encode(), f"{unit.name}.h": (directory / f"{unit.name}.h").read_bytes()}


def _force_qp_files(robot) -> dict[str, bytes]:
    """The embedded OSQP force QP (:func:`hexocp.embedded.force_qp.generate_force_qp`), by relative path."""
    from .force_qp import generate_force_qp

    with tempfile.TemporaryDirectory(prefix="hexocp-fqp-") as tmp:
        root = Path(tmp) / FORCE_QP_DIR
        paths = generate_force_qp(root, mass=robot.total_mass)
        return {f"{FORCE_QP_DIR}/{p.relative_to(root).as_posix()}": p.read_bytes() for p in paths}


def _sources(files: Mapping[str, bytes], units: Sequence[Unit], hand_written: Sequence[str]) -> list[dict]:
    """Every C source with the flags group it compiles with, sorted by path."""
    from .force_qp import source_groups_relative

    groups = {f"{u.name}.c": "generated" for u in units}
    groups.update({name: "strict" for name in hand_written})
    for group, names in source_groups_relative(sorted(k for k in files if k.startswith(f"{FORCE_QP_DIR}/"))).items():
        groups.update({n: group for n in names})
    return [{"path": p, "flags": groups[p]} for p in sorted(groups)]


def _port_entry(f: ca.Function, i: int, kind: str) -> dict:
    sp = f.sparsity_in(i) if kind == "in" else f.sparsity_out(i)
    name = f.name_in(i) if kind == "in" else f.name_out(i)
    return {"name": name, "shape": [sp.size1(), sp.size2()] if sp.size2() > 1 else [sp.size1()], "size": sp.numel()}


def _manifest(robot, gens, units, header_sizes, files, sources, extra) -> dict:
    from ..model.layout import PARAMETERS, SENSORS

    functions = []
    for g in gens:
        sz = header_sizes.get(g.spec.name)
        if sz is None or len(sz) != 4:
            raise CodegenError(f"{g.spec.name}: work sizes not found in its header")
        wb = _work_bytes(sz)
        io = 8 * sum(p.size for p in g.spec.inputs + g.spec.outputs)
        entry = {
            "name": g.spec.name,
            "doc": g.spec.doc,
            "file": g.spec.c_file,
            "inputs": [p.describe() for p in g.spec.inputs],
            "outputs": [p.describe() for p in g.spec.outputs],
            "status": g.spec.status,
            "status_error_bits": g.spec.error_bits,
            "work": dict(sz),
            "work_bytes": wb,
            "io_bytes": io,
            "static_bytes": wb["total"] + io,
            "calls": sorted(extra.get("calls", {}).get(g.spec.name, [])),
        }
        if g.spec.composed is None:
            entry["n_instructions"] = int(g.function.n_instructions())
            entry["n_instructions_total"] = total_instructions(g.function)
        functions.append(entry)
    internal = []
    for u in units:
        if u.public:
            continue
        sz = header_sizes.get(u.name)
        internal.append(
            {
                "name": u.name,
                "file": f"{u.name}.c",
                "inputs": [_port_entry(u.function, i, "in") for i in range(u.function.n_in())],
                "outputs": [_port_entry(u.function, i, "out") for i in range(u.function.n_out())],
                "work": dict(sz),
                "work_bytes": _work_bytes(sz),
                "calls": sorted(extra.get("calls", {}).get(u.name, [])),
            }
        )
    return {
        "format": MANIFEST_FORMAT,
        "library": LIB_NAME,
        "header": f"{LIB_NAME}.h",
        "sources": sources,
        "include_dirs": [".", FORCE_QP_DIR, f"{FORCE_QP_DIR}/inc/public", f"{FORCE_QP_DIR}/inc/private"],
        "robot": {"name": robot.name, "urdf": Path(robot.urdf_path).name, "urdf_sha256": robot.urdf_sha256},
        "generator": {
            "casadi_version": ca.__version__,
            "options": CODEGEN_OPTIONS,
            "options_sha256": options_sha256(),
        },
        "compile": {
            "strict_flags": list(STRICT_FLAGS),
            "generated_extra_flags": list(GENERATED_EXTRA_FLAGS),
            "osqp_extra_flags": list(extra["osqp_extra_flags"]),
            "libraries": ["m"],
        },
        "conventions": {
            "casadi_real": "double",
            "casadi_int": "int",
            "storage": "dense columns; (r, c) ports column-major; 18-vectors leg-major",
            "units": "SI (m, s, rad, N)",
            "sizeof_pointer_assumed": POINTER_BYTES,
        },
        "layouts": {"sensors": SENSORS.describe(), "parameters": PARAMETERS.describe(), **extra.get("layouts", {})},
        "functions": functions,
        "internal": internal,
        "total_static_bytes": sum(f["static_bytes"] for f in functions),
        "files": {name: hashlib.sha256(data).hexdigest() for name, data in sorted(files.items())},
    }


def _calls(units: Sequence[Unit], names: set[str], files: Mapping[str, bytes]) -> dict[str, list[str]]:
    """``{unit: [other units it calls]}``, from the declarations of the generated sources."""
    out = {}
    for u in units:
        text = files[f"{u.name}.c"].decode()
        out[u.name] = sorted(n for n in names if n != u.name and re.search(rf"\bint {n}\(const casadi_real", text))
    return out


def render(robot=None, registry: Iterable[FunctionSpec] | None = None) -> dict[str, bytes]:
    """Every generated file, ``{relative path: content}``, without writing ``solvers/``."""
    from . import templates as tpl
    from .force_qp import OSQP_FLAGS

    robot = _default_robot(robot)
    gens = build_all(robot, registry, nominal=False)
    if not gens:
        raise CodegenError("the registry has no available function")
    given = {g.spec.name: g.function for g in gens if g.spec.name in SHARED.values()}
    linker = Linker(SHARED, units=given)
    try:
        units, ticks = _units(robot, gens, linker)
        files: dict[str, bytes] = {}
        with tempfile.TemporaryDirectory(prefix="hexocp-cg-") as tmp:
            for u in units:
                files.update(_generate_unit(u, Path(tmp)))
    finally:
        linker.close()
    header_sizes: dict[str, dict[str, int]] = {}
    for u in units:
        header_sizes.update(work_sizes_from_header(files[f"{u.name}.h"].decode()))
    composed = [g for g in gens if g.spec.composed is not None]
    if composed:
        from ..control.force import ForceQP
        from .force_qp import solve_work_size

        qp_sz_w = solve_work_size(ForceQP(robot.total_mass))
    for g in composed:
        c, h, sizes = tpl.composed_tick(ticks[g.spec.name], g.spec, header_sizes, qp_sz_w)
        files[f"{g.spec.name}.c"], files[f"{g.spec.name}.h"] = c.encode(), h.encode()
        header_sizes[g.spec.name] = sizes
    files.update(_force_qp_files(robot))
    files[f"{LIB_NAME}.h"] = tpl.umbrella_header(gens, units).encode()
    hand_written = [f"{g.spec.name}.c" for g in composed]
    names = {u.name for u in units} | {g.spec.name for g in composed}
    if {name for _, name in CONTROLLER_SCHEMES} | {"hexocp_initial_memory"} <= names:
        from .c_api import controller_files

        for name, text in controller_files(robot, names).items():
            files[name] = text.encode()
        hand_written.append("hexocp_controller.c")
        files["tests/fuzz_controller.c"] = tpl.fuzz_harness().encode()
    sources = _sources(files, units, hand_written)
    files["CMakeLists.txt"] = tpl.cmake_lists(gens, sources).encode()
    files["example/main.c"] = tpl.example_main(robot, gens, header_sizes).encode()
    files["tests/test_hexocp.c"] = tpl.c_tests(robot, gens, header_sizes).encode()
    files["README.md"] = tpl.readme(gens).encode()
    osqp_extra = [f for f in OSQP_FLAGS if f not in STRICT_FLAGS and f not in GENERATED_EXTRA_FLAGS]
    extra = {"calls": _calls(units, names, files), "osqp_extra_flags": osqp_extra}
    manifest = _manifest(robot, gens, units, header_sizes, files, sources, extra)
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


__all__ = [
    "FORCE_QP_DIR",
    "SOURCE_GROUPS",
    "Generated",
    "Unit",
    "build_all",
    "check",
    "generate",
    "render",
    "work_sizes_from_header",
]
