"""benchmarks/bench_compile.py runs to the end and reports every source of solvers/ (at -O0, to be quick)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest
from generated_c import need_tool

from hexocp.embedded.build import default_dir, find_compiler, read_manifest

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_compile.py"


@pytest.mark.slow
def test_bench_compile_reports_the_compiler_time_of_every_source():
    need_tool("C compiler", find_compiler())
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "--opt=-O0"], capture_output=True, text=True, timeout=900, check=True
    ).stdout
    n = len(read_manifest(default_dir())["sources"])
    assert f"{n} sources of " in out
    run = re.search(r"run 1: wall ([0-9.]+) s, compiler CPU ([0-9.]+) s", out)
    assert run is not None, out
    wall, cpu = float(run.group(1)), float(run.group(2))
    assert cpu > 0.0 and wall > 0.0
    assert cpu <= 1.5 * wall + 1.0  # one compile at a time: the compiler's CPU cannot exceed the wall time by much
    slowest = re.findall(r"^\s+[0-9.]+ s  (\S+)\.o$", out, flags=re.M)
    assert len(slowest) == 5, out
