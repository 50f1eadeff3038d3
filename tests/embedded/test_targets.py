"""The generated C on other targets and under the sanitizers (hexocp/embedded/targets.py).

* aarch64 Linux: the library, the example and the C tests cross-compiled with aarch64-linux-gnu-gcc
  (strict flags) and run under qemu-aarch64;
* Cortex-M7: every tick linked alone into a bare-metal program; ``solvers/sizes.json`` is what this
  toolchain gives for the committed sources;
* clang with -fsanitize=address,undefined: the C tests and the example run clean;
* libFuzzer: ``tests/fuzz_controller.c`` drives ``hexocp_controller_step`` of every scheme for
  ``$HEXOCP_FUZZ_RUNS`` inputs (default 60,000, shared by ``$HEXOCP_FUZZ_WORKERS`` fuzzer
  processes, default one per core up to 2; each at most ``$HEXOCP_FUZZ_SECONDS``, default 300 s),
  from the seed corpus ``tests/embedded/fuzz_corpus/``, without a crash, a sanitizer report, a
  non-finite target, an unknown status bit or a bad call that is not refused.

All slow; a missing tool skips locally and fails in CI (``$CI`` set).
"""

import json
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import pytest
from generated_c import need_tool

from hexocp.embedded import build, targets
from hexocp.embedded.build import default_dir

#: Inputs of the fuzz run, and its time limit [s] (it fails when the inputs do not fit in it).
FUZZ_RUNS = int(os.environ.get("HEXOCP_FUZZ_RUNS", "60000"))
FUZZ_SECONDS = int(os.environ.get("HEXOCP_FUZZ_SECONDS", "300"))
#: Fuzzer processes (libFuzzer's -jobs and -workers), each running its share of FUZZ_RUNS from the
#: seeds and picking up the new inputs the others write to the shared corpus folder.
FUZZ_WORKERS = int(os.environ.get("HEXOCP_FUZZ_WORKERS", str(min(2, os.cpu_count() or 1))))
SANITIZE = ("-fsanitize=address,undefined", "-fno-sanitize-recover=undefined", "-fno-omit-frame-pointer", "-g")
#: The fuzz build: every source instrumented for libFuzzer's coverage, but without trace-cmp (its
#: calls in OSQP's loops cost more than the ticks; docs/embedded.md, "libFuzzer figures").
FUZZ_FLAGS = (*SANITIZE, "-fsanitize=fuzzer-no-link", "-fno-sanitize-coverage=trace-cmp")
#: libFuzzer's options: the entropic scheduler off (its bookkeeping of the features of a tick
#: cost more than the tick), inputs of up to 512 bytes from the start.
FUZZ_OPTIONS = ("-entropic=0", "-len_control=0", "-max_len=512")
SEED_CORPUS = Path(__file__).parent / "fuzz_corpus"


def _tool(name):
    path = shutil.which(name)
    need_tool(name, path)
    return path


@pytest.fixture(scope="module")
def solvers():
    return default_dir()


@pytest.fixture(scope="module")
def cache(solvers):
    return build.build_dir(solvers)


@pytest.mark.slow
def test_aarch64_example_and_c_tests_run_under_qemu(solvers, cache):
    cc = _tool(targets.AARCH64_CC)
    _tool(targets.AARCH64_QEMU[0])
    exes = targets.build_programs(solvers, cache / "aarch64", [cc], link=("-static",))
    arch = subprocess.run(["file", str(exes["example/main.c"])], capture_output=True, text=True).stdout
    assert "aarch64" in arch or "ARM aarch64" in arch, arch
    expect = {"example/main.c": "example: ok", "tests/test_hexocp.c": "ok   hexocp_controller"}
    for prog, exe in exes.items():
        proc = subprocess.run([*targets.AARCH64_QEMU, str(exe)], capture_output=True, text=True, timeout=1200)
        assert proc.returncode == 0, f"{prog}: {proc.stdout[-2000:]}{proc.stderr[-2000:]}"
        assert expect[prog] in proc.stdout, proc.stdout[-2000:]


@pytest.mark.slow
def test_cortex_m7_sizes_are_the_committed_ones(solvers, cache):
    _tool(targets.ARM_CC)
    _tool(targets.ARM_SIZE)
    text = targets.render_sizes(solvers, cache / "cortex-m7")
    report = json.loads(text)
    assert set(report["ticks"]) >= {"hexocp_wt_step", "hexocp_wf_step", "hexocp_wt_ocp_step"}
    for name, size in report["ticks"].items():
        assert size["text"] > report["empty_program"]["text"] and size["ram"] >= size["work_bytes"], name
    committed = (solvers / targets.SIZES_FILE).read_text()
    assert committed == text, "solvers/sizes.json is stale: run `hexocp codegen --sizes`"


def _sanitized(solvers, cache, programs, flags, link=(), opt="-O1"):
    clang = _tool("clang")
    return targets.build_programs(
        solvers, cache / "clang-sanitize", [clang], opt=opt, flags=flags, link=link, programs=programs
    )


@pytest.mark.slow
def test_c_tests_and_example_run_clean_under_asan_and_ubsan(solvers, cache):
    exes = _sanitized(solvers, cache, ("example/main.c", "tests/test_hexocp.c"), SANITIZE)
    env = {**os.environ, "ASAN_OPTIONS": "detect_leaks=1:abort_on_error=1", "UBSAN_OPTIONS": "print_stacktrace=1"}
    for prog, exe in exes.items():
        args = ["2000"] if prog == "example/main.c" else []  # 2000 ticks of each scheme; all the C tests
        proc = subprocess.run([str(exe), *args], capture_output=True, text=True, env=env, timeout=1200)
        assert proc.returncode == 0, f"{prog}: {proc.stdout[-2000:]}{proc.stderr[-4000:]}"
        assert "runtime error" not in proc.stderr and "AddressSanitizer" not in proc.stderr, proc.stderr[-4000:]


@pytest.mark.slow
def test_libfuzzer_drives_every_scheme_without_a_finding(solvers, cache, tmp_path):
    exes = _sanitized(solvers, cache, ("tests/fuzz_controller.c",), FUZZ_FLAGS, link=("-fsanitize=fuzzer",))
    exe = exes["tests/fuzz_controller.c"]
    corpus = tmp_path / "corpus"  # the new inputs; the seeds are read from SEED_CORPUS
    corpus.mkdir()
    seeds = len(list(SEED_CORPUS.iterdir()))
    share = -(-FUZZ_RUNS // FUZZ_WORKERS)  # inputs of each worker
    start = time.perf_counter()
    proc = subprocess.run(
        [str(exe), *FUZZ_OPTIONS, f"-runs={share}", f"-max_total_time={FUZZ_SECONDS}", "-print_final_stats=1",
         f"-jobs={FUZZ_WORKERS}", f"-workers={FUZZ_WORKERS}", str(corpus), str(SEED_CORPUS)],
        capture_output=True,
        text=True,
        timeout=FUZZ_SECONDS + 600,
        cwd=tmp_path,
    )  # fmt: skip
    wall = time.perf_counter() - start
    logs = [path.read_text(errors="replace") for path in sorted(tmp_path.glob("fuzz-*.log"))]
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-2000:] + "".join(log[-4000:] for log in logs)
    assert len(logs) == FUZZ_WORKERS, proc.stdout[-2000:]
    runs = rates = 0
    for log in logs:
        loaded = re.search(r"INFO: seed corpus: files: (\d+)", log)
        assert loaded and int(loaded.group(1)) >= seeds, log[:4000]  # it started from every seed
        runs += int(re.search(r"stat::number_of_executed_units:\s+(\d+)", log).group(1))
        rates += int(re.search(r"stat::average_exec_per_sec:\s+(\d+)", log).group(1))
    print(f"\nlibFuzzer: {runs} executions ({seeds} seeds) by {FUZZ_WORKERS} workers in {wall:.1f} s: "
          f"{runs / wall:.0f} per second ({rates} summed over the workers' own rates)")  # fmt: skip
    assert runs >= FUZZ_RUNS, f"{runs} of {FUZZ_RUNS} inputs in {FUZZ_SECONDS} s ({runs / wall:.0f} per second)"
