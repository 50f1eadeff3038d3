"""``hexocp bench``: the cases it reports and their form (timings are never asserted)."""

import json
import math

import pytest
from generated_c import need_tool, small_registry, stand_in_step_spec

from hexocp.bench import functions as bench
from hexocp.cli import main
from hexocp.embedded import registry, spec
from hexocp.embedded.build import find_compiler


@pytest.fixture(scope="module")
def small_results(robot, tmp_path_factory):
    need_tool("C compiler", find_compiler())
    entries = small_registry(stand_in_step_spec(), registry.spec_by_name("hexocp_attitude_eval"))
    return bench.run(repeat=3, robot=robot, registry=entries, batch_ns=2e4, work_dir=tmp_path_factory.mktemp("bench"))


def test_cases_and_fields(small_results):
    expected = {
        f"{f}.{impl}"
        for f in ("hexocp_fk", "hexocp_ik", "hexocp_attitude_eval")
        for impl in ("c", "ctypes", "casadi", "python")
    }
    # the step has no Python path, and two named input sets
    expected |= {
        f"{case}.{impl}"
        for case in ("hexocp_wt_step", "hexocp_wt_step_cycle_start")
        for impl in ("c", "ctypes", "casadi")
    }
    assert set(small_results) == expected
    for key, r in small_results.items():
        assert math.isfinite(r["median_ns"]) and r["median_ns"] > 0, key
        assert r["implementation"] == key.rsplit(".", 1)[1]
        assert r["n_instructions"] > 0 and r["batches"] == 3 and r["calls_per_batch"] >= 1
        assert r["cpu"] == bench.cpu_model()
    assert small_results["hexocp_wt_step_cycle_start.c"]["input_set"] == "cycle_start"
    assert small_results["hexocp_fk.c"]["input_set"] == spec.DEFAULT_SET


def test_table(small_results):
    table = bench.format_table(small_results)
    assert bench.cpu_model() in table
    assert "casadi/c" in table and "hexocp_wt_step_cycle_start" in table
    row = next(line for line in table.splitlines() if line.startswith("hexocp_fk "))
    r = small_results
    assert f"{r['hexocp_fk.casadi']['median_ns'] / r['hexocp_fk.c']['median_ns']:9.1f}" in row


def test_time_python_median():
    calls = []
    median, n = bench.time_python(lambda: calls.append(1), repeat=5, batch_ns=1e4)
    assert median > 0 and n >= 1 and len(calls) >= 5 * n


def test_cli_json(capsys, tmp_path):
    need_tool("C compiler", find_compiler())
    assert main(["bench", "--json", "--repeat", "2", "--only", "hexocp_fk"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"hexocp_fk.c", "hexocp_fk.ctypes", "hexocp_fk.casadi", "hexocp_fk.python"}
    assert all(v["median_ns"] > 0 for v in out.values())


def test_cli_rejects_unknown_function(capsys):
    assert main(["bench", "--only", "hexocp_nope"]) == 2
    assert "unknown functions" in capsys.readouterr().err


@pytest.mark.slow
def test_full_bench(capsys):
    need_tool("C compiler", find_compiler())
    # the instructions per tick (a 60 s trace per scheme): tests/embedded/test_tick_instructions.py
    assert main(["bench", "--repeat", "5", "--no-ticks"]) == 0
    out = capsys.readouterr().out
    assert all(s.name in out for s in registry.available_specs())
    # the attitude OCP per solve, on the closed-loop workload and on random cold starts
    assert "workload 'closed-loop'" in out and "workload 'random'" in out
