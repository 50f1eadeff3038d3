"""The ticks of WF, WFV and WFT in C: their CasADi halves around the embedded OSQP force QP.

A corrected tick (:mod:`hexocp.control.schemes`) is ``pre`` (the base plan and the measured
geometry), the force QP, and ``post`` (the corrections, the two finish calls and the merge). The
QP is OSQP, not a CasADi Function, so the tick is composed in C. :func:`composed_tick` gives the
CasADi-generated units:

* ``hexocp_scheme_memory_check``: a memory with a non-finite entry, or a ``cycle_status`` that is no
  set of tick bits, restarts from zeros;
* ``hexocp_<s>_pre`` and ``hexocp_<s>_post``: the halves, which call the base scheme's generated
  plan and finish (:mod:`.linking`).

:func:`tick_source` writes ``hexocp_<s>_step.c`` / ``.h`` around them: the same signature as every
other tick, ``(memory[412], sensors[45], parameters[PARAMETERS]) -> (memory'[412], J_target[18],
status[1])`` with the memory :data:`hexocp.control.schemes.SCHEME_TICK_MEMORY`, and CasADi's
function API (``_work``, ``_n_in``, ``_sparsity_in``, ``_checkout``, ...); their C is the
:mod:`string.Template` files ``c_templates/ticks/composed_tick.in.c`` and ``.in.h``. One tick is::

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

from ..control import scheme_table
from ..exceptions import CodegenError
from .linking import renamed
from .template_files import render

#: The schemes whose tick is composed in C (a force QP in the tick: scheme_table.QP_SCHEMES).
COMPOSED_SCHEMES = scheme_table.QP_SCHEMES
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
    sizes = {"sz_arg": sz_arg, "sz_res": sz_res, "sz_iw": sz_iw, "sz_w": n_mid + max(sub_w, qp_sz_w)}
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
    common = {"name": name, "scheme": scheme, "memory_check": MEMORY_CHECK, "pre": pre, "post": post}
    header = render(
        "ticks/composed_tick.in.h",
        **common,
        upper=upper,
        n_tick_memory=str(SCHEME_TICK_MEMORY.size),
        n_memory=str(MEMORY.size),
        n_scheme_memory=str(SCHEME_MEMORY.size),
        sz_arg=str(sz_arg),
        sz_res=str(sz_res),
        sz_iw=str(sz_iw),
        sz_w=str(sizes["sz_w"]),
    )
    source = render(
        "ticks/composed_tick.in.c",
        **common,
        n_memory=str(MEMORY.size),
        qp_memory=str(qpm),
        qp_out_ok=str(QP_OUT.slice("ok").start),
        qp_out_memory=str(QP_OUT.slice("memory").start),
        memory_invalid=str(int(TickStatus.MEMORY_INVALID)),
        offsets=defines,
        w_sub=str(n_mid),
        qp_feet=str(qp_in["feet"]),
        qp_support=str(qp_in["support"]),
        qp_normal=str(qp_in["normal"]),
        qp_com=str(qp_in["com"]),
        qp_params=str(qp_in["params"]),
        sparsities=sparsities,
        table_in=table("in", ports_in),
        table_out=table("out", ports_out),
    )
    return source, header, sizes


__all__ = ["COMPOSED_SCHEMES", "MEMORY_CHECK", "ComposedTick", "composed_tick", "tick_source"]
