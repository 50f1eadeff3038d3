"""benchmarks/bench_fuzz_corpus_ticks.py runs the seed corpus to the end: every input is marked,
every scheme's row counts its inputs and ticks, and the counts add up to the corpus."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from generated_c import need_tool

from hexocp.embedded.build import find_compiler
from hexocp.embedded.cortex_m7 import API_SCHEMES

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "benchmarks" / "bench_fuzz_corpus_ticks.py"
CORPUS = ROOT / "tests" / "embedded" / "fuzz_corpus"


@pytest.mark.slow
def test_every_input_of_the_corpus_is_counted_under_its_scheme():
    need_tool("C compiler", find_compiler())
    need_tool("valgrind", shutil.which("valgrind"))
    out = subprocess.run([sys.executable, str(SCRIPT)], capture_output=True, text=True, timeout=1200, check=True).stdout
    rows = {m[0]: m[1:] for m in re.findall(r"^(\w+)\s+(\d+)\s+(\d+)\s+([\d,]+)\s+([\d,]+)\s", out, flags=re.M)}
    assert set(rows) == set(API_SCHEMES), out
    inputs = sum(int(r[0]) for r in rows.values())
    n_corpus = sum(1 for p in CORPUS.iterdir() if p.is_file() and p.stat().st_size > 0)
    assert inputs == n_corpus, out  # each input under the scheme of its first byte, none lost
    for name, (n_in, n_ticks, median, worst) in rows.items():
        n_in, n_ticks = int(n_in), int(n_ticks)
        median, worst = int(median.replace(",", "")), int(worst.replace(",", ""))
        assert n_ticks >= n_in > 0 and 0 < median <= worst, (name, out)
