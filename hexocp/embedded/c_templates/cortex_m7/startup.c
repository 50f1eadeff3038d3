/* Start-up of a bare-metal Cortex-M7 program on qemu-system-arm -M mps2-an500 (hexocp.embedded.cortex_m7).
 *
 * At reset the core loads its stack pointer and the reset handler's address from the first two
 * words of the vector table, which the linker script (cortex_m7.LINKER_SCRIPT) places at address 0,
 * VTOR's reset value. The reset handler
 *   1. enables the FPU: the M7 of the AN500 image has the FPv5-D16 double-precision FPU, and the
 *      code is built with -mfloat-abi=hard, but CP10 and CP11 are disabled at reset (CPACR = 0),
 *      so that the first floating-point instruction would raise a UsageFault;
 *   2. copies .data from its load address in the code memory to the RAM, and zeroes .bss;
 *   3. opens stdin, stdout and stderr on the host through semihosting (newlib's librdimon);
 *   4. calls main() and exits with its value (semihosting SYS_EXIT: qemu exits).
 * No C library start-up file is linked (-nostartfiles): this file replaces newlib's crt0. A fault
 * prints the fault status registers and aborts, so that qemu exits with a failure. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

/* from the linker script */
extern uint32_t __stack_top;
extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[];

extern void initialise_monitor_handles(void); /* newlib's librdimon */
extern int main(void);

void hexocp_m7_reset(void);
void hexocp_m7_fault(void);

#define CPACR (*(volatile uint32_t *) 0xE000ED88u) /* coprocessor access control */
#define CFSR (*(volatile uint32_t *) 0xE000ED28u)  /* configurable fault status */
#define HFSR (*(volatile uint32_t *) 0xE000ED2Cu)  /* hard fault status */

typedef void (*handler_t)(void);

/* the initial stack pointer, then the 15 system exceptions of ARMv7-M (no interrupt is enabled) */
__attribute__((section(".vectors"), used)) static const struct {
  uint32_t *initial_sp;
  handler_t system[15];
} vectors = {&__stack_top,
             {
                 hexocp_m7_reset, /* reset */
                 hexocp_m7_fault, /* NMI */
                 hexocp_m7_fault, /* HardFault */
                 hexocp_m7_fault, /* MemManage */
                 hexocp_m7_fault, /* BusFault */
                 hexocp_m7_fault, /* UsageFault */
                 0, 0, 0, 0,      /* reserved */
                 hexocp_m7_fault, /* SVCall */
                 hexocp_m7_fault, /* DebugMonitor */
                 0,               /* reserved */
                 hexocp_m7_fault, /* PendSV */
                 hexocp_m7_fault, /* SysTick */
             }};

/* the C run-time environment: no floating point before the FPU is on, so this function touches
   integers only and calls on */
static void start_c(void) {
  uint32_t *src = __data_load, *dst = __data_start;
  while (dst < __data_end) *dst++ = *src++;
  for (dst = __bss_start; dst < __bss_end;) *dst++ = 0;
  initialise_monitor_handles();
  exit(main());
}

/* newlib's exit() runs __libc_fini_array, which calls _fini, and __libc_init_array calls _init:
   crti.o and crtn.o define them, but -nostartfiles links neither, so here they are, empty (this
   program has no constructors or destructors outside the init and fini arrays) */
void _init(void);
void _fini(void);
void _init(void) {}
void _fini(void) {}

void hexocp_m7_reset(void) {
  CPACR |= 0xFu << 20; /* CP10 and CP11: full access */
  __asm__ volatile("dsb\n\tisb" ::: "memory"); /* the next instruction sees the enabled FPU */
  start_c();
}

void hexocp_m7_fault(void) {
  fprintf(stderr, "hexocp_m7: fault, CFSR 0x%08lx HFSR 0x%08lx\n", (unsigned long) CFSR, (unsigned long) HFSR);
  abort();
}
