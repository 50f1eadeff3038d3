"""Every scheme's C tick on an emulated Cortex-M7: qemu's instruction counts per tick, and the
agreement of the M7's targets with the host's and with the simulation's.

Each scheme walks the MuJoCo simulation (Table 2 preset, the hexocp variant, sensor noise) with its
generated C tick; the recorded sensors are replayed bare metal in ``qemu-system-arm -M mps2-an500``
and on the host (:mod:`hexocp.bench.cortex_m7`). The counts are executed instructions, not cycles.

    .venv/bin/python benchmarks/bench_cortex_m7.py [--seconds 10] [--terrain soft] [--seed 0] [--json]
"""

from __future__ import annotations

import argparse
import json
import tempfile

from hexocp import load_robot
from hexocp.bench import cortex_m7 as bench


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated time per scheme [s] (default: 10)")
    parser.add_argument("--terrain", default="soft", help="default: soft")
    parser.add_argument("--seed", type=int, default=0, help="terrain seed (default: 0, a test seed)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)
    robot = load_robot()
    recordings = [bench.record(robot, s, args.seconds, args.terrain, args.seed) for s in bench.SCHEMES]
    with tempfile.TemporaryDirectory(prefix="hexocp-m7-") as tmp:
        rep = bench.replay(recordings, tmp)
    rows = bench.summary(recordings, rep)
    if args.json:
        print(json.dumps({"rows": rows, "memory": rep.memory, "qemu_s": rep.qemu_s}, indent=2))
    else:
        print(f"{args.seconds:g} s of {args.terrain}, seed {args.seed}, per scheme")
        print(bench.format_table(rows, rep))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
