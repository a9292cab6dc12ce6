/*
 * qemu TCG plugin: exact count of the instructions executed in each call of one function.
 *
 *   qemu-system-arm ... -plugin ./libinsn_count.so,begin=0xADDR,end=0xADDR,out=FILE
 *
 * A window opens when the instruction at `begin` (the function's entry) executes and closes
 * just before the instruction at `end` (the return address after the call site) executes;
 * every instruction executed in between, callees included, is counted. FILE gets one line
 * "w <count>" per window, in order, then "pc <addr> <count>" for every instruction address
 * executed inside windows (summed over all windows).
 *
 * Debian's qemu 7.2 is built with plugin support but ships no qemu-plugin.h: the few API
 * declarations needed are below (QEMU plugin API version 1, as in qemu 7.2's header).
 */
#include <inttypes.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t; /* not read */
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags {
    QEMU_PLUGIN_CB_NO_REGS,
    QEMU_PLUGIN_CB_R_REGS,
    QEMU_PLUGIN_CB_RW_REGS,
};
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void *userdata);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn *insn,
                                            qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void *userdata);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb,
                                    void *userdata);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;

struct pc_rec {
    uint64_t pc;
    uint64_t count; /* executions inside windows */
    bool used;
};

#define TABLE_BITS 20
#define TABLE_SIZE (1u << TABLE_BITS)
static struct pc_rec *table;
static uint64_t begin_pc, end_pc;
static const char *out_path;
static bool active;
static uint64_t window;
static uint64_t *windows;
static size_t n_windows, cap_windows;
static bool overflow;

static struct pc_rec *lookup(uint64_t pc)
{
    uint64_t h = (pc >> 1) * 0x9E3779B97F4A7C15ull;
    for (size_t i = 0; i < TABLE_SIZE; i++) {
        struct pc_rec *r = &table[(h + i) & (TABLE_SIZE - 1)];
        if (!r->used) {
            r->used = true;
            r->pc = pc;
            return r;
        }
        if (r->pc == pc) {
            return r;
        }
    }
    overflow = true;
    return NULL;
}

static void on_exec(unsigned int vcpu, void *udata)
{
    struct pc_rec *r = udata;
    (void)vcpu;
    if (r->pc == end_pc && active) {
        active = false;
        if (n_windows == cap_windows) {
            cap_windows = cap_windows ? 2 * cap_windows : 4096;
            windows = realloc(windows, cap_windows * sizeof *windows);
            if (!windows) {
                abort();
            }
        }
        windows[n_windows++] = window;
    }
    if (r->pc == begin_pc && !active) {
        active = true;
        window = 0;
    }
    if (active) {
        window++;
        r->count++;
    }
}

static void on_tb(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    (void)id;
    size_t n = qemu_plugin_tb_n_insns(tb);
    for (size_t i = 0; i < n; i++) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        struct pc_rec *r = lookup(qemu_plugin_insn_vaddr(insn));
        if (r) {
            qemu_plugin_register_vcpu_insn_exec_cb(insn, on_exec, QEMU_PLUGIN_CB_NO_REGS, r);
        }
    }
}

static void at_exit_report(qemu_plugin_id_t id, void *udata)
{
    (void)id;
    (void)udata;
    FILE *f = fopen(out_path, "w");
    if (!f) {
        perror(out_path);
        return;
    }
    if (overflow) {
        fprintf(f, "error pc table overflow\n");
    }
    if (active) {
        fprintf(f, "error window still open at exit\n");
    }
    for (size_t i = 0; i < n_windows; i++) {
        fprintf(f, "w %" PRIu64 "\n", windows[i]);
    }
    for (size_t i = 0; i < TABLE_SIZE; i++) {
        if (table[i].used && table[i].count) {
            fprintf(f, "pc 0x%" PRIx64 " %" PRIu64 "\n", table[i].pc, table[i].count);
        }
    }
    fclose(f);
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id,
                                                                const qemu_info_t *info,
                                                                int argc, char **argv)
{
    (void)info;
    for (int i = 0; i < argc; i++) {
        if (!strncmp(argv[i], "begin=", 6)) {
            begin_pc = strtoull(argv[i] + 6, NULL, 0);
        } else if (!strncmp(argv[i], "end=", 4)) {
            end_pc = strtoull(argv[i] + 4, NULL, 0);
        } else if (!strncmp(argv[i], "out=", 4)) {
            out_path = argv[i] + 4;
        } else {
            fprintf(stderr, "insn_count: unknown argument %s\n", argv[i]);
            return -1;
        }
    }
    if (!begin_pc || !end_pc || !out_path) {
        fprintf(stderr, "insn_count: need begin=, end= and out=\n");
        return -1;
    }
    table = calloc(TABLE_SIZE, sizeof *table);
    if (!table) {
        return -1;
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_tb);
    qemu_plugin_register_atexit_cb(id, at_exit_report, NULL);
    return 0;
}
