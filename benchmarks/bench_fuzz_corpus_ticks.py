"""Instructions of every tick that the fuzz seed corpus runs, per scheme: the corpus half of the
worst-tick goal of docs/performance.md (the closed-loop half is ``hexocp bench --ticks``).

Usage::

    .venv/bin/python benchmarks/bench_fuzz_corpus_ticks.py [--corpus tests/embedded/fuzz_corpus]

Builds ``solvers/tests/fuzz_controller.c`` with ``-DHEXOCP_FUZZ_REPLAY`` (a program that runs each
input file once, without libFuzzer) and the library, with gcc at -O2 and the host flags of the
other benchmarks, and runs every input of the corpus in one process under callgrind: collection
only inside ``hexocp_controller_step``, one dump after each call (one tick, or one refused bad
call), and an empty dump before each input file is opened, which marks where an input's ticks begin. The walks
that the harness runs when it starts (its copies of a controller a few ticks into the preset) are
dumped before the first input's mark and left out. Each input's scheme is its first byte modulo
the number of schemes, as the harness reads it.

Prints the machine, then per scheme: inputs, ticks counted, the median and the worst tick, the
input of the worst tick, and the worst against the goal of 150,000 instructions (the attitude OCP
of WT_OCP aside: its row is printed, not judged). Nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from hexocp.bench.callgrind import dump_total
from hexocp.bench.functions import cpu_model
from hexocp.embedded import targets
from hexocp.embedded.build import build_dir, default_dir

ROOT = Path(__file__).resolve().parent.parent
GOAL = 150_000
#: The replay opens each input file with fopen (glibc's symbol ``fopen@@GLIBC_2.2.5``): an empty
#: dump before it marks the input (LLVMFuzzerTestOneInput itself is inlined into main at -O2).
MARK = "fopen*"


def _trigger(path: Path) -> str:
    with path.open() as f:
        for line in f:
            if line.startswith("desc: Trigger:"):
                return line.split(":", 2)[2].strip()
    return ""


def _scheme_names(exe: Path) -> list[str]:
    """The scheme names in enum order: the replay of no input prints one line per scheme."""
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.strip()]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--corpus", type=Path, default=ROOT / "tests" / "embedded" / "fuzz_corpus")
    args = parser.parse_args(argv)
    if shutil.which("valgrind") is None:
        print("valgrind is not installed", file=sys.stderr)
        return 2
    solvers = default_dir()
    exe = targets.build_programs(
        solvers,
        build_dir(solvers) / "fuzz-replay",
        ["gcc"],
        opt="-O2",
        flags=("-DHEXOCP_FUZZ_REPLAY",),
        programs=("tests/fuzz_controller.c",),
    )["tests/fuzz_controller.c"]
    names = _scheme_names(exe)
    inputs = sorted(p for p in args.corpus.iterdir() if p.is_file())
    # the scheme of each input: its first byte modulo the number of schemes, as the harness reads it
    schemes = [names[data[0] % len(names)] if data else names[0] for data in (p.read_bytes() for p in inputs)]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cg"
        cmd = [
            "valgrind",
            "--tool=callgrind",
            "--toggle-collect=hexocp_controller_step",
            "--dump-after=hexocp_controller_step",
            f"--dump-before={MARK}",
            f"--callgrind-out-file={out}.%p",
            str(exe),
            *map(str, inputs),
        ]
        subprocess.run(cmd, capture_output=True, text=True, check=True, env={**os.environ, "LD_BIND_NOW": "1"})
        dumps = sorted(Path(tmp).glob("cg.*.*"), key=lambda p: int(p.name.rsplit(".", 1)[1]))
        current = -1  # index of the input whose ticks follow; -1: the harness's start-up walks
        ticks: dict[str, list[tuple[int, str]]] = {n: [] for n in names}
        for dump in dumps:
            if _trigger(dump).startswith("--dump-before"):
                current += 1
                continue
            if current < 0:
                continue
            total = dump_total(dump.read_text())
            if total is None:  # a dump without its count is a failed measure, never a tick of 0
                print(f"callgrind dump {dump.name} has no summary or totals line", file=sys.stderr)
                return 1
            ticks[schemes[current]].append((total, inputs[current].name))
    if current + 1 != len(inputs):
        print(f"{current + 1} input marks for {len(inputs)} inputs", file=sys.stderr)
        return 1
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f}")
    print(f"corpus: {args.corpus} ({len(inputs)} inputs); gcc -O2, callgrind, per call of hexocp_controller_step")
    print(f"{'scheme':8} {'inputs':>6} {'ticks':>6} {'median':>11} {'worst':>11}  {'worst input':24} goal {GOAL:,}")
    for name in names:
        rows = ticks[name]
        if not rows:
            print(f"{name:8} {0:>6} {0:>6}")
            continue
        counts = [n for n, _ in rows]
        worst, where = max(rows)
        n_inputs = len({f for _, f in rows})
        verdict = (
            "aside (the attitude OCP)"
            if name == "WT_OCP"
            else ("met" if worst <= GOAL else f"missed, {worst / GOAL:.2f}x")
        )
        median = statistics.median(counts)
        print(f"{name:8} {n_inputs:>6} {len(counts):>6} {median:>11,.0f} {worst:>11,}  {where:24} {verdict}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
