"""``hexocp demo``: the Quick start's main job.

1. the robot model read from the URDF, and a forward/inverse kinematics example;
2. the embedded C: checks that ``solvers/`` is what ``hexocp codegen`` generates from the URDF,
   compiles it (cached in ``solvers/build/``), builds the example ``main.c`` and runs it (the WT
   tick over a sensor trace; it exits non-zero on a bad status);
3. a short closed-loop comparison of WO and WT on the soft terrain in MuJoCo (Table 2 preset),
   printed as the paper's table, with the pitch/roll plot written to ``out/``.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np


def add_arguments(parser) -> None:
    parser.add_argument("--urdf", default=None, help="URDF file (default: the packaged hexapod.urdf)")
    parser.add_argument("--duration", type=float, default=20.0, help="simulated time of each run [s] (default 20)")
    parser.add_argument("--seed", type=int, default=0, help="soft-terrain seed (default 0)")
    parser.add_argument("--out", default="out", help="folder for the plot (default out/)")
    parser.add_argument("--skip-sim", action="store_true", help="stop after the embedded C")


def _kinematics(robot) -> None:
    from .info import format_table

    print("== 1. the robot, as read from the URDF (hexocp info) ==")
    print(format_table(robot.summary()))
    J = robot.J_nominal.copy()
    J[0] = [0.05, 0.20, np.radians(10.0)]
    P = robot.fk(J)
    with np.printoptions(precision=4, suppress=True):
        print("\nFK / IK (Eq. 1, corrected Eq. 2): J(leg 1) =", J[0], "[m, m, rad] -> P =", P[0], "[m in C]")
    print(f"  max |ik(fk(J)) - J| = {np.max(np.abs(robot.ik(P) - J)):.2e}")


def _embedded() -> None:
    from ..embedded import build, codegen, loader, targets

    print("\n== 2. the embedded C (solvers/) ==")
    stale = codegen.check()
    if stale:
        print(f"  solvers/ is stale ({len(stale)} files): regenerating with hexocp codegen")
        codegen.generate()
    else:
        print("  solvers/ is exactly what `hexocp codegen` generates from the URDF")
    directory = build.default_dir()
    print("  compiling solvers/ (one object per source, cached in solvers/build/) ...")
    exes = targets.build_programs(
        directory, build.build_dir(directory), build.require_compiler(), programs=("example/main.c",)
    )
    lib = loader.load(directory)
    example = exes["example/main.c"]
    out = subprocess.run([str(example)], capture_output=True, text=True)
    print("  " + "\n  ".join(out.stdout.strip().splitlines()[-12:]))
    print(f"  example exit code {out.returncode} ({'ok' if out.returncode == 0 else 'bad status'})")
    print(f"  {lib!r}")
    if out.returncode != 0:
        raise SystemExit(out.returncode)


def _comparison(duration: float, seed: int, out_dir: str) -> None:
    from ..sim.closed_loop import RunSpec, run
    from ..sim.plots import plot_attitudes

    print(
        f"\n== 3. WO against WT, hexocp variant, on the soft terrain (MuJoCo, Table 2 preset, {duration:g} s, "
        f"seed {seed}) =="
    )
    results = {
        s: run(RunSpec(scheme=s, terrain="soft", duration=duration, seed=seed), record=True) for s in ("WO", "WT")
    }
    print(
        f"{'scheme':<13}{'pitch max|TE|':>15}{'pitch std':>11}{'roll max|TE|':>14}{'roll std':>10}  [deg]   fell  RTF"
    )
    for s, r in results.items():
        m = r.metrics
        print(
            f"{s + ' (hexocp)':<13}{m['pitch.max_abs_te_deg']:15.3f}{m['pitch.std_deg']:11.3f}"
            f"{m['roll.max_abs_te_deg']:14.3f}"
            f"{m['roll.std_deg']:10.3f}          {str(m['fell']):5} {m['real_time_factor']:.1f}x ({r.implementation})"
        )
    wo, wt = results["WO"].metrics, results["WT"].metrics
    for key in ("pitch.max_abs_te_deg", "pitch.std_deg", "roll.max_abs_te_deg", "roll.std_deg"):
        change = 100 * (wt[key] / wo[key] - 1)
        word = "below" if change < 0 else "above"
        print(f"  WT (hexocp) vs WO (hexocp), {key}: {abs(change):.0f} % {word} WO")
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    path = plot_attitudes(results, Path(out_dir) / "demo_soft_wo_wt.png", title="WO vs WT on soft terrain")
    print(f"  wrote {path}")


def run(args) -> int:
    from ..model.robot import load_robot

    robot = load_robot(args.urdf)
    _kinematics(robot)
    _embedded()
    if not args.skip_sim:
        _comparison(args.duration, args.seed, args.out)
    return 0
