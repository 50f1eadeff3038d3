"""``hexocp experiment table3|table4|table6|ocp|ablation``: the paper's experiment grids in simulation.

``ocp`` compares WT's Stage 1 ``paper`` with ``ocp`` (hexocp.stage1.attitude_ocp); ``ablation`` runs WT
in the ``paper`` variant with each hexocp addition alone, see hexocp.sim.experiments. Tables 3, 4
and 6 run each scheme in the variants of ``--variant`` (default both: "WT (paper)", "WT (hexocp)").
"""

from __future__ import annotations


def add_arguments(parser) -> None:
    from ..sim.experiments import EXPERIMENTS, VARIANT_CHOICES

    parser.add_argument(
        "name",
        choices=EXPERIMENTS,
        help="a table of the paper, ocp (Stage 1 paper vs OCP) or ablation (WT's additions)",
    )
    parser.add_argument(
        "--variant",
        choices=VARIANT_CHOICES,
        default="both",
        help="tables 3, 4, 6: rows of the method as published (paper), with hexocp's rules (hexocp), or both (default)",
    )
    parser.add_argument("--seeds", type=int, default=5, help="seeds per row (default 5)")
    parser.add_argument("--duration", type=float, default=60.0, help="simulated time per run [s] (default 60)")
    parser.add_argument("--processes", type=int, default=None, help="parallel runs (default: the number of cores)")
    parser.add_argument("--out", default="out", help="folder for the JSON, the table and the figures (default out/)")
    parser.add_argument("--no-noise", action="store_true", help="noise-free sensors")
    parser.add_argument(
        "--video", default=None, metavar="DIR", help="record videos of chosen runs into DIR (needs hexocp[video])"
    )
    parser.add_argument(
        "--video-rows", nargs="+", default=None, metavar="LABEL", help="rows to record (default: every row)"
    )
    parser.add_argument("--video-seed", type=int, default=0, help="seed of the recorded runs (default 0)")
    parser.add_argument("--video-size", default=None, metavar="WxH", help="frame size in pixels (default 1280x720)")
    parser.add_argument("--video-forces", action="store_true", help="draw the foot forces as arrows")
    parser.add_argument("--video-shadows", action="store_true", help="shadows in the videos (3x the drawing time)")


def run(args) -> int:
    from ..exceptions import InvalidInputError
    from ..sim.experiments import run_experiment, write
    from ..sim.video import parse_size

    if args.video is None and (args.video_size is not None or args.video_forces or args.video_shadows):
        raise InvalidInputError("--video-size, --video-forces and --video-shadows need --video DIR")
    result = run_experiment(
        args.name,
        seeds=args.seeds,
        duration=args.duration,
        processes=args.processes,
        noise=not args.no_noise,
        variant=args.variant,
        video_dir=args.video,
        video_rows=args.video_rows,
        video_seed=args.video_seed,
        video_size=parse_size(args.video_size) if args.video_size is not None else None,
        video_forces=args.video_forces,
        video_shadows=args.video_shadows,
    )
    print(result.table())
    for path in write(result, args.out):
        print(f"wrote {path}")
    for runs in result.results.values():
        for r in runs:
            if "video_path" in r.metrics:
                print(f"wrote {r.metrics['video_path']} ({r.metrics['video_frames']} frames)")
    return 0
