"""Every scheme's C tick bare metal on an emulated Cortex-M7, against the host, with qemu's
instruction counts per tick: the proof of the C on the target ISA.

For each scheme of :data:`SCHEMES` a closed-loop MuJoCo run with the generated C tick (through
ctypes, as every simulation runs it) records the sensors, the joint targets and the cycle starts
of every tick (:func:`record`). The sensor traces are replayed through ``hexocp_controller_init``
and ``hexocp_controller_step`` (:mod:`hexocp.embedded.cortex_m7`): built for the host, and built
with ``arm-none-eabi-gcc`` and newlib for ``qemu-system-arm -M mps2-an500`` (:func:`replay`).
:func:`summary` compares the three (the simulation's targets, the host replay's, the M7's) and
splits qemu's instruction counts into ordinary ticks and cycle starts.

The counts are guest instructions executed as qemu's TCG plugin counts them, not cycles: qemu
models no pipeline, cache, flash wait state or FPU latency, so a cycle estimate needs a CPI that
this module does not measure.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..embedded import cortex_m7
from ..embedded.build import build_dir, default_dir

#: Every scheme of ``hexocp_scheme_t``, in its order (the rows of the scheme table).
SCHEMES = cortex_m7.API_SCHEMES


@dataclass(frozen=True)
class Recording:
    """One closed-loop run of a scheme's C tick.

    Attributes:
        run: the scheme, its PARAMETERS vector and the SENSORS of every tick.
        targets: the joint targets that the simulation's C tick returned (ticks, 18) [m, m, rad].
        cycle_start: True on the ticks that started an adjustment cycle (memory ``t_r = 0``).
    """

    run: cortex_m7.Run
    targets: np.ndarray
    cycle_start: np.ndarray


def record(robot, scheme: str, seconds: float, terrain: str = "soft", seed: int = 0) -> Recording:
    """The closed loop of ``scheme`` (a row of the scheme table, ``WT_OCP`` included; Table 2
    preset, the hexocp variant, sensor noise) for ``seconds`` of simulated time, with the scheme's
    generated C tick."""
    from ..control import scheme_table
    from ..control.controller import MEMORY
    from ..sim.closed_loop import RunSpec, make_controller, parameter_vector
    from ..sim.simulator import Simulation

    info = scheme_table.row(scheme)
    spec = RunSpec(
        scheme=info.base_name,
        attitude=info.stage1,
        implementation="c",
        duration=max(seconds, 2.5),  # the spec's metrics window, unused here: any valid one
        settle_time=min(2.0, seconds / 2),
        terrain=terrain,
        seed=seed,
    )
    ctl, impl = make_controller(robot, spec)
    if impl != "c":
        raise RuntimeError(f"{scheme}: the simulation runs the {impl} tick, not the generated C")
    t_r = MEMORY.slice("t_r").start
    sim = Simulation(robot, terrain=terrain, seed=seed, noise=True, record=False)
    n = int(round(seconds / sim.dt))
    sensors, targets, starts = np.empty((n, sim.sensors().size)), np.empty((n, 18)), np.zeros(n, dtype=bool)
    y = sim.sensors()
    for k in range(n):
        sensors[k] = y
        J = np.asarray(ctl.step(y), dtype=float)
        targets[k] = J.reshape(-1)  # (6, 3), leg by leg: the order of J_target[18]
        starts[k] = ctl.memory[t_r] == 0.0
        sim.step(J)
        if sim.fell:
            raise RuntimeError(f"{scheme} fell at tick {k} on {terrain} seed {seed}")
        y = sim.sensors()
    return Recording(cortex_m7.Run(scheme, parameter_vector(spec), sensors), targets, starts)


@dataclass(frozen=True)
class Replay:
    """The replays of some recordings.

    Attributes:
        host, m7: per run, the targets (ticks, 18) and the status bits (ticks,) of the host's and
            of the Cortex-M7's replay.
        instructions: per run, qemu's count of guest instructions of each tick.
        marker_overhead: the instructions of the marker call, subtracted from each count.
        mvfr0: the M7's media and FP feature register 0 (bits 8-11 = 2: double precision).
        memory: bytes of the M7 program's ``code``, ``data`` and ``bss``.
        qemu_s: wall time of the qemu run [s].
        stdio_stack: stack of the replay's printf, fopen and fread alone [bytes].
        stack: per run, the stack used by the controller's init and steps and the replay's
            stdio calls between them [bytes]: an upper bound of the controller's.
    """

    host: list
    m7: list
    instructions: list
    marker_overhead: int
    mvfr0: int
    memory: dict
    qemu_s: float
    stdio_stack: int
    stack: tuple


def replay(recordings: Sequence[Recording], workdir, directory=None) -> Replay:
    """Replay the sensor traces of ``recordings`` on the host and in qemu (files in ``workdir``)."""
    solvers = Path(directory) if directory is not None else default_dir()
    out = build_dir(solvers) / "cortex-m7-replay"
    programs = cortex_m7.build_replay(solvers, out)
    plugin = cortex_m7.build_counter_plugin(out)
    runs, work = [r.run for r in recordings], Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    cortex_m7.write_trace(work / cortex_m7.TRACE_FILE, runs)
    cortex_m7.run_host(programs.host, work)
    host = cortex_m7.read_output(work / cortex_m7.OUTPUT_FILE, runs)
    (work / cortex_m7.OUTPUT_FILE).unlink()
    marker = cortex_m7.symbol_address(programs.m7, "hexocp_m7_mark")
    start = time.perf_counter()
    log = cortex_m7.run_qemu(programs.m7, work, plugin=plugin, marker=marker)
    wall = time.perf_counter() - start
    m7 = cortex_m7.read_output(work / cortex_m7.OUTPUT_FILE, runs)
    counts, overhead = cortex_m7.instructions_per_tick(work / cortex_m7.COUNT_FILE, runs)
    mvfr0 = int(log.split("MVFR0 ")[1].split()[0], 16)
    stdio, stack = cortex_m7.stack_use(log, runs)
    return Replay(host, m7, counts, overhead, mvfr0, cortex_m7.memory_use(programs.m7), wall, stdio, tuple(stack))


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / max(1, |b|): absolute below 1, relative above."""
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))))


def summary(recordings: Sequence[Recording], rep: Replay) -> list[dict]:
    """Per scheme: the agreement of the three targets, the status bits, and qemu's counts of the
    ordinary ticks and of the cycle starts (median and max) and of every tick (max)."""
    rows = []
    for rec, (J_h, st_h), (J_m, st_m), n, stack in zip(
        recordings, rep.host, rep.m7, rep.instructions, rep.stack, strict=True
    ):
        ordinary, starts = n[~rec.cycle_start], n[rec.cycle_start]
        rows.append(
            {
                "scheme": rec.run.scheme,
                "ticks": int(len(n)),
                "cycle_starts": int(starts.size),
                "m7_vs_host": _relative(J_m, J_h),
                "host_vs_sim": _relative(J_h, rec.targets),
                "m7_finite": bool(np.all(np.isfinite(J_m))),
                "status_equal": bool(np.array_equal(st_m, st_h)),
                "ordinary_median": int(np.median(ordinary)) if ordinary.size else None,
                "ordinary_max": int(ordinary.max()) if ordinary.size else None,
                "cycle_start_median": int(np.median(starts)) if starts.size else None,
                "cycle_start_max": int(starts.max()) if starts.size else None,
                "max": int(n.max()),
                "stack_bytes": int(stack),
            }
        )
    return rows


def format_table(rows: Sequence[dict], rep: Replay) -> str:
    """The summary as text."""
    use = rep.memory
    lines = [
        f"Cortex-M7 (qemu-system-arm -M mps2-an500, FPv5-D16, MVFR0 {rep.mvfr0:#010x}): program code "
        f"{use['code'] / 1024:.1f} KB, data {use['data'] / 1024:.1f} KB, bss {use['bss'] / 1024:.1f} KB; "
        f"qemu {rep.qemu_s:.1f} s; marker {rep.marker_overhead} instructions (subtracted); stack of the "
        f"replay's stdio alone {rep.stdio_stack:,} bytes",
        "instructions per tick as qemu counts them (executed instructions, not cycles)",
        f"{'scheme':<8}{'ticks':>7}{'starts':>7}{'M7-host':>10}{'host-sim':>10}"
        f"{'ordinary med':>14}{'ord. max':>10}{'start med':>11}{'start max':>11}{'max':>9}{'stack B':>9}",
    ]

    def num(v):
        return "-" if v is None else f"{v:,}"

    for r in rows:
        lines.append(
            f"{r['scheme']:<8}{r['ticks']:>7}{r['cycle_starts']:>7}{r['m7_vs_host']:>10.1e}{r['host_vs_sim']:>10.1e}"
            f"{num(r['ordinary_median']):>14}{num(r['ordinary_max']):>10}{num(r['cycle_start_median']):>11}"
            f"{num(r['cycle_start_max']):>11}{num(r['max']):>9}{num(r['stack_bytes']):>9}"
        )
    return "\n".join(lines)


__all__ = ["SCHEMES", "Recording", "Replay", "format_table", "record", "replay", "summary"]
