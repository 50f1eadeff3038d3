"""The generated C bare metal on an emulated Cortex-M7: ``qemu-system-arm -M mps2-an500``.

The controller API replays recorded closed-loop sensor traces (``c_templates/cortex_m7/replay.c``)
twice: built for the host, and built with ``arm-none-eabi-gcc`` and newlib for the Cortex-M7 of
the MPS2 FPGA image AN500, run in qemu with its input and output files on the host through
semihosting. The two outputs are compared (``tests/embedded/test_cortex_m7.py``).

* The board, as qemu 7.2 models it (its monitor's ``info mtree``): a Cortex-M7 with the FPv5-D16
  double-precision FPU (the program prints MVFR0), 4 MB of ZBT SSRAM1 at 0 (the code: the vector
  table at 0), 4 MB of ZBT SSRAM2&3 at 0x20000000 (data, bss, heap and stack), 16 MB of PSRAM at
  0x60000000 (unused). :data:`LINKER_SCRIPT` lays the program out on it.
* The start-up (``c_templates/cortex_m7/startup.c``) replaces newlib's crt0: vector table, reset
  handler, FPU enable, ``.data`` and ``.bss``, semihosting (librdimon), ``main``, exit.
* The flags are those of the size report (:data:`hexocp.embedded.targets.CORTEX_M7_FLAGS`:
  ``-O2 -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb``), with
  ``-ffunction-sections -fdata-sections`` and ``--gc-sections``; the library objects are those of
  the size report.
* Instructions per tick: a TCG plugin (``c_templates/cortex_m7/qemu_insn_count.c``, built for the
  host) counts the guest instructions executed and writes the count whenever the guest reaches
  ``hexocp_m7_mark``, which the replay calls just before and after each tick. These are counts of
  executed instructions, not cycles: qemu models no pipeline, cache, flash wait state or FPU
  latency.
"""

from __future__ import annotations

import re
import struct
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..control import scheme_table
from ..exceptions import CodegenError
from ..model.layout import PARAMETERS, SENSORS
from .build import build_dir, build_static, include_dirs, require_compiler, run_compiler
from .options import STRICT_FLAGS
from .targets import ARM_CC, CORTEX_M7_FLAGS, CORTEX_M7_SECTIONS, require_tool
from .template_files import constant

#: The emulator (Debian: qemu-system-arm) and its board.
QEMU = "qemu-system-arm"
MACHINE = "mps2-an500"
#: qemu's options: no display, no serial port, semihosting to the host's files and console.
QEMU_OPTIONS = ("-nographic", "-monitor", "none", "-serial", "none", "-semihosting-config", "enable=on,target=native")
#: The link: no C library start-up file (startup.c replaces it), newlib with semihosting (rdimon).
M7_LINK = ("-nostartfiles", "--specs=rdimon.specs", "-Wl,--gc-sections")
#: The schemes in the order of their numbers in ``hexocp_scheme_t`` (hexocp_controller.h): the
#: rows of the scheme table.
API_SCHEMES = tuple(s.name for s in scheme_table.TABLE)
#: The files of the replay, in its working directory.
TRACE_FILE, OUTPUT_FILE, COUNT_FILE = "trace.bin", "replay.bin", "insn_count.txt"

LINKER_SCRIPT = """\
/* hexocp: a bare-metal program on the MPS2 FPGA image AN500 (Cortex-M7) as qemu-system-arm models
   it (hexocp/embedded/cortex_m7.py). Memory map (qemu's monitor, info mtree):
     0x00000000-0x003fffff  ZBT SSRAM1, 4 MB: the code and constants, the vector table at 0
     0x20000000-0x203fffff  ZBT SSRAM2&3, 4 MB: data, bss, the heap (newlib's sbrk) and the stack
     0x60000000-0x60ffffff  PSRAM, 16 MB: unused */
MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(hexocp_m7_reset)
/* the stack at the top of the RAM, growing down; newlib's sbrk lets the heap grow up to it */
__stack_top = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))          /* at 0: the initial stack pointer and the reset handler */
    *(.text .text.*)
    *(.rodata .rodata.*)
    KEEP(*(.init .fini))
    . = ALIGN(4);
  } > CODE

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > CODE   /* newlib's unwind tables */

  .init_array : { KEEP(*(SORT(.init_array.*) .init_array)) } > CODE
  .fini_array : { KEEP(*(SORT(.fini_array.*) .fini_array)) } > CODE

  /* initialised data: stored after the code, copied to the RAM by the reset handler */
  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > CODE
  __data_load = LOADADDR(.data);

  /* zeroed by the reset handler: the controller and the work vectors */
  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  end = ALIGN(8);              /* the start of the heap, for newlib */
}
"""


def _write(path: Path, text: str) -> Path:
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)
    return path


@dataclass(frozen=True)
class Programs:
    """The replay built for both targets.

    Attributes:
        host: the host executable.
        m7: the Cortex-M7 ELF.
        map: the linker map of the ELF (its memory use).
    """

    host: Path
    m7: Path
    map: Path


def build_replay(directory, out_dir) -> Programs:
    """The replay program of ``c_templates/cortex_m7/replay.c`` against the generated C of
    ``directory``, for the host (its default compiler, the strict flags, ``-O2``) and for the
    Cortex-M7 (the flags of the size report, this module's start-up and linker script).

    The library objects come from the build cache of ``directory``
    (:func:`hexocp.embedded.build.build_dir`): the host's are those of the library that Python
    loads, the M7's those of the size report (``cortex-m7/``). The programs go to ``out_dir``.
    """
    directory, out = Path(directory), Path(out_dir)
    cache = build_dir(directory)
    out.mkdir(parents=True, exist_ok=True)
    src = {name: _write(out / name, constant(f"cortex_m7/{name}")) for name in ("replay.c", "startup.c")}
    ld = _write(out / "mps2_an500.ld", LINKER_SCRIPT)
    incs = [f"-I{p}" for p in include_dirs(directory)]
    host_lib = build_static(directory, "-O2", cache)
    host = out / "replay-host"
    run_compiler(
        [*require_compiler(), *STRICT_FLAGS, "-O2", *incs, str(src["replay.c"]), str(host_lib), "-o", str(host), "-lm"]
    )
    cc = [require_tool(ARM_CC)]
    flags = (*CORTEX_M7_FLAGS, *CORTEX_M7_SECTIONS)
    m7_lib = build_static(directory, "-O2", cache / "cortex-m7", cc=cc, extra=flags[1:])
    elf, link_map = out / "replay-m7.elf", out / "replay-m7.map"
    cmd = [*cc, *STRICT_FLAGS, *flags, *incs, str(src["startup.c"]), str(src["replay.c"]), str(m7_lib)]
    run_compiler([*cmd, "-T", str(ld), *M7_LINK, f"-Wl,-Map={link_map}", "-o", str(elf), "-lm"])
    return Programs(host, elf, link_map)


def build_counter_plugin(out_dir) -> Path:
    """The qemu plugin ``c_templates/cortex_m7/qemu_insn_count.c``, built for the host."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    src = _write(out / "qemu_insn_count.c", constant("cortex_m7/qemu_insn_count.c"))
    lib = out / "libinsn_count.so"
    run_compiler([*require_compiler(), *STRICT_FLAGS, "-O2", "-shared", "-fPIC", str(src), "-o", str(lib)])
    return lib


def symbol_address(elf, name: str) -> int:
    """The address of the symbol ``name`` in ``elf`` (``arm-none-eabi-nm``; a Thumb function's
    address without its Thumb bit)."""
    nm = require_tool("arm-none-eabi-nm")
    out = subprocess.run([nm, str(elf)], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[2] == name:
            return int(parts[0], 16) & ~1
    raise CodegenError(f"no symbol {name} in {elf}")


def memory_use(elf) -> dict[str, int]:
    """The bytes of the ELF's sections: ``code`` (.text, .ARM.exidx, init tables), ``data``
    (initialised, stored in the code memory too) and ``bss`` (``arm-none-eabi-size -A``)."""
    size = require_tool("arm-none-eabi-size")
    out = subprocess.run([size, "-A", str(elf)], capture_output=True, text=True, check=True).stdout
    sec = {}
    for line in out.splitlines()[2:]:
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith("."):
            sec[parts[0]] = int(parts[1])
    code = sum(v for k, v in sec.items() if k in (".text", ".ARM.exidx", ".init_array", ".fini_array"))
    return {"code": code, "data": sec.get(".data", 0), "bss": sec.get(".bss", 0)}


@dataclass(frozen=True)
class Run:
    """One recorded trace to replay.

    Attributes:
        scheme: one of :data:`API_SCHEMES`.
        parameters: the PARAMETERS vector (PARAMETERS.size,).
        sensors: the SENSORS vector of every tick (ticks, SENSORS.size); the controller starts
            from the first.
    """

    scheme: str
    parameters: np.ndarray
    sensors: np.ndarray

    def __post_init__(self):
        if self.scheme not in API_SCHEMES:
            raise CodegenError(f"scheme {self.scheme!r} is not one of {API_SCHEMES}")
        if np.shape(self.parameters) != (PARAMETERS.size,):
            raise CodegenError(f"parameters of shape {np.shape(self.parameters)}: want ({PARAMETERS.size},)")
        if np.ndim(self.sensors) != 2 or np.shape(self.sensors)[1] != SENSORS.size or len(self.sensors) < 1:
            raise CodegenError(f"sensors of shape {np.shape(self.sensors)}: want (ticks >= 1, {SENSORS.size})")


def write_trace(path, runs: Sequence[Run]) -> Path:
    """``trace.bin`` (the format of replay.c: little-endian int32 and doubles)."""
    chunks = [struct.pack("<i", len(runs))]
    for r in runs:
        chunks.append(struct.pack("<ii", API_SCHEMES.index(r.scheme), len(r.sensors)))
        chunks.append(np.asarray(r.parameters, dtype="<f8").tobytes())
        chunks.append(np.ascontiguousarray(r.sensors, dtype="<f8").tobytes())
    path = Path(path)
    path.write_bytes(b"".join(chunks))
    return path


def read_output(path, runs: Sequence[Run]) -> list[tuple[np.ndarray, np.ndarray]]:
    """``replay.bin``: per run, the targets (ticks, 18) [m, m, rad] and the status bits (ticks,)."""
    data = np.fromfile(path, dtype="<f8")
    want = sum(len(r.sensors) for r in runs) * 19
    if data.size != want:
        raise CodegenError(f"{path}: {data.size} doubles, want {want}")
    out, at = [], 0
    for r in runs:
        rows = data[at : at + 19 * len(r.sensors)].reshape(len(r.sensors), 19)
        at += rows.size
        out.append((rows[:, :18].copy(), rows[:, 18].astype(np.int64)))
    return out


def run_host(exe, workdir, timeout: float = 1200) -> str:
    """Run the host replay in ``workdir`` (which holds trace.bin); its standard output."""
    proc = subprocess.run([str(exe)], capture_output=True, text=True, cwd=workdir, timeout=timeout)
    if proc.returncode != 0:
        raise CodegenError(f"{exe} exited with {proc.returncode}:\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    return proc.stdout


def run_qemu(elf, workdir, plugin=None, marker: int | None = None, timeout: float = 3600) -> str:
    """Run the M7 replay in qemu, in ``workdir``; its standard output (semihosting). With
    ``plugin`` (:func:`build_counter_plugin`) and ``marker`` (an address), the counts go to
    ``workdir/insn_count.txt``."""
    cmd = [require_tool(QEMU), "-M", MACHINE, *QEMU_OPTIONS, "-kernel", str(elf)]
    if plugin is not None:
        cmd += ["-plugin", f"{plugin},marker={marker:#x},out={COUNT_FILE}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=workdir, timeout=timeout)
    if proc.returncode != 0:
        raise CodegenError(f"qemu exited with {proc.returncode}:\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    return proc.stdout


def instructions_per_tick(count_file, runs: Sequence[Run]) -> tuple[list[np.ndarray], int]:
    """The instructions of each tick, per run, from the counter's file, and the marker's own cost
    (the two marks in a row at the start), which each tick's count has had subtracted."""
    lines = Path(count_file).read_text().splitlines()
    marks = np.array([int(x) for x in lines if x.strip().isdigit()], dtype=np.int64)
    n = sum(len(r.sensors) for r in runs)
    if marks.size != 2 + 2 * n:
        raise CodegenError(f"{count_file}: {marks.size} marks, want {2 + 2 * n}")
    overhead = int(marks[1] - marks[0])
    ticks = marks[3::2] - marks[2::2] - overhead
    out, at = [], 0
    for r in runs:
        out.append(ticks[at : at + len(r.sensors)])
        at += len(r.sensors)
    return out, overhead


def stack_use(log: str, runs: Sequence[Run]) -> tuple[int, list[int]]:
    """The stack that the M7 replay measured [bytes] (``replay.c``, its stack painting): of its
    stdio calls alone, and per run, of the controller's init and steps with the stdio calls between
    them (an upper bound of the controller's)."""
    stdio = re.search(r"^replay: stdio stack (\d+) bytes$", log, flags=re.M)
    per_run = [int(m) for m in re.findall(r"^replay: run \d+: stack (\d+) bytes$", log, flags=re.M)]
    if stdio is None or len(per_run) != len(runs):
        raise CodegenError(f"the replay's log gives {len(per_run)} stack figures for {len(runs)} runs:\n{log[-2000:]}")
    return int(stdio.group(1)), per_run


__all__ = [
    "API_SCHEMES",
    "LINKER_SCRIPT",
    "MACHINE",
    "QEMU",
    "Programs",
    "Run",
    "build_counter_plugin",
    "build_replay",
    "instructions_per_tick",
    "memory_use",
    "read_output",
    "run_host",
    "run_qemu",
    "stack_use",
    "symbol_address",
    "write_trace",
]
