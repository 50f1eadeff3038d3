"""The ticks of WF, WFV and WFT in C: their CasADi halves around the embedded OSQP force QP.

A corrected tick (:mod:`hexocp.control.schemes`) is ``pre`` (the base plan and the measured
geometry), the force QP, and ``post`` (the corrections, the two finish calls and the merge). The
QP is OSQP, not a CasADi Function, so the tick is composed in C. :func:`composed_tick` gives the
CasADi-generated units:

* ``hexocp_scheme_memory_check``: a memory with a non-finite entry restarts from zeros;
* ``hexocp_<s>_pre`` and ``hexocp_<s>_post``: the halves, which call the base scheme's generated
  plan and finish (:mod:`.linking`).

:func:`tick_source` writes ``hexocp_<s>_step.c`` / ``.h`` around them: the same signature as every
other tick, ``(memory[412], sensors[45], parameters[PARAMETERS]) -> (memory'[412], J_target[18],
status[1])`` with the memory :data:`hexocp.control.schemes.SCHEME_TICK_MEMORY`, and CasADi's
function API (``_work``, ``_n_in``, ``_sparsity_in``, ``_checkout``, ...). One tick is::

    memory_check(memory)                                 -> safe, bad
    pre(safe.memory, safe.extra, sensors, parameters)   -> memory_planned, C_P, status, qp_in, geometry
    hexocp_force_qp_solve_ws(qp, qp_in, params, safe.extra's QP memory) -> forces, QP memory'
    post(safe, sensors, parameters, memory_planned, C_P, status, geometry, qp_out) -> memory', J, status
    status += MEMORY_INVALID if bad

the sequence of :meth:`hexocp.control.schemes.CorrectedController.evaluate_tick`. Every
intermediate vector lives in the work vector ``w``; nothing allocates.

The OSQP workspace is the caller's: ``hexocp_<s>_step_ws(arg, res, iw, w, qp)`` takes it (the typed
API gives each controller its own, :mod:`.c_api`). The CasADi-style ``hexocp_<s>_step(arg, res, iw,
w, mem)`` uses the workspace of its memory ``mem`` from ``hexocp_<s>_step_checkout()``: a static
pool of ``HEXOCP_TICK_MAX_MEM`` workspaces (1 unless defined otherwise), the model of CasADi's own
functions with memory.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..exceptions import CodegenError
from .linking import renamed

#: The schemes whose tick is composed in C (a force QP in the tick).
COMPOSED_SCHEMES = ("WF", "WFV", "WFT")
#: C name of the memory check shared by the corrected ticks.
MEMORY_CHECK = "hexocp_scheme_memory_check"


@dataclass(frozen=True)
class ComposedTick:
    """The generated pieces of one composed tick.

    Attributes:
        scheme: ``"WF"``, ``"WFV"`` or ``"WFT"``.
        units: ``{C name: CasADi Function}`` of the memory check and the two halves.
    """

    scheme: str
    units: dict

    @property
    def name(self) -> str:
        return f"hexocp_{self.scheme.lower()}_step"

    @property
    def pre(self) -> str:
        return f"hexocp_{self.scheme.lower()}_pre"

    @property
    def post(self) -> str:
        return f"hexocp_{self.scheme.lower()}_post"


def composed_tick(robot, scheme: str, link) -> ComposedTick:
    """The units of the composed tick of ``scheme``, their base halves called through ``link``."""
    from ..control.controller import linked_step_functions
    from ..control.schemes import SchemeSpec, linked_tick

    if scheme not in COMPOSED_SCHEMES:
        raise CodegenError(f"scheme {scheme!r} is not composed in C (one of {COMPOSED_SCHEMES})")
    base = SchemeSpec.of(scheme).base
    tick = linked_tick(robot, scheme, link, linked_step_functions(robot, base, "paper", link))
    s = scheme.lower()
    units = {
        MEMORY_CHECK: renamed(tick.memory_check, MEMORY_CHECK),
        f"hexocp_{s}_pre": renamed(tick.pre, f"hexocp_{s}_pre"),
        f"hexocp_{s}_post": renamed(tick.post, f"hexocp_{s}_post"),
    }
    return ComposedTick(scheme, units)


def _sizes(header_sizes, name):
    try:
        return header_sizes[name]
    except KeyError:
        raise CodegenError(f"work sizes of {name} not found in its header") from None


def _layout():
    """Offsets [doubles] of the intermediate vectors of one tick in ``w``."""
    from ..control.controller import MEMORY
    from ..control.schemes import GEOMETRY, QP_IN, QP_OUT, SCHEME_TICK_MEMORY

    parts = (
        ("SAFE", SCHEME_TICK_MEMORY.size, "memory after the check"),
        ("BAD", 1, "1 if the memory was not finite"),
        ("MP", MEMORY.size, "memory_planned"),
        ("CP", 18, "C_P, the planned feet in C"),
        ("ST", 1, "the plan's status"),
        ("QPIN", QP_IN.size, "the QP's feet, support, normal and CoM"),
        ("GEO", GEOMETRY.size, "the measured geometry"),
        ("QPOUT", QP_OUT.size, "the QP's forces, solved flag and memory"),
    )
    offsets, k = {}, 0
    for name, n, doc in parts:
        offsets[name] = (k, n, doc)
        k += n
    return offsets, k


def tick_source(tick: ComposedTick, spec, header_sizes, qp_sz_w: int) -> tuple[str, str, dict]:
    """``(C source, header, work sizes)`` of the composed tick ``tick`` of the registry entry ``spec``.

    Args:
        header_sizes: the work sizes of the generated units (from their headers).
        qp_sz_w: ``HEXOCP_FORCE_QP_SZ_W``, the scratch doubles of one force QP solve.
    """
    from ..control.controller import MEMORY, TickStatus
    from ..control.schemes import QP_IN, QP_OUT, SCHEME_MEMORY, SCHEME_TICK_MEMORY
    from ..model.layout import PARAMETERS, SENSORS

    scheme = tick.scheme
    s = scheme.lower()
    name = spec.name
    if name != tick.name:
        raise CodegenError(f"registry entry {name} is not the tick {tick.name}")
    pre, post = f"hexocp_{s}_pre", f"hexocp_{s}_post"
    callees = [MEMORY_CHECK, pre, post]
    sub = {c: _sizes(header_sizes, c) for c in callees}
    offsets, n_mid = _layout()
    qpm = SCHEME_MEMORY.slice("force_qp_forces").start
    if SCHEME_MEMORY.slice("force_qp_duals").stop - qpm != QP_OUT.slice("memory").stop - QP_OUT.slice("memory").start:
        raise CodegenError("SCHEME_MEMORY's QP memory and QP_OUT's differ in size")
    sz_arg = 3 + max(v["sz_arg"] for v in sub.values())
    sz_res = 3 + max(v["sz_res"] for v in sub.values())
    sz_iw = max(v["sz_iw"] for v in sub.values())
    sub_w = max(v["sz_w"] for v in sub.values())
    sizes = {"sz_arg": sz_arg, "sz_res": sz_res, "sz_iw": sz_iw, "sz_w": None}
    defines = "\n".join(f"#define W_{k} {v[0]} /* {v[2]} [{v[1]}] */" for k, v in offsets.items())
    upper = name.upper()
    ports_in = [(p.name, p.size) for p in spec.inputs]
    ports_out = [(p.name, p.size) for p in spec.outputs]
    if [n for n, _ in ports_in] != ["memory", "sensors", "parameters"] or [n for n, _ in ports_out] != [
        "memory_next",
        "J_target",
        "status",
    ]:
        raise CodegenError(f"{name}: a composed tick has the ports of a tick, got {ports_in} -> {ports_out}")
    sizes_in = [SCHEME_TICK_MEMORY.size, SENSORS.size, PARAMETERS.size]
    sizes_out = [SCHEME_TICK_MEMORY.size, 18, 1]
    if [n for _, n in ports_in] != sizes_in or [n for _, n in ports_out] != sizes_out:
        raise CodegenError(f"{name}: port sizes {ports_in} -> {ports_out}, expected {sizes_in} -> {sizes_out}")
    sparsities = "\n".join(
        f"static const casadi_int {name}_sp_{kind}{i}[3] = {{{n}, 1, 1}}; /* dense {n} x 1 */"
        for kind, ports in (("in", ports_in), ("out", ports_out))
        for i, (_, n) in enumerate(ports)
    )

    def table(kind, ports):
        entries = ", ".join(f"{name}_sp_{kind}{i}" for i in range(len(ports)))
        names = ", ".join(f'"{n}"' for n, _ in ports)
        return (
            f"static const casadi_int* {name}_sp_{kind}[{len(ports)}] = {{{entries}}};\n"
            f"static const char* {name}_names_{kind}[{len(ports)}] = {{{names}}};"
        )

    qp_in = {f: QP_IN.slice(f).start for f in ("feet", "support", "normal", "com", "params")}
    header = f"""/* {name}: one {scheme} control tick (memory, sensors, parameters) -> (memory', J_target, status).
 * Composed of {MEMORY_CHECK}, {pre}, the embedded OSQP force QP and {post}.
 * Generated by `hexocp codegen` (hexocp/embedded/ticks.py): do not edit, regenerate. */
#ifndef {upper}_H
#define {upper}_H

#include "force_qp_solve.h"

#ifndef casadi_real
#define casadi_real double
#endif
#ifndef casadi_int
#define casadi_int int
#endif

#ifdef __cplusplus
extern "C" {{
#endif

/* memory[{SCHEME_TICK_MEMORY.size}]: MEMORY ({MEMORY.size}), then SCHEME_MEMORY ({SCHEME_MEMORY.size}) */
int {name}_ws(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, hexocp_force_qp_t* qp);
int {name}(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int {name}_alloc_mem(void);
int {name}_init_mem(int mem);
void {name}_free_mem(int mem);
int {name}_checkout(void);
void {name}_release(int mem);
void {name}_incref(void);
void {name}_decref(void);
casadi_int {name}_n_in(void);
casadi_int {name}_n_out(void);
casadi_real {name}_default_in(casadi_int i);
const char* {name}_name_in(casadi_int i);
const char* {name}_name_out(casadi_int i);
const casadi_int* {name}_sparsity_in(casadi_int i);
const casadi_int* {name}_sparsity_out(casadi_int i);
int {name}_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int {name}_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define {name}_SZ_ARG {sz_arg}
#define {name}_SZ_RES {sz_res}
#define {name}_SZ_IW {sz_iw}
#define {name}_SZ_W @SZ_W@

#ifdef __cplusplus
}} /* extern "C" */
#endif

#endif /* {upper}_H */
"""
    source = f"""/* {name}: one {scheme} control tick, composed of its CasADi-generated halves and the embedded
 * OSQP force QP (hexocp.control.schemes.CorrectedController.evaluate_tick is the same sequence).
 * Generated by `hexocp codegen` (hexocp/embedded/ticks.py): do not edit, regenerate.
 * Plain C99: compiles with -std=c99 -Wall -Wextra -Werror -pedantic. No heap allocation. */
#include <string.h>

#include "{name}.h"
#include "{MEMORY_CHECK}.h"
#include "{pre}.h"
#include "{post}.h"

#define HX_MAX(a, b) ((a) > (b) ? (a) : (b))
#define MEMORY_SIZE {MEMORY.size}
#define QP_MEMORY {qpm} /* the force QP's memory in SCHEME_MEMORY */
#define QP_OUT_OK {QP_OUT.slice("ok").start}
#define QP_OUT_MEMORY {QP_OUT.slice("memory").start}
#define MEMORY_INVALID {int(TickStatus.MEMORY_INVALID)}.
{defines}
#define W_SUB {n_mid} /* the callees' work, then the QP's scratch */
#define SUB_W HX_MAX(HX_MAX({MEMORY_CHECK}_SZ_W, {pre}_SZ_W), HX_MAX({post}_SZ_W, HEXOCP_FORCE_QP_SZ_W))
#ifndef HEXOCP_TICK_MAX_MEM
#define HEXOCP_TICK_MAX_MEM 1
#endif

int {name}_ws(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, hexocp_force_qp_t* qp) {{
  const casadi_real** arg1 = arg + 3;
  casadi_real** res1 = res + 3;
  casadi_real* qp_out = w + W_QPOUT;
  int qp_status;
  if (!qp) return 1;
  /* the memory check: a memory with a non-finite entry restarts from zeros */
  arg1[0] = arg[0];
  res1[0] = w + W_SAFE;
  res1[1] = w + W_BAD;
  if ({MEMORY_CHECK}(arg1, res1, iw, w + W_SUB, 0)) return 1;
  /* the base plan and the measured geometry */
  arg1[0] = w + W_SAFE;
  arg1[1] = w + W_SAFE + MEMORY_SIZE;
  arg1[2] = arg[1];
  arg1[3] = arg[2];
  res1[0] = w + W_MP;
  res1[1] = w + W_CP;
  res1[2] = w + W_ST;
  res1[3] = w + W_QPIN;
  res1[4] = w + W_GEO;
  if ({pre}(arg1, res1, iw, w + W_SUB, 0)) return 1;
  /* the force QP (its gains from the parameters, through pre), warm-started from and updating a copy
     of the memory's QP memory */
  memcpy(qp_out + QP_OUT_MEMORY, w + W_SAFE + MEMORY_SIZE + QP_MEMORY,
         HEXOCP_FORCE_QP_N_MEMORY * sizeof(casadi_real));
  qp_status = hexocp_force_qp_solve_ws(qp, w + W_QPIN + {qp_in["feet"]}, w + W_QPIN + {qp_in["support"]},
                                       w + W_QPIN + {qp_in["normal"]}, w + W_QPIN + {qp_in["com"]},
                                       w + W_QPIN + {qp_in["params"]}, qp_out + QP_OUT_MEMORY, qp_out, w + W_SUB);
  qp_out[QP_OUT_OK] = qp_status == HEXOCP_FORCE_QP_SOLVED ? 1. : 0.;
  /* the corrections, the two finish calls and the merge */
  arg1[0] = w + W_SAFE;
  arg1[1] = w + W_SAFE + MEMORY_SIZE;
  arg1[2] = arg[1];
  arg1[3] = arg[2];
  arg1[4] = w + W_MP;
  arg1[5] = w + W_CP;
  arg1[6] = w + W_ST;
  arg1[7] = w + W_GEO;
  arg1[8] = qp_out;
  res1[0] = res[0];
  res1[1] = res[0] ? res[0] + MEMORY_SIZE : 0;
  res1[2] = res[1];
  res1[3] = res[2];
  if ({post}(arg1, res1, iw, w + W_SUB, 0)) return 1;
  if (res[2] && w[W_BAD] > 0.5) res[2][0] += MEMORY_INVALID;
  return 0;
}}

/* CasADi's function API, with a static pool of OSQP workspaces (one per checked-out memory) */
static hexocp_force_qp_t {name}_pool[HEXOCP_TICK_MAX_MEM];
static int {name}_used[HEXOCP_TICK_MAX_MEM];

int {name}(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {{
  if (mem < 0 || mem >= HEXOCP_TICK_MAX_MEM || !{name}_used[mem]) return 1;
  return {name}_ws(arg, res, iw, w, &{name}_pool[mem]);
}}

int {name}_alloc_mem(void) {{ return {name}_checkout(); }}

int {name}_init_mem(int mem) {{
  if (mem < 0 || mem >= HEXOCP_TICK_MAX_MEM) return 1;
  hexocp_force_qp_init(&{name}_pool[mem]);
  return 0;
}}

void {name}_free_mem(int mem) {{ {name}_release(mem); }}

int {name}_checkout(void) {{
  int mem;
  for (mem = 0; mem < HEXOCP_TICK_MAX_MEM; ++mem) {{
    if (!{name}_used[mem]) {{
      {name}_used[mem] = 1;
      hexocp_force_qp_init(&{name}_pool[mem]);
      return mem;
    }}
  }}
  return -1;
}}

void {name}_release(int mem) {{
  if (mem >= 0 && mem < HEXOCP_TICK_MAX_MEM) {name}_used[mem] = 0;
}}

void {name}_incref(void) {{}}

void {name}_decref(void) {{}}

{sparsities}
{table("in", ports_in)}
{table("out", ports_out)}

casadi_int {name}_n_in(void) {{ return 3; }}

casadi_int {name}_n_out(void) {{ return 3; }}

casadi_real {name}_default_in(casadi_int i) {{
  (void) i;
  return 0;
}}

const char* {name}_name_in(casadi_int i) {{ return i >= 0 && i < 3 ? {name}_names_in[i] : 0; }}

const char* {name}_name_out(casadi_int i) {{ return i >= 0 && i < 3 ? {name}_names_out[i] : 0; }}

const casadi_int* {name}_sparsity_in(casadi_int i) {{ return i >= 0 && i < 3 ? {name}_sp_in[i] : 0; }}

const casadi_int* {name}_sparsity_out(casadi_int i) {{ return i >= 0 && i < 3 ? {name}_sp_out[i] : 0; }}

int {name}_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {{
  if (sz_arg) *sz_arg = {name}_SZ_ARG;
  if (sz_res) *sz_res = {name}_SZ_RES;
  if (sz_iw) *sz_iw = {name}_SZ_IW;
  if (sz_w) *sz_w = {name}_SZ_W;
  return 0;
}}

int {name}_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {{
  if (sz_arg) *sz_arg = {name}_SZ_ARG * sizeof(const casadi_real*);
  if (sz_res) *sz_res = {name}_SZ_RES * sizeof(casadi_real*);
  if (sz_iw) *sz_iw = {name}_SZ_IW * sizeof(casadi_int);
  if (sz_w) *sz_w = {name}_SZ_W * sizeof(casadi_real);
  return 0;
}}

/* the work layout fits the declared sizes (compile-time checks) */
typedef char {name}_w_fits[({name}_SZ_W >= W_SUB + SUB_W) ? 1 : -1];
typedef char {name}_arg_fits[({name}_SZ_ARG >= 3 + HX_MAX({pre}_SZ_ARG, {post}_SZ_ARG)) ? 1 : -1];
"""
    sizes["sz_w"] = n_mid + max(sub_w, qp_sz_w)
    header = header.replace("@SZ_W@", str(sizes["sz_w"]))
    return source, header, sizes


__all__ = ["COMPOSED_SCHEMES", "MEMORY_CHECK", "ComposedTick", "composed_tick", "tick_source"]
