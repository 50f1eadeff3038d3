"""The walking OCP's re-plan as standalone C, its workloads, and its benchmark (issue 26, phase 1).

The product build of the re-plan will be a registry entry of ``solvers/``; this module
generates the same :func:`hexocp.mpc.walking_solvers.online_solver_function` into a folder of its
own (never ``solvers/``), with a hand-written C harness that times each call in C, and counts its
instructions with valgrind's callgrind.

Cases of :func:`run` (times in ns):

* ``walking_ocp.c``: the online Function generated as C (CodeGenerator, the options of
  :data:`hexocp.embedded.options.CODEGEN_OPTIONS`), compiled with
  ``gcc -std=c99 -O2 -Wall -Wextra -Werror -pedantic -Wno-unused-parameter`` with the harness of
  :func:`harness_source`, which times every call with ``clock_gettime(CLOCK_MONOTONIC)``: no
  Python or ctypes in the timed region;
* ``walking_ocp.nlpsol``: CasADi's sqpmethod + qrqp as an nlpsol, from Python, on the same NLP
  with the same warm start and iteration cap (:func:`hexocp.mpc.walking_solvers.sqp_solver`; the
  preparation of the NLP's parameters is outside the timed region);
* ``walking_ocp.ipopt``: IPOPT on the same NLP from Python, from the same start (offline).

Workloads (:data:`WORKLOADS`):

* ``closed-loop``: states recorded at 100 Hz from closed-loop MuJoCo runs of WT (the hexocp
  variant, Table 2 on ``soft`` and Table 5 on ``slope``; :func:`closed_loop_states`), re-planned in
  sequence, each warm-started from the last plan (the real-time iteration's workload);
* ``random``: independent states of :func:`hexocp.mpc.walking_states.random_state`, cold.
"""

from __future__ import annotations

import ctypes
import hashlib
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from ..embedded.attitude_ocp_c import write_function_c
from ..embedded.options import GENERATED_EXTRA_FLAGS, STRICT_FLAGS
from ..exceptions import CodegenError
from ..mpc.walking_ocp import N_PLAN, WalkingOCPSpec, WalkingOCPStatus, nlp_functions, prepare_function
from ..mpc.walking_solvers import bounds, ipopt_solver, online_solver_function, sqp_solver
from ..mpc.walking_states import WalkingState, random_state
from .callgrind import dump_total

WORKLOADS = ("closed-loop", "random")
#: Flags of the generated source and the harness (the harness is hand-written: strict as it is).
FLAGS = ["-O2", *STRICT_FLAGS, *GENERATED_EXTRA_FLAGS]
#: Words of heap management that must not appear in the generated C.
HEAP_WORDS = ("malloc", "calloc", "realloc", "free")
#: The simulated runs of the closed-loop workload: (terrain, preset, seed).
CLOSED_LOOP_RUNS = (("soft", "table2", 0), ("slope", "table5", 0))
#: Re-plan period of the closed-loop workload [s] (100 Hz).
REPLAN_PERIOD = 0.01
#: Cortex-M7 estimate: cycles per x86 instruction of this code (scalar double arithmetic, branches,
#: no SIMD; the M7 is dual-issue with a double-precision FPU, but its divisions and square roots
#: take 15-30 cycles and its flash wait states slow the loads) [-]. A stated assumption, not a
#: measurement.
M7_CYCLES_PER_INSTRUCTION = 1.5
M7_HZ = 600e6


# ---------------------------------------------------------------------------------------------
# C generation and the harness
# ---------------------------------------------------------------------------------------------


def generate_c(robot, spec: WalkingOCPSpec, directory, lib_name: str = "walking_ocp_gen") -> tuple[Path, Path]:
    """Write the online re-plan as ``<lib_name>.c`` / ``.h`` into ``directory``; the C function is
    named ``walking_ocp``. Returns ``(source, header)``."""
    return write_function_c(online_solver_function(robot, spec), directory, lib_name)


def harness_source(header: str, function: str = "walking_ocp") -> str:
    """Hand-written C (strict flags) that calls ``function`` on a batch and times each call.

    ``int walk_batch(int n, const double* in, double* out, long long* ns)``: ``in`` holds n records
    of the function's inputs (dense, in order), ``out`` receives n records of its outputs, ``ns``
    the CLOCK_MONOTONIC time of each call [ns]. The work vectors are static (sized from
    ``*_work``). Returns 0, -1 if the work sizes exceed the static buffers, or the first nonzero
    return code. With ``-DWALK_CALLGRIND``, ``main(argc, argv)`` reads ``n`` records from the file
    ``argv[1]`` and calls the function on each with callgrind's collection on, one dump per call.
    """
    return f"""#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "{header}"
#ifdef WALK_CALLGRIND
#include <valgrind/callgrind.h>
#endif

#define ARG_MAX 512
#define RES_MAX 512
#define IW_MAX 65536
#define W_MAX 1048576

static const casadi_real* walk_arg[ARG_MAX];
static casadi_real* walk_res[RES_MAX];
static casadi_int walk_iw[IW_MAX];
static casadi_real walk_w[W_MAX];

/* nonzeros of a CasADi sparsity array: [nrow, ncol, 1] for a dense matrix, else the column
   offsets [nrow, ncol, colind[0] = 0, ..., colind[ncol] = nnz, rows...] */
static long walk_nnz(const casadi_int* sp) {{
  return sp[2] == 1 ? (long) sp[0] * (long) sp[1] : (long) sp[2 + sp[1]];
}}

long walk_record_in(void) {{
  long k, n = 0;
  for (k = 0; k < {function}_n_in(); ++k) n += walk_nnz({function}_sparsity_in(k));
  return n;
}}

long walk_record_out(void) {{
  long k, n = 0;
  for (k = 0; k < {function}_n_out(); ++k) n += walk_nnz({function}_sparsity_out(k));
  return n;
}}

static int walk_setup(void) {{
  casadi_int sz_arg, sz_res, sz_iw, sz_w;
  if ({function}_work(&sz_arg, &sz_res, &sz_iw, &sz_w)) return -1;
  if (sz_arg > ARG_MAX || sz_res > RES_MAX || sz_iw > IW_MAX || sz_w > W_MAX) return -1;
  return 0;
}}

static void walk_point(const double* in, double* out) {{
  long k, off = 0;
  for (k = 0; k < {function}_n_in(); ++k) {{
    walk_arg[k] = in + off;
    off += walk_nnz({function}_sparsity_in(k));
  }}
  off = 0;
  for (k = 0; k < {function}_n_out(); ++k) {{
    walk_res[k] = out + off;
    off += walk_nnz({function}_sparsity_out(k));
  }}
}}

int walk_batch(int n, const double* in, double* out, long long* ns) {{
  long rin = walk_record_in(), rout = walk_record_out();
  int k, flag;
  struct timespec t0, t1;
  if (walk_setup()) return -1;
  for (k = 0; k < n; ++k) {{
    walk_point(in + k * rin, out + k * rout);
    clock_gettime(CLOCK_MONOTONIC, &t0);
    flag = {function}(walk_arg, walk_res, walk_iw, walk_w, 0);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    ns[k] = (long long) (t1.tv_sec - t0.tv_sec) * 1000000000LL + (long long) (t1.tv_nsec - t0.tv_nsec);
    if (flag) return flag;
  }}
  return 0;
}}

#ifdef WALK_CALLGRIND
int main(int argc, char** argv) {{
  long rin = walk_record_in(), rout = walk_record_out(), n, k;
  double *in, *out;
  FILE* fp;
  if (argc < 3 || walk_setup()) return 2;
  n = atol(argv[2]);
  in = (double*) malloc(sizeof(double) * (size_t) (rin * n));
  out = (double*) malloc(sizeof(double) * (size_t) rout);
  if (in == NULL || out == NULL) return 3;
  fp = fopen(argv[1], "rb");
  if (fp == NULL || fread(in, sizeof(double), (size_t) (rin * n), fp) != (size_t) (rin * n)) return 4;
  fclose(fp);
  for (k = 0; k < n; ++k) {{
    walk_point(in + k * rin, out);
    CALLGRIND_TOGGLE_COLLECT;
    {function}(walk_arg, walk_res, walk_iw, walk_w, 0);
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS;
  }}
  free(in);
  free(out);
  return 0;
}}
#endif
"""


def _compiler() -> str:
    gcc = shutil.which("gcc")
    if gcc is None:
        raise CodegenError("gcc not found: the walking OCP benchmark compiles the generated C")
    return gcc


def build_library(robot, spec: WalkingOCPSpec, cache: Path | None = None) -> tuple[ctypes.CDLL, dict]:
    """Generate, compile (or reuse from ``cache``) and load the C.

    Returns:
        ``(library, info)`` with info: ``build_s`` (generation and compilation [s]), ``source_bytes``,
        ``heap_words`` (heap calls found in the generated source: must be empty), ``directory`` (the
        sources, kept when ``cache`` is given).
    """
    gcc = _compiler()
    tmp = Path(tempfile.mkdtemp(prefix="hexocp-walk-"))
    t0 = time.perf_counter()
    src, hdr = generate_c(robot, spec, tmp)
    harness = tmp / "harness.c"
    harness.write_text(harness_source(hdr.name))
    text = src.read_text()
    key = hashlib.sha256(text.encode() + harness.read_bytes() + " ".join(FLAGS).encode()).hexdigest()[:16]
    folder = (cache or tmp) / f"walking_ocp-{key}"
    lib = folder / "walking_ocp.so"
    if not lib.is_file():
        folder.mkdir(parents=True, exist_ok=True)
        for f in (src, hdr, harness):
            shutil.copy(f, folder / f.name)
        cmd = [
            gcc,
            *FLAGS,
            "-shared",
            "-fPIC",
            str(folder / src.name),
            str(folder / harness.name),
            "-o",
            str(lib),
            "-lm",
        ]
        subprocess.run(cmd, check=True)
    cdll = ctypes.CDLL(str(lib))
    cdll.walk_batch.restype = ctypes.c_int
    cdll.walk_record_in.restype = ctypes.c_long
    cdll.walk_record_out.restype = ctypes.c_long
    heap = sorted({w for w in HEAP_WORDS if re.search(rf"\b{w}\s*\(", text)})
    info = {"build_s": time.perf_counter() - t0, "source_bytes": len(text), "heap_words": heap, "directory": folder}
    if cache is not None:
        shutil.rmtree(tmp, ignore_errors=True)
    return cdll, info


def _pack(inputs) -> np.ndarray:
    return np.concatenate([np.asarray(v, dtype=float).ravel() for v in inputs])


def output_sizes(spec: WalkingOCPSpec) -> tuple[int, ...]:
    """Sizes of the online Function's outputs (x, lam_x, lam_g, plan, status, iterations)."""
    return (spec.n_x, spec.n_x, spec.n_g, N_PLAN, 1, 1)


def split_outputs(spec: WalkingOCPSpec, row) -> list[np.ndarray]:
    """One flat output record as the list of the Function's outputs."""
    out, k = [], 0
    for n in output_sizes(spec):
        out.append(np.asarray(row[k : k + n], dtype=float))
        k += n
    return out


def run_c(cdll, inputs: list[tuple]) -> tuple[np.ndarray, np.ndarray]:
    """Flat output records and the time of each call [ns] of the C on a list of input tuples."""
    rin, rout = int(cdll.walk_record_in()), int(cdll.walk_record_out())
    packed = np.concatenate([_pack(a) for a in inputs])
    if packed.size != rin * len(inputs):
        raise CodegenError(f"walk_batch: input records of {packed.size // len(inputs)} values, the C expects {rin}")
    out = np.zeros(rout * len(inputs))
    ns = np.zeros(len(inputs), dtype=np.int64)
    D = ctypes.POINTER(ctypes.c_double)
    rc = cdll.walk_batch(
        len(inputs),
        packed.ctypes.data_as(D),
        out.ctypes.data_as(D),
        ns.ctypes.data_as(ctypes.POINTER(ctypes.c_longlong)),
    )
    if rc != 0:
        raise CodegenError(f"walk_batch returned {rc}")
    return out.reshape(len(inputs), rout), ns


def count_instructions(info: dict, inputs: list[tuple]) -> np.ndarray:
    """Instructions retired by each call (valgrind's callgrind, ``Ir``, inside the function only)."""
    if shutil.which("valgrind") is None:
        raise CodegenError("valgrind not found: apt-get install valgrind (for the instruction counts)")
    folder = Path(info["directory"])
    exe = folder / "walk_count"
    if not exe.is_file():
        srcs = [str(folder / "walking_ocp_gen.c"), str(folder / "harness.c")]
        subprocess.run([_compiler(), *FLAGS, "-g", "-DWALK_CALLGRIND", *srcs, "-o", str(exe), "-lm"], check=True)
    with tempfile.TemporaryDirectory(prefix="hexocp-walk-cg-") as tmp:
        data = Path(tmp) / "inputs.bin"
        data.write_bytes(np.concatenate([_pack(a) for a in inputs]).astype("<f8").tobytes())
        out = Path(tmp) / "cg.out"
        cmd = ["valgrind", "--tool=callgrind", "--collect-atstart=no", f"--callgrind-out-file={out}"]
        proc = subprocess.run([*cmd, str(exe), str(data), str(len(inputs))], capture_output=True, text=True)
        if proc.returncode != 0:
            raise CodegenError(f"callgrind failed ({proc.returncode}): {proc.stderr[-2000:]}")
        counts = []
        for dump in Path(tmp).glob("cg.out.*"):
            text = dump.read_text(errors="replace")
            part = re.search(r"^part: (\d+)", text, flags=re.M)
            total = dump_total(text)
            if part and total is not None:
                counts.append((int(part.group(1)), total))
    counts = [c for _, c in sorted(counts)]
    if len(counts) < len(inputs):
        raise CodegenError(f"callgrind gave {len(counts)} dumps for {len(inputs)} calls")
    return np.asarray(counts[: len(inputs)], dtype=float)


# ---------------------------------------------------------------------------------------------
# workloads
# ---------------------------------------------------------------------------------------------


def cold_warm(spec: WalkingOCPSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The warm start of a first re-plan: NaN x (the nominal x is used), zero multipliers."""
    return np.full(spec.n_x, np.nan), np.zeros(spec.n_x), np.zeros(spec.n_g)


def random_states(robot, n: int, seed: int = 7, hard_every: int = 0) -> list[WalkingState]:
    """``n`` states of :func:`~hexocp.mpc.walking_states.random_state` (every ``hard_every``-th hard)."""
    rng = np.random.default_rng(seed)
    return [random_state(robot, rng, hard=bool(hard_every) and k % hard_every == hard_every - 1) for k in range(n)]


def rti_sequence(robot, spec: WalkingOCPSpec, states: list[WalkingState], function=None) -> list[tuple]:
    """The inputs of re-planning ``states`` in order, each warm-started from the last re-plan's
    x and multipliers (CasADi; the first cold). Returns one input tuple per state."""
    f = online_solver_function(robot, spec) if function is None else function
    warm = cold_warm(spec)
    out = []
    for st in states:
        args = (*st.args(), *warm)
        out.append(args)
        r = f(*args)
        warm = tuple(np.asarray(r[k], dtype=float).ravel() for k in range(3))
    return out


#: The PARAMETERS fields that make the ``walk`` input, in order.
_WALK_PARAMETERS = ("S_x", "S_y", "S_theta", "T", "lam", "h", "H", "tau_dir", "T_r")


def closed_loop_states(robot, duration: float = 60.0, runs=CLOSED_LOOP_RUNS, period: float = REPLAN_PERIOD) -> list:
    """Re-plan states recorded every ``period`` from closed-loop MuJoCo runs of WT (see the module
    docstring), with the tick's own estimates:

    * the attitude, rates and accelerations: the tick's filtered estimate (memory
      ``tau_estimate``, ``vtau_estimate``, ``atau_estimate``), the IMU's yaw;
    * the joints: measured (the simulated encoders);
    * the body velocity: WT's Eq. (39) ``W_V`` in the cycle's slope frame, acceleration 0;
    * a swing foot's velocity and acceleration in W: ``W_V + R_S S_v`` and ``R_S S_a`` of WT's
      swing polynomial (Eqs. 22-24, 38) at the tick;
    * the support mask and lift-off times: the gait at the tick's clock;
    * the plane: the cycle's slope angles, and the offset of the least-squares plane (Eq. 20) of
      the support feet, placed with the measured joints and the IMU pitch and roll;
    * the walking parameters: the run's preset.
    """
    from ..control.controller import MEMORY
    from ..model.layout import PARAMETERS
    from ..model.rotations import rotation_matrix
    from ..sim.closed_loop import RunSpec, make_controller
    from ..sim.simulator import Simulation
    from ..stage2.gait import gait_state
    from ..stage2.swing import swing_eval_function
    from ..stage2.terrain import fit_plane

    ev = swing_eval_function("WT")
    states = []
    every = int(round(period / 1e-3))
    for terrain, preset, seed in runs:
        spec = RunSpec("WT", terrain, preset, duration, seed=seed, implementation="casadi")
        sim = Simulation(robot, terrain=terrain, seed=seed, noise=True)
        ctl, _ = make_controller(robot, spec)
        params = ctl.parameters
        walk = np.concatenate([np.asarray(PARAMETERS.get(params, n), dtype=float).ravel() for n in _WALK_PARAMETERS])
        T, lam = float(PARAMETERS.get(params, "T")[0]), float(PARAMETERS.get(params, "lam")[0])
        S_x, S_y = (float(PARAMETERS.get(params, n)[0]) for n in ("S_x", "S_y"))
        y = sim.sensors()
        for k in range(int(round(duration / 1e-3))):
            sim.step(ctl.step(y))
            y = sim.sensors()
            if k % every or k * 1e-3 < 1.0:
                continue
            mem = ctl.memory
            t = float(mem[MEMORY.slice("t")][0])
            g = gait_state(t, T, lam)
            support = np.asarray(g.support, dtype=float)
            if support.sum() < 3:
                continue
            t_lift = np.where(support > 0.5, (lam - np.asarray(g.phase)) * T, -np.asarray(g.t_swing))
            tau_imu = np.asarray(y[:3], dtype=float)
            tau = np.r_[tau_imu[0], mem[MEMORY.slice("tau_estimate")][1:]]
            vtau = mem[MEMORY.slice("vtau_estimate")]
            atau = mem[MEMORY.slice("atau_estimate")]
            J = np.asarray(y[9:27], dtype=float).reshape(6, 3)
            slope = mem[MEMORY.slice("slope")]
            R_S = rotation_matrix([0.0, slope[1], slope[2]])
            v_ref = R_S @ np.r_[S_x / (lam * T), S_y / (lam * T), 0.0]
            R0 = rotation_matrix([0.0, tau[1], tau[2]])
            W_P = robot.fk(J) @ R0.T
            foot_v = np.zeros((6, 3))
            foot_a = np.zeros((6, 3))
            coeffs = mem[MEMORY.slice("swing_coeffs")].reshape(18, 7).T
            t3 = float(mem[MEMORY.slice("t3")][0])
            sw_slope = mem[MEMORY.slice("swing_slope")].reshape(6, 3)
            for i in range(6):
                if support[i] < 0.5:
                    out = ev(coeffs, t3, np.asarray(g.t_swing), np.zeros(3), sw_slope[i])
                    R_Si = rotation_matrix([0.0, sw_slope[i, 1], sw_slope[i, 2]])
                    S_v = np.asarray(out[2]).ravel()[3 * i : 3 * i + 3]
                    S_a = np.asarray(out[3]).ravel()[3 * i : 3 * i + 3]
                    foot_v[i] = v_ref + R_Si @ S_v
                    foot_a[i] = R_Si @ S_a
            normal, point = fit_plane(W_P[support > 0.5], np.ones(int(support.sum())))
            n_S = R_S[:, 2]
            d = float(n_S @ point)
            states.append(
                WalkingState(
                    tau=tau,
                    vtau=vtau,
                    atau=atau,
                    J=J,
                    body_v=v_ref,
                    body_a=np.zeros(3),
                    foot_v=foot_v,
                    foot_a=foot_a,
                    support=support,
                    t_lift=t_lift,
                    plane=np.r_[slope[1], slope[2], d],
                    walk=walk,
                )
            )
    return states


# ---------------------------------------------------------------------------------------------
# the three cases side by side
# ---------------------------------------------------------------------------------------------


def run_nlpsol(robot, spec: WalkingOCPSpec, inputs: list[tuple]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CasADi's sqpmethod (nlpsol, Python) with the spec's iteration cap on each input tuple:
    ``(costs, max violations, times [ns])``; the NLP data are prepared outside the timed region."""
    solver, prep, fg = sqp_solver(robot, spec, spec.max_iter), prepare_function(robot, spec), nlp_functions(robot, spec)
    lbg, ubg = bounds(robot, spec)
    cost, viol, ns = [], [], []
    for a in inputs:
        p, lbx, ubx, x0, lx0, lg0, pre, _ = prep(*a)
        t0 = time.perf_counter_ns()
        r = solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, lam_x0=lx0, lam_g0=lg0)
        ns.append(time.perf_counter_ns() - t0)
        f, g = fg(r["x"], p)
        g = np.asarray(g).ravel()
        cost.append(float(f))
        viol.append(float(np.max(np.r_[g - ubg, lbg - g][np.isfinite(np.r_[g - ubg, lbg - g])])))
    return np.asarray(cost), np.asarray(viol), np.asarray(ns)


def run_ipopt(robot, spec: WalkingOCPSpec, inputs: list[tuple]) -> tuple[np.ndarray, np.ndarray, np.ndarray, list]:
    """IPOPT on each input tuple (start: the input's warm start): ``(costs, max violations,
    times [ns], return statuses)``."""
    solver, prep = ipopt_solver(robot, spec), prepare_function(robot, spec)
    lbg, ubg = bounds(robot, spec)
    cost, viol, ns, status = [], [], [], []
    for a in inputs:
        p, lbx, ubx, x0, *_ = prep(*a)
        t0 = time.perf_counter_ns()
        r = solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        ns.append(time.perf_counter_ns() - t0)
        g = np.asarray(r["g"]).ravel()
        cost.append(float(r["f"]))
        v = np.r_[g - ubg, lbg - g]
        viol.append(float(np.max(v[np.isfinite(v)])))
        status.append(solver.stats()["return_status"])
    return np.asarray(cost), np.asarray(viol), np.asarray(ns), status


def evaluate_outputs(
    robot, spec: WalkingOCPSpec, inputs: list[tuple], rows: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Cost and largest constraint violation of the x output of each C record."""
    prep, fg = prepare_function(robot, spec), nlp_functions(robot, spec)
    lbg, ubg = bounds(robot, spec)
    cost, viol = [], []
    for a, row in zip(inputs, rows, strict=True):
        p = prep(*a)[0]
        f, g = fg(split_outputs(spec, row)[0], p)
        g = np.asarray(g).ravel()
        v = np.r_[g - ubg, lbg - g]
        cost.append(float(f))
        viol.append(float(np.max(v[np.isfinite(v)])))
    return np.asarray(cost), np.asarray(viol)


def _times(ns) -> dict:
    ns = np.asarray(ns, dtype=float)
    return {
        "median_us": float(np.median(ns) / 1e3),
        "p90_us": float(np.percentile(ns, 90) / 1e3),
        "max_us": float(ns.max() / 1e3),
    }


def run(
    spec: WalkingOCPSpec | None = None,
    workload: str = "random",
    states: int = 200,
    robot=None,
    cache: Path | None = None,
    duration: float = 60.0,
    callgrind: bool = True,
    ipopt: bool = True,
) -> dict:
    """The C re-plan, CasADi's nlpsol and IPOPT side by side on one workload (module docstring)."""
    from ..model.robot import load_robot

    robot = robot or load_robot()
    spec = spec or WalkingOCPSpec()
    if workload == "closed-loop":
        sts = closed_loop_states(robot, duration)
        inputs = rti_sequence(robot, spec, sts)
    elif workload == "random":
        sts = random_states(robot, states)
        inputs = [(*st.args(), *cold_warm(spec)) for st in sts]
    else:
        raise CodegenError(f"workload {workload!r} is not one of {WORKLOADS}")
    cdll, info = build_library(robot, spec, cache)
    rows, ns_c = run_c(cdll, inputs)
    f = online_solver_function(robot, spec)
    ref = np.array([_pack(f(*a)) for a in inputs])
    c_vs_casadi = float(np.max(np.abs(rows - ref) / np.maximum(1.0, np.abs(ref))))
    cost_c, viol_c = evaluate_outputs(robot, spec, inputs, rows)
    status_c = rows[:, sum(output_sizes(spec)[:4])].astype(int)
    iters_c = rows[:, -1]
    cost_n, viol_n, ns_n = run_nlpsol(robot, spec, inputs)
    out = {
        "spec": {
            "n_x": spec.n_x,
            "n_g": spec.n_g,
            "nodes": spec.n_nodes,
            "aggregation": spec.aggregation,
            "ks_groups": spec.ks_groups,
            "max_iter": spec.max_iter,
            "free_touchdown": spec.free_touchdown,
            "body_shape": spec.body_shape,
        },
        "workload": {"name": workload, "states": len(inputs)},
        "walking_ocp.c": _times(ns_c),
        "walking_ocp.nlpsol": _times(ns_n),
        "c_vs_casadi_max": c_vs_casadi,
        "c_status_counts": {WalkingOCPStatus(s).name: int(np.sum(status_c == s)) for s in np.unique(status_c)},
        "c_iterations_median": float(np.median(iters_c)),
        "c_max_violation": float(viol_c.max()),
        "nlpsol_max_violation": float(viol_n.max()),
        "c_minus_nlpsol_cost_max": float(np.max(np.abs(cost_c - cost_n))),
        "build_s": info["build_s"],
        "source_bytes": info["source_bytes"],
        "heap_words": info["heap_words"],
    }
    if ipopt:
        cost_i, viol_i, ns_i, st_i = run_ipopt(robot, spec, inputs)
        gap = (cost_c - cost_i) / np.maximum(np.abs(cost_i), 1e-12)
        usable = np.isin(status_c, [0, 8])
        out["walking_ocp.ipopt"] = _times(ns_i)
        out["ipopt_failures"] = int(sum(s != "Solve_Succeeded" for s in st_i))
        out["c_gap_to_ipopt"] = {
            "median": float(np.median(gap[usable])) if usable.any() else float("nan"),
            "max": float(np.max(gap[usable])) if usable.any() else float("nan"),
            "within_1pct": int(np.sum(usable & (gap <= 0.01))),
            "usable": int(usable.sum()),
        }
        out["ipopt_over_c_median"] = float(np.median(ns_i) / np.median(ns_c))
    if callgrind:
        n_count = min(len(inputs), 50)
        counts = count_instructions(info, inputs[:: max(1, len(inputs) // n_count)][:n_count])
        out["instructions"] = {
            "median": float(np.median(counts)),
            "max": float(counts.max()),
            "calls": int(counts.size),
            "m7_600mhz_us_median": float(np.median(counts) * M7_CYCLES_PER_INSTRUCTION / M7_HZ * 1e6),
            "m7_600mhz_us_max": float(counts.max() * M7_CYCLES_PER_INSTRUCTION / M7_HZ * 1e6),
        }
    if cache is None:
        shutil.rmtree(Path(info["directory"]).parent, ignore_errors=True)
    return out


__all__ = [
    "CLOSED_LOOP_RUNS",
    "FLAGS",
    "HEAP_WORDS",
    "M7_CYCLES_PER_INSTRUCTION",
    "REPLAN_PERIOD",
    "WORKLOADS",
    "build_library",
    "closed_loop_states",
    "cold_warm",
    "count_instructions",
    "evaluate_outputs",
    "generate_c",
    "harness_source",
    "output_sizes",
    "random_states",
    "rti_sequence",
    "run",
    "run_c",
    "run_ipopt",
    "run_nlpsol",
    "split_outputs",
]
