"""Benchmark of the closed loop: the simulator alone, the controller tick of each scheme, and whole runs.

Cases, measured side by side in one run (medians over ``--repeat`` repetitions):

* ``standing``: the MuJoCo simulation of the robot standing on flat ground, no controller
  (``Simulation.step`` + ``sensors``), as a real-time factor (simulated time / wall time);
  ``standing.soft`` and ``standing.slope`` the same on the foam and soil laws (the feet's MuJoCo
  contacts are replaced by the law, applied before each physics step);
* ``ground.apply``: one call of the soil law on the six feet (``DeformableGround.apply``, once per
  0.5 ms physics step), in microseconds of process CPU time (the machine is shared: CPU time is
  what a call costs, whatever the load);
* ``tick.<scheme>``: one controller ``step`` of each scheme on a walking trace with constant foot
  forces, in microseconds, from Python (through the generated C with ``--implementation c`` or
  ``auto``, through CasADi and Python OSQP with ``casadi``);
* ``run.<scheme>``: a closed-loop walk on ``soft`` (``hexocp.sim.closed_loop.run``), as a real-time
  factor of the whole loop, controller included, and the split of its wall time between the
  controller ticks and the rest (MuJoCo, the sensors, the metrics).

The machine is shared, so read the ratios of one run rather than absolute times.

    .venv/bin/python benchmarks/bench_sim.py [--repeat 3] [--duration 5] [--schemes WO WT ...]
        [--implementation auto|c|casadi] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

from hexocp import SENSORS, load_robot
from hexocp.sim import Simulation
from hexocp.sim.closed_loop import SCHEMES, RunSpec, make_controller, run

#: Ticks timed per repetition of a tick case (after 50 warm-up ticks).
TICKS = 1000


def standing_rtf(robot, seconds: float = 2.0, terrain: str = "flat") -> float:
    sim = Simulation(robot, terrain=terrain)
    n = int(round(seconds * 1000))
    start = time.perf_counter()
    for _ in range(n):
        sim.step(sim.J_initial)
        sim.sensors()
    return seconds / (time.perf_counter() - start)


def ground_apply_us(robot, calls: int = 5000) -> float:
    """Process CPU time of one DeformableGround.apply on the standing robot on ``slope`` [us]."""
    sim = Simulation(robot, terrain="slope")
    for _ in range(100):
        sim.step(sim.J_initial)
    apply = sim.ground.apply
    start = time.process_time()
    for _ in range(calls):
        apply()
    return 1e6 * (time.process_time() - start) / calls


def tick_us(robot, scheme: str, implementation: str) -> float:
    """Mean time of one ``step`` over TICKS walking ticks [us]."""
    ctl, _ = make_controller(robot, RunSpec(scheme=scheme, implementation=implementation))
    J = robot.J_nominal.copy()
    sensors = SENSORS.pack(
        tau=np.zeros(3), vtau=np.zeros(3), atau=np.zeros(3), J=J, foot_force=np.tile([0.0, 0.0, 8000.0], 6)
    )
    for _ in range(50):
        sensors[SENSORS.slice("J")] = np.ravel(ctl.step(sensors))
    start = time.perf_counter()
    for _ in range(TICKS):
        sensors[SENSORS.slice("J")] = np.ravel(ctl.step(sensors))
    return 1e6 * (time.perf_counter() - start) / TICKS


def run_rtf(scheme: str, duration: float, implementation: str) -> tuple[float, float]:
    """The real-time factor of one closed-loop run, and the share of its wall time in the controller ticks."""
    import hexocp.sim.closed_loop as loop

    spent = [0.0]
    make = loop.make_controller

    def timed(robot, spec):  # the run's controller, with its step timed
        ctl, impl = make(robot, spec)
        step = ctl.step

        def step_timed(sensors):
            t0 = time.perf_counter()
            out = step(sensors)
            spent[0] += time.perf_counter() - t0
            return out

        ctl.step = step_timed
        return ctl, impl

    loop.make_controller = timed
    try:
        res = run(RunSpec(scheme=scheme, terrain="soft", duration=duration, seed=0, implementation=implementation))
    finally:
        loop.make_controller = make
    return float(res.metrics["real_time_factor"]), spent[0] / res.metrics["wall_time_s"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="repetitions per case (median)")
    parser.add_argument("--duration", type=float, default=5.0, help="simulated time of each closed-loop run [s]")
    parser.add_argument("--schemes", nargs="+", default=list(SCHEMES), choices=SCHEMES)
    parser.add_argument("--implementation", default="auto", choices=("auto", "c", "casadi"), help="the ticks")
    parser.add_argument("--json", type=Path, default=None, metavar="FILE", help="also write the figures here")
    args = parser.parse_args(argv)
    robot = load_robot()
    rows: dict[str, tuple[float, str]] = {}
    rows["standing"] = (statistics.median(standing_rtf(robot) for _ in range(args.repeat)), "x real time")
    impl = args.implementation
    for terrain in ("soft", "slope"):
        value = statistics.median(standing_rtf(robot, terrain=terrain) for _ in range(args.repeat))
        rows[f"standing.{terrain}"] = (value, "x real time")
    rows["ground.apply"] = (statistics.median(ground_apply_us(robot) for _ in range(args.repeat)), "us CPU / call")
    for scheme in args.schemes:
        ticks = [tick_us(robot, scheme, impl) for _ in range(args.repeat)]
        rows[f"tick.{scheme}"] = (statistics.median(ticks), "us / tick")
    for scheme in args.schemes:
        runs = [run_rtf(scheme, args.duration, impl) for _ in range(args.repeat)]
        rows[f"run.{scheme}"] = (statistics.median(r[0] for r in runs), "x real time")
        rows[f"run.{scheme}.controller_share"] = (100 * statistics.median(r[1] for r in runs), "% of the wall time")
    width = max(map(len, rows))
    for name, (value, unit) in rows.items():
        print(f"{name:<{width}}  {value:10.2f}  {unit}")
    if args.json:
        args.json.write_text(json.dumps({k: {"median": v, "unit": u} for k, (v, u) in rows.items()}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
