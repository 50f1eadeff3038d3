"""Reading valgrind's callgrind output: the instruction count of one dump.

:func:`dump_total` serves every counter of :mod:`hexocp.bench` (the benchmark harness of
:mod:`.functions`, the tick replays of :mod:`.ticks`, the walking OCP of :mod:`.walking_ocp`) and
``benchmarks/bench_fuzz_corpus_ticks.py``.
"""

from __future__ import annotations

import re

_TOTAL = re.compile(r"^(?:summary|totals): (\d+)", flags=re.M)


def dump_total(text: str) -> int | None:
    """Instructions retired (``Ir``) in one callgrind dump: its ``summary:`` (or ``totals:``) line;
    None when the text has neither."""
    match = _TOTAL.search(text)
    return int(match.group(1)) if match else None


__all__ = ["dump_total"]
