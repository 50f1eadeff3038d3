"""``hexocp bench [--json] [--repeat N] [--only NAME ...]``: median ns per call, side by side, and the
instructions retired per call of the C (valgrind's callgrind: deterministic on a shared machine).

The instructions per tick of every scheme (:mod:`hexocp.bench.ticks`): ordinary, cycle start and the
worst tick of a closed-loop trace (``--trace-seconds``, 60 s), against the goals of issue 24, after
the other tables (``--ticks``: that table alone; ``--no-ticks``: without it).
``--record-instructions`` measures them on the check's short trace and writes the record
``solvers/instructions.json``; ``--check-instructions`` measures them again and fails (exit 1) if
any grows by more than 10 % over its record."""

from __future__ import annotations

import json


def add_arguments(parser) -> None:
    parser.add_argument("--json", action="store_true", help="print {<case>.<implementation>: {median_ns, ...}}")
    parser.add_argument("--repeat", type=int, default=20, help="timed batches per case (default 20)")
    parser.add_argument("--only", nargs="+", default=None, metavar="NAME", help="only these registered functions")
    parser.add_argument("--no-force", action="store_true", help="leave out the force QP cases (force_qp.*)")
    parser.add_argument("--no-ocp", action="store_true", help="leave out the attitude OCP per-solve cases")
    from .simulate import add_urdf_argument

    add_urdf_argument(parser)
    parser.add_argument(
        "--no-instructions",
        action="store_true",
        help="leave out the instructions retired per call (valgrind's callgrind)",
    )
    ticks = parser.add_mutually_exclusive_group()
    ticks.add_argument("--ticks", action="store_true", help="only the instructions per tick of every scheme")
    ticks.add_argument("--no-ticks", action="store_true", help="leave out the instructions per tick of every scheme")
    ticks.add_argument(
        "--record-instructions",
        action="store_true",
        help="measure the instructions per tick on the check's trace and write solvers/instructions.json",
    )
    ticks.add_argument(
        "--check-instructions",
        action="store_true",
        help="measure them again and fail if any grows by more than 10 %% over solvers/instructions.json",
    )
    parser.add_argument(
        "--trace-seconds",
        type=float,
        default=None,
        metavar="S",
        help="closed-loop trace of the worst tick [s] (default 60; the record's for --check-instructions)",
    )


def run(args) -> int:
    from ..bench.functions import format_table
    from ..bench.functions import run as run_bench
    from ..embedded.registry import REGISTRY
    from ..exceptions import CodegenError

    if args.record_instructions or args.check_instructions:
        return _record_or_check(args)
    if args.ticks:
        return _ticks(args)
    registry = None
    if args.only:
        unknown = sorted(set(args.only) - {s.name for s in REGISTRY})
        if unknown:
            raise CodegenError(f"unknown functions {unknown}; registered: {[s.name for s in REGISTRY]}")
        registry = [s for s in REGISTRY if s.name in args.only]
    robot = None
    if args.urdf is not None:
        from ..model.robot import load_robot

        robot = load_robot(args.urdf)
    results = run_bench(repeat=args.repeat, registry=registry, instructions=not args.no_instructions, robot=robot)
    force, ocp = {}, {}
    if not args.no_force and not args.only:
        from ..bench.force_qp import run as run_force

        force = run_force()
    if not args.no_ocp and not args.only:
        ocp = _run_ocp()
    if args.json:
        print(
            json.dumps(
                {**results, **force, **{f"attitude_ocp.{k}": v for k, v in ocp.items()}}, indent=2, sort_keys=True
            )
        )
    else:
        print(format_table(results))
        if force:
            print("\nforce QP (scheme WF), walking workload, 2000 ticks: median / p99 [us], median iterations")
            for name, r in force.items():
                print(f"  {name:<24}{r['median_ns'] / 1e3:9.1f}{r['p99_ns'] / 1e3:9.1f}{r['median_iter']:7.0f}")
        for r in ocp.values():
            print()
            print(_ocp_table(r))
    if not (args.no_ticks or args.no_instructions or args.only or args.urdf):
        print()
        return _ticks(args)
    return 0


def _say(msg: str) -> None:
    import sys

    print(f"hexocp bench: {msg}", file=sys.stderr, flush=True)


def _ticks(args) -> int:
    """The instructions per tick of every scheme, on a trace of ``--trace-seconds`` (default 60 s)."""
    from ..bench import ticks

    seconds = args.trace_seconds if args.trace_seconds is not None else ticks.BENCH_SECONDS
    measured = ticks.measure(seconds, progress=_say)
    print(json.dumps(measured, indent=2, sort_keys=True) if args.json else ticks.format_table(measured))
    return 0


def _record_or_check(args) -> int:
    from ..bench import ticks

    if args.record_instructions:
        seconds = args.trace_seconds if args.trace_seconds is not None else ticks.CHECK_SECONDS
        measured = ticks.measure(seconds, progress=_say)
        print(ticks.format_table(measured))
        print(f"wrote {ticks.record(measured)}")
        return 0
    problems, measured = ticks.check(progress=_say)
    print(ticks.format_table(measured))
    if problems:
        print("instructions per tick over their record (solvers/instructions.json):\n  " + "\n  ".join(problems))
        return 1
    print(f"every count within {ticks.TOLERANCE:.0%} of its record (solvers/instructions.json)")
    return 0


def _run_ocp() -> dict:
    """The attitude OCP per solve (hexocp.bench.attitude_ocp), controller spec: the closed-loop workload
    (when MuJoCo is installed) and random cold starts."""
    import importlib.util

    from ..bench.attitude_ocp import run as run_ocp
    from ..bench.functions import _shared_cache

    workloads = ["closed-loop", "random"] if importlib.util.find_spec("mujoco") else ["random"]
    return {w: run_ocp("controller", w, cache=_shared_cache()) for w in workloads}


def _ocp_table(results) -> str:
    from ..bench.attitude_ocp import format_table as ocp_table

    return ocp_table(results)
