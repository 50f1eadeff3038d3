"""``hexocp bench``: median time per call of every generated function, side by side.

For each available registry entry and each of its named input sets (``nominal``), in one run:

* ``<case>.c``: the generated C called in a C loop (a hand-written harness compiled with -O2
  that times batches of calls with ``clock_gettime``);
* ``<case>.ctypes``: the same C called from Python through :func:`hexocp.embedded.load`
  (the per-tick path of a simulation);
* ``<case>.casadi``: the CasADi Function called from Python;
* ``<case>.python``: the numeric Python API, where the entry has one.

``<case>`` is the function name, with ``_<set>`` appended for a set other than ``default``
(e.g. ``hexocp_wt_step_cycle_start``). Every figure is the median over ``repeat`` batches of
the mean time per call in a batch [ns]. Timings are reported, never asserted.
"""

from __future__ import annotations

import platform
import statistics
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterable
from pathlib import Path

import casadi as ca

from ..embedded.build import build_static, default_dir, include_dirs, require_compiler, run_compiler
from ..embedded.codegen import build_all, generate
from ..embedded.loader import load
from ..embedded.options import STRICT_FLAGS
from ..embedded.spec import DEFAULT_SET, FunctionSpec, total_instructions
from ..exceptions import CodegenError
from .callgrind import dump_total

#: Implementations, in table order.
IMPLEMENTATIONS = ("c", "ctypes", "casadi", "python")
#: Target duration of one batch [ns] (C harness and Python loops).
BATCH_NS = 2e5


def cpu_model() -> str:
    """CPU model name from /proc/cpuinfo (or :func:`platform.processor`)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def machine() -> dict:
    """The machine the figures were measured on."""
    import os

    return {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "system": platform.system(),
        "python": platform.python_version(),
    }


def case_name(function: str, input_set: str) -> str:
    return function if input_set == DEFAULT_SET else f"{function}_{input_set}"


def time_python(fn: Callable[[], object], repeat: int, batch_ns: float = BATCH_NS) -> tuple[float, int]:
    """Median over ``repeat`` batches of the time per call of ``fn()`` [ns], and calls per batch."""
    n = 1
    while True:  # calls per batch: the first power of two that lasts batch_ns
        t0 = time.perf_counter_ns()
        for _ in range(n):
            fn()
        if time.perf_counter_ns() - t0 >= batch_ns or n >= 1 << 20:
            break
        n *= 2
    per_call = []
    for _ in range(repeat):
        t0 = time.perf_counter_ns()
        for _ in range(n):
            fn()
        per_call.append((time.perf_counter_ns() - t0) / n)
    return statistics.median(per_call), n


def _harness(directory: Path, cache: Path | None, gens, cases, *, callgrind: bool = False) -> Path:
    """Compile the benchmark harness against the library archive (with callgrind's client requests)."""
    import shutil

    from ..embedded.templates import bench_harness

    cc = require_compiler()
    build = directory / "build"
    build.mkdir(exist_ok=True)
    src = build / "bench.c"
    src.write_text(bench_harness(gens, cases))
    lib, exe = build_static(directory, "-O2", cache), build / ("bench-callgrind" if callgrind else "bench")
    extra = []
    if callgrind:
        if shutil.which("valgrind") is None:
            raise CodegenError("valgrind not found: apt-get install valgrind (for the instruction counts)")
        extra = ["-DHEXOCP_CALLGRIND", "-g"]
    incs = [f"-I{d}" for d in include_dirs(directory)]
    run_compiler([*cc, *STRICT_FLAGS, "-O2", *extra, *incs, str(src), str(lib), "-o", str(exe), "-lm"])
    return exe


def _time_c(
    directory: Path, cache: Path | None, gens, cases, repeat: int, batch_ns: float
) -> dict[str, tuple[float, int]]:
    exe = _harness(directory, cache, gens, cases)
    proc = subprocess.run([str(exe), str(repeat), repr(float(batch_ns))], capture_output=True, text=True)
    if proc.returncode != 0:
        raise CodegenError(f"bench harness failed ({proc.returncode}): {proc.stderr}")
    batches: dict[str, list[float]] = {}
    calls: dict[str, int] = {}
    for line in proc.stdout.splitlines():
        tag, case, n, ns = line.split()
        if tag == "BATCH":
            batches.setdefault(case, []).append(float(ns))
            calls[case] = int(n)
    return {case: (statistics.median(v), calls[case]) for case, v in batches.items()}


#: Calls of each case counted by callgrind.
COUNT_CALLS = 10


def count_instructions(directory: Path, cache: Path | None, gens, cases, calls: int = COUNT_CALLS) -> dict[str, float]:
    """Instructions retired per call of each case (valgrind's callgrind, ``Ir``): deterministic,
    unlike the times on a shared machine. ``{case: instructions per call}``."""
    import re

    exe = _harness(directory, cache, gens, cases, callgrind=True)
    with tempfile.TemporaryDirectory(prefix="hexocp-callgrind-") as tmp:
        out = Path(tmp) / "callgrind.out"
        cmd = ["valgrind", "--tool=callgrind", "--collect-atstart=no", f"--callgrind-out-file={out}"]
        proc = subprocess.run([*cmd, str(exe), "callgrind", str(calls)], capture_output=True, text=True)
        if proc.returncode != 0:
            raise CodegenError(f"callgrind failed ({proc.returncode}): {proc.stderr[-2000:]}")
        counts = {}
        for dump in sorted(Path(tmp).glob("callgrind.out*")):
            text = dump.read_text(errors="replace")
            trigger = re.search(r"^desc: Trigger: Client Request: (\S+)", text, flags=re.M)
            total = dump_total(text)
            if trigger and total is not None:
                counts[trigger.group(1)] = total / calls
    missing = sorted({c for c, _, _ in cases} - set(counts))
    if missing:
        raise CodegenError(f"callgrind reported no count for {missing}")
    return counts


def run(
    repeat: int = 20,
    robot=None,
    registry: Iterable[FunctionSpec] | None = None,
    batch_ns: float = BATCH_NS,
    work_dir=None,
    instructions: bool = True,
) -> dict[str, dict]:
    """Benchmark every available function; ``{"<case>.<impl>": {"median_ns": ..., ...}}``.

    Args:
        repeat: batches per case (the median is taken over them).
        robot: the robot (default :func:`hexocp.load_robot`).
        registry: the entries (default :data:`hexocp.embedded.REGISTRY`).
        batch_ns: target duration of one batch [ns].
        work_dir: where to generate and compile (default ``solvers/build/bench/``, git-ignored,
            so that the compiled object is reused while the sources do not change; a
            temporary directory if that is not writable).

    Raises:
        CodegenError: no C compiler, or a compilation failure.
    """
    if repeat < 1:
        raise CodegenError(f"{repeat=} must be >= 1")
    if robot is None:
        from ..model.robot import load_robot

        robot = load_robot()
    with tempfile.TemporaryDirectory(prefix="hexocp-bench-") as tmp:
        directory = Path(work_dir) if work_dir is not None else _default_work_dir(Path(tmp))
        generate(directory, robot, registry)
        gens = build_all(robot, registry)
        cases = [(case_name(g.spec.name, s), g, inputs) for g in gens for s, inputs in g.nominal.items()]
        # the compiled library is cached by source hash, shared with hexocp.embedded.load()
        cache = None if work_dir is not None else _shared_cache()
        c_times = _time_c(directory, cache, gens, cases, repeat, batch_ns)
        c_counts = count_instructions(directory, cache, gens, cases) if instructions else {}
        lib = load(directory, cache_dir=cache)
        info = machine()
        results: dict[str, dict] = {}
        for case, g, inputs in cases:
            numpy_inputs = [_as_numpy(x) for x in inputs]
            casadi_fn = isinstance(g.function, ca.Function)  # else a tick composed in C: its Python reference
            n_total = total_instructions(g.function) if casadi_fn else None
            callables = {
                "ctypes": lib.functions[g.spec.name],
                "casadi": g.function if casadi_fn else _listed(g.function),
                "python": g.spec.python(robot) if g.spec.python is not None else None,
            }
            for impl in IMPLEMENTATIONS:
                if impl == "c":
                    median_ns, calls = c_times[case]
                elif callables[impl] is None:
                    continue
                else:
                    median_ns, calls = time_python(_bind(callables[impl], numpy_inputs), repeat, batch_ns)
                results[f"{case}.{impl}"] = {
                    "median_ns": float(median_ns),
                    "instructions_per_call": c_counts.get(case) if impl == "c" else None,
                    "function": g.spec.name,
                    "input_set": case[len(g.spec.name) + 1 :] or DEFAULT_SET,
                    "implementation": impl,
                    "n_instructions": int(g.function.n_instructions()) if casadi_fn else None,
                    "n_instructions_total": n_total,
                    "batches": repeat,
                    "calls_per_batch": calls,
                    "cpu": info["cpu"],
                }
    return results


def _bind(fn, inputs):
    return lambda: fn(*inputs)


def _listed(reference):
    """A composed tick's Python reference (which takes one list) called with the inputs one by one."""
    return lambda *inputs: reference(list(inputs))


def _shared_cache() -> Path | None:
    from ..embedded.build import build_dir

    try:
        return build_dir(default_dir())
    except OSError:
        return None


def _default_work_dir(fallback: Path) -> Path:
    import os

    build = default_dir() / "build"
    try:
        build.mkdir(parents=True, exist_ok=True)
        if os.access(build, os.W_OK):
            return build / "bench"
    except OSError:
        pass
    return fallback


def _as_numpy(x):
    import numpy as np

    return float(x) if np.ndim(x) == 0 else np.asarray(x, dtype=float)


def format_table(results: dict[str, dict]) -> str:
    """Plain-text table: one row per case, medians [ns] side by side, casadi/c, and the instructions
    retired per call of the C (callgrind)."""
    rows: dict[str, dict] = {}
    for key, r in results.items():
        case, impl = key.rsplit(".", 1)
        row = rows.setdefault(case, {"n_instructions": r["n_instructions_total"], "ir": None})
        row[impl] = r["median_ns"]
        if impl == "c":
            row["ir"] = r.get("instructions_per_call")
    info = machine()
    head = f"{'case':<34} {'n_instr':>8} " + " ".join(f"{i + ' [ns]':>12}" for i in IMPLEMENTATIONS)
    head += f" {'casadi/c':>9} {'ctypes/c':>9} {'c [Ir/call]':>12}"
    lines = [
        f"machine: {info['cpu']} ({info['cores']} cores), Python {info['python']}",
        "median time per call over batches; c: C loop (-O2), ctypes: C from Python, casadi: CasADi Function "
        "(for WF, WFV, WFT: its halves around Python OSQP), python: numeric API; n_instr: CasADi instructions "
        f"including called Functions; Ir/call: instructions retired per call of the C (callgrind, {COUNT_CALLS} calls)",
        head,
        "-" * len(head),
    ]

    def fmt(v):
        return f"{v:12.0f}" if v is not None else f"{'-':>12}"

    def ratio(r, k):
        c = r.get("c")
        return f"{r[k] / c:9.1f}" if c and r.get(k) else f"{'-':>9}"

    for case, r in rows.items():
        n = r["n_instructions"] if r["n_instructions"] is not None else "-"
        lines.append(
            f"{case:<34} {n:>8} "
            + " ".join(fmt(r.get(i)) for i in IMPLEMENTATIONS)
            + f" {ratio(r, 'casadi')} {ratio(r, 'ctypes')} {fmt(r.get('ir'))}"
        )
    return "\n".join(lines)


__all__ = [
    "COUNT_CALLS",
    "IMPLEMENTATIONS",
    "case_name",
    "count_instructions",
    "cpu_model",
    "format_table",
    "machine",
    "run",
    "time_python",
]
