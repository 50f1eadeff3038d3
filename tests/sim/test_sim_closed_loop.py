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
    with pytest.raises(InvalidInputError, match="Stage 1 of WT only; scheme 'WFT'"):
        RunSpec(scheme="WFT", attitude="ocp")
    with pytest.raises(InvalidInputError, match=r"tau_dir_deg = \(0, 95, 0\)"):
        RunSpec(tau_dir_deg=(0, 95, 0))
    assert RunSpec(attitude="ocp", tau_dir_deg=(0, 8, 0)).label() == "WT (hexocp) ocp goal=0,8,0"
    assert RunSpec(variant="paper", rules=(("search_depth", 0.06),)).label() == "WT (paper) search_depth=0.06"
    with pytest.raises(InvalidInputError, match="is not one of"):
        RunSpec(variant="published")
    with pytest.raises(InvalidInputError, match="not rule parameters"):
        RunSpec(rules=(("T_r", 1.0),))


def test_simulate_ocp_reports_its_solves(capsys):
    """Stage 1 ocp in the closed loop: every cycle start solved on flat ground, and reported."""
    assert (
        main(["simulate", "--scheme", "WT", "--attitude", "ocp", "--terrain", "flat", "--duration", "3", "--json"]) == 0
    )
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
    assert out["variant"] == "hexocp" and out["cycle_starts"] >= 3


@pytest.mark.parametrize("variant", ["paper", "hexocp"])
def test_simulate_cli_json_reports_variant_and_cycle_starts(capsys, variant):
    """Standing 3 s on flat ground with T_r = 1.1 s: the paper variant starts its cycles at 0, 1.101
    and 2.202 s only; the hexocp variant also restarts on the drifts of the first second, while the
    contacts settle."""
    args = ["simulate", "--scheme", "WT", "--terrain", "flat", "--duration", "3", "--stand", "--json"]
    assert main([*args, "--variant", variant]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["variant"] == variant
    if variant == "paper":
        assert out["cycle_starts"] == 3
    else:
        assert out["cycle_starts"] > 3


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
    """Fixed soft-terrain seed, 60 s of Table 2 walking: WT has smaller max |TE| of pitch and roll than WO.

    60 s, not 20 s: on the foam law WO's first 20 s of seed 0 tilt it by 0.13 deg of roll, less
    than WT's 0.19 deg; its larger tilts come later (1.19 deg over 60 s, WT 0.44 deg)."""
    out = {s: run(RunSpec(scheme=s, terrain="soft", duration=60.0, seed=0)).metrics for s in ("WO", "WT")}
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


def test_recorded_run_traces(robot):
    """A recorded 2.5 s WT run (as the experiments record): the attitude from t = 0 (2501
    samples), leg 1's commanded foot and the status once per tick (2500), all finite."""
    res = run(RunSpec(scheme="WT", terrain="flat", duration=2.5, walk=False), robot=robot, record=True)
    tr = res.traces
    n = 2500
    assert len(tr["time"]) == n + 1 and tr["foot1_C"].shape == (n, 3) and tr["status"].shape == (n,)
    assert np.all(np.isfinite(tr["pitch"])) and np.all(np.isfinite(tr["roll"]))
    # stepping in place (walk=False): leg 1 swings from t = 0 to 5 s, so it keeps its x, y within
    # 2 cm and rises toward its step height h = 0.2 m by t = 2.5 s, mid-swing
    P0 = robot.fk(robot.J_nominal)[0]
    np.testing.assert_allclose(tr["foot1_C"][:, :2], np.broadcast_to(P0[:2], (n, 2)), atol=2e-2)
    rise = tr["foot1_C"][:, 2] - P0[2]
    assert rise.min() > -0.02 and 0.1 < rise.max() < 0.22
