"""CasADi's copy helper as the C library's bulk copy (issue 24, "Lean ticks"; docs/embedded.md,
"Copies by the C library").

CasADi 3.8.2 writes ``casadi_copy`` into every generated file as a loop of one element per
iteration. A tick passes its 258-value memory between the shared sub-functions by such copies:
some 4.6 instructions per element on x86-64, about half of WO's ordinary tick (callgrind,
2026-12-25). :func:`bulk_copies` rewrites the helper so that a copy between two vectors that do not
overlap is the C library's ``memcpy``: the same values to the bit, at a few instructions per 32
bytes (glibc's vector copy on x86-64, newlib's on the Cortex-M7). ``memmove`` was
measured first: newlib's costs the M7 more instructions than the loop (WO's ordinary tick 47,313
against 37,031, qemu's count). Overlapping vectors, which CasADi does not make, and the fill with
zeros (``x`` null) keep the loop. The helper is never inlined: arm-none-eabi-gcc 12.2 -O2 inlined
it into a chain of calls, turned the fill into ``memset`` and stopped the build with a false
``-Warray-bounds`` (a target of zero bytes).

The rewrite matches the helper's text exactly; when CasADi changes it, the generation stops
(:class:`~hexocp.exceptions.CodegenError`) rather than leave a file half rewritten.
"""

from __future__ import annotations

from ..exceptions import CodegenError

_INCLUDE = "#include <math.h>\n"

_COPY_LOOP = """void casadi_copy(const casadi_real* x, casadi_int n, casadi_real* y) {
  casadi_int i;
  if (y) {
    if (x) {
      for (i=0; i<n; ++i) *y++ = *x++;
    } else {
      for (i=0; i<n; ++i) *y++ = 0.;
    }
  }
}
"""

_COPY_BULK = """/* hexocp: the C library's bulk copy for CasADi's element loop (the same values) when the two
   vectors do not overlap, the loop else; never inlined */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
void casadi_copy(const casadi_real* x, casadi_int n, casadi_real* y) {
  casadi_int i;
  if (y) {
    if (x) {
      if ((uintptr_t) (x + n) <= (uintptr_t) y || (uintptr_t) (y + n) <= (uintptr_t) x) {
        if (n > 0) memcpy(y, x, (size_t) n * sizeof(casadi_real));
      } else if (x != y) {
        for (i=0; i<n; ++i) *y++ = *x++;
      }
    } else {
      for (i=0; i<n; ++i) *y++ = 0.;
    }
  }
}
"""


def bulk_copies(source: str, name: str = "generated file") -> str:
    """``source`` (a CasADi-generated C file) with ``casadi_copy``'s copy as ``memcpy``, and
    ``<stdint.h>`` and ``<string.h>`` included; a file without the helper is returned as it is.

    Raises:
        CodegenError: the helper is defined in a form other than CasADi 3.8.2's loop, or the file
            has no ``#include <math.h>`` to put the includes after.
    """
    if "void casadi_copy(" not in source:
        return source
    if source.count(_COPY_LOOP) != 1:
        raise CodegenError(
            f"{name}: casadi_copy is not CasADi 3.8.2's element loop; update hexocp.embedded.bulk_copies"
        )
    if _INCLUDE not in source:
        raise CodegenError(f"{name}: no '{_INCLUDE.strip()}' to put <stdint.h> and <string.h> after")
    source = source.replace(_COPY_LOOP, _COPY_BULK)
    return source.replace(_INCLUDE, _INCLUDE + "#include <stdint.h>\n#include <string.h>\n", 1)
