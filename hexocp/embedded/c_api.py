"""The typed C API of the controller: ``hexocp_controller.h`` / ``hexocp_controller.c``.

Generated from the layouts (:mod:`hexocp.model.layout`, :data:`hexocp.control.controller.MEMORY`,
:data:`hexocp.control.schemes.SCHEME_TICK_MEMORY`) and the registry, so that it cannot drift from
them: a field added to SENSORS or PARAMETERS appears in the structs, their packing and the docs.

* ``hexocp_sensors_t`` and ``hexocp_parameters_t``: one named member per field, with its unit;
  ``hexocp_sensors_pack`` / ``hexocp_parameters_pack`` write the flat vectors of the ticks.
* ``hexocp_parameters_<preset>(p)``: the walking presets of ``robot_description/presets.toml``,
  the rules of the default variant (``hexocp``) and the default gains (and a preset's own gains);
  ``hexocp_parameters_variant_<variant>(p)`` sets the rules only, to a variant of
  ``robot_description/variants.toml`` (``paper``: the method as published; ``hexocp``), and
  ``hexocp_parameters_default_gains(p)`` the gains only.
* ``hexocp_controller_t``: the scheme, the parameters, the memory, the work vectors of the largest
  tick and the controller's own OSQP workspace. Static storage, no heap, no global: two
  controllers share nothing.
* ``hexocp_controller_init(ctl, scheme, parameters, sensors)``: the initial memory, computed in C
  from the measured joints (``hexocp_initial_memory``, equal to
  :func:`hexocp.control.controller.initial_memory`);
  ``hexocp_controller_step(ctl, sensors, J_target)``: one tick, returns its status bits;
  ``hexocp_status_string(status, buf)``: the names of the set bits.

Besides the status bits of the ticks, the API has one of its own, ``HEXOCP_STATUS_BAD_CALL``: a
NULL pointer, an unknown scheme or a controller that was not initialised; nothing is computed then
and ``J_target`` keeps the last targets (or is left alone when there are none).
"""

from __future__ import annotations

import numpy as np

from ..exceptions import CodegenError
from .literals import c_number

#: The schemes of the API, in the order of ``hexocp_scheme_t``: (enum suffix, tick, memory size key).
SCHEMES = (
    ("WO", "hexocp_wo_step"),
    ("WF", "hexocp_wf_step"),
    ("WV", "hexocp_wv_step"),
    ("WT", "hexocp_wt_step"),
    ("WFV", "hexocp_wfv_step"),
    ("WFT", "hexocp_wft_step"),
    ("WT_OCP", "hexocp_wt_ocp_step"),
)
#: The API's own status bit, above every bit of the ticks.
BAD_CALL = 1 << 14
#: Size of the buffer of ``hexocp_status_string``.
STATUS_STRING_SIZE = 256


def _number(x: float, digits: int = 17) -> str:
    """A C literal: 17 digits for the values read from the presets (exact), 12 for the values
    computed from the URDF (templates.COMMITTED_DIGITS: a last-ulp difference between machines must
    not make ``hexocp codegen --check`` flap)."""
    return c_number(float(x), digits)


def _members(layout) -> str:
    lines = []
    for f in layout.fields:
        decl = f"double {f.name};" if f.size == 1 else f"double {f.name}[{f.size}];"
        lines.append(f"  {decl:<28} /* [{f.unit}] {f.doc} */")
    return "\n".join(lines)


def _pack(layout, src: str, dst: str) -> str:
    lines, k = [], 0
    for f in layout.fields:
        if f.size == 1:
            lines.append(f"  {dst}[{k}] = {src}->{f.name};")
        else:
            lines.append(f"  for (i = 0; i < {f.size}; ++i) {dst}[{k} + i] = {src}->{f.name}[i];")
        k += f.size
    return "\n".join(lines)


def _unpack(layout, src: str, dst: str) -> str:
    lines, k = [], 0
    for f in layout.fields:
        if f.size == 1:
            lines.append(f"  {dst}->{f.name} = {src}[{k}];")
        else:
            lines.append(f"  for (i = 0; i < {f.size}; ++i) {dst}->{f.name}[i] = {src}[{k} + i];")
        k += f.size
    return "\n".join(lines)


def _set_fields(layout, values: dict, dst: str) -> str:
    lines = []
    for name, v in values.items():
        size = layout.slice(name).stop - layout.slice(name).start
        v = np.broadcast_to(np.asarray(v, dtype=float).reshape(-1), (size,))
        if size == 1:
            lines.append(f"  {dst}->{name} = {_number(v[0])};")
        else:
            lines += [f"  {dst}->{name}[{i}] = {_number(x)};" for i, x in enumerate(v)]
    return "\n".join(lines)


def _status_bits() -> tuple[list[tuple[str, int, str]], int, int]:
    from ..control.controller import ERROR_BITS, TickStatus
    from ..control.schemes import SCHEME_ERROR_BITS, SchemeStatus

    bits = [(b.name, int(b), "tick") for b in TickStatus] + [(b.name, int(b), "scheme") for b in SchemeStatus]
    if any(v >= BAD_CALL for _, v, _ in bits):
        raise CodegenError(f"a status bit of the ticks reaches the API's own bit {BAD_CALL}")
    return bits + [("BAD_CALL", BAD_CALL, "api")], int(ERROR_BITS), int(SCHEME_ERROR_BITS)


def _offsets(layout, prefix: str) -> str:
    out, k = [], 0
    for f in layout.fields:
        out.append(f"#define {prefix}_{f.name} {k} /* [{f.size}] {f.unit} */")
        k += f.size
    return "\n".join(out)


def controller_files(robot, names) -> dict[str, str]:
    """``{file: text}`` of ``hexocp_controller.h`` and ``.c``; ``names`` are the generated functions."""
    from ..control.controller import MEMORY
    from ..control.schemes import SCHEME_MEMORY, SCHEME_TICK_MEMORY
    from ..model.layout import GAIN_FIELDS, PARAMETERS, SENSORS
    from ..presets import _FIELDS, DEFAULT_VARIANT, VARIANTS, load_preset, load_variant, preset_names

    schemes = [(s, t) for s, t in SCHEMES if t in names]
    missing = [t for _, t in SCHEMES if t not in names]
    if missing or "hexocp_initial_memory" not in names:
        raise CodegenError(f"the controller API needs every tick and hexocp_initial_memory; missing {missing}")
    bits, error_bits, scheme_error_bits = _status_bits()
    corrected = {"WF", "WV", "WFV", "WFT"}
    qp = {"WF", "WFV", "WFT"}
    J0 = np.asarray(robot.J_nominal, dtype=float).reshape(-1)
    presets = []
    for p in preset_names():
        wp = load_preset(p)
        values = {n: getattr(wp, n) for n in _FIELDS}
        presets.append(
            f"""void hexocp_parameters_{p}(hexocp_parameters_t* p) {{
  if (!p) return;
  hexocp_parameters_variant_{DEFAULT_VARIANT}(p);
  hexocp_parameters_default_gains(p);
{_set_fields(PARAMETERS, {**values, **dict(wp.gains)}, "p")}
}}"""
        )
    gain_defaults = {f.name: f.default for f in GAIN_FIELDS}
    variants = [
        f"""void hexocp_parameters_variant_{v}(hexocp_parameters_t* p) {{
  if (!p) return;
{_set_fields(PARAMETERS, load_variant(v), "p")}
}}"""
        for v in VARIANTS
    ]
    variant_decls = "\n".join(
        f"void hexocp_parameters_variant_{v}(hexocp_parameters_t* p); /* the rules of variant {v} (variants.toml) */"
        for v in VARIANTS
    )
    max_macro = "0"
    for t in [*(t for _, t in schemes), "hexocp_initial_memory"]:
        max_macro = f"HX_API_MAX({t}_SZ_{{w}}, {max_macro})"
    enum = ",\n".join(f"  HEXOCP_SCHEME_{s} = {k}" for k, (s, _) in enumerate(schemes))
    bit_defines = "\n".join(f"#define HEXOCP_STATUS_{n} {v} /* {kind} */" for n, v, kind in bits)
    bit_table = ",\n".join(f'  {{{v}, "{n}"}}' for n, v, _ in bits)
    preset_decls = "\n".join(
        f"void hexocp_parameters_{p}(hexocp_parameters_t* p); "
        f"/* preset {p} of presets.toml, variant {DEFAULT_VARIANT}, default gains */"
        for p in preset_names()
    )
    dispatch = []
    for s, t in schemes:
        call = (
            f"{t}_ws(ctl->arg, ctl->res, ctl->iw, ctl->w, &ctl->force_qp)"
            if s in qp
            else f"{t}(ctl->arg, ctl->res, ctl->iw, ctl->w, 0)"
        )
        dispatch.append(f"    case HEXOCP_SCHEME_{s}:\n      rc = {call};\n      break;")
    memory_sizes = "\n".join(
        f"    case HEXOCP_SCHEME_{s}:\n      return {SCHEME_TICK_MEMORY.size if s in corrected else MEMORY.size};"
        for s, _ in schemes
    )
    uses_qp = " || ".join(f"scheme == HEXOCP_SCHEME_{s}" for s in sorted(qp))
    header = f"""/* The typed C API of the hexocp controller: sensors and parameters by name, one controller
 * struct, init and step. Generated by `hexocp codegen` (hexocp/embedded/c_api.py) from the layouts
 * of hexocp.model.layout and the registry: do not edit, regenerate. Units are SI; angles are
 * [yaw, pitch, roll]; 18-vectors are leg-major [leg1 x, y, z, leg2 ...].
 *
 *   static hexocp_controller_t ctl;                    (static storage: about sizeof ctl bytes)
 *   hexocp_parameters_table2(&par);
 *   hexocp_controller_init(&ctl, HEXOCP_SCHEME_WT, &par, &sensors);
 *   every 1 ms: status = hexocp_controller_step(&ctl, &sensors, J_target);
 *               if (!hexocp_status_ok(status)) ... hexocp_status_string(status, buf) names the bits
 *
 * No heap, no global: every controller holds its memory, its work vectors and its own OSQP
 * workspace, so two controllers can run side by side. The CasADi sqpmethod inside
 * HEXOCP_SCHEME_WT_OCP re-sets one static struct of pointers at every call: run WT_OCP
 * controllers from one thread. */
#ifndef HEXOCP_CONTROLLER_H
#define HEXOCP_CONTROLLER_H

#include "hexocp.h"

#ifdef __cplusplus
extern "C" {{
#endif

#define HEXOCP_N_SENSORS {SENSORS.size}
#define HEXOCP_N_PARAMETERS {PARAMETERS.size}
#define HEXOCP_N_MEMORY_BASE {MEMORY.size} /* MEMORY: WO, WT, WT_OCP */
#define HEXOCP_N_MEMORY_MAX {SCHEME_TICK_MEMORY.size} /* MEMORY, SCHEME_MEMORY ({SCHEME_MEMORY.size}): the others */
#define HEXOCP_N_JOINTS 18

/* the robot of the URDF the code was generated from ({robot.name}) */
#define HEXOCP_TOTAL_MASS {_number(robot.total_mass, 12)} /* [kg] */
/* the nominal joints [m, m, rad], an initializer: double J[18] = HEXOCP_J_NOMINAL; */
#define HEXOCP_J_NOMINAL {{{", ".join(_number(v, 12) for v in J0)}}}

typedef enum {{
{enum},
  HEXOCP_N_SCHEMES = {len(schemes)}
}} hexocp_scheme_t;

/* status bits: the ticks' (hexocp.control.controller.TickStatus, hexocp.control.schemes.SchemeStatus)
   and the API's own BAD_CALL */
{bit_defines}
#define HEXOCP_STATUS_ERRORS_BASE {error_bits} /* the bits that mean "not ok" for WO, WT, WT_OCP */
#define HEXOCP_STATUS_ERRORS ({scheme_error_bits} | HEXOCP_STATUS_BAD_CALL) /* "not ok" for every scheme */
#define HEXOCP_STATUS_STRING_SIZE {STATUS_STRING_SIZE}

/* offsets of the memory fields in hexocp_controller_t.memory (field names as in the manifest) */
{_offsets(SCHEME_TICK_MEMORY, "HEXOCP_MEMORY")}

/* the sensors of one tick (hexocp.model.layout.SENSORS) */
typedef struct {{
{_members(SENSORS)}
}} hexocp_sensors_t;

/* the walking parameters, the rules that the paper does not state (their values per variant:
   hexocp_parameters_variant_*), and the gains of the corrected schemes (hexocp.model.layout.PARAMETERS) */
typedef struct {{
{_members(PARAMETERS)}
}} hexocp_parameters_t;

#define HX_API_MAX(a, b) ((a) > (b) ? (a) : (b))
#define HEXOCP_CONTROLLER_SZ_ARG {max_macro.format(w="ARG")}
#define HEXOCP_CONTROLLER_SZ_RES {max_macro.format(w="RES")}
#define HEXOCP_CONTROLLER_SZ_IW {max_macro.format(w="IW")}
#define HEXOCP_CONTROLLER_SZ_W {max_macro.format(w="W")}

/* one controller: fill it with hexocp_controller_init, then call hexocp_controller_step every tick */
typedef struct {{
  hexocp_scheme_t scheme;
  int initialized;                   /* 1 after a successful hexocp_controller_init */
  long ticks;                        /* ticks since hexocp_controller_init */
  hexocp_parameters_t parameters;    /* may be changed between two ticks */
  double memory[HEXOCP_N_MEMORY_MAX];      /* the tick's memory (HEXOCP_MEMORY_* offsets) */
  double memory_next[HEXOCP_N_MEMORY_MAX];
  double sensors[HEXOCP_N_SENSORS];        /* the last sensors, packed */
  double parameter_vector[HEXOCP_N_PARAMETERS];
  double J_target[HEXOCP_N_JOINTS];        /* the last targets [m, m, rad] */
  double status;                           /* the last status */
  const casadi_real* arg[HEXOCP_CONTROLLER_SZ_ARG + 1];
  casadi_real* res[HEXOCP_CONTROLLER_SZ_RES + 1];
  casadi_int iw[HEXOCP_CONTROLLER_SZ_IW + 1];
  casadi_real w[HEXOCP_CONTROLLER_SZ_W + 1];
  hexocp_force_qp_t force_qp;              /* this controller's OSQP workspace (WF, WFV, WFT) */
}} hexocp_controller_t;

/* the structs to and from the flat vectors of the ticks (the layouts' order) */
void hexocp_sensors_pack(const hexocp_sensors_t* s, double out[HEXOCP_N_SENSORS]);
void hexocp_sensors_unpack(const double v[HEXOCP_N_SENSORS], hexocp_sensors_t* s);
void hexocp_parameters_pack(const hexocp_parameters_t* p, double out[HEXOCP_N_PARAMETERS]);
void hexocp_parameters_unpack(const double v[HEXOCP_N_PARAMETERS], hexocp_parameters_t* p);
void hexocp_parameters_default_gains(hexocp_parameters_t* p); /* the gains only: their defaults */
{variant_decls}
{preset_decls}

/* The memory size of a scheme's tick (0 for an unknown scheme). */
int hexocp_scheme_memory_size(hexocp_scheme_t scheme);

/* Starts a controller: the initial memory from the measured joints of `sensors`, in C. Returns 0,
   or HEXOCP_STATUS_BAD_CALL (NULL pointer, unknown scheme). */
int hexocp_controller_init(hexocp_controller_t* ctl, hexocp_scheme_t scheme, const hexocp_parameters_t* parameters,
                           const hexocp_sensors_t* sensors);

/* One tick: J_target[18] receives the actuator targets [m, m, rad]; returns the status bits. */
int hexocp_controller_step(hexocp_controller_t* ctl, const hexocp_sensors_t* sensors, double J_target[18]);

/* 1 if no bit of `status` means "not ok" (HEXOCP_STATUS_ERRORS). */
int hexocp_status_ok(int status);

/* The names of the bits set in `status`, "OK" for 0, joined by '|', in buf (HEXOCP_STATUS_STRING_SIZE
   chars); returns buf. Reentrant. */
const char* hexocp_status_string(int status, char buf[HEXOCP_STATUS_STRING_SIZE]);

#ifdef __cplusplus
}} /* extern "C" */
#endif

#endif /* HEXOCP_CONTROLLER_H */
"""
    source = f"""/* The typed C API of the hexocp controller (see hexocp_controller.h).
 * Generated by `hexocp codegen` (hexocp/embedded/c_api.py): do not edit, regenerate.
 * Plain C99: compiles with -std=c99 -Wall -Wextra -Werror -pedantic. No heap allocation, no global. */
#include <string.h>

#include "hexocp_controller.h"

void hexocp_sensors_pack(const hexocp_sensors_t* s, double out[HEXOCP_N_SENSORS]) {{
  int i;
{_pack(SENSORS, "s", "out")}
  (void) i;
}}

void hexocp_sensors_unpack(const double v[HEXOCP_N_SENSORS], hexocp_sensors_t* s) {{
  int i;
{_unpack(SENSORS, "v", "s")}
  (void) i;
}}

void hexocp_parameters_pack(const hexocp_parameters_t* p, double out[HEXOCP_N_PARAMETERS]) {{
  int i;
{_pack(PARAMETERS, "p", "out")}
  (void) i;
}}

void hexocp_parameters_unpack(const double v[HEXOCP_N_PARAMETERS], hexocp_parameters_t* p) {{
  int i;
{_unpack(PARAMETERS, "v", "p")}
  (void) i;
}}

void hexocp_parameters_default_gains(hexocp_parameters_t* p) {{
  if (!p) return;
{_set_fields(PARAMETERS, gain_defaults, "p")}
}}

{chr(10).join(variants)}

{chr(10).join(presets)}

int hexocp_scheme_memory_size(hexocp_scheme_t scheme) {{
  switch (scheme) {{
{memory_sizes}
    default:
      return 0;
  }}
}}

int hexocp_controller_init(hexocp_controller_t* ctl, hexocp_scheme_t scheme, const hexocp_parameters_t* parameters,
                           const hexocp_sensors_t* sensors) {{
  if (!ctl) return HEXOCP_STATUS_BAD_CALL;
  ctl->initialized = 0;
  if (!parameters || !sensors || hexocp_scheme_memory_size(scheme) == 0) return HEXOCP_STATUS_BAD_CALL;
  ctl->scheme = scheme;
  ctl->ticks = 0;
  ctl->parameters = *parameters;
  ctl->status = 0;
  memset(ctl->memory, 0, sizeof ctl->memory);
  hexocp_sensors_pack(sensors, ctl->sensors);
  ctl->arg[0] = ctl->sensors;
  ctl->res[0] = ctl->memory;
  ctl->res[1] = ctl->memory + HEXOCP_N_MEMORY_BASE;
  if (hexocp_initial_memory(ctl->arg, ctl->res, ctl->iw, ctl->w, 0)) return HEXOCP_STATUS_BAD_CALL;
  memcpy(ctl->J_target, ctl->memory + HEXOCP_MEMORY_J_cmd, sizeof ctl->J_target);
  if ({uses_qp}) hexocp_force_qp_init(&ctl->force_qp);
  ctl->initialized = 1;
  return 0;
}}

int hexocp_controller_step(hexocp_controller_t* ctl, const hexocp_sensors_t* sensors, double J_target[18]) {{
  int rc, n;
  if (!ctl || !ctl->initialized || !sensors || !J_target) {{
    if (ctl && ctl->initialized && J_target) memcpy(J_target, ctl->J_target, sizeof ctl->J_target);
    return HEXOCP_STATUS_BAD_CALL;
  }}
  n = hexocp_scheme_memory_size(ctl->scheme);
  hexocp_sensors_pack(sensors, ctl->sensors);
  hexocp_parameters_pack(&ctl->parameters, ctl->parameter_vector);
  ctl->arg[0] = ctl->memory;
  ctl->arg[1] = ctl->sensors;
  ctl->arg[2] = ctl->parameter_vector;
  ctl->res[0] = ctl->memory_next;
  ctl->res[1] = ctl->J_target;
  ctl->res[2] = &ctl->status;
  switch (ctl->scheme) {{
{chr(10).join(dispatch)}
    default:
      rc = 1;
      break;
  }}
  if (rc != 0) {{ /* the generated functions do not fail on any input: a broken build */
    memcpy(J_target, ctl->memory + HEXOCP_MEMORY_J_cmd, sizeof ctl->J_target);
    return HEXOCP_STATUS_BAD_CALL;
  }}
  memcpy(ctl->memory, ctl->memory_next, (size_t) n * sizeof(double));
  memcpy(J_target, ctl->J_target, sizeof ctl->J_target);
  ctl->ticks += 1;
  return (int) ctl->status;
}}

int hexocp_status_ok(int status) {{ return (status & HEXOCP_STATUS_ERRORS) == 0; }}

static const struct {{
  int bit;
  const char* name;
}} hexocp_status_names[] = {{
{bit_table}
}};

const char* hexocp_status_string(int status, char buf[HEXOCP_STATUS_STRING_SIZE]) {{
  size_t k, used = 0;
  if (!buf) return "";
  buf[0] = '\\0';
  if (status == 0) {{
    strcpy(buf, "OK");
    return buf;
  }}
  for (k = 0; k < sizeof hexocp_status_names / sizeof hexocp_status_names[0]; ++k) {{
    if (status & hexocp_status_names[k].bit) {{
      size_t len = strlen(hexocp_status_names[k].name);
      if (used + len + 2 > HEXOCP_STATUS_STRING_SIZE) break;
      if (used) buf[used++] = '|';
      memcpy(buf + used, hexocp_status_names[k].name, len + 1);
      used += len;
      status &= ~hexocp_status_names[k].bit;
    }}
  }}
  if (status != 0 && used + 9 < HEXOCP_STATUS_STRING_SIZE) strcpy(buf + used, used ? "|UNKNOWN" : "UNKNOWN");
  return buf;
}}
"""
    return {"hexocp_controller.h": header, "hexocp_controller.c": source}


__all__ = ["BAD_CALL", "SCHEMES", "STATUS_STRING_SIZE", "controller_files"]
