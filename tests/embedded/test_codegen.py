"""Code generation: registry, deterministic output, manifest, freshness, and the compiled C
against the CasADi Functions (hexocp.embedded).

The generated C is compiled once per session (and cached by source hash in pytest's cache dir)
with the system compiler and the project flags; the C tests are skipped when there is no
compiler, except under CI (``$CI`` set), where that is a failure.
"""

import importlib.util
import json
import os
import re
import shutil
import subprocess
import zlib

import casadi as ca
import numpy as np
import pytest
from generated_c import as_tuple, max_error, need_tool, shared_generated, small_registry, stand_in_step_spec

from hexocp.cli import main
from hexocp.embedded import build, codegen, options, registry, spec
from hexocp.embedded.build import build_static, find_compiler, include_dirs
from hexocp.embedded.loader import load
from hexocp.embedded.options import GENERATED_EXTRA_FLAGS, STRICT_FLAGS
from hexocp.embedded.registry import available_specs
from hexocp.embedded.spec import DEFAULT_SET, FunctionSpec, Port
from hexocp.exceptions import CodegenError, InvalidInputError
from hexocp.model.layout import SENSORS

#: Random inputs per function for the C-vs-CasADi comparison.
N_RANDOM = 1000


@pytest.fixture(scope="session")
def generated(tmp_path_factory, robot):
    return shared_generated(tmp_path_factory, robot)


@pytest.fixture(scope="session")
def build_cache():
    """The build cache of ``solvers/`` (git-ignored): objects are keyed by the source hash, so the
    tests, the simulation and the benchmark share one compilation of the generated C."""
    return build.build_dir(build.default_dir())


@pytest.fixture(scope="session")
def cc():
    compiler = find_compiler()
    need_tool("C compiler", compiler)
    return compiler


@pytest.fixture(scope="session")
def lib(generated, build_cache, cc):
    return load(generated, cache_dir=build_cache)


@pytest.fixture(scope="session")
def gens(robot):
    return {g.spec.name: g for g in codegen.build_all(robot)}


@pytest.fixture(scope="session")
def manifest(generated):
    return json.loads((generated / "manifest.json").read_text())


def compile_and_run(cc, generated, build_cache, source, exe, *, wrapper=(), args=()):
    """Compile hand-written C with the strict flags (no relaxation), link the library, run it."""
    lib = build_static(generated, cache_dir=build_cache)
    incs = [f"-I{d}" for d in include_dirs(generated)]
    cmd = [*cc, *STRICT_FLAGS, "-O1", "-g", *incs, str(source), str(lib), "-o", str(exe), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return subprocess.run([*wrapper, str(exe), *args], capture_output=True, text=True)


# -- a stand-in for the lead's hexocp_wt_step: a real CasADi Function with the step signature ----


# ---------------------------------------------------------------------------------------------
# registry
# ---------------------------------------------------------------------------------------------

EXPECTED = {
    "hexocp_fk": ([("J", (18,))], [("P", (18,))]),
    "hexocp_ik": ([("P", (18,))], [("J", (18,)), ("status", (6,))]),
    "hexocp_attitude_coeffs": (
        [("tau_ini", (3,)), ("vtau_ini", (3,)), ("atau_ini", (3,)), ("tau_dir", (3,)), ("T_r", (1,))],
        [("coeffs", (7, 3))],
    ),
    "hexocp_attitude_eval": ([("coeffs", (7, 3)), ("t_r", (1,))], [("tau", (3,)), ("vtau", (3,)), ("atau", (3,))]),
    "hexocp_domain": (
        [("tau_ini", (3,)), ("J", (18,)), ("support", (6,)), ("v_world", (3,)), ("T_r", (1,))],
        [("dmin", (3,)), ("dmax", (3,)), ("status", (1,))],
    ),
    "hexocp_slope": ([("feet_world", (18,)), ("support", (6,)), ("yaw", (1,))], [("slope", (3,)), ("status", (1,))]),
}


def test_registry_has_the_required_functions():
    names = {s.name for s in available_specs()}
    assert {"hexocp_fk", "hexocp_ik", "hexocp_attitude_coeffs", "hexocp_attitude_eval"} <= names
    assert ("hexocp_domain" in names) == (importlib.util.find_spec("hexocp.stage1.domain") is not None)
    assert ("hexocp_slope" in names) == (importlib.util.find_spec("hexocp.stage2.terrain") is not None)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_signature_is_exact(name, gens):
    if name not in gens:
        pytest.skip(f"{name} is not available yet")
    f = gens[name].function
    ins, outs = EXPECTED[name]
    assert f.name() == name
    assert [(f.name_in(i), (f.size1_in(i), f.size2_in(i))) for i in range(f.n_in())] == [
        (n, (s[0], s[1] if len(s) == 2 else 1)) for n, s in ins
    ]
    assert [(f.name_out(i), (f.size1_out(i), f.size2_out(i))) for i in range(f.n_out())] == [
        (n, (s[0], s[1] if len(s) == 2 else 1)) for n, s in outs
    ]
    assert all(f.sparsity_in(i).is_dense() for i in range(f.n_in()))
    assert all(f.sparsity_out(i).is_dense() for i in range(f.n_out()))


def test_registry_entries_are_consistent(robot, gens, rng):
    for name, g in gens.items():
        spec = g.spec
        for port in spec.inputs + spec.outputs:
            assert port.unit, (name, port.name)
        x = spec.sample(robot, rng)
        assert len(x) == len(spec.inputs)
        assert [np.size(v) for v in x] == [p.size for p in spec.inputs], name
        assert DEFAULT_SET in g.nominal


def test_registry_rejects_bad_entries(robot):
    with pytest.raises(CodegenError, match="C identifier"):
        Port("bad name", 3, "m")
    with pytest.raises(CodegenError, match="unit"):
        Port("x", 3, "")
    fk = registry.spec_by_name("hexocp_fk")
    with pytest.raises(CodegenError, match="hexocp_"):
        FunctionSpec("fk", fk.build, fk.inputs, fk.outputs, fk.sample, fk.nominal)
    with pytest.raises(CodegenError, match="status"):
        FunctionSpec("hexocp_x", fk.build, fk.inputs, fk.outputs, fk.sample, fk.nominal, status="nope")
    wrong = FunctionSpec("hexocp_x", fk.build, (Port("J", 17, "m"),), fk.outputs, fk.sample, fk.nominal)
    with pytest.raises(CodegenError, match="shape"):
        wrong.function(robot)


def test_guards_are_the_identity_on_valid_input(robot, gens, rng):
    """The guarded builders (no status output) equal the formulation's own Functions."""
    from hexocp.stage1.attitude import coeffs_function, eval_function

    fk, coeffs, ev = robot.fk_function, coeffs_function(), eval_function()
    for _ in range(200):
        (J,) = gens["hexocp_fk"].spec.sample(robot, rng)
        ref = np.asarray(fk(J.reshape(6, 3))).reshape(-1)
        assert np.array_equal(gens["hexocp_fk"].outputs((J,))[0], ref)
        plan = gens["hexocp_attitude_coeffs"].spec.sample(robot, rng)
        assert np.array_equal(gens["hexocp_attitude_coeffs"].outputs(plan)[0], np.asarray(coeffs(*plan)))
        c, t = gens["hexocp_attitude_eval"].spec.sample(robot, rng)
        for a, b in zip(gens["hexocp_attitude_eval"].outputs((c, t)), ev(c, t), strict=True):
            assert np.array_equal(a, np.asarray(b).reshape(-1))


# ---------------------------------------------------------------------------------------------
# generated files
# ---------------------------------------------------------------------------------------------


def test_generated_files(generated, manifest, gens):
    """One source and one header per function (public and shared), the umbrella header, the API."""
    files = sorted(
        p.relative_to(generated).as_posix()
        for p in generated.rglob("*")
        if p.is_file() and "build" not in p.relative_to(generated).parts
    )
    assert files == sorted([*manifest["files"], "manifest.json"])
    assert {"hexocp.h", "CMakeLists.txt", "example/main.c", "tests/test_hexocp.c"} <= set(files)
    assert {"hexocp_controller.h", "hexocp_controller.c"} <= set(files)
    units = [f["name"] for f in manifest["functions"]] + [f["name"] for f in manifest["internal"]]
    for name in units:
        assert {f"{name}.c", f"{name}.h"} <= set(files), name
    sources = {s["path"] for s in manifest["sources"]}
    assert {f"{n}.c" for n in units} | {"hexocp_controller.c"} <= sources
    assert all(s["path"] in files for s in manifest["sources"])


def test_every_function_body_is_generated_once(generated, manifest):
    """A shared sub-function is generated in its own file and called from the others: in every other
    file its CasADi block ``/* name:(...)->(...) */`` is only the call ``name(arg, res, iw, w, mem)``,
    and the caller declares it."""
    blocks = {}
    for path in generated.glob("hexocp_*.c"):
        text = path.read_text()
        for m in re.finditer(r"^/\* ([A-Za-z0-9_]+):\(.*?\n}\n", text, flags=re.M | re.S):
            blocks.setdefault(m.group(1), []).append((path.name, m.group(0)))
    units = manifest["internal"] + manifest["functions"]
    for entry in units:
        name = entry["name"]
        for file, block in blocks.get(name, []):
            if file != f"{name}.c":  # a caller: a call of the unit, not a copy of it
                assert f"if ({name}(arg, res, iw, w, mem)) return 1;" in block and len(block) < 800, (name, file)
        for callee in entry["calls"]:
            text = (generated / f"{name}.c").read_text()
            assert re.search(rf"\bint {callee}\(const casadi_real", text), (name, callee)
    # the kernels of the heavy pieces exist once in the whole folder
    for kernel in ("domain_first_root", "safe_check", "ocp_sample_jac", "ocp_ks_hess_24", "internal_part"):
        files = {f for f, _ in blocks.get(kernel, [])}
        assert len(files) == 1, (kernel, files)


def test_generation_is_deterministic(generated, robot, tmp_path):
    again = tmp_path / "again"
    codegen.generate(again, robot)
    for path in generated.rglob("*"):
        rel = path.relative_to(generated)
        if path.is_file() and "build" not in rel.parts:
            assert (again / rel).read_bytes() == path.read_bytes(), rel
    text = "".join(p.read_text() for p in again.rglob("*") if p.is_file())
    assert str(tmp_path) not in text and str(generated) not in text and os.path.expanduser("~") + "/" not in text
    assert not re.search(r"\b20\d\d-\d\d-\d\d\b|\d\d:\d\d:\d\d", text), "timestamp in the generated files"
    assert "stub_" not in text, "a signature stub of hexocp.embedded.linking leaked into the C"


def test_no_heap_allocation_in_generated_sources(generated):
    """No generated or hand-written file of ours calls the heap (OSQP's own sources are checked on the
    compiled objects, test_no_object_references_the_heap)."""
    paths = [*generated.glob("hexocp*.[ch]"), generated / "example" / "main.c", generated / "tests" / "test_hexocp.c"]
    paths += [generated / "force_qp" / n for n in ("force_qp_solve.c", "hexocp_force_qp_instance.c")]
    assert len(paths) > 40
    for path in paths:
        text = path.read_text()
        assert not re.search(r"\b(malloc|calloc|realloc|free)\s*\(", text), path.name


def test_no_object_references_the_heap(cc, generated, build_cache):
    """The compiled library (every object, OSQP's included) has no undefined heap symbol."""
    nm = shutil.which("nm")
    need_tool("nm", nm)
    lib = build_static(generated, cache_dir=build_cache)
    undefined = subprocess.run([nm, "-u", str(lib)], capture_output=True, text=True, check=True).stdout.split()
    assert not {"malloc", "calloc", "realloc", "free"} & set(undefined)


def test_header_types(generated, manifest):
    for entry in manifest["functions"] + manifest["internal"]:
        text = (generated / f"{entry['name']}.h").read_text()
        assert "#define casadi_real double" in text and "#define casadi_int int" in text, entry["name"]


def test_manifest(manifest, robot, gens):
    assert manifest["robot"]["urdf_sha256"] == robot.urdf_sha256
    assert manifest["robot"]["urdf"] == "hexapod.urdf"
    assert manifest["generator"]["casadi_version"] == ca.__version__
    assert manifest["generator"]["options_sha256"] == options.options_sha256()
    assert manifest["compile"]["generated_extra_flags"] == list(GENERATED_EXTRA_FLAGS)
    assert [f["name"] for f in manifest["functions"]] == sorted(gens)
    for entry in manifest["functions"]:
        g = gens[entry["name"]]
        assert [(p["name"], tuple(p["shape"]), p["unit"]) for p in entry["inputs"]] == [
            (p.name, p.shape, p.unit) for p in g.spec.inputs
        ]
        assert [(p["name"], tuple(p["shape"]), p["unit"]) for p in entry["outputs"]] == [
            (p.name, p.shape, p.unit) for p in g.spec.outputs
        ]
        if g.spec.composed is None:
            assert entry["n_instructions"] == g.function.n_instructions()
            assert entry["n_instructions_total"] == spec.total_instructions(g.function)
        assert entry["file"] == f"{entry['name']}.c"
        wb = entry["work_bytes"]
        assert wb["total"] == wb["sz_arg"] + wb["sz_res"] + wb["sz_iw"] + wb["sz_w"]
        assert wb["sz_w"] == 8 * entry["work"]["sz_w"] and wb["sz_arg"] == 8 * entry["work"]["sz_arg"]
    assert manifest["total_static_bytes"] == sum(f["static_bytes"] for f in manifest["functions"])
    assert manifest["layouts"]["sensors"] == SENSORS.describe()


def test_total_instructions_counts_called_functions():
    x = ca.SX.sym("x")
    inner = ca.Function("inner", [x], [ca.sin(x) * x + 1])
    y = ca.MX.sym("y")
    outer = ca.Function("outer", [y], [inner(inner(y))])
    assert spec.total_instructions(inner) == inner.n_instructions()
    assert outer.n_instructions() == 4  # input, call, call, output
    assert spec.total_instructions(outer) == 2 * inner.n_instructions() + 2
    switch = ca.Function.if_else("switch", inner, inner)
    assert spec.total_instructions(switch) == inner.n_instructions()  # find_functions: one unique branch


def test_manifest_work_sizes_are_those_of_the_work_functions(lib, manifest):
    for entry in manifest["functions"]:
        assert lib.functions[entry["name"]].work == entry["work"]


# ---------------------------------------------------------------------------------------------
# freshness
# ---------------------------------------------------------------------------------------------


def test_check_finds_stale_files(tmp_path, robot, capsys):
    reg = small_registry()
    out = tmp_path / "solvers"
    codegen.generate(out, robot, reg)
    assert codegen.check(out, robot, reg) == []
    (out / "hexocp_fk.c").write_text((out / "hexocp_fk.c").read_text() + "\n")
    (out / "example" / "main.c").unlink()
    assert codegen.check(out, robot, reg) == ["example/main.c", "hexocp_fk.c"]
    codegen.generate(out, robot, reg)
    assert codegen.check(out, robot, reg) == []
    # a function removed from the registry leaves stale files behind
    assert {"hexocp_ik.c", "hexocp_ik.h"} <= set(codegen.check(out, robot, reg[:1]))


def test_cli_check(tmp_path, capsys, monkeypatch):
    out = tmp_path / "solvers"
    monkeypatch.setattr(registry, "REGISTRY", tuple(small_registry()))
    assert main(["codegen", "--out", str(out)]) == 0
    assert "manifest.json" in capsys.readouterr().out
    assert main(["codegen", "--out", str(out), "--check"]) == 0
    assert "up to date" in capsys.readouterr().out
    (out / "manifest.json").write_text("{}")
    assert main(["codegen", "--out", str(out), "--check"]) == 1
    assert "manifest.json" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------------
# the compiled C
# ---------------------------------------------------------------------------------------------


#: Every function of the registry that exists (and those of EXPECTED, skipped until they exist).
ALL_FUNCTIONS = sorted(set(EXPECTED) | {s.name for s in available_specs()})


@pytest.mark.parametrize("name", ALL_FUNCTIONS)
def test_c_matches_casadi(name, lib, gens, robot):
    """1000 random inputs: the C equals the CasADi Function to 1e-12 (absolute or relative)."""
    if name not in gens:
        pytest.skip(f"{name} is not available yet")
    g, f = gens[name], lib.functions[name]
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    worst, flagged = 0.0, 0
    si = g.spec.status_index()
    for _ in range(N_RANDOM):
        x = g.spec.sample(robot, rng)
        c_out, ref = as_tuple(f(*x)), g.outputs(x)
        worst = max(worst, max_error(c_out, ref))
        if si is not None:
            flagged += bool(g.spec.status_bad(ref[si]).any())
    assert worst <= g.spec.tolerance, f"{name}: max error {worst:.3g} (tolerance {g.spec.tolerance:g})"
    if si is not None and name in EXPECTED:  # our samplers exercise both OK and flagged statuses
        assert 0.02 * N_RANDOM < flagged < 0.98 * N_RANDOM, flagged


def test_ctypes_call_shapes_and_errors(lib, robot):
    J = robot.J_nominal
    P = lib.hexocp_fk(J)  # (6, 3) leg-major is accepted for an 18-vector
    assert P.shape == (18,)
    J1, status = lib.hexocp_ik(P)
    assert J1.shape == (18,) and status.shape == (6,)
    assert np.allclose(J1, J.reshape(-1), atol=1e-12) and not status.any()
    coeffs = lib.hexocp_attitude_coeffs([0, 0.1, 0], [0, 0, 0], [0, 0, 0], [0, -0.1, 0.05], 0.5)
    assert coeffs.shape == (7, 3)
    tau, vtau, atau = lib.hexocp_attitude_eval(coeffs, 0.5)
    assert np.allclose(tau, [0, -0.1, 0.05], atol=1e-12) and np.allclose(vtau, 0, atol=1e-10)
    with pytest.raises(InvalidInputError, match="shape"):
        lib.hexocp_fk(np.zeros(17))
    with pytest.raises(InvalidInputError, match="shape"):
        lib.hexocp_attitude_eval(coeffs.T, 0.5)
    with pytest.raises(InvalidInputError, match="takes 1 inputs"):
        lib.hexocp_fk(J, J)
    with pytest.raises(AttributeError):
        lib.hexocp_nope  # noqa: B018
    # outputs are copies: a later call does not change them
    P2 = lib.hexocp_fk(np.zeros(18))
    assert not np.allclose(P, P2)


def test_load_errors(tmp_path, monkeypatch, generated):
    with pytest.raises(CodegenError, match="manifest.json"):
        load(tmp_path)
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    with pytest.raises(CodegenError, match="no C compiler"):
        load(generated, cache_dir=tmp_path / "cache")


def test_c_tests_program(cc, generated, build_cache, gens, tmp_path):
    proc = compile_and_run(cc, generated, build_cache, generated / "tests" / "test_hexocp.c", tmp_path / "t")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert sorted(line.split()[1] for line in proc.stdout.splitlines() if line.startswith("ok")) == sorted(
        [*gens, "hexocp_controller"]
    )


def test_example_runs(cc, generated, build_cache, tmp_path):
    proc = compile_and_run(cc, generated, build_cache, generated / "example" / "main.c", tmp_path / "example")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "max |ik(fk(J)) - J|" in proc.stdout and "example: ok" in proc.stdout


def test_example_under_valgrind(cc, generated, build_cache, tmp_path):
    valgrind = shutil.which("valgrind")
    need_tool("valgrind", valgrind)
    # 1500 ticks of the WT step when it exists: two cycle starts (the argument is ignored otherwise)
    proc = compile_and_run(
        cc,
        generated,
        build_cache,
        generated / "example" / "main.c",
        tmp_path / "example",
        wrapper=[valgrind, "--error-exitcode=1", "--leak-check=full", "-q"],
        args=["1500"],
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.parametrize("fail_after, rc", [(0.0, 0), (100.0, 1)])
def test_example_runs_the_wt_step(cc, robot, tmp_path, fail_after, rc):
    """With a hexocp_wt_step entry, the example runs its trace and fails on a bad status."""
    out = tmp_path / "solvers"
    codegen.generate(out, robot, small_registry(stand_in_step_spec(fail_after)))
    proc = compile_and_run(cc, out, tmp_path / "build", out / "example" / "main.c", tmp_path / "example")
    assert proc.returncode == rc, proc.stdout + proc.stderr
    if rc == 0:
        assert "hexocp_wt_step: 3000 ticks, status ok" in proc.stdout
    else:
        assert "tick 100: hexocp_wt_step status 2" in proc.stderr
    tests = compile_and_run(cc, out, tmp_path / "build", out / "tests" / "test_hexocp.c", tmp_path / "t")
    assert tests.returncode == 0, tests.stdout + tests.stderr


def _cmake_ctest(out, tmp_path, build_type):
    need_tool("cmake", shutil.which("cmake"))
    need_tool("ctest", shutil.which("ctest"))
    build = tmp_path / "cmake-build"
    for cmd in (
        ["cmake", "-S", str(out), "-B", str(build), f"-DCMAKE_BUILD_TYPE={build_type}"],
        ["cmake", "--build", str(build), "-j", "2"],
        ["ctest", "--test-dir", str(build), "--output-on-failure"],
    ):
        proc = subprocess.run(cmd, capture_output=True, text=True)
        assert proc.returncode == 0, f"{cmd}: {proc.stdout}{proc.stderr}"
    return proc.stdout


def test_cmake_build_and_ctest_small(cc, robot, tmp_path):
    """CMake builds the library, example and C tests (strict flags), and ctest passes."""
    out = tmp_path / "solvers"
    codegen.generate(out, robot, small_registry(stand_in_step_spec()))
    log = _cmake_ctest(out, tmp_path, "Debug")
    assert "100% tests passed" in log and "example" in log and "hexocp_wt_step" in log


@pytest.mark.slow
def test_cmake_build_and_ctest_full(cc, generated, tmp_path, gens):
    """The full generated folder builds with CMake (Debug: the build, not the speed, is tested) and ctest passes."""
    log = _cmake_ctest(generated, tmp_path, "Debug")
    assert "100% tests passed" in log
    assert all(name in log for name in gens)


def test_missing_tools_skip_locally_and_fail_in_ci(monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception):
        need_tool("cc", None)
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="CI"):
        need_tool("cc", None)
    need_tool("cc", "/usr/bin/cc")  # found: nothing happens


# ---------------------------------------------------------------------------------------------
# the ready entry of the controller tick (registered by the lead)
# ---------------------------------------------------------------------------------------------

needs_controller = pytest.mark.skipif(
    importlib.util.find_spec("hexocp.control.controller") is None, reason="hexocp.control.controller does not exist yet"
)


@needs_controller
def test_step_spec_conforms_and_its_input_sets_are_ok(robot, rng):
    spec = registry.step_spec("WT")
    (g,) = codegen.build_all(robot, [spec])
    assert g.function.name() == "hexocp_wt_step"
    assert [g.function.name_in(i) for i in range(3)] == ["memory", "sensors", "parameters"]
    assert set(g.nominal) == {DEFAULT_SET, "cycle_start"}
    for name, inputs in g.nominal.items():
        out = g.outputs(inputs)
        assert all(np.all(np.isfinite(o)) for o in out), name
        assert not spec.status_bad(out[2]).any(), (name, out[2])
    flagged = sum(bool(spec.status_bad(g.outputs(spec.sample(robot, rng))[2]).any()) for _ in range(100))
    assert 5 < flagged < 95
