"""Fuzzing the generated C: random and hostile inputs never give NaN or inf, and the status
output flags bad input (DESIGN.md, "Bad input never turns into NaN in the outputs").

Every registered function is called in C (through ctypes) on:
* each input entirely NaN, +inf, -inf, +1e300 or -1e300 (status must flag it);
* 1000 valid samples with random entries replaced by NaN, inf or huge values (finite outputs);
* the entry's own hostile cases (empty or collinear support masks, T_r of 0 and negative, ...).
The CasADi Function must give the same outputs on the same hostile inputs.
"""

import zlib

import numpy as np
import pytest
from generated_c import as_tuple, max_error, need_tool, shared_generated
from test_codegen import ALL_FUNCTIONS

from hexocp.embedded import build, codegen, registry, spec
from hexocp.embedded.build import find_compiler
from hexocp.embedded.loader import load

#: Random corrupted inputs per function.
N_FUZZ = 1000
BAD_VALUES = (np.nan, np.inf, -np.inf, 1e300, -1e300, 1e12, -1e12, 1e9, -1e9)
WHOLE_INPUT_VALUES = (np.nan, np.inf, -np.inf, 1e300, -1e300)


@pytest.fixture(scope="module")
def fuzz_lib(tmp_path_factory, robot, request):
    need_tool("C compiler", find_compiler())
    generated = shared_generated(tmp_path_factory, robot)
    return load(generated, cache_dir=build.build_dir(build.default_dir()))


@pytest.fixture(scope="module")
def fuzz_gens(robot):
    return {g.spec.name: g for g in codegen.build_all(robot)}


def _fill(x, value):
    return np.full(np.shape(x), value) if np.ndim(x) else value


def _assert_finite(name, label, outs):
    for k, o in enumerate(outs):
        assert np.all(np.isfinite(o)), f"{name}: output {k} not finite for {label}: {o}"


def _available(name, gens):
    if name not in gens:
        pytest.skip(f"{name} is not available yet")
    return gens[name]


@pytest.mark.parametrize("name", ALL_FUNCTIONS)
def test_whole_input_bad(name, fuzz_lib, fuzz_gens, robot):
    g = _available(name, fuzz_gens)
    f, si = fuzz_lib.functions[name], g.spec.status_index()
    base = g.nominal[spec.DEFAULT_SET]
    for i, port in enumerate(g.spec.inputs):
        for value in WHOLE_INPUT_VALUES:
            x = list(base)
            x[i] = _fill(x[i], value)
            label = f"{port.name} = {value}"
            out = as_tuple(f(*x))
            _assert_finite(name, label, out)
            assert max_error(out, g.outputs(x)) <= g.spec.tolerance, label
            if si is not None and port.name not in g.spec.tolerant:
                assert g.spec.status_bad(out[si]).any(), f"{name}: status does not flag {label}"


@pytest.mark.parametrize("name", ALL_FUNCTIONS)
def test_random_corruptions(name, fuzz_lib, fuzz_gens, robot):
    g = _available(name, fuzz_gens)
    f = fuzz_lib.functions[name]
    rng = np.random.default_rng(zlib.crc32(name.encode()) + 1)
    for n in range(N_FUZZ):
        x = [np.array(v, dtype=float, copy=True) for v in g.spec.sample(robot, rng)]
        for _ in range(int(rng.integers(1, 4))):
            i = int(rng.integers(len(x)))
            flat = x[i].reshape(-1)
            flat[int(rng.integers(flat.size))] = BAD_VALUES[int(rng.integers(len(BAD_VALUES)))]
            x[i] = flat.reshape(np.shape(x[i]))
        out = as_tuple(f(*x))
        _assert_finite(name, f"sample {n}: {[v.tolist() for v in x]}", out)
        assert max_error(out, g.outputs(x)) <= g.spec.tolerance


@pytest.mark.parametrize("name", sorted(s.name for s in registry.available_specs() if s.hostile is not None))
def test_hostile_cases(name, fuzz_lib, fuzz_gens, robot, rng):
    g = _available(name, fuzz_gens)
    f, si = fuzz_lib.functions[name], g.spec.status_index()
    cases = list(g.spec.hostile(robot, rng))
    assert cases
    for case in cases:
        out = as_tuple(f(*case.inputs))
        _assert_finite(name, case.label, out)
        assert max_error(out, g.outputs(case.inputs)) <= g.spec.tolerance, case.label
        if si is not None and case.flagged:
            assert g.spec.status_bad(out[si]).any(), f"{name}: status does not flag {case.label}"


def test_ik_flags_the_bad_leg(fuzz_lib, robot):
    """The per-leg IK status names the leg whose foot is bad, and leaves the others OK."""
    P = fuzz_lib.hexocp_fk(robot.J_nominal)
    for leg in range(6):
        for value in (np.nan, np.inf, 1e300):
            Q = P.copy()
            Q[3 * leg + 1] = value
            J, status = fuzz_lib.hexocp_ik(Q)
            assert np.all(np.isfinite(J))
            assert status[leg] == 3 and np.count_nonzero(status) == 1
        Q = P.copy()
        Q[3 * leg : 3 * leg + 3] = robot.l[leg]  # the foot at its hip: unreachable
        J, status = fuzz_lib.hexocp_ik(Q)
        assert np.all(np.isfinite(J)) and status[leg] == 1
