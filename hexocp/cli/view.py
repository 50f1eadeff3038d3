"""``hexocp view``: MuJoCo's interactive viewer on the closed loop, in real time (needs a display)."""

from __future__ import annotations

import json

from .simulate import add_controller_arguments, gains_of


def add_arguments(parser) -> None:
    parser.add_argument("--scheme", default="WT", help="WO, WF, WV, WT, WFV or WFT (default WT)")
    parser.add_argument("--terrain", default="soft", help="flat, soft, slope or slope:DEG (default soft)")
    parser.add_argument("--preset", default="table2", help="walking preset (default table2)")
    parser.add_argument("--seed", type=int, default=0, help="terrain and noise seed (default 0)")
    parser.add_argument(
        "--T-r", dest="T_r", type=float, default=None, help="adjustment time [s] (default: the preset's)"
    )
    add_controller_arguments(parser)
    parser.add_argument("--no-noise", action="store_true", help="noise-free sensors")
    parser.add_argument("--stand", action="store_true", help="stand still (step lengths zero)")
    parser.add_argument("--speed", type=float, default=1.0, help="simulated seconds per wall second (default 1)")
    parser.add_argument(
        "--duration", type=float, default=None, help="close after this simulated time [s] (default: when closed)"
    )
    parser.add_argument("--forces", action="store_true", help="draw the foot forces as arrows")
    parser.add_argument("--json", action="store_true", help="print what ran as one JSON object")


def run(args) -> int:
    from ..sim.closed_loop import RunSpec
    from ..sim.viewer import view

    spec = RunSpec(
        scheme=args.scheme,
        terrain=args.terrain,
        preset=args.preset,
        seed=args.seed,
        noise=not args.no_noise,
        T_r=args.T_r,
        attitude=args.attitude,
        implementation=args.implementation,
        walk=not args.stand,
        variant=args.variant,
        gains=gains_of(args),
    )
    print("Space: pause / resume; Right: one tick (1 ms) when paused; Page Down: 100 ticks; close the window to quit")
    out = view(spec, speed=args.speed, duration=args.duration, forces=args.forces)
    if args.json:
        print(json.dumps(out))
    else:
        rate = out["sim_time_s"] / out["wall_s"] if out["wall_s"] > 0 else float("nan")
        print(
            f"{out['ticks']} ticks ({out['sim_time_s']:.2f} s simulated) in {out['wall_s']:.2f} s wall "
            f"({rate:.2f} x real time), {out['syncs']} viewer updates"
        )
    return 0
