"""A C tick with a QP keeps its OSQP workspace (warm start, step size ρ) in its checked-out memory.

Each controller must therefore have a memory of its own (``CFunction.instance``), taken again by
``reset()``: a closed-loop run then gives the same joints, bit for bit, whatever ran before it in
the same process. With one shared memory the second of two identical runs differed from the
first in the last bits after a few seconds, and by 0.02° of roll max |TE| after 60 s.
"""

import numpy as np
import pytest
from generated_c import load_generated, shared_generated

pytest.importorskip("mujoco", reason="the sim extra (mujoco) is not installed")

from hexocp.control.schemes import CorrectedController, SchemeSpec  # noqa: E402
from hexocp.presets import load_preset  # noqa: E402
from hexocp.sim.simulator import Simulation  # noqa: E402

#: Simulated time of each run [s]: enough for the force QP to adapt its step size.
DURATION = 4.0


@pytest.fixture(scope="module")
def c_lib(tmp_path_factory, robot):
    return load_generated(shared_generated(tmp_path_factory, robot))


def _joints(robot, ctl) -> np.ndarray:
    """Every tick's joint targets of ``ctl`` in closed loop on ``soft`` (seed 0, noise on)."""
    sim = Simulation(robot, terrain="soft", seed=0, noise=True)
    y, out = sim.sensors(), []
    for _ in range(int(round(DURATION / 1e-3))):
        J = ctl.step(y)
        out.append(np.ravel(J).copy())
        sim.step(J)
        y = sim.sensors()
    assert not sim.fell
    return np.array(out)


@pytest.mark.parametrize("scheme, name", [("WF", "hexocp_wf_step"), ("WFT", "hexocp_wft_step")])
def test_a_c_tick_run_does_not_depend_on_the_runs_before_it(c_lib, robot, scheme, name):
    par = load_preset("table2").vector("hexocp")
    tick = c_lib.functions[name]
    first = CorrectedController(robot, par, SchemeSpec.of(scheme), tick=tick)
    a = _joints(robot, first)
    second = CorrectedController(robot, par, SchemeSpec.of(scheme), tick=tick)  # same C function
    b = _joints(robot, second)
    first.reset()
    c = _joints(robot, first)
    np.testing.assert_array_equal(b, a)  # exact: no state carried from the first controller
    np.testing.assert_array_equal(c, a)  # exact: reset() forgets the solver's state too
