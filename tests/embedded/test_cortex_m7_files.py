"""The files of the Cortex-M7 replay (hexocp/embedded/cortex_m7.py): the trace that replay.c reads,
the output it writes, and the instruction counter's marks, checked against their byte layout
written out independently here (struct, not the module's numpy code)."""

import struct

import numpy as np
import pytest

from hexocp.embedded import cortex_m7
from hexocp.exceptions import CodegenError
from hexocp.model.layout import PARAMETERS, SENSORS


def _runs():
    rng = np.random.default_rng(7)
    return [
        cortex_m7.Run("WT", rng.normal(size=PARAMETERS.size), rng.normal(size=(3, SENSORS.size))),
        cortex_m7.Run("WT_OCP", rng.normal(size=PARAMETERS.size), rng.normal(size=(1, SENSORS.size))),
    ]


def test_the_trace_is_the_layout_that_replay_c_reads(tmp_path):
    runs = _runs()
    data = cortex_m7.write_trace(tmp_path / "trace.bin", runs).read_bytes()
    (n,) = struct.unpack_from("<i", data, 0)
    assert n == 2
    at = 4
    for r in runs:
        scheme, ticks = struct.unpack_from("<ii", data, at)
        at += 8
        assert (scheme, ticks) == (cortex_m7.API_SCHEMES.index(r.scheme), len(r.sensors))
        par = struct.unpack_from(f"<{PARAMETERS.size}d", data, at)
        at += 8 * PARAMETERS.size
        sens = struct.unpack_from(f"<{ticks * SENSORS.size}d", data, at)
        at += 8 * ticks * SENSORS.size
        assert par == tuple(r.parameters) and sens == tuple(r.sensors.reshape(-1))
    assert at == len(data)
    # hexocp_scheme_t of hexocp_controller.h: WO = 0 ... WT_OCP = 6
    assert cortex_m7.API_SCHEMES.index("WO") == 0 and cortex_m7.API_SCHEMES.index("WT_OCP") == 6


def test_the_output_is_read_per_run_and_a_short_file_is_refused(tmp_path):
    runs = _runs()
    rows = []
    for k in range(4):
        rows.append(struct.pack("<18dd", *[k + j / 100 for j in range(18)], float(1 << k)))
    path = tmp_path / "replay.bin"
    path.write_bytes(b"".join(rows))
    out = cortex_m7.read_output(path, runs)
    assert [J.shape for J, _ in out] == [(3, 18), (1, 18)]
    np.testing.assert_array_equal(out[0][1], [1, 2, 4])
    np.testing.assert_array_equal(out[1][1], [8])
    assert out[1][0][0, 5] == 3.05
    path.write_bytes(b"".join(rows[:3]))
    with pytest.raises(CodegenError, match="57 doubles, want 76"):
        cortex_m7.read_output(path, runs)


def test_the_marks_give_each_tick_its_instructions_less_the_marker(tmp_path):
    runs = _runs()
    # two marks in a row (the marker costs 3), then a pair per tick: 100, 40, 7 and 1000 instructions
    marks = [10, 13, 20, 123, 200, 243, 300, 310, 400, 1403]
    path = tmp_path / "insn_count.txt"
    path.write_text("\n".join(map(str, marks)) + "\ntotal 2000\n")
    counts, overhead = cortex_m7.instructions_per_tick(path, runs)
    assert overhead == 3
    np.testing.assert_array_equal(counts[0], [100, 40, 7])
    np.testing.assert_array_equal(counts[1], [1000])
    path.write_text("\n".join(map(str, marks[:-1])))
    with pytest.raises(CodegenError, match="9 marks, want 10"):
        cortex_m7.instructions_per_tick(path, runs)


@pytest.mark.parametrize(
    ("scheme", "par", "sens", "match"),
    [
        ("WM", PARAMETERS.size, (2, SENSORS.size), "not one of"),
        ("WO", PARAMETERS.size - 1, (2, SENSORS.size), "parameters of shape"),
        ("WO", PARAMETERS.size, (2, SENSORS.size + 1), "sensors of shape"),
        ("WO", PARAMETERS.size, (0, SENSORS.size), "ticks >= 1"),
    ],
)
def test_a_malformed_run_is_refused(scheme, par, sens, match):
    with pytest.raises(CodegenError, match=match):
        cortex_m7.Run(scheme, np.zeros(par), np.zeros(sens))
