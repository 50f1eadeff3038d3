"""The llvm-cov coverage of the generated C under the libFuzzer seed corpus.

The harness ``tests/fuzz_controller.c`` of a generated folder (default ``solvers/``) is built with
``-DHEXOCP_FUZZ_REPLAY`` (a program that runs each input file once, without libFuzzer) and clang's
source-based coverage (``-fprofile-instr-generate -fcoverage-mapping``, ``-O1``) on the library
and the harness; it runs every file of the corpus (default ``tests/embedded/fuzz_corpus/``), and
``llvm-profdata`` / ``llvm-cov export -summary-only`` give the line, region and branch coverage of
each source, summed per flags group of the manifest (``generated``: the CasADi ticks and
sub-functions and the force QP's data; ``strict``: the typed API, the composed force ticks and the
force QP's solve; ``osqp``: OSQP's sources)::

    PYTHONPATH=. python scripts/fuzz_coverage.py [--corpus DIR] [--solvers DIR] [--files] [--json]

The build goes to ``<solvers>/build/fuzz-coverage/`` (objects cached by content). Not a test: it
takes minutes (the coverage build of the library).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from hexocp.embedded import build, targets

ROOT = Path(__file__).resolve().parent.parent
COVERAGE_FLAGS = ("-fprofile-instr-generate", "-fcoverage-mapping", "-DHEXOCP_FUZZ_REPLAY")
KINDS = ("lines", "regions", "branches", "functions")


def _tool(*names: str) -> str:
    for name in names:
        path = shutil.which(name)
        if path:
            return path
    sys.exit(f"{names[0]} not found (apt-get install clang llvm)")


def coverage(solvers: Path, corpus: Path, out: Path) -> dict:
    """``{"groups": {group: {kind: {covered, count, percent}}}, "files": {path: ...}, "inputs": n}``."""
    clang = _tool("clang", "clang-14")
    profdata = _tool("llvm-profdata", "llvm-profdata-14")
    cov = _tool("llvm-cov", "llvm-cov-14")
    exe = targets.build_programs(
        solvers, out, [clang], opt="-O1", flags=COVERAGE_FLAGS, programs=("tests/fuzz_controller.c",)
    )["tests/fuzz_controller.c"]
    inputs = sorted(p for p in corpus.iterdir() if p.is_file())
    raw, merged = out / "corpus.profraw", out / "corpus.profdata"
    env = {**os.environ, "LLVM_PROFILE_FILE": str(raw)}
    subprocess.run([str(exe), *map(str, inputs)], check=True, env=env, stdout=subprocess.DEVNULL)
    subprocess.run([profdata, "merge", "-sparse", str(raw), "-o", str(merged)], check=True)
    report = json.loads(
        subprocess.run(
            [cov, "export", "-summary-only", f"-instr-profile={merged}", str(exe)],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    )
    group_of = {(solvers / s["path"]).resolve(): s["flags"] for s in build.read_manifest(solvers)["sources"]}
    files, groups = {}, {}
    for f in report["data"][0]["files"]:
        path = Path(f["filename"])
        path = (path if path.is_absolute() else solvers / path).resolve()
        group = group_of.get(path)
        if group is None:  # the harness, the headers
            continue
        rel = path.relative_to(solvers.resolve()).as_posix()
        files[rel] = {k: {"covered": f["summary"][k]["covered"], "count": f["summary"][k]["count"]} for k in KINDS}
        g = groups.setdefault(group, {k: {"covered": 0, "count": 0} for k in KINDS})
        for k in KINDS:
            g[k]["covered"] += files[rel][k]["covered"]
            g[k]["count"] += files[rel][k]["count"]
    total = {k: {"covered": sum(g[k]["covered"] for g in groups.values()),
                 "count": sum(g[k]["count"] for g in groups.values())} for k in KINDS}  # fmt: skip
    for entry in (*files.values(), *groups.values(), total):
        for k in KINDS:
            entry[k]["percent"] = round(100.0 * entry[k]["covered"] / max(1, entry[k]["count"]), 1)
    return {"inputs": len(inputs), "groups": groups, "total": total, "files": files}


def _row(name: str, entry: dict) -> str:
    cells = [f"{entry[k]['percent']:.1f} % ({entry[k]['covered']}/{entry[k]['count']})" for k in KINDS]
    return f"| {name} | " + " | ".join(cells) + " |"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--corpus", type=Path, default=ROOT / "tests" / "embedded" / "fuzz_corpus")
    ap.add_argument("--solvers", type=Path, default=build.default_dir())
    ap.add_argument("--files", action="store_true", help="also a row per source file")
    ap.add_argument("--json", action="store_true", help="the whole report as JSON")
    args = ap.parse_args(argv)
    result = coverage(args.solvers, args.corpus, build.build_dir(args.solvers) / "fuzz-coverage")
    if args.json:
        print(json.dumps(result, indent=1, sort_keys=True))
        return
    print(f"{result['inputs']} inputs of {args.corpus}")
    print("| sources | " + " | ".join(KINDS) + " |")
    print("| --- |" + " ---: |" * len(KINDS))
    for group in sorted(result["groups"]):
        print(_row(f"`{group}`", result["groups"][group]))
    print(_row("all", result["total"]))
    if args.files:
        for rel in sorted(result["files"], key=lambda r: result["files"][r]["regions"]["percent"]):
            print(_row(f"`{rel}`", result["files"][rel]))


if __name__ == "__main__":
    main()
