"""Renders ``tests/fuzz_controller.c``: the libFuzzer target of the typed controller API.

The file is constant C (``c_templates/fuzz/fuzz_controller.c``), copied verbatim. Its input format
is in its header comment and in docs/embedded.md.
"""

from __future__ import annotations

from .template_files import constant


def fuzz_harness() -> str:
    """``tests/fuzz_controller.c``: a libFuzzer target driving ``hexocp_controller_step`` of every
    scheme from fuzzed sensors, parameters and memory (build with
    ``clang -fsanitize=fuzzer,address,undefined``; with ``-DHEXOCP_FUZZ_REPLAY`` and without
    libFuzzer, a program that runs the input files given to it and prints the status bits reached).

    An input picks a scheme and a start (a fresh controller, whose first tick starts an adjustment
    cycle, or a copy of one taken a few ticks into the nominal walk when the harness starts), 1 or
    2 ticks (4 or 8 one time in 16), hostile calls (memory entries overwritten, a bad call, a
    parameter changed between ticks) and up to 15 parameters changed. Each double of the parameters
    and sensors is raw bits (NaN, inf, subnormal, huge), a power-of-two multiple of its base, or a
    bounded change of it, so that the fuzzer reaches both the guards and the ordinary paths. It
    aborts (a crash for libFuzzer) when a target is not finite, a status has a bit that the header
    does not name, or a bad call is not refused.
    """
    return constant("fuzz/fuzz_controller.c")


__all__ = ["fuzz_harness"]
