/* A TCG plugin of qemu (system emulation, one vCPU) that counts the guest instructions executed, and
 * writes the count each time the guest executes the instruction at `marker` (hexocp.embedded.cortex_m7).
 *
 *   gcc -shared -fPIC -O2 -o libinsn_count.so qemu_insn_count.c
 *   qemu-system-arm ... -plugin ./libinsn_count.so,marker=0x1234,out=counts.txt
 *
 * These are instructions as qemu executes them (retired instructions of the guest program), not
 * cycles: the emulator models no pipeline, cache, wait state or FPU latency.
 *
 * Debian's qemu 7.2 supports plugins but ships neither the plugin header nor the example plugins,
 * so this file declares the few functions of the plugin API (version 1, as in qemu 4.2 to 7.2) that
 * it uses. qemu checks the version that the plugin exports (qemu_plugin_version). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define EXPORT __attribute__((visibility("default")))

typedef uint64_t qemu_plugin_id_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
struct qemu_info_t;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void *userdata);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn *insn, enum qemu_plugin_op op, void *ptr,
                                                uint64_t imm);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn *insn, qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void *userdata);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void *userdata);

EXPORT extern int qemu_plugin_version;
EXPORT int qemu_plugin_version = 1;
EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const struct qemu_info_t *info, int argc, char **argv);

static uint64_t executed;   /* guest instructions so far (one vCPU: no race) */
static uint64_t marker = 1; /* the watched address; odd = none (Thumb instructions are even) */
static FILE *out;

/* the guest reached the marker: the instructions executed before it (its own counted too) */
static void at_marker(unsigned int vcpu_index, void *userdata) {
  (void) vcpu_index, (void) userdata;
  fprintf(out, "%llu\n", (unsigned long long) executed);
}

/* every instruction of a newly translated block adds one when it executes */
static void translated(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  size_t i, n = qemu_plugin_tb_n_insns(tb);
  (void) id;
  for (i = 0; i < n; ++i) {
    struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
    qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &executed, 1);
    if (qemu_plugin_insn_vaddr(insn) == marker) {
      qemu_plugin_register_vcpu_insn_exec_cb(insn, at_marker, QEMU_PLUGIN_CB_NO_REGS, NULL);
    }
  }
}

static void at_exit(qemu_plugin_id_t id, void *userdata) {
  (void) id, (void) userdata;
  fprintf(out, "total %llu\n", (unsigned long long) executed);
  fclose(out);
}

int qemu_plugin_install(qemu_plugin_id_t id, const struct qemu_info_t *info, int argc, char **argv) {
  const char *path = "insn_count.txt";
  int i;
  (void) info;
  for (i = 0; i < argc; ++i) {
    if (strncmp(argv[i], "marker=", 7) == 0) marker = strtoull(argv[i] + 7, NULL, 0) & ~(uint64_t) 1;
    if (strncmp(argv[i], "out=", 4) == 0) path = argv[i] + 4;
  }
  if (!(out = fopen(path, "w"))) return 1;
  qemu_plugin_register_vcpu_tb_trans_cb(id, translated);
  qemu_plugin_register_atexit_cb(id, at_exit, NULL);
  return 0;
}
