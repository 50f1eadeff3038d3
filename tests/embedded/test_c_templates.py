"""The template files of hexocp/embedded/c_templates/: the constant C compiles as it is, and every
string.Template placeholder is substituted by the module that renders it.

A constant file is compiled with the strict flags and ``-fsyntax-only`` against the committed
``solvers/`` (its ``include_dirs``): a whole file (the fuzz harness, the force QP solve) directly,
a fragment inside a translation unit that gives it the context of the files it is pasted into (the
includes, the static work area, ``fail()``, the helpers and the world before it; the statement
blocks of the C tests inside a test function's body). Each template is rendered by generating
the committed registry, a small registry without the typed API (the WT trace of the example) and
a bench harness.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from string import Template

import pytest
from generated_c import need_tool, small_registry, stand_in_step_spec

from hexocp.embedded import codegen, template_files
from hexocp.embedded.build import default_dir
from hexocp.embedded.options import STRICT_FLAGS
from hexocp.embedded.output_bench import bench_harness

SOLVERS = default_dir()
CONSTANT = [n for n in template_files.names() if not template_files.is_template(n)]
TEMPLATES = [n for n in template_files.names() if template_files.is_template(n)]
#: Constant files that are whole C files, compiled as they are.
WHOLE = ("fuzz/", "force_qp/", "cortex_m7/")
#: Constant files that are statements of a C test's body (``c_tests/property_<function>.c``).
STATEMENTS = "c_tests/property_"
#: Constant files that the others call: pasted before them (never before themselves).
CALLED = ("helpers/all_finite.c", "helpers/all_zero.c", "helpers/close_to.c", "helpers/poly6.c", "common/world.c")

#: What a fragment finds before it in the example and the C tests: their includes, the typed API,
#: its EXTRA seconds, the static work area and the C tests' fail().
_CONTEXT = """#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hexocp_controller.h"

#define EXTRA 1.
{static_work}

static int fail(const char *name, const char *what) {{
  fprintf(stderr, "FAIL %s: %s\\n", name, what);
  return 1;
}}
"""
#: The body of a C test around a statement block: its inputs, outputs and locals.
_TEST_BODY = """static int test_block(void) {{
  static casadi_real in0[64], in1[64], in2[64], in3[64], in4[64], out0[64], out1[64], out2[64];
  int mem = 0, rc = 0, fails = 0;
#include "{path}"
  (void) in0, (void) in1, (void) in2, (void) in3, (void) in4, (void) out0, (void) out1, (void) out2;
  (void) mem;
  return fails + rc;
}}
"""


def _include_flags() -> list[str]:
    manifest = json.loads((SOLVERS / "manifest.json").read_text())
    return [f"-I{SOLVERS / d}" for d in manifest["include_dirs"]]


def _translation_unit(name: str, path) -> str:
    """The C that compiles the constant fragment ``name`` (at ``path``) in the context it is pasted into."""
    sizes = {k: "64" for k in ("sz_arg", "sz_res", "sz_iw", "sz_w")}
    parts = [_CONTEXT.format(static_work=template_files.fragment("common/static_work.in.c", **sizes))]
    parts += [template_files.constant(c) for c in CALLED if c != name]
    if name.startswith(STATEMENTS):
        parts.append(_TEST_BODY.format(path=path))
    else:
        parts.append(f'#include "{path}"\n')
    return "\n".join(parts)


def test_the_folder_has_both_kinds_of_file():
    assert "fuzz/fuzz_controller.c" in CONSTANT and "force_qp/force_qp_solve.c" in CONSTANT
    assert "example/main.in.c" in TEMPLATES and "cmake/CMakeLists.txt.in" in TEMPLATES
    assert not [n for n in CONSTANT if not n.endswith((".c", ".h"))]


@pytest.mark.parametrize("name", CONSTANT)
def test_constant_file_compiles_as_it_is(name, tmp_path):
    gcc = shutil.which("gcc")
    need_tool("gcc", gcc)
    path = tmp_path / "c_templates" / name
    path.parent.mkdir(parents=True)
    path.write_text(template_files.constant(name))
    if name.startswith(WHOLE):
        source = path
    else:
        source = tmp_path / "unit.c"
        source.write_text(_translation_unit(name, path))
    cmd = [gcc, *STRICT_FLAGS, "-fsyntax-only", *_include_flags(), str(source)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, f"{name}:\n{proc.stderr}"


class _Recording(Template):
    """A template that records each substitution: ``(file, substitutions, text)``."""

    renders: list[tuple[str, dict, str]] = []

    def __init__(self, name: str):
        super().__init__(template_files.source(name))
        self.name = name

    def substitute(self, mapping=None, /, **kws):
        subs = {**(mapping or {}), **kws}
        text = super().substitute(subs)
        self.renders.append((self.name, subs, text))
        return text


@pytest.fixture(scope="module")
def renders(robot):
    """Every substitution of a template while generating the outputs, ``[(file, substitutions, text)]``."""
    _Recording.renders = []
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(template_files, "template", _Recording)
        codegen.render(robot)
        small = small_registry(stand_in_step_spec())
        codegen.render(robot, small)
        gens = codegen.build_all(robot, small, nominal=True)
        bench_harness(gens, [(f"{g.spec.name}_{k}", g, v) for g in gens for k, v in g.nominal.items()])
    return _Recording.renders


def test_every_template_is_rendered(renders):
    assert sorted({name for name, _, _ in renders}) == TEMPLATES


@pytest.mark.parametrize("name", TEMPLATES)
def test_every_placeholder_is_substituted(name, renders):
    own = template_files.placeholders(name)
    assert own, f"{name} has no placeholder: make it a constant file"
    mine = [(subs, text) for n, subs, text in renders if n == name]
    assert mine
    for subs, text in mine:
        assert set(subs) == own
        left = [p for p in own if re.search(rf"\$(?:{p}\b|\{{{p}\}})", text)]
        assert not left, f"{name}: {left} left in its rendering"


@pytest.mark.parametrize("name", TEMPLATES)
def test_a_missing_or_unknown_substitution_raises(name, renders):
    subs = next(s for n, s, _ in renders if n == name)
    assert template_files.render(name, **subs)
    for key in subs:
        with pytest.raises(KeyError):
            template_files.render(name, **{k: v for k, v in subs.items() if k != key})
    with pytest.raises(KeyError):
        template_files.render(name, **subs, not_a_placeholder="x")


def test_constant_files_are_not_templates():
    with pytest.raises(ValueError):
        template_files.template("fuzz/fuzz_controller.c")
    with pytest.raises(ValueError):
        template_files.constant("example/main.in.c")
