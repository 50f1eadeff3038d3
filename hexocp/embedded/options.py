"""Options of the embedded-C generator, shared by every module that generates or compiles C.

A leaf module: it imports nothing from hexocp, so that the formulation (``stage1``, ``control``)
and the generator (``embedded``) can both use it without an import cycle.
"""

from __future__ import annotations

import hashlib
import json

import casadi as ca

#: Base name of the generated C source and of its one header.
LIB_NAME = "hexocp"
#: Options of the one CodeGenerator (recorded, with the CasADi version, in the manifest).
CODEGEN_OPTIONS: dict = {
    "casadi_int": "int",
    "casadi_real": "double",
    "with_header": True,
    "verbose": True,
    # SX locals are C locals, which the compiler keeps in registers (a third fewer instructions
    # per tick than in the work vector w); their stack is measured on the Cortex-M7
    # (docs/embedded.md, "Lean ticks: copies and registers")
    "avoid_stack": False,
}
#: Strict flags for all hand-written C (example, C tests, bench harness).
STRICT_FLAGS: tuple[str, ...] = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")
#: The one relaxation allowed for the CasADi-generated sources: they leave iw/w/mem unused
#: (acados issue #13, casadi issue #1741).
GENERATED_EXTRA_FLAGS: tuple[str, ...] = ("-Wno-unused-parameter",)
#: sizeof(void*) used for the byte counts of sz_arg / sz_res in the manifest (64-bit target).
POINTER_BYTES = 8
MANIFEST_FORMAT = 1


def options_sha256() -> str:
    """SHA-256 of the generator's options, flags and CasADi version."""
    blob = json.dumps(
        {"casadi": ca.__version__, "options": CODEGEN_OPTIONS, "strict": STRICT_FLAGS, "extra": GENERATED_EXTRA_FLAGS},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()
