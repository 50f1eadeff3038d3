"""The controller API bare metal on an emulated Cortex-M7 (hexocp/embedded/cortex_m7.py,
hexocp/bench/cortex_m7.py).

Every scheme drives the MuJoCo simulation (``soft``, test seed 0, sensor noise) with its generated
C tick (through ctypes) for :data:`DURATION` seconds; the sensors, targets and cycle starts of
every tick are recorded. The replay program (``c_templates/cortex_m7/replay.c``) runs each sensor
trace through ``hexocp_controller_init`` and ``hexocp_controller_step``, built for the host and
built with arm-none-eabi-gcc and newlib for ``qemu-system-arm -M mps2-an500`` (semihosting). The
M7's targets must equal the host replay's to :data:`TOL`, the host replay's the simulation's own
targets to :data:`TOL` (the replay is faithful), and the status bits must be equal. qemu counts
the instructions of each tick (a TCG plugin): counts, not cycles. Slow; a missing tool skips
locally and fails in CI (``$CI`` set).
"""

import os
import shutil

import numpy as np
import pytest
from generated_c import need_tool

from hexocp.embedded import cortex_m7, targets

#: Simulated time of each trace [s]: the first cycle start and two more (T_r = 1.1 s, table2).
DURATION = float(os.environ.get("HEXOCP_M7_SECONDS", "2.5"))
#: Agreement of the targets (absolute below 1, relative above).
TOL = 1e-9


@pytest.mark.slow
def test_the_m7_replay_equals_the_host_and_the_simulation_and_counts_its_instructions(robot, tmp_path):
    for tool in (targets.ARM_CC, "arm-none-eabi-nm", "arm-none-eabi-size", cortex_m7.QEMU):
        need_tool(tool, shutil.which(tool))
    try:
        from hexocp.bench import cortex_m7 as bench
    except ImportError as exc:  # the sim extra (MuJoCo)
        need_tool(f"mujoco ({exc})", None)
    recordings = [bench.record(robot, scheme, DURATION) for scheme in bench.SCHEMES]
    rep = bench.replay(recordings, tmp_path)
    rows = bench.summary(recordings, rep)
    print("\n" + bench.format_table(rows, rep))

    assert (rep.mvfr0 >> 8) & 0xF == 2, f"MVFR0 {rep.mvfr0:#x}: qemu's M7 has no double-precision FPU"
    assert [r["scheme"] for r in rows] == list(cortex_m7.API_SCHEMES)
    for r, rec, n in zip(rows, recordings, rep.instructions, strict=True):
        name = r["scheme"]
        assert r["m7_finite"], name
        assert r["m7_vs_host"] <= TOL, f"{name}: the M7 targets differ from the host's by {r['m7_vs_host']:.3g}"
        assert r["host_vs_sim"] <= TOL, f"{name}: the host replay differs from the simulation by {r['host_vs_sim']:.3g}"
        assert r["status_equal"], f"{name}: the status bits of the M7 and the host differ"
        # T_r = 1.1 s: cycle starts at 0, 1.1 and 2.2 s of the 2.5 s (the first tick is one)
        assert rec.cycle_start[0] and r["cycle_starts"] >= int(DURATION / 1.1), (name, r["cycle_starts"])
        assert np.all(n > 0), name
        # the painted stack: deeper than the replay's stdio alone, and not all of the painted 64 KB
        assert rep.stdio_stack < r["stack_bytes"] < 65536, (name, rep.stdio_stack, r["stack_bytes"])
