"""``hexocp codegen [--out DIR] [--check] [--sizes]``: write the embedded C, or check that it is fresh.

``--sizes`` builds the generated folder for a Cortex-M7 and writes (with ``--check``: compares)
its ``sizes.json``, the flash and RAM of every tick (:mod:`hexocp.embedded.targets`).
"""

from __future__ import annotations

import sys
from pathlib import Path


def add_arguments(parser) -> None:
    parser.add_argument("--out", default=None, help="output folder (default: solvers/ next to robot_description/)")
    parser.add_argument(
        "--check",
        action="store_true",
        help="regenerate into a temporary folder and compare byte for byte; exit 1 listing the stale files",
    )
    parser.add_argument("--urdf", default=None, help="URDF file (default: the packaged hexapod.urdf)")
    parser.add_argument(
        "--sizes",
        action="store_true",
        help="build for a Cortex-M7 (arm-none-eabi-gcc) and write, or with --check compare, sizes.json",
    )


def run(args) -> int:
    from ..embedded.codegen import check, default_dir, generate
    from ..model.robot import load_robot

    out = Path(args.out) if args.out else default_dir()
    if args.sizes:
        return _sizes(out, args.check)
    robot = load_robot(args.urdf)
    if args.check:
        stale = check(out, robot)
        if stale:
            print(f"hexocp codegen: {out} is stale; regenerate with `hexocp codegen --out {out}`:", file=sys.stderr)
            for rel in stale:
                print(f"  {rel}", file=sys.stderr)
            return 1
        print(f"{out}: up to date")
        return 0
    paths = generate(out, robot)
    for path in paths:
        print(path.relative_to(out))
    print(f"wrote {len(paths)} files to {out}")
    return 0


def _sizes(out: Path, check: bool) -> int:
    from ..embedded.build import build_dir
    from ..embedded.targets import SIZES_FILE, check_sizes, write_sizes

    cache = build_dir(out) / "cortex-m7"
    if check:
        if not check_sizes(out, cache):
            print(
                f"hexocp codegen: {out / SIZES_FILE} is stale; regenerate with `hexocp codegen --sizes`",
                file=sys.stderr,
            )
            return 1
        print(f"{out / SIZES_FILE}: up to date")
        return 0
    print(f"wrote {write_sizes(out, cache)}")
    return 0
