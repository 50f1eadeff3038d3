"""The generated C on other targets: aarch64 Linux (run under qemu), a Cortex-M7 (sizes), and the
sanitizer and libFuzzer builds of clang.

* :func:`build_programs`: the example and the C tests of a generated folder, built with any
  toolchain (the library objects with :func:`hexocp.embedded.build.build_objects`, then the
  programs linked against their archive).
* :func:`cortex_m7_sizes`: every tick linked alone into a bare-metal Cortex-M7 program (a ``main``
  that calls it once on static work vectors; newlib's ``nosys`` stubs; ``--gc-sections``), and the
  controller API with every scheme; ``arm-none-eabi-size`` gives flash (``text``) and RAM (``data``
  + ``bss``, which holds the static work vectors). The result is ``solvers/sizes.json``
  (:func:`write_sizes` / :func:`check_sizes`): a separate, committed and checked file, not part of
  ``manifest.json``, because it depends on the cross compiler (its version is recorded).

The flags are those of the issue: ``-O2 -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb``.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from collections.abc import Sequence
from pathlib import Path

from ..exceptions import CodegenError
from .build import build_static, include_dirs, read_manifest, run_compiler
from .options import STRICT_FLAGS

#: The aarch64 Linux cross compiler and its emulator (Debian: gcc-aarch64-linux-gnu, qemu-user).
AARCH64_CC = "aarch64-linux-gnu-gcc"
AARCH64_QEMU = ("qemu-aarch64", "-L", "/usr/aarch64-linux-gnu")
#: The Cortex-M7 toolchain (Debian: gcc-arm-none-eabi, libnewlib-arm-none-eabi) and its flags.
ARM_CC = "arm-none-eabi-gcc"
ARM_SIZE = "arm-none-eabi-size"
CORTEX_M7_FLAGS = ("-O2", "-mcpu=cortex-m7", "-mfpu=fpv5-d16", "-mfloat-abi=hard", "-mthumb")
CORTEX_M7_SECTIONS = ("-ffunction-sections", "-fdata-sections")
CORTEX_M7_LINK = ("--specs=nosys.specs", "-Wl,--gc-sections")
#: The committed size report (next to manifest.json, not in it).
SIZES_FILE = "sizes.json"
SIZES_FORMAT = 1


def require_tool(name: str) -> str:
    """The path of the tool ``name``, or :class:`CodegenError` naming the Debian package."""
    path = shutil.which(name)
    if path is None:
        package = {
            AARCH64_CC: "gcc-aarch64-linux-gnu",
            "qemu-aarch64": "qemu-user",
            ARM_CC: "gcc-arm-none-eabi libnewlib-arm-none-eabi",
            ARM_SIZE: "gcc-arm-none-eabi (binutils-arm-none-eabi)",
            "arm-none-eabi-nm": "gcc-arm-none-eabi (binutils-arm-none-eabi)",
            "clang": "clang",
        }.get(name, name)
        raise CodegenError(f"{name} not found: apt-get install {package}")
    return path


def build_programs(
    directory,
    out_dir,
    cc: Sequence[str],
    *,
    opt: str = "-O2",
    flags: Sequence[str] = (),
    link: Sequence[str] = (),
    programs: Sequence[str] = ("example/main.c", "tests/test_hexocp.c"),
) -> dict[str, Path]:
    """Build the library of ``directory`` with the compiler ``cc`` and link ``programs`` against it.

    Args:
        out_dir: where the objects and programs go (a cache keyed by content, per toolchain).
        flags: more compile flags for every source (e.g. sanitizers); they are also linked.
        link: more link flags of the programs.

    Returns:
        ``{program source: executable}``.
    """
    directory, out = Path(directory), Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lib = build_static(directory, opt, out, cc=cc, extra=tuple(flags))
    incs = [f"-I{p}" for p in include_dirs(directory)]
    exes = {}
    for prog in programs:
        exe = out / (Path(prog).stem + "-" + lib.stem.split("-")[-1])
        run_compiler(
            [*cc, *STRICT_FLAGS, opt, *flags, *incs, str(directory / prog), str(lib), *link, "-o", str(exe), "-lm"]
        )
        exes[prog] = exe
    return exes


def _bare_main(tick: str) -> str:
    return f"""/* one call of {tick} on static work vectors: the size report of a Cortex-M7 build */
#include "{tick}.h"

#define HX_MAX1(n) ((n) > 0 ? (n) : 1)
static const casadi_real *arg[HX_MAX1({tick}_SZ_ARG)];
static casadi_real *res[HX_MAX1({tick}_SZ_RES)];
static casadi_int iw[HX_MAX1({tick}_SZ_IW)];
static casadi_real w[HX_MAX1({tick}_SZ_W)];
volatile int hexocp_size_report_rc;

int main(void) {{
  hexocp_size_report_rc = {tick}(arg, res, iw, w, 0);
  return 0;
}}
"""


_API_MAIN = """/* every scheme through the typed API: the size report of the whole controller */
#include <string.h>

#include "hexocp_controller.h"

static hexocp_controller_t ctl;
volatile int hexocp_size_report_rc;

int main(void) {
  hexocp_parameters_t par;
  hexocp_sensors_t s;
  double J[18];
  int k;
  memset(&s, 0, sizeof s);
  hexocp_parameters_table2(&par);
  for (k = 0; k < HEXOCP_N_SCHEMES; ++k) {
    hexocp_controller_init(&ctl, (hexocp_scheme_t) k, &par, &s);
    hexocp_size_report_rc += hexocp_controller_step(&ctl, &s, J);
  }
  return 0;
}
"""

_EMPTY_MAIN = """/* nothing: the size of newlib's start-up code alone */
volatile int hexocp_size_report_rc;

int main(void) { return hexocp_size_report_rc; }
"""


def _size(path: Path) -> dict[str, int]:
    out = subprocess.run([require_tool(ARM_SIZE), "-A", str(path)], capture_output=True, text=True, check=True).stdout
    sections = {}
    for line in out.splitlines()[2:]:
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith("."):
            sections[parts[0]] = int(parts[1])
    flash = sum(v for k, v in sections.items() if k in (".text", ".rodata", ".ARM.exidx", ".init_array", ".fini_array"))
    text = sum(v for k, v in sections.items() if k in (".text", ".rodata", ".ARM.exidx"))
    data, bss = sections.get(".data", 0), sections.get(".bss", 0)
    return {"text": text, "data": data, "bss": bss, "flash": flash + data, "ram": data + bss}


def cortex_m7_sizes(directory, out_dir) -> dict:
    """Flash and RAM of every tick linked alone, of the whole controller API, and of an empty
    program, for a Cortex-M7 (``text`` = code and constants; ``flash`` = text, the init tables and
    the initial data; ``ram`` = data + bss, the static work vectors included)."""
    directory, out = Path(directory), Path(out_dir)
    cc = [require_tool(ARM_CC)]
    flags = (*CORTEX_M7_FLAGS, *CORTEX_M7_SECTIONS)
    lib = build_static(directory, "-O2", out, cc=cc, extra=flags[1:])
    incs = [f"-I{p}" for p in include_dirs(directory)]
    manifest = read_manifest(directory)
    work = {f["name"]: f["work_bytes"]["total"] for f in manifest["functions"]}
    ticks = [f["name"] for f in manifest["functions"] if f["name"].endswith("_step")]

    def program(name, text):
        src, elf = out / f"size_{name}.c", out / f"size_{name}.elf"
        src.write_text(text)
        run_compiler([*cc, *STRICT_FLAGS, *flags, *incs, str(src), str(lib), *CORTEX_M7_LINK, "-o", str(elf), "-lm"])
        return _size(elf)

    report = {"empty_program": program("empty", _EMPTY_MAIN), "ticks": {}}
    for tick in ticks:
        size = program(tick, _bare_main(tick))
        size["work_bytes"] = work[tick]
        report["ticks"][tick] = size
    if "hexocp_controller.c" in {s["path"] for s in manifest["sources"]}:
        report["controller_api"] = program("controller", _API_MAIN)
    return report


def toolchain_version() -> str:
    """The first line of ``arm-none-eabi-gcc --version``."""
    out = subprocess.run([require_tool(ARM_CC), "--version"], capture_output=True, text=True, check=True).stdout
    return out.splitlines()[0].strip()


def render_sizes(directory, out_dir) -> str:
    """The text of ``sizes.json`` for the generated folder ``directory``."""
    manifest = read_manifest(directory)
    report = {
        "format": SIZES_FORMAT,
        "target": "Cortex-M7, double-precision FPU, bare metal (newlib nosys)",
        "compiler": toolchain_version(),
        "flags": [*CORTEX_M7_FLAGS, *CORTEX_M7_SECTIONS],
        "link": list(CORTEX_M7_LINK),
        "sources_sha256": {k: v for k, v in manifest["files"].items() if k.endswith((".c", ".h"))},
        "units": "bytes; text = code + constants; flash = text + init tables + initial data; ram = data + bss",
        **cortex_m7_sizes(directory, out_dir),
    }
    return json.dumps(report, indent=2, sort_keys=True) + "\n"


def write_sizes(directory, out_dir) -> Path:
    """Write ``<directory>/sizes.json``."""
    path = Path(directory) / SIZES_FILE
    path.write_text(render_sizes(directory, out_dir))
    return path


def check_sizes(directory, out_dir) -> bool:
    """True if ``<directory>/sizes.json`` is what :func:`render_sizes` gives now."""
    path = Path(directory) / SIZES_FILE
    return path.is_file() and path.read_text() == render_sizes(directory, out_dir)


__all__ = [
    "AARCH64_CC",
    "AARCH64_QEMU",
    "ARM_CC",
    "CORTEX_M7_FLAGS",
    "SIZES_FILE",
    "build_programs",
    "check_sizes",
    "cortex_m7_sizes",
    "render_sizes",
    "require_tool",
    "write_sizes",
]
