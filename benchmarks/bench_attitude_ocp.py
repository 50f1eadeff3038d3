"""Benchmark of the attitude OCP (hexocp.attitude_ocp): time per solve, online against offline.

Cases (the keys of ``--json``; times in ns):

* ``hexocp_attitude_ocp.c``: the online solver (sqpmethod + qrqp) generated as C with
  :func:`hexocp.attitude_ocp.generate_c`, compiled with
  ``gcc -std=c99 -O2 -Wall -Wextra -Werror -pedantic -Wno-unused-parameter -shared -fPIC`` together
  with the hand-written harness of :func:`~hexocp.attitude_ocp.c_harness_source`, which times every
  call in C with ``clock_gettime(CLOCK_MONOTONIC)`` (no Python or ctypes in the timed region);
* ``hexocp_attitude_ocp.casadi``: the same Function in CasADi's virtual machine, called from Python
  (``time.perf_counter_ns`` around each call, so it includes the call overhead of about 10 us);
* ``hexocp_attitude_ocp.ipopt``: IPOPT (``nlpsol``) on the same NLP from Python (the solver call
  only; the parameters are prepared outside the timed region).

Every solve gets a different random state (seeded): start joints in the middle 40 % of their
ranges, attitudes within 3 deg, rates within 0.05 rad/s, accelerations within 0.2 rad/s^2,
targets within 17 deg per axis, walking at up to 0.15 m/s, T_r in [0.3, 1.5] s, and tripod,
4-, 5- and 6-leg supports; ``--hard`` adds short T_r (0.05-0.3 s) and targets up to 26 deg. Each
solve is cold (``warm = tau_ini``). Compiling the default spec takes a few minutes; ``--cache DIR``
keeps the library between runs.

    .venv/bin/python benchmarks/bench_attitude_ocp.py [--states 200] [--hard] [--cache DIR] [--json]
        [--spec default|gauss-newton|quick]

Specs: ``default`` (:class:`~hexocp.attitude_ocp.AttitudeOCPSpec`: N = 8, exact Hessian),
``gauss-newton`` (N = 8, the KS Gauss-Newton Hessian, cap 40) and ``quick`` (N = 2, Gauss-Newton,
cap 40: the spec of the default test run).
"""

from __future__ import annotations

import argparse
import ctypes
import hashlib
import json
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from hexocp import load_robot
from hexocp.attitude_ocp import (
    AttitudeOCPSpec,
    OCPState,
    c_harness_source,
    generate_c,
    ipopt_solver,
    nlp,
    online_solver_function,
    prepare_function,
)

SPECS = {
    "default": AttitudeOCPSpec(),
    "gauss-newton": AttitudeOCPSpec(hessian="gauss-newton", max_iter=40),
    "quick": AttitudeOCPSpec(N=2, hessian="gauss-newton", max_iter=40),
}
SUPPORTS = ([1, 0, 1, 0, 1, 0], [0, 1, 0, 1, 0, 1], [1, 0, 1, 1, 0, 1], [1, 1, 1, 1, 1, 0], [1] * 6)
FLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wno-unused-parameter", "-shared", "-fPIC"]


def states(robot, n: int, hard: bool, seed: int = 11) -> list[OCPState]:
    """``n`` random cycle starts (see the module docstring)."""
    rng = np.random.default_rng(seed)
    half = 0.5 * (robot.J_max - robot.J_min)
    out = []
    for k in range(n):
        J = robot.J_nominal + 0.4 * half * rng.uniform(-1, 1, (6, 3))
        tau = np.r_[0.0, rng.uniform(-0.05, 0.05, 2)]
        if hard and k % 2:
            tau_dir = tau + np.r_[rng.uniform(-0.2, 0.2), rng.uniform(-0.45, 0.45, 2)]
            T_r = rng.uniform(0.05, 0.3) if rng.uniform() < 0.5 else rng.uniform(0.3, 2.0)
        else:
            tau_dir = tau + rng.uniform(-0.3, 0.3, 3)
            T_r = rng.uniform(0.3, 1.5)
        out.append(OCPState(tau, rng.uniform(-0.05, 0.05, 3), rng.uniform(-0.2, 0.2, 3), tau_dir, J,
                            SUPPORTS[k % len(SUPPORTS)], [rng.uniform(0.0, 0.15), rng.uniform(-0.03, 0.03), 0.0],
                            T_r))
    return out


def build_library(robot, spec, cache: Path | None) -> tuple[ctypes.CDLL, float]:
    """Generate, compile (or reuse from ``cache``) and load the C; returns (library, build seconds)."""
    gcc = shutil.which("gcc")
    if gcc is None:
        raise SystemExit("gcc not found")
    tmp = Path(tempfile.mkdtemp(prefix="hexocp-ocp-bench-"))
    t0 = time.perf_counter()
    src, hdr = generate_c(robot, spec, tmp)
    harness = tmp / "harness.c"
    harness.write_text(c_harness_source(hdr.name))
    key = hashlib.sha256(src.read_bytes() + harness.read_bytes() + " ".join(FLAGS).encode()).hexdigest()[:16]
    lib = (cache or tmp) / f"attitude_ocp-{key}.so"
    if not lib.is_file():
        lib.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run([gcc, *FLAGS, str(src), str(harness), "-o", str(lib), "-lm"], check=True)
    cdll = ctypes.CDLL(str(lib))
    cdll.attitude_ocp_batch.restype = ctypes.c_int
    shutil.rmtree(tmp, ignore_errors=True)  # a loaded library stays mapped
    return cdll, time.perf_counter() - t0


def run_c(cdll, spec, sts) -> tuple[np.ndarray, np.ndarray]:
    packed = np.concatenate([np.r_[np.concatenate([np.ravel(a) for a in st.args()]),
                                   np.r_[st.tau_ini, st.T_r][: spec.n_x]] for st in sts])
    out = np.zeros(6 * len(sts))
    ns = np.zeros(len(sts), dtype=np.int64)
    D = ctypes.POINTER(ctypes.c_double)
    rc = cdll.attitude_ocp_batch(len(sts), spec.n_x, packed.ctypes.data_as(D), out.ctypes.data_as(D),
                                 ns.ctypes.data_as(ctypes.POINTER(ctypes.c_longlong)))
    if rc != 0:
        raise SystemExit(f"attitude_ocp_batch returned {rc}")
    return out.reshape(-1, 6), ns


def run_casadi(robot, spec, sts):
    f = online_solver_function(robot, spec)
    args = [(*st.args(), np.r_[st.tau_ini, st.T_r][: spec.n_x]) for st in sts]
    f(*args[0])
    ns, out = np.empty(len(sts), dtype=np.int64), []
    for k, a in enumerate(args):
        t0 = time.perf_counter_ns()
        r = f(*a)
        ns[k] = time.perf_counter_ns() - t0
        out.append(np.concatenate([np.asarray(v, dtype=float).ravel() for v in r]))
    return np.array(out), ns


def run_ipopt(robot, spec, sts):
    solver, prep = ipopt_solver(robot, spec), prepare_function(robot, spec)
    _, lbg, ubg = nlp(robot, spec)
    ns, out = np.empty(len(sts), dtype=np.int64), []
    for k, st in enumerate(sts):
        p, lbx, ubx, x0, pre, _, _ = prep(*st.args(), np.r_[st.tau_ini, st.T_r][: spec.n_x])
        t0 = time.perf_counter_ns()
        r = solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        ns[k] = time.perf_counter_ns() - t0
        stats = solver.stats()
        x = np.asarray(r["x"]).ravel()
        out.append(np.r_[x[:3], x[3] if spec.free_T_r else st.T_r, 0.0 if stats["success"] else 1.0,
                         stats["iter_count"]])
    return np.array(out), ns


def summary(ns, out) -> dict:
    return {
        "median_ns": int(np.median(ns)),
        "p90_ns": int(np.percentile(ns, 90)),
        "max_ns": int(ns.max()),
        "solves": int(len(ns)),
        "ok": int(np.sum(out[:, 4] == 0)),
        "iterations_median": float(np.median(out[:, 5])),
        "iterations_max": int(out[:, 5].max()),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=200, help="random states (default: 200)")
    parser.add_argument("--spec", choices=sorted(SPECS), default="default", help="OCP spec (default: default)")
    parser.add_argument("--hard", action="store_true", help="half of the states hard (short T_r, large targets)")
    parser.add_argument("--cache", type=Path, default=None, help="directory that keeps the compiled library")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)

    robot = load_robot()
    spec = SPECS[args.spec]
    sts = states(robot, args.states, args.hard)
    cdll, t_build = build_library(robot, spec, args.cache)
    out_c, ns_c = run_c(cdll, spec, sts)
    out_ca, ns_ca = run_casadi(robot, spec, sts)
    out_ip, ns_ip = run_ipopt(robot, spec, sts)
    both = (out_c[:, 4] == 0) & (out_ip[:, 4] == 0)
    diff = float(np.abs(out_c[both, :3] - out_ip[both, :3]).max()) if both.any() else float("nan")
    results = {
        "hexocp_attitude_ocp.c": summary(ns_c, out_c),
        "hexocp_attitude_ocp.casadi": summary(ns_ca, out_ca),
        "hexocp_attitude_ocp.ipopt": summary(ns_ip, out_ip),
        "c_vs_ipopt_max_abs_tau_end_rad": diff,
        "c_vs_casadi_max_abs": float(np.abs(out_c - out_ca).max()),
        "spec": {"name": args.spec, "N": spec.N, "hessian": spec.hessian, "max_iter": spec.max_iter,
                 "aggregation": spec.aggregation, "n_g": spec.n_g, "free_T_r": spec.free_T_r},
        "states": {"count": args.states, "hard": args.hard},
        "build_s": t_build,
        "n_instructions": int(online_solver_function(robot, spec).n_instructions()),
    }
    if args.json:
        print(json.dumps(results, indent=2))
        return 0
    print(f"attitude OCP, spec {args.spec!r} (N={spec.N}, {spec.hessian} Hessian, {spec.n_g} KS rows, "
          f"cap {spec.max_iter}), {args.states} random {'hard ' if args.hard else ''}states, cold starts")
    print(f"{'case':<28} {'median [us]':>12} {'p90 [us]':>10} {'max [us]':>10} {'ok':>5} {'iter med':>9} {'max':>4}")
    for name in ("hexocp_attitude_ocp.c", "hexocp_attitude_ocp.casadi", "hexocp_attitude_ocp.ipopt"):
        r = results[name]
        print(f"{name:<28} {r['median_ns'] / 1e3:>12.1f} {r['p90_ns'] / 1e3:>10.1f} {r['max_ns'] / 1e3:>10.1f} "
              f"{r['ok']:>5} {r['iterations_median']:>9.1f} {r['iterations_max']:>4}")
    print(f"C vs IPOPT max |d tau_end| {diff:.2e} rad (both ok); C vs CasADi max |d| "
          f"{results['c_vs_casadi_max_abs']:.2e}; build {t_build:.0f} s")
    print("C: timed in C per call (clock_gettime); CasADi and IPOPT: perf_counter_ns around the Python call")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
