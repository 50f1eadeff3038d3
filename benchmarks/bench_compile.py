"""Compile time of the generated C: every source of ``solvers/`` compiled one after the other.

Usage::

    .venv/bin/python benchmarks/bench_compile.py [--opt=-O2] [--repeat 1]

Each repetition compiles the sources of the manifest, one at a time (one core), with the flags of
their groups and the host flags of ``hexocp.embedded.load`` (``hexocp.embedded.build.build_objects``
with ``jobs=1``), into an empty temporary cache. Prints the machine, the load average, and per
repetition the wall time and the compiler's CPU time (user + sys of the child processes), then the
five slowest sources of the last repetition. Nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import tempfile
import time
from pathlib import Path

from hexocp.bench.functions import cpu_model
from hexocp.embedded.build import build_objects, default_dir, read_manifest


def _child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--opt", default="-O2", help="optimisation flag (default -O2)")
    parser.add_argument("--repeat", type=int, default=1, help="repetitions (default 1)")
    args = parser.parse_args(argv)
    directory = default_dir()
    n = len(read_manifest(directory)["sources"])
    print(f"machine: {cpu_model()}, {os.cpu_count()} CPUs, {platform.platform()}")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"{n} sources of {directory}, one at a time, {args.opt}")
    cpu, per_file = [], []
    for k in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            t0, c0 = time.perf_counter(), _child_cpu()
            build_objects(directory, args.opt, cache_dir=tmp, jobs=1)
            wall, used = time.perf_counter() - t0, _child_cpu() - c0
            per_file = sorted(
                ((p.stat().st_mtime, p.name) for p in (Path(tmp) / "obj").glob("*.o")), key=lambda x: x[0]
            )
        cpu.append(used)
        print(f"  run {k + 1}: wall {wall:.1f} s, compiler CPU {used:.1f} s")
    print(f"median compiler CPU: {statistics.median(cpu):.1f} s over {len(cpu)} run(s)")
    gaps = [(b[0] - a[0], b[1]) for a, b in zip(per_file, per_file[1:], strict=False)]
    print("slowest sources (time since the previous object was written):")
    for dt, name in sorted(gaps, reverse=True)[:5]:
        print(f"  {dt:5.1f} s  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
