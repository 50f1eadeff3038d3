"""Embedded force QP: generated OSQP + CasADi C, compiled with gcc, called through ctypes.

It is checked against Python OSQP run with the same settings (the same ``ForceQP.step``
sequence), on random support states, slopes, feet and demands.
"""

import hashlib
import shutil
import subprocess

import numpy as np
import pytest

from hexocp.control.force import FORCE_QP_MEMORY, GRAVITY, ForceQP, ForceStatus
from hexocp.embedded.force_qp import (
    CASADI_FLAGS,
    OSQP_FLAGS,
    OSQP_PREFIX,
    OSQP_TIMESTAMP,
    STRICT_FLAGS,
    EmbeddedForceQP,
    compile_force_qp,
    generate_force_qp,
    include_dirs,
)
from hexocp.model.rotations import rotation_matrix

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc is needed to compile the embedded C")


@pytest.fixture(scope="module")
def generated(tmp_path_factory, robot):
    out = tmp_path_factory.mktemp("force_qp")
    files = generate_force_qp(out / "src", mass=robot.total_mass)
    lib = compile_force_qp(out / "src", out / "build")
    return out / "src", files, lib


def _digest(files, root):
    return {str(f.relative_to(root)): hashlib.sha256(f.read_bytes()).hexdigest() for f in files}


def test_generated_files_are_reproducible(generated, tmp_path, robot):
    """Regenerating gives byte-identical files; no timestamp and no temporary path survives."""
    src, files, _ = generated
    again = generate_force_qp(tmp_path / "src", mass=robot.total_mass)
    assert _digest(files, src) == _digest(again, tmp_path / "src")
    names = {f.name for f in files}
    assert {
        "force_qp_solve.c",
        "force_qp_solve.h",
        "force_qp_data.c",
        "force_qp_data.h",
        f"{OSQP_PREFIX}workspace.c",
        f"{OSQP_PREFIX}workspace.h",
        "osqp_configure.h",
    } <= names
    assert "emosqp.c" not in names
    for f in files:
        text = f.read_text()
        assert not OSQP_TIMESTAMP.search(text), f
        assert "hexocp_osqp_" not in text and str(tmp_path) not in text, f


def test_generated_types_match(generated):
    """OSQPInt = int and OSQPFloat = double (no OSQP_USE_LONG/FLOAT), as casadi_int and casadi_real."""
    src, _, _ = generated
    config = (src / "osqp_configure.h").read_text()
    assert "#define OSQP_EMBEDDED_MODE 2" in config
    assert "OSQP_USE_LONG" not in config and "OSQP_USE_FLOAT" not in config
    data_c = (src / "force_qp_data.c").read_text()
    assert "#define casadi_real double" in data_c and "#define casadi_int int" in data_c
    assert "typedef int OSQPInt;" in (src / "inc" / "public" / "osqp_api_types.h").read_text()


def test_compile_flags(generated, tmp_path):
    """Hand-written C passes the strict flags; CasADi C needs only -Wno-unused-parameter; OSQP's do not pass."""
    src, _, _ = generated
    incs = [f"-I{d}" for d in include_dirs(src)]
    assert set(CASADI_FLAGS) - set(STRICT_FLAGS) == {"-Wno-unused-parameter"}

    def cc(flags, name):
        return subprocess.run(
            ["gcc", *flags, "-O2", *incs, "-c", str(src / name), "-o", str(tmp_path / "x.o")],
            capture_output=True,
            text=True,
        )

    assert cc(STRICT_FLAGS, "force_qp_solve.c").returncode == 0
    assert cc(CASADI_FLAGS, "force_qp_data.c").returncode == 0
    # the relaxations of OSQP_FLAGS are needed: without them gcc rejects OSQP's own sources
    assert cc(CASADI_FLAGS, f"{OSQP_PREFIX}workspace.c").returncode != 0
    assert cc(OSQP_FLAGS, f"{OSQP_PREFIX}workspace.c").returncode == 0


def random_tick(robot, rng, qp):
    """A random support state on a random slope, with perturbed feet and a random demand."""
    R = rotation_matrix(rng.uniform([-np.pi, -0.35, -0.35], [np.pi, 0.35, 0.35]))
    feet = (R @ (robot.fk(robot.J_nominal) + rng.uniform(-0.1, 0.1, (6, 3))).T).T + rng.uniform(-1, 1, 3)
    com = R @ np.asarray(robot.com) + feet.mean(0) - (R @ robot.fk(robot.J_nominal).T).T.mean(0)
    normal = R[:, 2] + rng.uniform(-0.05, 0.05, 3)
    support = (rng.uniform(size=6) < 0.75).astype(float)
    params = qp.params(accel=rng.uniform(-0.5, 0.5, 3), moment=rng.uniform(-300, 300, 3))
    return feet, support, normal, com, params


def test_embedded_matches_python_osqp(generated, robot):
    """150 random ticks: C and Python OSQP agree within 1e-6 N, with the same status and iterations."""
    _, _, lib = generated
    rng = np.random.default_rng(6)
    qp = ForceQP(robot.total_mass)
    emb = EmbeddedForceQP(lib)
    worst, statuses = 0.0, []
    for _ in range(150):
        feet, support, normal, com, params = random_tick(robot, rng, qp)
        f_py, qp.memory, st_py, it_py, _ = qp.step(qp.memory, feet, support, normal, com, params)
        f_c, st_c, it_c = emb.step(feet, support, normal, com, params)
        assert st_c == st_py and it_c == it_py
        assert np.all(np.isfinite(f_c))
        worst = max(worst, float(np.max(np.abs(f_c - f_py))))
        statuses.append(st_c)
    assert worst <= 1e-6
    np.testing.assert_allclose(emb.memory, qp.memory, atol=1e-6)
    assert statuses.count(ForceStatus.SOLVED) >= 100  # at least 100 feasible states were compared
    assert ForceStatus.INFEASIBLE in statuses  # and the fallback path was exercised too


def test_embedded_balance_and_fallback(generated, robot):
    """The C forces balance m g; a NaN foot or a downward normal gives INVALID_INPUT and the last forces."""
    _, _, lib = generated
    qp = ForceQP(robot.total_mass)
    emb = EmbeddedForceQP(lib)
    emb.memory[:] = 0.0
    feet = robot.fk(robot.J_nominal)
    support = np.array([1, 0, 1, 0, 1, 0.0])
    f, st, _ = emb.step(feet, support, [0, 0, 1.0], robot.com, qp.params())
    assert st == ForceStatus.SOLVED
    F = f.reshape(6, 3)
    mg = robot.total_mass * GRAVITY
    assert np.max(np.abs(F.sum(0) - [0, 0, mg])) <= 1e-4 * mg
    assert np.max(np.abs(np.cross(feet - robot.com, F).sum(0))) <= 1e-4 * mg
    assert np.all(F[1::2] == 0.0)
    bad_feet = feet.copy()
    bad_feet[2, 1] = np.nan
    for args in ((bad_feet, support, [0, 0, 1.0]), (feet, support, [0, 0, -1.0])):
        f_bad, st_bad, it = emb.step(*args, robot.com, qp.params())
        assert st_bad == ForceStatus.INVALID_INPUT and it == 0
        np.testing.assert_array_equal(f_bad, f)
    # a non-finite memory cannot serve as fallback: it is reset and the output is finite
    emb.memory[3] = np.inf
    f_mem, st_mem, _ = emb.step(feet, support, [0, 0, 1.0], robot.com, qp.params())
    assert st_mem == ForceStatus.INVALID_INPUT and np.all(np.isfinite(f_mem))
    assert np.all(emb.memory == 0.0) and emb.memory.size == FORCE_QP_MEMORY.size


SETTINGS_MAIN = r"""#include <stdio.h>
#include "osqp.h"
#include "hexocp_force_workspace.h"
int main(void) {
  const OSQPSettings* s = hexocp_force_solver.settings;
  printf("rho %.17g\nsigma %.17g\nalpha %.17g\neps_abs %.17g\neps_rel %.17g\n", s->rho, s->sigma, s->alpha,
         s->eps_abs, s->eps_rel);
  printf("eps_prim_inf %.17g\neps_dual_inf %.17g\n", s->eps_prim_inf, s->eps_dual_inf);
  printf("scaling %d\nadaptive_rho %d\npolishing %d\nwarm_starting %d\nmax_iter %d\n", (int)s->scaling,
         (int)s->adaptive_rho, (int)s->polishing, (int)s->warm_starting, (int)s->max_iter);
  printf("check_termination %d\ncheck_dualgap %d\nrho_is_vec %d\nscaled_termination %d\n",
         (int)s->check_termination, (int)s->check_dualgap, (int)s->rho_is_vec, (int)s->scaled_termination);
  return 0;
}
"""


def test_embedded_settings_equal_python_settings(generated, robot, tmp_path):
    """The settings baked into the C workspace are those of Python's solver, read by field name in C."""
    src, _, lib = generated
    main = tmp_path / "settings_main.c"
    main.write_text(SETTINGS_MAIN)
    exe = tmp_path / "settings_main"
    incs = [f"-I{d}" for d in include_dirs(src)]
    subprocess.run(
        ["gcc", *STRICT_FLAGS, *incs, str(main), str(lib), f"-Wl,-rpath,{lib.parent}", "-o", str(exe)],
        check=True,
        capture_output=True,
    )
    printed = dict(
        line.split()
        for line in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.splitlines()
    )
    py = ForceQP(robot.total_mass).osqp.settings
    for name, value in printed.items():
        assert float(value) == float(getattr(py, name)), name
    assert printed["adaptive_rho"] == "0" and printed["polishing"] == "0"  # fixed rho, no polishing


def _instance_api(lib_path):
    import ctypes

    lib = ctypes.CDLL(str(lib_path))
    lib.hexocp_force_qp_sizeof.restype = ctypes.c_ulong
    dp = ctypes.POINTER(ctypes.c_double)
    lib.hexocp_force_qp_init.argtypes = [ctypes.c_void_p]
    lib.hexocp_force_qp_solve_ws.argtypes = [ctypes.c_void_p, dp, dp, dp, dp, dp, dp, dp, dp]
    lib.hexocp_force_qp_solve_ws.restype = ctypes.c_int
    lib.hexocp_force_qp_solve.argtypes = [dp] * 7
    lib.hexocp_force_qp_solve.restype = ctypes.c_int
    return lib


def test_workspace_instances_share_nothing(generated, robot):
    """The per-controller workspace (hexocp_force_qp_instance.c) solves bit for bit as OSQP's global
    one, and two workspaces interleaved tick by tick give what each gives alone."""
    import ctypes

    _, _, lib_path = generated
    lib = _instance_api(lib_path)
    size = lib.hexocp_force_qp_sizeof()
    assert 10_000 < size < 100_000
    qp = ForceQP(robot.total_mass)
    rng = np.random.default_rng(11)
    seqs = [[random_tick(robot, rng, qp) for _ in range(60)] for _ in range(2)]
    dp = ctypes.POINTER(ctypes.c_double)

    def arrays(tick):
        return [np.ascontiguousarray(np.asarray(a, dtype=float).reshape(-1)) for a in tick]

    def solve(ws, tick, memory, work):
        a = arrays(tick)
        out = np.zeros(18)
        st = lib.hexocp_force_qp_solve_ws(
            ws,
            *[x.ctypes.data_as(dp) for x in a],
            memory.ctypes.data_as(dp),
            out.ctypes.data_as(dp),
            work.ctypes.data_as(dp),
        )
        return st, out

    def fresh():
        ws = ctypes.create_string_buffer(size)
        lib.hexocp_force_qp_init(ws)
        return ws

    work = np.zeros(4096)
    alone = []
    for seq in seqs:
        ws, mem, outs = fresh(), np.zeros(FORCE_QP_MEMORY.size), []
        for tick in seq:
            outs.append((*solve(ws, tick, mem, work), mem.copy()))
        alone.append(outs)
    # the global workspace, on the first sequence: the same bits
    mem = np.zeros(FORCE_QP_MEMORY.size)
    for tick, (st, out, m) in zip(seqs[0], alone[0], strict=True):
        a = arrays(tick)
        f = np.zeros(18)
        st_g = lib.hexocp_force_qp_solve(
            *[x.ctypes.data_as(dp) for x in a], mem.ctypes.data_as(dp), f.ctypes.data_as(dp)
        )
        assert st_g == st and np.array_equal(f, out) and np.array_equal(mem, m)
    # interleaved
    ws = [fresh(), fresh()]
    mems = [np.zeros(FORCE_QP_MEMORY.size), np.zeros(FORCE_QP_MEMORY.size)]
    solved = 0
    for k in range(60):
        for i in range(2):
            st, out = solve(ws[i], seqs[i][k], mems[i], work)
            assert st == alone[i][k][0] and np.array_equal(out, alone[i][k][1]), (i, k)
            assert np.array_equal(mems[i], alone[i][k][2])
            solved += st == ForceStatus.SOLVED
    assert solved >= 60  # most ticks were real solves
