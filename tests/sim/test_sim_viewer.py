"""The interactive viewer: its real-time pacing, pause and step, and a few seconds under Xvfb."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from hexocp.exceptions import InvalidInputError, RenderingError
from hexocp.sim.closed_loop import RunSpec
from hexocp.sim.viewer import KEY_PAGE_DOWN, KEY_RIGHT, KEY_SPACE, MAX_LAG, PAGE_TICKS, Pacer, view

DT = 0.001


def test_pacer_runs_in_real_time():
    pacer = Pacer(DT)
    assert pacer.ticks_due(0.0, 100.0) == 0  # the clock starts
    assert pacer.ticks_due(0.0, 100.0105) == 10  # 10.5 ms later: 10 whole ticks
    assert pacer.ticks_due(0.010, 100.0205) == 10
    assert Pacer(DT, speed=2.0).ticks_due(0.0, 5.0) == 0


def test_pacer_at_twice_real_time():
    pacer = Pacer(DT, speed=2.0)
    pacer.ticks_due(0.0, 5.0)
    assert pacer.ticks_due(0.0, 5.01025) == 20  # 20.5 ticks of simulated time


def test_pacer_pauses_steps_and_resumes_without_a_jump():
    pacer = Pacer(DT)
    pacer.ticks_due(0.0, 0.0)
    pacer.key(KEY_SPACE, 0.0, 0.0)
    assert pacer.paused and pacer.ticks_due(0.0, 10.0) == 0  # paused: the wall clock runs, nothing else
    pacer.key(KEY_RIGHT, 0.0, 10.0)
    assert pacer.ticks_due(0.0, 10.0) == 1
    assert pacer.ticks_due(0.001, 10.1) == 0  # a step is taken once
    pacer.key(KEY_PAGE_DOWN, 0.001, 10.2)
    pacer.key(KEY_RIGHT, 0.001, 10.2)
    assert pacer.ticks_due(0.001, 10.3) == PAGE_TICKS + 1
    pacer.key(KEY_SPACE, 0.102, 20.0)  # resume at 20 s wall, 0.102 s simulated
    assert not pacer.paused
    assert pacer.ticks_due(0.102, 20.0) == 0
    assert pacer.ticks_due(0.102, 20.0055) == 5


def test_pacer_falls_behind_instead_of_running_ever_further_behind():
    pacer = Pacer(DT)
    pacer.ticks_due(0.0, 0.0)
    limit = int(round(MAX_LAG / DT))
    assert pacer.ticks_due(0.0, 3.0) == limit  # 3 s behind: one update runs MAX_LAG
    t = limit * DT
    assert pacer.ticks_due(t, 3.0015) == 1  # the lag was dropped, real time goes on from there


def test_pacer_checks_its_speed():
    with pytest.raises(InvalidInputError, match="viewer speed=0 must lie within"):
        Pacer(DT, speed=0)


def test_view_without_a_display_says_what_to_do(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RenderingError, match="needs a display.*xvfb-run.*apt-get install xvfb"):
        view(RunSpec("WT", "soft"))


@pytest.mark.slow
def test_hexocp_view_runs_the_closed_loop_under_xvfb(tmp_path):
    """``hexocp view`` opens MuJoCo's passive viewer on an X server of its own (Xvfb) and runs
    2 s of WT (paper variant, C tick) on soft, then closes: every tick ran, the window was drawn
    more than once, and the controller was the one asked for."""
    pytest.importorskip("mujoco")
    xvfb = shutil.which("xvfb-run")
    if xvfb is None:
        if os.environ.get("CI"):
            pytest.fail("xvfb-run is missing: .ci/run installs Debian's xvfb")
        pytest.skip("xvfb-run is not installed (Debian: apt-get install xvfb)")
    hexocp = Path(sys.executable).with_name("hexocp")
    command = [xvfb, "-a", "-s", "-screen 0 1024x768x24", str(hexocp), "view"]
    command += ["--scheme", "WT", "--terrain", "soft", "--duration", "2", "--forces", "--json"]
    command += ["--variant", "paper", "--implementation", "c"]
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL")}
    out = subprocess.run(command, capture_output=True, text=True, timeout=600, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["ticks"] == 2000 and result["sim_time_s"] == pytest.approx(2.0)
    assert result["syncs"] >= 2 and not result["fell"]
    assert result["label"] == "WT (paper)" and result["implementation"] == "c"
