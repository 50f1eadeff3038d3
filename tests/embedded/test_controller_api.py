"""The typed C API (solvers/hexocp_controller.h, hexocp/embedded/c_api.py) and the initial memory.

The initial memory in C is checked against the NumPy definitions of hexocp.control.controller
.initial_memory and hexocp.control.schemes.initial_extra (written apart from the CasADi Function the
C is generated from), and the first tick from it against the first tick from zeros. The API's own C
test (two controllers side by side, bad calls, the status string) runs in tests/test_hexocp.c.
"""

import ctypes
import re

import numpy as np
import pytest
from generated_c import load_generated, shared_generated

from hexocp.control.controller import MEMORY, Controller, initial_memory
from hexocp.control.schemes import CorrectedController, SchemeSpec, initial_extra
from hexocp.model.layout import PARAMETERS, SENSORS
from hexocp.presets import VARIANTS, load_preset, preset_names


@pytest.fixture(scope="module")
def generated(tmp_path_factory, robot):
    return shared_generated(tmp_path_factory, robot)


@pytest.fixture(scope="module")
def lib(generated):
    return load_generated(generated)


def _sensors(robot, rng, bad=False):
    J = robot.J_nominal.reshape(-1) + rng.normal(0, 0.01, 18)
    if bad:
        J[int(rng.integers(18))] = (np.nan, np.inf, -1e12)[int(rng.integers(3))]
    return SENSORS.pack(
        tau=rng.uniform(-0.1, 0.1, 3), vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=rng.uniform(0, 5e3, 18)
    )


def test_initial_memory_in_c_equals_the_python_definition(lib, robot, rng):
    for k in range(200):
        s = _sensors(robot, rng, bad=k % 4 == 0)
        memory, extra = lib.hexocp_initial_memory(s)
        np.testing.assert_allclose(memory, initial_memory(robot, s), rtol=0, atol=1e-12)
        np.testing.assert_allclose(extra, initial_extra(robot, s), rtol=0, atol=1e-12)
        if k % 4 == 0:  # a non-finite joint: the nominal joints
            np.testing.assert_array_equal(memory[MEMORY.slice("J_cmd")], robot.J_nominal.ravel())


@pytest.mark.parametrize("scheme", ["WT", "WF"])
def test_the_first_tick_from_the_initial_memory_is_the_first_tick_from_zeros(robot, rng, scheme):
    """The first tick starts an adjustment cycle from the sensors: it reads nothing of the memory that
    the initial memory sets, so the targets, the status and the memory after it are the same."""
    params = load_preset("table2")
    for _ in range(20):
        s = _sensors(robot, rng)
        if scheme == "WT":
            ctl = Controller(robot, params, "WT")
            ref = (ctl.step(s), ctl.status, ctl.memory.copy())
            ctl.reset(s)
            assert np.any(ctl.memory != 0)
            out = (ctl.step(s), ctl.status, ctl.memory.copy())
        else:  # two controllers: Python OSQP keeps rounding of its last solve in its workspace
            zero = CorrectedController(robot, params, SchemeSpec.of(scheme)).evaluate_tick(np.zeros(412), s)
            memory = np.concatenate([initial_memory(robot, s), initial_extra(robot, s)])
            init = CorrectedController(robot, params, SchemeSpec.of(scheme)).evaluate_tick(memory, s)
            ref, out = (zero[1], zero[2], zero[0]), (init[1], init[2], init[0])
        for a, b in zip(ref, out, strict=True):
            np.testing.assert_array_equal(a, b)


def test_the_api_is_generated_from_the_layouts(generated):
    """Every SENSORS and PARAMETERS field is a member of its struct, with its unit, in layout order."""
    header = (generated / "hexocp_controller.h").read_text()
    for layout, struct in ((SENSORS, "hexocp_sensors_t"), (PARAMETERS, "hexocp_parameters_t")):
        body = re.search(r"typedef struct \{\n([^{}]*?)\n\} " + struct + ";", header).group(1)
        members = re.findall(r"double (\w+)(?:\[(\d+)\])?;\s+/\* \[([^\]]*)\]", body)
        assert [(n, int(k or 1), u) for n, k, u in members] == [(f.name, f.size, f.unit) for f in layout.fields]
    assert f"#define HEXOCP_N_PARAMETERS {PARAMETERS.size}" in header
    assert f"#define HEXOCP_N_SENSORS {SENSORS.size}" in header


def test_the_c_presets_and_variants_are_the_python_ones(lib):
    """hexocp_parameters_<preset> (variant hexocp, default gains), then optionally
    hexocp_parameters_variant_<variant>, packs to WalkingParameters.vector(variant) exactly: the C
    ticks run the paper variant from C with no Python-made vector."""
    cdll = lib._cdll
    par = (ctypes.c_double * PARAMETERS.size)()  # hexocp_parameters_t: PARAMETERS.size doubles
    out = np.zeros(PARAMETERS.size)
    for preset in preset_names():
        for variant in (None, *VARIANTS):
            getattr(cdll, f"hexocp_parameters_{preset}")(par)
            if variant is not None:
                getattr(cdll, f"hexocp_parameters_variant_{variant}")(par)
            cdll.hexocp_parameters_pack(par, out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
            np.testing.assert_array_equal(out, load_preset(preset).vector(variant), err_msg=f"{preset} {variant}")
    assert not np.array_equal(load_preset("table2").vector("paper"), load_preset("table2").vector("hexocp"))
