"""Helpers of the tests of the generated C (tests/embedded, tests/bench): tools that must not be
skipped in CI, a shared generation of solvers/, error measures, and a stand-in step entry."""

import os

import casadi as ca
import numpy as np
import pytest

from hexocp.embedded import codegen, registry
from hexocp.embedded.spec import DEFAULT_SET, FunctionSpec, Port
from hexocp.model.kinematics import is_finite
from hexocp.model.layout import PARAMETERS, SENSORS

#: Agreement of the C with the CasADi Function: absolute or relative.
TOL = 1e-12


def need_tool(name: str, found) -> None:
    """Skip when a tool is missing, but fail when running in CI (``$CI`` is set)."""
    if found:
        return
    if os.environ.get("CI"):
        pytest.fail(f"{name} not found, but $CI is set: the C tests must not be skipped in CI")
    pytest.skip(f"{name} not found")


def shared_generated(tmp_path_factory, robot, name="hexocp_solvers", registry=None):
    """Generate once per session into the session's base temp dir (shared by the test modules)."""
    out = tmp_path_factory.getbasetemp() / name
    if not (out / "manifest.json").is_file():
        codegen.generate(out, robot, registry)
    return out


def load_generated(directory):
    """The generated C of ``directory`` compiled and loaded (the objects cached with those of
    ``solvers/``, by source hash); skipped without a C compiler, failed in CI."""
    from hexocp.embedded import build
    from hexocp.embedded.loader import load

    need_tool("C compiler", build.find_compiler())
    return load(directory, cache_dir=build.build_dir(build.default_dir()))


def max_error(c_out, ref_out) -> float:
    """Largest min(absolute, relative) error of the C outputs against the reference."""
    worst = 0.0
    for a, b in zip(c_out, ref_out, strict=True):
        assert a.shape == b.shape
        err = np.abs(a - b) / np.maximum(1.0, np.abs(b))
        worst = max(worst, float(np.max(err)))
    return worst


def as_tuple(out):
    return out if isinstance(out, tuple) else (out,)


def _stand_in_step(robot):
    memory = ca.SX.sym("memory", 4)
    sensors = ca.SX.sym("sensors", SENSORS.size)
    parameters = ca.SX.sym("parameters", PARAMETERS.size)
    J = SENSORS.get(sensors, "J")
    tau = SENSORS.get(sensors, "tau")
    ok = is_finite(ca.vertcat(memory, sensors, parameters))
    target = ca.if_else(ok, J + 1e-3 * ca.sin(tau[1]), ca.DM(robot.J_nominal.reshape(-1)))
    tick = memory[0] + 1
    fail_after = memory[1]
    status = ca.if_else(ca.logic_not(ok), 1, ca.if_else(ca.logic_and(fail_after > 0, memory[0] >= fail_after), 2, 0))
    memory_next = ca.if_else(ok, ca.vertcat(tick, fail_after, memory[2] + tau[1], 0), ca.DM.zeros(4))
    return ca.Function(
        "step",
        [memory, sensors, parameters],
        [memory_next, target, status],
        ["memory", "sensors", "parameters"],
        ["memory_next", "J_target", "status"],
    )


def _step_inputs(robot, fail_after=0.0, cycle_start=False):
    sensors = SENSORS.pack(
        tau=[0, 0.01, 0], vtau=np.zeros(3), atau=np.zeros(3), J=robot.J_nominal.reshape(-1), foot_force=np.zeros(18)
    )
    parameters = PARAMETERS.pack(  # the rules and the gains: their defaults
        S_x=0.3, S_y=0.0, S_theta=0.0, T=2.0, lam=0.75, h=0.15, H=1.3, tau_dir=np.zeros(3), T_r=0.8, dt=1e-3
    )
    return (np.array([0.0 if not cycle_start else 1999.0, fail_after, 0.0, 0.0]), sensors, parameters)


def stand_in_step_spec(fail_after=0.0):
    """A ``hexocp_wt_step`` entry as the lead will add it, around :func:`_stand_in_step`."""
    return FunctionSpec(
        "hexocp_wt_step",
        _stand_in_step,
        (
            Port("memory", 4, "-"),
            Port("sensors", SENSORS.size, "SI", layout=SENSORS),
            Port("parameters", PARAMETERS.size, "SI", layout=PARAMETERS),
        ),
        (Port("memory_next", 4, "-"), Port("J_target", 18, "m, m, rad"), Port("status", 1, "-")),
        sample=lambda robot, rng: _step_inputs(robot),
        nominal=lambda robot: {
            DEFAULT_SET: _step_inputs(robot, fail_after),
            "cycle_start": _step_inputs(robot, fail_after, cycle_start=True),
        },
        status="status",
    )


def small_registry(*extra):
    return [registry.spec_by_name(n) for n in ("hexocp_fk", "hexocp_ik")] + list(extra)
