"""The seed corpus of the libFuzzer target (``tests/embedded/fuzz_corpus/``) reaches every status
bit of every scheme that can raise it.

The harness ``solvers/tests/fuzz_controller.c`` built with ``-DHEXOCP_FUZZ_REPLAY`` and without
libFuzzer (and without sanitizers: the library of the other tests) runs each file of the corpus once
and prints the status bits each scheme returned. The bits a scheme cannot raise, and why:

* DOMAIN_EMPTY, SLOPE_DEGENERATE, TARGET_SCALED: raised by the WT plan's Stage 1 (the adjustable
  domain, the slope fit, the safe target; hexocp/control/plans/wt.py); the WO plan (WO, WF, WV,
  WFV) has no attitude regulation and raises none of them.
* ATTITUDE_OCP_FALLBACK: Stage 1 ``ocp`` only (WT_OCP).
* FORCE_QP_FALLBACK, FORCE_NONFINITE: the force distribution correction (WF, WFV, WFT); WV's
  virtual model raises no bit of its own.
* PLANE_DEGENERATE: the corrections that read the support plane (the force correction, the
  virtual model's height term): WF, WV, WFV, WFT; not the plain ticks WO, WT, WT_OCP.
"""

import subprocess
from pathlib import Path

import pytest
from generated_c import need_tool

from hexocp.embedded import build
from hexocp.embedded.build import default_dir
from hexocp.embedded.options import STRICT_FLAGS

#: The seed corpus: small binary inputs of the harness (its header comment gives their format).
CORPUS = Path(__file__).parent / "fuzz_corpus"

BITS = {
    "SENSOR_NONFINITE": 1,
    "PARAM_INVALID": 2,
    "DOMAIN_EMPTY": 4,
    "SLOPE_DEGENERATE": 8,
    "IK_FAILED": 16,
    "JOINT_LIMIT_CLAMPED": 32,
    "RATE_LIMITED": 64,
    "SWING_PLAN": 128,
    "TARGET_SCALED": 256,
    "FORCE_QP_FALLBACK": 512,
    "FORCE_NONFINITE": 1024,
    "PLANE_DEGENERATE": 2048,
    "ATTITUDE_OCP_FALLBACK": 4096,
    "MEMORY_INVALID": 8192,
    "BAD_CALL": 16384,
}
_EVERY_TICK = {"SENSOR_NONFINITE", "PARAM_INVALID", "IK_FAILED", "JOINT_LIMIT_CLAMPED", "RATE_LIMITED",
               "SWING_PLAN", "MEMORY_INVALID", "BAD_CALL"}  # fmt: skip
_WT = {"DOMAIN_EMPTY", "SLOPE_DEGENERATE", "TARGET_SCALED"}
_FORCE = {"FORCE_QP_FALLBACK", "FORCE_NONFINITE", "PLANE_DEGENERATE"}
#: The bits each scheme can raise (the module docstring says why the others cannot).
REACHABLE = {
    "WO": _EVERY_TICK,
    "WF": _EVERY_TICK | _FORCE,
    "WV": _EVERY_TICK | {"PLANE_DEGENERATE"},
    "WT": _EVERY_TICK | _WT,
    "WFV": _EVERY_TICK | _FORCE,
    "WFT": _EVERY_TICK | _WT | _FORCE,
    "WT_OCP": _EVERY_TICK | _WT | {"ATTITUDE_OCP_FALLBACK"},
}


def test_the_bits_are_those_of_the_header():
    header = (default_dir() / "hexocp_controller.h").read_text()
    for name, bit in BITS.items():
        assert f"#define HEXOCP_STATUS_{name} {bit} " in header, name


def test_the_corpus_is_small():
    files = sorted(CORPUS.iterdir())
    assert 50 <= len(files) <= 2000
    assert sum(p.stat().st_size for p in files) < 400 * 1024  # a few hundred KB at most


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    """The harness as a program of its own, linked to the library of the other tests."""
    cc = build.find_compiler()
    need_tool("C compiler", cc)
    solvers = default_dir()
    lib = build.build_static(solvers, "-O2", build.build_dir(solvers))
    exe = tmp_path_factory.mktemp("fuzz-replay") / "fuzz_replay"
    incs = [f"-I{p}" for p in build.include_dirs(solvers)]
    build.run_compiler(
        [*cc, *STRICT_FLAGS, "-O2", "-DHEXOCP_FUZZ_REPLAY", *incs, str(solvers / "tests/fuzz_controller.c"), str(lib),
         "-o", str(exe), "-lm"]
    )  # fmt: skip
    return exe


def _reached(exe, files) -> dict[str, set[str]]:
    proc = subprocess.run([str(exe), *map(str, files)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    out = {}
    for line in proc.stdout.splitlines():
        scheme, bits = line.split()
        out[scheme] = {name for name, bit in BITS.items() if int(bits) & bit}
    return out


def test_the_corpus_reaches_every_reachable_status_bit_of_every_scheme(replay):
    reached = _reached(replay, sorted(CORPUS.iterdir()))
    missing = {s: sorted(REACHABLE[s] - reached.get(s, set())) for s in REACHABLE}
    extra = {s: sorted(reached.get(s, set()) - REACHABLE[s]) for s in REACHABLE}
    assert not any(missing.values()), f"not reached: {missing}"
    assert not any(extra.values()), f"reached, though the docstring says it cannot be: {extra}"


def test_no_input_is_no_status(replay, tmp_path):
    # one nominal tick of each scheme from a walking start: no bit at all
    files = []
    for k in range(7):
        p = tmp_path / f"nominal-{k}"
        p.write_bytes(bytes([k, 1, 0]))
        files.append(p)
    assert all(not bits for bits in _reached(replay, files).values())
