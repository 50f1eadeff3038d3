"""Every C tick against its CasADi/Python tick along a closed-loop trace: 10 s on ``soft`` (MuJoCo),
in the ``hexocp`` variant, and WT and WFT (the schemes with the most rules) in the ``paper`` variant.

The reference drives the simulation (CasADi ticks; WF, WFV and WFT with Python OSQP), and every tick's
inputs and outputs are recorded. The generated C (loaded with ctypes) is then called on the recorded
inputs, in order, so that its OSQP workspace sees the same sequence of solves as Python's, and its
outputs must equal the recorded ones to 1e-9 (absolute or relative), with the same status bits.
"""

import numpy as np
import pytest
from generated_c import load_generated, shared_generated

pytest.importorskip("mujoco", reason="the sim extra (mujoco) is not installed")

from hexocp.control.controller import Controller  # noqa: E402
from hexocp.control.schemes import CorrectedController, SchemeSpec  # noqa: E402
from hexocp.model.layout import PARAMETERS  # noqa: E402
from hexocp.presets import load_preset  # noqa: E402
from hexocp.sim.simulator import Simulation  # noqa: E402

#: Simulated time of each trace [s].
DURATION = 10.0
#: Agreement of the C with the reference along the trace (absolute or relative).
TOL = 1e-9

TICKS = [
    ("WO", "paper", "hexocp_wo_step", "hexocp"),
    ("WT", "paper", "hexocp_wt_step", "hexocp"),
    ("WT", "ocp", "hexocp_wt_ocp_step", "hexocp"),
    ("WF", "paper", "hexocp_wf_step", "hexocp"),
    ("WV", "paper", "hexocp_wv_step", "hexocp"),
    ("WFV", "paper", "hexocp_wfv_step", "hexocp"),
    ("WFT", "paper", "hexocp_wft_step", "hexocp"),
    ("WT", "paper", "hexocp_wt_step", "paper"),
    ("WFT", "paper", "hexocp_wft_step", "paper"),
]


@pytest.fixture(scope="module")
def c_lib(tmp_path_factory, robot):
    return load_generated(shared_generated(tmp_path_factory, robot))


def _trace(robot, scheme, attitude, params):
    """The reference in closed loop: ``[(memory, sensors), (memory', J, status)]`` of every tick."""
    if scheme in ("WO", "WT"):
        ctl = Controller(robot, params, scheme, attitude=attitude)
    else:
        ctl = CorrectedController(robot, params, SchemeSpec.of(scheme))
    np.testing.assert_array_equal(ctl.parameters, params)
    sim = Simulation(robot, terrain="soft", seed=0, noise=True)
    rows = []
    y = sim.sensors()
    for _ in range(int(round(DURATION / PARAMETERS.get(params, "dt")[0]))):
        mem = ctl.memory.copy() if scheme in ("WO", "WT") else np.concatenate([ctl.memory, ctl.extra])
        J = ctl.step(y)
        mem_next = ctl.memory.copy() if scheme in ("WO", "WT") else np.concatenate([ctl.memory, ctl.extra])
        rows.append(((mem, y.copy()), (mem_next, np.ravel(J).copy(), ctl.status)))
        sim.step(J)
        y = sim.sensors()
        assert not sim.fell
    return rows


@pytest.mark.slow
@pytest.mark.parametrize("scheme, attitude, name, variant", TICKS)
def test_c_tick_equals_the_reference_along_a_closed_loop_trace(c_lib, robot, scheme, attitude, name, variant):
    par = load_preset("table2").vector(variant)
    rows = _trace(robot, scheme, attitude, par)
    f = c_lib.functions[name]
    worst, starts, statuses = 0.0, 0, set()
    for (mem, sensors), (mem_ref, J_ref, st_ref) in rows:
        mem_c, J_c, st_c = f(mem, sensors, par)
        for a, b in ((mem_c, mem_ref), (J_c, J_ref)):
            worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b)))))
        assert int(st_c[0]) == st_ref
        starts += mem_ref[2] == 0.0  # memory t_r: a cycle start
        statuses.add(st_ref)
    assert worst <= TOL, f"{name}: max error {worst:.3g} along {len(rows)} ticks"
    assert len(rows) == int(round(DURATION / PARAMETERS.get(par, "dt")[0])) and starts >= 3  # cycle starts compared
