"""Instructions retired per tick of every scheme (valgrind's callgrind, ``Ir``): reported, recorded
and checked (issue 24, "Lean ticks"; docs/performance.md, "Instructions per tick of every
scheme").

Three figures per scheme (the rows of :data:`hexocp.control.scheme_table.TABLE`), measured side by
side in one run:

* ``ordinary``: the tick ``hexocp_<scheme>_step`` on its ``default`` input set (tick 500 of the
  walking trace of :mod:`hexocp.embedded.registry`), per call (the harness of
  :func:`hexocp.bench.functions.count_instructions`);
* ``cycle_start``: the same tick on its ``cycle_start`` set (the first tick, which starts an
  adjustment cycle: the domain, and for WT_OCP the attitude OCP);
* ``worst``: the most instructions of one tick of a closed-loop trace: the C tick in the MuJoCo
  simulation (:func:`record_trace`, soft ground, sensor noise), its sensors replayed through
  ``hexocp_controller_init`` / ``hexocp_controller_step`` (:data:`REPLAY_C`) under callgrind, each
  of the :func:`candidates` counted alone (collection inside ``hexocp_controller_step`` only):
  the first tick, the cycle starts, the changes of status and the slowest ticks of native replays.
  A tick outside them is run, not counted: the figure is the worst tick found
  (``count_trace(..., every_tick=True)`` counts them all, slowly).

The counts depend on the compiler, its flags and the C library (its ``libm``); each record names them
(:func:`toolchain`). :func:`check` compares fresh counts with the record of ``solvers/``
(:data:`RECORD_FILE`), within :data:`TOLERANCE`.
"""

from __future__ import annotations

import json
import os
import platform
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..control import scheme_table
from ..embedded.cortex_m7 import API_SCHEMES
from ..exceptions import CodegenError
from .callgrind import dump_total

#: The figures of a scheme, in table order.
FIGURES = ("ordinary", "cycle_start", "worst")
#: The issue's goals [instructions per tick] (issue 24); None: no goal (WT_OCP's cycle start is aside).
GOALS = {
    "ordinary": {"WO": 8000, "WT": 8000, "WF": 60000, "WFV": 60000, "WFT": 60000},
    "cycle_start": {"WO": 60000, "WF": 60000, "WV": 60000, "WT": 60000, "WFV": 60000, "WFT": 60000},
    "worst": {s.name: 150000 for s in scheme_table.TABLE},
}
#: Figures reported but aside in the goals.
ASIDE = {("WT_OCP", "cycle_start"): "aside"}
#: A recorded count may grow by this fraction before :func:`check` fails.
TOLERANCE = 0.10
#: The record, beside ``solvers/manifest.json`` (which names it).
RECORD_FILE = "instructions.json"
#: Format of the record.
RECORD_FORMAT = 1
#: The closed-loop traces: the bench's and the check's (at least two cycle starts) [s].
BENCH_SECONDS = 60.0
CHECK_SECONDS = 3.0
#: The trace's ground and seed.
TERRAIN, SEED = "soft", 0
#: Optimisation of the library and the replay (as in ``hexocp bench``).
OPT = "-O2"


@dataclass(frozen=True)
class TraceCount:
    """The instructions of the counted ticks of a replayed trace."""

    ticks: int  # ticks of the trace
    counted: dict  # {tick: instructions} of the ticks counted alone
    status: np.ndarray  # (n,) the status bits of each tick
    start: np.ndarray  # (n,) True at a cycle start

    @property
    def worst(self) -> int:
        return max(self.counted.values())

    @property
    def worst_tick(self) -> int:
        return max(self.counted, key=self.counted.get)


def toolchain() -> dict:
    """What the counts depend on: the compiler (its ``--version``), the flags and the machine."""
    from ..embedded.build import compiler_identity, require_compiler
    from ..embedded.options import STRICT_FLAGS

    cc = require_compiler()
    return {
        "compiler": compiler_identity(tuple(cc)),
        "flags": [OPT, *STRICT_FLAGS],
        "libc": " ".join(platform.libc_ver()).strip() or "unknown",
        "machine": platform.machine(),
    }


def record_trace(scheme: str, seconds: float, robot=None, seed: int = SEED, terrain: str = TERRAIN):
    """A closed-loop run of the C tick of ``scheme`` (a row of the scheme table, ``WT_OCP`` included)
    in the MuJoCo simulation (:func:`hexocp.bench.cortex_m7.record`): ``(parameters (54,), sensors
    (n, 45))``, the sensors of every tick."""
    from ..model.robot import load_robot
    from .cortex_m7 import record

    try:
        rec = record(robot or load_robot(), scheme, seconds, terrain, seed)
    except RuntimeError as exc:
        raise CodegenError(f"the closed-loop trace: {exc}") from exc
    return rec.run.parameters, rec.run.sensors


#: The replay program (compiled with the strict flags against the library; the valgrind client
#: requests do nothing outside valgrind).
REPLAY_C = """/* Replays a recorded sensor trace through the typed controller API (hexocp/bench/ticks.py,
 * REPLAY_C; written and compiled by `hexocp bench`, not committed).
 *
 *   replay SCHEME TRACE OUT [CANDIDATES]
 *
 * SCHEME: the value of hexocp_scheme_t. TRACE: raw doubles, the HEXOCP_N_PARAMETERS parameters,
 * then HEXOCP_N_SENSORS sensors (the layout's order) per tick; the controller starts from the
 * first tick's sensors. OUT: one line per tick, "k status start ns": the status bits, 1 at a cycle
 * start (the memory's t_r is 0 after the tick), the tick's wall time [ns].
 *
 * CANDIDATES (one byte per tick, 1 = count it): run under callgrind with --instr-atstart=no
 * --collect-atstart=no --toggle-collect=hexocp_controller_step, each candidate tick is counted
 * alone and dumped as "tick_<k>" (the instructions of that tick only). The instrumentation is on
 * from the first of consecutive candidates to the last; the other ticks run uninstrumented.
 * Outside valgrind the client requests do nothing. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hexocp_controller.h"
#include <valgrind/callgrind.h>

static hexocp_controller_t replay_ctl;

static double replay_now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return 1e9 * (double) ts.tv_sec + (double) ts.tv_nsec;
}

int main(int argc, char **argv) {
  static double par_v[HEXOCP_N_PARAMETERS], sens_v[HEXOCP_N_SENSORS];
  double J[HEXOCP_N_JOINTS], t0, t1;
  char tag[32];
  hexocp_parameters_t par;
  hexocp_sensors_t sensors;
  FILE *in, *out, *cand = NULL;
  long k;
  int scheme, st, c, next, on = 0;
  if (argc < 4) {
    fprintf(stderr, "usage: %s SCHEME TRACE OUT [CANDIDATES]\\n", argv[0]);
    return 2;
  }
  scheme = atoi(argv[1]);
  in = fopen(argv[2], "rb");
  out = fopen(argv[3], "w");
  if (argc > 4) cand = fopen(argv[4], "rb");
  if (!in || !out || (argc > 4 && !cand) ||
      fread(par_v, sizeof(double), HEXOCP_N_PARAMETERS, in) != HEXOCP_N_PARAMETERS) {
    fprintf(stderr, "cannot read the trace or the candidates, or write the output\\n");
    return 2;
  }
  hexocp_parameters_unpack(par_v, &par);
  next = cand ? fgetc(cand) : 0;
  for (k = 0; fread(sens_v, sizeof(double), HEXOCP_N_SENSORS, in) == HEXOCP_N_SENSORS; ++k) {
    hexocp_sensors_unpack(sens_v, &sensors);
    if (k == 0 && hexocp_controller_init(&replay_ctl, (hexocp_scheme_t) scheme, &par, &sensors) != 0) {
      fprintf(stderr, "hexocp_controller_init failed for scheme %d\\n", scheme);
      return 1;
    }
    c = next == 1;
    next = cand ? fgetc(cand) : 0;
    if (c && !on) {
      CALLGRIND_START_INSTRUMENTATION;
      on = 1;
    }
    if (c) CALLGRIND_ZERO_STATS;
    t0 = replay_now_ns();
    st = hexocp_controller_step(&replay_ctl, &sensors, J);
    t1 = replay_now_ns();
    if (c) {
      sprintf(tag, "tick_%ld", k);
      CALLGRIND_DUMP_STATS_AT(tag);
    }
    if (on && next != 1) {
      CALLGRIND_STOP_INSTRUMENTATION;
      on = 0;
    }
    if (st & HEXOCP_STATUS_BAD_CALL) {
      fprintf(stderr, "tick %ld: hexocp_controller_step returned BAD_CALL\\n", k);
      return 1;
    }
    fprintf(out, "%ld %d %d %.0f\\n", k, st, replay_ctl.memory[HEXOCP_MEMORY_t_r] == 0.0, t1 - t0);
  }
  fclose(in);
  fclose(out);
  if (cand) fclose(cand);
  return k > 0 ? 0 : 1;
}
"""


def _replay_exe(directory: Path, cache: Path | None, build: Path) -> Path:
    from ..embedded.build import build_static, include_dirs, require_compiler, run_compiler
    from ..embedded.options import STRICT_FLAGS

    src = build / "replay.c"
    src.write_text(REPLAY_C)
    exe = build / "replay"
    lib = build_static(directory, OPT, cache)
    incs = [f"-I{d}" for d in include_dirs(directory)]
    run_compiler([*require_compiler(), *STRICT_FLAGS, OPT, *incs, str(src), str(lib), "-o", str(exe), "-lm"])
    return exe


#: Native replays whose per-tick minimum time ranks the ticks (:func:`candidates`).
TIMING_RUNS = 3
#: The slowest ticks counted: this fraction of the trace, and at least TIMED_MIN.
TIMED_FRACTION, TIMED_MIN = 0.001, 50


def candidates(status: np.ndarray, start: np.ndarray, ns: np.ndarray) -> np.ndarray:
    """The ticks counted alone: the first, every cycle start, the first tick of each status value and
    of each change of status (``(last, this)`` pair), and the slowest :data:`TIMED_FRACTION` (at
    least :data:`TIMED_MIN`) of the native replays (``ns``: each tick's minimum time over
    :data:`TIMING_RUNS` runs)."""
    n = len(status)
    mask = start.copy()
    mask[0] = True
    seen = set()
    for k in range(n):
        key = (int(status[k - 1]) if k else None, int(status[k]))
        if key[0] != key[1] and key not in seen:
            seen.add(key)
            mask[k] = True
    k = min(n, max(TIMED_MIN, int(TIMED_FRACTION * n)))
    mask[np.argsort(ns, kind="stable")[n - k :]] = True
    return mask


_TRIGGER = re.compile(r"^desc: Trigger: Client Request: tick_(\d+)", flags=re.M)


def _run(cmd, what):
    proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "LD_BIND_NOW": "1"})
    if proc.returncode != 0:
        raise CodegenError(f"{what} failed ({proc.returncode}): {proc.stderr[-2000:]}")


def count_trace(directory: Path, cache: Path | None, scheme: str, params, sensors, every_tick: bool = False):
    """Replay ``sensors`` through the C controller API of ``directory``: a :class:`TraceCount`.

    :data:`TIMING_RUNS` native replays give each tick's status, cycle start and time; the
    :func:`candidates` (every tick with ``every_tick``) are then counted under callgrind, each
    alone (instrumented for that tick, collection inside ``hexocp_controller_step`` only). The
    lazy binding of the C library is done at load (``LD_BIND_NOW``), not in the first tick.
    """
    if shutil.which("valgrind") is None:
        raise CodegenError("valgrind not found: apt-get install valgrind (for the instruction counts)")
    value = API_SCHEMES.index(scheme)  # its hexocp_scheme_t
    n = len(sensors)
    with tempfile.TemporaryDirectory(prefix="hexocp-replay-") as tmp:
        tmp = Path(tmp)
        exe = _replay_exe(directory, cache, tmp)
        trace, out, mask_file = tmp / "trace.bin", tmp / "ticks.txt", tmp / "candidates.bin"
        np.concatenate([np.asarray(params, float).ravel(), np.asarray(sensors, float).ravel()]).tofile(trace)
        ns = np.full(n, np.inf)
        for _ in range(TIMING_RUNS):
            _run([str(exe), str(value), str(trace), str(out)], f"{scheme}: the native replay")
            rows = np.loadtxt(out, ndmin=2)
            if len(rows) != n:
                raise CodegenError(f"{scheme}: {len(rows)} of {n} ticks replayed")
            ns = np.minimum(ns, rows[:, 3])
        status, start = rows[:, 1].astype(np.int64), rows[:, 2] > 0
        mask = np.ones(n, bool) if every_tick else candidates(status, start, ns)
        mask.astype(np.uint8).tofile(mask_file)
        dumps = tmp / "dumps"
        dumps.mkdir()
        cmd = [
            "valgrind",
            "--tool=callgrind",
            "--instr-atstart=no",
            "--collect-atstart=no",
            "--toggle-collect=hexocp_controller_step",
            "--dump-instr=no",
            "--dump-line=no",
            f"--callgrind-out-file={dumps / 'cg.out'}",
        ]
        _run(
            [*cmd, str(exe), str(value), str(trace), str(out), str(mask_file)], f"{scheme}: the replay under callgrind"
        )
        replayed = np.loadtxt(out, ndmin=2)
        if len(replayed) != n or not np.array_equal(replayed[:, 1].astype(np.int64), status):
            raise CodegenError(f"{scheme}: the replay under callgrind differs from the native one")
        counted = {}
        for dump in dumps.iterdir():
            text = dump.read_text(errors="replace")
            tick, total = _TRIGGER.search(text), dump_total(text)
            if tick and total is not None:
                counted[int(tick.group(1))] = total
    missing = sorted(set(np.flatnonzero(mask).tolist()) - set(counted))
    if missing:
        raise CodegenError(f"{scheme}: callgrind reported no count for ticks {missing[:10]}")
    return TraceCount(n, counted, status, start)


def _step_specs(robot):
    """The registry entries of the schemes' ticks, ``{scheme: spec}`` (table order)."""
    from ..embedded.registry import available_specs

    by_name = {s.name: s for s in available_specs()}
    missing = [s.tick for s in scheme_table.TABLE if s.tick not in by_name]
    if missing:
        raise CodegenError(f"ticks {missing} are not available (their requirements are missing)")
    return {s.name: by_name[s.tick] for s in scheme_table.TABLE}


def count_step_cases(directory: Path, cache: Path | None, robot) -> dict[str, dict[str, float]]:
    """``{scheme: {"ordinary": ..., "cycle_start": ...}}``: the ticks on their two input sets, per
    call (:func:`hexocp.bench.functions.count_instructions`, against the C of ``directory``)."""
    from ..embedded.codegen import build_all
    from .functions import case_name, count_instructions

    specs = _step_specs(robot)
    gens = build_all(robot, list(specs.values()))
    cases = [(case_name(g.spec.name, s), g, inputs) for g in gens for s, inputs in g.nominal.items()]
    counts = count_instructions(directory, cache, gens, cases)
    return {
        scheme: {"ordinary": counts[spec.name], "cycle_start": counts[case_name(spec.name, "cycle_start")]}
        for scheme, spec in specs.items()
    }


def measure(
    seconds: float = BENCH_SECONDS, robot=None, directory=None, schemes=None, progress=None, trace: bool = True
) -> dict:
    """Every scheme's three figures (module docstring), side by side in one run; with
    ``trace=False`` the ordinary and cycle-start counts only (no closed-loop trace: a minute, not ten).

    Returns:
        ``{"toolchain": ..., "trace": ..., "schemes": {scheme: {"ordinary", "cycle_start", "worst",
        "worst_tick", "ticks", "counted", "cycle_starts"}}}``.
    """
    from ..embedded.build import default_dir
    from ..model.robot import load_robot
    from .functions import _shared_cache

    robot = robot or load_robot()
    directory = Path(directory) if directory is not None else default_dir()
    cache = _shared_cache() if directory == default_dir() else None
    names = list(schemes) if schemes else [s.name for s in scheme_table.TABLE]
    say = progress or (lambda _msg: None)
    say("counting the ticks on their ordinary and cycle-start inputs")
    cases = count_step_cases(directory, cache, robot)
    out = {}
    for scheme in names:
        if not trace:
            out[scheme] = {fig: round(cases[scheme][fig]) for fig in ("ordinary", "cycle_start")}
            continue
        say(f"{scheme}: {seconds:g} s closed-loop trace, replayed under callgrind")
        params, sensors = record_trace(scheme, seconds, robot)
        trace = count_trace(directory, cache, scheme, params, sensors)
        out[scheme] = {
            "ordinary": round(cases[scheme]["ordinary"]),
            "cycle_start": round(cases[scheme]["cycle_start"]),
            "worst": trace.worst,
            "worst_tick": trace.worst_tick,
            "ticks": trace.ticks,
            "counted": len(trace.counted),
            "cycle_starts": int(trace.start.sum()),
        }
    return {
        "toolchain": {**toolchain(), "valgrind": _valgrind_version()},
        "trace": {"seconds": seconds, "terrain": TERRAIN, "seed": SEED, "noise": True, "preset": "table2"},
        "schemes": out,
    }


def _valgrind_version() -> str:
    try:
        return subprocess.run(["valgrind", "--version"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "unknown"


def sources_digest(directory=None) -> str:
    """SHA-256 of the ``files`` of ``directory``'s manifest: the C a record was measured on."""
    import hashlib

    from ..embedded.build import default_dir, read_manifest

    files = read_manifest(directory if directory is not None else default_dir())["files"]
    return hashlib.sha256(json.dumps(files, sort_keys=True).encode()).hexdigest()


def record_path(directory=None) -> Path:
    from ..embedded.build import default_dir

    return (Path(directory) if directory is not None else default_dir()) / RECORD_FILE


def record(measured: dict, directory=None) -> Path:
    """Write ``measured`` (of :func:`measure` on the check's trace) as the record of ``directory``."""
    data = {
        "format": RECORD_FORMAT,
        "command": "hexocp bench --record-instructions",
        "tolerance": TOLERANCE,
        "sources_sha256": sources_digest(directory),
        **{k: measured[k] for k in ("toolchain", "trace")},
        "schemes": {
            s: {k: v for k, v in r.items() if k in (*FIGURES, "worst_tick")} for s, r in measured["schemes"].items()
        },
    }
    path = record_path(directory)
    path.write_text(dump_json(data))
    return path


def load_record(directory=None) -> dict:
    path = record_path(directory)
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise CodegenError(f"no instruction record at {path}: run `hexocp bench --record-instructions`") from exc


def compare(recorded: dict, measured: dict, tolerance: float = TOLERANCE, digest: str | None = None) -> list[str]:
    """The failures of ``measured`` against ``recorded``: a scheme the record lacks, a figure more
    than ``tolerance`` above its record; empty when every count is within. Each failure names the
    scheme, the figure, both counts and the growth, and a toolchain or source difference."""
    problems = []
    for scheme, fresh in measured["schemes"].items():
        old = recorded.get("schemes", {}).get(scheme)
        if old is None:
            problems.append(f"{scheme}: no recorded count (record it: hexocp bench --record-instructions)")
            continue
        for fig in (f for f in FIGURES if f in fresh):
            if fig not in old:
                problems.append(f"{scheme} {fig}: no recorded count")
            elif fresh[fig] > old[fig] * (1 + tolerance):
                growth = fresh[fig] / old[fig] - 1
                problems.append(
                    f"{scheme} {fig}: {fresh[fig]:,} instructions, {growth:+.1%} over the recorded {old[fig]:,} "
                    f"(tolerance {tolerance:.0%})"
                )
    if problems:
        ours, theirs = measured.get("toolchain", {}), recorded.get("toolchain", {})
        for key in ("compiler", "flags", "libc", "valgrind"):
            if ours.get(key) != theirs.get(key):
                problems.append(
                    f"note: {key} differs: recorded with {theirs.get(key)!r}, measured with {ours.get(key)!r}"
                )
        if digest is not None and recorded.get("sources_sha256") != digest:
            problems.append("note: the record was measured on other sources than solvers/ holds now")
    return problems


def check(directory=None, robot=None, progress=None, trace: bool = True) -> tuple[list[str], dict]:
    """Measure every scheme on the record's trace and :func:`compare`: ``(failures, measured)``;
    with ``trace=False`` the ordinary and cycle-start ticks only."""
    recorded = load_record(directory)
    seconds = float(recorded.get("trace", {}).get("seconds", CHECK_SECONDS))
    measured = measure(seconds, robot, directory, progress=progress, trace=trace)
    missing = [s.name for s in scheme_table.TABLE if s.name not in recorded.get("schemes", {})]
    problems = compare(recorded, measured, digest=sources_digest(directory))
    return problems + [f"{s}: not in the record" for s in missing if s not in measured["schemes"]], measured


def format_table(measured: dict) -> str:
    """One row per scheme: the three figures, each with its goal and the ratio to it."""
    tc, tr = measured["toolchain"], measured["trace"]
    from .functions import machine

    info = machine()
    lines = [
        f"instructions retired per tick (callgrind Ir), {tc['compiler']}, {' '.join(tc['flags'][:1])}, "
        f"{tc.get('valgrind', '')}; {info['cpu']} ({info['cores']} cores)",
        f"ordinary: tick 500 of the walking trace; cycle start: its first tick; worst: the most of the counted "
        f"ticks of a {tr['seconds']:g} s closed-loop trace ({tr['terrain']}, seed {tr['seed']}, noise)",
    ]
    head = f"{'scheme':<8}" + "".join(f"{f.replace('_', ' '):>12}{'goal':>9}{'/goal':>7}" for f in FIGURES)
    head += f"{'counted':>9}{'starts':>8}"
    lines += [head, "-" * len(head)]
    for scheme, r in measured["schemes"].items():
        row = f"{scheme:<8}"
        for f in FIGURES:
            goal = GOALS[f].get(scheme)
            ratio = f"{r[f] / goal:7.2f}" if goal else f"{ASIDE.get((scheme, f), '-'):>7}"
            row += f"{r[f]:>12,}" + (f"{goal:>9,}" if goal else f"{'-':>9}") + ratio
        lines.append(row + f"{r['counted']:>9}{r['cycle_starts']:>8}")
    lines.append(
        "counted: the ticks of the trace counted alone (the first, the cycle starts, the status changes, "
        "the slowest natively); goal: issue 24 (-: none; aside: the attitude OCP)"
    )
    return "\n".join(lines)


def dump_json(obj) -> str:
    return json.dumps(obj, indent=2, sort_keys=True) + "\n"
