"""The gains of the corrected schemes as run-time parameters (hexocp.model.layout.GAIN_FIELDS).

Checked against the building blocks' own specs (their documented defaults and validation), and in
the tick: a gain out of range is flagged and replaced by the defaults, a changed gain changes the
corrections."""

from dataclasses import replace

import numpy as np
import pytest

from hexocp.control.controller import TickStatus
from hexocp.control.force import ForceQPSpec
from hexocp.control.impedance import ImpedanceSpec
from hexocp.control.schemes import CorrectedController, SchemeSpec, gains_ok_expr, scheme_gains
from hexocp.control.virtual_model import VirtualModelSpec
from hexocp.exceptions import InvalidInputError
from hexocp.model.layout import GAIN_FIELDS, PARAMETERS, SENSORS
from hexocp.presets import load_preset


def test_default_gains_are_the_blocks_defaults(robot):
    """No drift: the layout's defaults are ImpedanceSpec(), ForceQPSpec() and
    VirtualModelSpec.from_inertia(robot) (3 Hz, zeta 1) exactly."""
    g = scheme_gains(robot, load_preset("table2"))
    assert g.impedance == ImpedanceSpec()
    assert g.force_qp == ForceQPSpec()
    assert g.virtual_model == VirtualModelSpec.from_inertia(robot)


def _with(params, name, value):
    v = params.vector()
    v[PARAMETERS.slice(name)] = value
    return v


def test_symbolic_range_check_agrees_with_the_specs(robot, rng):
    """gains_ok_expr (in the tick) accepts exactly the gains that the specs accept, on 400 gain
    vectors with one or two entries moved to 0, negative, or random values."""
    import casadi as ca

    par = ca.SX.sym("p", PARAMETERS.size)
    check = ca.Function("check", [par], [gains_ok_expr(par)])
    base = load_preset("table2")
    accepted = rejected = 0
    for _ in range(400):
        v = base.vector()
        for _ in range(int(rng.integers(1, 3))):
            f = GAIN_FIELDS[int(rng.integers(len(GAIN_FIELDS)))]
            sl = PARAMETERS.slice(f.name)
            k = sl.start + int(rng.integers(f.size))
            v[k] = (0.0, -1.0, rng.uniform(-2, 2) * v[k], rng.uniform(0, 3e4))[int(rng.integers(4))]
        try:
            scheme_gains(robot, v)
            ok = True
        except InvalidInputError:
            ok = False
        assert bool(float(check(v))) == ok, v[PARAMETERS.slice("imp_stiffness").start :]
        accepted += ok
        rejected += not ok
    assert accepted > 40 and rejected > 40


def _sensors(robot):
    return SENSORS.pack(
        tau=[0.0, 0.01, -0.005],
        vtau=np.zeros(3),
        atau=np.zeros(3),
        J=robot.J_nominal.reshape(-1),
        foot_force=np.tile([0.0, 0.0, 3000.0], 6),
    )


@pytest.mark.parametrize("scheme", ["WF", "WV"])
def test_a_gain_out_of_range_is_flagged_and_replaced_by_the_defaults(robot, scheme):
    base = load_preset("table2")
    bad = _with(base, "imp_max_correction" if scheme == "WF" else "vm_leg_stiffness", -1.0)
    with pytest.raises(InvalidInputError, match="must be finite and > 0"):
        CorrectedController(robot, bad, SchemeSpec.of(scheme))  # the Python API refuses it
    ref = CorrectedController(robot, base, SchemeSpec.of(scheme))
    s = _sensors(robot)
    memory = np.zeros(412)
    m_ok, J_ok, st_ok = ref.evaluate_tick(memory, s)
    m_bad, J_bad, st_bad = ref.evaluate_tick(memory, s, bad)  # the tick itself: flagged, defaults used
    assert st_bad & TickStatus.PARAM_INVALID and not st_ok & TickStatus.PARAM_INVALID
    np.testing.assert_array_equal(J_bad, J_ok)
    np.testing.assert_array_equal(m_bad, m_ok)


@pytest.mark.parametrize(
    "scheme, gain, factor",
    [("WF", "imp_damping", 0.1), ("WV", "vm_frequency", 2.0), ("WFT", "imp_stiffness", 0.3), ("WF", "qp_f_max", 0.2)],
)
def test_the_tick_reads_its_gains(robot, scheme, gain, factor):
    """Scaling one gain changes the targets of a few ticks with a force error (and nothing is flagged;
    f_max = 4 kN cannot carry the 24.5 kN on six feet: the QP falls back, the correction is zero)."""
    base = load_preset("table2")
    changed = replace(base, gains={gain: base.gain(gain) * factor})
    runs = []
    for p in (base, changed):
        ctl = CorrectedController(robot, p, SchemeSpec.of(scheme))
        s = _sensors(robot)
        F = np.tile([300.0, -200.0, 2500.0], 6)  # a force error on every foot,
        F[1::3] += 800.0 * np.array([1, 1, 1, -1, -1, -1])  # with an internal part (WFT corrects only that)
        s[-18:] = F
        s[SENSORS.slice("foot_force").start + 5] = 0.0  # leg 2 (a support leg) carries nothing
        for _ in range(30):
            J = ctl.step(s)
            assert not ctl.status & TickStatus.PARAM_INVALID
        runs.append(J)
    assert np.max(np.abs(runs[0] - runs[1])) > 1e-7
