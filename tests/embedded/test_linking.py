"""Shared sub-functions across generated files (hexocp.embedded.linking): the signature stub, the
calls it generates, and the guard against two different Functions under one shared name.

The reference is the composed CasADi Function itself: the two files, compiled and linked, must
compute what it computes."""

import ctypes
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest
from generated_c import need_tool

from hexocp.embedded.build import find_compiler
from hexocp.embedded.linking import Linker, renamed, stub_source
from hexocp.embedded.options import CODEGEN_OPTIONS, GENERATED_EXTRA_FLAGS, STRICT_FLAGS
from hexocp.exceptions import CodegenError


def _inner():
    x = ca.SX.sym("x", 3)
    return ca.Function("inner", [x], [ca.sin(x) * x[0], ca.sumsqr(x)], ["x"], ["y", "n"])


def test_stub_carries_the_signature_and_the_work_sizes():
    f = _inner()
    text = stub_source(f, "hexocp_inner")
    assert "hexocp_inner_n_in(void) { return 1; }" in text and "hexocp_inner_n_out(void) { return 2; }" in text
    assert f"*sz_w = {f.sz_w()};" in text and '"x"' in text and '"y", "n"' in text
    assert "return 1;" in text  # never evaluated: an error if it were


def test_linked_files_compute_the_composed_function(tmp_path):
    """outer (MX) calls inner through a stub: the generated outer.c declares and calls hexocp_inner,
    which inner.c defines; linked together they equal the CasADi composition to 1e-15."""
    cc = find_compiler()
    need_tool("C compiler", cc)
    inner = _inner()
    y = ca.MX.sym("y", 3)
    reference = ca.Function("hexocp_outer", [y], [inner(y)[0] * inner(y)[1] + 1])
    with Linker({"inner": "hexocp_inner"}, tmp_path / "stubs") as link:
        a, b = link(inner)(y)
        outer = ca.Function("hexocp_outer", [y], [a * b + 1])
        units = {"hexocp_outer": outer, **link.units}
    assert set(units) == {"hexocp_outer", "hexocp_inner"}
    for name, f in units.items():
        cg = ca.CodeGenerator(name, dict(CODEGEN_OPTIONS))
        cg.add(f)
        cg.generate(str(tmp_path) + "/")
    outer_c = (tmp_path / "hexocp_outer.c").read_text()
    assert "int hexocp_inner(const casadi_real" in outer_c and "sin(" not in outer_c  # a call, not a copy
    lib = tmp_path / "liblinked.so"
    cmd = [*cc, *STRICT_FLAGS, *GENERATED_EXTRA_FLAGS, "-O2", "-fPIC", "-shared"]
    subprocess.run(
        [*cmd, str(tmp_path / "hexocp_outer.c"), str(tmp_path / "hexocp_inner.c"), "-o", str(lib)], check=True
    )
    so = ctypes.CDLL(str(lib))
    x = np.array([0.3, -0.7, 1.1])
    out = np.zeros(3)
    arg = (ctypes.c_void_p * 8)(x.ctypes.data)
    res = (ctypes.c_void_p * 8)(out.ctypes.data)
    iw = (ctypes.c_int * 8)()
    w = (ctypes.c_double * 64)()
    assert so.hexocp_outer(arg, res, iw, w, 0) == 0
    np.testing.assert_allclose(out, np.asarray(reference(x)).reshape(-1), rtol=1e-15, atol=1e-15)


def test_a_second_function_under_a_shared_name_must_be_the_same():
    x = ca.SX.sym("x")
    f1 = ca.Function("piece", [x], [2 * x])
    f2 = ca.Function("piece", [x], [2 * x])
    f3 = ca.Function("piece", [x], [3 * x])
    if shutil.which("cc") is None and find_compiler() is None:
        pytest.skip("no C compiler for the stubs")
    with Linker({"piece": "hexocp_piece"}) as link:
        s1 = link(f1)
        assert link(f2) is s1  # an identical copy (another scheme's) links to the same file
        with pytest.raises(CodegenError, match="two different Functions named 'piece'"):
            link(f3)
        x_other = ca.SX.sym("z")
        assert link(ca.Function("other", [x_other], [x_other])).name() == "other"  # not shared: as it is


def test_renamed_keeps_ports_and_values():
    f = _inner()
    g = renamed(f, "hexocp_inner")
    assert g.name() == "hexocp_inner" and [g.name_in(0), g.name_out(1)] == ["x", "n"]
    x = np.array([0.1, 0.2, 0.3])
    for a, b in zip(f(x), g(x), strict=True):
        assert np.array_equal(np.asarray(a), np.asarray(b))
