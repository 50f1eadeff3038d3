"""``hexocp bench [--json] [--repeat N] [--only NAME ...]``: median ns per call, side by side."""

from __future__ import annotations

import json


def add_arguments(parser) -> None:
    parser.add_argument("--json", action="store_true", help="print {<case>.<implementation>: {median_ns, ...}}")
    parser.add_argument("--repeat", type=int, default=20, help="timed batches per case (default 20)")
    parser.add_argument("--only", nargs="+", default=None, metavar="NAME", help="only these registered functions")


def run(args) -> int:
    from ..bench import format_table
    from ..bench import run as run_bench
    from ..codegen import REGISTRY
    from ..exceptions import CodegenError

    registry = None
    if args.only:
        unknown = sorted(set(args.only) - {s.name for s in REGISTRY})
        if unknown:
            raise CodegenError(f"unknown functions {unknown}; registered: {[s.name for s in REGISTRY]}")
        registry = [s for s in REGISTRY if s.name in args.only]
    results = run_bench(repeat=args.repeat, registry=registry)
    print(json.dumps(results, indent=2, sort_keys=True) if args.json else format_table(results))
    return 0
