/* Replay of recorded closed-loop sensor traces through hexocp_controller_step (hexocp.embedded.cortex_m7).
 *
 * The same C99 file runs on the host and bare metal on an emulated Cortex-M7 (qemu-system-arm
 * -M mps2-an500, semihosting), where its files are the host's. It reads `trace.bin` and writes
 * `replay.bin` in the working directory (little-endian, as both targets are):
 *   trace.bin   int32 runs; then per run: int32 scheme (hexocp_scheme_t), int32 ticks,
 *               double parameters[HEXOCP_N_PARAMETERS], and per tick double sensors[HEXOCP_N_SENSORS]
 *               (the controller starts from the sensors of the first tick, as in the simulation);
 *   replay.bin  per run and tick: double J_target[18] [m, m, rad], double status.
 * It calls hexocp_m7_mark() just before and just after each hexocp_controller_step, so that an
 * instruction counter in the emulator (qemu_insn_count.c) can tell the instructions of each tick;
 * two calls in a row at the start measure the marker's own cost. On the M7 it also prints the
 * FPU's media and FP feature register 0 (MVFR0): its bits 8-11 are 2 for double precision, and
 * the stack used during each run: before the run it paints the STACK_PAINT bytes below main's
 * frame with a pattern, after it finds the deepest word changed. That covers the controller's init
 * and steps and the replay's own stdio calls between them (fread, fwrite): an upper bound of the
 * controller's. The stack of printf, fopen and fread alone is measured first, as a reference. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "hexocp_controller.h"

static hexocp_controller_t ctl;

/* the point that the instruction counter watches: an empty call that the compiler keeps */
__attribute__((noinline)) void hexocp_m7_mark(void) { __asm__ volatile("" ::: "memory"); }

static int read_all(FILE *f, void *buf, size_t size) { return fread(buf, 1, size, f) == size; }

#if defined(__arm__)
#define STACK_PAINT 65536u         /* bytes painted below main's frame */
#define STACK_GAP 512u             /* bytes left untouched below it: the painter's own frame */
#define STACK_WORD 0x5afe57acu     /* the pattern */
static uint32_t *stack_base;       /* main's stack pointer, less STACK_GAP */

/* paint [stack_base - STACK_PAINT, stack_base): no interrupt is enabled, and ARMv7-M has no red
   zone, so nothing else writes there */
__attribute__((noinline)) static void stack_paint(void) {
  uint32_t *p = stack_base - STACK_PAINT / 4;
  while (p < stack_base) *p++ = STACK_WORD;
}

/* bytes below main's frame that init and step can have used since stack_paint(): from main's
   stack pointer down to the deepest word changed (STACK_GAP + STACK_PAINT if all: a lower bound) */
__attribute__((noinline)) static unsigned long stack_used(void) {
  uint32_t *p = stack_base - STACK_PAINT / 4;
  while (p < stack_base && *p == STACK_WORD) ++p;
  return (unsigned long) ((char *) stack_base - (char *) p) + STACK_GAP;
}
#endif

int main(void) {
  FILE *in, *out;
  int32_t runs, r, head[2];
  long total = 0;
  int fails = 0;
#if defined(__arm__)
  {
    uintptr_t sp; /* the bottom of main's frame: every local of main is above it */
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    stack_base = (uint32_t *) ((sp - STACK_GAP) & ~(uintptr_t) 3u);
  }
  stack_paint();
  printf("replay: MVFR0 0x%08lx\n", (unsigned long) *(volatile uint32_t *) 0xE000EF40u);
#endif
  hexocp_m7_mark();
  hexocp_m7_mark();
  in = fopen("trace.bin", "rb");
  out = fopen("replay.bin", "wb");
  if (!in || !out || !read_all(in, &runs, sizeof runs)) {
    printf("replay: cannot open trace.bin and replay.bin\n");
    return 1;
  }
#if defined(__arm__)
  printf("replay: stdio stack %lu bytes\n", stack_used());
#endif
  for (r = 0; r < runs; ++r) {
    double v[HEXOCP_N_PARAMETERS], sv[HEXOCP_N_SENSORS], row[HEXOCP_N_JOINTS + 1];
    hexocp_parameters_t par;
    hexocp_sensors_t s;
    int32_t k;
    int st;
    if (!read_all(in, head, sizeof head) || !read_all(in, v, sizeof v) || !read_all(in, sv, sizeof sv)) {
      printf("replay: trace.bin ends in the header of run %ld\n", (long) r);
      return 1;
    }
    hexocp_parameters_unpack(v, &par);
    hexocp_sensors_unpack(sv, &s);
#if defined(__arm__)
    stack_paint();
#endif
    st = hexocp_controller_init(&ctl, (hexocp_scheme_t) head[0], &par, &s);
    if (st != 0) {
      printf("replay: run %ld: init of scheme %ld failed (%d)\n", (long) r, (long) head[0], st);
      return 1;
    }
    for (k = 0; k < head[1]; ++k) {
      if (k > 0 && !read_all(in, sv, sizeof sv)) {
        printf("replay: trace.bin ends at tick %ld of run %ld\n", (long) k, (long) r);
        return 1;
      }
      hexocp_sensors_unpack(sv, &s);
      hexocp_m7_mark();
      st = hexocp_controller_step(&ctl, &s, row);
      hexocp_m7_mark();
      fails += (st & HEXOCP_STATUS_BAD_CALL) != 0;
      row[HEXOCP_N_JOINTS] = st;
      if (fwrite(row, sizeof row, 1, out) != 1) {
        printf("replay: cannot write replay.bin\n");
        return 1;
      }
    }
    total += head[1];
    printf("replay: run %ld, scheme %ld: %ld ticks\n", (long) r, (long) head[0], (long) head[1]);
#if defined(__arm__)
    printf("replay: run %ld: stack %lu bytes\n", (long) r, stack_used());
#endif
  }
  fclose(in);
  if (fclose(out) != 0) return 1;
  printf("replay: %ld ticks of %ld runs, %d bad calls\n", total, (long) runs, fails);
  return fails != 0;
}
