"""Closed-loop smoke tests: the controller (generated C when it builds) driving the MuJoCo robot."""

import json

import numpy as np
import pytest

pytest.importorskip("mujoco", reason="the sim extra (mujoco) is not installed")

from hexocp.cli import main  # noqa: E402
from hexocp.exceptions import InvalidInputError  # noqa: E402
from hexocp.sim.closed_loop import RunSpec, run  # noqa: E402


def test_runspec_validation():
    with pytest.raises(InvalidInputError, match="scheme 'WX'"):
        RunSpec(scheme="WX")
    with pytest.raises(InvalidInputError, match="must exceed the settle time"):
        RunSpec(duration=1.0)
    with pytest.raises(InvalidInputError, match="attitude 'best'"):
        RunSpec(attitude="best")
    with pytest.raises(InvalidInputError, match="Stage 1 of WT; scheme 'WFT'"):
        RunSpec(scheme="WFT", attitude="ocp")
    with pytest.raises(InvalidInputError, match=r"tau_dir_deg = \(0, 95, 0\)"):
        RunSpec(tau_dir_deg=(0, 95, 0))
    assert RunSpec(attitude="ocp", tau_dir_deg=(0, 8, 0)).label() == "WT ocp goal=0,8,0"


def test_simulate_ocp_reports_its_solves(capsys):
    """Stage 1 ocp in the closed loop: every cycle start solved on flat ground, and reported."""
    assert main(["simulate", "--scheme", "WT", "--attitude", "ocp", "--terrain", "flat", "--duration", "3",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["attitude"] == "ocp"
    assert out["ocp"]["cycles"] >= 3 and out["ocp"]["solved"] == out["ocp"]["cycles"]
    assert out["pitch.max_abs_te_deg"] < 0.1 and not out["fell"]


def test_simulate_cli_json(capsys):
    assert main(["simulate", "--scheme", "WT", "--terrain", "flat", "--duration", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in (
        "pitch.max_abs_te_deg",
        "pitch.std_deg",
        "roll.max_abs_te_deg",
        "roll.std_deg",
        "fell",
        "joint_limit_violations",
        "real_time_factor",
    ):
        assert key in out
    assert out["fell"] is False and out["joint_limit_violations"] == 0
    assert np.isfinite(out["real_time_factor"]) and out["real_time_factor"] > 0


@pytest.mark.slow
@pytest.mark.parametrize("scheme", ["WO", "WT"])
def test_standing_on_flat_holds_attitude(scheme):
    """Standing on flat ground (noisy sensors) holds pitch and roll within 0.1 deg."""
    res = run(RunSpec(scheme=scheme, terrain="flat", duration=10.0, walk=False))
    m = res.metrics
    assert m["pitch.max_abs_te_deg"] < 0.1 and m["roll.max_abs_te_deg"] < 0.1, m
    assert not m["fell"] and m["joint_limit_violations"] == 0


@pytest.mark.slow
def test_wt_beats_wo_on_soft_terrain(capsys):
    """Fixed soft-terrain seed, 20 s of Table 2 walking: WT has smaller max |TE| of pitch and roll than WO."""
    out = {s: run(RunSpec(scheme=s, terrain="soft", duration=20.0, seed=0)).metrics for s in ("WO", "WT")}
    with capsys.disabled():
        for s, m in out.items():
            print(
                f"\n{s}: pitch {m['pitch.max_abs_te_deg']:.3f}/{m['pitch.std_deg']:.3f} "
                f"roll {m['roll.max_abs_te_deg']:.3f}/{m['roll.std_deg']:.3f} deg (max |TE| / std)"
            )
    for axis in ("pitch", "roll"):
        assert out["WT"][f"{axis}.max_abs_te_deg"] < out["WO"][f"{axis}.max_abs_te_deg"]
    assert not out["WT"]["fell"] and out["WT"]["joint_limit_violations"] == 0


def test_leg1_trace_is_the_fk_of_each_tick(robot, rng):
    """The recorded leg-1 trace (Fig. 16), computed after the run by a mapped FK, equals
    Robot.fk (Pinocchio-checked Eq. 1) tick by tick, to 1e-12 m."""
    from hexocp.sim.closed_loop import _leg1_feet

    J = robot.J_nominal.ravel() + 0.02 * rng.standard_normal((40, 18))
    expected = np.array([robot.fk(j)[0] for j in J])
    np.testing.assert_allclose(_leg1_feet(robot, J), expected, atol=1e-12)
    assert _leg1_feet(robot, J[:0]).shape == (0, 3)
