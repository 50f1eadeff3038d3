"""CasADi's copy helper rewritten to the C library's bulk copies (hexocp.embedded.bulk_copies).

The oracle is CasADi itself: the rewritten C, compiled and loaded with ``casadi.external``, gives
the values of the Function it was generated from, bit for bit.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from hexocp.embedded.build import require_compiler, run_compiler
from hexocp.embedded.bulk_copies import bulk_copies
from hexocp.embedded.options import CODEGEN_OPTIONS
from hexocp.exceptions import CodegenError


def _copying_function() -> ca.Function:
    """An MX Function whose C copies whole vectors (an input through, a zero-filled block, a
    branch that selects one of two vectors)."""
    x, y = ca.MX.sym("x", 40), ca.MX.sym("y", 40)
    c = ca.MX.sym("c")
    pick = ca.if_else(c > 0, x, 2 * y)
    out = ca.vertcat(pick, ca.MX.zeros(7), x, ca.sin(y))
    return ca.Function("hexocp_bulk_demo", [x, y, c], [out, x + y])


def _generated(tmp_path, f: ca.Function) -> str:
    """The C of ``f`` with the project's options, but CasADi's own ``casadi_int`` (which
    ``casadi.external`` requires)."""
    options = {k: v for k, v in CODEGEN_OPTIONS.items() if k != "casadi_int"}
    cg = ca.CodeGenerator(f.name(), dict(options, with_header=False))
    cg.add(f)
    cg.generate(str(tmp_path) + "/")
    return (tmp_path / f"{f.name()}.c").read_text()


def test_rewrite_replaces_the_element_loops(tmp_path):
    src = _generated(tmp_path, _copying_function())
    assert "void casadi_copy(" in src, "the test function no longer makes CasADi emit casadi_copy"
    out = bulk_copies(src)
    assert "memcpy(y, x" in out and "__attribute__((noinline))" in out
    assert out.count("#include <string.h>") == 1
    assert bulk_copies("int f(void) { return 0; }\n") == "int f(void) { return 0; }\n"  # nothing to do


def test_rewritten_c_equals_the_function_bit_for_bit(tmp_path):
    f = _copying_function()
    src = tmp_path / "rewritten.c"
    src.write_text(bulk_copies(_generated(tmp_path, f)))
    lib = tmp_path / "librewritten.so"
    run_compiler([*require_compiler(), "-O2", "-std=c99", "-fPIC", "-shared", str(src), "-o", str(lib), "-lm"])
    g = ca.external(f.name(), str(lib))
    rng = np.random.default_rng(3)
    for c in (1.0, -1.0):
        args = [rng.normal(size=40), rng.normal(size=40), c]
        for want, got in zip(f(*args), g(*args), strict=True):
            np.testing.assert_array_equal(np.asarray(got), np.asarray(want))  # tolerance 0


def test_an_unknown_helper_text_stops_the_generation(tmp_path):
    src = _generated(tmp_path, _copying_function())
    changed = src.replace("for (i=0; i<n; ++i) *y++ = *x++;", "for (i=0; i<n; i++) *y++ = *x++;")
    with pytest.raises(CodegenError, match="casadi_copy is not CasADi 3.8.2's element loop"):
        bulk_copies(changed, "changed.c")
