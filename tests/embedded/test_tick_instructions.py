"""The instructions per tick of every scheme against their record, ``solvers/instructions.json``
(issue 24, "Lean ticks"; :mod:`hexocp.bench.ticks`).

Tolerance: a count may grow by 10 % (:data:`hexocp.bench.ticks.TOLERANCE`) over its record; more
fails, naming the scheme, the figure and the growth, and a compiler, flags, C library or valgrind
that differ from the record's. The counts are callgrind's (``Ir``): deterministic for one toolchain.
"""

import copy
import json

import numpy as np
import pytest
from generated_c import need_tool

from hexocp.bench import ticks
from hexocp.control import scheme_table
from hexocp.embedded.build import default_dir, find_compiler

SCHEMES = [s.name for s in scheme_table.TABLE]


@pytest.fixture(scope="module")
def committed():
    path = default_dir() / ticks.RECORD_FILE
    assert path.is_file(), f"{path} is missing: run `hexocp bench --record-instructions`"
    return json.loads(path.read_text())


def test_the_record_has_every_scheme_and_figure(committed):
    assert committed["format"] == ticks.RECORD_FORMAT
    assert sorted(committed["schemes"]) == sorted(SCHEMES)
    for scheme, r in committed["schemes"].items():
        for fig in ticks.FIGURES:
            assert isinstance(r[fig], int) and r[fig] > 0, (scheme, fig)
        assert r["worst"] >= r["ordinary"] * 0.5, scheme  # a worst tick below half an ordinary one: a bad record
    assert committed["toolchain"]["compiler"] and committed["toolchain"]["flags"][0] == ticks.OPT
    assert committed["trace"]["seconds"] == ticks.CHECK_SECONDS
    assert committed["tolerance"] == ticks.TOLERANCE


def _measured(recorded, **scale):
    """``recorded`` with each ``scheme_figure=factor`` scaled, as :func:`ticks.measure` gives it."""
    out = copy.deepcopy(recorded)
    for key, factor in scale.items():
        scheme, fig = key.split("__")
        out["schemes"][scheme][fig] = round(out["schemes"][scheme][fig] * factor)
    return out


def test_a_count_within_the_tolerance_passes(committed):
    assert ticks.compare(committed, _measured(committed, WT__worst=1.099, WF__ordinary=0.5)) == []


def test_a_count_over_the_tolerance_fails_and_says_which(committed):
    problems = ticks.compare(committed, _measured(committed, WFV__cycle_start=1.12))
    assert len(problems) == 1 and problems[0].startswith("WFV cycle_start:")
    assert "+12.0% over the recorded" in problems[0] and "tolerance 10%" in problems[0]


def test_a_scheme_without_a_record_fails(committed):
    recorded = copy.deepcopy(committed)
    del recorded["schemes"]["WT_OCP"]
    problems = ticks.compare(recorded, committed)
    assert problems == ["WT_OCP: no recorded count (record it: hexocp bench --record-instructions)"]


def test_a_failure_names_another_compiler(committed):
    measured = _measured(committed, WO__ordinary=1.2)
    measured["toolchain"] = {**committed["toolchain"], "compiler": "clang version 16.0.6"}
    problems = ticks.compare(committed, measured)
    assert problems[0].startswith("WO ordinary:")
    assert any("compiler differs" in p and "clang version 16.0.6" in p for p in problems)


def test_the_candidates_cover_starts_status_changes_and_the_slowest():
    n = 1000
    status, start, ns = np.zeros(n, np.int64), np.zeros(n, bool), np.ones(n)
    start[[300, 700]] = True
    status[500:503] = 64
    ns[[10, 20]] = 5.0
    mask = ticks.candidates(status, start, ns)
    for k in (0, 300, 700, 500, 503, 10, 20):
        assert mask[k], k
    assert mask.sum() <= 2 + 2 + 2 + ticks.TIMED_MIN + 1


def _check(trace: bool):
    import shutil

    need_tool("C compiler", find_compiler())
    need_tool("valgrind", shutil.which("valgrind"))
    problems, measured = ticks.check(trace=trace)
    assert sorted(measured["schemes"]) == sorted(SCHEMES)
    figures = ticks.FIGURES if trace else ("ordinary", "cycle_start")
    for r in measured["schemes"].values():
        assert set(figures) <= set(r) and (trace or "worst" not in r), r
    return problems, measured


@pytest.mark.slow
def test_every_ordinary_and_cycle_start_tick_within_its_recorded_count(committed):
    """Measure every scheme's ordinary and cycle-start ticks again and compare (CI: about a minute)."""
    problems, measured = _check(trace=False)
    assert not problems, "\n".join(problems) + "\n" + json.dumps(measured["schemes"])


@pytest.mark.heavy
def test_every_tick_within_its_recorded_count(committed):
    """Measure every scheme again (ordinary, cycle start, worst of the check's trace) and compare
    (about 5-10 minutes on 2 cores: ``make test-heavy``, not in CI)."""
    pytest.importorskip("mujoco", reason="the sim extra (mujoco) is not installed")
    problems, measured = _check(trace=True)
    assert not problems, "\n".join(problems) + "\n" + ticks.format_table(measured)
